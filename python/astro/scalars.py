"""Tests on Python and numpy scalars, and their display in messages, that more than one package needs."""

import operator


def is_bool(value) -> bool:
    """Whether ``value`` is a bool, Python's or numpy's.

    True is an int to Python (and numpy's bool has an ``__index__`` before numpy 2.3, which
    warns), but as a count, a gain, an angle or a switch byte it is a slip, so integer checks
    refuse it first. numpy 2 names its type "bool", numpy 1.x "bool_"; numpy is not imported.

    >>> is_bool(True), is_bool(1)
    (True, False)
    """
    kind = type(value)
    return isinstance(value, bool) or (kind.__module__ == "numpy" and kind.__name__ in ("bool", "bool_"))


def as_integer(value) -> int | None:
    """``value`` as an int if it is an integer, else None (floats included: whether a whole
    float counts is the caller's choice).

    An integer is an int or anything whose ``__index__`` gives one: values often come from
    numpy (``Gauges(*array)``, a row of counts), whose integer scalars are no ``int``. A bool
    is refused (see is_bool), before numpy's deprecated ``__index__`` on it can run and warn.

    >>> as_integer(7), as_integer(True), as_integer(7.0)
    (7, None, None)
    """
    if is_bool(value):
        return None
    try:
        return operator.index(value)  # an int for an int (IntFlag too); TypeError for a float
    except TypeError:
        return None


def shortened(text: str, limit: int = 40) -> str:
    """``text`` cut to ``limit`` characters and marked with …, for a value in a one-line
    error (a corrupt file or a typo may hold any number of digits).

    >>> shortened("1" * 50, 20)
    '11111111111111111111…'
    """
    return text if len(text) <= limit else text[:limit] + "…"
