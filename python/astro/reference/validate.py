"""Input checks shared by the reference API: ValueError naming the argument."""

import itertools
import numbers
import operator
from collections.abc import Mapping, Set


def integer(name: str, value) -> int:
    """An int, anything with __index__ (numpy integers), or a float with a whole value
    (2048.0, what numpy's rounding gives). NaN, 2048.5 and bools (True is an int to Python,
    but as a count or a gain it is a slip) are refused."""
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        raise ValueError(f"{name} = {value!r} is not an integer")
    if isinstance(value, numbers.Real) and not isinstance(value, numbers.Integral):
        # float, numpy float16..longdouble: a whole value only (False for NaN and ±inf too)
        if not float(value).is_integer():
            raise ValueError(f"{name} = {value!r} is not an integer")
        return int(value)
    try:
        return operator.index(value)
    except TypeError:
        raise ValueError(f"{name} = {value!r} is not an integer") from None


def ranged(name: str, value, lo: int, hi: int) -> int:
    v = integer(name, value)
    if not lo <= v <= hi:
        shown = float(value) if isinstance(value, numbers.Real) and not isinstance(value, numbers.Integral) else v
        raise ValueError(f"{name} = {shown!r} is outside {lo}..{hi}")
    return v


def vector(name: str, values, n: int, lo: int, hi: int) -> tuple:
    """A sequence of n integers in lo..hi, e.g. gauges (4 counts, 0..4095).

    bytes, bytearray and memoryview are sequences of integers (a natural encoding of
    hand-controller and gain bytes, as the core reads them); a string's characters are no
    counts, and unordered containers would put the values in an arbitrary order."""
    if isinstance(values, (str, Set, Mapping)):
        raise ValueError(f"{name} must be a sequence of {n} integers, got {values!r}")
    try:
        # n + 1 items at most: enough to tell a wrong length, and an endless iterator ends
        items = list(itertools.islice(values, n + 1))
    except TypeError:
        raise ValueError(f"{name} must be a sequence of {n} integers, got {values!r}") from None
    if len(items) > n:
        raise ValueError(f"{name} must have {n} values, got more")
    if len(items) != n:
        raise ValueError(f"{name} must have {n} values, got {len(items)}")
    return tuple(ranged(f"{name}[{i}]", v, lo, hi) for i, v in enumerate(items))
