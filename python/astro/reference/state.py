"""Saved states, checked: what ``Controller.__setstate__`` and ``Output._from_fields`` read.

The shapes are astro_core's (docs/controller.md §7, "Saving a controller"), so a state saved
by either implementation loads into the other. Every entry is checked before anything is
built, and a bad one is named the way the core names it (``state.pgadj[2]``,
``fields["motors"]``). The ranges are what a cycle can leave (docs/controller.md §7): each
gauge zero a difference of two 12-bit counts (±4095), each gyro zero ``gyros − 0x800``
(negated for roll and yaw), each adjusted gauge what RdAtoD makes of a count and those
zeros (``PGAUGE``), the hold depth their truncated mean. A value no sequence of calls could
have left is refused too: a desired angle off ``set_euler``'s grid of integer degrees
−255..255, a sum beyond the integral clamp.
"""

import math

from . import mixer
from .csem import ESUM_LIMIT, PI, TMAX
from .panel import euler_to_rad
from .validate import flag, floats, items, number, ranged, short_repr, vector

PROFILES = ("thesis",)
GAIN_COUNTS = (("p", 3), ("d", 3), ("i", 2), ("depth", 3))
#: Adjusted gauge i, RdAtoD on a count a (0..4095) and zeros p (−4095..4095 each):
#: a0 + p0 + p2, a1 + p2, a2, a3 − p1.
PGAUGE = ((-8190, 12285), (-4095, 8190), (0, 4095), (-4095, 8190))
#: The hold depth, FDepthCtl's mean of the four, truncated toward zero as C divides.
DDEPTH = (-4095, 8190)
#: Gauge zeros (PGADJ captures: a difference of two counts) and gyro zeros (the reset
#: branch's gyros − 0x800, negated for roll and yaw).
PGADJ = ((-4095, 4095),) * 3
GYROADJ = ((-2047, 2048), (-2048, 2047), (-2047, 2048))
#: The entries of a ``Controller.__getstate__`` dict, in its order.
STATE_KEYS = ("profile", "gains", "panel", "desired", "esum", "ddepth", "pgadj", "gyroadj",
              "last_pgauge", "capture_pending", "old_signs")


def _entry(d: dict, name: str, key: str):
    if key not in d:
        raise ValueError(f'{name} has no "{key}" entry')
    return d[key]


def _dict(name: str, value, known) -> dict:
    """`value` as a dict with no key outside `known` (a misspelt entry would be silently
    dropped otherwise): ValueError naming the first unknown key by its repr, with a "did you
    mean"."""
    if not isinstance(value, dict):
        raise ValueError(f"{name} must be a dict, got {type(value).__name__}")
    for key in value:
        if not (isinstance(key, str) and key in known):
            # the key's repr (one line whatever it holds), as the core's args::no_unknown_keys
            near = _nearest(key, known) if isinstance(key, str) else None
            hint = f" (did you mean {short_repr(near)}?)" if near else ""
            raise ValueError(f"{name} has an unknown entry {short_repr(key)}{hint}")
    return value


def _distance(a: str, b: str) -> int:
    """Levenshtein distance, by characters."""
    row = list(range(len(b) + 1))
    for i, ca in enumerate(a):
        prev, row[0] = row[0], i + 1
        for j, cb in enumerate(b):
            prev, row[j + 1] = row[j + 1], min(prev + (ca != cb), row[j] + 1, row[j + 1] + 1)
    return row[len(b)]


def _nearest(key: str, known):
    """The known name closest to `key` (edit distance at most 2 and under half the longer
    length; the first in `known`'s order on a tie), as the core's `args::nearest`."""
    best = None
    for k in known:
        d = _distance(key, k)
        if d <= 2 and 2 * d < max(len(key), len(k)) and (best is None or d < best[0]):
            best = (d, k)
    return best[1] if best else None


def _each(name: str, values, ranges) -> tuple:
    """A sequence of len(ranges) integers, item i within ranges[i] (as ``vector`` names them)."""
    return tuple(ranged(f"{name}[{i}]", v, *ranges[i]) for i, v in enumerate(items(name, values, len(ranges))))


def _profile(name: str, value) -> str:
    if not isinstance(value, str):
        raise ValueError(f'{name}["profile"] must be a profile name')
    if value not in PROFILES:
        raise ValueError(f'{name}.profile = "{value}" is not known (known: {", ".join(PROFILES)})')
    return value


def _gains(name: str, value) -> dict:
    if not isinstance(value, dict):
        raise ValueError(f'{name}["gains"] must be a dict')
    _dict(f'{name}["gains"]', value, [key for key, _ in GAIN_COUNTS])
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
    d = _dict(name, state, STATE_KEYS)
    get = lambda key: _entry(d, name, key)  # noqa: E731
    s = {"profile": _profile(name, get("profile")), "gains": _gains(name, get("gains"))}
    s["desired"] = floats(f"{name}.desired", get("desired"), 2)
    last = get("last_pgauge")
    s["panel"] = ranged(f"{name}.panel", get("panel"), 0, 255)
    s["esum"] = floats(f"{name}.esum", get("esum"), 2)
    s["ddepth"] = ranged(f"{name}.ddepth", get("ddepth"), *DDEPTH)
    s["pgadj"] = _each(f"{name}.pgadj", get("pgadj"), PGADJ)
    s["gyroadj"] = _each(f"{name}.gyroadj", get("gyroadj"), GYROADJ)
    s["last_pgauge"] = None if last is None else _each(f"{name}.last_pgauge", last, PGAUGE)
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
    # the core's spelling (astro_core::plant::Num): Rust's Display (500.0 prints as 500, NaN
    # as NaN) for 0 and 1e-4 <= |v| < 1e16, else its exponent form (1e300, 2.5e-7)
    if not math.isfinite(v):
        return "NaN" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if v == 0 or 1e-4 <= abs(v) < 1e16:
        return repr(int(v)) if v == int(v) else repr(v)
    mantissa, exponent = repr(v).split("e")
    return f"{mantissa}e{int(exponent)}"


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
# checks them: motors and terms within the ±15 clamp, bytes 0..255, gyros 12 bits, gauges each
# in its PGAUGE range, sums within the integral clamp, and γc within ±180°, βc within ±90° (q2 ≥ 0), θe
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
    ("pgauge", lambda key, v: _each(key, v, PGAUGE)),
    ("gyros", _ints(3, 0, 4095)),
)


def output_fields(fields) -> dict:
    """An ``Output.to_dict()`` dict, every field checked (named ``fields["motors"]``), then
    the fields against each other (``_consistent``)."""
    d = _dict("fields", fields, [key for key, _ in OUTPUT_CHECKS])
    out = {key: check(f'fields["{key}"]', _entry(d, "fields", key)) for key, check in OUTPUT_CHECKS}
    _consistent(out)
    return out


def _words(w) -> str:
    return "(" + ", ".join(str(v) for v in w) + ")"


def _consistent(o: dict) -> None:
    """What holds across the fields of every cycle (JetSelect, FireMotors, EngageMotors;
    power off and reset included), in the order of the field each names, as the core's
    ``consistent``: signs are the motors' direction bits (set exactly where a motor is
    negative); ``reversal`` is ``flips != 0``; the port words pack the magnitudes and signs;
    a zero step is there exactly on a reversal, the flipped motors at 0 with the new
    direction bits. (flips = signs ^ OldSigns, and OldSigns survives power off: any byte.)"""
    motors, signs, flips = o["motors"], o["signs"], o["flips"]
    want = sum(1 << i for i, m in enumerate(motors) if m < 0)
    if signs != want:
        raise ValueError(f'fields["signs"] = {signs} disagrees with fields["motors"] '
                         f"(a bit is set exactly where a motor is negative: {want})")
    if o["reversal"] != (flips != 0):
        raise ValueError(f'fields["reversal"] = {o["reversal"]} disagrees with fields["flips"] = '
                         f"{flips} (a reversal is flips != 0)")
    mags = [abs(m) for m in motors]
    ports = mixer.engage_motors(mags, signs)
    if tuple(o["port_words"]) != ports:
        raise ValueError(f'fields["port_words"] = {_words(o["port_words"])} disagrees with '
                         f'fields["motors"] (EngageMotors packs them as {_words(ports)})')
    zero = mixer.engage_motors([0 if flips >> i & 1 else m for i, m in enumerate(mags)], signs)
    z = o["zero_step_ports"]
    if o["reversal"] and z is None:
        raise ValueError('fields["zero_step_ports"] = None disagrees with fields["reversal"] = True '
                         "(a reversal sends its zero step first)")
    if not o["reversal"] and z is not None:
        raise ValueError(f'fields["zero_step_ports"] = {_words(z)} disagrees with fields["reversal"] = '
                         "False (only a reversal has a zero step)")
    if z is not None and tuple(z) != zero:
        raise ValueError(f'fields["zero_step_ports"] = {_words(z)} disagrees with fields["motors"] and '
                         f'fields["flips"] (the flipped motors at 0: {_words(zero)})')
