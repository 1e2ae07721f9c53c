"""The plant clock keeps the time flown (no rounding builds up over sub-steps), and every
scheduled event (leaks, pushes, jets, holds, the runner's schedules) takes effect at the
first physics step at or after its time, with or without the §4.0 zeroing first."""

import math

import astro_core
import pytest

OFF = [0] * 8


def test_given_fresh_plant_when_advanced_2_s_then_time_is_2_and_a_leak_due_at_2_shows():
    # GIVEN a fresh plant with the camera box leaking from t = 2 s
    p = astro_core.Plant()
    p.leak(2.0, "camera")
    # WHEN flown 2 s in one call
    p.advance(OFF, 2.0)
    # THEN the clock reads 2.0 exactly and the camera bit is set
    assert p.time == 2.0
    assert p.truth().t == 2.0
    assert p.leak_bits() == 0x02


@pytest.mark.parametrize("dt, n, want", [(0.4, 10, 4.0), (0.02, 50, 1.0), (0.001, 2000, 2.0), (0.3, 7, 2.1)])
def test_given_repeated_advances_then_the_clock_is_their_sum_to_an_ulp(dt, n, want):
    # GIVEN a fresh plant
    p = astro_core.Plant()
    # WHEN flown n times dt
    for _ in range(n):
        p.advance(OFF, dt)
    # THEN the clock is n × dt to within one ulp (no drift from the sub-steps)
    assert abs(p.time - want) <= math.ulp(want), repr(p.time)


def test_given_an_hour_in_one_call_then_the_clock_reads_3600():
    # GIVEN a fresh plant WHEN flown 3600 s (3.6 million sub-steps) in one call
    p = astro_core.Plant()
    p.advance(OFF, 3600.0)
    # THEN the clock reads 3600.0, not 3600.000000274667
    assert p.time == 3600.0


def test_given_push_due_at_a_call_boundary_then_it_acts_from_the_first_step_at_that_time(balanced):
    # GIVEN a balanced, neutral plant at rest and a roll torque from t = 2 s
    p = astro_core.Plant(seed=1, params=balanced)
    p.push(2.0, 1.0, torque=(50.0, 0.0, 0.0))
    p.advance(OFF, 2.0)
    # WHEN flown the next physics step
    assert p.truth().omega[0] == 0.0
    p.advance(OFF, 0.001)
    # THEN the torque acted during that step (it did not wait a step)
    assert p.truth().omega[0] > 0.0


def test_given_jet_due_at_a_call_boundary_then_it_acts_from_the_first_step_at_that_time(balanced):
    # GIVEN a balanced, neutral plant at rest and a jet at it from t = 2 s
    p = astro_core.Plant(seed=1, params=balanced)
    t = p.truth()
    x, y, z = t.position
    p.jet((x - 1.0, y, z), (1.0, 0.0, 0.0), 50.0, t_start=2.0)
    p.advance(OFF, 2.0)
    assert abs(p.truth().velocity[0]) < 1e-12
    # WHEN flown the next physics step THEN the jet pushed it along +x
    p.advance(OFF, 0.001)
    assert p.truth().velocity[0] > 1e-9


def test_given_hold_ending_at_a_call_boundary_then_it_is_over_at_that_time():
    # GIVEN a 2 s hold from t = 0
    p = astro_core.Plant()
    p.hold(0.0, 2.0, roll=0.0, pitch=0.0)
    p.advance(OFF, 1.0)
    assert p.holding
    # WHEN flown to t = 2 s THEN the hold is over
    p.advance(OFF, 1.0)
    assert not p.holding


@pytest.mark.parametrize("zero_first", [False, True])
def test_given_leaks_due_on_cycle_boundaries_then_the_row_at_that_time_shows_them(zero_first):
    # GIVEN leaks due at 1.2 s (battery) and 2.0 s (camera), on the 0.4 s cycles' t_k
    s = {"duration": 3.2, "zero_first": zero_first, "leaks": [{"t": 2.0, "box": "camera"}, {"t": 1.2, "box": "battery"}]}
    # WHEN run, with or without the zeroing first
    r = astro_core.run_closed_loop(s, seed=0)
    # THEN each bit is first in the row sampled at its time (t = 1.2, then 2.0)
    assert r["t"].tolist() == pytest.approx([0.0, 0.4, 0.8, 1.2, 1.6, 2.0, 2.4, 2.8])
    assert r["leaks"].tolist() == [0, 0, 0, 8, 8, 10, 10, 10]
