"""The experiment tools print to a stdout whose encoding cannot show every character (an
ASCII or latin-1 terminal, PYTHONIOENCODING=ascii): unencodable characters come out as
``?``; nothing ends in a traceback after the work is done."""

import io
import sys

import pytest

from astro.cli_support import tolerant_output
from astro.experiments import cli, fit, plot_file
from astro.station import datafile


ENCODINGS = pytest.mark.parametrize("encoding", ["ascii", "latin-1"])


def narrow_stdout(monkeypatch, encoding):
    """sys.stdout as Python opens it for a terminal of ``encoding`` (errors="strict"); returns
    a function giving what was printed.  Called in the test body: pytest's own capture
    replaces sys.stdout after the fixtures have run."""
    raw = io.BytesIO()
    stream = io.TextIOWrapper(raw, encoding=encoding, newline="\n")
    monkeypatch.setattr(sys, "stdout", stream)

    def text():
        stream.flush()
        return raw.getvalue().decode(encoding)
    return text


def test_tolerant_output_replaces_what_a_strict_stream_cannot_encode():
    # GIVEN a strict ASCII stream and a lenient one (stderr's backslashreplace)
    strict_raw, lenient_raw = io.BytesIO(), io.BytesIO()
    strict = io.TextIOWrapper(strict_raw, encoding="ascii")
    lenient = io.TextIOWrapper(lenient_raw, encoding="ascii", errors="backslashreplace")
    # WHEN made tolerant
    tolerant_output(strict, lenient)
    strict.write("6–14 s\n")
    lenient.write("6–14 s\n")
    strict.flush()
    lenient.flush()
    # THEN the strict one prints a replacement, the lenient one keeps its own handler
    assert strict_raw.getvalue() == b"6?14 s\n"
    assert lenient_raw.getvalue() == b"6\\u201314 s\n"
    # AND something that is not a text file is left alone
    tolerant_output(io.StringIO(), None)


@ENCODINGS
def test_experiments_prints_its_table_to_a_narrow_stdout(fake_core, tmp_path, monkeypatch,
                                                          encoding):
    # GIVEN a stdout that cannot encode the table's en dashes ("band 6–14 s")
    printed = narrow_stdout(monkeypatch, encoding)
    out = tmp_path / "rep"
    # WHEN the programme runs THEN it finishes, exit 0, with the table and summary printed
    assert cli.main(["--out", str(out), "--scenario", "roll_step", "--defaults"]) == 0
    text = printed()
    assert "band " in text and "?" in text and "targets in band; " in text and "; report: " in text
    assert (out / "report.md").exists()


@ENCODINGS
def test_fit_check_prints_its_table_to_a_narrow_stdout(fake_core, monkeypatch, encoding):
    # GIVEN the same stdout WHEN fit --check prints every target against its band
    printed = narrow_stdout(monkeypatch, encoding)
    code = fit.main(["--check", "--seeds", "0", "--from-defaults"])
    # THEN the table is printed (exit 0 or 1 by the bands, never a crash)
    assert code in (0, 1)
    text = printed()
    assert text.startswith("plant parameters: ") and "seed 0: " in text and "band " in text


@ENCODINGS
def test_plot_prints_a_file_name_a_narrow_stdout_cannot_show(tmp_path, monkeypatch, encoding):
    # GIVEN a data file whose name has a character neither ASCII nor latin-1 has
    printed = narrow_stdout(monkeypatch, encoding)
    dat = tmp_path / "run\u2013a.dat"
    dat.write_text(datafile.format_1990((0, 0), [(2048,) * 7] * 3), encoding="ascii")
    # WHEN plotted THEN the PNG is written and its name printed, the dash replaced
    assert plot_file.main([str(dat)]) == 0
    assert (tmp_path / "run\u2013a_dat.png").exists()
    assert printed() == f"{tmp_path}/run?a_dat.png\n"
