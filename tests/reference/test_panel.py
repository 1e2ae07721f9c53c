"""Switch-panel semantics (RX_SPanel, RX_Euler, WPVASTRO.C main loop): power, reset mode,
hand controllers off, depth capture and integral clearing."""

import pytest

POWER, P, D, RESET, DEPTH, INTEG, NOHC = 0x80, 0x40, 0x20, 0x10, 0x08, 0x04, 0x02
LEVEL = [2048, 2048, 1523, 2573]
REST = [2048, 2048, 2048]
FULL, CENTRE, BACK = 255, 128, 0


def test_defaults_are_table_5_2_1(impl):
    """GIVEN a new controller THEN gains are Table 5.2.1's (defect 10) and the state is clear."""
    ctl = impl.Controller()
    g = ctl.gains
    assert tuple(g["p"]) == (8, 8, 8) and tuple(g["d"]) == (8, 8, 10)
    assert tuple(g["i"]) == (6, 7) and tuple(g["depth"]) == (40, 40, 40)
    assert ctl.panel == 0 and tuple(ctl.esum) == (0.0, 0.0)
    assert tuple(ctl.pgadj) == (0, 0, 0) and tuple(ctl.gyroadj) == (0, 0, 0)


def test_set_gains_keeps_unnamed_terms(impl):
    """GIVEN defaults WHEN only d is set THEN d changes and p, i, depth are kept."""
    ctl = impl.Controller()
    ctl.set_gains(d=(1, 2, 3))
    g = ctl.gains
    assert tuple(g["d"]) == (1, 2, 3) and tuple(g["p"]) == (8, 8, 8) and tuple(g["i"]) == (6, 7)


def test_power_off_outputs_zero(impl):
    """GIVEN main power off, every loop switch on WHEN sticks are full and the vehicle is rolled
    THEN no thruster runs and no term is reported, but roll and pitch are still computed."""
    ctl = impl.Controller()
    ctl.set_panel(P | D | DEPTH | INTEG)
    ctl.set_euler(roll=45, pitch=0)
    out = ctl.step([2148, 1948, 1523, 2573], [0, 0, 0], thc=[FULL] * 3, rhc=[FULL] * 3)
    assert tuple(out.motors) == (0,) * 8 and out.signs == 0 and not out.reversal
    assert tuple(out.port_words) == (0,) * 5 and out.zero_step_ports is None
    assert tuple(out.prop) == (0, 0, 0) and tuple(out.deriv) == (0, 0, 0)
    assert tuple(out.integ) == (0, 0) and tuple(out.esum) == (0.0, 0.0)
    assert out.roll > 5.0


def test_power_off_keeps_old_signs(impl):
    """GIVEN −X fired (signs 0x0F) WHEN power goes off and back on with −X THEN no reversal
    step is needed: FireMotors (where OldSigns is static) did not run while off (D2)."""
    ctl = impl.Controller()
    ctl.set_panel(POWER)
    ctl.step(LEVEL, REST, thc=[BACK, CENTRE, CENTRE])
    ctl.set_panel(0)
    ctl.step(LEVEL, REST, thc=[BACK, CENTRE, CENTRE])
    ctl.set_panel(POWER)
    out = ctl.step(LEVEL, REST, thc=[BACK, CENTRE, CENTRE])
    assert out.signs == 0x0F and out.flips == 0 and not out.reversal


def test_reset_mode_zeroes_thrusters_and_old_signs(impl):
    """GIVEN −X fired WHEN a zero-reset cycle runs with power and sticks still on THEN all
    thrusters are zero (defect 8), the reversal zero step is reported, and the next powered −X
    cycle again reverses through zero (OldSigns = 0 after the reset fire, D3)."""
    ctl = impl.Controller()
    ctl.set_panel(POWER | P | D)
    ctl.step(LEVEL, REST, thc=[BACK, CENTRE, CENTRE])
    ctl.set_panel(POWER | P | D | RESET)
    out = ctl.step(LEVEL, REST, thc=[BACK, CENTRE, CENTRE], rhc=[FULL] * 3)
    assert tuple(out.motors) == (0,) * 8 and out.signs == 0
    assert out.flips == 0x0F and tuple(out.zero_step_ports) == (0,) * 5
    assert tuple(out.port_words) == (0,) * 5
    ctl.set_panel(POWER)
    after = ctl.step(LEVEL, REST, thc=[BACK, CENTRE, CENTRE])
    assert after.flips == 0x0F


def test_hand_controllers_off_are_centred(impl):
    """GIVEN hand controllers disabled (0x02) WHEN sticks are at full THEN nothing fires."""
    ctl = impl.Controller()
    ctl.set_panel(POWER | NOHC)
    out = ctl.step(LEVEL, REST, thc=[FULL] * 3, rhc=[BACK] * 3)
    assert tuple(out.motors) == (0,) * 8


def test_depth_captured_on_engage_and_release(impl, counts):
    """GIVEN a cycle at a mean of 2448 counts WHEN depth control is switched on THEN the hold
    depth is 2448; GIVEN a cycle 40 counts deeper WHEN it is switched off THEN 2488."""
    ctl = impl.Controller()
    ctl.step(counts(0, 0, depth_ft=1.0), REST)
    ctl.set_panel(POWER | DEPTH)
    assert ctl.hold_depth == 2448.0
    ctl.step(counts(0, 0, depth_ft=1.1), REST)
    ctl.set_panel(POWER)
    assert ctl.hold_depth == 2488.0


def test_hold_depth_is_truncated_mean(impl):
    """GIVEN gauges summing to 8191 WHEN depth control is engaged THEN the hold depth is the C
    long mean 8191/4 = 2047 (truncated), and with zero adjusts making a gauge negative the
    truncation is toward zero: (−3 + 0 + 0 + 0)/4 = 0, not −1."""
    ctl = impl.Controller()
    ctl.step([2048, 2048, 2048, 2047], REST)
    ctl.set_panel(DEPTH)
    assert ctl.hold_depth == 2047.0
    ctl = impl.Controller()
    ctl.set_panel(RESET | 0x04)  # PGADJ4: pgadj[1] = a3 − a2 = 3
    ctl.step([0, 0, 0, 3], REST)
    ctl.set_panel(0)
    assert ctl.step([0, 0, 0, 0], REST).pgauge[3] == -3
    ctl.set_panel(DEPTH)
    assert ctl.hold_depth == 0.0


def test_depth_capture_before_first_cycle_uses_first_sample(impl, counts):
    """GIVEN a new controller switched straight to depth control WHEN the first cycle runs
    THEN the hold depth is that cycle's mean (D5) and the depth term is zero."""
    ctl = impl.Controller()
    ctl.set_panel(POWER | DEPTH)
    out = ctl.step(counts(0, 0, depth_ft=1.0), REST)
    assert ctl.hold_depth == 2448.0
    assert tuple(out.depth) == (0, 0, 0)


def _wound_up(impl, counts):
    ctl = impl.Controller()
    ctl.set_panel(POWER | INTEG)
    ctl.set_euler(roll=30, pitch=0)
    for _ in range(3):
        ctl.step(counts(0, 0), REST)
    assert ctl.esum[0] > 30.0
    return ctl


def test_set_euler_clears_integral(impl, counts):
    """GIVEN a wound-up integral WHEN new Euler angles arrive THEN esum is (0, 0)."""
    ctl = _wound_up(impl, counts)
    ctl.set_euler(roll=30, pitch=0)
    assert tuple(ctl.esum) == (0.0, 0.0)


@pytest.mark.parametrize("toggle", ["off", "off-on"])
def test_integral_switch_toggle_clears_integral(impl, counts, toggle):
    """GIVEN a wound-up integral WHEN the integral switch changes THEN esum is (0, 0);
    WHEN another switch changes THEN esum is kept."""
    ctl = _wound_up(impl, counts)
    kept = tuple(ctl.esum)
    ctl.set_panel(POWER | INTEG | P)
    assert tuple(ctl.esum) == kept
    ctl.set_panel(POWER | P)
    if toggle == "off-on":
        ctl.step(counts(0, 0), REST)
        ctl.set_panel(POWER | P | INTEG)
    assert tuple(ctl.esum) == (0.0, 0.0)
