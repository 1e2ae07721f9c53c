"""Saved states, checked: what ``Controller.__setstate__`` and ``Output._from_fields`` read.

The shapes are astro_core's (docs/controller.md §7, "Saving a controller"), so a state saved
by either implementation loads into the other. Every entry is checked before anything is
built, and a bad one is named the way the core names it (``state.pgadj[2]``,
``fields["motors"]``). The ranges are the core's storage: counts of the zero adjusts within
±4095, gauges after adjusting (and so their mean, the hold depth) within −3·4096..4·4096.
A value no sequence of calls could have left is refused too: a desired angle off
``set_euler``'s grid of integer degrees −255..255, a sum beyond the integral clamp.
"""

import math

from .csem import ESUM_LIMIT, PI, TMAX
from .panel import euler_to_rad
from .validate import flag, floats, number, ranged, vector

PROFILES = ("thesis",)
GAIN_COUNTS = (("p", 3), ("d", 3), ("i", 2), ("depth", 3))
PGAUGE = (-3 * 4096, 4 * 4096)


def _entry(d: dict, name: str, key: str):
    if key not in d:
        raise ValueError(f'{name} has no "{key}" entry')
    return d[key]


def _dict(name: str, value) -> dict:
    if not isinstance(value, dict):
        raise ValueError(f"{name} must be a dict, got {type(value).__name__}")
    return value


def _profile(name: str, value) -> str:
    if not isinstance(value, str):
        raise ValueError(f'{name}["profile"] must be a profile name')
    if value not in PROFILES:
        raise ValueError(f'{name}.profile = "{value}" is not known (known: {", ".join(PROFILES)})')
    return value


def _gains(name: str, value) -> dict:
    if not isinstance(value, dict):
        raise ValueError(f'{name}["gains"] must be a dict')
    out = {}
    for key, n in GAIN_COUNTS:
        if key not in value:
            raise ValueError(f'{name}["gains"] has no "{key}" entry')
        out[key] = vector(f"{name}.gains.{key}", value[key], n, 0, 255)
    return out


def _finite(name: str, label: str, values: tuple) -> tuple:
    # a NaN or infinite set point or sum would poison every later cycle
    for i, v in enumerate(values):
        if not math.isfinite(v):
            shown = "NaN" if math.isnan(v) else repr(v)  # the core's (Rust's) spelling
            raise ValueError(f"{name}: {label}[{i}] = {shown} is not finite")
    return values


def controller_state(state, name: str = "state") -> dict:
    """A ``Controller.__getstate__`` dict, every entry checked and in canonical types (ints,
    floats, tuples), ready to be assigned; ValueError naming the first bad entry, checked in
    the core's order (the finiteness of the set point and sums last)."""
    d = _dict(name, state)
    get = lambda key: _entry(d, name, key)  # noqa: E731
    s = {"profile": _profile(name, get("profile")), "gains": _gains(name, get("gains"))}
    s["desired"] = floats(f"{name}.desired", get("desired"), 2)
    last = get("last_pgauge")
    s["panel"] = ranged(f"{name}.panel", get("panel"), 0, 255)
    s["esum"] = floats(f"{name}.esum", get("esum"), 2)
    s["ddepth"] = ranged(f"{name}.ddepth", get("ddepth"), *PGAUGE)
    s["pgadj"] = vector(f"{name}.pgadj", get("pgadj"), 3, -4095, 4095)
    s["gyroadj"] = vector(f"{name}.gyroadj", get("gyroadj"), 3, -4095, 4095)
    s["last_pgauge"] = None if last is None else vector(f"{name}.last_pgauge", last, 4, *PGAUGE)
    s["capture_pending"] = flag(f"{name}.capture_pending", get("capture_pending"))
    s["old_signs"] = ranged(f"{name}.old_signs", get("old_signs"), 0, 255)
    _finite(name, "desired", s["desired"])
    _finite(name, "esum", s["esum"])
    _on_euler_grid(name, s["desired"])
    for i, v in enumerate(s["esum"]):
        if abs(v) > ESUM_LIMIT:
            raise ValueError(f"{name}: esum[{i}] = {_shown(v)} is beyond the integral clamp ±{ESUM_LIMIT:g}")
    return s


def _shown(v: float) -> str:
    # the core's (Rust's Display) spelling: 500.0 prints as 500, NaN as NaN
    if not math.isfinite(v):
        return "NaN" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    return repr(int(v)) if v == int(v) else repr(v)


def _on_euler_grid(name: str, desired: tuple) -> None:
    for i, v in enumerate(desired):
        # the bound first: round() of an overflowing product would raise OverflowError
        deg = round(v * 180.0 / PI) if abs(v) <= 256 * PI / 180.0 else 256
        if abs(deg) > 255 or euler_to_rad(deg, 0)[0] != v:
            raise ValueError(
                f"{name}: desired[{i}] = {_shown(v)} rad is not an angle set_euler makes "
                "(k·PI/180 for an integer k in −255..255)"
            )


# Output fields: (field, how it is checked). Ranges a cycle can produce (SPEC §3), as the core
# checks them: motors and terms within the ±15 clamp, bytes 0..255, gyros 12 bits, gauges in
# PGAUGE, sums within the integral clamp, and γc within ±180°, βc within ±90° (q2 ≥ 0), θe
# within 0..180° as the listing converts them, with its PI = 3.14159: a half turn math.pi
# reads 180.00015203962414°, so the bounds are math.pi and math.pi/2 converted the same way.
TERM = (-TMAX, TMAX)  # clamp15: every term saturates where a motor does
HALF_TURN_DEG = math.pi * 180.0 / PI
QUARTER_TURN_DEG = (math.pi / 2) * 180.0 / PI


def _ints(n, lo, hi):
    return lambda key, v: vector(key, v, n, lo, hi)


def _in(key: str, x: float, lo: float, hi: float) -> float:
    if not lo <= x <= hi:  # False for NaN too
        raise ValueError(f"{key} = {_shown(x)} is outside {_shown(lo)}..{_shown(hi)}")
    return x


def _angle(lo, hi):
    return lambda key, v: _in(key, number(key, v), lo, hi)


def _esum(key, v):
    return tuple(_in(f"{key}[{i}]", x, -ESUM_LIMIT, ESUM_LIMIT) for i, x in enumerate(floats(key, v, 2)))


def _axis(key, v):
    k = floats(key, v, 3)
    for i, x in enumerate(k):
        if not math.isfinite(x):
            raise ValueError(f"{key}[{i}] = {_shown(x)} is not finite")
    return k


def _byte(key, v):
    return ranged(key, v, 0, 255)


def _zero_step(key, v):
    return None if v is None else vector(key, v, 5, 0, 255)


OUTPUT_CHECKS = (
    ("motors", _ints(8, -15, 15)),
    ("signs", _byte),
    ("flips", _byte),
    ("reversal", flag),
    ("port_words", _ints(5, 0, 255)),
    ("zero_step_ports", _zero_step),
    ("roll", _angle(-HALF_TURN_DEG, HALF_TURN_DEG)),
    ("pitch", _angle(-QUARTER_TURN_DEG, QUARTER_TURN_DEG)),
    ("theta_e", _angle(0, HALF_TURN_DEG)),
    ("k", _axis),
    ("prop", _ints(3, *TERM)),
    ("deriv", _ints(3, *TERM)),
    ("integ", _ints(2, *TERM)),
    ("depth", _ints(3, *TERM)),
    ("esum", _esum),
    ("pgauge", _ints(4, *PGAUGE)),
    ("gyros", _ints(3, 0, 4095)),
)


def output_fields(fields) -> dict:
    """An ``Output.to_dict()`` dict, every field checked (named ``fields["motors"]``)."""
    d = _dict("fields", fields)
    out = {key: check(f'fields["{key}"]', _entry(d, "fields", key)) for key, check in OUTPUT_CHECKS}
    if out["reversal"] != (out["flips"] != 0):
        raise ValueError(f'fields["reversal"] = {out["reversal"]} disagrees with fields["flips"] = '
                         f'{out["flips"]} (a reversal is flips != 0)')
    return out
