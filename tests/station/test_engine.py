"""StationEngine (astro/station/engine.py): leaving delivers what was just commanded."""

import threading
import time

from astro.pivecs import Side, memory_link_pair
from astro.pivecs.dispatcher import Endpoint
from astro.station.engine import StationEngine
from astro.vehicle.pacing import PacedLink


class PtyLike:
    """A link like a pty: writes reach the wire at once, out_waiting is always 0."""

    clock = staticmethod(time.monotonic)

    def __init__(self):
        self.wire = bytearray()
        self.in_flight = 0

    def write(self, data):
        self.wire += data

    def read_available(self):
        return b""

    def wait(self, timeout):
        time.sleep(min(timeout, 0.001))

    def close(self):
        pass


def test_drain_waits_for_the_paced_queue_of_a_port_that_reports_nothing_waiting():
    # GIVEN a station on a paced link ([link] pace = true) over a pty, whose port says 0 bytes
    # are waiting, and 14 bytes of gains just commanded
    inner = PtyLike()
    link = PacedLink(inner, baudrate=9600, bits=11)
    engine = StationEngine(link, clock=time.monotonic)
    for key, value in (("p", "9 9 9"), ("r", "7 7 7"), ("j", "1 2"), ("l", "30 30 30")):
        engine.call(engine.protocol.command, key, value)
    assert link.in_flight > 0
    # WHEN it drains before leaving THEN it returns only once all of them are on the wire
    assert engine.drain() is True
    assert link.in_flight == 0
    assert bytes.fromhex("CB 09 09 09 D3 07 07 07 DA 01 02 E3 1E 1E 1E") in bytes(inner.wire)
    link.close()


def test_a_panel_changed_before_the_vehicle_first_asked_is_delivered_before_leaving():
    # GIVEN a station that has heard the vehicle (a status) but not yet been asked for the
    # panel in its life, and a vehicle end that asks for it a little later, as it does
    # every half second
    veh_link, stn_link = memory_link_pair(clock=time.monotonic)
    engine = StationEngine(stn_link, clock=time.monotonic)
    veh = Endpoint(Side.VEHICLE, veh_link)
    panels = []
    veh.on("RXSPANEL", lambda m: panels.append(int(m.value)))
    veh.send("RXSTATS", 0)
    engine.run_in_thread()
    try:
        deadline = time.monotonic() + 2
        while engine.snapshot().link.last_heard is None and time.monotonic() < deadline:
            time.sleep(0.005)
        assert engine.snapshot().link.last_heard is not None
        # WHEN main power is switched on and the station leaves at once
        engine.call(engine.protocol.set_switch, "power", True)
        assert engine.call(engine.protocol.unanswered) == ["RXSPANEL"]
        done = threading.Event()

        def vehicle():
            time.sleep(0.2)
            veh.request("TXSPANEL")
            while not done.is_set():
                veh.poll(0.005)

        t = threading.Thread(target=vehicle)
        t.start()
        try:
            # THEN leaving waits for that request and answers it: the vehicle gets power on
            assert engine.drain() is True
            deadline = time.monotonic() + 1
            while not panels and time.monotonic() < deadline:
                time.sleep(0.005)
        finally:
            done.set()
            t.join()
    finally:
        engine.stop()
    assert panels and panels[-1] & 0x80


def test_an_unchanged_panel_never_asked_for_is_not_waited_for():
    # GIVEN a station that heard the vehicle but changed nothing, and one that never heard it
    veh_link, stn_link = memory_link_pair(clock=time.monotonic)
    engine = StationEngine(stn_link, clock=time.monotonic)
    assert engine.protocol.unanswered() == []
    engine.protocol.set_switch("power", True)
    # WHEN nothing was ever heard THEN a change is not waited for (no vehicle to ask)
    assert engine.protocol.unanswered() == []
    engine.protocol.set_switch("power", False)
    Endpoint(Side.VEHICLE, veh_link).send("RXSTATS", 0)
    deadline = time.monotonic() + 1
    while engine.state.link.last_heard is None and time.monotonic() < deadline:
        engine.step(0.005)
    # AND heard, with the panel and hand controllers as the station started: nothing to wait for
    assert engine.protocol.unanswered() == []
