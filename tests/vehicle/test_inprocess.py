"""The in-process API the station's astro-run uses: Vehicle(...).start()/stop() on a paced
memory link, flying astro_core.Plant, time-scaled."""

import time

import astro_core
import pytest

from astro.config import defaults
from astro.pivecs import Endpoint, Euler, Side, memory_link_pair
from astro.vehicle import EventLog, ScaledClock, SimBackend, Vehicle
from astro.vehicle.pacing import PacedLink

K = 20.0


def _station(link, clock, panel):
    stn = Endpoint(Side.STATION, link, clock=clock.now)
    stn.on_request("TXSPANEL", lambda: panel[0])
    stn.on_request("TXTHC", lambda: (0x80, 0x80, 0x80))
    stn.on_request("TXRHC", lambda: (0x80, 0x80, 0x80))
    status = []
    stn.on("RXSTATS", lambda m: status.append(int(m.value)))
    return stn, status


def _run_until(stn, clock, t_end, cond=lambda: False):
    while clock.now() < t_end and not cond():
        stn.poll(0.01)


def _zeroing_holds(plant, phase=3.0):
    """The §4.0 zeroing: divers hold it level, on its side, at 45°, then level again; late in
    each hold the operator levels that pair (PGADJ1, PGADJ4, PGADJ23, then gyro zeros only)
    and leaves plain zero reset before the divers turn it."""
    for k, roll in enumerate((0.0, 90.0, 45.0, 0.0)):
        plant.hold(k * phase, phase, roll=roll, pitch=0.0)
    panels = []
    for k, bits in enumerate((0x08, 0x04, 0x02, 0x00)):
        panels += [(k * phase + 2.0, 0x90 | bits), (k * phase + 2.8, 0x90)]
    return panels


def _assert_paced_at_0_4_s(r, ran):
    # cycles start on the 0.4 s grid: a slot the shared machine made us miss is skipped, not
    # run late, so the mean period is the grid's over the slots kept; every slot of the `ran`
    # loop seconds is either, a loaded machine may cost a few, a broken pacer more than 1 in 10
    assert r.cycles + r.skipped >= int(ran / 0.4), (ran, r)
    assert r.skipped <= 0.1 * (r.cycles + r.skipped), r
    assert r.mean_period == pytest.approx(0.4 * (r.cycles - 1 + r.skipped) / (r.cycles - 1), abs=0.01)


def test_the_pacing_check_refuses_a_loop_that_skips_most_of_its_slots():
    from types import SimpleNamespace

    # GIVEN the stats of loops that ran 22.8 s, one running 5 of its 57 slots (the mean
    # period over them consistent with the grid), one losing 2 slots to a loaded machine
    broken = SimpleNamespace(cycles=5, skipped=52, mean_period=0.4 * 56 / 4)
    steady = SimpleNamespace(cycles=55, skipped=2, mean_period=0.4 * 56 / 54)
    # WHEN the in-process test's pacing check looks at them THEN the broken one fails it
    with pytest.raises(AssertionError):
        _assert_paced_at_0_4_s(broken, 22.8)
    # AND a loop that lost a couple of slots to a loaded machine passes
    _assert_paced_at_0_4_s(steady, 22.8)


def test_threaded_vehicle_zeroes_flies_45_degrees_then_fails_safe_when_the_station_stops():
    clock = ScaledClock(K)
    veh_link, stn_link = memory_link_pair(clock=clock.now, sleep=clock.sleep)
    cfg = defaults().with_values({"vehicle": {"time_scale": K}})
    plant = astro_core.Plant(seed=1)
    zeroing = _zeroing_holds(plant)
    v = Vehicle(cfg, veh_link, SimBackend(plant), clock=clock, log=EventLog())
    panel = [0x00]
    stn, _ = _station(stn_link, clock, panel)
    v.start()
    try:
        for t, byte in zeroing:  # GIVEN gauges levelled and gyros zeroed as in §4.0
            _run_until(stn, clock, t)
            panel[0] = byte
            stn.send("RXSPANEL", byte)
        _run_until(stn, clock, 12.0)
        assert v.ctl.pgadj != (0, 0, 0)
        # WHEN power, P, D, I and depth hold are engaged at (45, 0)
        stn.send("RXEULER", Euler(45, 0))
        panel[0] = 0xEC
        stn.send("RXSPANEL", 0xEC)
        _run_until(stn, clock, 22.0)
        # THEN the simulated vehicle (truth) is within 45 ± 10° of roll after 10 s
        assert abs(plant.truth().roll - 45.0) <= 10.0, plant.truth()
        snap = v.snapshot()
        assert snap["power"] and snap["panel"] == 0xEC and not snap["failsafe"]
        assert any(m != 0 for m in snap["motors"])
        # WHEN the station falls silent
        t_silent = clock.now()
        while clock.now() < t_silent + 1.1:
            time.sleep(0.005)
        # THEN within 1 s of its last byte every thruster is zero, and it stays so
        assert v.snapshot()["failsafe"], v.log.lines()[-5:]
        assert v.backend.motors == (0,) * 8 and v.motors == (0,) * 8
        # the trip comes 1 s after the last byte, late only by the OS's wake-up latency
        # (allowed: 10 ms of wall time, which is K·10 ms of loop time)
        trip = v.watchdog.tripped_at
        assert 1.0 <= trip - v.watchdog.last_heard <= 1.0 + K * 0.010
        assert trip - t_silent <= 1.0 + K * 0.010
    finally:
        v.stop()
    assert not v.running
    assert v.log.lines("STOP")
    # the loop ran from its START to its STOP line (loop s, the lines' first field); how long
    # after the clock's start it began is the machine's business (≈ 2.5 s of loop time here)
    ran = float(v.log.lines("STOP")[0].split()[0]) - float(v.log.lines("START")[0].split()[0])
    assert ran >= 18.0, v.log.lines()
    _assert_paced_at_0_4_s(v.loop_stats(), ran)


def test_a_scheduled_leak_reaches_the_status_byte_at_once():
    clock = ScaledClock(K)
    veh_link, stn_link = memory_link_pair(clock=clock.now, sleep=clock.sleep)
    cfg = defaults().with_values({"vehicle": {"time_scale": K}, "plant": {"leak_battery_at": 2.0}})
    v = Vehicle(cfg, veh_link, clock=clock)  # backend built from [plant]
    stn, status = _station(stn_link, clock, [0x00])
    v.start()
    try:
        _run_until(stn, clock, 6.0, cond=lambda: 0x08 in status)
    finally:
        v.stop()
    assert status and status[0] & 0x08  # sent unasked, the cycle it appeared
    assert v.status_byte() & 0x08
    assert any("LEAK" in ln and "battery box" in ln for ln in v.log.lines())


def test_a_time_scaled_vehicle_refuses_a_memory_link_on_another_clock():
    veh_link, _ = memory_link_pair()
    cfg = defaults().with_values({"vehicle": {"time_scale": 10.0}})
    with pytest.raises(ValueError, match="needs the link on its clock"):
        Vehicle(cfg, veh_link, SimBackend(astro_core.Plant(seed=0)))


def test_the_loop_runs_at_200_hz():
    # GIVEN a 5 ms period in real time (K = 1) with the simulator, no station
    cfg = defaults().with_values({"vehicle": {"period": 0.005, "time_scale": 1.0}})
    v = Vehicle(cfg, None, SimBackend(astro_core.Plant(seed=0)))
    v.run(max_cycles=100)
    r = v.loop_stats()
    # THEN 100 cycles on a 5 ms grid (a loaded machine may make a few late, never drift)
    assert r.cycles == 100
    assert r.mean_period == pytest.approx(0.005, rel=0.2)
    assert r.skipped <= 10


class Recorder:
    def __init__(self, clock):
        self.clock = clock
        self.writes = []

    def write(self, data):
        self.writes.append((self.clock(), bytes(data)))

    def read_available(self):
        return b""

    def wait(self, timeout):
        pass

    def close(self):
        pass


def test_paced_link_releases_bytes_no_faster_than_the_line():
    t = [0.0]
    inner = Recorder(lambda: t[0])
    link = PacedLink(inner, baudrate=9600, bits=11, clock=lambda: t[0])
    link.write(b"x" * 100)  # 100 bytes = 114.6 ms at 9600 8O1
    sent = sum(len(d) for _, d in inner.writes)
    assert sent <= 1
    t[0] = 0.05
    link.read_available()
    sent = sum(len(d) for _, d in inner.writes)
    assert 42 <= sent <= 45  # 0.05 s / 1.146 ms
    t[0] = 1.0
    link.wait(0.0)
    assert sum(len(d) for _, d in inner.writes) == 100 and link.queued_bytes == 0
    assert b"".join(d for _, d in inner.writes) == b"x" * 100


def test_an_in_process_vehicle_keeps_a_command_the_station_wrote_in_two_pieces_50_ms_apart():
    # GIVEN a vehicle at time scale 10 on a memory link, on a fake wall clock (nothing sleeps)
    wall = [0.0]
    clock = ScaledClock(10.0, monotonic=lambda: wall[0],
                        sleep=lambda dt: wall.__setitem__(0, wall[0] + dt))
    veh_link, stn_link = memory_link_pair(clock=clock.now, sleep=clock.sleep)
    cfg = defaults().with_values({"vehicle": {"time_scale": 10.0}})
    v = Vehicle(cfg, veh_link, SimBackend(astro_core.Plant(seed=0)), clock=clock, log=EventLog())
    # WHEN the in-process station's link thread writes the first bytes of RXEULER (-30, 45),
    # then stalls 50 ms of wall time (its UI held the GIL; 0.5 loop s) before the rest, and
    # the vehicle reads the line meanwhile and finds it silent
    frame = v.endpoint.recv_table["RXEULER"].encode(Euler(-30, 45))
    stn_link.write(frame[:2])
    wall[0] += 0.001
    v.endpoint.poll()
    wall[0] += 0.05
    v.endpoint.poll()
    stn_link.write(frame[2:])
    wall[0] += 0.001
    v.endpoint.poll()
    # THEN the vehicle read the command whole: the line's timeout is 0.1 s of wall time, so
    # a 50 ms stall of the station's thread cuts nothing
    assert v.euler == (-30, 45)
    assert (v.endpoint.stats.dropped, v.endpoint.stats.bad) == (0, 0)
