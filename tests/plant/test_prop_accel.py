"""The prop's rate cap (`prop_accel_max`, thrusters.rs): off by default, bit for bit; when set
it slows a full reversal more than a small trim."""

import astro_core

from .conftest import BALANCED

ROLL_PLUS = [0, 0, 0, 0, 15, -15, -15, 15]  # Table 2.1.1 +roll
ROLL_MINUS = [-m for m in ROLL_PLUS]


def _roll_rate_after_reversal(params, settle_s=3.0, after_s=0.5):
    p = astro_core.Plant(seed=3, params={**BALANCED, **params})
    p.step(ROLL_MINUS, settle_s)
    w0 = p.truth().omega[0]
    p.step(ROLL_PLUS, after_s)
    return p.truth().omega[0] - w0


def test_given_default_cap_then_readings_equal_a_never_binding_cap():
    a = astro_core.Plant(seed=5)
    b = astro_core.Plant(seed=5, params={"prop_accel_max": 1000.0})
    for motors in (ROLL_PLUS, [3, -7, 15, -15, 0, 1, -1, 9], ROLL_MINUS):
        ra, rb = a.step(motors, 0.4), b.step(motors, 0.4)
        assert (ra.gauges, ra.gyros) == (rb.gauges, rb.gyros)
    ta, tb = a.truth(), b.truth()
    for name in ("roll", "pitch", "yaw", "depth", "omega", "velocity", "position"):
        assert getattr(ta, name) == getattr(tb, name), name
    assert astro_core.Plant().params()["prop_accel_max"] == 1000.0


def test_given_tight_cap_then_a_reversal_turns_the_vehicle_less_at_first():
    free = _roll_rate_after_reversal({})
    capped = _roll_rate_after_reversal({"prop_accel_max": 1.0})
    assert free > 0 and capped < free
