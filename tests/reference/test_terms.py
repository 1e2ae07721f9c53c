"""Known answers for the controller terms: FPropCtl (angle-axis, 1° window, clamps, C
truncation), FDerFdBk, FIntgrlCtl (esum clamp) and FDepthCtl (Eq. (24))."""

import math

import pytest

POWER, P, D, DEPTH, INTEG = 0x80, 0x40, 0x20, 0x08, 0x04
REST = [2048, 2048, 2048]


def _p_only(impl, desired_roll=0, desired_pitch=0, gains=(8, 8, 8)):
    ctl = impl.Controller()
    ctl.set_gains(p=gains)
    ctl.set_panel(POWER | P)
    ctl.set_euler(roll=desired_roll, pitch=desired_pitch)
    return ctl


def test_pure_roll_error_gives_unit_roll_axis(impl, counts):
    """GIVEN a level vehicle asked for 30° of roll WHEN P runs THEN θe = 30° and
    k = (−1, 0, 0) (Eq. (15): −sin(γd−γc)·2 / 2 sin θe), so prop roll = +24 → clamp 15."""
    out = _p_only(impl, 30).step(counts(0, 0), REST)
    assert out.theta_e == pytest.approx(30.0, abs=1e-6)
    assert out.k[0] == pytest.approx(-1.0, abs=1e-9)
    assert out.k[1] == pytest.approx(0.0, abs=1e-12)
    assert out.k[2] == pytest.approx(0.0, abs=1e-12)
    assert tuple(out.prop) == (15, 0, 0)


@pytest.mark.parametrize("desired,expected", [(11, 8), (-11, -8), (60, 15), (-60, -15)])
def test_prop_truncates_toward_zero_and_clamps(impl, counts, desired, expected):
    """GIVEN a level vehicle and gain 8 WHEN P runs for a desired roll of ±11° / ±60°
    THEN prop roll = trunc(±11·8/10 = ±8.8) = ±8 (floor would give −9) and ±48 → ±15."""
    out = _p_only(impl, desired).step(counts(0, 0), REST)
    assert out.prop[0] == expected


def test_pitch_error_axis_and_yaw_coupling(impl, counts):
    """GIVEN a vehicle rolled 60° and pitched 40°, asked for (60°, 0°) WHEN P runs THEN
    θe = 40°, k ≈ (0, 0.5, −0.866) (Eq. (15) with γd = γc = 60°: −sin(−40°)(2 cos 60°)/2 sin 40°
    and sin(−40°)(2 sin 60°)/2 sin 40°), so prop = (0, −16 → −15, +27.7 → 15)."""
    out = _p_only(impl, 60, 0).step(counts(60, 40), REST)
    assert out.theta_e == pytest.approx(40.0, abs=0.2)
    assert out.k[1] == pytest.approx(0.5, abs=0.01)
    assert out.k[2] == pytest.approx(-math.sqrt(3) / 2, abs=0.01)
    assert tuple(out.prop) == (0, -15, 15)


def test_one_degree_window_uses_raw_axis(impl, counts):
    """GIVEN a roll error below 1° WHEN P runs THEN sintemp = 1.0 and k[0] is the raw
    r32 − r23 = 2·sin(γc) (≈ 0.02, not a unit vector); GIVEN 3° THEN k[0] ≈ 1 again."""
    inside = _p_only(impl, 0).step(counts(0.6, 0), REST)
    assert 0.0 < inside.theta_e < 1.0
    g = math.radians(inside.roll)
    assert inside.k[0] == pytest.approx(2 * math.sin(g), rel=1e-4)
    assert inside.prop[0] == 0  # −(0.021·0.6)·8/10 truncates to 0
    outside = _p_only(impl, 0).step(counts(3, 0), REST)
    assert outside.theta_e > 1.0
    assert outside.k[0] == pytest.approx(1.0, abs=1e-4)
    assert outside.prop[0] == -2  # −(1·3.0)·8/10 = −2.4


def test_p_off_reports_no_angle_axis(impl, counts):
    """GIVEN P switched off WHEN a cycle runs with a roll error THEN θe, k and prop are zero."""
    ctl = impl.Controller()
    ctl.set_panel(POWER)
    ctl.set_euler(roll=30, pitch=0)
    out = ctl.step(counts(0, 0), REST)
    assert out.theta_e == 0.0 and tuple(out.k) == (0.0, 0.0, 0.0) and tuple(out.prop) == (0, 0, 0)


@pytest.mark.parametrize(
    "raw,expected",
    [
        ((2048 + 100, 2048 + 100, 2048 + 100), (3, -3, 4)),
        ((0, 4095, 0), (-15, -15, -15)),
        ((4095, 0, 4095), (15, 15, 15)),
    ],
)
def test_derivative_term(impl, counts, raw, expected):
    """GIVEN gyro counts and gains 8/8/10 WHEN D runs THEN deriv = trunc(−(g − 2048)·gain/250)
    with roll and yaw flipped (g = 4095 − raw): roll 101·8/250 = 3.2 → 3, pitch −3.2 → −3
    (not −4), yaw 101·10/250 = 4.04 → 4; full-scale rates clamp at ±15."""
    ctl = impl.Controller()
    ctl.set_panel(POWER | D)
    assert tuple(ctl.step(counts(0, 0), list(raw)).deriv) == expected


def test_integral_sum_clamps_at_200(impl, counts):
    """GIVEN a level vehicle asked for ±45° of roll, I gain 1 WHEN I runs cycle after cycle
    THEN esum grows by 45·0.395 = 17.775 deg·s a cycle, stops at ±200 from the 12th cycle on,
    and integ = trunc(±200·1/60) = ±3."""
    for sign in (1, -1):
        ctl = impl.Controller()
        ctl.set_gains(i=(1, 1))
        ctl.set_panel(POWER | INTEG)
        ctl.set_euler(roll=45 * sign, pitch=0)
        first = ctl.step(counts(0, 0), REST)
        assert first.esum[0] == pytest.approx(17.775 * sign, abs=1e-3)
        assert first.esum[1] == 0.0
        for _ in range(11):
            out = ctl.step(counts(0, 0), REST)
        assert out.esum[0] == 200.0 * sign
        assert tuple(ctl.esum) == tuple(out.esum)
        assert out.integ[0] == 3 * sign


def test_integral_command_clamps_at_15(impl, counts):
    """GIVEN the default I gain 6 and a saturated sum WHEN I runs THEN 200·6/60 = 20 → 15."""
    ctl = impl.Controller()
    ctl.set_panel(POWER | INTEG)
    ctl.set_euler(roll=-90, pitch=0)
    for _ in range(8):
        out = ctl.step(counts(0, 0), REST)
    assert out.esum[0] == -200.0 and out.integ[0] == -15


def test_depth_term_level(impl, counts):
    """GIVEN depth control engaged at a hold depth WHEN the level vehicle is 20 counts deeper
    THEN depth = (0, 0, trunc(40·20/75 = 10.7) = 10): the Z thrusters push up."""
    ctl = impl.Controller()
    ctl.step(counts(0, 0, depth_ft=1.0), REST)
    ctl.set_panel(POWER | DEPTH)
    out = ctl.step(counts(0, 0, depth_ft=1.0 + 20 / 400), REST)
    assert tuple(out.depth) == (0, 0, 10)
    assert tuple(out.motors) == (0, 0, 0, 0, 0, 0, 10, 10)


def test_depth_term_projects_on_pool_vertical(impl, counts):
    """GIVEN the vehicle pitched 30° nose down and 40 counts deeper than held WHEN FDepthCtl
    runs THEN depth = trunc(40·40·(−sin 30°, 0, cos 30°)/75) = (−10, 0, 18 → 15)."""
    ctl = impl.Controller()
    ctl.step(counts(0, 30, depth_ft=1.0), REST)
    ctl.set_panel(POWER | DEPTH)
    out = ctl.step(counts(0, 30, depth_ft=1.1), REST)
    assert tuple(out.depth) == (-10, 0, 15)
