"""Line-rate pacing for links that have no UART: pseudo-terminals, sockets, ``loop://``.

A real 9600-baud port delivers at most ≈ 873 bytes/s (11 bits a byte, 8O1); a pty delivers as
fast as the two processes can ping-pong, which with the 1990 chained requests (every answer is
asked for again at once) is thousands of messages a second of pure CPU. :class:`PacedLink`
wraps any PIVECS link (``write``/``read_available``/``wait``/``close``/``clock``) and releases
written bytes no faster than the line would, and no slower: like a UART's transmit buffer,
``write`` queues and never blocks, and a pump thread of the link's own puts each queued byte
on the inner link when its time on the line comes, back to back, whatever the writer does
next (a writer held up past the peer's 0.1 s inter-byte timeout must not cut its message in
two). ``in_flight`` counts the queue and the inner link's own; ``close`` flushes first and
says how many written bytes never went out, those a failing port lost included.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import Any, Callable

from astro.pivecs.links import LinkError

__all__ = ["PacedLink", "FLUSH_LIMIT_WALL_S"]

# close() waits at most this long (wall s) beyond the queue's own line time for it to go out
FLUSH_LIMIT_WALL_S = 2.0
_MIN_PUMP_WAIT_WALL_S = 1e-4


class PacedLink:
    """``link`` with sending paced at ``baudrate`` bit/s, ``bits`` bits a byte.

    ``clock`` (s) is the time base of the pacing (default the link's); ``wall_per_clock`` is how
    many wall seconds one clock second takes (1/K for a K× time-scaled clock), used to turn the
    time of the next release into the pump's wall-clock wait. An error of the inner link met by
    the pump (the port went away) is raised by the owner's next ``write``, ``read_available``
    or ``wait``; the bytes it could not send count in what ``close`` returns. Writing after
    ``close`` raises :class:`~astro.pivecs.links.LinkError`.
    """

    def __init__(self, link: Any, baudrate: int = 9600, bits: float = 11.0,
                 clock: Callable[[], float] | None = None, wall_per_clock: float = 1.0):
        if not baudrate > 0 or not bits > 0:
            raise ValueError(f"baudrate = {baudrate!r} and bits = {bits!r} must be > 0")
        self.link = link
        self.byte_time = bits / baudrate  # clock s per byte
        self.clock = clock or getattr(link, "clock", None) or time.monotonic
        self.wall_per_clock = wall_per_clock
        self._queue: deque[bytes] = deque()
        self._free_at = -1e18  # clock time at which the line is free for the next byte
        self.queued_bytes = 0
        self.unsent = 0  # bytes close() could not send
        self._lost = 0  # bytes dropped by a failed write of the inner link
        self._closed = False
        self._cv = threading.Condition()
        self._pump: threading.Thread | None = None
        self._closing = False
        self._error: BaseException | None = None

    # ---- releasing -------------------------------------------------------------------
    def _drain(self) -> None:
        # Under self._cv. Byte k of the queue starts on the line at _free_at + k·byte_time;
        # release every byte whose start time has come.
        now = self.clock()
        out = bytearray()
        while self._queue and now >= self._free_at - 1e-12:
            chunk = self._queue[0]
            n = min(len(chunk), int((now - self._free_at) / self.byte_time + 1e-9) + 1)
            out += chunk[:n]
            self._free_at += n * self.byte_time
            if n == len(chunk):
                self._queue.popleft()
            else:
                self._queue[0] = chunk[n:]
        if out:
            self.queued_bytes -= len(out)
            try:
                self.link.write(bytes(out))
            except BaseException:
                self._lost += len(out)
                raise

    def _pump_loop(self) -> None:
        with self._cv:
            while True:
                if self._queue:
                    try:
                        self._drain()
                    except BaseException as e:  # kept for the owner's next call
                        self._error = e
                        self._lost += self.queued_bytes
                        self._queue.clear()
                        self.queued_bytes = 0
                        self._cv.notify_all()
                        return
                if self._closing and not self._queue:
                    self._cv.notify_all()
                    return
                if not self._queue:
                    self._cv.notify_all()  # a flushing close() waits for this
                    self._cv.wait()
                    continue
                until = (self._free_at - self.clock()) * self.wall_per_clock
                self._cv.wait(max(until, _MIN_PUMP_WAIT_WALL_S))

    def _service(self) -> None:
        # The owner's calls release what is due too (and surface the pump's error).
        with self._cv:
            if self._error is not None:
                raise self._error
            if self._queue:
                self._drain()

    # ---- the link interface ----------------------------------------------------------
    def write(self, data: bytes) -> None:
        with self._cv:
            if self._closed:
                raise LinkError(f"write of {len(data)} bytes to a closed paced link")
            if self._error is not None:
                raise self._error
            if data:
                if not self._queue and self._free_at < self.clock():
                    self._free_at = self.clock()  # an idle line saves up no credit
                self._queue.append(bytes(data))
                self.queued_bytes += len(data)
            self._drain()
            if self._queue:
                if self._pump is None:
                    self._pump = threading.Thread(target=self._pump_loop, daemon=True,
                                                  name="paced-link-pump")
                    self._pump.start()
                self._cv.notify_all()

    def read_available(self) -> bytes:
        self._service()
        return self.link.read_available()

    def wait(self, timeout: float) -> None:
        """Wait up to ``timeout`` wall s for input (sending goes on meanwhile)."""
        self._service()
        self.link.wait(timeout)

    @property
    def in_flight(self) -> int:
        """Bytes written not yet gone: the paced queue plus the inner link's own."""
        with self._cv:
            queued = self.queued_bytes
        return queued + int(getattr(self.link, "in_flight", 0) or 0)

    def close(self, timeout: float | None = None) -> int:
        """Send what is queued (waiting at most its line time plus ``timeout`` wall s,
        default FLUSH_LIMIT_WALL_S), then close the inner link. Returns the number of written
        bytes that never went out (also kept in ``unsent``): those still queued when the limit
        came and those a failing port lost; 0 when everything went out. A second close does
        nothing more and returns the same."""
        extra = FLUSH_LIMIT_WALL_S if timeout is None else timeout
        with self._cv:
            if self._closed:
                return self.unsent
            self._closed = True
            end = (time.monotonic() + extra
                   + self.queued_bytes * self.byte_time * self.wall_per_clock)
            self._closing = True
            self._cv.notify_all()
            while self._queue and self._error is None and self._pump is not None:
                left = end - time.monotonic()
                if left <= 0:
                    break
                self._cv.wait(left)
            self.unsent = self.queued_bytes + self._lost
            self._queue.clear()
            self.queued_bytes = 0
            self._cv.notify_all()
        self.link.close()
        return self.unsent

    def __getattr__(self, name: str) -> Any:
        return getattr(self.link, name)
