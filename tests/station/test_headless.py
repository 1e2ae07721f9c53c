"""The headless runner's timing: telemetry on a fixed grid of station time, waits on time."""

import io
import re

import pytest

from astro.pivecs import ManualClock, memory_link_pair
from astro.station.engine import StationEngine
from astro.station.headless import HeadlessRunner
from astro.station.script import parse


@pytest.mark.parametrize("scale", [1.0, 10.0, 100.0])
def test_telemetry_is_on_a_fixed_grid_and_waits_end_on_time_at_any_time_scale(scale):
    # GIVEN a station whose clock runs `scale` × wall time (a hand-driven clock: the runner's
    # wall-second sleeps advance it by scale × the sleep, so nothing here depends on speed)
    clock = ManualClock()
    _, link = memory_link_pair(clock=clock)
    engine = StationEngine(link, clock=clock, time_scale=scale)
    out = io.StringIO()
    runner = HeadlessRunner(engine, out=out, telemetry_interval=0.5,
                            sleep=lambda wall: clock.advance(wall * scale))
    # WHEN a script waits 10 s, then 5 s
    assert runner.run(parse("wait 10\nwait 5\n")) == 0
    # THEN a telemetry line every 0.5 s of station time, each on the grid k × 0.5 (no drift)
    stamps = [float(t) for t in re.findall(r"^tlm t=(\S+)", out.getvalue(), re.M)]
    assert len(stamps) == 31
    for k, t in enumerate(stamps):
        assert t == pytest.approx(0.5 * k, abs=0.05)
    # AND each wait ends on time (within one poll, not seconds later)
    starts = [float(t) for t in re.findall(r"^cmd t=(\S+)", out.getvalue(), re.M)]
    assert starts == [pytest.approx(0.0, abs=0.05), pytest.approx(10.0, abs=0.05)]
    assert clock() == pytest.approx(15.0, abs=0.05)


def _runner(out, **kw):
    clock = ManualClock()
    _, link = memory_link_pair(clock=clock)
    engine = StationEngine(link, clock=clock)
    return clock, HeadlessRunner(engine, out=out, telemetry_interval=0.5,
                                 sleep=lambda wall: clock.advance(wall), **kw)


class _Broken(io.StringIO):
    def write(self, s):
        raise BrokenPipeError(32, "Broken pipe")


def test_a_script_goes_on_when_its_output_is_lost():
    # GIVEN a runner whose output fails from the first line
    said = []
    clock, runner = _runner(_Broken(), on_output_lost=lambda e, goes_on: said.append(goes_on))
    # WHEN it runs a script of waits
    code = runner.run(parse("wait 3\nwait 2\n"))
    # THEN every step still runs (the clock went the whole 5 s), the loss said once, "goes on"
    assert clock() == pytest.approx(5.0, abs=0.05)
    assert said == [True] and runner.output_lost is not None and runner.output_lost.broken_pipe
    assert code == 0  # the steps did not fail; astro-run makes the lost output exit 1


def test_keeping_the_link_alive_stops_when_the_output_is_lost():
    # GIVEN a runner with no script, its output failing
    said = []
    clock, runner = _runner(_Broken(), on_output_lost=lambda e, goes_on: said.append(goes_on))
    # WHEN it runs  THEN it stops at its next poll (not an hour later), the loss said once
    from astro.station.headless import Stopped

    with pytest.raises(Stopped):
        runner.run(None)
    assert said == [False] and clock() < 1.0


def test_a_stop_request_is_a_flag_acted_on_at_the_next_poll():
    # GIVEN a runner in a long wait
    out = io.StringIO()
    clock, runner = _runner(out)
    from astro.station.headless import Stopped

    # WHEN a signal handler asks it to stop: only the flag is set (nothing written) ...
    runner.request_stop(15)
    assert runner.stop_signal == 15 and out.getvalue() == ""
    # THEN the wait ends at its next poll
    with pytest.raises(Stopped):
        runner.run(parse("wait 100\n"))
    assert clock() < 1.0


def test_the_telemetry_line_says_waiting_not_up_before_the_vehicle_is_heard():
    from astro.station.headless import telemetry_line
    from astro.station.state import StationState

    # GIVEN a station that has heard nothing yet
    s = StationState()
    # WHEN a telemetry line is made THEN the link is waiting, not up
    assert telemetry_line(s, 0.5).endswith(" heard=- link=waiting")
    # AND once a message was heard it is up; once nothing is heard for link_lost_after, LOST
    s.link.last_heard = 0.4
    assert telemetry_line(s, 0.5).endswith(" link=up")
    s.link_lost = True
    assert telemetry_line(s, 3.0).endswith(" link=LOST")
