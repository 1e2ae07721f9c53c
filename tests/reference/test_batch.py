"""The reference's batch calls (step_batch, step_bank, ControllerBank) against its own step
and against astro_core's batch calls (SPEC §3.2: motors identical, angles within 1e-9°)."""

import numpy as np
import pytest

import astro.reference as reference
import astro_core

INT_FIELDS = ("motors", "signs", "flips", "reversal", "port_words", "zero_step_ports", "prop",
              "deriv", "integ", "depth", "pgauge", "gyros")


def samples(n, seed):
    rng = np.random.default_rng(seed)
    return (rng.integers(1500, 2600, (n, 4)), rng.integers(1900, 2200, (n, 3)),
            np.full((n, 3), 128), rng.integers(100, 160, (n, 3)))


def configured(mod):
    c = mod.Controller()
    c.set_euler(30, -10)
    c.set_panel(0xEC)
    return c


def test_step_batch_is_n_steps_of_the_same_controller():
    # GIVEN 40 samples and two identically configured reference controllers
    g, r, t, h = samples(40, 1)
    a, b = configured(reference), configured(reference)
    # WHEN one takes them as a batch and the other one by one
    out = reference.step_batch(a, g, r, t, h)
    steps = [b.step(g[j], r[j], t[j], h[j]) for j in range(40)]
    # THEN every field, row by row, is the step's (zero_step_ports: zeros for None)
    for name in reference.batch.FIELDS:
        want = [getattr(o, name) for o in steps]
        if name == "zero_step_ports":
            want = [w or (0, 0, 0, 0, 0) for w in want]
        assert out[name] == want, name
    assert a.esum == b.esum and a.hold_depth == b.hold_depth


def test_step_batch_agrees_with_the_core_batch():
    # GIVEN the same 200 samples for a core and a reference controller
    g, r, t, h = samples(200, 2)
    ref = reference.step_batch(configured(reference), g, r, t, h)
    core = astro_core.step_batch(configured(astro_core), g, r, t, h)
    # THEN the integer outputs are identical and the angles agree within 1e-9°
    for name in INT_FIELDS:
        assert np.array_equal(np.asarray(ref[name]), core[name]), name
    for name in ("roll", "pitch", "theta_e", "k", "esum"):
        assert np.max(np.abs(np.asarray(ref[name]) - core[name])) <= 1e-9, name


def test_step_bank_steps_each_controller_once_like_the_core():
    # GIVEN banks of 25 controllers with per-controller set points, in both implementations
    g, r, t, h = samples(25, 3)
    banks = [mod.ControllerBank(25) for mod in (reference, astro_core)]
    for bank in banks:
        bank.set_panel(0xEC)
        for j in range(25):
            bank.set_euler(j * 7 - 80, j - 12, index=j)
    # WHEN each steps one sample per controller
    ref, core = (mod.step_bank(bank, g, r, t, h, fields=("motors", "roll", "signs"))
                 for mod, bank in zip((reference, astro_core), banks))
    # THEN only the fields asked for come back, and they agree
    assert sorted(ref) == sorted(core) == ["motors", "roll", "signs"]
    assert np.array_equal(np.asarray(ref["motors"]), core["motors"])
    assert np.max(np.abs(np.asarray(ref["roll"]) - core["roll"])) <= 1e-9
    # AND row j is controller j's own cycle: a lone controller at set point j agrees with it
    for j in (0, 3, 24):
        lone = reference.Controller()
        lone.set_euler(j * 7 - 80, j - 12)
        lone.set_panel(0xEC)
        o = lone.step(g[j], r[j], t[j], h[j])
        assert ref["motors"][j] == o.motors and ref["roll"][j] == o.roll
    assert len(banks[0]) == len(banks[1]) == 25


def test_step_bank_on_a_list_updates_those_controllers():
    ctls = [configured(reference) for _ in range(3)]
    g, r, _, _ = samples(3, 4)
    reference.step_bank(ctls, g, r)
    assert all(c.esum != (0.0, 0.0) for c in ctls)


@pytest.mark.parametrize("call, msg", [
    (lambda c: reference.step_batch(c, [[2048] * 4, [2048] * 4], [[2048] * 3]), "gyros has 1 rows but gauges has 2"),
    (lambda c: reference.step_batch(c, [[2048, 2048, 2048, 5000]], [[2048] * 3]), r"gauges\[0, 3\] = 5000 is outside 0..4095"),
    (lambda c: reference.step_batch(c, [[2048] * 4], None), r"^gyros is required: an integer array of shape \(N, 3\), got None$"),
    (lambda c: reference.step_batch(c, [[2048] * 4], [[2048] * 3], fields=["nope"]), "unknown field 'nope'"),
    (lambda c: reference.step_bank(reference.ControllerBank(2), [[2048] * 4], [[2048] * 3]), "gauges has 1 rows but the bank has 2"),
    (lambda c: reference.step_bank([c, c], [[2048] * 4] * 2, [[2048] * 3] * 2), r"ctls\[1\] appears more than once"),
    (lambda c: reference.ControllerBank(2).set_panel(300), "panel = 300 is outside 0..255"),
    (lambda c: reference.ControllerBank(0).set_gains(p=(1, 2, 300)), r"p\[2\] = 300 is outside 0..255"),
    (lambda c: reference.ControllerBank(0).controller(0), "index: the bank is empty"),
    (lambda c: reference.ControllerBank(n=1, controllers=[c]), "not both"),
])
def test_bad_batch_input_is_a_value_error_and_changes_nothing(call, msg):
    # GIVEN a controller WHEN a batch call gets bad input THEN ValueError naming it
    c = configured(reference)
    before = c.copy()
    with pytest.raises(ValueError, match=msg):
        call(c)
    # AND the controller is as it was
    assert c.step([2048] * 4, [2048] * 3) == before.step([2048] * 4, [2048] * 3)
