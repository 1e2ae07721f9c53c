"""Endpoint: handlers per side, pvRequest, answers, the WLEN re-request rule, timeouts, stats.

All on a paced in-memory link with a manual clock, so time is exact and nothing sleeps.
"""

import math

import pytest

from astro.pivecs import (
    WLEN,
    Endpoint,
    Euler,
    Gauges,
    ManualClock,
    Side,
    Status,
    SwitchPanel,
    memory_link_pair,
)


@pytest.fixture
def pair():
    clock = ManualClock()
    a, b = memory_link_pair(clock=clock)
    return clock, Endpoint(Side.VEHICLE, a), Endpoint(Side.STATION, b)


def settle(clock, *endpoints, seconds=0.2, step=0.001):
    """Advance time in small steps, polling every endpoint, until ``seconds`` have passed."""
    end = clock() + seconds
    while clock() < end:
        clock.advance(step)
        for ep in endpoints:
            ep.poll()


def test_handlers_are_per_side_and_by_name(pair):
    clock, veh, stn = pair
    seen = []
    veh.on("RXSPANEL", lambda m: seen.append(("veh", m.name, m.value)))
    stn.on("RXSTATS", lambda m: seen.append(("stn", m.name, m.value)))
    stn.send("RXSPANEL", SwitchPanel.MAIN_POWER | SwitchPanel.P)
    veh.send("RXSTATS", Status.DUMPING)
    settle(clock, veh, stn)
    assert sorted(seen) == [
        ("stn", "RXSTATS", Status.DUMPING),
        ("veh", "RXSPANEL", SwitchPanel.MAIN_POWER | SwitchPanel.P),
    ]
    # 0xB1 is RXSPANEL to the vehicle and RXSTATS to the station: each side uses its own table


def test_unknown_names_are_value_errors_naming_the_table(pair):
    _, veh, stn = pair
    with pytest.raises(ValueError, match="vehicle recognises"):
        veh.on("RXPGAUGE", print)  # a station message
    with pytest.raises(ValueError, match="station recognises"):
        veh.send("RXTHC", (1, 2, 3))  # the vehicle does not send RXTHC
    with pytest.raises(ValueError, match="a request is a header without data"):
        veh.request("RXPGAUGE")
    with pytest.raises(ValueError, match="not a request"):
        veh.watch("RXPGAUGE")
    with pytest.raises(ValueError, match="Gauges"):
        veh.send("RXPGAUGE", (1, 2, 3))
    with pytest.raises(ValueError, match="side must be"):
        Endpoint("boat", None)


def test_request_is_a_header_without_data_and_is_answered(pair):
    clock, veh, stn = pair
    veh.on_request("TXPGAUGE", lambda: Gauges(2048, 2049, 2100, 4095))
    got = []
    stn.on("RXPGAUGE", lambda m: got.append(m))
    stn.request("TXPGAUGE")
    assert stn.stats.bytes_tx == 1 and stn.stats.requests == 1
    settle(clock, veh, stn)
    assert [m.value for m in got] == [Gauges(2048, 2049, 2100, 4095)]
    assert got[0].frame == bytes.fromhex("BF 80 00 80 01 34 8F FF")
    # the answer took the request byte plus 8 answer bytes at 11/9600 s each
    assert got[0].time >= 9 * 11 / 9600


def test_provider_returning_none_sends_nothing(pair):
    clock, veh, stn = pair
    veh.on_request("TXCOUNT", lambda: None)
    stn.request("TXCOUNT")
    settle(clock, veh, stn)
    assert veh.stats.messages_rx == 1 and veh.stats.bytes_tx == 0


def test_comtest_is_answered_with_comaok(pair):
    clock, veh, stn = pair
    stn.request("COMTEST")
    settle(clock, veh, stn)
    assert stn.stats.rx_by_name["COMAOK"] == 1


def test_wlen_rule_re_requests_after_more_than_five_messages(pair):
    # WPVASTRO.C: if ((CurrMsg - LastSPanel) > WLEN) pvRequest(TXSPANEL)
    clock, veh, stn = pair
    requests = []
    stn.on("TXSPANEL", lambda m: requests.append(stn.message_count))  # station never answers
    veh.watch("TXSPANEL", initial=False, timeout=None)
    for i in range(2 * WLEN + 2):
        stn.send("RXCAMERA", i % 16)  # unrelated traffic the vehicle counts
        settle(clock, veh, stn, seconds=0.01)
    # the vehicle re-requested after message 6 (6 - 0 > 5) and again after message 12
    assert veh.stats.re_requests == 2
    assert veh.stats.tx_by_name["TXSPANEL"] == 2


def test_answer_resets_the_wlen_count(pair):
    clock, veh, stn = pair
    stn.on_request("TXSPANEL", lambda: SwitchPanel.MAIN_POWER)
    veh.watch("TXSPANEL", initial=False, timeout=None)
    for i in range(WLEN + 1):
        stn.send("RXCAMERA", 1)
        settle(clock, veh, stn, seconds=0.01)
    assert veh.stats.re_requests == 1
    # the answer came back; WLEN more unrelated messages do not trigger another request
    for i in range(WLEN - 1):
        stn.send("RXCAMERA", 1)
        settle(clock, veh, stn, seconds=0.01)
    assert veh.stats.re_requests == 1 and veh.stats.rx_by_name["RXSPANEL"] == 1


def test_silent_link_is_re_polled_by_the_wall_clock_timeout(pair):
    clock, veh, stn = pair
    veh.watch("TXSPANEL", timeout=0.5, initial=True)
    settle(clock, veh, stn, seconds=0.01)
    assert veh.stats.re_requests == 1  # initial request
    settle(clock, veh, stn, seconds=0.45)
    assert veh.stats.re_requests == 1
    settle(clock, veh, stn, seconds=0.1)
    assert veh.stats.re_requests == 2  # no answer within 0.5 s: asked again


def test_disabled_watch_sends_nothing(pair):
    clock, veh, stn = pair
    power = {"on": False}
    veh.watch("TXTHC", enabled=lambda: power["on"], timeout=0.1)
    settle(clock, veh, stn, seconds=0.5)
    assert veh.stats.requests == 0
    power["on"] = True
    settle(clock, veh, stn, seconds=0.01)
    assert veh.stats.requests == 1


def test_link_statistics_account_both_ways(pair):
    clock, veh, stn = pair
    assert stn.stats.since_heard(clock()) == math.inf
    veh.send("RXCOUNT", 3)  # 3 bytes
    veh.send_frame(b"\xff\xbf\x80")  # 1 bad byte, then a partial RXPGAUGE that stalls
    settle(clock, veh, stn, seconds=0.5)
    s = stn.stats
    assert (s.messages_rx, s.bytes_rx, s.bad, s.dropped, s.dropped_bytes) == (1, 6, 1, 1, 2)
    assert veh.stats.bytes_tx == 6 and veh.stats.messages_tx == 1
    assert s.unhandled == 1  # nobody registered RXCOUNT
    assert s.since_heard(clock()) == pytest.approx(0.5 - 3 * 11 / 9600, abs=0.002)


def test_a_late_read_is_not_a_stall(pair):
    # GIVEN the station reads its link only after a pause longer than the inter-byte timeout
    clock, vehicle, station = pair
    vehicle.send("RXPGAUGE", Gauges(2048, 2049, 2100, 4095))
    clock.advance(station.parser.inter_byte_timeout * 5)  # all 8 bytes have long since arrived
    # WHEN it reads the backlog in two pieces, the second again late
    station.link.read_available = _split_reads(station.link.read_available, 3)
    first = station.poll()
    clock.advance(station.parser.inter_byte_timeout * 5)
    second = station.poll()
    # THEN the message is whole: read time is not arrival time, nothing was dropped
    assert first == [] and [m.name for m in second] == ["RXPGAUGE"]
    assert second[0].value == Gauges(2048, 2049, 2100, 4095)
    assert station.parser.stats.dropped == 0


def test_a_silent_line_still_drops_a_stalled_message(pair):
    # GIVEN half a message, then a silent line for longer than the timeout
    clock, vehicle, station = pair
    vehicle.link.write(bytes([0xBF, 0x80, 0x00]))
    settle(clock, station, seconds=0.05)
    clock.advance(station.parser.inter_byte_timeout * 2)
    # WHEN the station reads and finds nothing new
    station.poll()
    # THEN the partial message is dropped and counted
    assert station.parser.stats.dropped == 1 and station.parser.pending == b""


def test_a_reader_waiting_on_a_silent_line_drops_a_stalled_message_when_new_bytes_wake_it(pair):
    # GIVEN the vehicle has read a lone noise byte 0xB1 (an RXSPANEL header without its data)
    clock, vehicle, station = pair
    got = []
    vehicle.on("RXEULER", lambda m: got.append(m.value))
    station.link.write(b"\xb1")
    settle(clock, vehicle, seconds=0.01)
    assert vehicle.parser.pending == b"\xb1"
    # WHEN it waits on the line (as the vehicle loop does), which stays silent for three
    # timeouts until the next real message arrives and wakes it
    gap = vehicle.parser.inter_byte_timeout * 3
    _peer_writes_during_next_wait(vehicle.link, clock, gap, lambda: station.send("RXEULER", Euler(-30, 45)))
    vehicle.poll(timeout=1.0)
    settle(clock, vehicle, seconds=0.05)
    # THEN the noise byte was dropped before the new bytes were parsed: the message is whole,
    # not read as the switch byte of an RXSPANEL (0xC4: main power on)
    assert got == [Euler(-30, 45)]
    assert vehicle.stats.rx_by_name.get("RXSPANEL", 0) == 0
    assert (vehicle.stats.dropped, vehicle.stats.dropped_bytes, vehicle.stats.bad) == (1, 1, 0)


def test_a_late_reader_that_then_waits_keeps_a_message_whose_bytes_arrived_in_time(pair):
    # GIVEN the station has read the first 3 bytes of a message, and reads on only after a
    # pause longer than the inter-byte timeout (the rest has long since arrived)
    clock, vehicle, station = pair
    vehicle.send("RXPGAUGE", Gauges(2048, 2049, 2100, 4095))
    clock.advance(station.parser.inter_byte_timeout * 5)
    station.link.read_available = _split_reads(station.link.read_available, 3)
    first = station.poll()
    clock.advance(station.parser.inter_byte_timeout * 5)
    # WHEN it polls with a wait: the bytes are already there, so it never waits
    second = station.poll(timeout=1.0)
    # THEN the message is whole: a wait only counts as observed silence on a silent line
    assert first == [] and [m.value for m in second] == [Gauges(2048, 2049, 2100, 4095)]
    assert station.parser.stats.dropped == 0


def _wakes_late_from_next_wait(link, clock, late):
    """Make the next ``link.wait`` end as usual (when bytes arrive), but its thread run only
    ``late`` s after that (a scheduler delay, or a UI thread holding the GIL)."""
    real_wait = link.wait

    def wait(timeout):
        link.wait = real_wait
        real_wait(timeout)
        clock.advance(late)

    link.wait = wait


def _half_read_gauges(clock, vehicle, station):
    """The vehicle sends RXPGAUGE; the station reads its first bytes: a partial is pending."""
    vehicle.send("RXPGAUGE", Gauges(2048, 2049, 2100, 4095))
    clock.advance(0.0025)  # two of its 8 bytes have arrived (~1.1 ms a byte)
    station.poll()
    assert station.parser.pending


def test_a_reader_that_wakes_late_within_its_wake_slack_keeps_a_message_that_arrived_in_time():
    # GIVEN a station endpoint with a wake slack (the UI thread it shares the GIL with) that
    # has read the first bytes of a message
    clock = ManualClock()
    a, b = memory_link_pair(clock=clock)
    vehicle = Endpoint(Side.VEHICLE, a)
    station = Endpoint(Side.STATION, b, wake_slack=0.4)
    got = []
    station.on("RXPGAUGE", lambda m: got.append(m.value))
    _half_read_gauges(clock, vehicle, station)
    # WHEN its wait ends on the next byte (~1 ms later) but its thread runs 150 ms late
    _wakes_late_from_next_wait(station.link, clock, 0.15)
    station.poll(timeout=0.5)
    # THEN the message is whole: a wake-up later than the timeout but within the slack is no
    # proof of a stall
    assert got == [Gauges(2048, 2049, 2100, 4095)]
    assert (station.stats.dropped, station.stats.bad) == (0, 0)


def test_a_reader_with_a_wake_slack_still_drops_noise_followed_by_a_message_after_timeout_and_slack():
    # GIVEN a vehicle endpoint with a wake slack that has read a lone noise byte 0xB1
    clock = ManualClock()
    a, b = memory_link_pair(clock=clock)
    vehicle = Endpoint(Side.VEHICLE, a, wake_slack=0.4)
    station = Endpoint(Side.STATION, b)
    got = []
    vehicle.on("RXEULER", lambda m: got.append(m.value))
    station.link.write(b"\xb1")
    settle(clock, vehicle, seconds=0.01)
    # WHEN the line stays silent for longer than the timeout plus the slack, then a message
    gap = vehicle.parser.inter_byte_timeout + vehicle.wake_slack + 0.05
    _peer_writes_during_next_wait(vehicle.link, clock, gap, lambda: station.send("RXEULER", Euler(-30, 45)))
    vehicle.poll(timeout=1.0)
    settle(clock, vehicle, seconds=0.05)
    # THEN the noise byte was dropped and the message is whole
    assert got == [Euler(-30, 45)]
    assert (vehicle.stats.dropped, vehicle.stats.dropped_bytes, vehicle.stats.bad) == (1, 1, 0)


def test_a_negative_wake_slack_is_refused():
    # GIVEN / WHEN an endpoint is made with a negative wake slack THEN ValueError names it
    clock = ManualClock()
    a, _ = memory_link_pair(clock=clock)
    with pytest.raises(ValueError, match="wake_slack"):
        Endpoint(Side.VEHICLE, a, wake_slack=-0.1)


def _peer_writes_during_next_wait(link, clock, after, write):
    """Make the next ``link.wait``: the line stays silent ``after`` s, then ``write()`` runs and
    the wait goes on until the first of those bytes arrives (a memory link's wait ends there)."""
    real_wait = link.wait

    def wait(timeout):
        link.wait = real_wait
        clock.advance(after)
        write()
        real_wait(timeout - after)

    link.wait = wait


def _split_reads(read, first_len):
    """Make the next read return only ``first_len`` bytes of what is waiting, the rest later."""
    backlog = bytearray()

    def reader():
        backlog.extend(read())
        if first_len and len(backlog) > first_len and not getattr(reader, "done", False):
            reader.done = True
            out = bytes(backlog[:first_len])
        else:
            out = bytes(backlog)
        del backlog[: len(out)]
        return out

    return reader
