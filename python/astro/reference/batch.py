"""Batch forms of the reference's step: the API shape of astro_core's batch calls.

``step_batch`` steps one controller through N samples in order, ``step_bank`` steps M
independent controllers one sample each, ``ControllerBank`` holds M controllers. Pure Python,
no numpy (the reference's rule): rows are read from any sequence of rows, numpy arrays
included, and each field comes back as a list with one entry per row, where astro_core
returns a numpy array of the same values (``zero_step_ports``: zeros where there was no
reversal, as the core's array). Every input is checked before any controller changes.
"""

from collections.abc import Mapping, Sequence, Set

from astro.scalars import shortened

from . import panel as sw
from . import validate
from .controller import Controller, Output
from .state import controller_state

FIELDS = tuple(Output.__dataclass_fields__)
NO_ZERO_STEP = (0, 0, 0, 0, 0)

# (argument, values a row, lo, hi)
_INPUTS = (("gauges", 4, 0, 4095), ("gyros", 3, 0, 4095), ("thc", 3, 0, 255), ("rhc", 3, 0, 255))


def _field_names(fields) -> tuple:
    if fields is None:
        return FIELDS
    if isinstance(fields, str):
        raise ValueError(f"fields must be a sequence of field names, got {fields!r}")
    try:
        names = list(fields)
    except TypeError:
        raise ValueError(f"fields must be a sequence of field names, got {fields!r}") from None
    for name in names:
        if not isinstance(name, str):
            raise ValueError(f"fields entries must be strings, got {name!r}")
        if name not in FIELDS:
            raise ValueError(f"fields: unknown field {validate.short_repr(name)} (known: {', '.join(FIELDS)})")
    return tuple(n for n in FIELDS if n in names)


def _rows(name: str, rows, width: int, lo: int, hi: int) -> list:
    """Every row of an (N, width) input as a tuple of checked integers, refused as the core
    refuses it (it reads the input with numpy.asarray): what numpy makes no array of, or a
    ragged one; an array whose dtype is not integer, float or object (bool, string); any
    shape but (N, width) (an empty list is zero rows). An element is named `name[j, i]`."""
    kind = f"{name} must be an integer array of shape (N, {width}), got"
    if rows is None:
        raise ValueError(f"{name} is required: an integer array of shape (N, {width}), got None")
    try:
        top = _row(rows)
        shape = _shape(rows, top)
    except (TypeError, ValueError):
        # not iterable (None, 5): here the core names numpy's dtype('O') or shape (); this
        # wording is the reference's own, which tests/reference/test_batch.py holds it to
        raise ValueError(f"{name} must be an (N, {width}) array of integers, got {rows!r}") from None
    if shape is None:  # ragged: numpy makes no array of it
        raise ValueError(f"{kind} {shortened(repr(rows), 80)}")
    if shape == (0,):  # an empty list (or 1-D array): zero rows, whatever its dtype
        return []
    dtype = getattr(rows, "dtype", None)
    # an object array (an int beyond 64 bits, a None) is read element by element, as the
    # core reads it: the message is then the element's
    if dtype is not None and getattr(dtype, "kind", None) not in ("i", "u", "f", "O"):
        raise ValueError(f"{kind} dtype {dtype!r}")
    if len(shape) != 2 or shape[1] != width:
        raise ValueError(f"{name} must have shape (N, {width}), got shape {shape!r}")
    return [tuple(validate.ranged(f"{name}[{j}, {i}]", v, lo, hi) for i, v in enumerate(_row(row)))
            for j, row in enumerate(top)]


def _shape(values, items=None):
    """The shape numpy gives ``values`` (``items``: its items, if already listed): an
    array's own; for nested sequences (lists, tuples, ranges, ...; a string or a bytes
    object is a scalar to numpy) the lengths down to the scalars, None when ragged; () for a
    scalar (anything else)."""
    shape = getattr(values, "shape", None)
    if isinstance(shape, tuple) and hasattr(values, "dtype"):
        return shape
    if items is None:
        if not isinstance(values, Sequence) or isinstance(values, (str, bytes)):
            return ()
        items = _row(values)
    inner = {_shape(v) for v in items}
    if len(inner) > 1 or None in inner:
        return None
    return (len(items),) + (inner.pop() if inner else ())


def _row(values) -> list:
    """The items of the array or of one row; TypeError for what numpy, which the core reads
    the array with, makes no integer array of: None, a string, a bytes object (dtype S), a
    set or a dict (a dict's keys, a set's arbitrary order would be taken as counts)."""
    if values is None or isinstance(values, (str, bytes, Set, Mapping)):
        raise TypeError
    return list(values)


def _inputs(gauges, gyros, thc, rhc) -> list:
    """The rows of all four inputs, zipped; None hand controllers are centred."""
    given = {"gauges": gauges, "gyros": gyros, "thc": thc, "rhc": rhc}
    cols = {}
    for name, width, lo, hi in _INPUTS:
        if given[name] is not None or name in ("gauges", "gyros"):  # only thc, rhc default
            cols[name] = _rows(name, given[name], width, lo, hi)
    n = len(cols["gauges"])
    for name, rows in cols.items():
        if len(rows) != n:
            raise ValueError(f"{name} has {len(rows)} rows but gauges has {n}")
    centre = [sw.CENTRE] * n
    return list(zip(cols["gauges"], cols["gyros"], cols.get("thc", centre), cols.get("rhc", centre)))


def _controllers(obj, name: str) -> list:
    """The Controllers of a ControllerBank or a sequence (argument ``name``), each checked to
    be one; a string, a dict, a set (its order is arbitrary, so row j would meet an arbitrary
    controller) or anything not iterable is refused as the core refuses it."""
    wrong = f"{name} must be a ControllerBank or a sequence of Controllers, got {type(obj).__name__}"
    if isinstance(obj, ControllerBank):
        return list(obj._ctls)
    if isinstance(obj, (str, Mapping, set, frozenset)):  # the core's refusals (a dict's keys view keeps its order)
        raise ValueError(wrong)
    try:
        items = list(obj)
    except (TypeError, ValueError):
        raise ValueError(wrong) from None
    for j, c in enumerate(items):
        if not isinstance(c, Controller):
            raise ValueError(f"{name}[{j}] must be an astro.reference.Controller, got {type(c).__name__}")
    return items


def _bank_size(n: int, m: int, what: str) -> None:
    if n != m:
        raise ValueError(f"gauges has {n} rows but {what} has {m} controllers")


def _collect(outs: list, names: tuple) -> dict:
    cols = {name: [] for name in names}
    for o in outs:
        for name in names:
            v = getattr(o, name)
            cols[name].append(NO_ZERO_STEP if name == "zero_step_ports" and v is None else v)
    return cols


def step_batch(ctl: Controller, gauges, gyros, thc=None, rhc=None, fields=None) -> dict:
    """Step ``ctl`` through N samples in order: gauges (N, 4), gyros (N, 3) raw counts
    0..4095, thc/rhc (N, 3) bytes 0..255 or None (centred). Returns field name → list of N
    values (only ``fields`` if given). The same as N calls of ``step``."""
    if not isinstance(ctl, Controller):
        raise ValueError(f"ctl must be an astro.reference.Controller, got {type(ctl).__name__}")
    rows = _inputs(gauges, gyros, thc, rhc)
    names = _field_names(fields)
    return _collect([ctl.step(g, r, thc=t, rhc=h) for g, r, t, h in rows], names)


class ControllerBank:
    """M independent controllers stepped one cycle each by ``step_bank``."""

    def __init__(self, n=None, controllers=None):
        """``n`` new thesis-profile controllers, or copies of ``controllers`` (one of the two)."""
        if controllers is not None:
            if n is not None:
                raise ValueError("give n or controllers, not both")
            self._ctls = [c.copy() for c in _controllers(controllers, "controllers")]
        elif n is None:
            raise ValueError("n (number of controllers) or controllers is required")
        else:
            self._ctls = [Controller() for _ in range(validate.ranged("n", n, 0, 1_000_000))]

    def __len__(self) -> int:
        return len(self._ctls)

    def __repr__(self) -> str:
        return f"ControllerBank({len(self._ctls)} controllers)"  # the core's

    # --- saving: every controller's Controller.__getstate__, as astro_core pickles a bank ---
    def __getstate__(self) -> list:
        """Every controller's ``Controller.__getstate__`` (what ``__setstate__`` takes)."""
        return [c.__getstate__() for c in self._ctls]

    def __reduce__(self):
        # as the core: an empty bank, then the list of states
        return (ControllerBank, (0,), self.__getstate__())

    def __setstate__(self, states) -> None:
        """Replace every controller by these states (a list, as ``__reduce__`` makes); all
        are checked before any controller changes (ValueError names e.g. ``states[1].panel``)."""
        if not isinstance(states, list):
            raise ValueError(f"states must be a list, got {type(states).__name__}")
        checked = [controller_state(s, f"states[{i}]") for i, s in enumerate(states)]
        ctls = [Controller() for _ in checked]
        for c, s in zip(ctls, checked):
            c._restore(s)
        self._ctls = ctls

    def _index(self, index) -> int:
        if not self._ctls:
            raise ValueError("index: the bank is empty")
        return validate.ranged("index", index, 0, len(self._ctls) - 1)

    def _apply(self, index, method: str, *args, **kwargs) -> None:
        # in argument order (docs/controller.md §8), and on a fresh controller first: a bad
        # argument raises before any of the bank changes
        getattr(Controller(), method)(*args, **kwargs)
        targets = self._ctls if index is None else [self._ctls[self._index(index)]]
        for c in targets:
            getattr(c, method)(*args, **kwargs)

    def set_gains(self, p=None, d=None, i=None, depth=None, index=None) -> None:
        """As Controller.set_gains, for every controller or only ``index``."""
        self._apply(index, "set_gains", p=p, d=d, i=i, depth=depth)

    def set_panel(self, panel, index=None) -> None:
        """As Controller.set_panel, for every controller or only ``index``."""
        self._apply(index, "set_panel", panel)

    def set_euler(self, roll, pitch, index=None) -> None:
        """As Controller.set_euler (integer degrees), for every controller or only ``index``."""
        self._apply(index, "set_euler", roll, pitch)

    def controller(self, index) -> Controller:
        """A copy of controller ``index`` (0..len − 1)."""
        return self._ctls[self._index(index)].copy()

    def step(self, gauges, gyros, thc=None, rhc=None, fields=None) -> dict:
        """Same as ``step_bank(self, ...)``."""
        return step_bank(self, gauges, gyros, thc, rhc, fields)


def step_bank(ctls, gauges, gyros, thc=None, rhc=None, fields=None) -> dict:
    """Step M independent controllers one cycle each: row j of gauges (M, 4), gyros (M, 3)
    and thc/rhc (M, 3) (or None) feeds controller j. ``ctls``: a ControllerBank or a sequence
    of Controllers (updated in place). Returns the same lists as ``step_batch``."""
    if isinstance(ctls, ControllerBank):
        bank, what = ctls._ctls, "the bank"
    else:
        bank, what = _controllers(ctls, "ctls"), "ctls"
    # in the core's order: inputs, fields, then the bank's size and duplicates
    rows = _inputs(gauges, gyros, thc, rhc)
    names = _field_names(fields)
    _bank_size(len(rows), len(bank), what)
    seen = set()
    for j, c in enumerate(bank):
        if id(c) in seen:
            raise ValueError(f"ctls[{j}] appears more than once")
        seen.add(id(c))
    return _collect([c.step(g, r, thc=t, rhc=h) for c, (g, r, t, h) in zip(bank, rows)], names)
