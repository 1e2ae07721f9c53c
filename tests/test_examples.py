"""examples/: the scripts the README points a newcomer to run."""

import subprocess
import sys
from pathlib import Path

import pytest

FLY = Path(__file__).resolve().parents[1] / "examples" / "fly_recorded.py"


def run(*args):
    return subprocess.run([sys.executable, str(FLY), *args], capture_output=True, text=True, timeout=120)


def test_fly_recorded_prints_a_row_per_cycle():
    # GIVEN 2 s of recorded flight WHEN replayed THEN a header and 5 rows of 8 motors
    r = run("2")
    lines = r.stdout.splitlines()
    assert r.returncode == 0 and lines[0].split()[3:] == ["LSX", "USX", "LPX", "UPX", "LY", "UY", "SZ", "PZ"]
    assert len(lines) == 1 + 5 and all(len(line.split()) == 11 for line in lines[1:])


@pytest.mark.parametrize("seconds, rows", [("1.2", 3), ("2.8", 7), ("1", 2)])
def test_fly_recorded_counts_the_whole_cycles_in_the_time(seconds, rows):
    # GIVEN a length that is a whole number of 0.4 s cycles only up to floating-point rounding
    # WHEN replayed THEN a row for each whole cycle in it (run_closed_loop's count)
    r = run(seconds)
    assert r.returncode == 0 and len(r.stdout.splitlines()) == 1 + rows


@pytest.mark.parametrize("arg, msg", [
    ("abc", "SECONDS must be a number, got 'abc'"),
    ("2_0", "SECONDS must be a number, got '2_0'"),  # ASCII digits only, as the station reads
    ("\uff14", "SECONDS must be a number, got '\uff14'"),
    ("1e3", "SECONDS must be a number, got '1e3'"),
    ("-1", "SECONDS must be in 0.40..3600 (at least one 0.40 s cycle), got -1"),
    ("0.1", "SECONDS must be in 0.40..3600 (at least one 0.40 s cycle), got 0.1"),
])
def test_fly_recorded_bad_seconds_is_one_line_exit_2(arg, msg):
    r = run(arg)
    assert r.returncode == 2 and r.stderr.strip().endswith(msg) and "Traceback" not in r.stderr


@pytest.mark.parametrize("arg", ["-h", "--help"])
def test_fly_recorded_help_prints_its_description(arg):
    # GIVEN the help flag WHEN run THEN the docstring with its usage line, exit 0, nothing flown
    r = run(arg)
    assert r.returncode == 0 and "Usage: python3 examples/fly_recorded.py [SECONDS]" in r.stdout
    assert "LSX" not in r.stdout.splitlines()[0]
