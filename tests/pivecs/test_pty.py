"""Two endpoints over a real pseudo-terminal pair, both ends opened through pyserial.

Every message type of both tables crosses the tty layer both ways, requests are answered,
and the SPEC §4 data dump runs from TKDATA release to the station's file lines.
"""

import random
import threading
import time
from collections import Counter

import pytest

from astro.pivecs import (
    STATION_TABLE,
    VEHICLE_TABLE,
    Endpoint,
    Euler,
    PtyBridge,
    Side,
    Status,
    SwitchPanel,
    open_serial,
)


@pytest.fixture(params=[None, 9600], ids=["unpaced", "paced9600"])
def endpoints(request):
    with PtyBridge(baudrate=request.param) as bridge:
        vlink, slink = open_serial(bridge.port_a), open_serial(bridge.port_b)
        try:
            yield Endpoint(Side.VEHICLE, vlink), Endpoint(Side.STATION, slink)
        finally:
            vlink.close()
            slink.close()


def run(veh, stn, done, seconds=5.0):
    """Poll both ends until ``done()`` or ``seconds`` of wall time."""
    end = time.monotonic() + seconds
    while not done() and time.monotonic() < end:
        veh.poll(0.002)
        stn.poll(0.002)
    return done()


def some_value(rng, spec):
    """A valid value for ``spec``: decoding random data bytes reaches every value."""
    return spec.decode(rng.randbytes(spec.length))


def test_every_message_type_both_ways_with_requests_answered(endpoints):
    veh, stn = endpoints
    rng = random.Random(7)
    received = {Side.VEHICLE: Counter(), Side.STATION: Counter()}
    expected = {Side.VEHICLE: Counter(), Side.STATION: Counter()}
    for ep, table, peer_table in ((veh, VEHICLE_TABLE, STATION_TABLE), (stn, STATION_TABLE, VEHICLE_TABLE)):
        for spec in table:
            if spec.is_request:  # answer with a fixed random value the peer must receive
                answer = peer_table[spec.answers]
                value = some_value(rng, answer)
                ep.on_request(spec.name, lambda v=value: v)
                expected[ep.side.peer][answer.name, answer.encode(value)] += 1
            elif spec.name != "COMTEST":  # keep the built-in COMTEST → COMAOK answer
                ep.on(spec.name, lambda m, side=ep.side: received[side].update([(m.name, m.frame)]))
    # WHEN each side sends every message of the other side's table (requests as pvRequest)
    for ep, peer_table in ((veh, STATION_TABLE), (stn, VEHICLE_TABLE)):
        for spec in peer_table:
            value = some_value(rng, spec)
            if spec.length == 0:
                ep.request(spec.name)
            else:
                ep.send(spec.name, value)
            if spec.name == "COMTEST":
                expected[ep.side]["COMAOK", b"\x08"] += 1
            elif not spec.is_request:
                expected[ep.side.peer][spec.name, spec.encode(value)] += 1
    # THEN each side received exactly the expected frames: data, answers and COMAOK
    assert run(veh, stn, lambda: received == expected)
    assert received == expected
    assert {n for n, _ in received[Side.STATION]} == {s.name for s in STATION_TABLE if not s.is_request} - {"COMTEST"}
    assert {n for n, _ in received[Side.VEHICLE]} == {s.name for s in VEHICLE_TABLE if not s.is_request} - {"COMTEST"}
    for ep in (veh, stn):
        assert ep.stats.bad == 0 and ep.stats.dropped == 0 and ep.stats.requests >= 4
        assert ep.stats.rx_by_name["COMTEST"] == 1


def test_request_answer_cycle(endpoints):
    # the 1990 poll: RX_THC answers and immediately asks again while power is on
    veh, stn = endpoints
    thc = iter(range(10, 200, 10))
    stn.on_request("TXTHC", lambda: (next(thc), 0x80, 0x80))
    got = []

    def on_thc(msg):
        got.append(msg.value.x)
        if len(got) < 5:
            veh.request("TXTHC")

    veh.on("RXTHC", on_thc)
    veh.request("TXTHC")
    assert run(veh, stn, lambda: len(got) == 5)
    assert got == [10, 20, 30, 40, 50]


def test_data_dump_sequence(endpoints):
    veh, stn = endpoints
    rng = random.Random(3)
    samples = [tuple(rng.randrange(4096) for _ in range(7)) for _ in range(25)]

    # --- vehicle (WPVASTRO.C / ASTROMSG.C, with a count-exact end) -------------------
    v = {"panel": SwitchPanel.NONE, "dumping": False, "p": 0, "g": 0, "sent": []}

    def v_send(name, value):
        v["sent"].append((name, value))
        veh.send(name, value)

    def v_panel(msg):
        changes = v["panel"] ^ msg.value
        v["panel"] = msg.value
        if changes & SwitchPanel.TAKE_DATA and not msg.value & SwitchPanel.TAKE_DATA:
            v.update(dumping=True, p=0, g=0)  # main power off, then count and status
            v_send("RXCOUNT", len(samples))
            v_send("RXSTATS", Status.DUMPING)

    def v_next(key, cols):
        if not v["dumping"]:
            return None
        sample = samples[v[key]][cols]
        v[key] += 1
        return sample

    def v_pgauge(msg):
        veh.send("RXPGAUGE", v_next("p", slice(0, 4)))
        v_finish()

    def v_gyros(msg):
        veh.send("RXGYROS", v_next("g", slice(4, 7)))
        v_finish()

    def v_finish():
        if v["p"] >= len(samples) and v["g"] >= len(samples):
            v["dumping"] = False
            v_send("RXSTATS", Status.NONE)

    veh.on("RXSPANEL", v_panel)
    veh.on("TXPGAUGE", v_pgauge)
    veh.on("TXGYROS", v_gyros)

    # --- station (WPVSECS.C / SECSMSGS.C) ----------------------------------------------
    s = {"stats": Status.NONE, "count": None, "gauges": [], "gyros": [], "lines": None}
    euler = Euler(0, 45)

    def s_count(msg):
        s["count"] = msg.value
        stn.request("TXPGAUGE")
        stn.request("TXGYROS")

    def s_data(key, request):
        def handler(msg):
            if s["stats"] & Status.DUMPING:
                s[key].append(tuple(msg.value))
                if len(s[key]) < s["count"]:
                    stn.request(request)

        return handler

    def s_stats(msg):
        changed = s["stats"] ^ msg.value
        s["stats"] = msg.value
        if changed & Status.DUMPING and not msg.value & Status.DUMPING:
            lines = [f"{euler.roll:4d}\t{euler.pitch:4d}", f"{s['count']:4d}"]
            lines += ["\t".join(f"{x:4d}" for x in g + y) for g, y in zip(s["gauges"], s["gyros"])]
            s["lines"] = lines

    stn.on("RXCOUNT", s_count)
    stn.on("RXPGAUGE", s_data("gauges", "TXPGAUGE"))
    stn.on("RXGYROS", s_data("gyros", "TXGYROS"))
    stn.on("RXSTATS", s_stats)

    # WHEN the operator takes data, then releases TKDATA
    stn.send("RXSPANEL", SwitchPanel.MAIN_POWER | SwitchPanel.TAKE_DATA)
    assert run(veh, stn, lambda: v["panel"] & SwitchPanel.TAKE_DATA)
    stn.send("RXSPANEL", SwitchPanel.MAIN_POWER)
    # THEN count, status with bit 0, every sample on request, bit 0 cleared, the file written
    assert run(veh, stn, lambda: s["lines"] is not None, seconds=10.0)
    assert v["sent"][:2] == [("RXCOUNT", 25), ("RXSTATS", Status.DUMPING)]
    assert v["sent"][-1] == ("RXSTATS", Status.NONE)
    assert s["lines"][:2] == ["   0\t  45", "  25"]
    assert [tuple(int(x) for x in line.split("\t")) for line in s["lines"][2:]] == samples
    assert stn.stats.rx_by_name["RXPGAUGE"] == stn.stats.rx_by_name["RXGYROS"] == 25
    assert stn.stats.bad == veh.stats.bad == 0


def test_a_reader_blocked_on_a_silent_line_drops_a_stalled_message_when_new_bytes_wake_it():
    # GIVEN a vehicle endpoint on a real tty that has read a lone noise byte 0xB1 (an RXSPANEL
    # header without its data), and a peer that writes a real RXEULER after a long silence
    with PtyBridge() as bridge:
        vlink, peer = open_serial(bridge.port_a), open_serial(bridge.port_b)
        try:
            veh = Endpoint(Side.VEHICLE, vlink)
            got = []
            veh.on("RXEULER", lambda m: got.append(m.value))
            peer.write(b"\xb1")
            end = time.monotonic() + 5.0
            while veh.parser.pending != b"\xb1" and time.monotonic() < end:
                veh.poll(0.05)
            assert veh.parser.pending == b"\xb1"
            silence = 10 * veh.parser.inter_byte_timeout  # wide margins on a loaded box
            writer = threading.Timer(silence, peer.write, [VEHICLE_TABLE["RXEULER"].encode(Euler(-30, 45))])
            writer.start()
            # WHEN the vehicle waits on the line (as its flight loop does) until the bytes wake it
            veh.poll(timeout=silence * 5)
            while not got and time.monotonic() < end + silence * 5:
                veh.poll(0.05)
            writer.join()
        finally:
            vlink.close()
            peer.close()
    # THEN the noise byte was dropped, not read as the RXSPANEL header of the next byte (0xC4:
    # main power on), and the message is whole
    assert got == [Euler(-30, 45)]
    assert veh.stats.rx_by_name.get("RXSPANEL", 0) == 0 and veh.stats.dropped == 1
