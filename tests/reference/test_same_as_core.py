"""The reference and the core answer the same input the same way ("the same API shape so
tests can swap one for the other"): the same value, or the same exception type and message
(docs/controller.md §8, §11)."""

import warnings

import astro_core
import numpy as np
import pytest

import astro.reference as reference

G = [2048, 2048, 1523, 2573]
R = [2048, 2048, 2048]
GA = np.array([G, G])
RA = np.array([R, R])
VIEW = memoryview(b"\x00\x00")  # one object: its repr holds its address


class FloatTypeError(float):
    """A float whose __float__ refuses (TypeError): the value it holds is still 3.0."""

    def __float__(self):
        raise TypeError("no float for you")


class FloatValueError(float):
    def __float__(self):
        raise ValueError("no float for you")


class HalfTypeError(float):
    def __float__(self):
        raise TypeError("no float for you")


def _outcome(mod, call):
    """("ok", value) or (exception type, message) of ``call(mod)``."""
    try:
        result = call(mod)
    except Exception as e:  # noqa: BLE001: compared, not swallowed
        return type(e), str(e)
    if isinstance(result, dict) and "motors" in result:  # batch fields: arrays or rows
        result = {k: np.asarray(v).tolist() for k, v in result.items()}
    return "ok", result


def _panel_after(mod, value):
    c = mod.Controller()
    c.set_panel(value)
    return c.panel


def _panel_set(c, panel):
    c.set_panel(panel)
    return c


def _gains_after(mod, **kw):
    c = mod.Controller()
    c.set_gains(**kw)
    return c.gains


def _motors(mod, gauges, gyros=R):
    return mod.step(mod.Controller(), gauges, gyros).motors


def _restored(mod, **entries):
    """A fresh controller's state with ``entries`` added or replaced, restored: its state."""
    c = mod.Controller()
    c.__setstate__(c.__getstate__() | entries)
    return c.__getstate__()


def _gains_restored(mod, **entries):
    s = mod.Controller().__getstate__()
    s["gains"] = s["gains"] | entries
    c = mod.Controller()
    c.__setstate__(s)
    return c.__getstate__()


def _from_fields(mod, **entries):
    fields = astro_core.Controller().step(G, R).to_dict() | entries
    return mod.Output._from_fields(fields).to_dict()


CASES = {
    # 3a: a float subclass whose __float__ raises: the core reads the value the float holds
    "panel-float-subclass-TypeError": lambda mod: _panel_after(mod, FloatTypeError(3.0)),
    "panel-float-subclass-ValueError": lambda mod: _panel_after(mod, FloatValueError(3.0)),
    "panel-float-subclass-not-whole": lambda mod: _panel_after(mod, HalfTypeError(3.5)),
    "euler-float-subclass": lambda mod: mod.Controller().set_euler(FloatTypeError(3.0), 0),
    "gain-float-subclass": lambda mod: _gains_after(mod, p=[FloatTypeError(3.0), 8, 8]),
    "gauge-float-subclass": lambda mod: _motors(mod, [FloatTypeError(2048.0), 2048, 1523, 2573]),
    "gauge-float-subclass-out-of-range": lambda mod: _motors(mod, [FloatTypeError(5000.0), 2048, 1523, 2573]),
    # 3b: the batch calls read their arrays as numpy does
    "batch-object-dtype-gauges": lambda mod: mod.step_batch(mod.Controller(), GA.astype(object), RA),
    "batch-object-dtype-gyros": lambda mod: mod.step_batch(mod.Controller(), GA, RA.astype(object)),
    "batch-bool-dtype": lambda mod: mod.step_batch(mod.Controller(), GA.astype(bool), RA),
    "batch-(0, 5)": lambda mod: mod.step_batch(mod.Controller(), np.zeros((0, 5)), np.zeros((0, 3))),
    "batch-1-D": lambda mod: mod.step_batch(mod.Controller(), np.zeros(4), np.zeros((1, 3))),
    "batch-3-D": lambda mod: mod.step_batch(mod.Controller(), np.zeros((2, 4, 1)), RA),
    "batch-list-wrong-width": lambda mod: mod.step_batch(mod.Controller(), [[1, 2, 3, 4, 5]], [R]),
    "batch-list-1-D": lambda mod: mod.step_batch(mod.Controller(), G, [R]),
    "batch-ragged-list": lambda mod: mod.step_batch(mod.Controller(), [G, G + [1]], [R, R]),
    "batch-thc-wrong-width": lambda mod: mod.step_batch(mod.Controller(), GA, RA, thc=np.zeros((2, 2))),
    "batch-object-dtype-huge": lambda mod: mod.step_batch(mod.Controller(), np.array([[10**30, 1, 2, 3]], object), RA[:1]),
    "batch-none-gyros": lambda mod: mod.step_batch(mod.Controller(), GA, None),
    "batch-unknown-field": lambda mod: mod.step_batch(mod.Controller(), GA, RA, fields=["motorz"]),
    "batch-unknown-field-quote": lambda mod: mod.step_batch(mod.Controller(), GA, RA, fields=['a"b\n']),
    "batch-unknown-field-long": lambda mod: mod.step_batch(mod.Controller(), GA, RA, fields=["m" * 300]),
    "bank-object-dtype": lambda mod: mod.step_bank(mod.ControllerBank(2), GA.astype(object), RA),
    "batch-empty-object-1-D": lambda mod: len(mod.step_batch(mod.Controller(), np.zeros(0, object), np.zeros((0, 3)))["motors"]),
    # 3c: a list or a tuple too long is counted; another iterable is read one item past
    "list-too-long": lambda mod: _motors(mod, G, R + [2048]),
    "tuple-too-long": lambda mod: _motors(mod, tuple(G) + (1,)),
    "gains-list-too-long": lambda mod: _gains_after(mod, p=[1] * 5),
    "iterator-too-long": lambda mod: _motors(mod, iter(G + [1])),
    "ndarray-too-long": lambda mod: _motors(mod, np.array(G + [1])),
    "bytes-too-long": lambda mod: _gains_after(mod, i=b"\x01\x02\x03"),
    # 4: a 2-D memoryview is its rows, as a 2-D ndarray
    "gains-2-D-ndarray": lambda mod: _gains_after(mod, p=np.zeros((2, 3), int)),
    # an unknown key is shown by its repr in both, on one line, whatever it holds
    "state-unknown-key-quote": lambda mod: _restored(mod, **{'a"b': 0}),
    "state-unknown-key-newline": lambda mod: _restored(mod, **{"x\ny": 0}),
    "state-unknown-key-apostrophe": lambda mod: _restored(mod, **{"it's": 0}),
    "state-unknown-key-backslash": lambda mod: _restored(mod, **{"a\\b": 0}),
    "state-unknown-key-control": lambda mod: _restored(mod, **{"\x01\t": 0}),
    "state-unknown-key-non-ascii": lambda mod: _restored(mod, **{"pan\u00e9l": 0}),
    "state-unknown-key-long": lambda mod: _restored(mod, **{"x" * 200: 0}),
    "state-unknown-key-near": lambda mod: _restored(mod, panle=0),
    "state-unknown-key-int": lambda mod: _restored(mod, **{3: 0}),
    "gains-unknown-key-quote": lambda mod: _gains_restored(mod, **{'de"pth': (1, 2, 3)}),
    "fields-unknown-key-newline": lambda mod: _from_fields(mod, **{"flips\n": 0}),
    # bytes are integers to Python: never read as sums, angles or gains k
    "state-esum-bytes": lambda mod: _restored(mod, esum=b"\x00\x00"),
    "state-esum-bytearray": lambda mod: _restored(mod, esum=bytearray(2)),
    "state-esum-memoryview": lambda mod: _restored(mod, esum=VIEW),
    "state-desired-bytes": lambda mod: _restored(mod, desired=b"\x00\x00"),
    "state-gains-bytes": lambda mod: _gains_restored(mod, i=b"\x01\x02"),
    "fields-esum-bytes": lambda mod: _from_fields(mod, esum=b"\x00\x00"),
    "fields-k-bytearray": lambda mod: _from_fields(mod, k=bytearray(3)),
    # a masked element is no number: refused by name, not read as NaN
    "state-esum-masked": lambda mod: _restored(mod, esum=np.ma.array([0.0, 1.0], mask=[0, 1])),
    "state-desired-masked-in-list": lambda mod: _restored(mod, desired=[np.ma.masked, 0.0]),
    "state-esum-masked-nothing": lambda mod: _restored(mod, esum=np.ma.array([0.0, 1.0], mask=[0, 0])),
    "fields-k-masked": lambda mod: _from_fields(mod, k=np.ma.array([0.0, 1.0, 2.0], mask=[0, 0, 1])),
    "gyros-masked": lambda mod: _motors(mod, G, np.ma.array(R, mask=[0, 1, 0])),
    # a 0-d masked array hides its value as np.ma.masked does (masked_invalid, masked_greater)
    "gyros-0-d-masked": lambda mod: _motors(mod, G, [np.ma.array(4000, mask=True), 2048, 2048]),
    "state-esum-0-d-masked": lambda mod: _restored(mod, esum=[np.ma.array(5.0, mask=True), 0.0]),
    "gyros-0-d-unmasked": lambda mod: _motors(mod, G, [np.ma.array(2048, mask=False), 2048, 2048]),
    # 3d: reprs
    "bank-repr": lambda mod: repr(mod.ControllerBank(3)),
    "controller-repr": lambda mod: repr(_panel_set(mod.Controller(), 0xEC)),
    "empty-bank-repr": lambda mod: repr(mod.ControllerBank(0)),
}


@pytest.mark.parametrize("call", CASES.values(), ids=CASES.keys())
def test_given_an_input_when_given_to_both_then_they_answer_alike(call):
    # GIVEN an input WHEN the core and the reference take it (a numpy warning an error: an
    # input is refused or read, not read as something else with a warning)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        core = _outcome(astro_core, call)
        ref = _outcome(reference, call)
    # THEN the same value, or the same exception type and message
    assert ref == core


def test_given_a_float_subclass_whose_float_raises_then_its_value_is_used():
    # GIVEN a float subclass holding 236.0 whose __float__ raises TypeError
    c = reference.Controller()
    # WHEN it is the panel THEN the value it holds is taken, no TypeError escapes
    c.set_panel(FloatTypeError(236.0))
    assert c.panel == 236
    # AND one holding 3.5 is refused as 3.5 is, naming the argument
    with pytest.raises(ValueError, match=r"^roll = 3\.5 is not an integer$"):
        c.set_euler(HalfTypeError(3.5), 0)


def test_given_a_too_long_list_then_the_message_counts_its_values():
    with pytest.raises(ValueError, match=r"^gyros must have 3 values, got 4$"):
        reference.step(reference.Controller(), G, R + [2048])


def test_given_an_object_or_wrongly_shaped_array_then_step_batch_reads_or_refuses_it_naming_it():
    c = reference.Controller()
    # an object array is read element by element, as the core reads it: the element is named
    assert len(reference.step_batch(c, GA.astype(object), RA)["motors"]) == len(GA)
    bad = GA.astype(object)
    bad[0, 2] = 10**30
    with pytest.raises(ValueError, match=r"^gauges\[0, 2\] = 1000.* is outside 0\.\.4095$"):
        reference.step_batch(c, bad, RA)
    with pytest.raises(ValueError, match=r"^gauges must be an integer array of shape \(N, 4\), got dtype dtype\('bool'\)$"):
        reference.step_batch(c, GA > 0, RA)
    with pytest.raises(ValueError, match=r"^gauges must have shape \(N, 4\), got shape \(0, 5\)$"):
        reference.step_batch(c, np.zeros((0, 5)), np.zeros((0, 3)))


def test_given_a_2d_memoryview_for_gains_then_both_refuse_it_by_name():
    # GIVEN a (2, 3) and a (4, 3) memoryview, which Python cannot iterate (NotImplementedError)
    for shape in ((2, 3), (4, 3)):
        view = memoryview(bytes(shape[0] * shape[1])).cast("B", shape)
        # WHEN given as p THEN both implementations refuse it with the same message naming p
        with pytest.raises(ValueError) as core:
            astro_core.Controller().set_gains(p=view)
        with pytest.raises(ValueError, match=r"^p must be a sequence of 3 integers, got a 2-D memoryview$") as ref:
            reference.Controller().set_gains(p=view)
        assert str(ref.value) == str(core.value)


def test_given_a_bank_then_its_repr_is_the_cores():
    assert repr(reference.ControllerBank(3)) == "ControllerBank(3 controllers)" == repr(astro_core.ControllerBank(3))


@pytest.mark.parametrize(("key", "shown"), [
    ('a"b', """'a"b'"""),
    ("x\ny", r"'x\ny'"),
    ("it's", """"it's\""""),
    ("panle", "'panle' (did you mean 'panel'?)"),
    (3, "3"),
])
def test_given_an_unknown_key_then_both_show_its_repr_on_one_line(key, shown):
    # GIVEN a state with an unknown key holding a quote, a newline, an apostrophe, or none
    for mod in (astro_core, reference):
        c = mod.Controller()
        # WHEN restored THEN the key is shown as Python's repr shows it, one line
        with pytest.raises(ValueError) as e:
            c.__setstate__(c.__getstate__() | {key: 0})
        assert str(e.value) == f"state has an unknown entry {shown}", mod
        assert "\n" not in str(e.value)


def test_given_a_long_unknown_key_then_both_cut_its_repr_to_80_characters():
    for mod in (astro_core, reference):
        c = mod.Controller()
        with pytest.raises(ValueError) as e:
            c.__setstate__(c.__getstate__() | {"x" * 200: 0})
        assert str(e.value) == "state has an unknown entry '" + "x" * 79 + "…", mod


@pytest.mark.parametrize("value", [b"\x00\x00", bytearray(2), memoryview(b"\x00\x00")])
def test_given_bytes_for_saved_sums_then_both_refuse_them_as_no_numbers(value):
    # GIVEN esum as bytes (integers 0..255 to Python, never sums: docs/controller.md §8)
    for mod in (astro_core, reference):
        c = mod.Controller()
        # WHEN restored THEN refused by name, as the core refuses them
        with pytest.raises(ValueError, match=r"^state\.esum must be a sequence of 2 numbers, got "):
            c.__setstate__(c.__getstate__() | {"esum": value})


def test_given_a_masked_saved_sum_then_both_refuse_it_by_name_without_a_warning():
    for mod in (astro_core, reference):
        c = mod.Controller()
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            with pytest.raises(ValueError, match=r"^state\.esum\[1\] = masked is not a number$"):
                c.__setstate__(c.__getstate__() | {"esum": np.ma.array([0.0, 1.0], mask=[0, 1])})
