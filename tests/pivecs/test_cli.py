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


def test_a_port_that_cannot_be_configured_is_one_line_exit_2(monkeypatch, capsys):
    import serial
    import termios

    def fail(url, *args, **kwargs):
        raise termios.error(22, "Invalid argument")

    monkeypatch.setattr(serial, "serial_for_url", fail)
    assert run("monitor", "station", "loop://")[0] == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "'loop://'" in err and "Invalid argument (errno 22)" in err


def test_astro_vehicle_reports_a_termios_failure_in_one_line_exit_2(monkeypatch, capsys):
    import serial
    import termios

    from astro.vehicle.cli import main as vehicle_main

    def fail(url, *args, **kwargs):
        raise termios.error(22, "Invalid argument")

    monkeypatch.setattr(serial, "serial_for_url", fail)
    with pytest.raises(SystemExit) as exc:
        vehicle_main(["--port", "loop://", "--duration", "1"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines() == [
        "astro-vehicle: error: cannot configure serial link 'loop://' as 9600 baud 8O1: "
        "Invalid argument (errno 22)"]


@pytest.mark.parametrize("argv", [["bridge", "--baud", "0"], ["bridge", "--baud", "-9600"],
                                  ["monitor", "vehicle", "loop://", "--baud", "fast"]])
def test_a_baud_that_is_no_rate_is_refused(argv, capsys):
    # GIVEN --baud 0, negative or not a number WHEN parsed THEN exit 2 naming --baud
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2 and "argument --baud: baud must be" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["decode", "Vehicle", "C4"], ["bridge", "--baud", "0"], [], ["frobnicate"]])
def test_argument_errors_are_one_line_without_the_usage(argv, capsys):
    # GIVEN a wrong side, a bad rate, no command or an unknown one WHEN parsed
    with pytest.raises(SystemExit) as e:
        main(argv)
    # THEN one line and exit 2, as astro-run and astro-vehicle do (no usage dump)
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.count("\n") == 1 and "usage:" not in err
