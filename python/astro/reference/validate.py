"""Input checks shared by the reference API: ValueError naming the argument."""

import itertools
import numbers
import sys
from collections.abc import Mapping, Set

from astro.scalars import as_integer, is_bool as _is_bool, shortened


def short_repr(value) -> str:
    """``repr(value)`` for a message, cut to 80 characters as the core cuts one."""
    return shortened(repr(value), 80)


def _masked(value) -> bool:
    """Is ``value`` numpy's ``masked`` (what a masked array gives at a masked element)? As a
    float it is NaN, with numpy's warning; refused by name instead, as the core refuses it.
    numpy is not imported: without ``numpy.ma`` loaded, nothing is masked."""
    ma = sys.modules.get("numpy.ma")
    if ma is None:
        return False
    if value is ma.masked:
        return True
    # a 0-d masked array (np.ma.array(4000, mask=True), masked_invalid(nan)) hides its value too
    return isinstance(value, ma.MaskedArray) and value.ndim == 0 and bool(value.mask)


def real(value) -> float:
    """The float a real number holds. A float (a subclass too) is read for the value it
    holds, not through its ``__float__``, as the core reads one (CPython's PyFloat_AsDouble);
    anything else through ``float()``, whose TypeError or ValueError the caller maps."""
    return float.__float__(value) if isinstance(value, float) else float(value)


def integer(name: str, value) -> int:
    """An int, anything with __index__ (numpy integers), or a float with a whole value
    (2048.0, what numpy's rounding gives). NaN, 2048.5 and bools are refused; so is a value
    whose conversion raises TypeError or ValueError (docs/controller.md §8)."""
    if _masked(value):  # a 0-d masked array has an __index__: the value under its mask
        raise ValueError(f"{name} = masked is not an integer")
    wrong = f"{name} = {value!r} is not an integer"
    if isinstance(value, numbers.Real) and not isinstance(value, numbers.Integral):
        # float, numpy float16..longdouble: a whole value only (False for NaN and ±inf too);
        # no bool is one (Python's is Integral, numpy's no Real)
        try:
            f = real(value)
        except (TypeError, ValueError):
            raise ValueError(wrong) from None
        if not f.is_integer():
            raise ValueError(wrong)
        return int(f)
    try:
        v = as_integer(value)
    except ValueError:  # an __index__ of the user's refusing its own value
        v = None
    if v is None:
        raise ValueError(wrong)
    return v


def ranged(name: str, value, lo: int, hi: int) -> int:
    v = integer(name, value)
    if not lo <= v <= hi:
        shown = real(value) if isinstance(value, numbers.Real) and not isinstance(value, numbers.Integral) else v
        raise ValueError(f"{name} = {shown!r} is outside {lo}..{hi}")
    return v


def number(name: str, value) -> float:
    """A float or an int (anything float() takes as a number, not a string), bools refused;
    as the core's saved-state and Output checks read angles and sums. An int too large for a
    float raises OverflowError, as in the core (a value of the right kind, out of reach)."""
    if _masked(value):
        raise ValueError(f"{name} = masked is not a number")
    kind = type(value)
    if _is_bool(value) or not (hasattr(kind, "__float__") or hasattr(kind, "__index__")):
        raise ValueError(f"{name} = {value!r} is not a number")
    try:
        return real(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not a number") from None


def items(name: str, values, n: int, what: str = "integers") -> list:
    """The n items of a sequence, unconverted. bytes, bytearray and memoryview are sequences
    of integers (a natural encoding of hand-controller and gain bytes, as the core reads
    them), so refused where the items are ``"numbers"`` (docs/controller.md §8: never sums
    or angles); strings, sets and dicts are refused (their order is arbitrary, or a string's
    characters are no counts). A wrong length is counted for anything with a length; any
    other iterable is read for n + 1 items at most, so "got more" (the core's messages)."""
    byte_string = isinstance(values, (bytes, bytearray, memoryview))
    if isinstance(values, (str, Set, Mapping)) or (what == "numbers" and byte_string):
        raise ValueError(f"{name} must be a sequence of {n} {what}, got {short_repr(values)}")
    if isinstance(values, (list, tuple)):
        if len(values) != n:
            raise ValueError(f"{name} must have {n} values, got {len(values)}")
        return list(values)
    if isinstance(values, memoryview) and values.ndim != 1:
        # Python cannot iterate one (NotImplementedError); refused by name, as the core does
        raise ValueError(f"{name} must be a sequence of {n} {what}, got a {values.ndim}-D memoryview")
    try:
        size = len(values)  # a sized one (ndarray, bytes, range, ...) is counted, as the core does
    except TypeError:
        size = None
    if size is not None and size != n:
        raise ValueError(f"{name} must have {n} values, got {size}")
    try:
        # n + 1 items at most: enough to tell a wrong length, and an endless iterator ends
        got = list(itertools.islice(values, n + 1))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of {n} {what}, got {short_repr(values)}") from None
    if len(got) > n:
        raise ValueError(f"{name} must have {n} values, got more")
    if len(got) != n:
        raise ValueError(f"{name} must have {n} values, got {len(got)}")
    return got


def vector(name: str, values, n: int, lo: int, hi: int) -> tuple:
    """A sequence of n integers in lo..hi, e.g. gauges (4 counts, 0..4095)."""
    return tuple(ranged(f"{name}[{i}]", v, lo, hi) for i, v in enumerate(items(name, values, n)))


def floats(name: str, values, n: int) -> tuple:
    """A sequence of n numbers (see ``number``), as floats."""
    return tuple(number(f"{name}[{i}]", v) for i, v in enumerate(items(name, values, n, "numbers")))


def flag(name: str, value) -> bool:
    """Exactly True or False (1 or numpy.bool_ would be a slip in a saved state)."""
    if not isinstance(value, bool):
        raise ValueError(f"{name} must be True or False")
    return value
