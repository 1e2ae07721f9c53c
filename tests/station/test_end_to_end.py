"""End to end: the headless station flies a vehicle through a data-taking run.

1. Two processes over a pseudo-terminal pair: `astro-vehicle` and `astro-run --headless`.
   The station is SIGKILLed the moment it reports the file written: the files must be
   complete anyway (temp + fsync + rename).
2. In-process: `astro-run --headless --script` against the built-in simulated vehicle.

Both run the vehicle and the station 10× faster than real time (--time-scale).
"""

import csv
import os
import re
import signal
import subprocess
import sys
import time

import pytest

from astro.pivecs import PtyBridge
from astro.station import cli, datafile

SCALE = "10"
SCRIPT = """\
wait heard 20
switch power on
switch p on
switch d on
switch i on
switch depth on
key e 45 0
key a {name}
wait 2
switch data on
wait roll 35 55 40
wait 8
switch data off
wait dump 120
{tail}
"""


def _recorded(vehicle_log) -> int:
    """Samples the vehicle says it recorded (its `DUMP start: N samples` log line)."""
    found = re.findall(r"DUMP start: (\d+) samples", vehicle_log.read_text())
    assert len(found) == 1, found
    return int(found[0])


def _check_run(dat: str, csv_name: str, recorded: int) -> None:
    run = datafile.read_1990(dat)  # raises if the announced count and the rows disagree
    assert run.euler == (45, 0)
    assert len(run.rows) == recorded >= 20  # every sample the vehicle took, no more
    with open(csv_name, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(run.rows)
    assert [int(r["gauge1_counts"]) for r in rows] == [r[0] for r in run.rows]
    rolls = [float(r["roll_deg"]) for r in rows]
    # the vehicle reaches 45 ± 10° of roll, and is there at the end of the run
    assert any(35 <= r <= 55 for r in rolls)
    tail = rolls[-5:]
    assert 35 <= sum(tail) / len(tail) <= 55, tail


def _cmd(name: str) -> list[str]:
    mod = {"astro-run": "astro.station.cli", "astro-vehicle": "astro.vehicle.cli"}[name]
    return [sys.executable, "-c", f"import {mod} as m; m.main()"]


def test_two_processes_over_a_pty_pair_and_kill_after_dump(tmp_path):
    name = str(tmp_path / "pty_run.dat")
    script = tmp_path / "run.txt"
    script.write_text(SCRIPT.format(name=name, tail="wait 1000"))
    with PtyBridge() as bridge:
        veh = subprocess.Popen(
            _cmd("astro-vehicle") + ["--port", bridge.port_a, "--time-scale", SCALE,
                                     "--log", str(tmp_path / "vehicle.log")],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        stn = subprocess.Popen(
            _cmd("astro-run") + ["--headless", "--script", str(script), "--port", bridge.port_b,
                                 "--time-scale", SCALE],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        lines = []
        try:
            deadline = time.monotonic() + 50
            for line in stn.stdout:
                lines.append(line)
                if line.startswith("evt") and " wrote " in line:
                    stn.send_signal(signal.SIGKILL)  # killed right after the dump
                    break
                assert time.monotonic() < deadline, "".join(lines[-20:])
            stn.wait(timeout=10)
        finally:
            for p in (stn, veh):
                if p.poll() is None:
                    p.terminate()
                    p.wait(timeout=10)
    assert stn.returncode == -signal.SIGKILL, "".join(lines[-20:]) + stn.stderr.read()
    assert any(l.startswith("tlm") for l in lines)
    _check_run(name, str(tmp_path / "pty_run.csv"), _recorded(tmp_path / "vehicle.log"))
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".tmp")]


def test_in_process_astro_run_headless_script(tmp_path, capsys):
    name = str(tmp_path / "inproc.dat")
    script = tmp_path / "run.txt"
    script.write_text(SCRIPT.format(name=name, tail="print\nquit"))
    with pytest.raises(SystemExit) as info:
        cli.main(["--headless", "--script", str(script), "--time-scale", SCALE,
                  "--vehicle-log", str(tmp_path / "vehicle.log")])
    out = capsys.readouterr().out
    assert info.value.code == 0, out[-2000:]
    assert "wrote" in out and "err " not in out
    _check_run(name, str(tmp_path / "inproc.csv"), _recorded(tmp_path / "vehicle.log"))


@pytest.mark.parametrize("tail", ["", "quit\n"], ids=["script end", "quit"])
def test_commands_given_just_before_leaving_reach_the_vehicle(tmp_path, capsys, tail):
    # GIVEN a script that sends a gain and a switch change as its last steps, with no wait
    script = tmp_path / "last.txt"
    script.write_text("wait heard 20\nkey p 9 9 9\nswitch power on\n" + tail)
    log = tmp_path / "vehicle.log"
    # WHEN it runs against the in-process vehicle and ends (or quits) right after them
    with pytest.raises(SystemExit) as info:
        cli.main(["--headless", "--script", str(script), "--time-scale", SCALE,
                  "--vehicle-log", str(log)])
    out = capsys.readouterr().out
    assert info.value.code == 0, out[-2000:]
    # THEN the vehicle received both before it was stopped
    events = log.read_text()
    assert "GAINS p=[9, 9, 9]" in events, events
    assert re.search(r"SWITCH 0x80 power", events), events
