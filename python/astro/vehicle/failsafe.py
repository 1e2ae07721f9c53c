"""Failsafes the 1990 vehicle did not have (SPEC §7): link loss, leaks, implausible sensors.

* :class:`LinkWatchdog`: no message from the station for ``timeout`` loop seconds → tripped
  (the flight software then writes zero to every thruster); only a fresh switch-panel message
  resumes, so a station that comes back sending hand-controller bytes alone cannot restart the
  thrusters. While tripped it asks for the panel again every ``timeout``.
* :class:`LeakMonitor`: new leak bits → report at once (the caller sends RXSTATS unasked).
* :class:`SensorMonitor`: a gauge or gyro stuck at 0 or 4095, jumping further between two
  readings than any vehicle can move, outside 0–4095, or failing to read (no good count yet,
  or ``stuck_cycles`` failed reads in a row), and a failed read of the leak port, is logged
  (first time, then at most every ``log_every`` loop seconds per channel) and counted;
  readings are never rejected, since the 1990 controller used them as they came and the
  thesis profile must still reproduce it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

__all__ = ["LinkWatchdog", "LeakMonitor", "SensorMonitor", "SENSOR_NAMES", "LEAKS_FAILED"]

SENSOR_NAMES = ("gauge1", "gauge2", "gauge3", "gauge4", "gyro_roll", "gyro_pitch", "gyro_yaw")
LEAK_PORT = 7  # SensorMonitor channel index of the leak port (read failures only)
LEAKS_FAILED = 0x80  # bit of a ``failed`` mask for the leak port (SensorFrame.failed)
LEAK_NAMES = {0x02: "camera box", 0x04: "control box", 0x08: "battery box"}


class LinkWatchdog:
    """Station-silence detector. Times are loop seconds."""

    def __init__(self, timeout: float):
        if not timeout > 0:
            raise ValueError(f"link timeout = {timeout!r} must be > 0 s")
        self.timeout = timeout
        self.last_heard: float = 0.0
        self.tripped = False
        self.trips = 0
        self.tripped_at: float | None = None
        self._next_poll: float = 0.0

    def heard(self, t: float) -> None:
        """Any complete message from the station at ``t``."""
        self.last_heard = t

    def panel(self, t: float) -> bool:
        """A switch-panel message at ``t``; True if it ends a trip."""
        self.last_heard = t
        if self.tripped:
            self.tripped = False
            return True
        return False

    def deadline(self) -> float:
        """Loop time of the next thing the watchdog must do (trip, or re-poll when tripped)."""
        return self._next_poll if self.tripped else self.last_heard + self.timeout

    def check(self, t: float) -> str | None:
        """``'trip'`` when silence just passed the timeout, ``'poll'`` when tripped and it is
        time to ask for the panel again, else None."""
        if not self.tripped:
            if t - self.last_heard >= self.timeout:
                self.tripped = True
                self.trips += 1
                self.tripped_at = t
                self._next_poll = t + self.timeout
                return "trip"
            return None
        if t >= self._next_poll:
            self._next_poll = t + self.timeout
            return "poll"
        return None


class LeakMonitor:
    """Edge detector on the leak bits (0x02 camera, 0x04 control, 0x08 battery box)."""

    def __init__(self) -> None:
        self.bits = 0

    def update(self, bits: int) -> tuple[int, int]:
        """New leak bits; returns ``(appeared, cleared)`` masks."""
        bits &= 0x0E
        appeared, cleared = bits & ~self.bits, self.bits & ~bits
        self.bits = bits
        return appeared, cleared

    @staticmethod
    def names(mask: int) -> str:
        return ", ".join(n for b, n in LEAK_NAMES.items() if mask & b) or "none"


@dataclass
class SensorCounts:
    """Per-channel counters of implausible readings (``read_failed`` has an eighth entry, the
    leak port)."""

    stuck: list[int] = field(default_factory=lambda: [0] * 7)
    jumps: list[int] = field(default_factory=lambda: [0] * 7)
    out_of_range: list[int] = field(default_factory=lambda: [0] * 7)
    read_failed: list[int] = field(default_factory=lambda: [0] * 8)

    def total(self) -> int:
        return (sum(self.stuck) + sum(self.jumps) + sum(self.out_of_range)
                + sum(self.read_failed))


class SensorMonitor:
    """Plausibility of the seven A/D channels (gauges 1–4, gyros roll/pitch/yaw).

    ``stuck_cycles``: readings in a row at 0 or 4095 that make a channel stuck (counted once per
    episode). A gauge may move ``max_gauge_step + max_gauge_rate·dt`` counts between readings
    ``dt`` seconds apart, a gyro ``max_gyro_step`` counts; more is a jump. A channel whose
    read fails (``failed`` mask of :meth:`check`) before it ever read, or ``stuck_cycles``
    times in a row, is a fault (once per episode); every failed read of the leak port is one.
    ``log(line)`` receives plain lines.
    """

    def __init__(self, stuck_cycles: int, max_gauge_rate: float, max_gyro_step: int,
                 log: Callable[[str], None], log_every: float = 10.0, max_gauge_step: int = 60):
        self.stuck_cycles = stuck_cycles
        self.max_gauge_rate = max_gauge_rate
        self.max_gauge_step = max_gauge_step
        self.max_gyro_step = max_gyro_step
        self.log = log
        self.log_every = log_every
        self.counts = SensorCounts()
        self._rail_run = [0] * 7
        self._prev: list[int] | None = None
        self._prev_t = 0.0
        self._last_logged = [-1e18] * 8
        self._fail_run = [0] * 8
        self._good = [False] * 8  # channel has read at least once

    def _report(self, ch: int, t: float, what: str) -> None:
        if t - self._last_logged[ch] >= self.log_every:
            self._last_logged[ch] = t
            c = self.counts
            if ch == LEAK_PORT:
                self.log(f"SENSOR leak_port {what} (read_failed={c.read_failed[ch]})")
                return
            self.log(f"SENSOR {SENSOR_NAMES[ch]} {what} (stuck={c.stuck[ch]} "
                     f"jumps={c.jumps[ch]} range={c.out_of_range[ch]} "
                     f"read_failed={c.read_failed[ch]})")

    def _read_failures(self, t: float, failed: int, counts: Sequence[int]) -> None:
        for ch in range(8):
            bit = LEAKS_FAILED if ch == LEAK_PORT else 1 << ch
            if not failed & bit:
                self._fail_run[ch] = 0
                self._good[ch] = True
                continue
            self._fail_run[ch] += 1
            run = self._fail_run[ch]
            if ch == LEAK_PORT:
                self.counts.read_failed[ch] += 1
                self._report(ch, t, f"read failed ({run} in a row): last good leak bits kept")
                continue
            good = self._good[ch]
            if run == (self.stuck_cycles if good else 1):  # a new episode
                self.counts.read_failed[ch] += 1
            if not good:
                self._report(ch, t, f"read failed {run} times in a row, no good count yet: "
                             f"using {counts[ch]!r}")
            elif run >= self.stuck_cycles:
                self._report(ch, t, f"read failed {run} times in a row: holding the last "
                             f"good count {counts[ch]!r}")

    def check(self, t: float, counts: Sequence[int], failed: int = 0) -> list[int]:
        """Judge one reading at loop time ``t``; returns the seven counts clamped to 0–4095
        (a backend bug must not crash the controller, which refuses out-of-range counts).
        ``failed``: the reading's failed reads (``SensorFrame.failed``: bit ``ch`` for A/D
        channel ``ch``, ``LEAKS_FAILED`` for the leak port)."""
        self._read_failures(t, failed, counts)
        out = []
        for ch, raw in enumerate(counts):
            try:
                v = int(raw)
            except (TypeError, ValueError, OverflowError):
                v = 2048 if ch >= 4 else (self._prev[ch] if self._prev else 0)
                self.counts.out_of_range[ch] += 1
                self._report(ch, t, f"unreadable value {raw!r}")
            if not 0 <= v <= 4095:
                self.counts.out_of_range[ch] += 1
                self._report(ch, t, f"count {v} outside 0..4095, clamped")
                v = min(max(v, 0), 4095)
            out.append(v)
        dt = t - self._prev_t
        for ch, v in enumerate(out):
            if v in (0, 4095):
                self._rail_run[ch] += 1
                if self._rail_run[ch] == self.stuck_cycles:
                    self.counts.stuck[ch] += 1
                    self._report(ch, t, f"stuck at {v} for {self.stuck_cycles} readings")
            else:
                self._rail_run[ch] = 0
            if self._prev is not None:
                step = abs(v - self._prev[ch])
                limit = (self.max_gauge_step + self.max_gauge_rate * max(dt, 0.0) if ch < 4
                         else self.max_gyro_step)
                if step > limit and step > 0:
                    self.counts.jumps[ch] += 1
                    self._report(ch, t, f"jumped {self._prev[ch]}->{v} in {dt:.3f}s")
        self._prev = out
        self._prev_t = t
        return out
