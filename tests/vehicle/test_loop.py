"""Loop timing: scaled clock, absolute deadlines, skipped slots, statistics (fake wall clock)."""

import pytest

from astro.vehicle.loop import FixedRateLoop, LoopStats, ScaledClock


class FakeWall:
    """A wall clock that only moves when someone sleeps (or work() is charged)."""

    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t

    def sleep(self, dt):
        self.t += max(dt, 0.0)


def test_scaled_clock_runs_k_times_faster():
    wall = FakeWall()
    clock = ScaledClock(10.0, monotonic=wall, sleep=wall.sleep)
    wall.t += 0.5
    assert clock.now() == pytest.approx(5.0)
    assert clock.wall() == pytest.approx(0.5)
    clock.sleep(2.0)  # two loop seconds take 0.2 wall seconds
    assert wall.t == pytest.approx(100.7)
    assert clock.to_wall(0.4) == pytest.approx(0.04)


@pytest.mark.parametrize("bad", [0, -1, float("nan"), float("inf")])
def test_scaled_clock_refuses_a_bad_scale(bad):
    with pytest.raises(ValueError, match="time scale"):
        ScaledClock(bad)


def test_cycles_start_on_absolute_deadlines_without_drift():
    # GIVEN a 0.4 s loop at 10x whose cycles each take 3 ms of wall time
    wall = FakeWall()
    clock = ScaledClock(10.0, monotonic=wall, sleep=wall.sleep)
    starts = []

    def cycle(t):
        starts.append(t)
        wall.t += 0.003

    loop = FixedRateLoop(0.4, clock, cycle)
    # WHEN it runs 50 cycles
    loop.run(max_cycles=50)
    # THEN every cycle starts at t0 + n*0.4 (no accumulated drift from the work)
    assert starts == pytest.approx([n * 0.4 for n in range(50)], abs=1e-9)
    r = loop.stats.report()
    assert r.cycles == 50
    assert r.mean_period == pytest.approx(0.4, abs=1e-9)
    assert r.max_late_ms == pytest.approx(0.0, abs=1e-6)
    assert r.mean_work_ms == pytest.approx(3.0)
    assert r.skipped == 0


def test_a_long_cycle_skips_missed_slots_instead_of_bursting():
    wall = FakeWall()
    clock = ScaledClock(1.0, monotonic=wall, sleep=wall.sleep)
    starts = []

    def cycle(t):
        starts.append(t)
        if len(starts) == 3:
            wall.t += 1.0  # one cycle stalls for 2.5 periods

    loop = FixedRateLoop(0.4, clock, cycle)
    loop.run(max_cycles=5)
    # the stalled cycle (t=0.8) ends at 1.8: slot 1.2 is skipped, one late cycle runs at once
    # (for slot 1.6), then the grid resumes at 2.0 — no burst of back-to-back catch-up cycles
    assert starts[3] == pytest.approx(1.8)
    assert starts[4] == pytest.approx(2.0)
    assert loop.stats.report().skipped == 1


def test_idle_gets_the_wall_time_left_and_an_early_wake_runs_between_cycles():
    wall = FakeWall()
    clock = ScaledClock(10.0, monotonic=wall, sleep=wall.sleep)
    timeouts, woke = [], []
    wake = {"at": 0.5}

    def idle(timeout):
        timeouts.append(timeout)
        wall.t += timeout

    def on_wake(t):
        woke.append(t)
        wake["at"] = None

    loop = FixedRateLoop(0.4, clock, lambda t: None, idle=idle, wake_at=lambda: wake["at"],
                         on_wake=on_wake)
    loop.run(max_cycles=3)
    # first idle: 0.4 loop s = 0.04 wall s to the next deadline
    assert timeouts[0] == pytest.approx(0.04)
    # the wake at 0.5 (between the 0.4 and 0.8 deadlines) ran at 0.5, not at 0.8
    assert woke == [pytest.approx(0.5)]


def test_stats_report_period_spread_and_line():
    s = LoopStats(0.4)
    for i, t in enumerate([0.0, 0.41, 0.80, 1.2]):
        s.record(t, late_wall=0.001 * i, work_wall=0.002)
    r = s.report()
    assert r.cycles == 4
    assert r.mean_period == pytest.approx(0.4)
    assert r.min_period == pytest.approx(0.39) and r.max_period == pytest.approx(0.41)
    assert r.std_period > 0
    assert r.max_late_ms == pytest.approx(3.0)
    line = r.line()
    assert "cycles=4" in line and "skipped=0" in line


def test_loop_refuses_a_bad_period():
    with pytest.raises(ValueError, match="period"):
        FixedRateLoop(0.0, ScaledClock(), lambda t: None)


@pytest.mark.parametrize("duration,starts", [
    (0.1, [0.0]),
    (0.5, [0.0, 0.4]),
    (0.8, [0.0, 0.4]),
    (2.5, [0.0, 0.4, 0.8, 1.2, 1.6, 2.0, 2.4]),
])
def test_a_duration_stops_the_loop_at_its_end_not_at_the_next_deadline(duration, starts):
    # GIVEN a 0.4 s loop at 1x on a wall clock that only moves when the loop sleeps
    wall = FakeWall()
    clock = ScaledClock(1.0, monotonic=wall, sleep=wall.sleep)
    seen = []
    loop = FixedRateLoop(0.4, clock, seen.append)
    # WHEN it runs for `duration` loop seconds (astro-vehicle --duration)
    loop.run(duration=duration)
    # THEN the cycles that start before the end ran, and it returned at the end itself,
    # not up to a period later at the next deadline
    assert seen == pytest.approx(starts, abs=1e-9)
    assert clock.now() == pytest.approx(duration, abs=1e-9)
