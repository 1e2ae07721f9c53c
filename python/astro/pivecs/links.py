"""Byte links for PIVECS: pyserial ports, a pseudo-terminal bridge, a paced in-memory pair.

Every link has the same four methods, which is all :class:`~astro.pivecs.dispatcher.Endpoint`
uses: ``write(data)``, ``read_available() -> bytes`` (never blocks), ``wait(timeout)`` (block
up to ``timeout`` s until bytes may be readable) and ``close()``; plus ``clock`` (s), the time
base its bytes are stamped with, and ``in_flight``, the bytes written not yet gone (so a
station that is leaving can wait for its last commands to go out).

The 1990 link is ``pvInitCom(COM1, 9600, P_ODD, 1)``: 9600 baud, 8 data bits, odd parity,
1 stop bit. With the start bit that is 11 bits a byte, ≈ 872.7 bytes/s each way.
"""

from __future__ import annotations

import math
import os
import select
import stat
import termios
import threading
import time
import tty
from collections import deque
from typing import Callable

import serial

BAUDRATE = 9600
BYTESIZE = serial.EIGHTBITS
PARITY = serial.PARITY_ODD
STOPBITS = serial.STOPBITS_ONE


class LinkError(OSError):
    """A link could not be opened or used; the message names the port."""


def bits_per_byte(bytesize: int = BYTESIZE, parity: str = PARITY, stopbits: float = STOPBITS) -> float:
    """Bits on the line per data byte: start + data + parity (unless 'N') + stop. 8O1 → 11."""
    if bytesize not in (5, 6, 7, 8):
        raise ValueError(f"bytesize must be 5..8 bits, got {bytesize!r}")
    if parity not in serial.PARITY_NAMES:
        raise ValueError(f"parity must be one of {sorted(serial.PARITY_NAMES)}, got {parity!r}")
    if stopbits not in (1, 1.5, 2):
        raise ValueError(f"stopbits must be 1, 1.5 or 2, got {stopbits!r}")
    return 1 + bytesize + (0 if parity == serial.PARITY_NONE else 1) + stopbits


class ManualClock:
    """A clock for tests and simulations: reads ``now`` (s); ``advance``/``sleep`` move it."""

    def __init__(self, start: float = 0.0) -> None:
        self.now = float(start)
        self._lock = threading.Lock()

    def __call__(self) -> float:
        return self.now

    def advance(self, dt: float) -> float:
        """Move time forward by ``dt`` s (≥ 0); returns the new time."""
        if not dt >= 0:
            raise ValueError(f"clock can only advance by dt >= 0 s, got {dt!r}")
        with self._lock:
            self.now += dt
            return self.now

    sleep = advance  # a simulated sleep is an advance


class SerialLink:
    """A pyserial port as a PIVECS link. The port's read timeout is set to 0 (non-blocking)."""

    def __init__(self, port: serial.SerialBase, clock: Callable[[], float] = time.monotonic) -> None:
        self.serial = port
        self.clock = clock
        if port.timeout != 0:  # reconfiguring can fail on ptys that drop PARENB: only if needed
            port.timeout = 0
        self.bits_per_byte = bits_per_byte(port.bytesize, port.parity, port.stopbits)

    @property
    def name(self) -> str:
        return str(getattr(self.serial, "name", None) or getattr(self.serial, "port", "?"))

    def write(self, data: bytes) -> None:
        try:
            self.serial.write(data)
        except (serial.SerialException, OSError) as exc:  # e.g. the USB adapter was unplugged
            raise LinkError(f"write to {self.name} failed: {exc}") from exc

    @property
    def in_flight(self) -> int:
        """Bytes written but not yet sent by the port (pyserial's ``out_waiting``), as
        :attr:`MemoryLink.in_flight`; 0 where the port cannot tell (socket://, rfc2217://)."""
        try:
            return int(self.serial.out_waiting)
        except (AttributeError, NotImplementedError, serial.SerialException, OSError):
            return 0

    def read_available(self) -> bytes:
        try:
            n = self.serial.in_waiting
            if not n:
                return b""
            return self.serial.read(max(n, 4096))  # timeout 0: returns what is there
        except (serial.SerialException, OSError) as exc:
            raise LinkError(f"read from {self.name} failed: {exc}") from exc

    def wait(self, timeout: float) -> None:
        try:
            fd = self.serial.fileno()
        except Exception:  # loop://, socket:// … have no usable descriptor here: poll
            end = time.monotonic() + timeout
            while not self.serial.in_waiting and time.monotonic() < end:
                time.sleep(min(0.001, max(0.0, end - time.monotonic())))
            return
        if not self.serial.in_waiting:
            select.select([fd], [], [], max(0.0, timeout))

    def close(self) -> None:
        self.serial.close()

    def __enter__(self) -> "SerialLink":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def open_serial(
    url: str,
    baudrate: int = BAUDRATE,
    bytesize: int = BYTESIZE,
    parity: str = PARITY,
    stopbits: float = STOPBITS,
    clock: Callable[[], float] = time.monotonic,
    **kwargs,
) -> SerialLink:
    """Open ``url`` with pyserial's ``serial_for_url`` (device path, ``loop://``, ``socket://``,
    ``rfc2217://`` …) at ``baudrate`` (bit/s), 8O1 by default; extra kwargs go to pyserial."""
    bits_per_byte(bytesize, parity, stopbits)  # validate with a clear message first
    if not isinstance(baudrate, int) or baudrate <= 0:
        raise ValueError(f"baudrate must be a positive int (bit/s), got {baudrate!r}")

    def attempt() -> serial.SerialBase:
        return serial.serial_for_url(
            url, baudrate=baudrate, bytesize=bytesize, parity=parity, stopbits=stopbits, timeout=0, **kwargs
        )

    try:
        try:
            port = attempt()
        except (termios.error, OSError):
            # A pty left by an earlier user may keep PARODD with PARENB dropped; asking for
            # PARENB|PARODD again then fails with EINVAL. Reset it to plain raw and retry once.
            if not _reset_pty(url):  # not a pty, or it cannot be reset: report the first error
                raise
            port = attempt()
    except (serial.SerialException, ValueError) as exc:
        raise LinkError(f"cannot open serial link {url!r}: {exc}") from exc
    except (termios.error, OSError) as exc:
        raise LinkError(f"cannot configure serial link {url!r} as {baudrate} baud "
                        f"{bytesize}{parity}{stopbits:g}: {_describe_os_error(exc)}") from exc
    except Exception as exc:  # pyserial's own bugs on a malformed URL (loop://?x: KeyError)
        raise LinkError(f"cannot open serial link {url!r}: pyserial could not parse or open "
                        f"it ({type(exc).__name__}: {exc})") from exc
    return SerialLink(port, clock)


def _describe_os_error(exc: BaseException) -> str:
    """``termios.error(22, 'Invalid argument')`` → ``Invalid argument (errno 22)``."""
    args = getattr(exc, "args", ())
    if len(args) >= 2 and isinstance(args[0], int):
        return f"{args[1]} (errno {args[0]})"
    return str(exc) or type(exc).__name__


def _is_pty(url: str) -> bool:
    """Whether ``url`` is a device path naming a pseudo-terminal (a /dev/pts/N slave)."""
    if "://" in url:
        return False
    try:
        st = os.stat(url)
    except OSError:
        return False
    if not stat.S_ISCHR(st.st_mode):
        return False
    # Linux pty slaves: majors 136..143 (UNIX98); elsewhere trust the /dev/pts path.
    return os.path.realpath(url).startswith("/dev/pts/") or 136 <= os.major(st.st_rdev) <= 143


def _reset_pty(url: str) -> bool:
    """Put the pty ``url`` back in a sane raw state: raw mode, no parity (PARENB, PARODD and
    CMSPAR cleared). True if that worked, False if the device is not a pty or cannot be set."""
    if not _is_pty(url):
        return False
    try:
        fd = os.open(url, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    except OSError:
        return False
    try:
        tty.setraw(fd)
        attrs = termios.tcgetattr(fd)
        attrs[2] &= ~(termios.PARENB | termios.PARODD | getattr(termios, "CMSPAR", 0))
        termios.tcsetattr(fd, termios.TCSANOW, attrs)
        return True
    except (termios.error, OSError):
        return False
    finally:
        os.close(fd)


class PtyBridge:
    """Two pseudo-terminals joined back to back (like ``socat pty pty``).

    Open ``port_a`` and ``port_b`` (device paths) with :func:`open_serial`: whatever one end
    writes the other reads, through the real tty layer. ``baudrate`` (bit/s), if given, paces
    the relay at that rate with ``bits`` bits per byte; by default it relays as fast as it can.
    """

    def __init__(self, baudrate: int | None = None, bits: float = 11) -> None:
        self._byte_time = bits / baudrate if baudrate else 0.0
        self._fds: list[int] = []
        ma, sa = os.openpty()
        mb, sb = os.openpty()
        self._fds = [ma, sa, mb, sb]
        for fd in (sa, sb):
            tty.setraw(fd)  # no echo, no line editing, no output translation before anyone opens it
        self.port_a = os.ttyname(sa)
        self.port_b = os.ttyname(sb)
        self._stop_r, self._stop_w = os.pipe()
        self._threads = [
            threading.Thread(target=self._pump, args=(src, dst), name=f"pty-bridge-{i}", daemon=True)
            for i, (src, dst) in enumerate(((ma, mb), (mb, ma)))
        ]
        for t in self._threads:
            t.start()

    def _pump(self, src: int, dst: int) -> None:
        """Relay one direction; when paced, byte i of a burst leaves at start + (i+1)·byte time."""
        bt = self._byte_time
        busy_until = 0.0
        while True:
            try:
                ready, _, _ = select.select([src, self._stop_r], [], [])
                if self._stop_r in ready:
                    return
                data = os.read(src, 4096)
            except (OSError, ValueError):
                return
            start = max(time.monotonic(), busy_until)
            view = memoryview(data)
            sent = 0
            while sent < len(data):
                piece = view[sent : sent + 8] if bt else view[sent:]
                if bt:
                    delay = start + (sent + len(piece)) * bt - time.monotonic()
                    if delay > 0:
                        time.sleep(delay)
                try:
                    sent += os.write(dst, piece)
                except OSError:
                    return
            busy_until = start + len(data) * bt

    def close(self) -> None:
        if self._fds:
            os.write(self._stop_w, b"x")  # stays readable: both pumps see it
            for t in self._threads:
                t.join(timeout=1.0)
            for fd in (*self._fds, self._stop_r, self._stop_w):
                try:
                    os.close(fd)
                except OSError:
                    pass
            self._fds = []

    def __enter__(self) -> "PtyBridge":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


pty_pair = PtyBridge


class _Channel:
    """One direction of a paced link: bytes leave back to back at ``byte_time`` s each."""

    def __init__(self, byte_time: float) -> None:
        self.byte_time = byte_time
        self.queue: deque[list] = deque()  # [start time of first byte, data, bytes delivered]
        self.busy_until = -math.inf
        self.lock = threading.Lock()

    def put(self, data: bytes, now: float) -> None:
        with self.lock:
            start = max(now, self.busy_until)
            self.queue.append([start, bytes(data), 0])
            self.busy_until = start + len(data) * self.byte_time

    def take(self, now: float) -> bytes:
        out = []
        bt = self.byte_time
        with self.lock:
            q = self.queue
            while q:
                entry = q[0]
                start, data, done = entry
                k = min(len(data), int((now - start) / bt + 1e-9))  # bytes (stop bit included) in by now
                if k > done:
                    out.append(data[done:k])
                    entry[2] = k
                if k < len(data):
                    break
                q.popleft()
        return b"".join(out)

    def next_arrival(self) -> float:
        with self.lock:
            if not self.queue:
                return math.inf
            start, _, done = self.queue[0]
            return start + (done + 1) * self.byte_time

    def in_flight(self) -> int:
        with self.lock:
            return sum(len(d) - done for _, d, done in self.queue)


class MemoryLink:
    """One end of :func:`memory_link_pair`; its bytes reach the other end at the line rate."""

    def __init__(self, tx: _Channel, rx: _Channel, clock: Callable[[], float], sleep: Callable[[float], None]):
        self._tx, self._rx = tx, rx
        self.clock = clock
        self._sleep = sleep
        self.closed = False

    def write(self, data: bytes) -> None:
        if self.closed:
            raise LinkError("write to a closed memory link")
        if data:
            self._tx.put(data, self.clock())

    def read_available(self) -> bytes:
        return self._rx.take(self.clock())

    def wait(self, timeout: float) -> None:
        """Sleep until the next byte arrives or ``timeout`` s pass, whichever is first."""
        dt = min(timeout, self._rx.next_arrival() - self.clock())
        if dt > 0:
            self._sleep(dt)

    @property
    def in_flight(self) -> int:
        """Bytes written by this end not yet delivered to the other."""
        return self._tx.in_flight()

    def close(self) -> None:
        self.closed = True


def memory_link_pair(
    baudrate: int = BAUDRATE,
    bits: float | None = None,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] | None = None,
) -> tuple[MemoryLink, MemoryLink]:
    """Two linked ends, each direction paced at ``baudrate`` (bit/s) with ``bits`` per byte
    (default 11, 8O1): a byte written at ``t`` on an idle line is readable at ``t + bits/baud``.

    ``clock`` (s) and ``sleep`` are injectable: pass a :class:`ManualClock` for simulated time
    (its ``sleep`` advances it; default ``sleep`` is the clock's own, else ``time.sleep``).
    """
    if not isinstance(baudrate, (int, float)) or baudrate <= 0:
        raise ValueError(f"baudrate must be > 0 bit/s, got {baudrate!r}")
    bits = bits_per_byte() if bits is None else bits
    if not bits > 0:
        raise ValueError(f"bits per byte must be > 0, got {bits!r}")
    if sleep is None:
        sleep = getattr(clock, "sleep", time.sleep)
    ab, ba = _Channel(bits / baudrate), _Channel(bits / baudrate)
    return MemoryLink(ab, ba, clock, sleep), MemoryLink(ba, ab, clock, sleep)
