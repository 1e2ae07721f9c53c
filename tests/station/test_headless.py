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
