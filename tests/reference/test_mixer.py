"""Known answers for JetSelect (Table 2.1.1), saturation, the reversal-through-zero step of
FireMotors and the EngageMotors port words."""

import pytest

POWER = 0x80
ALL_ON = 0xEC  # power, P, D, depth, integral
MOTORS = ("LSX", "USX", "LPX", "UPX", "LY", "UY", "SZ", "PZ")
LEVEL = [2048, 2048, 1523, 2573]  # a level vehicle, C·L = 1050 counts
REST = [2048, 2048, 2048]
FULL, CENTRE, BACK = 255, 128, 0  # hand-controller bytes: +15, 0, −15

# Table 2.1.1: (row, hand controller, axis index, byte, forward motors, reverse motors)
TABLE_2_1_1 = [
    ("+X", "thc", 0, FULL, ("UPX", "LPX", "USX", "LSX"), ()),
    ("-X", "thc", 0, BACK, (), ("UPX", "LPX", "USX", "LSX")),
    ("+Y", "thc", 1, FULL, ("UY", "LY"), ()),
    ("-Y", "thc", 1, BACK, (), ("UY", "LY")),
    ("+Z", "thc", 2, FULL, ("PZ", "SZ"), ()),
    ("-Z", "thc", 2, BACK, (), ("PZ", "SZ")),
    ("+Roll", "rhc", 0, FULL, ("LY", "PZ"), ("UY", "SZ")),
    ("-Roll", "rhc", 0, BACK, ("UY", "SZ"), ("LY", "PZ")),
    ("+Pitch", "rhc", 1, FULL, ("UPX", "USX"), ("LPX", "LSX")),
    ("-Pitch", "rhc", 1, BACK, ("LPX", "LSX"), ("UPX", "USX")),
    ("+Yaw", "rhc", 2, FULL, ("USX", "LSX"), ("UPX", "LPX")),
    ("-Yaw", "rhc", 2, BACK, ("UPX", "LPX"), ("USX", "LSX")),
]


def _expected(forward, reverse, mag=15):
    motors = tuple(mag if m in forward else -mag if m in reverse else 0 for m in MOTORS)
    signs = sum(1 << MOTORS.index(m) for m in reverse)
    return motors, signs


@pytest.mark.parametrize(
    "row,hc,axis,byte,forward,reverse", TABLE_2_1_1, ids=[r[0] for r in TABLE_2_1_1]
)
def test_table_2_1_1_rows_by_hand_controller(impl, row, hc, axis, byte, forward, reverse):
    """GIVEN power on, no closed loop WHEN one hand-controller axis is at full deflection
    THEN exactly the row's thrusters run at 15, forward or reversed, with matching sign bits."""
    sticks = {"thc": [CENTRE] * 3, "rhc": [CENTRE] * 3}
    sticks[hc][axis] = byte
    ctl = impl.Controller()
    ctl.set_panel(POWER)
    out = impl.step(ctl, gauges=LEVEL, gyros=REST, thc=sticks["thc"], rhc=sticks["rhc"])
    motors, signs = _expected(forward, reverse)
    assert tuple(out.motors) == motors
    assert out.signs == signs


@pytest.mark.parametrize("desired,row", [(30, "+Roll"), (-30, "-Roll")])
def test_table_2_1_1_roll_rows_by_proportional_term(impl, desired, row):
    """GIVEN a level vehicle, P only WHEN ±30° of roll is asked THEN prop roll = ±15 and the
    ±Roll row of Table 2.1.1 fires."""
    ctl = impl.Controller()
    ctl.set_panel(POWER | 0x40)
    ctl.set_euler(roll=desired, pitch=0)
    out = ctl.step(LEVEL, REST)
    entry = next(r for r in TABLE_2_1_1 if r[0] == row)
    motors, signs = _expected(entry[4], entry[5])
    assert tuple(out.motors) == motors and out.signs == signs


@pytest.mark.parametrize("raw,row", [((2048, 0, 2048), "+Pitch"), ((2048, 2048, 4095), "+Yaw")])
def test_table_2_1_1_rows_by_derivative_term(impl, raw, row):
    """GIVEN D only WHEN the vehicle pitches nose up (pitch gyro raw 0 = −90 °/s) / yaws
    negatively (yaw raw 4095, flipped to 0 = −90 °/s) THEN D opposes the rate at +15 and the
    +Pitch / +Yaw row fires."""
    ctl = impl.Controller()
    ctl.set_panel(POWER | 0x20)
    out = ctl.step(LEVEL, list(raw))
    entry = next(r for r in TABLE_2_1_1 if r[0] == row)
    motors, signs = _expected(entry[4], entry[5])
    assert tuple(out.motors) == motors and out.signs == signs


def test_hand_controller_strip_dead_band(impl):
    """GIVEN bytes 120..135 (→ 0), 136 (→ +1), 119 (→ −1), 7 (→ −15) WHEN mixed as X commands
    THEN the X motors carry (b >> 3) − 16, moved one toward zero when negative."""
    for byte, cmd in ((120, 0), (135, 0), (136, 1), (119, -1), (7, -15), (8, -14), (255, 15)):
        ctl = impl.Controller()
        ctl.set_panel(POWER)
        out = ctl.step(LEVEL, REST, thc=[byte, CENTRE, CENTRE])
        assert tuple(out.motors)[:4] == (cmd,) * 4, byte


def test_per_motor_saturation(impl):
    """GIVEN +X and +Pitch both full WHEN mixed THEN USX/UPX (15 + 15) clip to 15 while
    LSX/LPX cancel to 0: per-motor clipping (kept from the listing)."""
    ctl = impl.Controller()
    ctl.set_panel(POWER)
    out = ctl.step(LEVEL, REST, thc=[FULL, CENTRE, CENTRE], rhc=[CENTRE, FULL, CENTRE])
    assert tuple(out.motors) == (0, 15, 0, 15, 0, 0, 0, 0)


def test_wide_motor_sums_do_not_wrap(impl, counts):
    """GIVEN every term on the LSX rail, LSX = X + depth − pitch + yaw = 15 + 15 + 60 + 45 = 135
    (a 1990 char would wrap to −121 and reverse it) WHEN mixed THEN LSX is +15 (defect 4).

    Set-up: asked for (60°, 0°) at (60°, 40°) → prop = (0, −15, 15); pitch gyro 4095 and
    yaw gyro 4095 (flipped 0) → deriv = (0, −15, 15); ten cycles of −40°·0.395 → integ pitch
    −15; 100 counts shallower than held at 40° nose down → depth = (15, −15, −15);
    thc x full; rhc pitch back, yaw full.
    """
    ctl = impl.Controller()
    ctl.set_euler(roll=60, pitch=0)
    ctl.step(counts(60, 40, depth_ft=1.25), REST)
    ctl.set_panel(ALL_ON)
    for _ in range(10):
        out = ctl.step(
            counts(60, 40, depth_ft=1.0),
            [2048, 4095, 4095],
            thc=[FULL, CENTRE, CENTRE],
            rhc=[CENTRE, BACK, FULL],
        )
    assert tuple(out.prop) == (0, -15, 15)
    assert tuple(out.deriv) == (0, -15, 15)
    assert out.integ[1] == -15
    assert tuple(out.depth) == (15, -15, -15)
    assert tuple(out.motors) == (15, 15, 15, -15, -15, -15, -15, -15)
    assert out.signs == 0b11111000


def test_reversal_through_zero(impl):
    """GIVEN +Roll full (UY, SZ reversed: signs 0x60) WHEN the next cycle asks −Roll (LY, PZ
    reversed: 0x90) THEN flips = 0xF0 and the four roll motors are first sent 0 with the new
    direction bits, then 15: zero step (0, 0, 0, 0, 0x90), final (0xFF, 0, 0, 0xFF, 0x90)."""
    ctl = impl.Controller()
    ctl.set_panel(POWER)
    first = ctl.step(LEVEL, REST, rhc=[FULL, CENTRE, CENTRE])
    assert first.signs == 0x60 and first.flips == 0x60 and first.reversal
    again = ctl.step(LEVEL, REST, rhc=[FULL, CENTRE, CENTRE])
    assert again.flips == 0 and not again.reversal and again.zero_step_ports is None
    assert tuple(again.port_words) == (0xFF, 0, 0, 0xFF, 0x60)
    rev = ctl.step(LEVEL, REST, rhc=[BACK, CENTRE, CENTRE])
    assert rev.signs == 0x90 and rev.flips == 0xF0 and rev.reversal
    assert tuple(rev.zero_step_ports) == (0, 0, 0, 0, 0x90)
    assert tuple(rev.port_words) == (0xFF, 0, 0, 0xFF, 0x90)


def test_partial_reversal_keeps_unflipped_motors(impl):
    """GIVEN −X full (all X reversed, 0x0F) WHEN +Pitch full follows (LPX, LSX reversed: 0x05)
    THEN only USX and UPX flip (0x0A): the zero step keeps LSX and LPX at 15 —
    ports (0, UPX 0|LPX 15, USX 0|LSX 15, 0, 0x05) — then all four X at 15."""
    ctl = impl.Controller()
    ctl.set_panel(POWER)
    ctl.step(LEVEL, REST, thc=[BACK, CENTRE, CENTRE])
    out = ctl.step(LEVEL, REST, rhc=[CENTRE, FULL, CENTRE])
    assert out.flips == 0x0A
    assert tuple(out.zero_step_ports) == (0, 0x0F, 0x0F, 0, 0x05)
    assert tuple(out.port_words) == (0, 0xFF, 0xFF, 0, 0x05)
    assert tuple(out.motors) == (-15, 15, -15, 15, 0, 0, 0, 0)


def test_port_words_pack_pairs(impl):
    """GIVEN X +1 (byte 136), Y −2 (byte 104: 13 − 16 = −3, one toward zero), Z +3 (byte 152) WHEN mixed THEN the port words
    are UY|LY = 0x22, UPX|LPX = 0x11, USX|LSX = 0x11, PZ|SZ = 0x33, direction 0x30 (LY, UY)."""
    ctl = impl.Controller()
    ctl.set_panel(POWER)
    out = ctl.step(LEVEL, REST, thc=[136, 104, 152])
    assert tuple(out.motors) == (1, 1, 1, 1, -2, -2, 3, 3)
    assert tuple(out.port_words) == (0x22, 0x11, 0x11, 0x33, 0x30)
