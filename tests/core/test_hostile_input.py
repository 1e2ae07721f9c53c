"""Hostile input to the core and the reference alike: what a user's slip must not do (panic,
wrap, hang, swallow Ctrl-C, or say RuntimeError where the contract says ValueError)."""

import copy
import itertools
import threading

import astro_core
import numpy as np
import pytest

import astro.reference as reference

LEVEL = [2048] * 4
REST = [2048] * 3
IMPLS = [astro_core, reference]


def _interrupted():
    yield 2048
    raise KeyboardInterrupt


@pytest.mark.parametrize("mod", IMPLS, ids=["core", "reference"])
def test_interrupt_while_reading_a_sequence_is_not_turned_into_a_value_error(mod):
    # GIVEN a gauges iterable that is interrupted half way (Ctrl-C while it is being read)
    # WHEN stepped THEN the KeyboardInterrupt reaches the caller as it is
    with pytest.raises(KeyboardInterrupt):
        mod.step(mod.Controller(), _interrupted(), REST)


@pytest.mark.parametrize("mod", IMPLS, ids=["core", "reference"])
@pytest.mark.parametrize("junk", [[True] * 4, [np.True_] * 4, {1, 2, 3, 4}, {1: 1, 2: 2, 3: 3, 4: 4}, "2048"], ids=repr)
def test_bools_and_unordered_containers_are_not_gauge_counts(mod, junk):
    # GIVEN bools (ints to Python), a set or dict (no order), a string WHEN given as gauges
    # THEN ValueError naming gauges
    with pytest.raises(ValueError, match="gauges"):
        mod.step(mod.Controller(), junk, REST)


@pytest.mark.parametrize("mod", IMPLS, ids=["core", "reference"])
def test_an_endless_iterator_is_refused_not_read_forever(mod):
    # GIVEN an endless iterator of valid counts WHEN given as gauges THEN a prompt ValueError
    with pytest.raises(ValueError, match="gauges must have 4 values"):
        mod.step(mod.Controller(), itertools.repeat(2048), REST)


@pytest.mark.parametrize("mod", IMPLS, ids=["core", "reference"])
def test_a_bool_gain_or_panel_is_refused(mod):
    c = mod.Controller()
    with pytest.raises(ValueError, match="panel"):
        c.set_panel(True)
    with pytest.raises(ValueError, match=r"p\[0\]"):
        c.set_gains(p=(True, 8, 8))


def test_bool_arrays_are_refused_by_the_batch_call_as_by_step():
    c = astro_core.Controller()
    with pytest.raises(ValueError, match="gauges"):
        astro_core.step_batch(c, np.ones((5, 4), bool), np.ones((5, 3), int))


def test_empty_lists_are_a_batch_of_zero_rows():
    # GIVEN empty lists (numpy reads them as float64 of shape (0,)) WHEN batched
    out = astro_core.step_batch(astro_core.Controller(), [], [])
    # THEN zero rows, not a dtype complaint
    assert out["motors"].shape == (0, 8)
    with pytest.raises(ValueError, match="gauges must have shape"):
        astro_core.step_batch(astro_core.Controller(), np.zeros((0, 5), int), np.zeros((0, 3), int))


def test_bank_controller_needs_an_index_in_range():
    # GIVEN banks of 0 and 3 controllers
    # WHEN a copy is asked for with no index, or any index of an empty bank
    # THEN ValueError naming the index (it used to panic, or return controller 0)
    with pytest.raises(ValueError, match="index"):
        astro_core.ControllerBank(3).controller(None)
    with pytest.raises(ValueError, match="empty"):
        astro_core.ControllerBank(0).controller(0)
    with pytest.raises(ValueError, match="index = 3 is outside 0..2"):
        astro_core.ControllerBank(3).controller(3)


def test_bank_arguments_are_named_as_given():
    with pytest.raises(ValueError, match="not both"):
        astro_core.ControllerBank(n=5, controllers=[astro_core.Controller()])
    with pytest.raises(ValueError, match=r"controllers\[0\] must be an astro_core.Controller"):
        astro_core.ControllerBank(controllers=[1])


def test_array_conversion_code_finds_the_controllers_unlocked():
    # GIVEN gauges whose __array__ copies the very controllers being stepped (user code runs
    # while the inputs are converted)
    c = astro_core.Controller()

    class Gauges:
        def __array__(self, dtype=None, copy=None):
            astro_core.ControllerBank(controllers=[c])
            c.panel  # noqa: B018
            return np.full((1, 4), 2048)

    # WHEN stepped as a bank THEN the conversion runs before any lock is taken: no panic,
    # no error, one row
    out = astro_core.step_bank([c], Gauges(), np.full((1, 3), 2048))
    assert out["motors"].shape == (1, 8)


def test_a_controller_busy_in_a_batch_says_so_with_a_value_error():
    # GIVEN a long batch of one controller running in another thread (the GIL is released)
    c = astro_core.Controller()
    c.set_panel(0xEC)
    n = 2_000_000
    g, r = np.full((n, 4), 2048), np.full((n, 3), 2048)
    t = threading.Thread(target=astro_core.step_batch, args=(c, g, r), kwargs={"fields": ("signs",)})
    seen = []
    t.start()
    # WHEN this thread reads and writes it meanwhile
    while t.is_alive():
        for call in (lambda: c.panel, lambda: c.set_panel(0xEC), c.copy, lambda: repr(c)):
            try:
                call()
            except ValueError as e:
                seen.append(str(e))
            # anything else (pyo3's RuntimeError "Already borrowed") fails the test
    t.join()
    # THEN every refusal was a ValueError that says the controller is in use, and some came
    assert seen, "the batch ended before any call overlapped it"
    assert all("in use" in m for m in seen), seen[:3]


def test_output_hashes_copies_and_shows_every_field():
    c = astro_core.Controller()
    c.set_panel(0xEC)
    # GIVEN the same cycle on two copies WHEN stepped THEN equal outputs that hash equal
    o = c.copy().step([2000, 2010, 2030, 2040], [2100, 2000, 1990])
    o2 = c.copy().step([2000, 2010, 2030, 2040], [2100, 2000, 1990])
    assert o == o2 and hash(o) == hash(o2) and len({o, o2}) == 1
    assert o != c.copy().step(LEVEL, REST)
    # read-only, so copies are the object itself
    assert copy.copy(o) is o and copy.deepcopy(o) is o
    text = repr(o)
    for name in o.to_dict():
        assert f"{name}=" in text, name
    assert "motors=(" in text  # tuples, as the attribute is


def test_controller_deepcopy_takes_memo_by_name():
    c = astro_core.Controller()
    c.set_panel(0x80)
    d = c.__deepcopy__(memo={})
    assert d.panel == 0x80 and d is not c


def _used_controller():
    c = astro_core.Controller()
    c.set_euler(30, -20)
    c.set_panel(0x1E)  # zero reset: gyros and all three gauge pairs
    c.step([2000, 2011, 2030, 2042], [2100, 1990, 2000])
    c.set_panel(0xEC)
    for i in range(15):
        c.step([2000 + 9 * i, 2010, 2040 - 3 * i, 2030], [2048 + i, 2000, 2100 - i], rhc=[0x80, 0x60, 0x80])
    return c


def test_a_pickled_controller_steps_on_exactly_like_the_original():
    import pickle

    # GIVEN a controller with zeros, a hold depth, integral sums and reversal state
    c = _used_controller()
    # WHEN pickled and unpickled
    back = pickle.loads(pickle.dumps(c))
    # THEN the same state, and the same next outputs
    assert back.__getstate__() == c.__getstate__()
    for i in range(10):
        g, r = [2100 - 5 * i, 2010, 2000 + 7 * i, 2030], [2000 + 3 * i, 2048, 2060]
        assert back.step(g, r) == c.step(g, r)


def test_outputs_and_banks_pickle_by_value():
    import pickle

    o = _used_controller().step([2040, 2000, 2010, 2050], [2000, 2100, 2048])
    assert pickle.loads(pickle.dumps(o)) == o
    bank = astro_core.ControllerBank(controllers=[_used_controller(), astro_core.Controller()])
    back = pickle.loads(pickle.dumps(bank))
    assert len(back) == 2
    assert back.controller(0).__getstate__() == bank.controller(0).__getstate__()
    assert back.controller(1).__getstate__() == astro_core.Controller().__getstate__()


@pytest.mark.parametrize(
    ("key", "value", "match"),
    [
        ("panel", 300, r"state.panel = 300 is outside 0..255"),
        ("profile", "improved", r"state.profile = .improved. is not known"),
        ("esum", (float("nan"), 0.0), r"esum\[0\] = NaN is not finite"),
        ("gains", {"p": (8, 8), "d": (8, 8, 10), "i": (6, 7), "depth": (40, 40, 40)}, r"state.gains.p must have 3 values"),
        ("capture_pending", 1, r"capture_pending must be True or False"),
    ],
)
def test_a_damaged_state_is_refused_by_name_and_changes_nothing(key, value, match):
    c = _used_controller()
    before = c.__getstate__()
    bad = dict(before, **{key: value})
    with pytest.raises(ValueError, match=match):
        c.__setstate__(bad)
    assert c.__getstate__() == before


@pytest.mark.parametrize("call", ["set_panel", "set_euler", "set_gains", "controller"])
def test_a_bank_replaced_while_its_arguments_are_read_is_an_error_not_a_panic(call):
    # GIVEN a bank of 3, and an index (or gain) whose __index__ empties the bank
    bank = astro_core.ControllerBank(3)

    class Emptying:
        def __index__(self):
            bank.__setstate__([])
            return 2

    # WHEN a method reads it THEN ValueError (it was pyo3's PanicException: index out of bounds)
    with pytest.raises(ValueError, match="changed while its arguments were read"):
        if call == "set_panel":
            bank.set_panel(0x80, index=Emptying())
        elif call == "set_euler":
            bank.set_euler(10, 0, index=Emptying())
        elif call == "set_gains":
            bank.set_gains(p=(Emptying(), 8, 8))
        else:
            bank.controller(Emptying())


def test_an_empty_bank_still_checks_its_gains():
    # GIVEN a bank of no controllers WHEN given a bad gain THEN refused, as the reference does
    with pytest.raises(ValueError, match=r"p\[2\] = 300 is outside 0..255"):
        astro_core.ControllerBank(0).set_gains(p=(1, 2, 300))


@pytest.mark.parametrize("protocol", range(0, 6))
def test_a_controller_pickles_with_every_protocol_bit_for_bit(protocol):
    import pickle

    # GIVEN a used controller (docs/controller.md §7: Controllers pickle)
    c = _used_controller()
    # WHEN pickled with protocol 0..5
    back = pickle.loads(pickle.dumps(c, protocol))
    # THEN the same state, and the same next outputs, bit for bit
    assert type(back) is astro_core.Controller and back.__getstate__() == c.__getstate__()
    for i in range(5):
        g, r = [2100 - 5 * i, 2010, 2000 + 7 * i, 2030], [2000 + 3 * i, 2048, 2060]
        assert back.step(g, r) == c.step(g, r)


def test_a_2d_memoryview_for_gains_is_a_value_error_naming_the_argument():
    # GIVEN a 2-D memoryview of six bytes (shape (2, 3))
    c = astro_core.Controller()
    view = memoryview(bytes(6)).cast("B", (2, 3))
    # WHEN given as the P gains THEN ValueError naming p (not NotImplementedError), nothing changed
    with pytest.raises(ValueError, match=r"^p must "):
        c.set_gains(p=view)
    with pytest.raises(ValueError, match=r"^p must "):
        c.set_gains(p=memoryview(bytes(6)).cast("B", (3, 2)))
    assert c.gains["p"] == (8, 8, 8)
    # AND a 1-D memoryview of bytes is still read as gain bytes
    c.set_gains(p=memoryview(b"\x09\x08\x07"))
    assert c.gains["p"] == (9, 8, 7)


@pytest.mark.parametrize("call", ["step_batch", "step_bank"])
def test_a_masked_array_with_a_masked_count_is_refused_naming_it(call):
    # GIVEN gauges as a masked array with one masked count (numpy's conversion drops the mask)
    g = np.ma.masked_array([[2048, 2048, 1523, 2573]], mask=[[0, 0, 1, 0]])
    run = {
        "step_batch": lambda impl, gg: impl.step_batch(impl.Controller(), gg, [REST]),
        "step_bank": lambda impl, gg: impl.step_bank([impl.Controller()], gg, [REST]),
    }[call]
    # WHEN stepped THEN both implementations refuse it naming the first masked element
    for impl in IMPLS:
        with pytest.raises(ValueError, match=r"^gauges\[0, 2\] = masked is not an integer$"):
            run(impl, g)
    # AND a masked array with nothing masked is its values
    clear = np.ma.masked_array([[2048, 2048, 1523, 2573]], mask=[[0, 0, 0, 0]])
    out = run(astro_core, clear)
    assert out["pgauge"].tolist() == [[2048, 2048, 1523, 2573]]


@pytest.mark.parametrize("gauges, match", [
    ([[10**30, 1, 2, 3]], r"^gauges\[0, 0\] = 1000000000000000000000000000000 is outside 0\.\.4095$"),
    ([[10**200, 1, 2, 3]], r"^gauges\[0, 0\] = 10{79}… is outside 0\.\.4095$"),
    ([[1, 2, 3, 4], [1, None, 3, 4]], r"^gauges\[1, 1\] = None is not an integer$"),
    (None, r"^gauges is required: an integer array of shape \(N, 4\), got None$"),
])
def test_a_batch_element_numpy_keeps_as_an_object_is_named_as_step_names_it(gauges, match):
    # GIVEN gauges numpy can only hold as Python objects (an int beyond 64 bits, a None), or None
    # WHEN stepped as a batch THEN the message is the element's own, not "dtype('O')"
    with pytest.raises(ValueError, match=match):
        astro_core.step_batch(astro_core.Controller(), gauges, [REST] * (1 if gauges is None else len(gauges)))


def test_an_object_array_of_valid_counts_steps_as_the_same_integers():
    # GIVEN an object array of ordinary ints WHEN stepped THEN as the int64 array would be
    rows = np.array([[2048, 2048, 1523, 2573]], dtype=object)
    a = astro_core.step_batch(astro_core.Controller(), rows, [REST])
    b = astro_core.step_batch(astro_core.Controller(), rows.astype(np.int64), [REST])
    assert all(np.array_equal(a[k], b[k]) for k in a)
