"""Sensor models (thesis §2.2, §5.4; SPEC §2): scale, sign conventions, statistics."""

import astro_core
import numpy as np
import pytest

QUIET = {"gauge_noise_common": 0.0, "gauge_noise_indep": 0.0, "gauge_spike_prob": 0.0,
         "gauge_drift_rate": 0.0, "gyro_noise": 0.0, "gyro_zero_error": 0.0,
         "gyro_drift_rate": 0.0, "gyro_scale_error": 0.0}


def test_given_one_foot_deeper_then_each_gauge_gains_counts_per_foot(balanced):
    plant = astro_core.Plant(seed=0, params={**balanced, **QUIET})
    plant.set_pose(depth=4.0)
    a = plant.sample().gauges
    plant.set_pose(depth=5.0)
    b = plant.sample().gauges
    assert [y - x for x, y in zip(a, b)] == [14] * 4


def test_given_vehicle_out_of_water_then_gauges_read_their_offsets(balanced):
    plant = astro_core.Plant(seed=0, params={**balanced, **QUIET})
    plant.set_pose(depth=-3.0)
    assert plant.sample().gauges == (2048, 2051, 2046, 2050)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_given_body_rate_then_gyro_counts_follow_rdatod_signs(axis, balanced):
    plant = astro_core.Plant(seed=0, params={**balanced, **QUIET})
    w = [0.0, 0.0, 0.0]
    w[axis] = 10.0
    plant.set_velocity(omega=w)
    g = plant.sample().gyros
    # RdAtoD flips roll and yaw (0xFFF − count): raw roll/yaw fall, raw pitch rises.
    expect = 2048 + (-1 if axis in (0, 2) else 1) * round(10.0 * 22.876)
    assert g[axis] == expect
    assert all(g[k] == 2048 for k in range(3) if k != axis)


def test_given_saturating_rate_then_gyro_clips_at_90_deg_s(balanced):
    plant = astro_core.Plant(seed=0, params={**balanced, **QUIET})
    plant.set_velocity(omega=(200.0, -200.0, 80.0))
    g = plant.sample().gyros
    # ±90 °/s is ±2059 counts: past the 12-bit range, so a saturated gyro pins at 0 or 4095
    assert g[0] == 0 and g[1] == 0
    assert g[2] == 2048 - round(80 * 22.876)  # 80 °/s still reads true


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_given_thesis_controller_d_term_then_it_opposes_the_measured_rate(axis, balanced):
    # The convention that matters: FDerFdBk on our counts must damp the motion.
    plant = astro_core.Plant(seed=0, params={**balanced, **QUIET})
    w = [0.0, 0.0, 0.0]
    w[axis] = 15.0
    plant.set_velocity(omega=w)
    r = plant.sample()
    ctl = astro_core.Controller()
    ctl.set_panel(0xA0)  # power + D
    out = ctl.step(list(r.gauges), list(r.gyros))
    assert out.deriv[axis] < 0


def test_given_d_only_closed_loop_then_spin_dies_faster_than_free(balanced):
    def final_rate(panel):
        sc = {"duration": 6.0, "panel": panel, "zero_first": False, "params": balanced,
              "control_period": 0.4}
        # start spinning about x (set by a short diver push before t=0 is not possible;
        # use a push in the first cycle instead)
        sc["pushes"] = [{"t": 0.0, "duration": 0.8, "torque": [60.0, 0.0, 0.0]}]
        r = astro_core.run_closed_loop(sc, seed=1)
        return abs(r["omega"][-1, 0]), r

    free, _ = final_rate(0x00)
    damped, r = final_rate(0xA0)
    assert damped < 0.5 * free
    assert r["deriv"][:, 0].min() < 0


def test_given_noise_then_gyro_zero_differs_between_seeds_and_drifts():
    def zero(seed):
        plant = astro_core.Plant(seed=seed)
        plant.hold(0.0, 1e6)
        ys = [plant.step([0] * 8, 0.4).gyros for _ in range(1500)]
        y = np.array(ys, float)
        return y[:200].mean(0), y[-200:].mean(0)

    a0, a1 = zero(1)
    b0, _ = zero(2)
    assert np.abs(a0 - b0).max() > 1.0  # each unit starts with its own zero error
    assert np.abs(a1 - a0).max() > 1.0  # and the zero wanders over 10 minutes


def test_given_leak_scheduled_then_status_bit_sets_and_vehicle_gets_heavier(balanced):
    plant = astro_core.Plant(seed=0, params=balanced)
    plant.leak(2.0, "battery")
    plant.advance([0] * 8, 1.0)
    assert plant.leak_bits() == 0
    plant.advance([0] * 8, 30.0)
    assert plant.leak_bits() == 0x08
    assert plant.truth().depth > 6.05
