"""Hypothesis strategies for raw controller inputs (SPEC §2 units: 12-bit counts, bytes)."""

import math

from hypothesis import strategies as st

counts = st.integers(0, 4095)
byte = st.integers(0, 255)
gauges_any = st.tuples(counts, counts, counts, counts)
gyros_any = st.tuples(counts, counts, counts)
hc = st.tuples(byte, byte, byte)

#: Switch bytes that matter most (power+P+D+I+depth, reset with each levelling pair, power
#: off, hand controllers off), mixed with any byte.
panels = st.one_of(
    st.sampled_from([0x00, 0x80, 0xC0, 0xE0, 0xEC, 0xEE, 0xED, 0xC8, 0xC4, 0x10, 0x18, 0x14, 0x12, 0x1E, 0x9E]),
    byte,
)
rolls = st.integers(-180, 180)
pitches = st.integers(-90, 90)
gain3 = st.tuples(byte, byte, byte)
gains = st.fixed_dictionaries(
    {"p": gain3, "d": gain3, "i": st.tuples(byte, byte), "depth": gain3}
)


@st.composite
def gauges_at_attitude(draw):
    """Gauges of a vehicle at some roll, pitch and depth (SPEC §2 geometry) plus noise.

    Exercises small angle-axis errors (the 1° window) that uniformly random counts rarely hit.
    """
    g = math.radians(draw(st.floats(-180, 180)))
    b = math.radians(draw(st.floats(-90, 90)))
    c = draw(st.floats(20, 600))  # counts across the gauge spacing
    d = draw(st.floats(700, 3400))  # mean count (depth)
    y = c * math.cos(b) * math.sin(g)
    x = c * math.cos(b) * math.cos(g)
    q = -c * math.sin(b)
    noise = draw(st.tuples(*[st.integers(-3, 3)] * 4))
    raw = (d - q / 2 + y / 2, d - q / 2 - y / 2, d + q / 2 - x / 2, d + q / 2 + x / 2)
    return tuple(min(4095, max(0, round(v) + n)) for v, n in zip(raw, noise))


gauges = st.one_of(gauges_any, gauges_at_attitude())


@st.composite
def raw_samples(draw):
    """(gauges, gyros, thc, rhc) of one cycle."""
    return (draw(gauges), draw(gyros_any), draw(hc), draw(hc))


@st.composite
def actions(draw):
    """One thing that happens between or during cycles in a run."""
    kind = draw(st.sampled_from(["step"] * 6 + ["panel", "panel", "euler", "gains"]))
    if kind == "step":
        return ("step", draw(raw_samples()))
    if kind == "panel":
        return ("panel", draw(panels))
    if kind == "euler":
        return ("euler", draw(rolls), draw(pitches))
    sub = draw(st.fixed_dictionaries({}, optional={"p": gain3, "d": gain3, "i": st.tuples(byte, byte), "depth": gain3}))
    return ("gains", sub)
