"""Line-rate pacing for links that have no UART: pseudo-terminals, sockets, ``loop://``.

A real 9600-baud port delivers at most ≈ 873 bytes/s (11 bits a byte, 8O1); a pty delivers as
fast as the two processes can ping-pong, which with the 1990 chained requests (every answer is
asked for again at once) is thousands of messages a second of pure CPU. :class:`PacedLink`
wraps any PIVECS link (``write``/``read_available``/``wait``/``close``/``clock``) and releases
written bytes no faster than the line would: ``write`` queues, and the queue is drained by
every ``write``, ``read_available`` and ``wait`` call as time allows. It never blocks.
"""

from __future__ import annotations

import time
from collections import deque
from typing import Any, Callable

__all__ = ["PacedLink"]


class PacedLink:
    """``link`` with sending paced at ``baudrate`` bit/s, ``bits`` bits a byte.

    ``clock`` (s) is the time base of the pacing (default the link's); ``wall_per_clock`` is how
    many wall seconds one clock second takes (1/K for a K× time-scaled clock), used to turn the
    wait for the next release into the wall timeout the inner link's ``wait`` expects.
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

    def _drain(self) -> None:
        # Byte k of the queue starts on the line at _free_at + k·byte_time; release every
        # byte whose start time has come.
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
            self.link.write(bytes(out))

    def write(self, data: bytes) -> None:
        if data:
            if not self._queue and self._free_at < self.clock():
                self._free_at = self.clock()  # an idle line saves up no credit
            self._queue.append(bytes(data))
            self.queued_bytes += len(data)
        self._drain()

    def read_available(self) -> bytes:
        self._drain()
        return self.link.read_available()

    def wait(self, timeout: float) -> None:
        """Wait up to ``timeout`` wall s for input, but no longer than the next release."""
        self._drain()
        if self._queue:
            until = self._free_at - self.clock()
            timeout = min(timeout, max(0.0, until * self.wall_per_clock))
        self.link.wait(timeout)
        self._drain()

    def close(self) -> None:
        self.link.close()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.link, name)
