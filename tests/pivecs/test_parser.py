"""Stream parser: chunking, bad messages, inter-byte timeout, byte accounting.

``pivecs_model.ModelParser`` is an independent byte-at-a-time statement of the rules; the fast
parser must agree with it on every input (the fuzz tests in test_fuzz.py lean on this too).
"""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from astro.pivecs import STATION_TABLE, VEHICLE_TABLE, Gauges, Parser
from pivecs_model import TIMEOUT, ModelParser

def run_both(table, chunks):
    """Feed ``[(bytes, time)]`` to the fast parser and the model; return both states."""
    fast = Parser(table, TIMEOUT)
    model = ModelParser(table)
    frames = []
    for chunk, now in chunks:
        frames += fast.feed_frames(chunk, now)
        model.feed(chunk, now)
    st_ = fast.stats
    assert st_.accounted(), st_
    assert st_.bytes_in == sum(len(c) for c, _ in chunks)
    assert st_.messages == len(frames) and st_.message_bytes == sum(map(len, frames))
    return (frames, st_.bad, st_.dropped, st_.dropped_bytes, st_.pending), model.state()


def test_a_clean_stream_in_one_chunk():
    s = STATION_TABLE
    stream = s["RXCOUNT"].encode(1000) + s["TXSPANEL"].encode() + s["RXPGAUGE"].encode(Gauges(1, 2, 3, 4))
    p = Parser(s)
    msgs = p.feed(stream, 0.0)
    assert [m.name for m in msgs] == ["RXCOUNT", "TXSPANEL", "RXPGAUGE"]
    assert msgs[0].value == 1000 and msgs[2].value == Gauges(1, 2, 3, 4)
    assert p.stats.bad == 0 and p.stats.pending == 0 and p.stats.accounted()


def test_one_byte_at_a_time_equals_one_chunk():
    s = VEHICLE_TABLE
    stream = s["RXTHC"].encode((1, 2, 3)) + s["RXEULER"].encode((-30, 45)) + s["TXGYROS"].encode()
    p = Parser(s)
    out = [f for b in stream for f in p.feed_frames(bytes([b]), 0.0)]
    assert out == Parser(s).feed_frames(stream, 0.0) == [stream[0:4], stream[4:9], stream[9:]]


def test_unrecognised_byte_is_one_bad_message_then_resume():
    # 0xBF (RXPGAUGE) is a station header; the vehicle does not recognise it
    p = Parser(VEHICLE_TABLE)
    frames = p.feed_frames(b"\xbf\xff" + VEHICLE_TABLE["RXSPANEL"].encode(0x80), 0.0)
    assert frames == [b"\xb1\x80"]
    assert p.stats.bad == 2


def test_a_recognised_header_with_another_length_is_bad():
    # message 22 is RXSPANEL with 1 byte; 0xB2 (22 with 2 bytes) is not recognised
    p = Parser(VEHICLE_TABLE)
    assert p.feed_frames(b"\xb2", 0.0) == [] and p.stats.bad == 1


def test_stalled_message_is_dropped_and_counted():
    p = Parser(STATION_TABLE, inter_byte_timeout=TIMEOUT)
    assert p.feed_frames(b"\xbf\x80\x00", 0.0) == []  # RXPGAUGE, 2 of 7 data bytes
    assert p.stats.pending == 3
    # WHEN more than the timeout passes before the rest THEN the partial is dropped
    assert p.feed_frames(b"\xca\x03\xe8", 0.0 + TIMEOUT * 1.5) == [b"\xca\x03\xe8"]
    assert (p.stats.dropped, p.stats.dropped_bytes, p.stats.pending) == (1, 3, 0)
    assert p.stats.accounted()


def test_slow_but_timely_bytes_are_not_dropped():
    p = Parser(STATION_TABLE, inter_byte_timeout=TIMEOUT)
    frame = STATION_TABLE["RXGYROS"].encode((1, 2, 3))
    out = [f for i, b in enumerate(frame) for f in p.feed_frames(bytes([b]), i * TIMEOUT * 0.9)]
    assert out == [frame] and p.stats.dropped == 0


def test_expire_without_new_bytes():
    p = Parser(STATION_TABLE, inter_byte_timeout=TIMEOUT)
    p.feed_frames(b"\xc6\x01", 1.0)
    assert not p.expire(1.0 + TIMEOUT / 2)
    assert p.expire(1.0 + TIMEOUT * 2)
    assert p.stats.dropped == 1 and p.stats.pending == 0 and p.stats.accounted()


def test_non_bytes_input_never_raises():
    p = Parser(STATION_TABLE)
    for junk in (None, 5, "text", [1, 2], b""):
        assert p.feed(junk, 0.0) == []
    assert p.stats.bytes_in == 0


def test_bad_timeout_is_rejected():
    with pytest.raises(ValueError, match="inter_byte_timeout"):
        Parser(STATION_TABLE, inter_byte_timeout=0)


@given(
    data=st.binary(max_size=300),
    cuts=st.lists(st.integers(0, 300), max_size=20),
    gaps=st.lists(st.floats(0, 2 * TIMEOUT), max_size=21),
    side=st.sampled_from([VEHICLE_TABLE, STATION_TABLE]),
)
def test_fast_parser_agrees_with_the_byte_model(data, cuts, gaps, side):
    # GIVEN any bytes, any split into chunks and any gaps between chunks
    bounds = sorted({0, len(data), *(c for c in cuts if c <= len(data))})
    t, chunks = 0.0, []
    for i, (a, b) in enumerate(zip(bounds, bounds[1:])):
        t += gaps[i] if i < len(gaps) else 0.0
        chunks.append((data[a:b], t))
    # THEN the fast parser and the model produce the same frames and counters
    fast, model = run_both(side, chunks)
    assert fast == model
