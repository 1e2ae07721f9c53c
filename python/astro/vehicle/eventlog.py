"""The vehicle's plain-lines log: one event per line, loop time first.

Format: ``<loop s> <wall s> <EVENT> <details>``, e.g.::

    12.400 1.240 SWITCH 0xEC power P D I depth (was 0x00)
    30.000 3.000 FAILSAFE link silent 1.00 s: all thrusters zero

Events: START, STOP, SWITCH, EULER, GAINS, CAMERA, SHUTDN, DATA, DUMP, FAILSAFE, LEAK, SENSOR,
LINK, STATS, ERROR. Lines go to an optional text stream (flushed per line) and to an in-memory
ring of the last ``keep`` lines (``lines()``), which tests and the in-process station read.
A stream that fails (a full disk, a closed file) is dropped, not retried: the loop goes on,
``write_error`` keeps the error and ``on_error(error)`` is called once (astro-vehicle reports
it on stderr and exits 1).
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Callable, TextIO

__all__ = ["EventLog"]


class EventLog:
    """Thread-safe line log. ``clock()`` → (loop s, wall s)."""

    def __init__(self, stream: TextIO | None = None,
                 clock: Callable[[], tuple[float, float]] | None = None, keep: int = 2000,
                 on_error: Callable[[OSError], None] | None = None):
        self.stream = stream
        self.on_error = on_error
        self.write_error: OSError | None = None  # the failure that dropped the stream
        self.clock = clock  # None until the owner sets one
        self._ring: deque[str] = deque(maxlen=keep)
        self._lock = threading.Lock()
        self.counts: dict[str, int] = {}

    def __call__(self, event: str, details: str = "") -> str:
        t, w = self.clock() if self.clock is not None else (0.0, 0.0)
        line = f"{t:.3f} {w:.3f} {event} {details}".rstrip()
        report = None
        with self._lock:
            self._ring.append(line)
            self.counts[event] = self.counts.get(event, 0) + 1
            if self.stream is not None:
                try:
                    self.stream.write(line + "\n")
                    self.stream.flush()
                except (OSError, ValueError) as e:
                    self.stream = None  # a full disk or closed stream must not stop the loop
                    self.write_error = e if isinstance(e, OSError) else OSError(str(e))
                    report = self.on_error
        if report is not None and self.write_error is not None:
            try:
                report(self.write_error)
            except Exception:
                pass
        return line

    def lines(self, event: str | None = None) -> list[str]:
        """Remembered lines, optionally only those of one event."""
        with self._lock:
            lines = list(self._ring)
        if event is None:
            return lines
        return [ln for ln in lines if ln.split(" ", 3)[2:3] == [event]]
