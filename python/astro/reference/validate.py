"""Input checks shared by the reference API: ValueError naming the argument."""

import operator


def integer(name: str, value) -> int:
    """An int or anything with __index__ (numpy integers); floats (even 45.0) are refused."""
    if isinstance(value, float):
        raise ValueError(f"{name} = {value!r} is not an integer")
    try:
        return operator.index(value)
    except TypeError:
        raise ValueError(f"{name} = {value!r} is not an integer") from None


def ranged(name: str, value, lo: int, hi: int) -> int:
    v = integer(name, value)
    if not lo <= v <= hi:
        raise ValueError(f"{name} = {v} is outside {lo}..{hi}")
    return v


def vector(name: str, values, n: int, lo: int, hi: int) -> tuple:
    """A sequence of n integers in lo..hi, e.g. gauges (4 counts, 0..4095)."""
    try:
        items = list(values)
    except TypeError:
        raise ValueError(f"{name} must be a sequence of {n} integers, got {values!r}") from None
    if len(items) != n:
        raise ValueError(f"{name} must have {n} values, got {len(items)}")
    return tuple(ranged(f"{name}[{i}]", v, lo, hi) for i, v in enumerate(items))
