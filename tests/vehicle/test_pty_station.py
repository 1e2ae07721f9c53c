"""End to end: astro-vehicle as its own process on a pseudo-terminal, flown by a scripted
1990-style station speaking raw PIVECS bytes (issue 5 acceptance test).

Time scale 10: 1 wall second is 10 simulated seconds; the pty relay is paced at 9600 baud.
"""

import os
import re
import signal
import statistics
import subprocess
import sys
import time

import pytest
import serial

from astro.pivecs import PtyBridge

from .secs1990 import Secs1990, motors_of, roll_of

K = 10.0
PERIOD = 0.40
COUNTS_PER_FT = 14.0  # plant default gauge_counts_per_ft (thesis §5.3)


def _motors(secs):
    """Ask the vehicle for its thruster words (extension TXMOTORS, header 0x40) and decode
    the latest answer."""
    secs.motor_words = None
    secs.port.write(b"\x40")
    end = time.monotonic() + 1.0
    while secs.motor_words is None and time.monotonic() < end:
        secs.poll(0.005)
    return None if secs.motor_words is None else motors_of(secs.motor_words)


def _wait(cond, timeout, secs):
    end = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > end:
            return False
        secs.poll(0.01)
    return True


@pytest.fixture
def flight(tmp_path):
    bridge = PtyBridge(baudrate=9600)
    log = tmp_path / "vehicle.log"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "astro.vehicle", "--port", bridge.port_a, "--time-scale", str(K),
         "--log", str(log)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    port = serial.serial_for_url(bridge.port_b, baudrate=9600, parity=serial.PARITY_ODD,
                                 timeout=0)
    secs = Secs1990(port)
    try:
        yield secs, proc, log
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        port.close()
        bridge.close()


def test_station_engages_pid_and_depth_at_45_0_takes_data_dumps_and_then_goes_silent(flight):
    secs, proc, log = flight
    # GIVEN the vehicle process is up and asking for the switch panel (pvRequest(TXSPANEL))
    assert _wait(lambda: secs.received > 0, 20.0, secs), proc.stderr.read().decode()
    # zero reset at rest: level gauges 1 to 2 (PGADJ1, the top face level) and the gyro zeros
    secs.set_panel(0x80 | 0x10 | 0x08)
    secs.poll(1.0 / K * 3)
    # WHEN power, P, D, I and depth hold are engaged at (45, 0) with data taking on
    secs.euler(45, 0)
    secs.set_panel(0xEC | 0x02 | 0x01)  # hand controllers off, as in the thesis runs (§4.0)
    secs.poll(20.0 / K)  # 20 s simulated
    secs.set_panel(0xEC | 0x02)  # release TKDATA: the dump
    assert _wait(lambda: secs.dump_done, 30.0, secs), "dump did not finish"
    # THEN the dump delivers every sample: count, then that many gauge and gyro frames
    count = secs.count
    lines = log.read_text().splitlines()
    start = [ln for ln in lines if " DUMP start:" in ln]
    assert start, lines[-20:]
    m = re.search(r"start: (\d+) samples in ([\d.]+) s", start[-1])
    duration = float(m.group(2))
    assert int(m.group(1)) == count
    assert 18.0 <= duration <= 24.0
    # one sample every 0.40 s cycle (a loaded machine may make the loop skip a slot or two)
    assert 0.9 * duration / PERIOD - 1 <= count <= duration / PERIOD + 1
    assert len(secs.gauges) == count and len(secs.gyros) == count
    assert secs.status_history.count(1) >= 1 and secs.status_history[-1] == 0
    assert any(" DUMP done: " in ln for ln in log.read_text().splitlines())

    # the simulated vehicle reaches 45 ± 10° of roll within ~10 s (roll from the gauges, Eq. 5)
    rolls = [roll_of(g) for g in secs.gauges]
    t_reach = next(i * PERIOD for i, r in enumerate(rolls) if abs(r - 45.0) <= 10.0)
    assert t_reach <= 10.0, rolls
    late = rolls[int(10.0 / PERIOD):]
    assert abs(statistics.median(late) - 45.0) <= 10.0, rolls
    # ... and holds its depth: the mean gauge count (the depth of the centre, §2.2) stays near
    # where the hold was engaged — 90 % of samples within ±1.2 ft, all within ±2 ft, gauge
    # noise and spikes included. (The same 20 s without depth hold drift ≈ 4.5 ft in this
    # simulator; with it the true depth stays within ≈ 0.75 ft.)
    depth = [sum(g) / 4.0 for g in secs.gauges]
    ref = statistics.mean(depth[:3])
    err = sorted(abs(d - ref) / COUNTS_PER_FT for d in depth)
    assert err[int(0.9 * len(err)) - 1] <= 1.2 and err[-1] <= 2.0, depth

    # the thrusters are working again after the dump (power came back with the panel)
    secs.poll(2.0 / K)
    assert _wait(lambda: _motors(secs) not in (None, (0,) * 8), 5.0, secs), secs.motor_words
    # WHEN the station then goes silent mid-run (panel still on)
    secs.silent = True
    secs.poll(3.0 / K)
    # THEN the thrusters are zeroed at the 1 s mark, logged, and the process is still running
    text = log.read_text()
    fs = re.findall(r"FAILSAFE link silent ([\d.]+) s: all thrusters zero", text)
    assert fs, text[-2000:]
    assert 1.0 <= float(fs[-1]) <= 1.0 + K * 0.010  # + the OS's wake-up latency, ≤ 10 ms wall
    assert proc.poll() is None
    # and they stay zero when the station is back with anything but a switch panel ...
    secs.silent = False
    secs.panel_answers = False
    assert _wait(lambda: _motors(secs) == (0,) * 8, 5.0, secs), secs.motor_words
    # ... until a fresh switch-panel message
    secs.panel_answers = True
    secs.set_panel(0xEC | 0x02)
    assert _wait(lambda: _motors(secs) not in (None, (0,) * 8), 5.0, secs), secs.motor_words
    # and a clean stop leaves a STATS line with the loop's period
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(10) == 0
    stats = [ln for ln in log.read_text().splitlines() if " STATS " in ln][-1]
    period = float(re.search(r"period=([\d.]+)s", stats).group(1))
    assert abs(period - PERIOD) < 0.01
