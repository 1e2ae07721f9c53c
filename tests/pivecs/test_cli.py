"""python -m astro.pivecs: decode output and user errors without tracebacks."""

import io

import pytest

from astro.pivecs.__main__ import main


def run(*argv):
    out = io.StringIO()
    return main(list(argv), out=out), out.getvalue()


def test_decode_prints_messages_and_accounts_for_the_rest():
    rc, text = run("decode", "vehicle", "C4", "1E", "2D", "01", "00", "FF", "A3", "80")
    assert rc == 0
    assert "RXEULER" in text and "Euler(roll=-30, pitch=45)" in text
    assert "1 messages, 1 bad bytes, 2 bytes of an incomplete message" in text


def test_decode_uses_the_receiving_sides_table():
    # B1 EC is RXSPANEL to the vehicle and RXSTATS to the station
    assert "RXSPANEL" in run("decode", "vehicle", "B1EC")[1]
    assert "RXSTATS" in run("decode", "station", "B1EC")[1]


def test_user_errors_exit_cleanly(capsys):
    assert run("decode", "station", "zz")[0] == 2
    assert "not hex bytes" in capsys.readouterr().err
    assert run("monitor", "station", "/dev/does-not-exist")[0] == 2
    assert "/dev/does-not-exist" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        run("decode", "boat", "00")
    assert exc.value.code == 2
    assert "side must be 'vehicle' or 'station'" in capsys.readouterr().err
