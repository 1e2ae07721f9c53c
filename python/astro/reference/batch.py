"""Batch forms of the reference's step: the API shape of astro_core's batch calls.

``step_batch`` steps one controller through N samples in order, ``step_bank`` steps M
independent controllers one sample each, ``ControllerBank`` holds M controllers. Pure Python,
no numpy (the reference's rule): rows are read from any sequence of rows, numpy arrays
included, and each field comes back as a list with one entry per row, where astro_core
returns a numpy array of the same values (``zero_step_ports``: zeros where there was no
reversal, as the core's array). Every input is checked before any controller changes.
"""

from . import panel as sw
from . import validate
from .controller import Controller, Output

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
            raise ValueError(f"fields: unknown field {name!r} (known: {', '.join(FIELDS)})")
    return tuple(n for n in FIELDS if n in names)


def _rows(name: str, rows, width: int, lo: int, hi: int) -> list:
    """Every row of an (N, width) input as a tuple of checked integers; an element is named
    `name[j, i]`, as the core names it."""
    shape = f"{name} must be an (N, {width}) array of integers"
    if rows is None or isinstance(rows, (str, bytes)):
        raise ValueError(f"{shape}, got {rows!r}")
    try:
        rows = [list(row) for row in rows]
    except TypeError:
        raise ValueError(f"{shape}, got {rows!r}") from None
    for j, row in enumerate(rows):
        if len(row) != width:
            raise ValueError(f"{name} must have shape (N, {width}), but row {j} has {len(row)} values")
    return [tuple(validate.ranged(f"{name}[{j}, {i}]", v, lo, hi) for i, v in enumerate(row))
            for j, row in enumerate(rows)]


def _inputs(gauges, gyros, thc, rhc, n_expected=None, what="the bank") -> list:
    """The rows of all four inputs, zipped; None hand controllers are centred."""
    given = {"gauges": gauges, "gyros": gyros, "thc": thc, "rhc": rhc}
    cols = {}
    for name, width, lo, hi in _INPUTS:
        if given[name] is not None or name in ("gauges", "gyros"):  # only thc, rhc default
            cols[name] = _rows(name, given[name], width, lo, hi)
    n = len(cols["gauges"])
    if n_expected is not None and n != n_expected:
        raise ValueError(f"gauges has {n} rows but {what} has {n_expected} controllers")
    for name, rows in cols.items():
        if len(rows) != n:
            raise ValueError(f"{name} has {len(rows)} rows but gauges has {n}")
    centre = [sw.CENTRE] * n
    return list(zip(cols["gauges"], cols["gyros"], cols.get("thc", centre), cols.get("rhc", centre)))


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
    names = _field_names(fields)
    rows = _inputs(gauges, gyros, thc, rhc)
    return _collect([ctl.step(g, r, thc=t, rhc=h) for g, r, t, h in rows], names)


class ControllerBank:
    """M independent controllers stepped one cycle each by ``step_bank``."""

    def __init__(self, n=None, controllers=None):
        """``n`` new thesis-profile controllers, or copies of ``controllers`` (one of the two)."""
        if (n is None) == (controllers is None):
            raise ValueError("ControllerBank takes n or controllers, not both or neither")
        if controllers is not None:
            ctls = list(controllers)
            for j, c in enumerate(ctls):
                if not isinstance(c, Controller):
                    raise ValueError(f"controllers[{j}] must be an astro.reference.Controller, "
                                     f"got {type(c).__name__}")
            self._ctls = [c.copy() for c in ctls]
        else:
            self._ctls = [Controller() for _ in range(validate.ranged("n", n, 0, 1_000_000))]

    def __len__(self) -> int:
        return len(self._ctls)

    def _targets(self, index) -> list:
        if index is None:
            return self._ctls
        if not self._ctls:
            raise ValueError("index: the bank is empty")
        return [self._ctls[validate.ranged("index", index, 0, len(self._ctls) - 1)]]

    def _apply(self, index, method: str, *args, **kwargs) -> None:
        targets = self._targets(index)
        # on a fresh controller first: a bad argument raises before any of the bank changes
        getattr(Controller(), method)(*args, **kwargs)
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
        return self._targets(index)[0].copy()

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
        bank, what = list(ctls), "ctls"
        seen = set()
        for j, c in enumerate(bank):
            if not isinstance(c, Controller):
                raise ValueError(f"ctls[{j}] must be an astro.reference.Controller, got {type(c).__name__}")
            if id(c) in seen:
                raise ValueError(f"ctls[{j}] appears more than once")
            seen.add(id(c))
    names = _field_names(fields)
    rows = _inputs(gauges, gyros, thc, rhc, n_expected=len(bank), what=what)
    return _collect([c.step(g, r, thc=t, rhc=h) for c, (g, r, t, h) in zip(bank, rows)], names)
