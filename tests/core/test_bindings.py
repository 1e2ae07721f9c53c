"""astro_core bindings: contract names, state attributes, Output, and bad input (ValueError)."""

import copy
import math

import astro_core
import numpy as np
import pytest

import astro.reference as reference

LEVEL = (2048, 2048, 2048, 2048)
REST = (2048, 2048, 2048)


def test_contract_names_exist():
    # GIVEN the package WHEN imported THEN the contract's names are there
    for name in ("Controller", "Output", "step", "step_batch", "step_bank", "ControllerBank"):
        assert hasattr(astro_core, name), name


def test_defaults_are_table_5_2_1():
    # GIVEN a new controller WHEN read THEN Table 5.2.1 gains, panel 0, nothing captured
    c = astro_core.Controller()
    assert c.gains == {"p": (8, 8, 8), "d": (8, 8, 10), "i": (6, 7), "depth": (40, 40, 40)}
    assert (c.panel, c.esum, c.hold_depth, c.pgadj, c.gyroadj) == (0, (0.0, 0.0), 0.0, (0, 0, 0), (0, 0, 0))
    assert c.profile == "thesis"


def test_gains_dict_is_a_fresh_copy():
    # GIVEN the gains dict WHEN the caller mutates it THEN the controller is unaffected
    c = astro_core.Controller()
    g = c.gains
    g["p"] = (0, 0, 0)
    assert c.gains["p"] == (8, 8, 8)


def test_set_gains_partial_keeps_others():
    c = astro_core.Controller()
    c.set_gains(d=(1, 2, 3))
    assert c.gains == {"p": (8, 8, 8), "d": (1, 2, 3), "i": (6, 7), "depth": (40, 40, 40)}


def test_step_function_and_method_agree():
    # GIVEN two identical controllers WHEN stepped via step() and .step() THEN same Output
    a, b = astro_core.Controller(), astro_core.Controller()
    for c in (a, b):
        c.set_panel(0xEC)
        c.set_euler(roll=30, pitch=-10)
    raw = ([2000, 2010, 1990, 2100], [2100, 2000, 2048])
    oa = astro_core.step(a, gauges=raw[0], gyros=raw[1], thc=[128] * 3, rhc=[128] * 3)
    ob = b.step(*raw, thc=(128, 128, 128), rhc=(128, 128, 128))
    assert oa == ob
    assert oa.to_dict() == ob.to_dict()


def test_output_fields_types_and_ranges():
    c = astro_core.Controller()
    c.set_panel(0xEC)
    c.set_euler(45, 0)
    o = c.step(LEVEL, REST)
    assert isinstance(o, astro_core.Output)
    assert len(o.motors) == 8 and all(isinstance(m, int) and -15 <= m <= 15 for m in o.motors)
    assert len(o.port_words) == 5 and all(0 <= w <= 255 for w in o.port_words)
    assert o.port_words[4] == o.signs
    assert o.reversal == (o.flips != 0)
    assert (o.zero_step_ports is None) == (not o.reversal)
    assert isinstance(o.roll, float) and isinstance(o.theta_e, float)
    assert len(o.k) == 3 and len(o.prop) == 3 and len(o.integ) == 2 and len(o.depth) == 3
    assert len(o.pgauge) == 4 and len(o.gyros) == 3 and len(o.esum) == 2
    # level vehicle, 45° roll wanted: θe = 45° (profile π cancels), full positive roll
    assert abs(o.theta_e - 45.0) < 1e-9
    assert o.prop[0] == 15


def test_output_is_read_only():
    o = astro_core.Controller().step(LEVEL, REST)
    with pytest.raises(AttributeError):
        o.motors = (0,) * 8


def test_power_off_outputs_zero():
    # GIVEN power off WHEN stepped with full hand controllers THEN no thrust (docs D2)
    o = astro_core.Controller().step(LEVEL, REST, (255,) * 3, (0,) * 3)
    assert o.motors == (0,) * 8 and o.port_words == (0,) * 5 and o.zero_step_ports is None


def test_hand_controllers_off_treated_as_centred():
    c = astro_core.Controller()
    c.set_panel(0x82)
    assert c.step(LEVEL, REST, (255,) * 3, (255,) * 3).motors == (0,) * 8
    c.set_panel(0x80)
    assert c.step(LEVEL, REST, (255,) * 3, (128,) * 3).motors == (15, 15, 15, 15, 15, 15, 15, 15)


def test_depth_capture_and_integral_clear():
    # GIVEN a sample WHEN depth control engages THEN the mean gauge count is held
    c = astro_core.Controller()
    c.step((2000, 2002, 2004, 2007), REST)
    c.set_panel(0x88)
    assert c.hold_depth == 2003.0
    # GIVEN the integral running WHEN toggled THEN esum clears; set_euler clears it too
    c.set_panel(0x84)
    c.set_euler(30, 0)
    c.step(LEVEL, REST)
    assert c.esum[0] != 0.0
    c.set_panel(0x80)
    assert c.esum == (0.0, 0.0)
    c.set_panel(0x84)
    c.step(LEVEL, REST)
    c.set_euler(0, 0)
    assert c.esum == (0.0, 0.0)


def test_zero_reset_recaptures_gyros_and_gauge_pairs():
    # GIVEN zero-reset mode with all three levelling pairs WHEN stepped THEN zeros captured
    c = astro_core.Controller()
    c.set_panel(0x1E)
    o = c.step((2000, 2013, 1990, 2300), (2100, 2000, 1900))
    assert o.motors == (0,) * 8
    assert c.pgadj == (13, 310, -23)
    c.set_panel(0x00)
    o = c.step((2000, 2013, 1990, 2300), (2100, 2000, 1900))
    assert o.gyros == (2048, 2048, 2048)


def test_copy_is_independent():
    c = astro_core.Controller()
    c.set_panel(0x84)
    c.set_euler(30, 0)
    d = copy.deepcopy(c)
    c.step(LEVEL, REST)
    assert d.esum == (0.0, 0.0) and c.esum != (0.0, 0.0)
    assert c.copy().esum == c.esum


def test_numpy_integers_accepted():
    c = astro_core.Controller()
    o = c.step(np.array([2048] * 4, dtype=np.uint16), np.array([2048] * 3), np.int64(128) * np.ones(3, int), None)
    assert o.motors == (0,) * 8


# ---- bad input --------------------------------------------------------------------------

JUNK_SCALARS = [None, "12", 1.5, 45.25, float("nan"), float("inf"), 10**30, -(10**30), 4096, -1, [1], object()]


@pytest.mark.parametrize("arg", ["gauges", "gyros", "thc", "rhc"])
@pytest.mark.parametrize("junk", JUNK_SCALARS, ids=repr)
def test_step_rejects_junk_element(arg, junk):
    # GIVEN one bad element in one argument WHEN stepped THEN ValueError naming arg[index]
    c = astro_core.Controller()
    good = {"gauges": [2048] * 4, "gyros": [2048] * 3, "thc": [128] * 3, "rhc": [128] * 3}
    bad = list(good[arg])
    bad[1] = junk
    good[arg] = bad
    with pytest.raises(ValueError, match=rf"{arg}\[1\]"):
        astro_core.step(c, **good)


@pytest.mark.parametrize("arg", ["gauges", "gyros", "thc", "rhc"])
@pytest.mark.parametrize("junk", [5, "ab", [1, 2], [1] * 9, (), 3.5], ids=repr)
def test_step_rejects_wrong_shapes(arg, junk):
    c = astro_core.Controller()
    good = {"gauges": [2048] * 4, "gyros": [2048] * 3, "thc": [128] * 3, "rhc": [128] * 3}
    good[arg] = junk
    with pytest.raises(ValueError, match=arg):
        astro_core.step(c, **good)


def test_gauges_none_rejected_but_hand_controllers_none_centred():
    c = astro_core.Controller()
    with pytest.raises(ValueError, match="gauges"):
        c.step(None, REST)
    with pytest.raises(ValueError, match="gyros"):
        c.step(LEVEL, None)
    assert c.step(LEVEL, REST, None, None).motors == (0,) * 8


def test_range_message_names_value():
    with pytest.raises(ValueError, match=r"gauges\[2\] = 5000 is outside 0\.\.4095"):
        astro_core.Controller().step([1, 2, 5000, 4], REST)


def test_failed_step_changes_no_state():
    # GIVEN a controller mid-run WHEN a step fails validation on its last argument
    c = astro_core.Controller()
    c.set_panel(0x84)
    c.set_euler(20, 0)
    c.step(LEVEL, REST)
    before = c.esum
    with pytest.raises(ValueError, match="rhc"):
        c.step(LEVEL, REST, (128,) * 3, (128, 128, 999))
    # THEN nothing moved
    assert c.esum == before


@pytest.mark.parametrize("name", ["p", "d", "depth"])
@pytest.mark.parametrize("junk", [(1, 2), (1, 2, 256), (1, 2, -1), (1, 2, 3.5), (1, 2, None), "abc", 7, (1, 2, float("nan"))], ids=repr)
def test_set_gains_rejects_junk(name, junk):
    c = astro_core.Controller()
    with pytest.raises(ValueError, match=name):
        c.set_gains(**{name: junk})
    assert c.gains == astro_core.Controller().gains


def test_set_gains_validates_all_before_applying():
    c = astro_core.Controller()
    with pytest.raises(ValueError, match=r"i\[1\]"):
        c.set_gains(p=(1, 1, 1), i=(1, 300))
    assert c.gains["p"] == (8, 8, 8)


@pytest.mark.parametrize("junk", [None, "0xEC", 236.5, float("nan"), 256, -1, 10**30, [0xEC]], ids=repr)
def test_set_panel_rejects_junk(junk):
    c = astro_core.Controller()
    with pytest.raises(ValueError, match="panel"):
        c.set_panel(junk)
    assert c.panel == 0


@pytest.mark.parametrize("junk", [None, "45", 45.5, float("nan"), 256, -256, 10**30], ids=repr)
def test_set_euler_rejects_junk(junk):
    c = astro_core.Controller()
    with pytest.raises(ValueError, match="roll"):
        c.set_euler(junk, 0)
    with pytest.raises(ValueError, match="pitch"):
        c.set_euler(0, junk)


@pytest.mark.parametrize("junk", [None, 3, "ctl", object()], ids=repr)
def test_step_rejects_non_controller(junk):
    with pytest.raises(ValueError, match="ctl"):
        astro_core.step(junk, LEVEL, REST)


def test_nan_and_inf_never_crash_the_process():
    # GIVEN every float special in every slot WHEN stepped THEN ValueError, never a panic
    c = astro_core.Controller()
    for v in (math.nan, math.inf, -math.inf, 0.5):
        for slot in range(4):
            g = [2048] * 4
            g[slot] = v
            with pytest.raises(ValueError):
                c.step(g, REST)


def test_whole_floats_count_as_their_integers():
    # GIVEN counts, gains, panel and angles as floats with whole values (numpy's rounding
    # gives these), and the same as ints
    import numpy as np

    a, b = astro_core.Controller(), astro_core.Controller()
    a.set_gains(p=(9.0, 8.0, 8), d=(8, 8.0, 10), i=(6.0, 7), depth=(40.0, 40, 40))
    b.set_gains(p=(9, 8, 8), d=(8, 8, 10), i=(6, 7), depth=(40, 40, 40))
    a.set_panel(236.0)
    b.set_panel(236)
    a.set_euler(45.0, np.float64(-10.0))
    b.set_euler(45, -10)
    g = np.round(np.array([2100.2, 1990.4, 1800.0, 2300.0]))
    # WHEN stepped THEN the outputs are those of the ints, bit for bit
    assert a.step(g, [2048.0, 2050.0, 2047.0]) == b.step([2100, 1990, 1800, 2300], [2048, 2050, 2047])
    assert a.gains == b.gains and a.panel == b.panel
    # AND numpy's other float types count the same; the reference agrees on all of it
    assert a.step(list(g.astype(np.float32)), [2048] * 3) == b.step([2100, 1990, 1800, 2300], [2048] * 3)
    for bad, msg in (([np.float32(2048.5)] * 4, r"gauges\[0\] = (np\.float32\(2048\.5\)|2048\.5) is not an integer"),
                     ([np.float64(5000.0)] * 4, r"gauges\[0\] = 5000\.0 is outside 0\.\.4095")):
        for mod in (astro_core, reference):
            with pytest.raises(ValueError, match=msg):
                mod.Controller().step(bad, [2048] * 3)
