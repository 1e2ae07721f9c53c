"""Station protocol over a real PIVECS link pair against a scripted vehicle Endpoint."""

import sys

from astro.pivecs import Gauges, Gyros, ManualClock, Side, Status, memory_link_pair
from astro.pivecs.dispatcher import Endpoint
from astro.station import datafile
from astro.station.protocol import POLLS
from astro.station.engine import StationEngine


class Bench:
    """A station engine and a bare vehicle Endpoint that records what it receives."""

    def __init__(self, tmp_path=None, **opts):
        self.clock = ManualClock()
        veh_link, stn_link = memory_link_pair(clock=self.clock)
        self.engine = StationEngine(stn_link, clock=self.clock, data_dir=str(tmp_path or "."), **opts)
        self.p = self.engine.protocol
        self.s = self.engine.state
        self.veh = Endpoint(Side.VEHICLE, veh_link)
        self.got = []  # (name, value) received by the vehicle
        for spec in self.veh.recv_table:
            if spec.name != "COMTEST":
                self.veh.on(spec.name, lambda m: self.got.append((m.name, m.value)))

    def run(self, seconds=0.2):
        end = self.clock() + seconds
        while self.clock() < end:
            self.engine.step(0.005)
            self.veh.poll(0.005)

    def names(self):
        return [n for n, _ in self.got]

    def take_data(self, seconds=0.1):
        """A data run the vehicle sees: take data on, the vehicle asks for the panel (as the
        real one does continuously), and `seconds` later take data off, which it asks for too
        (it ends the run and dumps it on reading that panel)."""
        self.p.set_switch("data", True)
        self.veh.request("TXSPANEL")
        self.run(seconds)
        self.p.set_switch("data", False)
        self.veh.request("TXSPANEL")


def test_station_answers_the_vehicle_requests():
    b = Bench()
    for name in ("P", "D", "I", "depth", "power"):
        b.s.set_switch(name if name in ("depth", "power") else name.lower(), True)
    b.s.euler_des = [-30, 45]
    b.s.thc = [1, 2, 3]
    raw = []
    b.veh.on("RXSPANEL", lambda m: raw.append(m.frame))
    for req in ("TXSPANEL", "TXEULER", "TXTHC", "TXPGAIN", "TXRGAIN", "TXIGAIN", "TXDPGAIN", "TXRHC"):
        b.veh.request(req)
    b.run(0.3)
    got = dict(b.got)
    assert raw == [bytes.fromhex("B1EC")]  # SPEC §4 test vector: power+P+D+I+depth
    assert tuple(got["RXEULER"]) == (-30, 45)
    assert tuple(got["RXTHC"]) == (1, 2, 3)
    assert tuple(got["RXRHC"]) == (128, 128, 128)
    assert tuple(got["RXPGAIN"]) == (8, 8, 8)
    assert tuple(got["RXRGAIN"]) == (8, 8, 10)
    assert tuple(got["RXIGAIN"]) == (6, 7)
    assert tuple(got["RXDPGAIN"]) == (40, 40, 40)


def test_station_polls_status_gauges_gyros_and_decodes_gauges_as_packed():
    b = Bench()
    b.veh.on_request("TXPGAUGE", lambda: Gauges(2048, 2049, 2100, 4095))
    b.veh.on_request("TXGYROS", lambda: Gyros(2048, 0, 4095))
    b.veh.on_request("TXSTATS", lambda: Status.NONE)
    b.run(3.0)  # past the stalled-dump re-ask (2 s), which asks for the status
    assert b.s.gauges == (2048, 2049, 2100, 4095)  # defect 3: high nibbles kept
    assert b.s.gyros == (2048, 0, 4095)
    assert b.s.status_known and b.s.history
    assert b.engine.endpoint.stats.tx_by_name["TXSTATS"] >= 1


def test_a_noise_byte_before_a_silence_is_no_leak_alarm():
    # GIVEN the station has read a lone noise byte 0xB1 (an RXSTATS header without its data)
    b = Bench()
    b.veh.link.write(b"\xb1")
    # WHEN the line stays silent for 0.3 s (3 inter-byte timeouts, less than the 0.5 s the
    # station once allowed) and then real gyro counts arrive
    b.run(0.3)
    b.veh.link.write(bytes.fromhex("C6 80 00 80 00 80 00"))
    b.run(0.3)
    # THEN the noise byte was dropped: the gyro header is no status byte (0xC6: two leaks)
    assert b.s.gyros == (2048, 2048, 2048)
    assert not any("Water in" in line for line in b.s.log)
    assert b.engine.endpoint.stats.dropped == 1


def test_a_link_thread_held_up_by_the_ui_keeps_a_message_whose_bytes_arrived_in_time():
    # GIVEN a station at time scale 10 (its inter-byte timeout is 1 station second) that has
    # read the first bytes of a gauge answer
    b = Bench(time_scale=10.0)
    b.veh.send("RXPGAUGE", Gauges(2048, 2049, 2100, 4095))
    b.clock.advance(0.0025)
    b.engine.step(0)
    assert b.engine.endpoint.parser.pending
    # WHEN its next wait ends on the next byte but the thread runs only 0.15 s of wall time
    # later (1.5 station seconds: the console's UI thread held the GIL)
    link = b.engine.endpoint.link
    real_wait = link.wait

    def late_wait(timeout):
        link.wait = real_wait
        real_wait(timeout)
        b.clock.advance(1.5)

    link.wait = late_wait
    b.engine.step(0.5)
    # THEN the answer is whole: within the UI's allowance a late wake-up is no stall
    assert b.s.gauges == (2048, 2049, 2100, 4095)
    assert b.engine.endpoint.stats.dropped == 0


def test_leak_status_names_the_box():
    b = Bench()
    b.veh.on_request("TXSTATS", lambda: Status.CONTROL_LEAK | Status.BATTERY_LEAK)
    b.run(0.5)
    assert b.s.leaks() == ["control", "battery"]
    assert any("Water in Control Box!" in line for line in b.s.log)


def test_take_data_edges_send_euler_and_panel():
    b = Bench()
    b.p.command("e", "45 0")
    b.got.clear()
    b.p.set_switch("data", True)
    b.run(0.1)
    assert [tuple(v) for n, v in b.got if n == "RXEULER"] == [(45, 0)]
    assert "RXSPANEL" not in b.names()  # unasked panels would start vehicle request chains
    b.veh.request("TXSPANEL")
    b.run(0.1)
    assert int(dict(b.got)["RXSPANEL"]) & 0x01
    b.got.clear()
    b.p.set_switch("data", False)
    b.run(0.1)
    assert [tuple(v) for n, v in b.got if n == "RXEULER"] == [(0, 0)]
    assert b.s.euler_des == [0, 0]


def test_dump_is_collected_and_written(tmp_path):
    # GIVEN a vehicle holding three stored samples that dumps them as WPVASTRO.C and ASTROMSG.C do
    b = Bench(tmp_path)
    stored = [((100 + k, 200, 300, 400), (2048, 2048 + k, 2000)) for k in range(3)]
    idx = {"g": 0, "y": 0}
    status = {"v": Status.NONE}

    def next_gauge():
        k = idx["g"]
        idx["g"] += 1
        return Gauges(*stored[k][0]) if k < 3 else None

    def next_gyro():
        k = idx["y"]
        idx["y"] += 1
        if k == 2:
            status["v"] = Status.NONE
        return Gyros(*stored[k][1]) if k < 3 else None

    b.veh.on_request("TXSTATS", lambda: status["v"])
    b.p.command("a", str(tmp_path / "run.dat"))
    b.p.command("e", "45 0")
    b.take_data(0.2)
    b.run(0.2)
    b.veh.on_request("TXPGAUGE", next_gauge)
    b.veh.on_request("TXGYROS", next_gyro)
    status["v"] = Status.DUMPING
    b.veh.send("RXCOUNT", 3)
    b.veh.send("RXSTATS", Status.DUMPING)
    b.run(0.5)
    b.veh.send("RXSTATS", status["v"])
    b.run(0.3)
    # THEN the 1990 file holds the desired angles of the run and the three samples in order
    run = datafile.read_1990(tmp_path / "run.dat")
    assert run.euler == (45, 0)
    assert run.rows == [g + y for g, y in stored]
    assert (tmp_path / "run.csv").exists()
    assert b.s.dumps_done == 1 and b.s.last_file.endswith("run.dat")


def test_dump_from_a_1990_vehicle_that_ends_one_answer_past_the_count(tmp_path):
    # GIVEN a vehicle dumping as WPVASTRO.C does: it answers TXPGAUGE / TXGYROS with data[p++]
    # and clears its dumping bit only once p and g have reached count + 1, announcing its
    # status each loop; it has no TXCOUNT handler
    b = Bench(tmp_path)
    count = 3
    data = [((100 + k, 200, 300, 400), (2048, 2048 + k, 2000)) for k in range(count + 1)]
    v = {"p": 0, "g": 0, "dump": False}

    def answer(stream, part):
        def f():  # TX_PGauge / TX_Gyros: stored data and p++ only while dumping
            k = v[stream]
            v[stream] += v["dump"]
            live = ((2048,) * 4, (2048,) * 3)[part]
            return (Gauges if part == 0 else Gyros)(*(data[min(k, count)][part] if v["dump"] else live))
        return f

    b.veh.on_request("TXPGAUGE", answer("p", 0))
    b.veh.on_request("TXGYROS", answer("g", 1))
    b.p.command("a", str(tmp_path / "run.dat"))
    b.take_data(0.1)
    b.run(0.1)
    v["dump"] = True
    b.veh.send("RXCOUNT", count)
    b.veh.send("RXSTATS", Status.DUMPING)
    # WHEN the vehicle loops (the `if (DumpFlg)` block after the main loop body)
    for _ in range(200):
        if v["dump"]:
            if v["p"] >= count + 1 and v["g"] >= count + 1:
                v["dump"] = False
            b.veh.send("RXSTATS", Status.DUMPING if v["dump"] else Status.NONE)
        b.run(0.02)
    # THEN the station asked past the count, the vehicle's dump ended, and the file holds
    # exactly the announced samples
    assert not v["dump"] and v["p"] >= count + 1 and v["g"] >= count + 1
    run = datafile.read_1990(tmp_path / "run.dat")
    assert run.rows == [g + y for g, y in data[:count]]
    assert b.s.dumps_done == 1


def test_link_loss_is_flagged_and_cleared():
    b = Bench(link_lost_after=0.5)
    b.run(0.8)  # the vehicle endpoint answers nothing
    assert b.s.link_lost
    b.veh.on_request("TXSTATS", lambda: Status.NONE)
    b.run(0.5)
    assert not b.s.link_lost


def test_unexpected_count_is_ignored_and_empty_dump_finishes(tmp_path):
    # GIVEN no data run has ended: a stray RXCOUNT (e.g. a mis-framed byte) starts nothing
    b = Bench(tmp_path)
    b.veh.on_request("TXSTATS", lambda: Status.NONE)
    b.veh.send("RXCOUNT", 0)
    b.run(0.3)
    assert b.s.dump is None and any("ignored RXCOUNT" in line for line in b.s.log)
    # WHEN a run with no samples ends THEN an empty, valid file is written
    b.take_data()
    b.veh.send("RXCOUNT", 0)
    b.veh.send("RXSTATS", Status.DUMPING)
    b.veh.send("RXSTATS", Status.NONE)
    b.run(0.3)
    assert b.s.dumps_done == 1
    assert datafile.read_1990(b.s.last_file).rows == []


def test_repeated_request_for_an_unchanged_value_is_answered_once():
    # GIVEN a burst of duplicate TXSPANEL requests (multiplied vehicle request chains)
    b = Bench(min_answer_interval=0.05)
    for _ in range(5):
        b.veh.request("TXSPANEL")
    b.run(0.02)
    # THEN one answer goes out, not five
    assert b.names().count("RXSPANEL") == 1
    # WHEN the panel changes THEN the next request is answered at once with the new byte
    b.p.set_switch("power", True)
    b.veh.request("TXSPANEL")
    b.run(0.02)
    assert [int(v) for n, v in b.got if n == "RXSPANEL"] == [0x00, 0x80]
    # AND an unchanged value is answered again once the interval has passed
    b.run(0.1)
    b.veh.request("TXSPANEL")
    b.run(0.02)
    assert b.names().count("RXSPANEL") == 3


def _dumping_bench(tmp_path, announced=3, have=1, name="run.dat"):
    """A bench whose vehicle announced `announced` samples and has sent `have` of them, for
    the run named `name` in tmp_path."""
    b = Bench(tmp_path)
    b.p.command("a", str(tmp_path / name))
    b.take_data()
    b.veh.on_request("TXSTATS", lambda: Status.DUMPING)
    sent = {"g": 0, "y": 0}

    def gauge():
        sent["g"] += 1
        return Gauges(100, 200, 300, 400) if sent["g"] <= have else None

    def gyro():
        sent["y"] += 1
        return Gyros(2048, 2048, 2000) if sent["y"] <= have else None

    b.veh.on_request("TXPGAUGE", gauge)
    b.veh.on_request("TXGYROS", gyro)
    b.veh.send("RXCOUNT", announced)
    b.veh.send("RXSTATS", Status.DUMPING)
    b.run(0.5)
    return b


def test_stopping_during_a_run_says_what_is_not_saved(tmp_path):
    # GIVEN a data run in progress (take data on, the vehicle given the panel, nothing
    # dumped yet)
    b = Bench(tmp_path)
    _start_a_run_the_vehicle_sees(b, 0.2)
    # WHEN the station stops THEN it reports the run as not saved and writes nothing
    assert "data run in progress" in b.p.unsaved()
    line, lost = b.p.abandon()
    assert lost and line.startswith("DATA NOT SAVED: data run in progress")
    assert list(tmp_path.iterdir()) == []
    # and after the switch goes off, before the dump starts, a run the vehicle saw (it asked
    # for the panel meanwhile) is still pending
    b.veh.request("TXSPANEL")
    b.run(0.2)
    b.p.set_switch("data", False)
    assert "dump has not started" in b.p.abandon()[0]


def test_stopping_mid_dump_saves_a_partial_dump_as_partial_and_a_complete_one_whole(tmp_path):
    # GIVEN a dump with 1 of 3 samples received
    b = _dumping_bench(tmp_path, announced=3, have=1)
    assert len(b.s.dump.gauges) == 1
    # WHEN the station stops THEN the sample received is kept under a name saying it is
    # partial, never as run.dat, and the line names the counts
    line, lost = b.p.abandon()
    assert lost and line.startswith("DATA INCOMPLETE: dump in progress (1 of 3 samples received)")
    assert "PARTIAL run, 1 of 3 samples (the station stopped during its dump)" in line
    assert not (tmp_path / "run.dat").exists()
    assert len(datafile.read_1990(tmp_path / "run_partial.dat").rows) == 1
    # GIVEN a dump with every announced sample in (only the end-of-dump status missing)
    (tmp_path / "x").mkdir()
    b = _dumping_bench(tmp_path / "x", announced=2, have=2)
    assert b.p.unsaved() is None
    # WHEN the station stops THEN the run is written, complete
    line, lost = b.p.abandon()
    assert not lost and line.startswith("wrote 2 samples")
    assert len(datafile.read_1990(tmp_path / "x" / "run.dat").rows) == 2


def test_take_data_on_during_a_dump_is_refused(tmp_path):
    # GIVEN a dump in progress (1 of 3 received)
    b = _dumping_bench(tmp_path, announced=3, have=1)
    dump = b.s.dump
    # WHEN the operator switches take data on again
    panel = b.p.set_switch("data", True)
    # THEN the switch stays off, the dump is kept, and the operator is told why
    assert not panel & 0x01 and b.s.dump is dump and not dump.finished
    assert "refused: take data while the dump is in progress" in b.s.log[-1]


def test_station_starts_from_the_config_gains_and_sends_them_once_the_link_is_up(tmp_path):
    # GIVEN a configuration with [gains] p = [12, 12, 12], i = [0, 0]
    import argparse

    from astro.pivecs import memory_link_pair as pair
    from astro.station import cli
    from astro.vehicle.loop import ScaledClock

    cfg_file = tmp_path / "gains.toml"
    cfg_file.write_text("[gains]\np = [12, 12, 12]\ni = [0, 0]\n")
    args = argparse.Namespace(config=str(cfg_file), time_scale=None, data_dir=str(tmp_path))
    cfg = cli._configure(args)
    # WHEN astro-run builds its engine THEN the station's gains are the config's
    _, link = pair()
    engine = cli._engine(cfg, link, ScaledClock(1.0))
    g = engine.state.gains
    assert (g.prop, g.rate, g.integral, g.depth) == ([12, 12, 12], [8, 8, 10], [0, 0], [40, 40, 40])
    # AND WHEN the vehicle is first heard THEN the gains go out once, as the operator would send them
    from astro.station.engine import gains_from_config

    b = Bench(tmp_path, gains=gains_from_config(cfg))
    b.veh.send("RXSTATS", Status.NONE)
    b.run(0.3)
    b.veh.send("RXSTATS", Status.NONE)
    b.run(0.3)
    got = {n: tuple(v) for n, v in b.got if n.endswith("GAIN")}
    assert got["RXPGAIN"] == (12, 12, 12) and got["RXIGAIN"] == (0, 0)
    assert [n for n, _ in b.got].count("RXPGAIN") == 1


def test_even_table_5_2_1_gains_go_out_at_link_up_and_again_after_a_loss(tmp_path):
    # GIVEN a station with the default gains, and a vehicle whose own [gains] may differ
    # (astro-vehicle --config starts from the file's gains, not Table 5.2.1)
    b = Bench(tmp_path, link_lost_after=2.0)
    # WHEN the vehicle is first heard
    b.veh.send("RXSTATS", Status.NONE)
    b.run(0.3)
    # THEN the station's gains go out once, so the vehicle flies what the panel shows
    gains = {n: tuple(v) for n, v in b.got if n.endswith("GAIN")}
    assert gains == {"RXPGAIN": (8, 8, 8), "RXRGAIN": (8, 8, 10), "RXIGAIN": (6, 7),
                     "RXDPGAIN": (40, 40, 40)}
    b.veh.send("RXSTATS", Status.NONE)
    b.run(0.3)
    assert b.names().count("RXPGAIN") == 1
    # AND WHEN the link is lost and then heard again (a vehicle restarted from its own config)
    b.run(2.5)
    assert b.s.link_lost
    b.veh.send("RXSTATS", Status.NONE)
    b.run(0.3)
    # THEN the gains go out again
    assert not b.s.link_lost
    assert [n for n in b.names() if n.endswith("GAIN")].count("RXPGAIN") == 2
    assert b.names().count("RXDPGAIN") == 2


def test_wait_dump_fails_as_soon_as_the_file_cannot_be_written(tmp_path, monkeypatch):
    # GIVEN a dump with every sample in, and a disk that refuses the file
    import io

    from astro.station.headless import HeadlessRunner
    from astro.station.script import parse

    b = _dumping_bench(tmp_path, announced=2, have=2)

    def refuse(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(datafile, "write_run", refuse)
    out = io.StringIO()
    runner = HeadlessRunner(b.engine, out=out, telemetry_interval=1000, sleep=b.run)
    b.veh.on_request("TXSTATS", lambda: Status.NONE)  # the vehicle ends its dump
    # WHEN the script waits for the dump (timeout 300 s)
    t0 = b.clock()
    code = runner.run(parse("wait dump 300\n"))
    # THEN the wait fails at once with the reason, not after its timeout
    assert code == 1 and b.clock() - t0 < 10
    assert "wait dump failed: the data file could not be written" in out.getvalue()
    assert "DATA NOT SAVED: cannot write" in out.getvalue()


def _csv_refused(monkeypatch):
    real = datafile.write_new

    def picky(path, text):
        if str(path).endswith(".csv"):
            raise OSError(28, "No space left on device")
        real(path, text)

    monkeypatch.setattr(datafile, "write_new", picky)


def test_a_save_whose_csv_fails_says_the_1990_file_was_saved(tmp_path, monkeypatch):
    # GIVEN a dump with every sample in, and a disk that takes the .dat but refuses the CSV
    b = _dumping_bench(tmp_path, announced=2, have=2)
    _csv_refused(monkeypatch)
    # WHEN the vehicle ends its dump
    b.veh.on_request("TXSTATS", lambda: Status.NONE)
    b.run(3.0)  # past the stalled-dump re-ask (2 s), which asks for the status
    # THEN the message says the 1990 file was written and the CSV was not, not "DATA NOT SAVED"
    note = [line for line in b.s.log if "samples to" in line][-1]
    assert "(1990 format only)" in note and "CSV NOT SAVED" in note and "No space left" in note
    assert not any("DATA NOT SAVED" in line for line in b.s.log)
    assert len(datafile.read_1990(tmp_path / "run.dat").rows) == 2
    assert b.s.dumps_done == 1 and not (tmp_path / "run.csv").exists()


def test_stopping_with_a_whole_dump_whose_csv_fails_counts_as_data_lost(tmp_path, monkeypatch):
    # GIVEN a dump with every sample in, and a disk that takes the .dat but refuses the CSV
    b = _dumping_bench(tmp_path, announced=2, have=2)
    _csv_refused(monkeypatch)
    # WHEN the station stops
    line, lost = b.p.abandon()
    # THEN the line says what was and was not saved, and it counts as data lost
    assert "wrote 2 samples to" in line and "CSV NOT SAVED" in line
    assert lost is True
    assert len(datafile.read_1990(tmp_path / "run.dat").rows) == 2


def test_the_runner_says_each_unsaved_run_once_and_fails(tmp_path, monkeypatch):
    # GIVEN a dump with every sample in, a disk that refuses the CSV, and a runner that
    # reports unsaved data (astro-run puts it on stderr)
    import io

    from astro.station.headless import HeadlessRunner
    from astro.station.script import parse

    b = _dumping_bench(tmp_path, announced=2, have=2)
    _csv_refused(monkeypatch)
    said = []
    out = io.StringIO()
    runner = HeadlessRunner(b.engine, out=out, telemetry_interval=1000, sleep=b.run,
                            on_data_lost=said.append)
    b.veh.on_request("TXSTATS", lambda: Status.NONE)  # the vehicle ends its dump
    # WHEN the script waits for the dump, then a while longer
    code = runner.run(parse("wait dump 300\nwait 5\n"))
    # THEN the event is on the output, said once to on_data_lost, and the run fails
    assert "(1990 format only); CSV NOT SAVED" in out.getvalue()
    assert len(said) == 1 and said[0].startswith("wrote 2 samples to") and "CSV NOT SAVED" in said[0]
    assert runner.unsaved == said
    assert code == 1


def test_leaving_headless_with_a_whole_dump_whose_csv_fails_says_it_once_and_fails(
        tmp_path, monkeypatch, capsys):
    # GIVEN a headless station leaving (quit) with a dump all in, the disk refusing the CSV
    import io

    from astro.station import cli
    from astro.station.headless import HeadlessRunner

    b = _dumping_bench(tmp_path, announced=2, have=2)
    _csv_refused(monkeypatch)
    said = []
    runner = HeadlessRunner(b.engine, out=io.StringIO(), on_data_lost=said.append)
    # WHEN its last words save the dump
    lost = cli._last_words(b.engine, runner, [])
    # THEN the one stderr line is the quit's (astro-run: …), not repeated, and data was lost
    err = [ln for ln in capsys.readouterr().err.splitlines() if "NOT SAVED" in ln]
    assert len(err) == 1 and err[0].startswith("astro-run: wrote 2 samples to")
    assert "CSV NOT SAVED" in err[0] and said == []
    assert lost is True


def test_a_dump_saved_without_its_csv_during_the_exit_drain_still_fails_the_run(
        tmp_path, monkeypatch, capsys):
    # GIVEN a headless station whose script has ended while a dump is still under way, the
    # disk refusing the CSV
    import io

    from astro.pivecs import Status
    from astro.station import cli
    from astro.station.headless import HeadlessRunner
    from astro.station.script import parse

    b = _dumping_bench(tmp_path, announced=2, have=2)
    _csv_refused(monkeypatch)
    runner = HeadlessRunner(b.engine, out=io.StringIO(), telemetry_interval=1000, sleep=b.run,
                            on_data_lost=lambda line: print("astro-run:", line, file=sys.stderr))
    b.engine.run_in_thread = lambda: None

    def leave():  # the exit drain: meanwhile the vehicle ends its dump, the station writes it
        b.veh.on_request("TXSTATS", lambda: Status.NONE)
        b.run(3.0)

    # WHEN the station leaves
    code = cli._headless_body(b.engine, runner, parse("wait 0.1\n"), [], leave)
    # THEN the CSV NOT SAVED said on stderr makes the exit status 1, as the doc promises
    assert "CSV NOT SAVED" in capsys.readouterr().err
    assert code == 1


def test_a_take_data_toggle_the_vehicle_never_saw_leaves_nothing_pending(tmp_path):
    # GIVEN take data switched on and off before the vehicle asked for the panel
    b = Bench(tmp_path)
    b.p.set_switch("data", True)
    b.p.set_switch("data", False)
    b.run(0.2)
    # THEN no run existed on the vehicle: nothing is reported unsaved, quitting is plain
    assert b.p.unsaved() is None
    # WHEN a run the vehicle did see (it asked for the panel while switch 8 was on) ends
    _start_a_run_the_vehicle_sees(b, 0.2)
    b.p.set_switch("data", False)
    # THEN its dump is awaited, and a quit now would say so
    assert "dump has not started" in b.p.unsaved()


def test_a_dump_the_vehicle_ends_early_is_kept_under_a_partial_name(tmp_path):
    # GIVEN a vehicle that announced 6 samples and has sent 3, with e.dat the run's name
    b = _dumping_bench(tmp_path, announced=6, have=3, name="e")
    # WHEN it reports it is no longer dumping
    b.veh.send("RXSTATS", Status.NONE)
    b.run(0.3)
    # THEN the 3 samples are kept, never under the run's own name, and the event says partial
    assert not (tmp_path / "e.dat").exists() and not (tmp_path / "e.csv").exists()
    assert len(datafile.read_1990(tmp_path / "e_partial.dat").rows) == 3
    assert (tmp_path / "e_partial.csv").exists()
    assert b.s.log[-1] == (f"wrote a PARTIAL run, 3 of 6 samples (the dump ended before every "
                           f"announced sample arrived (lost on the line, or the vehicle ended it "
                           f"early)), to {tmp_path / 'e_partial.dat'} and {tmp_path / 'e_partial.csv'}")


def test_a_partial_name_is_never_overwritten(tmp_path):
    # GIVEN e_partial.dat exists (an earlier cut-short run)
    (tmp_path / "e_partial.dat").write_text("precious")
    # WHEN the next cut-short run of e is written THEN it takes the next free name
    name = datafile.partial_name(str(tmp_path / "e"))
    dat, csv_name = datafile.write_run(name, (0, 0), [(1,) * 7], 0.4, lambda g: (0.0, 0.0, 0.0))
    assert dat == str(tmp_path / "e_partial_1.dat") and csv_name == str(tmp_path / "e_partial_1.csv")
    assert (tmp_path / "e_partial.dat").read_text() == "precious"


def test_headless_runner_writes_to_stdout_as_it_is_when_created(tmp_path, monkeypatch):
    # GIVEN sys.stdout replaced after astro.station.headless was imported (pytest's capture,
    # a caller's redirect)
    import io
    import sys

    from astro.station.headless import HeadlessRunner

    b = _dumping_bench(tmp_path)
    out = io.StringIO()
    monkeypatch.setattr(sys, "stdout", out)
    # WHEN a runner made without `out` prints THEN it goes to the current sys.stdout
    HeadlessRunner(b.engine, telemetry_interval=1000, sleep=b.run)._print("hello")
    assert out.getvalue() == "hello\n"


def test_a_changed_panel_is_unanswered_until_the_vehicle_has_been_sent_it():
    # GIVEN a panel the vehicle has asked for and been answered
    b = Bench()
    b.veh.request("TXSPANEL")
    b.run(0.1)
    assert b.p.unanswered() == []
    # WHEN a switch changes THEN the panel counts as undelivered (leaving must wait for it)
    b.p.set_switch("power", True)
    assert b.p.unanswered() == ["RXSPANEL"]
    # AND once the vehicle asks again and is answered it no longer does
    b.veh.request("TXSPANEL")
    b.run(0.1)
    assert b.p.unanswered() == []


def test_drain_waits_until_the_queued_bytes_have_left_the_link():
    import threading
    import time

    # GIVEN a station on a paced 9600-baud link (real clock) that has just sent gains, and a
    # vehicle end that reads what arrives
    veh_link, stn_link = memory_link_pair(clock=time.monotonic)
    engine = StationEngine(stn_link, clock=time.monotonic)
    got, done = [], threading.Event()
    veh = Endpoint(Side.VEHICLE, veh_link)
    veh.on("RXPGAIN", lambda m: got.append(tuple(m.value)))
    engine.call(engine.protocol.command, "p", "9 9 9")
    assert stn_link.in_flight > 0
    reader = threading.Thread(target=lambda: [veh.poll(0.001) for _ in iter(done.is_set, True)])
    reader.start()
    # WHEN it drains THEN it returns once every byte has reached the vehicle, well in time
    try:
        t0 = time.monotonic()
        assert engine.drain() is True
        assert stn_link.in_flight == 0 and time.monotonic() - t0 < 1.0
    finally:
        done.set()
        reader.join()
    assert got == [(9, 9, 9)]


def test_drain_gives_up_in_wall_time_when_the_clock_stands_still():
    # GIVEN a hand-driven clock that nobody advances, and a changed panel the vehicle was
    # answered before but does not ask for again
    import time

    b = Bench()
    b.veh.request("TXSPANEL")
    b.run(0.05)
    b.p.set_switch("power", True)
    assert b.p.unanswered() == ["RXSPANEL"]
    # WHEN the station drains before leaving THEN it stops waiting after `limit` wall seconds
    t0 = time.monotonic()
    assert b.engine.drain(limit=0.2) is False
    assert time.monotonic() - t0 < 1.0


def test_sent_within_tells_whether_the_station_wrote_lately():
    b = Bench()
    assert not b.engine.sent_within(1.0)  # nothing written yet
    b.p.set_switch("power", True)
    b.p.command("p", "9 9 9")  # RXPGAIN goes out now
    assert b.engine.sent_within(0.4)
    b.clock.advance(5.0)
    assert not b.engine.sent_within(0.4)


def _start_a_run_the_vehicle_sees(b, seconds):
    """Switch 8 on, the vehicle asks for the panel (so it records), then `seconds` s flown."""
    b.p.set_switch("data", True)
    b.veh.request("TXSPANEL")
    b.run(seconds)


def _bench_for_a_run_at_45(tmp_path):
    """A bench whose vehicle dumps as WPVASTRO.C does, and a station set to take a run at
    (45, 0) into run.dat: (bench, vehicle)."""
    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "run.dat"))
    b.p.command("e", "45 0")
    return b, v


class _DumpingVehicle:
    """The bench's vehicle dumping as WPVASTRO.C and ASTROMSG.C do: `dump(n)` sends RXCOUNT n and RXSTATS
    with the dumping bit; while dumping TXPGAUGE / TXGYROS give the next stored sample and
    TXSTATS the dumping bit until both streams are sent, otherwise live values and 00.
    TXCOUNT is answered with the last count, dumping or not (TX_Count). It asks for the panel
    continuously (WPVASTRO.C), so it sees take data go on."""

    LIVE = ((2048,) * 4, (2048,) * 3)

    def __init__(self, bench):
        self.b = bench
        self.count, self.sent, self.dumping = 0, {"g": 0, "y": 0}, False
        bench.veh.on_request("TXPGAUGE", lambda: Gauges(*self._next("g", 0)))
        bench.veh.on_request("TXGYROS", lambda: Gyros(*self._next("y", 1)))
        bench.veh.on_request("TXSTATS", self.status)
        bench.veh.on_request("TXCOUNT", lambda: self.count)
        bench.veh.watch("TXSPANEL", timeout=0.1)

    def _next(self, stream, part):
        if not self.dumping:
            return self.LIVE[part]
        k = self.sent[stream]
        self.sent[stream] += 1
        return ((100 + k, 200, 300, 400), (2048, 2048 + k, 2000))[part] if k < self.count else self.LIVE[part]

    def status(self):
        if self.dumping and min(self.sent.values()) >= self.count:
            self.dumping = False
        return Status.DUMPING if self.dumping else Status.NONE

    def dump(self, n):
        self.count, self.sent, self.dumping = n, {"g": 0, "y": 0}, True
        self.b.veh.send("RXCOUNT", n)
        self.b.veh.send("RXSTATS", Status.DUMPING)


def test_wait_dump_waits_for_the_run_the_station_ended_not_a_leftover(tmp_path):
    # GIVEN a vehicle whose previous station crashed mid-run: it dumps that run (2 samples)
    # to this station, which has ended no run
    import io

    from astro.station.headless import HeadlessRunner
    from astro.station.script import parse

    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "run.dat"))
    v.dump(2)
    b.run(3.0)
    # THEN it is written, but marked as not this station's run
    assert b.s.dumps_done == 1 and b.s.runs_dumped == 0
    assert len(datafile.read_1990(tmp_path / "run_leftover.dat").rows) == 2
    assert not (tmp_path / "run.dat").exists()
    assert "did not start" in " ".join(b.s.log)
    # WHEN the script takes its own run and the vehicle starts its dump (3 samples) 3 s after
    # the switch went off
    ended = {}

    def sleep(dt):  # the runner's waits drive the bench, and the vehicle with it
        b.run(dt)
        if "data" not in ended and b.s.log[-1] == "data taking stopped; waiting for the dump":
            ended["data"] = b.clock()
        if "data" in ended and v.count == 2 and b.clock() - ended["data"] >= 3.0:
            v.dump(3)

    out = io.StringIO()
    runner = HeadlessRunner(b.engine, out=out, telemetry_interval=1000, sleep=sleep)
    code = runner.run(parse("switch data on\nwait 1\nswitch data off\nwait dump 30\n"))
    # THEN `wait dump` returns only once that run is written (the leftover does not count)
    assert code == 0, out.getvalue()
    assert b.s.runs_dumped == 1 and b.clock() - ended["data"] >= 3.0
    assert len(datafile.read_1990(tmp_path / "run.dat").rows) == 3
    assert b.p.unsaved() is None


def test_a_dumping_bit_nobody_announced_starts_no_dump(tmp_path):
    # GIVEN an idle station and an idle vehicle (no run ended, nothing announced)
    b = Bench(tmp_path)
    _DumpingVehicle(b)
    b.run(0.5)
    # WHEN line noise delivers an RXSTATS with the dumping bit (B1 01)
    b.veh.send("RXSTATS", Status.DUMPING)
    b.run(3.0)
    # THEN the station asks the vehicle, which is not dumping: no dump, no file, and live
    # answers stay live telemetry
    assert b.s.dump is None and b.s.dumps_done == 0
    assert list(tmp_path.iterdir()) == []
    assert b.s.gauges == (2048,) * 4
    assert "no dump was announced" in " ".join(b.s.log)


def test_a_leftover_dump_joined_after_its_announcement_is_still_collected(tmp_path):
    # GIVEN a vehicle already dumping a leftover run (3 samples) whose RXCOUNT this station
    # never heard: it only sees the dumping bit the vehicle repeats
    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    v.count, v.dumping = 3, True
    b.p.command("a", str(tmp_path / "run.dat"))
    # WHEN the dumping status arrives
    b.veh.send("RXSTATS", Status.DUMPING)
    b.run(3.0)
    # THEN the station asks for the count and, the vehicle still dumping, collects the run
    # under a name that says it is a leftover
    assert len(datafile.read_1990(tmp_path / "run_leftover.dat").rows) == 3
    assert b.s.dumps_done == 1 and b.s.runs_dumped == 0


def test_a_leftover_joined_part_way_says_its_first_samples_went_by_unseen(tmp_path):
    # GIVEN a vehicle 3 samples into a 5-sample leftover dump that this station never heard
    # announced
    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    v.count, v.dumping, v.sent = 5, True, {"g": 3, "y": 3}
    b.p.command("a", str(tmp_path / "run.dat"))
    # WHEN the dumping status arrives, the station collects what is left, and the vehicle
    # sends status 00 after its last sample (WPVASTRO.C's main loop)
    b.veh.send("RXSTATS", Status.DUMPING)
    for _ in range(600):
        b.run(0.005)
        if v.dumping and min(v.sent.values()) >= v.count:
            v.dumping = False
            b.veh.send("RXSTATS", Status.NONE)
    # THEN what is left (less what the live polls took while the station asked for the
    # count) is kept as a partial leftover, and the note gives the real reason
    rows = [r[0] for r in datafile.read_1990(tmp_path / "run_leftover_partial.dat").rows]
    assert rows and set(rows) <= {103, 104}
    note = next(line for line in b.s.log if "PARTIAL" in line)
    assert "found the dump already under way" in note and "ended its dump early" not in note


def test_a_take_data_pulse_the_vehicle_never_saw_is_no_run_and_wait_dump_awaits_the_real_one(tmp_path):
    # GIVEN a vehicle that asks for the panel and dumps when told, and a script whose first
    # take-data pulse ends before the vehicle can ask for the panel (two steps, no wait)
    import io

    from astro.station.headless import HeadlessRunner
    from astro.station.script import parse

    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "run.dat"))

    def sleep(dt):  # the runner's waits drive the bench; the vehicle dumps the run it saw
        b.run(dt)
        panels = [int(value) for name, value in b.got if name == "RXSPANEL"]
        if v.count == 0 and any(p & 0x01 for p in panels) and not panels[-1] & 0x01:
            v.dump(1)  # it was sent take data on, then off: its run ends

    out = io.StringIO()
    runner = HeadlessRunner(b.engine, out=out, telemetry_interval=1000, sleep=sleep)
    # WHEN the second, real run ends and the script waits for its dump
    code = runner.run(parse("switch data on\nswitch data off\nwait 1\n"
                            "switch data on\nwait 1\nswitch data off\nwait dump 30\n"))
    # THEN the pulse is said to be no run, only the real run is awaited, and `wait dump`
    # returns once its file is written
    log = out.getvalue()
    assert code == 0, log
    assert log.count("take data was on too briefly for the vehicle to see it: no run") == 1
    assert log.count("data taking stopped; waiting for the dump") == 1
    assert b.s.runs_ended == 1 and b.s.runs_dumped == 1
    assert len(datafile.read_1990(tmp_path / "run.dat").rows) == 1
    assert "timed out" not in log


def test_take_data_while_the_vehicle_starts_its_dump_is_refused(tmp_path):
    # GIVEN a run at (45, 0) the vehicle saw has ended and the vehicle was sent take data
    # off, so it begins its dump (the station has not heard that yet)
    b, v = _bench_for_a_run_at_45(tmp_path)
    b.take_data(0.5)
    b.run(0.2)
    assert b.s.runs_ended == 1 and not [v for n, v in b.got if n == "RXSPANEL"][-1] & 0x01
    # WHEN take data goes on and off (the vehicle asks for the panel in between), then the
    # dump arrives
    _start_a_run_the_vehicle_sees(b, 0.1)
    b.p.set_switch("data", False)
    v.dump(2)
    b.run(3.0)
    # THEN the up edge was refused (the vehicle ignores the panel while dumping): no second
    # run is counted or sent to the vehicle, the dump is all `wait dump` awaits, and its file
    # keeps its run's desired angles
    assert "refused: take data while the vehicle is dumping (its dump has not started here yet); wait for the file" in b.s.log
    assert not [v for n, v in b.got if n == "RXSPANEL"][-1] & 0x01
    assert b.s.runs_ended == 1 and b.s.runs_dumped == 1 and b.p.unsaved() is None
    run = datafile.read_1990(tmp_path / "run.dat")
    assert len(run.rows) == 2 and tuple(run.euler) == (45, 0)


def test_after_a_dump_the_vehicle_lost_a_later_run_is_still_a_run(tmp_path):
    # GIVEN a run the vehicle saw ended, and the vehicle lost it (never dumps it)
    b = Bench(tmp_path)
    _DumpingVehicle(b)
    b.take_data(0.5)
    b.run(b.p.dump_resend_after + 0.5)
    # WHEN the next run is taken
    b.take_data(0.5)
    # THEN it is a run, not refused (a dump awaited this long has been lost, not begun), and
    # the first run is said to be lost: a later dump is not taken as its
    assert b.s.runs_ended == 2
    assert not any("no run" in line for line in b.s.log)
    assert "the vehicle never dumped run 1 (it may have restarted): its data is lost" in b.s.log


def _script_with_a_vehicle_dumping_its_runs(b, v, script, dumps):
    """Run `script` headless on bench `b`; each time the vehicle sees take data go off, it
    dumps that run with the next entry of `dumps` samples (None: it loses the run)."""
    import io

    from astro.station.headless import HeadlessRunner
    from astro.station.script import parse

    ended = []

    def sleep(dt):
        b.run(dt)
        panels = [int(value) & 0x01 for name, value in b.got if name == "RXSPANEL"]
        offs = sum(1 for a, c in zip(panels, panels[1:]) if a and not c)
        if offs > len(ended):
            ended.append(dumps[len(ended)])
            if ended[-1] is not None:
                v.dump(ended[-1])

    out = io.StringIO()
    runner = HeadlessRunner(b.engine, out=out, telemetry_interval=1000, sleep=sleep)
    return runner.run(parse(script)), out.getvalue()


RUN_AND_WAIT = "switch data on\nwait 1\nswitch data off\nwait dump {}\n"


def test_wait_dump_after_a_failed_save_waits_only_for_its_own_run(tmp_path, monkeypatch):
    # GIVEN a disk that refuses the first run's file, and a vehicle that dumps every run
    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "run.dat"))
    real, calls = datafile.write_run, []

    def refuse_once(*a, **k):
        calls.append(a)
        if len(calls) == 1:
            raise PermissionError(13, "Permission denied")
        return real(*a, **k)

    monkeypatch.setattr(datafile, "write_run", refuse_once)
    # WHEN a script takes two runs, waiting for each dump (timeout 60 s)
    t0 = b.clock()
    code, log = _script_with_a_vehicle_dumping_its_runs(
        b, v, RUN_AND_WAIT.format(60) * 2, dumps=[2, 3])
    # THEN the first wait fails at once, and the second returns once its file is written,
    # not after its timeout
    assert code == 1 and log.count("wait dump failed") == 1 and "timed out" not in log
    assert len(datafile.read_1990(tmp_path / "run.dat").rows) == 3
    assert b.clock() - t0 < 30


def test_wait_dump_after_a_run_the_vehicle_lost_waits_only_for_its_own_run(tmp_path):
    # GIVEN a vehicle that loses its first run (never dumps it) and dumps the second
    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "run.dat"))
    # WHEN a script takes two runs, waiting 5 s for the first dump and 60 s for the second
    t0 = b.clock()
    code, log = _script_with_a_vehicle_dumping_its_runs(
        b, v, RUN_AND_WAIT.format(5) + RUN_AND_WAIT.format(60), dumps=[None, 3])
    # THEN only the first wait times out; the second returns once its file is written
    assert code == 1 and log.count("wait dump timed out") == 1
    assert b.s.runs_ended == 2 and len(datafile.read_1990(tmp_path / "run.dat").rows) == 3
    assert b.clock() - t0 < 30


def test_wait_heard_after_a_link_loss_waits_until_the_vehicle_is_heard_again(tmp_path):
    # GIVEN a vehicle that was heard, then fell silent long enough for LINK LOST
    import io

    from astro.station.headless import HeadlessRunner
    from astro.station.script import parse

    b = Bench(tmp_path, link_lost_after=0.5)
    b.veh.on_request("TXSTATS", lambda: Status.NONE)
    b.run(0.3)
    assert b.s.status_known and not b.s.link_lost
    b.veh.on("TXSTATS", None)
    b.run(1.0)
    assert b.s.link_lost
    t_lost = b.clock()

    def sleep(dt):  # the vehicle answers again 3 s after the loss
        b.run(dt)
        if b.clock() - t_lost >= 3.0:
            b.veh.on_request("TXSTATS", lambda: Status.NONE)

    out = io.StringIO()
    runner = HeadlessRunner(b.engine, out=out, telemetry_interval=1000, sleep=sleep)
    # WHEN the script waits for the vehicle (timeout 30 s)
    code = runner.run(parse("wait heard 30\n"))
    # THEN the wait ends only once it is heard again, not at once
    assert code == 0, out.getvalue()
    assert b.clock() - t_lost >= 3.0 and not b.s.link_lost
    assert "link restored" in out.getvalue()


def test_take_data_on_again_before_the_vehicle_was_given_take_data_off_is_refused(tmp_path):
    # GIVEN a run at (30, 0) the vehicle saw, just switched off, and the vehicle has not
    # asked for the panel since (so it still has take data on)
    b = Bench(tmp_path)
    b.p.command("e", "30 0")
    b.take_data(0.5)
    b.p.command("e", "-20 0")
    # WHEN take data goes on again
    panel = b.p.set_switch("data", True)
    # THEN the up edge is refused, saying why: the vehicle would see one run where the
    # station counts two, and the dump would be labelled with the second run's angles
    assert not panel & 0x01 and b.s.runs_ended == 1
    assert b.p.refused == b.s.log[-1] == ("refused: take data: the vehicle has not yet been "
                                          "given take data off for the last run; wait a moment")
    assert b.p._run_euler == (30, 0)


def test_a_vehicle_restarted_behind_a_lost_link_mid_run_gets_the_runs_angles_and_its_dump_is_partial(tmp_path):
    # GIVEN a run at (20, 0) the vehicle saw (it was first heard then, and sent the angles
    # in force with the gains)
    b = Bench(tmp_path, link_lost_after=0.5)
    b.p.command("a", str(tmp_path / "k.dat"))
    b.p.command("e", "20 0")
    _start_a_run_the_vehicle_sees(b, 0.2)
    assert [tuple(v) for n, v in b.got if n == "RXEULER"] == [(20, 0), (20, 0)]
    # WHEN the link is lost mid-run and a restarted vehicle is heard
    b.run(1.0)
    assert b.s.link_lost
    b.got.clear()
    v = _DumpingVehicle(b)
    b.run(0.3)
    # THEN the gains and the run's desired angles go out again
    assert not b.s.link_lost
    assert {n: tuple(x) for n, x in b.got if n in ("RXPGAIN", "RXEULER")} == {
        "RXPGAIN": (8, 8, 8), "RXEULER": (20, 0)}
    assert b.s.log[-2].endswith("depth 40 40 40; Euler angles 20 0")
    # AND WHEN the run ends and the vehicle dumps what it recorded since its restart
    b.p.set_switch("data", False)
    b.run(0.3)
    v.dump(2)
    b.run(3.0)
    # THEN the file is not written as a whole run: partial, with the reason
    assert not (tmp_path / "k.dat").exists()
    run = datafile.read_1990(tmp_path / "k_partial.dat")
    assert len(run.rows) == 2 and tuple(run.euler) == (20, 0)
    assert "2 of 2 samples (the link was lost during the run, so the vehicle may have restarted" in b.s.log[-1]


def test_wait_dump_with_no_run_ended_returns_at_once_saying_so(tmp_path):
    # GIVEN a script whose only take-data pulse the vehicle never saw (two steps, no wait)
    import io

    from astro.station.headless import HeadlessRunner
    from astro.station.script import parse

    b = Bench(tmp_path)
    _DumpingVehicle(b)
    out = io.StringIO()
    runner = HeadlessRunner(b.engine, out=out, telemetry_interval=1000, sleep=b.run)
    # WHEN it waits for the dump (timeout 20 s)
    t0 = b.clock()
    code = runner.run(parse("wait 1\nswitch data on\nswitch data off\nwait dump 20\n"))
    # THEN the wait returns at once, saying there is no run to wait for, as it does when an
    # earlier run's dump was written
    log = out.getvalue()
    assert code == 0, log
    assert b.clock() - t0 < 2.0 and "timed out" not in log
    assert "line 4: wait dump: no data run has ended (none the vehicle saw), so there is no dump" in log


def test_take_data_with_no_vehicle_heard_says_so_not_that_it_was_too_brief(tmp_path):
    # GIVEN no vehicle on the link, and take data on for 3 s (LINK LOST meanwhile)
    b = Bench(tmp_path, link_lost_after=0.5)
    b.p.set_switch("data", True)
    b.run(3.0)
    assert b.s.link_lost
    # WHEN take data goes off
    b.p.set_switch("data", False)
    # THEN no run is counted, and the reason is the link, not a brief pulse
    assert b.s.runs_ended == 0
    assert b.s.log[-1] == ("take data was on 3.0 s, but the vehicle was not heard (link lost), "
                           "so it never saw it: no run")


def test_a_refused_switch_in_a_script_is_an_err_and_a_failed_step(tmp_path):
    # GIVEN a dump in progress (1 of 3 received)
    import io

    from astro.station.headless import HeadlessRunner
    from astro.station.script import parse

    b = _dumping_bench(tmp_path, announced=3, have=1)
    out = io.StringIO()
    runner = HeadlessRunner(b.engine, out=out, telemetry_interval=1000, sleep=b.run)
    runner.print_events()
    # WHEN the script switches take data on
    code = runner.run(parse("switch data on\nwait 0.1\n"))
    # THEN the step is refused as an err line naming the script line (said once, not also as
    # an evt), the script goes on, and it exits 1
    log = out.getvalue()
    assert code == 1, log
    assert "line 1: refused: take data while the dump is in progress (1/1 of 3); wait for the file" in log
    assert [line.split()[0] for line in log.splitlines() if "refused:" in line] == ["err"]
    assert "line 2: wait time 0.1" in log


def test_a_dump_cut_off_by_a_lost_link_says_so(tmp_path):
    # GIVEN a dump in progress (1 of 3 received)
    b = _dumping_bench(tmp_path, announced=3, have=1)
    # WHEN the vehicle falls silent (it crashed) until LINK LOST, then a restarted vehicle,
    # which has no dump, reports it is not dumping
    b.veh.on("TXSTATS", None)
    b.run(3.0)
    assert b.s.link_lost
    b.veh.on_request("TXSTATS", lambda: Status.NONE)
    b.veh.send("RXSTATS", Status.NONE)
    b.run(0.3)
    # THEN the sample received is kept as partial, and the reason is the link
    assert len(datafile.read_1990(tmp_path / "run_partial.dat").rows) == 1
    note = next(line for line in b.s.log if "PARTIAL" in line)
    assert "1 of 3 samples (the link was lost during the dump)" in note


def test_a_restarted_vehicles_live_answers_after_a_link_lost_mid_dump_are_not_the_dump(tmp_path):
    # GIVEN a dump in progress (1 of 3 received), and the vehicle falls silent (it crashed)
    # until LINK LOST
    b = _dumping_bench(tmp_path, announced=3, have=1)
    for n in POLLS:
        b.veh.on(n, None)
    b.run(3.0)
    assert b.s.link_lost
    # WHEN a restarted vehicle, not dumping, answers its polls with live readings (as a real
    # one does) and is heard again
    asked = []

    def answer(name, value):
        asked.append(name)
        return value

    b.veh.on_request("TXSTATS", lambda: answer("TXSTATS", Status.NONE))
    b.veh.on_request("TXPGAUGE", lambda: answer("TXPGAUGE", Gauges(2048, 2048, 2048, 2048)))
    b.veh.on_request("TXGYROS", lambda: answer("TXGYROS", Gyros(2048, 2048, 2048)))
    b.veh.request("TXSPANEL")
    b.run(0.3)
    # THEN the station asks whether it still dumps before any sample, and its "not dumping"
    # ends the file at once: partial, with only the sample received before the loss
    assert asked[:1] == ["TXSTATS"] and b.s.dump.finished
    assert not (tmp_path / "run.dat").exists()
    assert datafile.read_1990(tmp_path / "run_partial.dat").rows == [(100, 200, 300, 400, 2048, 2048, 2000)]
    assert "1 of 3 samples (the link was lost during the dump)" in b.s.log[-1]


def test_a_vehicle_still_dumping_after_a_link_loss_goes_on_with_its_dump(tmp_path):
    # GIVEN a dump in progress (1 of 3 received), and the link lost for a while
    b = _dumping_bench(tmp_path, announced=3, have=1)
    b.veh.on("TXSTATS", None)
    b.run(3.0)
    assert b.s.link_lost
    # WHEN the same vehicle, still dumping, is heard again and gives its last two samples
    rest = [(Gauges(101, 201, 301, 401), Gyros(2049, 2049, 2001)),
            (Gauges(102, 202, 302, 402), Gyros(2050, 2050, 2002))]
    sent = {"g": 0, "y": 0}

    def next_of(stream, part):
        k = sent[stream]
        sent[stream] += 1
        return rest[k][part] if k < len(rest) else None

    b.veh.on_request("TXPGAUGE", lambda: next_of("g", 0))
    b.veh.on_request("TXGYROS", lambda: next_of("y", 1))
    b.veh.on_request("TXSTATS", lambda: Status.DUMPING if min(sent.values()) < len(rest) else Status.NONE)
    b.veh.request("TXSPANEL")
    b.run(6.0)
    # THEN its dumping status resumes the dump: every sample is in the file, which is still
    # marked partial (answers may have been lost with the link)
    rows = datafile.read_1990(tmp_path / "run_partial.dat").rows
    assert [r[0] for r in rows] == [100, 101, 102]
    assert "3 of 3 samples (the link was lost during the dump)" in b.s.log[-1]


def test_a_run_started_while_the_vehicle_may_still_dump_the_last_one_keeps_each_runs_angles(tmp_path):
    # GIVEN a run at (45, 0) has ended and the vehicle was given take data off (so begins
    # its dump), and at that moment the link drops for 3 s (longer than the dump wait)
    b = Bench(tmp_path, link_lost_after=0.5)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "run.dat"))
    b.p.command("e", "45 0")
    b.take_data(0.5)
    b.run(0.15)
    assert b.p._off_sent is not None
    end = b.clock() + 3.0
    while b.clock() < end:  # the station alone: the vehicle hears and says nothing
        b.engine.step(0.005)
    assert b.s.link_lost
    # WHEN the operator sets (-20, 0) and switches take data on, and the vehicle comes back
    # still dumping the first run
    b.p.command("e", "-20 0")
    b.p.set_switch("data", True)
    v.dump(2)
    b.run(3.0)
    # THEN the up edge was refused (the vehicle may be dumping, unheard), and the dump is
    # written as the first run's, with its angles
    assert b.p.refused and "vehicle is dumping" in b.p.refused
    assert b.s.runs_ended == 1 and b.s.runs_dumped == 1 and b.p.unsaved() is None
    run = datafile.read_1990(tmp_path / "run.dat")
    assert tuple(run.euler) == (45, 0) and len(run.rows) == 2


def test_a_run_started_with_the_link_lost_is_written_as_partial(tmp_path):
    # GIVEN the link is lost (a vehicle heard once, then silent)
    b = Bench(tmp_path, link_lost_after=0.5)
    b.p.command("a", str(tmp_path / "k.dat"))
    b.veh.request("TXSPANEL")
    b.run(1.0)
    assert b.s.link_lost
    # WHEN take data goes on while it is lost, then a (restarted) vehicle is heard and sees
    # the run, which ends and is dumped
    b.p.set_switch("data", True)
    v = _DumpingVehicle(b)
    b.run(0.3)
    b.p.set_switch("data", False)
    b.run(0.3)
    v.dump(2)
    b.run(3.0)
    # THEN the file is partial: the link was lost during the run
    assert not (tmp_path / "k.dat").exists()
    assert len(datafile.read_1990(tmp_path / "k_partial.dat").rows) == 2
    assert "(the link was lost during the run" in b.s.log[-1]


def test_a_snapshot_keeps_every_field_of_the_dump(tmp_path):
    # GIVEN a dump of the station's first run in progress, cut by a link loss
    b = _dumping_bench(tmp_path, announced=3, have=1)
    b.veh.on("TXSTATS", None)
    b.run(3.0)
    # WHEN a snapshot is taken
    snap = b.s.snapshot()
    # THEN its dump equals the live one (run number and link loss included), in copied lists
    assert snap.dump == b.s.dump and (snap.dump.run, snap.dump.link_lost) == (1, "dump")
    assert snap.dump.gauges is not b.s.dump.gauges and snap.dump.gyros is not b.s.dump.gyros


def test_each_csv_row_carries_the_set_point_in_force_at_its_sample(tmp_path):
    # GIVEN a run at (45, 0) whose take-data edge reaches the vehicle (its panel answer) at
    # `edge`, and `e 10 -10` + `t` 2.1 s later (5.25 sample periods of 0.4 s)
    import csv

    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "lab.dat"))
    b.p.command("e", "45 0")
    b.run(0.3)
    b.p.set_switch("data", True)
    while not any(n == "RXSPANEL" and int(x) & 0x01 for n, x in b.got):
        b.run(0.005)
    edge = b.clock()
    b.run(2.1 - (b.clock() - edge))
    b.p.command("e", "10 -10")
    b.p.command("t")
    sent = b.clock() - edge
    b.run(4.0 - (b.clock() - edge))
    # WHEN the run ends and the vehicle dumps its 10 samples
    b.p.set_switch("data", False)
    b.run(0.3)
    v.dump(10)
    b.run(3.0)
    # THEN the rows before the send carry (45, 0), those after it (10, -10): the vehicle
    # records one sample a period from its edge, at an unknown phase within the period, so
    # the change lands on sample floor(5.25) or the next (±1 sample, docs/station.md)
    with open(tmp_path / "lab.csv") as fh:
        desired = [(int(r[2]), int(r[3])) for r in list(csv.reader(fh))[1:]]
    assert len(desired) == 10
    first = desired.index((10, -10))
    assert int(sent / 0.4) <= first <= int(sent / 0.4) + 1
    assert desired == [(45, 0)] * first + [(10, -10)] * (10 - first)
    # and the 1990 file's header holds the angles the run started with, as WPVSECS.C's did
    assert datafile.read_1990(tmp_path / "lab.dat").euler == (45, 0)


def test_a_run_the_vehicle_never_heard_is_no_run_even_with_switch_8_left_on(tmp_path):
    # GIVEN no vehicle on the link and take data on for 3 s (LINK LOST meanwhile)
    b = Bench(tmp_path, link_lost_after=0.5)
    b.p.set_switch("data", True)
    b.run(3.0)
    assert b.s.link_lost
    # WHEN the station stops with switch 8 still on
    # THEN nothing is pending: the same "no run" verdict as with switch 8 off, no sample count
    assert b.p.unsaved() is None
    line, lost = b.p.abandon()
    assert not lost
    assert line == ("take data was on 3.0 s, but the vehicle was not heard (link lost), so it "
                    "never saw it: no run")
    assert list(tmp_path.iterdir()) == []


def test_nothing_is_said_about_the_link_after_the_shutdowns_file_is_written(tmp_path):
    # GIVEN a dump with 1 of 3 samples in, the vehicle still dumping
    b = _dumping_bench(tmp_path, announced=3, have=1)
    # WHEN the station stops (its partial file written) while the link still runs, the
    # vehicle still saying it dumps, then falling silent
    line, lost = b.p.abandon()
    assert lost and "PARTIAL run, 1 of 3 samples" in line
    said = b.s.log_total
    for _ in range(3):
        b.veh.send("RXSTATS", Status.DUMPING)
        b.run(0.5)
    b.veh.on_request("TXSTATS", lambda: None)
    b.run(5.0)
    # THEN no line follows the file's: no "no dump was announced", no LINK LOST
    assert b.s.log_total == said, list(b.s.log)[-3:]


def test_the_camera_aperture_in_force_goes_out_again_when_the_link_is_heard_after_a_loss(tmp_path):
    # GIVEN a vehicle that was heard and given aperture 02 (`i` twice)
    b = Bench(tmp_path, link_lost_after=0.5)
    b.veh.send("RXSTATS", Status.NONE)
    b.run(0.3)
    b.p.command("i")
    b.p.command("i")
    b.run(0.2)
    assert [v for n, v in b.got if n == "RXCAMERA"] == [0, 1, 2]  # (0: sent at link-up)
    # WHEN the link is lost, `i` is pressed while it is (03, sent into the void), and a
    # restarted vehicle (iris 0 again) is heard
    b.run(1.0)
    assert b.s.link_lost
    b.p.command("i")
    assert b.s.log[-1] == "camera aperture 03"
    b.run(0.1)  # (the bench's vehicle reads it; the dead one did not)
    assert b.s.link_lost
    b.got.clear()
    b.veh.send("RXSTATS", Status.NONE)
    b.run(0.3)
    # THEN the aperture in force goes out with the gains and the Euler angles, and the
    # message line says so
    assert not b.s.link_lost
    assert [v for n, v in b.got if n == "RXCAMERA"] == [3]
    assert {"RXPGAIN", "RXEULER", "RXCAMERA"} <= set(b.names())
    assert b.s.log[-2] == ("sent camera aperture 03 and gains P 8 8 8, D 8 8 10, I 6 7, "
                           "depth 40 40 40; Euler angles 0 0"), list(b.s.log)


def test_a_count_answered_before_the_dump_began_is_not_the_dumps_count(tmp_path):
    # GIVEN a run the vehicle saw has ended; the vehicle, still recording, answered a count
    # request with its live count (21) just before it began the dump of 22 samples
    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "c.dat"))
    b.p.set_switch("data", True)
    b.run(0.3)
    b.p.set_switch("data", False)
    b.run(0.3)
    b.veh.send("RXCOUNT", 21)  # the live count, not an announcement
    b.run(0.05)
    # WHEN the vehicle announces its dump as WPVASTRO.C's main loop does (RXCOUNT 22, then the dumping bit)
    v.dump(22)
    b.run(0.05)
    # THEN the message, the panel's count and the file all use the announced 22
    assert "dump started: 22 samples" in b.s.log, list(b.s.log)
    assert not any(line.startswith("dump started: 21") for line in b.s.log)
    assert b.s.dump.announced == 22
    b.run(5.0)
    assert b.s.log[-1].startswith("wrote 22 samples to "), list(b.s.log)
    run = datafile.read_1990(tmp_path / "c.dat")
    assert run.rows[0] == (100, 200, 300, 400, 2048, 2048, 2000)  # the first stored sample, not a live one
    assert len(run.rows) == 22


def _split_run_script(b, v, script, cut_after=1.0, cut=3, rest=2, pulse=None):
    """Run `script` headless on bench `b`: `cut_after` s after the vehicle was first sent
    take data on, it ends the run itself and dumps `cut` samples (a corrupted panel byte or
    a stray SHUTDN: switch 8 is still on here); when it is sent take data off it dumps the
    `rest` it recorded since (None: none). `pulse`: seconds after that off at which line
    noise gives it a take-data pulse of one sample, which it dumps too."""
    import io

    from astro.station.headless import HeadlessRunner
    from astro.station.script import parse

    seen = {}

    def sleep(dt):
        b.run(dt)
        panels = [int(value) & 0x01 for name, value in b.got if name == "RXSPANEL"]
        if "on" not in seen and any(panels):
            seen["on"] = b.clock()
        if "on" in seen and "cut" not in seen and b.clock() - seen["on"] >= cut_after:
            seen["cut"] = b.clock()
            v.dump(cut)
        if "cut" in seen and "off" not in seen and panels and not panels[-1] and not v.dumping:
            seen["off"] = b.clock()
            if rest is not None:
                v.dump(rest)
        if pulse is not None and "off" in seen and "pulse" not in seen \
                and b.clock() - seen["off"] >= pulse and not v.dumping:
            seen["pulse"] = b.clock()
            v.dump(1)

    out = io.StringIO()
    runner = HeadlessRunner(b.engine, out=out, telemetry_interval=1000, sleep=sleep)
    return runner.run(parse(script)), out.getvalue()


def test_a_run_the_vehicle_splits_while_switch_8_is_on_is_saved_as_two_partial_parts(tmp_path):
    # GIVEN a run at (45, 0) the vehicle saw, which it ends itself 1 s in (line noise cleared
    # take data in one panel byte, or a stray SHUTDN) and dumps (3 samples) while switch 8 is
    # still on here; it records again once its dump is over (the panel still says take data)
    b, v = _bench_for_a_run_at_45(tmp_path)
    # WHEN the script switches take data off 3 s in and waits for the dump (2 samples)
    code, log = _split_run_script(
        b, v, "switch data on\nwait 3\nswitch data off\nwait dump 30\n")
    # THEN neither part passes for the whole run: the first is a partial part of this run,
    # with its desired angles, saying the vehicle ended it early
    assert not (tmp_path / "run.dat").exists() and not list(tmp_path.glob("*leftover*"))
    first = datafile.read_1990(tmp_path / "run_partial.dat")
    assert len(first.rows) == 3 and tuple(first.euler) == (45, 0)
    assert "dump started: 3 samples of this run, which the vehicle ended early (switch 8 is " \
           "still on: line noise?)" in log
    assert ("wrote a PARTIAL run, 3 of 3 samples (the vehicle ended this run early (switch 8 "
            "was still on: line noise?))") in log
    assert "did not start" not in log
    # AND the remainder is partial too, saying its time column cannot be aligned
    rest = datafile.read_1990(tmp_path / "run_partial_1.dat")
    assert len(rest.rows) == 2 and tuple(rest.euler) == (45, 0)
    assert "wrote a PARTIAL run, 2 of 2 samples (the rest of a run the vehicle ended early" in log
    assert "cannot be aligned with the run's start" in log
    # AND `wait dump` returned for the remainder, and the run fails: not saved as a whole
    assert "timed out" not in log and b.s.runs_ended == 1 and b.s.last_run_dumped == 1
    assert code == 1


def test_a_split_runs_off_during_its_first_dump_awaits_no_remainder_and_a_noise_pulse_is_no_run_of_it(tmp_path):
    # GIVEN a run the vehicle saw, which it ends itself (3 samples announced) while switch 8
    # is on here, and take data switched off as the station hears that dump start: the
    # vehicle, dumping, ignores the panel, so it records no remainder
    b, v = _bench_for_a_run_at_45(tmp_path)
    _start_a_run_the_vehicle_sees(b, 0.5)
    v.dump(3)
    for _ in range(100):  # the station alone: it hears the announcement, the vehicle waits
        b.engine.step(0.005)
        if b.s.dump is not None:
            break
    assert b.s.dump is not None and not b.s.dump.finished
    b.p.set_switch("data", False)
    b.run(3.0)
    # THEN the first part is this run's, partial; the off awaits no further dump, and says
    # why: the run has ended, and that part under way was its dump (`wait dump` waits for it)
    assert len(datafile.read_1990(tmp_path / "run_partial.dat").rows) == 3
    assert b.s.runs_ended == 1 and b.s.last_run_dumped == 1 and b.p.unsaved() is None
    assert any("was not given take data on again" in line for line in b.s.log)
    # WHEN line noise later gives the vehicle a take-data pulse, and it dumps one sample
    v.dump(1)
    b.run(3.0)
    # THEN that sample is not taken as the run: a leftover, whose message does not blame an
    # earlier station only
    assert not (tmp_path / "run.dat").exists()
    assert len(datafile.read_1990(tmp_path / "run_leftover.dat").rows) == 1
    note = next(line for line in b.s.log if line.startswith("dump started: 1 samples"))
    assert "did not start" in note and "line noise" in note


def test_a_dump_after_a_runs_own_dump_finished_is_a_leftover_not_that_run(tmp_path):
    # GIVEN a run taken, ended and dumped whole (2 samples)
    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "run.dat"))
    b.take_data(0.5)
    b.run(0.3)
    v.dump(2)
    b.run(3.0)
    assert len(datafile.read_1990(tmp_path / "run.dat").rows) == 2
    # WHEN line noise gives the vehicle a take-data pulse, and it dumps the one sample taken
    v.dump(1)
    b.run(3.0)
    # THEN that sample is a leftover, saying it may be line noise's; the run's file stands
    assert len(datafile.read_1990(tmp_path / "run_leftover.dat").rows) == 1
    assert len(datafile.read_1990(tmp_path / "run.dat").rows) == 2
    assert b.s.runs_dumped == 1 and b.s.dumps_done == 2
    assert ("dump started: 1 samples of a run this station did not start (an earlier "
            "station's, or one line noise started; desired angles unknown, written as 0 0)") in b.s.log


def test_wait_dump_waits_for_the_split_part_of_a_run_switched_off_during_its_dump(tmp_path):
    # GIVEN a run the vehicle ends itself 1 s in (line noise) and dumps (55 samples) while
    # switch 8 is on here; the script switches take data off during that dump, which the
    # vehicle ignores (it records no remainder)
    b, v = _bench_for_a_run_at_45(tmp_path)
    # WHEN it waits for the dump
    code, log = _split_run_script(
        b, v, "switch data on\nwait 1.1\nswitch data off\nwait dump 30\n", cut=55, rest=None)
    # THEN the off came during that dump, and `wait dump` waited for it: all 55 samples are
    # saved as this run's first (and only) part before the script ends
    assert log.index("dump started: 55 samples of this run") < log.index("switch data off")
    assert "no dump to wait for" not in log and "timed out" not in log
    assert b.s.dump is not None and b.s.dump.finished
    part = datafile.read_1990(tmp_path / "run_partial.dat")
    assert len(part.rows) == 55 and tuple(part.euler) == (45, 0)
    assert "wrote a PARTIAL run, 55 of 55 samples (the vehicle ended this run early" in log
    # AND the run counts as ended and dumped; not whole, so the script fails
    assert b.s.runs_ended == 1 and b.s.last_run_dumped == 1 and b.p.unsaved() is None
    assert code == 1


def test_wait_dump_with_switch_8_on_waits_for_the_split_part_under_way(tmp_path):
    # GIVEN a run the vehicle ends itself (40 samples dumped) while switch 8 stays on here
    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "run.dat"))
    # WHEN the script waits for the dump during that dump, no run having ended here
    code, log = _split_run_script(b, v, "switch data on\nwait 1.1\nwait dump 30\n", cut=40,
                                  rest=None)
    # THEN it waits until that part of its own run is written
    assert log.index("dump started: 40 samples of this run") < log.index("wait dump")
    assert "no dump to wait for" not in log and "timed out" not in log
    assert b.s.dump is not None and b.s.dump.finished
    assert len(datafile.read_1990(tmp_path / "run_partial.dat").rows) == 40


def test_a_station_started_while_the_vehicle_dumps_an_earlier_run_does_not_take_it_for_its_own(tmp_path):
    # GIVEN a vehicle part way through dumping an earlier station's run (30 samples, 2 sent)
    # when this station starts, at (45, 0), with take data on before any status is heard
    from astro.pivecs import Status

    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    v.count, v.dumping, v.sent = 30, True, {"g": 2, "y": 2}
    b.p.command("a", str(tmp_path / "run.dat"))
    b.p.command("e", "45 0")
    b.p.set_switch("data", True)
    b.veh.request("TXSPANEL")  # the vehicle, dumping, ignores this panel
    for _ in range(1200):
        b.run(0.005)
        if v.dumping and min(v.sent.values()) >= v.count:
            v.dumping = False
            b.veh.send("RXSTATS", Status.NONE)
    # THEN that dump is a leftover (angles unknown), not the first part of this run
    log = " ".join(b.s.log)
    assert "ended early" not in log and "did not start" in log
    left = datafile.read_1990(tmp_path / "run_leftover_partial.dat")
    assert len(left.rows) == 27 and tuple(left.euler) == (0, 0)  # 3 went by before it joined
    assert not list(tmp_path.glob("run_partial*"))
    # WHEN the vehicle, its dump over, records this run (5 samples) and dumps it at take data off
    b.veh.request("TXSPANEL")
    b.run(2.0)
    b.p.set_switch("data", False)
    b.veh.request("TXSPANEL")
    b.run(0.3)
    v.dump(5)
    b.run(3.0)
    # THEN this run is saved whole with its angles, and nothing is said to be unsaved
    run = datafile.read_1990(tmp_path / "run.dat")
    assert len(run.rows) == 5 and tuple(run.euler) == (45, 0)
    assert b.s.unsaved_lines == () and b.s.runs_dumped == 1
    assert "cannot be aligned" not in " ".join(b.s.log)


def test_a_run_the_vehicle_cut_before_it_was_sent_take_data_off_is_a_partial_part(tmp_path):
    # GIVEN a run the vehicle saw, which it ends itself and announces (3 samples) just
    # before switch 8 goes off here: the vehicle was never sent take data off
    b, v = _bench_for_a_run_at_45(tmp_path)
    _start_a_run_the_vehicle_sees(b, 2.0)
    v.dump(3)
    b.p.set_switch("data", False)
    # WHEN the station hears that dump
    b.run(4.0)
    # THEN it is this run's split-off part: partial, saying why, and not saved as whole
    assert not (tmp_path / "run.dat").exists()
    part = datafile.read_1990(tmp_path / "run_partial.dat")
    assert len(part.rows) == 3 and tuple(part.euler) == (45, 0)
    assert any(line.startswith("wrote a PARTIAL run, 3 of 3 samples (the vehicle ended this "
                               "run early (switch 8 was still on: line noise?))")
               for line in b.s.log)
    assert b.s.unsaved_lines and b.s.last_run_dumped == 1 and b.s.runs_dumped == 0


def test_the_middle_part_of_a_run_split_twice_says_its_times_cannot_be_aligned(tmp_path):
    # GIVEN a run the vehicle ends itself twice while switch 8 is on (3, then 2 samples),
    # and whose rest (2 samples) it dumps at take data off
    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "run.dat"))
    _start_a_run_the_vehicle_sees(b, 1.0)
    v.dump(3)
    b.run(3.0)
    v.dump(2)
    b.run(3.0)
    b.p.set_switch("data", False)
    b.veh.request("TXSPANEL")
    b.run(0.3)
    v.dump(2)
    b.run(3.0)
    # THEN three partial parts: only the first counts its times from the run's start
    wrote = [line for line in b.s.log if line.startswith("wrote a PARTIAL run")]
    assert len(wrote) == 3, b.s.log
    assert "cannot be aligned" not in wrote[0]
    assert "the vehicle ended this run early" in wrote[1] and "cannot be aligned" in wrote[1]
    assert "the rest of a run" in wrote[2] and "cannot be aligned" in wrote[2]
    started = [line for line in b.s.log if line.startswith("dump started")]
    assert "cannot be aligned" not in started[0] and "cannot be aligned" in started[1]


def test_a_count_announcing_a_leftover_is_not_called_ignored_before_it_is_used(tmp_path):
    # GIVEN no run ended here
    b = Bench(tmp_path)
    v = _DumpingVehicle(b)
    b.p.command("a", str(tmp_path / "run.dat"))
    # WHEN the vehicle announces a dump (RXCOUNT, then the dumping bit)
    v.dump(2)
    b.run(3.0)
    # THEN the count starts the leftover, and no line says it was ignored
    assert len(datafile.read_1990(tmp_path / "run_leftover.dat").rows) == 2
    assert not any("ignored RXCOUNT" in line for line in b.s.log), b.s.log
