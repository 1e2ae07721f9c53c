"""C semantics of the 1990 flight software (MS C on DOS), made explicit.

The listings rely on implicit C conversions; Python's defaults differ (``//`` floors,
``round`` rounds half to even), so every conversion the reference needs is spelled here.
"""

import math

#: The listings' ``#define pi 3.14159`` (WPVASTRO/PVASTRO.H), deliberately not math.pi.
PI = 3.14159
#: The listings' ``#define tsample 0.395``: integral step in seconds, fixed (not measured).
TSAMPLE = 0.395
#: FIntgFdBk's clamp of the integral sums, degree-seconds (``esum >= 200`` ⇒ 200).
ESUM_LIMIT = 200.0
#: ``#define TMAX 0x0F``: the largest thruster magnitude.
TMAX = 15


def trunc(x: float) -> int:
    """C assignment of a double to an ``int``: truncation toward zero."""
    return math.trunc(x)


def cdiv(a: int, b: int) -> int:
    """C ``long`` division: the quotient truncated toward zero (``//`` would floor)."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b > 0) else -q


def clamp15(n: int) -> int:
    """The listings' ``if (c >= 15) c = 15; else if (c <= -15) c = -15;`` on an int."""
    if n >= 15:
        return 15
    if n <= -15:
        return -15
    return n
