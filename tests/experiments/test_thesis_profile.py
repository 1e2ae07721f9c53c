"""Short versions of the chapter 5 scenarios on astro_core's own plant, with the committed
fitted parameters: the thesis profile stays stable and inside its SPEC §5 bands.

The full programme (sweeps, 120 s records, every target) is `astro-experiments`, not a
test; these runs are shortened where the band does not depend on length."""

from dataclasses import replace

import numpy as np
import pytest

from astro.experiments import backend, run, scenarios
from astro.experiments.judge import judge

astro_core = pytest.importorskip("astro_core")
if not hasattr(astro_core, "run_closed_loop"):  # pragma: no cover - stale extension
    pytest.fail("astro_core lacks run_closed_loop: rebuild with `maturin develop --release`")

PROG = scenarios.load()
PARAMS, _ = run.resolve_params(None)

# Shortened records (s) for the runs the checked targets need.
SHORT = {
    "power_off_0_0": 60.0, "power_off_45_0": 60.0, "power_off_0_45": 60.0,
    "roll_step": 40.0, "pitch_step": 40.0,
    "regulation_0_0": 60.0, "regulation_45_0": 60.0, "regulation_0_45": 60.0,
    "roll_disturbance": 70.0,
}
CHECKED = ("angle_noise", "rate_noise", "gauge_noise", "roll_step_settle",
           "roll_step_overshoot", "pitch_step_settle", "reg_0_0_roll", "reg_0_0_pitch",
           "reg_45_0_roll", "reg_45_0_pitch", "reg_0_45_roll", "reg_0_45_pitch",
           "roll_disturbance_recovery", "yaw_rate_0_0", "depth_full_thrust")


@pytest.fixture(scope="module")
def short_runs():
    scns = [replace(PROG.get(n), record_s=s) for n, s in SHORT.items()]
    return run.run_many(scns, seed=0, params=PARAMS)


def test_runner_and_stepped_paths_fly_the_same_trajectory():
    # GIVEN one scenario and one seed
    scn = replace(PROG.get("roll_step"), record_s=12.0, pre_roll_s=4.0)
    # WHEN flown by the Rust runner and cycle by cycle from Python
    a = backend.fly_runner(scn, seed=7, params=PARAMS)
    b = backend.fly_stepped(scn, seed=7, params=PARAMS)
    # THEN the same cycles, commands, estimates and stored gauges come out
    assert np.array_equal(a.motors, b.motors)
    assert np.array_equal(a.gauges, b.gauges)
    assert np.allclose(a.roll, b.roll, atol=1e-9) and np.allclose(a.pitch, b.pitch, atol=1e-9)
    assert np.allclose(a.true_roll, b.true_roll, atol=1e-6)
    assert a.hold_counts == b.hold_counts


def test_bad_plant_parameter_is_a_clear_error():
    scn = replace(PROG.get("roll_step"), record_s=2.0)
    with pytest.raises(ValueError, match="gauge_counts_per_ft"):
        run.simulate(scn, params={"gauge_counts_per_ft": 1000.0})
    with pytest.raises(ValueError, match="no_such_thing"):
        run.simulate(scn, params={"no_such_thing": 1.0})


def test_short_runs_stay_stable(short_runs):
    for name, tr in short_runs.items():
        assert np.all(np.isfinite(tr.roll)) and np.all(np.isfinite(tr.true_depth_ft)), name
        # never tumbles: within 60° of the desired attitude throughout
        assert np.max(np.abs(tr.err_roll)) < 60 and np.max(np.abs(tr.err_pitch)) < 60, name
        # and stays in the water column of the 12 ft pool
        assert np.all((tr.true_depth_ft > 0.5) & (tr.true_depth_ft < 11.5)), name


@pytest.mark.parametrize("key", CHECKED)
def test_thesis_profile_lands_in_band(short_runs, key):
    (target, value, ok), = judge(short_runs, keys={key})
    assert ok, f"{key} = {value:.3g} {target.unit}, band {target.band_text()} (Fig. {target.figure})"
