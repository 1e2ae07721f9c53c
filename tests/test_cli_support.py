"""Program output that cannot be written: a closed pipe ends quietly, anything else is one
line and exit 1 (cli_support.write_output), in every command-line program."""

import io
import os
import subprocess
import sys

import pytest

from astro import cli_support

PROGRAMS = {
    "astro-vehicle --print-config": ["-c", "from astro.vehicle.cli import main; main()",
                                     "--print-config"],
    "astro-run --print-config": ["-c", "from astro.station.cli import main; main()",
                                 "--print-config"],
    "astro-experiments --list": ["-m", "astro.experiments.cli", "--list"],
    "pivecs decode": ["-m", "astro.pivecs", "decode", "vehicle"] + ["C4 1E 2D 01 00"] * 3000,
    # prints the image it wrote: a 1990 file of three samples, made fresh for each test
    "astro-plot": lambda tmp: ["-m", "astro.experiments.plot_file", _run_1990(tmp),
                               "--out", str(tmp / "r.png")],
}


def _run_1990(tmp) -> str:
    path = tmp / "r.dat"
    path.write_text("   0\t   0\n   3\n" + "2048\t2048\t2048\t2048\t2048\t2048\t2048\n" * 3)
    return str(path)


def _args(name, tmp):
    a = PROGRAMS[name]
    return a(tmp) if callable(a) else a


def _run(args, **kw):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run([sys.executable, *args], env=env, stderr=subprocess.PIPE, text=True,
                          timeout=120, **kw)


@pytest.mark.parametrize("name", PROGRAMS)
def test_a_reader_that_closes_the_pipe_ends_the_program_quietly(name, tmp_path):
    # GIVEN a pipe whose reader has gone (`| head -1`, `| true`)
    r, w = os.pipe()
    os.close(r)
    try:
        # WHEN the program writes its output into it
        p = _run(_args(name, tmp_path), stdout=w)
    finally:
        os.close(w)
    # THEN it exits 0 and says nothing (no traceback, no "error: Broken pipe")
    assert p.returncode == 0, p.stderr
    assert p.stderr == ""


@pytest.mark.parametrize("name", PROGRAMS)
def test_a_full_disk_is_one_line_and_exit_1(name, tmp_path):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    # GIVEN stdout on a full device  WHEN the program writes its output
    with open("/dev/full", "w") as full:
        p = _run(_args(name, tmp_path), stdout=full)
    # THEN one line names what failed, exit 1
    assert p.returncode == 1
    assert p.stderr.count("\n") == 1 and "Traceback" not in p.stderr
    assert "cannot write to standard output: No space left on device" in p.stderr


@pytest.mark.parametrize("name", PROGRAMS)
def test_a_closed_stdout_is_one_line_and_exit_1(name, tmp_path):
    # GIVEN the program started with stdout closed (`>&-`)  WHEN it writes its output
    p = _run(_args(name, tmp_path), preexec_fn=lambda: os.close(1))
    # THEN one line, exit 1 (before: AttributeError: 'NoneType' object has no attribute 'write')
    assert p.returncode == 1
    assert p.stderr.strip().endswith("cannot write to standard output: it is closed")
    assert p.stderr.count("\n") == 1


def test_write_output_raises_one_kind_of_error():
    # GIVEN streams that fail in each way  WHEN written  THEN OutputError, pipe told apart
    class Broken(io.StringIO):
        def write(self, s):
            raise BrokenPipeError(32, "Broken pipe")

    closed = io.StringIO()
    closed.close()
    with pytest.raises(cli_support.OutputError) as e:
        cli_support.write_output("x", Broken())
    assert e.value.broken_pipe
    with pytest.raises(cli_support.OutputError) as e:
        cli_support.write_output("x", closed)
    assert not e.value.broken_pipe
    out = io.StringIO()
    cli_support.write_output("x\n", out)
    assert out.getvalue() == "x\n"


@pytest.mark.parametrize("parser", [cli_support.OneLineParser, cli_support.ExitingParser])
def test_options_are_taken_only_as_spelled(parser, capsys):
    # GIVEN a program's parser with --period  WHEN given a prefix of it (--per)
    p = parser(prog="x")
    p.add_argument("--period", type=float)
    # THEN it is refused as an unknown option (a later option could make it mean another)
    with pytest.raises((cli_support.UsageError, SystemExit)):
        p.parse_args(["--per", "0.1"])
    assert p.parse_args(["--period", "0.1"]).period == 0.1


def test_astro_plot_saves_its_figure_even_when_stdout_is_lost(tmp_path):
    # GIVEN stdout on a full device WHEN astro-plot draws a file THEN the image is there
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    with open("/dev/full", "w") as full:
        p = _run(_args("astro-plot", tmp_path), stdout=full)
    assert p.returncode == 1 and (tmp_path / "r.png").stat().st_size > 0


def test_fit_check_keeps_its_status_when_the_reader_goes_and_says_a_full_disk():
    # GIVEN the fitter's check on one seed (a few seconds): its status says whether every
    # target is in band
    args = ["-m", "astro.experiments.fit", "--check", "--seeds", "0"]
    normal = _run(args, stdout=subprocess.DEVNULL)
    r, w = os.pipe()
    os.close(r)
    try:
        # WHEN its reader has gone THEN it says nothing and keeps the check's own status
        piped = _run(args, stdout=w)
    finally:
        os.close(w)
    assert piped.stderr == "" and piped.returncode == normal.returncode
    if os.path.exists("/dev/full"):
        # AND on a full disk one line says so, exit 1
        with open("/dev/full", "w") as full:
            p = _run(args, stdout=full)
        assert p.returncode == 1 and p.stderr.count("\n") == 1
        assert "cannot write to standard output: No space left on device" in p.stderr


HELP = {
    "astro-run": ["-c", "from astro.station.cli import main; main()"],
    "astro-vehicle": ["-c", "from astro.vehicle.cli import main; main()"],
    "astro-experiments": ["-m", "astro.experiments.cli"],
    "fit": ["-m", "astro.experiments.fit"],
    "astro-plot": ["-m", "astro.experiments.plot_file"],
    "pivecs": ["-m", "astro.pivecs"],
}


@pytest.mark.parametrize("name", HELP)
def test_help_that_cannot_be_written_is_one_line_and_exit_1(name):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    # GIVEN stdout on a full device  WHEN a program is asked for --help
    with open("/dev/full", "w") as full:
        p = _run([*HELP[name], "--help"], stdout=full)
    # THEN it says so in one line and exits 1 (argparse alone drops the error and exits 0)
    assert p.returncode == 1, p.stderr
    assert p.stderr.count("\n") == 1
    assert "cannot write to standard output: No space left on device" in p.stderr


@pytest.mark.parametrize("name", HELP)
def test_help_into_a_closed_pipe_is_quiet(name):
    # GIVEN a pipe whose reader has gone  WHEN --help is written into it  THEN exit 0, silent
    r, w = os.pipe()
    os.close(r)
    try:
        p = _run([*HELP[name], "--help"], stdout=w)
    finally:
        os.close(w)
    assert (p.returncode, p.stderr) == (0, "")
