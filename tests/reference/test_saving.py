"""Saving: Controller and ControllerBank state dicts, pickling, Output copies (docs/controller.md
§7 "Saving a controller"). The reference keeps astro_core's contract, so a state saved by
either implementation loads into the other."""

import copy
import math
import pickle

import pytest

import astro.reference as reference
import astro_core

STATE_KEYS = {"profile", "gains", "panel", "desired", "esum", "ddepth", "pgadj", "gyroadj",
              "last_pgauge", "capture_pending", "old_signs"}
#: The P term's angle and axis come from two derivations (docs/controller.md §5.1): the core
#: reads them off R_correction, the reference uses Eq. (14)-(15). Everything else is identical.
TWO_DERIVATIONS = ("theta_e", "k")
ANGLE_TOL = 1e-9  # degrees, SPEC §3.2: what the two implementations agree within


def used(mod):
    """A controller with every kind of state: zeros from a zero reset (pgadj, gyroadj), a hold
    depth captured when 0x08 turned on, integral sums and old signs from reversals."""
    c = mod.Controller()
    c.set_euler(30, -20)
    c.set_panel(0x1E)  # zero reset with all three levelling pairs
    c.step([2000, 2011, 2030, 2042], [2100, 1990, 2000])
    c.set_panel(0xEC)  # power, P, D, depth (captures the hold depth), I
    for i in range(15):
        c.step([2000 + 9 * i, 2010, 2040 - 3 * i, 2030], [2048 + i, 2000, 2100 - i], rhc=[0x80, 0x60, 0x80])
    return c


def next_samples(n=12):
    return [([2100 - 5 * i, 2010, 2000 + 7 * i, 2030], [2000 + 3 * i, 2048, 2060]) for i in range(n)]


def assert_same_outputs(a, b):
    """Every field identical but theta_e and k, which agree within SPEC §3.2's 1e-9°."""
    da, db = a.to_dict(), b.to_dict()
    for name in TWO_DERIVATIONS:
        va, vb = da.pop(name), db.pop(name)
        for x, y in zip(va if isinstance(va, tuple) else (va,), vb if isinstance(vb, tuple) else (vb,)):
            assert math.isclose(x, y, rel_tol=0, abs_tol=ANGLE_TOL), name
    assert da == db


def test_state_has_the_core_keys_and_value_shapes(impl):
    # GIVEN a used controller of either implementation
    c = used(impl)
    # WHEN its state is read
    s = c.__getstate__()
    # THEN the core's keys, in plain values of the core's types
    assert set(s) == STATE_KEYS
    assert s["profile"] == "thesis" and type(s["panel"]) is int and type(s["ddepth"]) is int
    assert set(s["gains"]) == {"p", "d", "i", "depth"} and s["gains"]["i"] == (6, 7)
    for key, n, kind in (("desired", 2, float), ("esum", 2, float), ("pgadj", 3, int),
                         ("gyroadj", 3, int), ("last_pgauge", 4, int)):
        assert type(s[key]) is tuple and len(s[key]) == n and all(type(v) is kind for v in s[key]), key
    assert type(s["capture_pending"]) is bool and type(s["old_signs"]) is int
    # AND the non-trivial parts are there: zeros, a hold depth, sums, old signs
    assert s["pgadj"] != (0, 0, 0) and s["gyroadj"] != (0, 0, 0)
    assert s["ddepth"] != 0 and s["esum"] != (0.0, 0.0) and s["old_signs"] != 0


def test_both_implementations_save_the_same_state():
    # GIVEN the same history in the reference and the core
    ref, core = used(reference).__getstate__(), used(astro_core).__getstate__()
    # THEN the states agree: exactly, but for the sums (two derivations, SPEC §3.2)
    assert {k: v for k, v in ref.items() if k != "esum"} == {k: v for k, v in core.items() if k != "esum"}
    assert all(math.isclose(a, b, abs_tol=ANGLE_TOL) for a, b in zip(ref["esum"], core["esum"]))


@pytest.mark.parametrize(("source", "target"), [(astro_core, reference), (reference, astro_core)],
                         ids=["core-to-reference", "reference-to-core"])
def test_a_state_loads_into_the_other_implementation_and_steps_on(source, target):
    # GIVEN a used controller of one implementation and its state
    original = used(source)
    state = original.__getstate__()
    # WHEN the state is loaded into a controller of the other
    loaded = target.Controller()
    loaded.__setstate__(state)
    # THEN it holds that state value for value
    assert loaded.__getstate__() == state
    # AND it steps on as the original does
    for g, r in next_samples():
        assert_same_outputs(loaded.step(g, r), original.step(g, r))


@pytest.mark.parametrize(("source", "other"), [(astro_core, reference), (reference, astro_core)],
                         ids=["core-via-reference", "reference-via-core"])
def test_a_state_comes_back_unchanged_through_the_other_implementation(source, other):
    # GIVEN a used controller and its state
    original = used(source)
    # WHEN the state goes through a controller of the other implementation and back
    middle = other.Controller()
    middle.__setstate__(original.__getstate__())
    back = source.Controller()
    back.__setstate__(middle.__getstate__())
    # THEN the controller steps on bit for bit like the original
    for g, r in next_samples():
        assert back.step(g, r) == original.step(g, r)


def test_a_pickled_reference_controller_steps_on_exactly_like_the_original():
    # GIVEN a used reference controller
    c = used(reference)
    # WHEN pickled THEN what is saved is the plain state dict (no private attribute names)
    saved = c.__reduce_ex__(2)[2]
    assert saved == c.__getstate__() and set(saved) == STATE_KEYS
    # AND once unpickled, the same state and, bit for bit, the same next outputs
    back = pickle.loads(pickle.dumps(c))
    assert back.__getstate__() == c.__getstate__()
    for g, r in next_samples():
        assert back.step(g, r) == c.step(g, r)


@pytest.mark.parametrize(
    ("key", "value", "match"),
    [
        ("panel", 300, r"state\.panel = 300 is outside 0\.\.255"),
        ("profile", "improved", r"state\.profile = .improved. is not known"),
        ("profile", 3, r"state\[.profile.\] must be a profile name"),
        ("desired", (0.5,), r"state\.desired must have 2 values"),
        ("esum", (float("nan"), 0.0), r"esum\[0\] = NaN is not finite"),
        ("esum", (0.0, "x"), r"state\.esum\[1\] = 'x' is not a number"),
        ("gains", {"p": (8, 8), "d": (8, 8, 10), "i": (6, 7), "depth": (40, 40, 40)}, r"state\.gains\.p must have 3 values"),
        ("gains", {"p": (8, 8, 8), "d": (8, 8, 10), "i": (6, 7)}, r"state\[.gains.\] has no .depth. entry"),
        ("ddepth", 2.5, r"state\.ddepth = 2\.5 is not an integer"),
        ("pgadj", (0, 0, 5000), r"state\.pgadj\[2\] = 5000 is outside"),
        ("gyroadj", None, r"state\.gyroadj must be a sequence of 3 integers"),
        ("last_pgauge", (1, 2, 3), r"state\.last_pgauge must have 4 values"),
        ("capture_pending", 1, r"state\.capture_pending must be True or False"),
        ("old_signs", -1, r"state\.old_signs = -1 is outside 0\.\.255"),
        # values no calls could have left: off set_euler's grid, past the clamps and ranges
        ("desired", (100.0, 0.0), r"desired\[0\] = 100 rad is not an angle set_euler makes"),
        ("desired", (0.0, 30 * 3.14159 / 180 + 1e-12), r"desired\[1\] = .* is not an angle set_euler makes"),
        ("desired", (256 * 3.14159 / 180, 0.0), r"desired\[0\] = .* is not an angle set_euler makes"),
        ("desired", (1e306, 0.0), r"desired\[0\] = .* is not an angle set_euler makes"),
        ("esum", (500.0, 0.0), r"esum\[0\] = 500 is beyond the integral clamp ±200"),
        ("esum", (0.0, -200.25), r"esum\[1\] = -200\.25 is beyond the integral clamp ±200"),
        ("ddepth", 10**12, r"state\.ddepth = 1000000000000 is outside -4095\.\.8190"),
        # docs/controller.md §7: per entry, what RdAtoD and the zero captures can leave
        ("ddepth", 16000, r"state\.ddepth = 16000 is outside -4095\.\.8190"),
        ("ddepth", -4096, r"state\.ddepth = -4096 is outside -4095\.\.8190"),
        ("last_pgauge", (16000,) * 4, r"state\.last_pgauge\[0\] = 16000 is outside -8190\.\.12285"),
        ("last_pgauge", (2048, 8191, 2048, 2048), r"state\.last_pgauge\[1\] = 8191 is outside -4095\.\.8190"),
        ("last_pgauge", (2048, 2048, -1, 2048), r"state\.last_pgauge\[2\] = -1 is outside 0\.\.4095"),
        ("last_pgauge", (2048, 2048, 2048, -4096), r"state\.last_pgauge\[3\] = -4096 is outside -4095\.\.8190"),
        ("pgadj", (-4096, 0, 0), r"state\.pgadj\[0\] = -4096 is outside -4095\.\.4095"),
        ("gyroadj", (-2048, 0, 0), r"state\.gyroadj\[0\] = -2048 is outside -2047\.\.2048"),
        ("gyroadj", (0, 2048, 0), r"state\.gyroadj\[1\] = 2048 is outside -2048\.\.2047"),
        ("gyroadj", (0, 0, 2049.0), r"state\.gyroadj\[2\] = 2049\.0 is outside -2047\.\.2048"),
    ],
)
def test_a_damaged_state_is_refused_by_name_and_changes_nothing(impl, key, value, match):
    # GIVEN a used controller and its state with one entry damaged
    c = used(impl)
    before = c.__getstate__()
    # WHEN it is restored THEN ValueError names the entry
    with pytest.raises(ValueError, match=match):
        c.__setstate__(dict(before, **{key: value}))
    # AND nothing changed
    assert c.__getstate__() == before


@pytest.mark.parametrize(("state", "match"), [
    (None, "state must be a dict, got NoneType"),
    ([("panel", 0)], "state must be a dict, got list"),
    ({}, 'state has no "profile" entry'),
])
def test_a_state_that_is_no_state_dict_is_refused(impl, state, match):
    # GIVEN a controller WHEN given something other than a state dict THEN ValueError says so
    with pytest.raises(ValueError, match=match):
        impl.Controller().__setstate__(state)


def test_a_state_missing_an_entry_is_refused_by_name(impl):
    # GIVEN a state without old_signs WHEN restored THEN ValueError names the missing entry
    state = used(impl).__getstate__()
    del state["old_signs"]
    with pytest.raises(ValueError, match='state has no "old_signs" entry'):
        impl.Controller().__setstate__(state)


def test_a_bank_pickles_as_its_controllers_states(impl):
    # GIVEN a bank of a used and a fresh controller
    bank = impl.ControllerBank(controllers=[used(impl), impl.Controller()])
    # WHEN reduced and pickled
    cls, args, states = bank.__reduce__()
    back = pickle.loads(pickle.dumps(bank))
    # THEN it is rebuilt as an empty bank given every controller's state
    assert cls is impl.ControllerBank and args == (0,)
    assert states == [bank.controller(0).__getstate__(), impl.Controller().__getstate__()]
    assert len(back) == 2
    assert [back.controller(j).__getstate__() for j in range(2)] == states


def test_a_bank_state_loads_across_implementations():
    # GIVEN a core bank's states WHEN set on a reference bank (and back)
    states = astro_core.ControllerBank(controllers=[used(astro_core), astro_core.Controller()]).__reduce__()[2]
    ref = reference.ControllerBank(0)
    ref.__setstate__(states)
    core = astro_core.ControllerBank(0)
    core.__setstate__(ref.__reduce__()[2])
    # THEN both hold those states
    assert ref.__reduce__()[2] == states == core.__reduce__()[2]


def _bad_second(good):
    return [good, dict(good, panel=-1)]


@pytest.mark.parametrize(("states", "match"), [
    (lambda good: (good,), "states must be a list, got tuple"),
    (lambda good: [{}], r'states\[0\] has no "profile" entry'),
    (_bad_second, r"states\[1\]\.panel = -1 is outside 0\.\.255"),
], ids=["tuple", "empty-dict", "bad-second"])
def test_a_bad_bank_state_is_refused_by_name_and_changes_nothing(impl, states, match):
    # GIVEN a bank of two powered controllers
    bank = impl.ControllerBank(2)
    bank.set_panel(0x84)
    # WHEN its state is set to a bad list THEN ValueError names the entry
    with pytest.raises(ValueError, match=match):
        bank.__setstate__(states(impl.Controller().__getstate__()))
    # AND the bank is unchanged (a good first state was not applied either)
    assert len(bank) == 2 and bank.controller(0).panel == 0x84


def test_an_output_copies_as_itself_and_pickles_by_value(impl):
    # GIVEN an output with a reversal
    c = impl.Controller()
    c.set_panel(0xEC)
    c.set_euler(roll=45, pitch=0)
    o = c.step([2048, 2048, 1523, 2573], [2048, 2048, 2048])
    assert o.reversal
    # THEN copies are the object itself (outputs are read-only)
    assert copy.copy(o) is o and copy.deepcopy(o) is o
    # AND pickling goes through Output._from_fields and gives an equal output, equal hash
    rebuild, (fields,) = o.__reduce__()
    assert rebuild == impl.Output._from_fields and fields == o.to_dict()
    back = pickle.loads(pickle.dumps(o))
    assert back == o and hash(back) == hash(o) and back is not o
    assert impl.Output._from_fields(o.to_dict()) == o
    # AND an output with another value is unequal
    # (gyros: a field no other constrains; a flipped sign bit now disagrees with the motors)
    other = dict(fields, gyros=(fields["gyros"][0] ^ 1,) + fields["gyros"][1:])
    assert impl.Output._from_fields(other) != o


@pytest.mark.parametrize(("key", "value", "match"), [
    ("motors", (16, 0, 0, 0, 0, 0, 0, 0), r'fields\["motors"\]\[0\] = 16 is outside -15\.\.15'),
    ("signs", True, r'fields\["signs"\] = True is not an integer'),
    ("reversal", 1, r'fields\["reversal"\] must be True or False'),
    ("zero_step_ports", (1, 2, 3, 4, 300), r'fields\["zero_step_ports"\]\[4\] = 300 is outside 0\.\.255'),
    ("roll", "x", r'fields\["roll"\] = .x. is not a number'),
    ("k", (1.0, 2.0), r'fields\["k"\] must have 3 values'),
    ("pgauge", None, r'fields\["pgauge"\] must be a sequence of 4 integers'),
    ("prop", (99, 0, 0), r'fields\["prop"\]\[0\] = 99 is outside -15\.\.15'),
    ("depth", (0, 0, -16), r'fields\["depth"\]\[2\] = -16 is outside -15\.\.15'),
    ("gyros", (5000, 0, 0), r'fields\["gyros"\]\[0\] = 5000 is outside 0\.\.4095'),
    ("pgauge", (0, 0, 0, 20000), r'fields\["pgauge"\]\[3\] = 20000 is outside -4095\.\.8190'),
    # docs/controller.md §7: each gauge as RdAtoD adjusts it (pgauge[2] is the raw count)
    ("pgauge", (2048, 2048, 16000, 2573), r'fields\["pgauge"\]\[2\] = 16000 is outside 0\.\.4095'),
    ("pgauge", (-8191, 2048, 2048, 2048), r'fields\["pgauge"\]\[0\] = -8191 is outside -8190\.\.12285'),
    ("pgauge", (2048, -4096, 2048, 2048), r'fields\["pgauge"\]\[1\] = -4096 is outside -4095\.\.8190'),
    ("esum", (1e9, 0.0), r'fields\["esum"\]\[0\] = 1000000000 is outside -200\.\.200'),
    ("roll", float("nan"), r'fields\["roll"\] = NaN is outside -180\.00015203962414\.\.180\.00015203962414'),
    ("pitch", 90.5, r'fields\["pitch"\] = 90\.5 is outside -90\.00007601981207\.\.90\.00007601981207'),
    ("theta_e", float("inf"), r'fields\["theta_e"\] = inf is outside 0\.\.180\.00015203962414'),
    ("k", (0.0, float("nan"), 0.0), r'fields\["k"\]\[1\] = NaN is not finite'),
    ("reversal", True, r'fields\["reversal"\] = True disagrees with fields\["flips"\] = 0'),
])
def test_output_from_fields_checks_every_field(impl, key, value, match):
    # GIVEN an output's fields with one damaged WHEN rebuilt THEN ValueError names the field
    fields = impl.Controller().step([2048] * 4, [2048] * 3).to_dict()
    with pytest.raises(ValueError, match=match):
        impl.Output._from_fields(dict(fields, **{key: value}))


@pytest.mark.parametrize("gauges, euler", [
    ([2048, 2048, 2100, 2000], (0, 0)),     # upside down: γc = atan2(0, −100) = π, roll 180.000152° (PI = 3.14159)
    ([2000, 2000, 3000, 3000], (0, 0)),     # on end: q2 = 0, βc = −π/2, pitch −90.000076°
    ([2048, 2048, 2100, 2000], (0, -90)),   # upside down, desired nose down: θe 180.000152°
])
def test_outputs_at_the_ends_of_their_ranges_unpickle(impl, gauges, euler):
    # GIVEN a vehicle upside down or on end, or a half turn from its set point, WHEN stepped
    # THEN its output, whose angles pass 180° and 90° by the listing's π, unpickles equal
    c = impl.Controller()
    c.set_panel(0xEC)
    c.set_euler(*euler)
    o = c.step(gauges, [2048] * 3)
    assert abs(o.roll) > 180 or abs(o.pitch) > 90 or o.theta_e > 180
    assert pickle.loads(pickle.dumps(o)) == o


def test_both_implementations_name_the_same_first_bad_field():
    # GIVEN an output's fields with two damaged (and one missing), in the same dict for both
    import astro.reference as ref
    import astro_core as core

    fields = core.Controller().step([2048] * 4, [2048] * 3).to_dict()
    bad = dict(fields, motors=(99,) + fields["motors"][1:], esum=(500.0, 0.0))
    gone = {k: v for k, v in bad.items() if k != "motors"}
    for damaged in (bad, gone):
        # WHEN each rebuilds an Output THEN both refuse it naming the same field first
        msgs = []
        for impl in (core, ref):
            with pytest.raises(ValueError) as e:
                impl.Output._from_fields(damaged)
            msgs.append(str(e.value))
        assert msgs[0] == msgs[1] and '"motors"' in msgs[0], msgs


def test_output_from_fields_refuses_a_non_dict(impl):
    with pytest.raises(ValueError, match="fields must be a dict, got list"):
        impl.Output._from_fields([])


def test_the_extremes_calls_can_leave_are_accepted(impl):
    # GIVEN a controller set to (−255°, 255°) and its sums at the clamp, as stepping leaves them
    c = impl.Controller()
    c.set_euler(roll=-255, pitch=255)
    s = dict(c.__getstate__(), esum=(200.0, -200.0), ddepth=8190)
    # WHEN loaded THEN it is taken as it is
    c.__setstate__(s)
    assert c.__getstate__() == s
    # AND so are the other ends of every counted entry (docs/controller.md §7)
    for ends in (dict(ddepth=-4095, pgadj=(-4095,) * 3, gyroadj=(-2047, -2048, -2047), last_pgauge=(-8190, -4095, 0, -4095)),
                 dict(ddepth=8190, pgadj=(4095,) * 3, gyroadj=(2048, 2047, 2048), last_pgauge=(12285, 8190, 4095, 8190))):
        c.__setstate__(dict(s, **ends))
        assert c.__getstate__() == dict(s, **ends)


# --- fields against each other (docs/controller.md §7: only what a cycle can produce) ---------

def _reversing_output(impl):
    """A cycle that reverses motors: flips, a zero step, negative motors."""
    c = impl.Controller()
    c.set_panel(0xEC)
    c.set_euler(roll=45, pitch=0)
    o = c.step([2048, 2048, 1523, 2573], [2048, 2048, 2048])
    assert o.reversal and any(m < 0 for m in o.motors)
    return o.to_dict()


def _flip_a_sign(f):
    return dict(f, signs=f["signs"] ^ (1 << next(i for i, m in enumerate(f["motors"]) if m < 0)))


def _other_port_words(f):
    return dict(f, port_words=(f["port_words"][0] ^ 1,) + f["port_words"][1:])


@pytest.mark.parametrize(("damage", "match"), [
    (_flip_a_sign, r'fields\["signs"\] = \d+ disagrees with fields\["motors"\]'),
    (lambda f: dict(f, signs=0), r'fields\["signs"\] = 0 disagrees with fields\["motors"\]'),
    (lambda f: dict(f, flips=0), r'fields\["reversal"\] = True disagrees with fields\["flips"\] = 0'),
    (_other_port_words, r'fields\["port_words"\] = \(.*\) disagrees with fields\["motors"\]'),
    (lambda f: dict(f, zero_step_ports=None), r'fields\["zero_step_ports"\] = None disagrees with fields\["reversal"\] = True'),
    (lambda f: dict(f, zero_step_ports=f["port_words"]), r'fields\["zero_step_ports"\] = \(.*\) disagrees with fields\["motors"\] and fields\["flips"\]'),
    (lambda f: dict(f, flips=0, reversal=False), r'fields\["zero_step_ports"\] = \(.*\) disagrees with fields\["reversal"\] = False'),
], ids=["sign-bit", "signs-0", "flips-0", "port-words", "no-zero-step", "wrong-zero-step", "zero-step-no-reversal"])
def test_output_from_fields_refuses_fields_no_cycle_produces_together(impl, damage, match):
    # GIVEN a reversing cycle's fields with one made to disagree with the others
    bad = damage(_reversing_output(impl))
    # WHEN rebuilt THEN ValueError names the field that disagrees
    with pytest.raises(ValueError, match=match):
        impl.Output._from_fields(bad)


@pytest.mark.parametrize("damage", [
    _flip_a_sign, _other_port_words,
    lambda f: dict(f, zero_step_ports=None, port_words=(0,) * 5),
    lambda f: dict(f, flips=0, reversal=False, signs=0),
    lambda f: dict(f, zero_step_ports=(0,) * 5, reversal=False),
], ids=["sign-bit", "port-words", "two-bad", "three-bad", "two-bad-2"])
def test_both_implementations_name_the_same_field_that_disagrees(damage):
    # GIVEN the same damaged fields for both implementations
    bad = damage(_reversing_output(astro_core))
    msgs = []
    for impl in (astro_core, reference):
        # WHEN each rebuilds an Output THEN both refuse it with the same message
        with pytest.raises(ValueError) as e:
            impl.Output._from_fields(bad)
        msgs.append(str(e.value))
    assert msgs[0] == msgs[1], msgs


def test_every_output_real_cycles_produce_is_accepted_by_both():
    # GIVEN random cycles of a controller whose panel, set point and inputs keep changing
    # (power off keeping old signs, zero resets, reversals)
    import random

    rnd = random.Random(1990)
    for impl in (astro_core, reference):
        c = impl.Controller()
        for _ in range(3000 if impl is astro_core else 600):
            if rnd.random() < 0.1:
                c.set_panel(rnd.choice([0x00, 0x04, 0x84, 0xEC, 0xFC, 0x1E, 0x9E, rnd.randrange(256)]))
            if rnd.random() < 0.05:
                c.set_euler(rnd.randrange(-255, 256), rnd.randrange(-255, 256))
            g = [rnd.randrange(4096) if rnd.random() < 0.3 else 2048 + rnd.randrange(-80, 81) for _ in range(4)]
            r = [rnd.randrange(4096) for _ in range(3)]
            o = c.step(g, r, thc=[rnd.randrange(256) for _ in range(3)], rhc=[rnd.randrange(256) for _ in range(3)])
            # WHEN its fields are rebuilt THEN both implementations take them
            for rebuild in (astro_core, reference):
                rebuild.Output._from_fields(o.to_dict())


# --- unknown entries ---------------------------------------------------------------------

@pytest.mark.parametrize(("extra", "match"), [
    ({"panle": 0}, r"^state has an unknown entry 'panle' \(did you mean 'panel'\?\)$"),
    ({"old_sign": 0}, r"^state has an unknown entry 'old_sign' \(did you mean 'old_signs'\?\)$"),
    ({"version": 2}, r"^state has an unknown entry 'version'$"),
    ({3: 0}, r'^state has an unknown entry 3$'),
])
def test_a_state_with_an_unknown_entry_is_refused_by_name(impl, extra, match):
    # GIVEN a used controller's state with an entry no state has
    c = used(impl)
    before = c.__getstate__()
    # WHEN restored THEN ValueError names the entry (with the nearest known one) and nothing changed
    with pytest.raises(ValueError, match=match):
        c.__setstate__(dict(before, **{}) | extra)
    assert c.__getstate__() == before


def test_a_state_with_an_unknown_gain_is_refused_by_name(impl):
    s = impl.Controller().__getstate__()
    s["gains"] = dict(s["gains"], dept=(1, 2, 3))
    with pytest.raises(ValueError, match=r'^state\["gains"\] has an unknown entry \'dept\' \(did you mean \'depth\'\?\)$'):
        impl.Controller().__setstate__(s)


@pytest.mark.parametrize(("extra", "match"), [
    ({"flip": 0}, r"^fields has an unknown entry 'flip' \(did you mean 'flips'\?\)$"),
    ({"motor_levels": 0}, r"^fields has an unknown entry 'motor_levels'$"),
])
def test_fields_with_an_unknown_entry_are_refused_the_same_in_both(extra, match):
    fields = astro_core.Controller().step([2048] * 4, [2048] * 3).to_dict() | extra
    for impl in (astro_core, reference):
        with pytest.raises(ValueError, match=match):
            impl.Output._from_fields(fields)


def test_a_bank_state_with_an_unknown_entry_is_refused_naming_its_index(impl):
    good = impl.Controller().__getstate__()
    with pytest.raises(ValueError, match=r"^states\[1\] has an unknown entry 'esums' \(did you mean 'esum'\?\)$"):
        impl.ControllerBank(2).__setstate__([good, dict(good, esums=(0.0, 0.0))])
