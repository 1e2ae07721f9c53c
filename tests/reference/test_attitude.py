"""Known answers for RdAtoD: roll and pitch from the gauges, Eq. (5)-(6), worked from the
SPEC §2 geometry (conftest.gauge_counts), not from the implementation."""

import pytest

REST = [2048, 2048, 2048]
# Synthesised counts are whole numbers; with C·L = 1050 counts that moves an angle by at
# most ~0.06°, plus ~0.05° from the listing's truncating long averages.
TOL_DEG = 0.15


def test_level_vehicle_reads_zero(impl, counts):
    """GIVEN a level vehicle WHEN one cycle runs (power off) THEN roll = pitch = 0 exactly."""
    g = counts(0, 0)
    assert g[0] == g[1] and g[3] - g[2] == 1050  # g4 below g3 by C·L when level
    out = impl.step(impl.Controller(), gauges=g, gyros=REST)
    assert out.roll == 0.0
    assert out.pitch == 0.0


@pytest.mark.parametrize(
    "roll,pitch",
    [(30, 0), (-30, 0), (0, 30), (0, -30), (45, 45), (-45, 45), (150, -20), (-120, 10)],
)
def test_pose_from_gauges(impl, counts, roll, pitch):
    """GIVEN gauge counts of a vehicle at (roll, pitch) WHEN a cycle runs THEN the listing's
    angles (degrees, computed with pi = 3.14159) match the pose."""
    out = impl.Controller().step(counts(roll, pitch, depth_ft=0.5), REST)
    assert out.roll == pytest.approx(roll, abs=TOL_DEG)
    assert out.pitch == pytest.approx(pitch, abs=TOL_DEG)


@pytest.mark.parametrize("roll", [90, -90, 85, -95])
@pytest.mark.parametrize("pitch", [30, -30])
def test_80_to_100_degree_branch(impl, counts, roll, pitch):
    """GIVEN a roll within 80°..100° (either sign), where Δp34 ≈ 0 WHEN a cycle runs THEN
    pitch is still right: Eq. (6) takes Δp12/sin γ there (at 90° Δp34/cos γ would give
    atan2(−Δpq, 0) = ±90°)."""
    g = counts(roll, pitch)
    out = impl.Controller().step(g, REST)
    assert out.roll == pytest.approx(roll, abs=TOL_DEG)
    assert out.pitch == pytest.approx(pitch, abs=TOL_DEG)


def test_adjusted_gauges_reported(impl):
    """GIVEN no zero adjusts WHEN a cycle runs THEN pgauge are the raw counts and a raw gyro
    at 2048 reads 2047 on the flipped roll and yaw channels (4095 − 2048)."""
    out = impl.Controller().step([100, 200, 300, 400], [2048, 2048, 2048])
    assert tuple(out.pgauge) == (100, 200, 300, 400)
    assert tuple(out.gyros) == (2047, 2048, 2047)


def test_theta_of_is_exact_near_zero_and_a_half_turn_where_acos_is_not():
    # GIVEN rotation angles a few µrad from 0 and from π, as cos θ and the skew part 2 sin θ·k
    import math

    from astro.reference.angle_axis import theta_of

    for th in (2e-6, 7e-7, math.pi - 2e-6, math.pi - 7e-7):
        c, skew = math.cos(th), (2 * math.sin(th), 0.0, 0.0)
        # WHEN θe is taken THEN it is θ to 1e-15 rad, where acos of the rounded cosine is
        # 2e-11..4e-11 rad (1e-9..2e-9°) off
        assert abs(theta_of(c, skew) - th) < 1e-15
        assert abs(math.acos(c) - th) > 1e-11
