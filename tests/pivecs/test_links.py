"""Links: 9600 8O1 defaults, pyserial URLs, and the paced in-memory pair's rate and latency."""

import os
import termios
import time

import pytest
import serial

from astro.pivecs import LinkError, ManualClock, PtyBridge, bits_per_byte, memory_link_pair, open_serial

RATE_8O1 = 9600 / 11  # bytes/s


def test_bits_per_byte():
    assert bits_per_byte() == 11  # 8O1: start + 8 + parity + stop
    assert bits_per_byte(8, "N", 1) == 10
    assert bits_per_byte(7, "E", 2) == 11
    for bad in [dict(bytesize=9), dict(parity="X"), dict(stopbits=3)]:
        with pytest.raises(ValueError, match=next(iter(bad))):
            bits_per_byte(**bad)


def test_open_serial_defaults_are_9600_8o1_and_configurable():
    with open_serial("loop://") as link:
        s = link.serial
        assert (s.baudrate, s.bytesize, s.parity, s.stopbits) == (9600, 8, serial.PARITY_ODD, 1)
        link.write(b"\xca\x03\xe8")
        link.wait(0.5)
        assert link.read_available() == b"\xca\x03\xe8"
        assert link.read_available() == b""
    with open_serial("loop://", baudrate=19200, parity="N", stopbits=2) as link:
        assert (link.serial.baudrate, link.serial.parity, link.serial.stopbits) == (19200, "N", 2)
        assert link.bits_per_byte == 11


def test_open_serial_errors_name_the_problem():
    with pytest.raises(LinkError, match="/dev/does-not-exist"):
        open_serial("/dev/does-not-exist")
    with pytest.raises(ValueError, match="parity"):
        open_serial("loop://", parity="Q")
    with pytest.raises(ValueError, match="baudrate"):
        open_serial("loop://", baudrate=0)


def test_memory_link_paces_at_9600_8o1_with_a_manual_clock():
    clock = ManualClock()
    a, b = memory_link_pair(clock=clock)
    n = 873  # about one second of line time
    a.write(bytes(range(256)) * 3 + bytes(n - 768))
    b.write(bytes(n))  # full duplex: the other direction at the same time
    times_ab = []
    times_ba = []
    while len(times_ab) < n or len(times_ba) < n:
        clock.advance(1e-4)
        times_ab += [clock()] * len(b.read_available())
        times_ba += [clock()] * len(a.read_available())
    for times in (times_ab, times_ba):
        rate = (n - 1) / (times[-1] - times[0])
        assert rate == pytest.approx(RATE_8O1, rel=0.05)
        assert times[0] == pytest.approx(11 / 9600, abs=2e-4)  # first byte: one byte time
    assert a.in_flight == 0


def test_memory_link_queues_writes_behind_each_other():
    clock = ManualClock()
    a, b = memory_link_pair(clock=clock)
    a.write(b"\x00" * 10)
    a.write(b"\x08")  # waits for the 10 before it
    clock.advance(10.5 * 11 / 9600)
    assert b.read_available() == b"\x00" * 10
    clock.advance(0.6 * 11 / 9600)
    assert b.read_available() == b"\x08"


def test_memory_link_wait_sleeps_until_the_next_byte():
    clock = ManualClock()
    a, b = memory_link_pair(clock=clock)
    a.write(b"\x00\x08")
    b.wait(1.0)  # with a manual clock, waiting advances it to the first arrival
    assert clock() == pytest.approx(11 / 9600)
    assert b.read_available() == b"\x00"
    b.wait(1.0)
    assert b.read_available() == b"\x08"
    b.wait(0.25)  # nothing in flight: waits the whole timeout
    assert clock() == pytest.approx(2 * 11 / 9600 + 0.25)


def test_memory_link_rate_in_real_time():
    # a feature deadline, not a speed test: 9600 8O1 on the wall clock within 5 %
    a, b = memory_link_pair()
    n = 300
    t0 = time.monotonic()
    a.write(bytes(n))
    got = 0
    while got < n:
        b.wait(0.05)
        got += len(b.read_available())
    elapsed = time.monotonic() - t0
    assert n / elapsed == pytest.approx(RATE_8O1, rel=0.05)


def test_memory_link_configurable_rate():
    clock = ManualClock()
    a, b = memory_link_pair(baudrate=19200, bits=10, clock=clock)
    a.write(bytes(100))
    clock.advance(100 * 10 / 19200 + 1e-9)
    assert len(b.read_available()) == 100
    with pytest.raises(ValueError, match="baudrate"):
        memory_link_pair(baudrate=-1)


def test_paced_pty_bridge_delivers_at_9600_8o1_through_pyserial():
    # a feature deadline on the wall clock, like the memory link above
    n = 300
    with PtyBridge(baudrate=9600) as bridge:
        with open_serial(bridge.port_a) as a, open_serial(bridge.port_b) as b:
            t0 = time.monotonic()
            a.write(bytes(range(256)) + bytes(n - 256))
            got = b""
            while len(got) < n and time.monotonic() - t0 < 5:
                b.wait(0.05)
                got += b.read_available()
            elapsed = time.monotonic() - t0
    assert got == bytes(range(256)) + bytes(n - 256)  # raw: no echo, no CR/LF translation
    assert n / elapsed == pytest.approx(RATE_8O1, rel=0.05)


def test_a_port_that_dies_mid_run_raises_link_error_naming_it():
    with PtyBridge() as bridge:
        link = open_serial(bridge.port_a)
        os.close(link.serial.fd)  # what an unplugged adapter looks like to the process
        with pytest.raises(LinkError, match=bridge.port_a):
            link.read_available()
        with pytest.raises(LinkError, match=bridge.port_a):
            link.write(b"\x00")
        link.serial.fd = None  # already closed above


def test_a_bridge_end_can_be_opened_again_and_again():
    # Regression: on some kernels a pty drops PARENB but keeps PARODD when pyserial asks for
    # 8O1; the next open asked for PARENB|PARODD again and failed with termios EINVAL.
    with PtyBridge() as bridge:
        for attempt in range(3):
            with open_serial(bridge.port_a) as a, open_serial(bridge.port_b) as b:
                a.write(b"\xca\x03\xe8")
                got, t0 = b"", time.monotonic()
                while len(got) < 3 and time.monotonic() - t0 < 2:
                    b.wait(0.05)
                    got += b.read_available()
                assert got == b"\xca\x03\xe8", f"open #{attempt + 1}"


def _failing_serial_for_url(monkeypatch, fails):
    """Make pyserial's open raise termios EINVAL for the first ``fails`` calls."""
    real, calls = serial.serial_for_url, []

    def fake(url, *args, **kwargs):
        calls.append(url)
        if len(calls) <= fails:
            raise termios.error(22, "Invalid argument")
        return real(url, *args, **kwargs)

    monkeypatch.setattr(serial, "serial_for_url", fake)
    return calls


def test_a_termios_failure_becomes_a_link_error_with_a_clear_message(monkeypatch):
    calls = _failing_serial_for_url(monkeypatch, fails=99)
    with pytest.raises(LinkError) as exc:
        open_serial("loop://")
    msg = str(exc.value)
    assert msg == "cannot configure serial link 'loop://' as 9600 baud 8O1: Invalid argument (errno 22)"
    assert calls == ["loop://"]  # not a pty: no reset, no retry
    with PtyBridge() as bridge:  # a pty that keeps failing: reset, retried once, then reported
        calls.clear()
        with pytest.raises(LinkError, match=f"'{bridge.port_a}' .*Invalid argument"):
            open_serial(bridge.port_a)
        assert calls == [bridge.port_a] * 2


def test_a_pty_that_refuses_its_settings_is_reset_and_retried_once(monkeypatch):
    with PtyBridge() as bridge:
        calls = _failing_serial_for_url(monkeypatch, fails=1)
        with open_serial(bridge.port_a) as link:
            cflag = termios.tcgetattr(link.serial.fd)[2]
            assert link.serial.parity == serial.PARITY_ODD
        assert calls == [bridge.port_a] * 2
    assert cflag & termios.CSIZE == termios.CS8


def test_a_url_pyserial_trips_over_is_a_link_error_naming_it():
    # GIVEN a loop:// URL with a bad option (pyserial's own message then raises KeyError)
    # WHEN it is opened THEN a LinkError names the URL (both programs make it one line, exit 2)
    with pytest.raises(LinkError, match=r"cannot open serial link 'loop://\?x'"):
        open_serial("loop://?x")
