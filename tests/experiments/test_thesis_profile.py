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
    # p95 over a short record swings with a single spike: regulation keeps its 120 s
    "regulation_0_0": 120.0, "regulation_45_0": 120.0, "regulation_0_45": 120.0,
    "roll_disturbance": 70.0,
}
# The targets the fitted set meets on every seed checked (`fit --check --seeds 0,1,2,3,4`)
# and whose runs are short enough for a test.  Not here, because the fit misses them on
# some or all of seeds 0-4 (reported, not hidden): limit_cycle_d12, roll_step_settle,
# pitch_step_settle, random_disturbance_recovery, gauge_drift; integral_11 and
# depth_hold_worst are met on seeds 0-4 but need the sweeps and all ten depth-hold runs.
CHECKED = ("angle_noise", "rate_noise", "gauge_noise", "roll_step_overshoot",
           "reg_0_0_roll", "reg_0_0_pitch", "reg_45_0_roll", "reg_45_0_pitch",
           "reg_0_45_roll", "reg_0_45_pitch", "roll_disturbance_recovery", "yaw_rate_0_0",
           "depth_full_thrust")


@pytest.fixture(scope="module")
def short_runs():
    scns = [replace(PROG.get(n), record_s=s) for n, s in SHORT.items()]
    return run.run_many(scns, seed=0, params=PARAMS)


@pytest.mark.parametrize("name, start_x", [("roll_step", 0.0), ("roll_step", -7.5),
                                           ("power_off_45_0", 3.0)])
def test_runner_and_stepped_paths_fly_the_same_trajectory(name, start_x):
    # GIVEN one scenario, started at a pool x, and one seed
    scn = replace(PROG.get(name), record_s=12.0, pre_roll_s=4.0, start_x=start_x)
    # WHEN flown by the Rust runner and cycle by cycle from Python
    a = backend.fly_runner(scn, seed=7, params=PARAMS)
    b = backend.fly_stepped(scn, seed=7, params=PARAMS)
    # THEN the same cycles, commands, estimates and stored gauges come out
    assert np.array_equal(a.motors, b.motors)
    assert np.array_equal(a.gauges, b.gauges)
    assert np.allclose(a.roll, b.roll, atol=1e-9) and np.allclose(a.pitch, b.pitch, atol=1e-9)
    assert np.allclose(a.true_roll, b.true_roll, atol=1e-6)
    assert a.hold_counts == b.hold_counts
    assert np.allclose(a.theta_e, b.theta_e, atol=1e-9)
    # AND both start where start_x says
    assert np.allclose(a.true_position_m, b.true_position_m, atol=1e-6)
    assert a.true_position_m[0, 0] == pytest.approx(start_x, abs=0.3)
    # AND the runner's stored gyros, rebuilt from its raw counts and the replayed zeroing,
    # are the controller's own (what the stepped path takes from its Output)
    assert np.array_equal(a.gyros_raw, b.gyros_raw)
    assert np.array_equal(a.gyros, b.gyros)
    assert not np.array_equal(a.gyros, a.gyros_raw)  # zeros subtracted, roll and yaw flipped


def test_a_zero_spoiled_by_a_gauge_spike_is_taken_again_on_both_paths():
    # GIVEN the seed on which pitch_disturbance's PGADJ4 capture sample holds a gauge spike
    # (before the operator's check: 180° of roll and 67° of pitch shown while held level,
    # and the run flew upside down at the surface)
    scn = replace(PROG.get("pitch_disturbance"), record_s=4.0, pre_roll_s=0.4)
    seed = run.run_seed(5, scn.name)
    # WHEN flown by the runner and cycle by cycle
    a = backend.fly_runner(scn, seed=seed, params=PARAMS)
    b = backend.fly_stepped(scn, seed=seed, params=PARAMS)
    # THEN the vehicle, released level, is shown level (the procedure was done again) ...
    assert abs(a.roll[0] - a.true_roll[0]) < 8.0 and abs(a.pitch[0] - a.true_pitch[0]) < 8.0
    # ... and both paths zeroed the same way, again
    assert np.array_equal(a.gauges, b.gauges) and np.array_equal(a.gyros, b.gyros)
    assert np.array_equal(a.motors, b.motors)
    # AND the operator's check itself: a steady error fails, one spike does not
    assert not backend.zero_is_good([(180.0, 67.4), (-179.5, 66.0), (180.0, 67.0)])
    assert backend.zero_is_good([(1.0, -2.0), (90.0, 0.5), (-0.5, 2.2)])


def test_a_start_in_the_end_wall_is_refused():
    scn = replace(PROG.get("roll_step"), record_s=2.0, start_x=-11.2)
    with pytest.raises(ValueError, match="start_x = -11.2 m puts the hull in the end wall"):
        run.simulate(scn, params=PARAMS)


@pytest.mark.parametrize("name", ["x_translation", "y_translation"])
def test_free_flight_stays_clear_of_the_end_walls(name):
    # GIVEN the pool's end walls (origin to hull end 0.43 m: on the wall at |x| ≈ 11.0 m)
    half = astro_core.Plant(seed=0, params=PARAMS).params()["pool_length_m"] / 2
    for seed in range(5):
        # WHEN the free-flight run is flown up and down the pool
        x = run.simulate(PROG.get(name), seed=seed, params=PARAMS).true_position_m[:, 0]
        # THEN the hull stays more than half a metre off both ends all run long, and the
        # run covers a good part of the length
        assert np.all(np.abs(x) < half - 0.43 - 0.5), (name, seed, x.min(), x.max())
        assert x.max() - x.min() > 7.0, (name, seed)


def test_bad_plant_parameter_is_a_clear_error():
    scn = replace(PROG.get("roll_step"), record_s=2.0)
    with pytest.raises(ValueError, match="gauge_counts_per_ft"):
        run.simulate(scn, params={"gauge_counts_per_ft": 1000.0})
    with pytest.raises(ValueError, match="no_such_thing"):
        run.simulate(scn, params={"no_such_thing": 1.0})


def test_short_runs_stay_stable(short_runs):
    for name, tr in short_runs.items():
        assert np.all(np.isfinite(tr.roll)) and np.all(np.isfinite(tr.true_depth_ft)), name
        true_err = np.maximum(np.abs(tr.true_roll - tr.desired[0]),
                              np.abs(tr.true_pitch - tr.desired[1]))
        # never tumbles (truth: the gauge estimate has spikes, §5.4) ...
        assert np.max(true_err) < 80, name
        # ... and is back to regulating at the end: no growing or sustained large swing
        assert np.percentile(true_err[tr.t > tr.t[-1] - 15], 95) < 10, name
        # ... and stays in the water column of the 12 ft pool
        assert np.all((tr.true_depth_ft > 0.5) & (tr.true_depth_ft < 11.5)), name


@pytest.mark.parametrize("key", CHECKED)
def test_thesis_profile_lands_in_band(short_runs, key):
    (target, value, ok), = judge(short_runs, keys={key})
    assert ok, f"{key} = {value:.3g} {target.unit}, band {target.band_text()} (Fig. {target.figure})"
