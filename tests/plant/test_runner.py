"""Closed-loop runner: plant + the Rust thesis controller on scenarios (first-pass
behaviour; the SPEC §5 fit belongs to the experiments issue)."""

import astro_core
import numpy as np


def run(**kw):
    return astro_core.run_closed_loop(kw, seed=kw.pop("seed", 1))


def test_given_45_roll_step_then_it_gets_there_and_holds_roughly():
    r = run(duration=60.0, euler=[45, 0])
    late = r["roll"][r["t"] > 20]
    assert abs(np.median(late) - 45) < 5
    assert np.percentile(np.abs(late - 45), 95) < 10
    assert r["roll"].max() > 45  # it overshoots (Fig. 5.2.2)


def test_given_depth_control_then_depth_holds_and_without_it_it_wanders():
    held = run(duration=45.0, euler=[45, 0])
    # the hold is on the gauge counts (truncated to whole thruster levels): the vehicle wanders
    # within a band about its held depth (§5.3 "±0.5 ft most of the time"); the SPEC band
    # itself is judged over the whole programme in tests/experiments
    assert np.abs(held["depth"] - np.median(held["depth"])).max() < 1.0
    pd = run(duration=45.0, euler=[45, 0], panel=0xE0, gains={"p": [9, 9, 9], "d": [7, 7, 7]})
    # §5.1: without depth control it heads for the bottom or the surface
    assert np.abs(pd["depth"] - pd["depth"][0]).max() > 2.0


def test_given_power_off_then_no_motor_runs():
    r = run(duration=10.0, panel=0x60)
    assert not r["motors"].any()


def test_given_gain_schedule_then_partial_updates_keep_the_rest():
    r = run(duration=2.0, gains=[[0.0, {"p": [0, 0, 0]}], [1.0, {"d": [0, 0, 0]}]], euler=[30, 0])
    assert not r["prop"].any()  # P zeroed from t = 0
    assert not r["deriv"][r["t"] >= 1.0].any()


def test_given_zero_first_then_estimate_matches_truth_at_rest():
    r = run(duration=20.0, panel=0x00, holds=[{"t": 0, "duration": 30}])
    assert abs(np.mean(r["est_roll"] - r["roll"])) < 2.0
    assert abs(np.mean(r["est_pitch"] - r["pitch"])) < 2.0


def test_given_50_hz_control_then_it_runs_and_regulates():
    r = run(duration=30.0, control_period=0.02, tsample=0.02, euler=[0, 0])
    assert r["t"].shape == (1500,)
    assert np.percentile(np.abs(r["roll"][r["t"] > 10]), 95) < 10


def test_given_roll_push_then_controller_brings_it_back():
    r = run(duration=60.0, pushes=[{"t": 30.0, "duration": 1.0, "torque": [30.0, 0, 0]}])
    during = r["roll"][(r["t"] > 30) & (r["t"] < 34)]
    assert np.abs(during).max() > 10
    assert np.percentile(np.abs(r["roll"][r["t"] > 50]), 95) < 10


def test_given_leak_then_status_recorded_from_its_time():
    r = run(duration=10.0, leaks=[{"t": 4.0, "box": "control"}])
    assert not r["leaks"][r["t"] < 3.9].any() and (r["leaks"][r["t"] > 4.5] == 0x04).all()
