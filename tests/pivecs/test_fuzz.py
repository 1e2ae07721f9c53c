"""Fuzz: ≥ 10⁵ bytes per run of random bytes, bit flips, truncations and interleavings.

Seeded generators (``random.Random``), so each run is repeatable; the seed is in the test id.
Every run checks: the parser never raises, it agrees with the byte model of test_parser.py,
and the counters account for every byte. Where the damage is followed by the line going idle
for longer than the inter-byte timeout (how request/answer traffic looks on the real link),
every message the damage did not touch is recovered, in order, and nothing else is invented
from clean traffic. Back to back, without idle time, a damaged byte can start a frame that
swallows clean bytes (the wire has no checksum); there we bound how much is lost.
"""

import bisect
import random

import pytest

from astro.pivecs import STATION_TABLE, VEHICLE_TABLE, Parser

from pivecs_model import TIMEOUT, ModelParser

FUZZ_BYTES = 100_000
SEEDS = [1, 2]
SIDES = {"vehicle": VEHICLE_TABLE, "station": STATION_TABLE}


def random_frame(rng, table):
    spec = rng.choice(table.entries)
    return spec.header.to_bytes(1, "big") + rng.randbytes(spec.length)


def damage(rng, kind, table, other):
    """One damaged segment: the bytes put on the line instead of (or besides) clean traffic."""
    if kind == "noise":
        return rng.randbytes(rng.randint(1, 12))
    if kind == "flip":  # a clean frame with 1–3 bits flipped
        frame = bytearray(random_frame(rng, table))
        for _ in range(rng.randint(1, 3)):
            frame[rng.randrange(len(frame))] ^= 1 << rng.randrange(8)
        return bytes(frame)
    if kind == "truncate":  # a frame with data, its tail lost
        while True:
            frame = random_frame(rng, table)
            if len(frame) > 1:
                return frame[: rng.randint(1, len(frame) - 1)]
    if kind == "interleave":  # whole frames of the other side's table (echo, crossed wires)
        return b"".join(random_frame(rng, other) for _ in range(rng.randint(1, 3)))
    raise AssertionError(kind)


def build(rng, table, other, kinds, idle_after_damage, n_bytes=FUZZ_BYTES):
    """Return (chunks [(bytes, time)], clean {offset: frame}, damaged [(start, end)]), ≥ n_bytes."""
    t, total = 0.0, 0
    chunks, clean, damaged = [], {}, []
    byte_time = 11 / 9600
    while total < n_bytes:
        if rng.random() < 0.15:
            seg, is_clean = damage(rng, rng.choice(kinds), table, other), False
            damaged.append((total, total + len(seg)))
        else:
            seg, is_clean = random_frame(rng, table), True
            clean[total] = seg
        # arbitrary chunking: split each segment at random points, timely bytes within it
        cut = sorted({0, len(seg), *(rng.randrange(len(seg) + 1) for _ in range(rng.randint(0, 2)))})
        for a, b in zip(cut, cut[1:]):
            t += (b - a) * byte_time
            chunks.append((seg[a:b], t))
        total += len(seg)
        if not is_clean and idle_after_damage:
            t += 2 * TIMEOUT  # the line goes quiet: a partial frame now times out
    if idle_after_damage:
        chunks.append((b"", t))  # the line stays quiet at the end: the receiver polls once more
    return chunks, clean, damaged


def parse(table, chunks):
    p, model = Parser(table, TIMEOUT), ModelParser(table)
    frames = []
    for chunk, now in chunks:
        frames += p.feed_frames(chunk, now)
        model.feed(chunk, now)
    st = p.stats
    assert st.accounted(), st
    assert (frames, st.bad, st.dropped, st.dropped_bytes, st.pending) == model.state()
    return p, list(zip(model.starts, frames))


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("side", SIDES)
def test_random_bytes(side, seed):
    # GIVEN 10⁵ random bytes in random chunks at random times
    rng = random.Random(seed)
    table = SIDES[side]
    t, chunks, data = 0.0, [], rng.randbytes(FUZZ_BYTES)
    i = 0
    while i < len(data):
        n = rng.randint(1, 64)
        t += rng.choice([0.001, 0.01, 3 * TIMEOUT])
        chunks.append((data[i : i + n], t))
        i += n
    # WHEN parsed THEN no exception, agreement with the model, every byte accounted for
    p, _ = parse(table, chunks)
    assert p.stats.bytes_in == FUZZ_BYTES
    assert p.stats.bad > 0.8 * FUZZ_BYTES  # most random bytes are not headers (17 of 256 are)


@pytest.mark.parametrize("kind,seed", [("noise", 1), ("flip", 2), ("truncate", 3), ("interleave", 4), ("mixed", 5)])
@pytest.mark.parametrize("side", SIDES)
def test_damage_then_idle_recovers_every_untouched_message(side, kind, seed):
    table = SIDES[side]
    other = STATION_TABLE if table is VEHICLE_TABLE else VEHICLE_TABLE
    kinds = ["noise", "flip", "truncate", "interleave"] if kind == "mixed" else [kind]
    rng = random.Random(seed)
    chunks, clean, damaged = build(rng, table, other, kinds, idle_after_damage=True)
    p, emitted = parse(table, chunks)
    st = p.stats
    assert st.bytes_in >= FUZZ_BYTES and len(damaged) > 500
    # THEN every clean frame comes out at its own offset ...
    at = dict(emitted)
    assert all(at.get(off) == frame for off, frame in clean.items())
    # ... and every other frame lies wholly inside one damaged segment
    spurious = [(off, f) for off, f in emitted if off not in clean]
    starts = [a for a, _ in damaged]
    for off, f in spurious:
        a, b = damaged[bisect.bisect_right(starts, off) - 1]
        assert a <= off and off + len(f) <= b, (off, f)
    assert len(emitted) == len(clean) + len(spurious)
    if kind == "truncate":
        # each truncated frame waits for its data, then is dropped when the line idles
        assert (st.dropped, st.bad, len(spurious)) == (len(damaged), 0, 0)
        assert st.dropped_bytes == sum(b - a for a, b in damaged)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("side", SIDES)
def test_back_to_back_damage_loses_little(side, seed):
    # GIVEN damage of every kind with no idle time after it
    table = SIDES[side]
    other = STATION_TABLE if table is VEHICLE_TABLE else VEHICLE_TABLE
    rng = random.Random(seed)
    chunks, clean, damaged = build(rng, table, other, ["noise", "flip", "truncate", "interleave"], idle_after_damage=False)
    p, emitted = parse(table, chunks)
    assert p.stats.bytes_in >= FUZZ_BYTES
    # THEN the parser resynchronises: most clean frames still come out at their offsets
    at = dict(emitted)
    recovered = sum(at.get(off) == frame for off, frame in clean.items())
    assert recovered > 0.9 * len(clean), (recovered, len(clean))
    # and a clean frame is lost only right behind damage: a frame begun in damaged bytes
    # swallows at most 7 clean bytes, and the misalignment dies out within a few frames
    ends = sorted(b for _, b in damaged)
    lost = [off for off, frame in clean.items() if at.get(off) != frame]
    for off in lost:
        i = bisect.bisect_right(ends, off)
        assert i > 0 and off - ends[i - 1] < 24, off
