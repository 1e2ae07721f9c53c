"""Every message the vehicle recognises (PVASTRO.MSG): its effect and its answer on the wire.

The station side is raw bytes, as the 1990 SECS would put them on the line (SPEC §4 vectors).
"""

import pytest

from astro.pivecs import STATION_TABLE

from .fakeplant import FakePlant
from .harness import Harness


def decode_all(data):
    """(name, value) of every vehicle→station frame in ``data`` (asserts clean framing)."""
    out, i = [], 0
    by_header = {s.header: s for s in STATION_TABLE}
    while i < len(data):
        spec = by_header[data[i]]
        out.append((spec.name, spec.decode(data[i + 1:i + 1 + spec.length])))
        i += 1 + spec.length
    return out


def test_switch_panel_sets_the_controller_powers_up_and_polls_the_hand_controllers():
    h = Harness()
    # WHEN SECS sends power+P+D+I+depth (SPEC vector B1 EC)
    h.send(b"\xB1\xEC")
    # THEN the controller has the byte, main power is on, and the HCs are polled (50, 58)
    assert h.v.ctl.panel == 0xEC and h.v.panel == 0xEC
    assert h.backend.power is True
    assert h.wire() == b"\x50\x58"
    assert any("SWITCH 0xEC power P D depth I" in ln for ln in h.log.lines())


def test_chained_requests_ask_for_the_panel_again_at_once_as_rx_spanel_did():
    h = Harness(chain_requests=True)
    h.send(b"\xB1\x80")
    assert h.wire().count(b"\x60") == 1


def test_power_off_zeroes_thrusters_and_the_relay():
    h = Harness()
    h.send(b"\xB1\x80")
    h.send(b"\xAB\xFF\x80\x80")  # full roll on the RHC
    h.cycle()
    assert h.v.motors == (0, 0, 0, 0, 15, -15, -15, 15)
    h.send(b"\xB1\x00")
    assert h.backend.power is False and h.v.motors == (0,) * 8


def test_hand_controllers_reach_the_thrusters_and_are_asked_for_again_while_powered():
    h = Harness(chain_requests=True)
    h.send(b"\xB1\x80")
    h.wire()
    # WHEN the THC pushes full +x (0xFF)
    h.send(b"\xA3\xFF\x80\x80")
    assert h.v.thc == (0xFF, 0x80, 0x80)
    # (this station answers no request, so the chains re-ask each kind one request_interval
    # later, RequestChain's retry: the wire also holds those, 60 and then 50)
    assert h.wire().count(b"\x50") == 1  # RX_THC: pvRequest(TXTHC)
    h.send(b"\xAB\x80\x80\x00")  # full negative yaw on the RHC
    assert h.v.rhc == (0x80, 0x80, 0x00)
    assert h.wire().count(b"\x58") == 1
    h.cycle()
    # THEN JetSelect: x = +15 on the four X units, yaw −15: LSX/USX 15-15=0, LPX/UPX 15+15→15
    assert h.v.motors == (0, 0, 15, 15, 0, 0, 0, 0)


def test_hand_controllers_disabled_are_not_polled_and_count_as_centred():
    h = Harness(chain_requests=True)
    h.send(b"\xB1\x82")  # power + hand controllers off
    h.send(b"\xA3\xFF\x80\x80")
    assert h.wire() == b"\x60"  # only the panel is asked for again, never TXTHC/TXRHC
    h.cycle()
    assert h.v.motors == (0,) * 8


def test_camera_iris_takes_the_low_nibble():
    h = Harness()
    h.send(b"\xB9\x5A")
    assert h.v.iris == 0x0A and h.backend.iris == 0x0A


def test_euler_sets_the_desired_attitude_and_clears_the_integral():
    h = Harness()
    h.send(b"\xB1\xC4")  # power, P, I
    h.send(b"\xC4\x1E\x2D\x01\x00")  # roll −30, pitch 45 (SPEC vector)
    assert h.v.euler == (-30, 45)
    h.cycle(3)
    assert h.v.ctl.esum != (0.0, 0.0)
    h.send(b"\xC4\x00\x00\x00\x00")
    assert h.v.ctl.esum == (0.0, 0.0)
    assert h.v.euler == (0, 0)


@pytest.mark.parametrize("frame, key, value", [
    (b"\xCB\x01\x02\x03", "p", (1, 2, 3)),
    (b"\xD3\x04\x05\x06", "d", (4, 5, 6)),
    (b"\xDA\x0B\x0C", "i", (11, 12)),
    (b"\xE3\x07\x08\x09", "depth", (7, 8, 9)),
])
def test_gain_messages_set_their_term_only(frame, key, value):
    h = Harness()
    before = h.v.ctl.gains
    h.send(frame)
    after = h.v.ctl.gains
    assert tuple(after[key]) == value
    assert {k: tuple(v) for k, v in after.items() if k != key} == \
           {k: tuple(v) for k, v in before.items() if k != key}


def test_gains_change_the_controller_output():
    h = Harness(plant=FakePlant(roll=0.0))
    h.send(b"\xB1\xC0")  # power + P
    h.send(b"\xC4\x0A\x00\x00\x00")  # desired roll 10
    h.cycle()
    m8 = h.v.motors
    h.send(b"\xCB\x04\x04\x04")  # P gains 8 -> 4
    h.cycle()
    assert abs(h.v.motors[4]) < abs(m8[4])


def test_txstats_answers_leak_bits_and_a_new_leak_is_sent_unasked():
    plant = FakePlant()
    h = Harness(plant=plant)
    h.send(b"\x68")
    assert h.wire() == b"\xB1\x00"
    plant.leaks = 0x04  # control box
    h.cycle()
    assert h.wire() == b"\xB1\x04"  # at once, no request
    assert any("LEAK" in ln and "control box" in ln for ln in h.log.lines())
    h.send(b"\x68")
    assert h.wire() == b"\xB1\x04"


def test_txpgauge_and_txgyros_answer_the_last_cycle_packed_as_tx_pgauge():
    h = Harness()
    h.cycle()
    h.send(b"\x70")
    frame = h.wire()
    assert frame[0] == 0xBF and len(frame) == 8
    assert decode_all(frame) == [("RXPGAUGE", tuple(h.v.out.pgauge))]
    h.send(b"\x78")
    assert decode_all(h.wire()) == [("RXGYROS", tuple(h.v.out.gyros))]


def test_txpgauge_matches_the_spec_packing_vector():
    plant = FakePlant()
    plant.gauge_override = (2048, 2049, 2100, 4095)
    plant.gyro_override = (4095 - 2048, 0, 4095)  # roll/yaw are flipped by RdAtoD
    h = Harness(plant=plant)
    h.cycle()
    h.send(b"\x70")
    assert h.wire() == bytes.fromhex("BF 80 00 80 01 34 8F FF")
    h.send(b"\x78")
    assert h.wire() == bytes.fromhex("C6 80 00 00 00 00 00")  # flipped 4095 -> 0


def test_comtest_is_answered_comaok_and_stop_is_ignored():
    h = Harness()
    h.send(b"\x00")
    assert h.wire() == b"\x08"
    h.send(b"\x08")  # COMAOK from the station: noted, not answered
    assert h.wire() == b""
    assert any("COMAOK from the station" in ln for ln in h.log.lines())
    h.send(b"\xB1\x80")
    h.wire()
    h.send(b"\x18")
    assert h.v.panel == 0x80 and h.wire() == b""
    assert any("STOP received" in ln for ln in h.log.lines())


def test_shutdn_turns_everything_off():
    h = Harness()
    h.send(b"\xB1\xEC")
    h.send(b"\xA3\xFF\xFF\xFF")
    h.cycle()
    h.send(b"\x10")
    assert h.v.panel == 0 and h.v.ctl.panel == 0
    assert h.v.thc == (0x80, 0x80, 0x80) and h.v.rhc == (0x80, 0x80, 0x80)
    assert h.backend.power is False and h.v.motors == (0,) * 8
    h.cycle()
    assert h.v.motors == (0,) * 8


def test_zero_reset_levels_the_selected_gauge_pair_with_thrusters_at_zero():
    plant = FakePlant()
    plant.gauge_override = (2000, 2010, 2030, 2070)
    h = Harness(plant=plant)
    h.send(b"\xB1\x9A")  # power + zero reset + PGADJ1 (0x08) + PGADJ23 (0x02)
    h.cycle()
    assert h.v.motors == (0,) * 8
    assert h.v.ctl.pgadj == (10, 0, 20)  # a[1]-a[0], untouched, a[2]-a[1]


def test_zero_reset_centres_the_stored_hand_controllers():
    h = Harness()
    h.send(b"\xB1\x80")
    h.send(b"\xA3\xFF\x80\x80")  # THC full +x
    h.cycle()
    assert h.v.motors == (15, 15, 15, 15, 0, 0, 0, 0)
    # WHEN the station goes quiet on the HCs and zero reset is thrown, then released
    h.send(b"\xB1\x90")
    h.cycle(2)
    h.send(b"\xB1\x80")
    h.cycle()
    # THEN the old THC value is gone (WPVASTRO.C reset branch: thc[i] = rhc[i] = 0x80)
    assert h.v.thc == h.v.rhc == (0x80, 0x80, 0x80)
    assert h.v.motors == (0,) * 8


def test_depth_hold_captures_the_current_depth_when_engaged():
    plant = FakePlant(depth=10.0)
    h = Harness(plant=plant)
    h.cycle()
    h.send(b"\xB1\x88")  # power + depth
    assert h.v.ctl.hold_depth == pytest.approx(sum(h.v.out.pgauge) // 4, abs=1)


def test_unrecognised_bytes_are_skipped_and_the_next_message_still_works():
    h = Harness()
    h.send(b"\xFF\x33\xB1\x80")
    assert h.v.panel == 0x80
    assert h.v.endpoint.stats.bad == 2


def test_handler_errors_are_logged_not_raised():
    h = Harness()

    class Broken:
        def __init__(self, inner):
            self.inner = inner

        def set_gains(self, **kw):
            raise ValueError("gains broke")

        def __getattr__(self, name):
            return getattr(self.inner, name)

    h.v.ctl = Broken(h.v.ctl)
    h.send(b"\xCB\x01\x02\x03\xB1\x80")
    assert h.v.panel == 0x80  # the next message in the batch still ran
    assert h.v.handler_errors == 1
    assert any("ERROR RXPGAIN handler: ValueError: gains broke" in ln for ln in h.log.lines())


class _Ep:
    """The part of an Endpoint a RequestChain uses: request, and when each kind was last sent."""

    def __init__(self, clock):
        self.clock = clock
        self.sent = []
        self.times = []
        self.last_requested = {}

    def request(self, name):
        self.sent.append(name)
        self.times.append(self.clock())
        self.last_requested[name] = self.clock()


def test_request_chain_merges_duplicate_chains_and_spaces_requests():
    t = [0.0]
    ep = _Ep(lambda: t[0])
    from astro.vehicle.handlers import RequestChain
    chain = RequestChain(ep, lambda: t[0], min_interval=0.02)
    chain.again("TXSPANEL")  # the first answer: ask at once
    assert ep.sent == ["TXSPANEL"]
    t[0] = 0.005
    chain.again("TXSPANEL")  # a second answer 5 ms later (a duplicate chain or unsolicited)
    chain.again("TXSPANEL")  # and a third
    assert ep.sent == ["TXSPANEL"] and chain.next_time() == pytest.approx(0.02)
    assert chain.merged == 1
    t[0] = 0.02
    chain.service(t[0])
    assert ep.sent == ["TXSPANEL", "TXSPANEL"]  # one request for three answers
    chain.again("TXTHC")  # kinds are independent
    assert ep.sent[-1] == "TXTHC"


def test_a_watch_re_request_counts_as_the_last_request_of_its_kind():
    from astro.vehicle.handlers import RequestChain

    # GIVEN a chain on an endpoint whose WLEN watch has just re-requested the panel
    t = [5.3903]
    ep = _Ep(lambda: t[0])
    chain = RequestChain(ep, lambda: t[0], min_interval=0.02)
    ep.request("TXSPANEL")  # the watch's re-request
    # WHEN its answer arrives 0.3 ms later
    t[0] = 5.3906
    chain.again("TXSPANEL")
    # THEN the chain does not ask again at once (the station would ignore a repeat that
    # soon), but request_interval after the watch's request
    assert ep.sent == ["TXSPANEL"]
    assert chain.next_time() == pytest.approx(5.3903 + 0.02)
    t[0] = 5.4103
    chain.service(t[0])
    assert ep.sent == ["TXSPANEL", "TXSPANEL"]


def test_a_watch_re_request_while_a_chain_request_is_due_moves_it_on():
    from astro.vehicle.handlers import RequestChain

    # GIVEN a chain request due at 0.02 s
    t = [0.0]
    ep = _Ep(lambda: t[0])
    chain = RequestChain(ep, lambda: t[0], min_interval=0.02)
    chain.again("TXTHC")
    t[0] = 0.001
    chain.again("TXTHC")
    assert chain.next_time() == pytest.approx(0.02)
    # WHEN a watch re-requests that kind at 0.015 s
    t[0] = 0.015
    ep.request("TXTHC")
    # THEN at 0.02 s nothing more goes out; the chain's request waits until 0.035 s
    t[0] = 0.02
    chain.service(t[0])
    assert ep.sent == ["TXTHC", "TXTHC"]
    assert chain.next_time() == pytest.approx(0.035)
    t[0] = 0.035
    chain.service(t[0])
    assert ep.sent == ["TXTHC", "TXTHC", "TXTHC"]


def test_the_endpoint_records_when_each_request_was_last_sent():
    from astro.pivecs import ManualClock, Side, memory_link_pair
    from astro.pivecs.dispatcher import Endpoint

    # GIVEN a vehicle endpoint with a WLEN watch on the panel
    clock = ManualClock()
    veh_link, _ = memory_link_pair(clock=clock)
    ep = Endpoint(Side.VEHICLE, veh_link)
    ep.watch("TXSPANEL", timeout=0.5)
    # WHEN the watch sends its first request, and later a direct request goes out
    t0 = clock()
    ep.poll()
    first = ep.last_requested["TXSPANEL"]
    clock.advance(0.25)
    ep.request("TXTHC")
    # THEN both are recorded, each at its time
    assert first == pytest.approx(t0)
    assert ep.last_requested["TXTHC"] == pytest.approx(clock())


def test_unsolicited_panels_do_not_multiply_request_chains():
    # GIVEN a station that also sends the panel unasked on every switch change (WPVSECS.C)
    h = Harness(chain_requests=True)
    for byte in (0x80, 0x84, 0x80, 0x84, 0x80):
        h.send(bytes((0xB1, byte)))
    h.wire()
    # WHEN it answers each TXSPANEL request for a while
    sent = 0
    for _ in range(30):
        data = h.wire()
        n = data.count(b"\x60")
        sent += n
        h.stn_link.write(b"\xB1\x80" * n)
        h.pump()
    # THEN at most one request is in flight per round trip (one chain), not five
    assert h.wire().count(b"\x60") <= 1
    assert sent <= 31


def test_extension_requests_answer_loop_stats_and_thruster_words():
    from astro.vehicle.extensions import STATION_EXT, motors_from_words

    h = Harness()
    h.send(b"\xB1\x80\xAB\xFF\x80\x80")
    h.cycle(3)
    h.wire()
    for i, late in enumerate((0.0001, 0.0002, 0.0003)):  # what the loop would have recorded
        h.v.loop.stats.record(0.4 * i, late_wall=late, work_wall=0.0001)
    h.send(b"\x30")  # TXLOOPST = 6 << 3
    frame = h.wire()
    spec = STATION_EXT["RXLOOPST"]
    assert frame[0] == spec.header
    st = spec.decode(frame[1:])
    assert st.mean_period_us == pytest.approx(400000, abs=1)
    assert st.std_period_us == 0 and st.p99_late_100us == 3 and st.skipped == 0
    h.send(b"\x40")  # TXMOTORS = 8 << 3
    frame = h.wire()
    assert frame[0] == STATION_EXT["RXMOTORS"].header
    assert motors_from_words(STATION_EXT["RXMOTORS"].decode(frame[1:])) == h.v.motors
    assert h.v.motors == (0, 0, 0, 0, 15, -15, -15, 15)
    # AND with power off the words are the zeros written, with the direction lines they kept
    h.send(b"\xB1\x00")
    h.cycle()
    h.wire()
    h.send(b"\x40")
    words = STATION_EXT["RXMOTORS"].decode(h.wire()[1:])
    assert tuple(words) == (0, 0, 0, 0, 0b0110_0000)


def _panel_requests_over(h, seconds, step=0.005):
    """Loop times (s) at which the vehicle's TXSPANEL requests are seen on the wire over the
    next ``seconds``, the station answering none; the vehicle wakes as its loop would."""
    seen = []
    end = h.clock.now() + seconds
    while h.clock.now() < end:
        h.advance(step)
        h.v._on_wake(h.clock.now())
        seen += [h.clock.now()] * [n for n, _ in decode_all(h.stn_link.read_available())
                                   ].count("TXSPANEL")
    return seen


def test_a_chain_request_the_station_does_not_answer_is_asked_again_one_interval_later():
    # GIVEN a chaining vehicle (request_interval 0.06 s; the WLEN re-poll 30 s away) whose
    # chain has just asked for the panel again on an answer
    h = Harness(chain_requests=True)
    h.advance(0.1)
    h.send(b"\xB1\x80")
    assert decode_all(h.wire()).count(("TXSPANEL", None)) == 1
    asked = h.v.endpoint.last_requested["TXSPANEL"]
    # WHEN the station does not answer that request (an answer of its came late, so the
    # next request fell inside its min_answer_interval)
    seen = _panel_requests_over(h, asked + 0.1 - h.clock.now())
    # THEN the chain asks again one request_interval after it, not at the re-poll
    assert len(seen) == 1
    assert seen[0] - asked == pytest.approx(0.06, abs=0.008)
    # AND once the station answers, the chain asks again when the retry's answer, had the
    # first request's been only late, would be in (twice as long after the retry as the
    # answer took after the first request)
    first, retried = asked, h.v.endpoint.last_requested["TXSPANEL"]
    h.stn_link.write(b"\xB1\x80")
    answered = h.clock.now()
    seen = _panel_requests_over(h, 0.3)
    # (the answer is read at the vehicle's next wake, ≤ 5 ms after it was written)
    assert seen and seen[0] - retried == pytest.approx(2 * (answered - first), abs=0.02)
    # AND that request, unanswered too, is retried after the backed-off delay: twice
    # request_interval, kept until a round trip is measured again (Karn)
    assert len(seen) >= 2 and seen[1] - seen[0] == pytest.approx(0.12, abs=0.008)


def test_a_chain_on_a_silent_link_gives_up_after_a_few_retries():
    # GIVEN a chain whose station has stopped answering
    h = Harness(chain_requests=True)
    h.advance(0.1)
    h.send(b"\xB1\x80")
    h.wire()
    # WHEN 1 s passes in silence
    seen = _panel_requests_over(h, 1.0)
    # THEN the chain retried CHAIN_RETRIES times, the first one request_interval after the
    # request, each later one twice as long after the one before (Karn's back-off), and
    # stopped (the WLEN re-poll, link_timeout / 2, is what asks a silent link)
    from astro.vehicle.handlers import CHAIN_RETRIES

    assert len(seen) == CHAIN_RETRIES
    gaps = [b - a for a, b in zip(seen, seen[1:])]
    assert gaps == pytest.approx([0.06 * 2 ** (i + 1) for i in range(len(gaps))], abs=0.008)


@pytest.mark.parametrize("panel_on, panel_off", [(0x80, 0x00), (0x80, 0x82), (0x81, 0x80)],
                         ids=["power-off", "hc-disabled", "dump"])
def test_a_scheduled_hand_controller_request_is_not_sent_once_polling_stops(panel_on,
                                                                           panel_off):
    # GIVEN a chaining vehicle, powered, whose TXTHC/TXRHC chain requests are scheduled
    # (answers came sooner than request_interval after the requests)
    h = Harness(chain_requests=True)
    h.advance(0.1)
    h.send(bytes((0xB1, panel_on)))  # the watches ask 50 58 now
    h.stn_link.write(b"\xA3\x80\x80\x80\xAB\x80\x80\x80")
    h.advance(0.02)
    h.v._idle(0.0)
    assert h.v.chain.next_time() is not None
    # WHEN, before they go out, main power goes off / the HCs are disabled / a dump starts
    h.stn_link.write(bytes((0xB1, panel_off)))
    h.advance(0.01)
    h.v._idle(0.0)
    h.stn_link.read_available()
    for _ in range(30):
        h.advance(0.005)
        h.v._on_wake(h.clock.now())
    # THEN no TXTHC / TXRHC goes out (RXTHC/RXRHC: "while power on, HC enabled, not dumping")
    names = [n for n, _ in decode_all(h.stn_link.read_available())]
    assert "TXTHC" not in names and "TXRHC" not in names


def test_a_chain_does_not_ask_twice_for_an_answer_that_is_only_slow():
    from astro.vehicle.handlers import RequestChain

    # GIVEN a chain whose answers take 0.1 s to come back (a full line, a time-scaled
    # vehicle on a 9600-baud port): longer than request_interval
    t = [0.0]
    ep = _Ep(lambda: t[0])
    chain = RequestChain(ep, lambda: t[0], min_interval=0.06)
    chain.again("TXSPANEL")
    ep.sent.clear()
    t[0] = 0.05  # (its first answer, 0.05 s after the request)
    chain.again("TXSPANEL")
    t[0] = 0.06
    chain.service(t[0])
    assert ep.sent == ["TXSPANEL"]
    t[0] = 0.16  # the next answer 0.1 s after its request
    chain.again("TXSPANEL")
    assert ep.sent == ["TXSPANEL", "TXSPANEL"]
    # WHEN the next answer is as slow THEN no retry goes out before twice that round trip
    assert chain.retry_delay() == pytest.approx(0.2)
    for t[0] in (0.22, 0.30, 0.35):
        chain.service(t[0])
    assert ep.sent == ["TXSPANEL", "TXSPANEL"]
    # AND one that stays unanswered is asked again then
    t[0] = 0.36
    chain.service(t[0])
    assert ep.sent == ["TXSPANEL"] * 3 and chain.retried == 1


def _fly_chain(latency, seconds, answer=lambda i: True, step=0.001, interval=0.06, settle=2.0):
    """A RequestChain against a station answering request i after `latency` s when
    `answer(i)`; returns (chain, the requests' send times, most requests in flight at once
    after the first `settle` s)."""
    from astro.vehicle.handlers import RequestChain

    t = [0.0]
    ep = _Ep(lambda: t[0])
    chain = RequestChain(ep, lambda: t[0], min_interval=interval)
    pending, most = [], 0
    chain.again("TXSPANEL")
    while t[0] < seconds:
        t[0] += step
        while len(pending) < len(ep.sent):  # each new request: its answer, if any, is due
            i = len(pending)
            pending.append(t[0] - step + latency if answer(i) else None)
        for i, due in enumerate(pending):
            if due is not None and due <= t[0]:
                pending[i] = None
                chain.again("TXSPANEL")
        chain.service(t[0])
        if t[0] > settle:
            most = max(most, sum(d is not None for d in pending))
    return chain, ep.times, most


def test_a_slow_station_gets_one_request_at_a_time_at_its_own_pace():
    # GIVEN a station that answers every request, 0.2 s after it (a line running full),
    # longer than request_interval (0.06 s)
    chain, sent, most = _fly_chain(latency=0.2, seconds=20.0)
    # WHEN the chain runs for 20 s
    # THEN, once it has measured the round trip, it keeps one request in flight and asks
    # once per round trip (5/s), not at the 1/request_interval cap (16.7/s) with two or
    # three in flight (before Karn's rule and back-off: 16.7/s, three in flight)
    assert most == 1
    assert len(sent) / 20.0 == pytest.approx(5.0, abs=0.3)
    assert chain.retry_delay() == pytest.approx(0.4, abs=0.01)  # twice the true round trip


def test_round_trips_are_not_taken_across_a_retry():
    # GIVEN a station that misses every fourth request and answers the rest in 10 ms
    chain, sent, _ = _fly_chain(latency=0.01, seconds=10.0, answer=lambda i: i % 4 != 3)
    # THEN the retry delay stays at request_interval (a lost-then-retried request's long
    # "round trip" is no sample: Karn's rule), so retries stay one interval behind
    assert chain.retry_delay() == pytest.approx(0.06)
    assert chain.retried > 0


def test_one_lost_request_costs_one_retry_not_the_rate():
    # GIVEN a station answering in 10 ms that misses one request (the fourth)
    chain, sent, most = _fly_chain(latency=0.01, seconds=10.0, answer=lambda i: i != 3)
    # THEN that request is retried once and the chain goes on at its pace (16.7/s), not
    # taking the next real answer for the lost one's and backing off (1.8/s)
    assert chain.retried == 1
    assert len(sent) / 10.0 > 15.0 and most == 1


def test_three_lost_requests_in_a_row_cost_no_long_stall():
    # GIVEN a station answering in 10 ms that misses three requests in a row
    chain, sent, _ = _fly_chain(latency=0.01, seconds=10.0, answer=lambda i: i not in (3, 4, 5))
    # THEN once it answers again the chain goes on within a few request intervals: the wait
    # for late answers is judged on the round trip measured before, not on the outage
    # (that made a 0.85 s stall: stale hand controllers, near the 1 s link timeout)
    gaps = [b - a for a, b in zip(sent, sent[1:])]
    assert max(gaps) < 0.5 and len(sent) / 10.0 > 15.0
