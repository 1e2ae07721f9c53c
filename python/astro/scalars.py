"""Tests on Python and numpy scalars that more than one package needs."""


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
