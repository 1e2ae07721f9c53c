"""PacedLink (astro/vehicle/pacing.py): line-rate pacing that behaves like a UART's buffer."""

import threading
import time

from astro.vehicle.pacing import PacedLink


class WireRecorder:
    """An inner link that stamps every write with the wall time it reached the wire."""

    clock = staticmethod(time.monotonic)

    def __init__(self, out_waiting=0):
        self.writes = []
        self.lock = threading.Lock()
        self.in_flight = out_waiting
        self.closed = False

    def write(self, data):
        with self.lock:
            self.writes.append((time.monotonic(), bytes(data)))

    def read_available(self):
        return b""

    def wait(self, timeout):
        time.sleep(timeout)

    def close(self):
        self.closed = True

    def sent(self):
        with self.lock:
            return b"".join(d for _, d in self.writes)


def test_written_bytes_go_out_back_to_back_while_the_writer_is_held_up():
    # GIVEN a paced 9600-baud 8O1 link (1.15 ms a byte) on the real clock
    inner = WireRecorder()
    link = PacedLink(inner, baudrate=9600, bits=11)
    try:
        # WHEN a writer writes RXPGAIN 9 9 9 and is then held up 150 ms (no further call)
        t0 = time.monotonic()
        link.write(bytes.fromhex("CB 09 09 09"))
        time.sleep(0.15)
        # THEN the whole message reached the wire at the line rate, its last byte within a
        # few ms of its first (the vehicle drops a message with a 0.1 s gap in it)
        assert inner.sent() == bytes.fromhex("CB 09 09 09")
        last = inner.writes[-1][0]
        assert last - t0 < 0.05
        # AND no faster than the line: the 4th byte started no sooner than 3 byte times in
        assert last - t0 >= 3 * 11 / 9600 - 1e-4
    finally:
        link.close()


def test_in_flight_counts_the_paced_queue_and_the_port():
    # GIVEN a paced link whose port reports 2 bytes still in its own buffer, on a clock that
    # stands still (nothing is released past the first byte)
    inner = WireRecorder(out_waiting=2)
    link = PacedLink(inner, baudrate=9600, bits=11, clock=lambda: 0.0)
    try:
        # WHEN 10 bytes are written
        link.write(b"x" * 10)
        # THEN in_flight is the 9 still queued here plus the port's 2 (what drain waits for)
        assert link.in_flight == 9 + 2
    finally:
        link.close(timeout=0.0)


def test_close_flushes_what_was_written():
    # GIVEN a paced link with 40 bytes (46 ms of line time) just written
    inner = WireRecorder()
    link = PacedLink(inner, baudrate=9600, bits=11)
    link.write(b"y" * 40)
    # WHEN it is closed at once THEN every byte goes out first, and none is reported unsent
    assert link.close() == 0
    assert inner.sent() == b"y" * 40 and inner.closed
    assert link.unsent == 0


def test_close_reports_the_bytes_it_could_not_send():
    # GIVEN a paced link on a clock that stands still, with 10 bytes written (1 released)
    inner = WireRecorder()
    link = PacedLink(inner, baudrate=9600, bits=11, clock=lambda: 0.0)
    link.write(b"z" * 10)
    # WHEN it is closed with a short flush limit THEN it says how many never went out
    t0 = time.monotonic()
    assert link.close(timeout=0.05) == 9
    assert link.unsent == 9 and time.monotonic() - t0 < 1.0
    assert inner.sent() == b"z" and inner.closed


def test_a_failing_port_is_reported_to_the_writer():
    from astro.pivecs.links import LinkError

    # GIVEN a port that fails on its second write (the adapter was unplugged)
    class Failing(WireRecorder):
        def write(self, data):
            if self.writes:
                raise LinkError("write to /dev/ttyUSB0 failed: gone")
            super().write(data)

    inner = Failing()
    link = PacedLink(inner, baudrate=9600, bits=11)
    try:
        link.write(b"ab")
        time.sleep(0.05)  # the pump meets the failure
        # WHEN the owner next uses the link THEN it gets the port's error
        try:
            link.read_available()
        except LinkError as e:
            assert "ttyUSB0" in str(e)
        else:
            raise AssertionError("the pump's LinkError was lost")
    finally:
        link.close(timeout=0.0)


def test_close_counts_the_bytes_a_failing_port_lost():
    from astro.pivecs.links import LinkError

    # GIVEN a port that takes 10 bytes and then fails (the adapter was unplugged mid-message)
    class FailsAfter10(WireRecorder):
        def write(self, data):
            if len(self.sent()) >= 10:
                raise LinkError("write to /dev/ttyUSB0 failed: gone")
            super().write(data)

    inner = FailsAfter10()
    link = PacedLink(inner, baudrate=9600, bits=11)
    # WHEN 100 bytes are written, the pump meets the failure, and the owner's last call is close
    link.write(b"x" * 100)
    time.sleep(0.3)
    unsent = link.close()
    # THEN close says the 90 bytes that never reached the wire were not sent
    assert len(inner.sent()) == 10
    assert unsent == 90 and link.unsent == 90
    assert inner.closed


def test_a_write_after_close_is_refused():
    from astro.pivecs.links import LinkError

    # GIVEN a paced link that was written to and closed
    inner = WireRecorder()
    link = PacedLink(inner, baudrate=9600, bits=11)
    link.write(b"a" * 20)
    assert link.close() == 0
    # WHEN the owner writes again THEN it is told the link is closed, and nothing is queued
    try:
        link.write(b"b" * 20)
    except LinkError as e:
        assert "closed" in str(e)
    else:
        raise AssertionError("a write after close() was queued where no pump sends it")
    assert link.in_flight == 0 and inner.sent() == b"a" * 20
    # AND a second close changes nothing
    assert link.close() == 0
