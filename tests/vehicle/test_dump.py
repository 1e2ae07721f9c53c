"""Data taking and the 1990 dump sequence, and the link watchdog, on the wire."""

import pytest

from astro.vehicle import NullBackend

from .fakeplant import FakePlant
from .harness import Harness, serial_vehicle
from .test_handlers import decode_all


def _take_data(h, cycles):
    h.send(b"\xB1\x81")  # power + take data
    h.wire()
    taken = []
    for _ in range(cycles):
        h.cycle()
        taken.append((tuple(h.v.out.pgauge), tuple(h.v.out.gyros)))
    return taken


def test_release_sends_count_and_dumping_status_then_samples_on_request():
    h = Harness(plant=FakePlant(roll=20.0))
    taken = _take_data(h, 7)
    # WHEN TKDATA is released
    h.send(b"\xB1\x80")
    # THEN main power is off, and RXCOUNT 7 then RXSTATS with bit 0 go out
    assert h.backend.power is False
    assert h.wire() == b"\xCA\x00\x07\xB1\x01"
    assert h.v.status_byte() == 0x01
    # the panel is ignored while dumping (defect 2)
    h.send(b"\xB1\xEC")
    assert h.v.panel == 0 and h.v.ctl.panel == 0 and h.backend.power is False
    # each TXPGAUGE / TXGYROS gets the next stored sample
    got = []
    for i in range(7):
        h.send(b"\x70\x78")
        frames = decode_all(h.wire())
        (n1, g), (n2, y) = frames[:2]
        assert (n1, n2) == ("RXPGAUGE", "RXGYROS")
        got.append((tuple(g), tuple(y)))
        # THEN right behind the last sample, bit 0 is cleared
        assert frames[2:] == ([("RXSTATS", 0)] if i == 6 else [])
    assert got == taken
    assert not h.v.data.dumping
    dump_lines = [ln for ln in h.log.lines() if " DUMP " in ln]
    assert "start: 7 samples" in dump_lines[0] and "done: 7 samples sent" in dump_lines[-1]
    # and the panel applies again: power comes back from the station's switch
    h.send(b"\xB1\xEC")
    assert h.v.ctl.panel == 0xEC and h.backend.power is True


def test_while_dumping_the_status_is_repeated_and_txcount_answers_the_count():
    h = Harness(status_interval=0.3)
    _take_data(h, 3)
    h.send(b"\xB1\x80")
    h.wire()
    h.cycle(2)
    assert h.wire() == b"\xB1\x01\xB1\x01"
    h.send(b"\x80")
    assert h.wire() == b"\xCA\x00\x03"


def test_while_dumping_the_status_goes_out_every_cycle_when_the_interval_is_the_period():
    # GIVEN status_interval = period = 0.4 s, a dump under way
    h = Harness(status_interval=0.4)
    _take_data(h, 3)
    h.send(b"\xB1\x80")
    h.wire()
    # WHEN the cycles start with the usual jitter (a few ms late, then on time)
    for dt in (0.41, 0.39, 0.4, 0.4, 0.38, 0.42, 0.4):
        h.cycle(dt=dt)
    # THEN RXSTATS (bit 0) goes out every cycle, every status_interval, none skipped
    assert h.wire() == b"\xB1\x01" * 7


def test_while_dumping_a_longer_interval_keeps_its_average_rate():
    # GIVEN status_interval 1.0 s, longer than a cycle, a dump under way
    h = Harness(status_interval=1.0)
    _take_data(h, 3)
    h.send(b"\xB1\x80")
    h.wire()
    # WHEN 40 cycles pass
    sent = []
    for _ in range(40):
        h.cycle(dt=0.4)
        if h.wire() == b"\xB1\x01":
            sent.append(h.v.clock.now())
    # THEN the status goes out at the first cycle at or after each interval, on a fixed grid:
    # once a second on average (counting from the last send instead gave one every 1.35 s
    # at this harness's cycle), never twice in a cycle
    gaps = [b - a for a, b in zip(sent, sent[1:])]
    assert 0.97 <= sum(gaps) / len(gaps) <= 1.03, gaps
    assert min(gaps) > 0.4


def test_no_control_and_no_thrust_while_dumping():
    h = Harness(plant=FakePlant(roll=30.0))
    h.send(b"\xC4\x2D\x00\x00\x00")
    _take_data(h, 2)
    h.send(b"\xB1\x80")
    h.cycle(3)
    assert h.v.motors == (0,) * 8
    assert all(m == (0,) * 8 for m, _ in h.plant.steps[-3:])


def test_a_second_run_replaces_the_first():
    h = Harness()
    _take_data(h, 4)
    h.send(b"\xB1\x80")
    for _ in range(4):
        h.send(b"\x70\x78")
    h.cycle()
    _take_data(h, 2)
    h.send(b"\xB1\x80")
    assert h.wire()[:3] == b"\xCA\x00\x02"


def test_raw_recording_stores_ad_counts():
    plant = FakePlant()
    plant.gyro_override = (100, 200, 300)
    h = Harness(plant=plant, record="raw")
    _take_data(h, 1)
    assert h.v.data.samples[0][4:] == (100, 200, 300)
    h2 = Harness(plant=plant)
    _take_data(h2, 1)
    assert h2.v.data.samples[0][4:] == (4095 - 100, 200, 4095 - 300)  # adjusted: flipped


def test_silence_zeroes_the_thrusters_at_the_timeout_and_only_a_panel_resumes():
    h = Harness(link_timeout=1.0)
    h.send(b"\xB1\x80")
    h.send(b"\xAB\xFF\x80\x80")
    h.cycle()
    assert h.v.motors != (0,) * 8
    last = h.v.watchdog.last_heard
    # WHEN nothing arrives for 1 s
    h.advance(1.0 - (h.clock.now() - last) + 1e-6)
    h.v._watchdog_wake(h.clock.now())
    # THEN the thrusters are zero at once, logged
    assert h.v.motors == (0,) * 8 and h.v.watchdog.tripped
    assert any("FAILSAFE link silent" in ln for ln in h.log.lines())
    h.cycle(2)
    assert h.v.motors == (0,) * 8
    # a hand-controller message does not resume
    h.send(b"\xAB\xFF\x80\x80")
    h.cycle()
    assert h.v.motors == (0,) * 8
    # a fresh switch panel does
    h.send(b"\xB1\x80")
    h.cycle()
    assert h.v.motors == (0, 0, 0, 0, 15, -15, -15, 15)
    assert any("FAILSAFE cleared" in ln for ln in h.log.lines())


def test_bad_sensor_data_is_counted_and_the_loop_keeps_flying():
    plant = FakePlant()
    h = Harness(plant=plant, stuck_cycles=2)
    h.send(b"\xB1\xE0")
    plant.gyro_override = (4095, 4095, 4095)
    h.cycle(3)
    plant.gauge_override = (0, 4095, 0, 4095)
    h.cycle(3)
    assert h.v.sensors.counts.stuck[4:] == [1, 1, 1]
    assert h.v.sensors.counts.total() >= 7
    assert h.v.controller_errors == 0 and h.v.cycles == 6
    assert h.log.lines("SENSOR")


def test_a_controller_exception_zeroes_thrusters_and_the_loop_survives():
    h = Harness()
    h.send(b"\xB1\x80\xAB\xFF\x80\x80")
    h.cycle()
    assert h.v.motors != (0,) * 8

    class Exploding:
        def __init__(self, inner):
            self.inner = inner

        def step(self, *a, **k):
            raise RuntimeError("core fault")

        def __getattr__(self, n):
            return getattr(self.inner, n)

    h.v.ctl = Exploding(h.v.ctl)
    h.cycle(2)
    assert h.v.motors == (0,) * 8 and h.v.controller_errors == 2
    assert any("ERROR cycle: RuntimeError: core fault" in ln for ln in h.log.lines())


def test_more_than_the_1990_thousand_samples_are_recorded_and_announced():
    h = Harness()
    _take_data(h, 1200)
    h.send(b"\xB1\x80")
    assert h.wire() == b"\xCA\x04\xB0\xB1\x01"  # RXCOUNT 1200


def test_a_full_buffer_drops_samples_logs_once_and_dumps_what_it_holds():
    h = Harness(max_samples=3)
    _take_data(h, 6)
    assert len(h.log.lines("DATA")) == 2  # "recording", then "buffer full" once
    assert "buffer full at 3 samples" in h.log.lines("DATA")[-1]
    h.send(b"\xB1\x80")
    assert h.wire() == b"\xCA\x00\x03\xB1\x01"
    assert "(3 dropped)" in h.log.lines("DUMP")[0]


@pytest.mark.parametrize("period", [0.4, 1.0, 2.0])
def test_a_silent_serial_link_is_re_polled_every_half_link_timeout_whatever_the_period(period):
    # GIVEN a vehicle on a serial link whose station never answers (link_timeout 1 s)
    v, link = serial_vehicle(period=period, link_timeout=1.0)
    # WHEN it runs 3 s
    v.run(duration=3.0)
    # THEN TXSPANEL goes out at start-up and again every link_timeout / 2 = 0.5 s, so a
    # re-poll is out before the failsafe trips at 1 s
    assert link.times_of(b"\x60") == pytest.approx([0.0, 0.5, 1.0, 1.5, 2.0, 2.5], abs=1e-3)
    assert v.watchdog.tripped_at == pytest.approx(1.0, abs=1e-3)


def test_a_serial_vehicle_asks_for_the_panel_before_its_first_cycle():
    # GIVEN a vehicle on a serial link, with a backend that notes what went out before it
    # was first read
    class Noting(NullBackend):
        before_first_read = None

        def read(self, t):
            if self.before_first_read is None:
                self.before_first_read = [d for _, d in link.sent]
            return super().read(t)

    backend = Noting()
    v, link = serial_vehicle(backend)
    # WHEN it runs its first cycle
    v.run(max_cycles=1)
    # THEN TXSPANEL had gone out already (WPVASTRO.C: AstroInit(); pvRequest(TXSPANEL);
    # then the loop), once
    assert backend.before_first_read == [b"\x60"]
    assert link.times_of(b"\x60") == [0.0]


def test_a_failing_serial_link_gets_its_whole_tolerance_of_failed_polls():
    # GIVEN a serial vehicle whose link fails on every read (a hung-up port)
    from astro.vehicle.flight import LINK_ERRORS_FATAL

    v, link = serial_vehicle()

    def dead():
        raise OSError(5, "Input/output error")

    link.read_available = dead
    # WHEN it runs THEN it gives up with the link error, after exactly LINK_ERRORS_FATAL failed
    # polls: the re-request wake-ups do not add polls of their own while the link is failing
    with pytest.raises(OSError):
        v.run(duration=60.0)
    assert v.link_errors == LINK_ERRORS_FATAL
    # on this fake clock the 50 waiting polls take 19.6 loop s; the extra no-wait polls of
    # the wake-ups had made it 9.6
    assert v.clock.now() > 15.0


def test_a_failsafe_cleared_during_a_dump_says_thrust_comes_back_after_it():
    # GIVEN a run being dumped and the link then silent past its timeout
    h = Harness(link_timeout=1.0)
    _take_data(h, 3)
    h.send(b"\xB1\x80")
    h.wire()
    last = h.v.watchdog.last_heard
    h.advance(1.0 - (h.clock.now() - last) + 1e-6)
    h.v._watchdog_wake(h.clock.now())
    assert h.v.watchdog.tripped and h.v.data.dumping
    # WHEN a panel clears the failsafe mid-dump THEN the log does not claim thrust is back
    h.send(b"\xB1\xE1")
    cleared = [ln for ln in h.log.lines() if "FAILSAFE cleared" in ln]
    assert cleared and cleared[-1].endswith("thrusters resume after the dump")
    assert h.v.panel == 0  # defect 2: all off while dumping


def test_shutdn_during_data_taking_names_itself_as_the_panel_change():
    # GIVEN data being taken WHEN SHUTDN arrives (the station sent no panel)
    h = Harness()
    _take_data(h, 2)
    h.send(b"\x10")
    # THEN the SWITCH line that ends the run says SHUTDN made it, and the run is dumped
    switch = [ln for ln in h.log.lines() if " SWITCH " in ln][-1]
    assert "SHUTDN ends the run" in switch and h.v.data.dumping


def test_depth_switched_on_after_a_dump_holds_the_depth_of_that_moment():
    # GIVEN a run with depth control on, then its dump, during which the vehicle (unpowered)
    # sinks by 200 counts: WPVASTRO.C reads the A/D on every pass, dumping or not
    h = Harness()
    h.send(b"\xB1\x88")
    h.cycle()
    h.send(b"\xB1\x89")
    h.cycle(2)
    h.send(b"\xB1\x88")
    assert h.v.data.dumping
    deeper = [c + 200 for c in h.plant.sensors().gauges]
    h.plant.gauge_override = deeper
    h.cycle(2)
    while h.v.data.dumping:
        h.send(b"\x70\x78")
        h.wire()
    # WHEN depth control is switched on again after the dump
    h.send(b"\xB1\x88")
    # THEN it holds today's mean gauge count (SPEC §3: "captures the current mean gauge
    # count"), not the one from before the dump, and drives no heave
    assert h.v.ctl.hold_depth == sum(deeper) // 4
    h.cycle()
    assert h.v.out.depth == (0, 0, 0)


def test_a_take_data_pulse_between_two_cycles_gives_a_run_of_one_sample():
    # GIVEN a powered vehicle that has run a cycle
    h = Harness()
    h.send(b"\xB1\x80")
    h.cycle()
    last = (*h.v.out.pgauge, *h.v.out.gyros)
    h.wire()
    # WHEN take data goes on and off again before its next cycle
    h.send(b"\xB1\x81")
    h.send(b"\xB1\x80")
    # THEN the run holds the sample of the pass that saw the up edge (WPVASTRO.C stores
    # one on that pass): RXCOUNT 1, and the dump sends it
    assert h.wire() == b"\xCA\x00\x01\xB1\x01"
    h.send(b"\x70\x78")
    (n1, g), (n2, y), (n3, s) = decode_all(h.wire())
    assert (n1, n2, n3, int(s)) == ("RXPGAUGE", "RXGYROS", "RXSTATS", 0)
    assert (*g, *y) == tuple(min(max(int(v), 0), 4095) for v in last)
    assert any("DUMP start: 1 samples" in ln for ln in h.log.lines())


def test_a_run_the_vehicle_stops_in_is_said_to_be_discarded():
    # GIVEN a vehicle taking data
    h = Harness()
    h.send(b"\xB1\x81")
    # WHEN it is stopped after 3 cycles, the run never dumped
    h.v.run(duration=1.2)
    # THEN the log says the samples are gone, before its STOP line
    lines = h.log.lines()
    said = [i for i, ln in enumerate(lines) if "DATA run of 3 samples discarded (never dumped)"
            in ln]
    assert said and said[0] < [i for i, ln in enumerate(lines) if " STOP " in ln][0]
    assert h.v.discarded == "run of 3 samples discarded (never dumped)"


def test_a_second_stop_after_the_run_was_dumped_says_no_loss():
    # GIVEN a vehicle stopped while taking data (the stop said the run was not dumped)
    h = Harness()
    h.send(b"\xB1\x81")
    h.v.run(duration=1.2)
    assert h.v.discarded
    # WHEN it runs again, the run ends and is dumped whole, and it stops again
    h.send(b"\xB1\x80")
    for _ in range(40):
        h.cycle()
        for req in (b"\x70", b"\x78"):  # TXPGAUGE, TXGYROS
            h.send(req)
        h.wire()
        if not h.v.data.dumping:
            break
    assert not h.v.data.dumping
    h.v.run(duration=0.4)
    # THEN the second stop says nothing was lost
    assert h.v.discarded is None


def test_a_vehicle_stopped_without_a_run_says_nothing_of_one():
    # GIVEN a vehicle whose run was dumped
    h = Harness()
    h.send(b"\xB1\x81")
    h.cycle(2)
    h.send(b"\xB1\x80")
    h.send(b"\x70\x78\x70\x78")
    # WHEN it stops THEN no DATA discarded line
    h.v.run(duration=0.5)
    assert not any("discarded" in ln for ln in h.log.lines()) and h.v.discarded is None


def test_a_dump_the_vehicle_stops_in_is_said_to_be_cut_short():
    # GIVEN a vehicle dumping a run of 3 samples, 1 sent
    h = Harness()
    _take_data(h, 3)
    h.send(b"\xB1\x80")
    h.send(b"\x70\x78")
    # WHEN it stops THEN the log says the rest is lost
    h.v.run(duration=0.5)
    assert any("DATA run of 3 samples discarded (dump stopped after 1 sent)" in ln
               for ln in h.log.lines())
