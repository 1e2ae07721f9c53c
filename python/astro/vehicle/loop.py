"""Fixed-rate loop timing: a scaled clock, a cycle scheduler and its own statistics.

The 1990 loop ran as fast as the 8088 could (0.40 s a cycle, measured, thesis §4.0); ours is
scheduled on absolute deadlines ``t0 + n·period`` so it neither drifts nor bursts: a cycle that
starts more than one period late skips the missed slots (counted) instead of running them
back-to-back. Between cycles the loop hands the time to an ``idle(timeout)`` callable, which
for the vehicle services the link, so messages are handled as they arrive, not once a cycle.

Time scale K: loop time ("simulated seconds") runs K× faster than the wall clock, so a 0.40 s
period takes 0.40/K real seconds and the simulator is stepped 0.40 s each cycle. All durations
in configuration (period, link timeout) are loop time.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from dataclasses import dataclass
from typing import Callable

__all__ = ["ScaledClock", "LoopStats", "StatsReport", "FixedRateLoop"]

_EPS = 1e-9  # s


class ScaledClock:
    """Loop time in seconds since ``start()``: wall time × ``scale``.

    ``monotonic`` and ``sleep`` are injectable so tests can drive a fake wall clock.
    """

    def __init__(self, scale: float = 1.0, monotonic: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep):
        if not (isinstance(scale, (int, float)) and math.isfinite(scale) and scale > 0):
            raise ValueError(f"time scale = {scale!r} must be a number > 0")
        self.scale = float(scale)
        self._mono = monotonic
        self._sleep = sleep
        self._t0 = monotonic()

    def start(self) -> None:
        self._t0 = self._mono()

    def now(self) -> float:
        """Loop time (s)."""
        return (self._mono() - self._t0) * self.scale

    def wall(self) -> float:
        """Wall seconds since start."""
        return self._mono() - self._t0

    def to_wall(self, dt: float) -> float:
        """Wall seconds that ``dt`` loop seconds take."""
        return dt / self.scale

    def sleep(self, dt: float) -> None:
        """Sleep ``dt`` loop seconds."""
        if dt > 0:
            self._sleep(dt / self.scale)


@dataclass(frozen=True)
class StatsReport:
    """Loop timing statistics. Periods are loop seconds; lateness and work are wall ms."""

    cycles: int
    nominal_period: float  # s (loop time)
    mean_period: float  # s
    std_period: float  # s
    min_period: float  # s
    max_period: float  # s
    mean_late_ms: float  # wall ms a cycle started after its deadline
    p99_late_ms: float
    max_late_ms: float
    mean_work_ms: float  # wall ms spent in a cycle
    max_work_ms: float
    skipped: int  # deadlines missed by more than a period (cycles not run)

    def line(self) -> str:
        """One plain log line."""
        return (f"cycles={self.cycles} period={self.mean_period:.6f}s "
                f"(nominal {self.nominal_period:.6f}, std {self.std_period * 1e3:.3f}ms, "
                f"min {self.min_period:.6f}, max {self.max_period:.6f}) "
                f"late_ms mean={self.mean_late_ms:.3f} p99={self.p99_late_ms:.3f} "
                f"max={self.max_late_ms:.3f} work_ms mean={self.mean_work_ms:.3f} "
                f"max={self.max_work_ms:.3f} skipped={self.skipped}")


class LoopStats:
    """Running period/jitter statistics (Welford for the period; the last ``window`` start
    lateness values for the percentile)."""

    def __init__(self, nominal_period: float, window: int = 4096):
        self.nominal = nominal_period
        self.cycles = 0
        self.skipped = 0
        self._last_start: float | None = None
        self._n = 0
        self._mean = 0.0
        self._m2 = 0.0
        self._min = math.inf
        self._max = 0.0
        self._late: deque[float] = deque(maxlen=window)
        self._late_sum = 0.0
        self._late_max = 0.0
        self._work_sum = 0.0
        self._work_max = 0.0
        self._lock = threading.Lock()

    def record(self, start: float, late_wall: float, work_wall: float) -> None:
        """One cycle: its start (loop s), how late it started and how long it took (wall s)."""
        with self._lock:
            self.cycles += 1
            if self._last_start is not None:
                p = start - self._last_start
                self._n += 1
                d = p - self._mean
                self._mean += d / self._n
                self._m2 += d * (p - self._mean)
                self._min = min(self._min, p)
                self._max = max(self._max, p)
            self._last_start = start
            self._late.append(late_wall)
            self._late_sum += late_wall
            self._late_max = max(self._late_max, late_wall)
            self._work_sum += work_wall
            self._work_max = max(self._work_max, work_wall)

    def report(self) -> StatsReport:
        with self._lock:
            late = sorted(self._late)
            p99 = late[min(len(late) - 1, int(0.99 * len(late)))] if late else 0.0
            n = max(self.cycles, 1)
            return StatsReport(
                cycles=self.cycles, nominal_period=self.nominal,
                mean_period=self._mean if self._n else 0.0,
                std_period=math.sqrt(self._m2 / (self._n - 1)) if self._n > 1 else 0.0,
                min_period=self._min if self._n else 0.0, max_period=self._max,
                mean_late_ms=1e3 * self._late_sum / n, p99_late_ms=1e3 * p99,
                max_late_ms=1e3 * self._late_max,
                mean_work_ms=1e3 * self._work_sum / n, max_work_ms=1e3 * self._work_max,
                skipped=self.skipped)


class FixedRateLoop:
    """Run ``cycle(t)`` every ``period`` loop seconds until :meth:`stop`.

    ``idle(timeout_wall)`` is called with the wall seconds left before the next deadline (or
    before ``wake_at()``, an optional earlier loop time at which ``on_wake(t)`` must run, used
    by the link watchdog); it must return within about that time. With no ``idle`` the loop
    sleeps. ``on_pass()``, if given, runs at the top of every pass (before each cycle and
    each wait): where work flagged by a signal handler is done, from the loop's own thread.
    """

    def __init__(self, period: float, clock: ScaledClock, cycle: Callable[[float], None],
                 idle: Callable[[float], None] | None = None,
                 wake_at: Callable[[], float | None] | None = None,
                 on_wake: Callable[[float], None] | None = None,
                 on_pass: Callable[[], None] | None = None):
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period = {period!r} must be > 0 s")
        self.period = period
        self.clock = clock
        self.cycle = cycle
        self.idle = idle
        self.wake_at = wake_at
        self.on_wake = on_wake
        self.on_pass = on_pass
        self.stats = LoopStats(period)
        self._stop = threading.Event()

    def stop(self) -> None:
        self._stop.set()

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    def run(self, max_cycles: int | None = None, duration: float | None = None) -> None:
        """Run until :meth:`stop` (or ``max_cycles`` cycles, or ``duration`` loop seconds).

        With ``duration`` S the cycles that start before S run (t0, t0 + period, ... < t0 + S)
        and the loop returns at t0 + S: it does not sleep on to the next deadline.
        """
        clock = self.clock
        t0 = clock.now()
        end = None if duration is None else t0 + duration
        n = 0  # index of the next deadline, t0 + n·period
        done = 0
        while not self._stop.is_set():
            if self.on_pass is not None:
                self.on_pass()  # may stop the loop: then no cycle or wait after it
                if self._stop.is_set():
                    return
            deadline = t0 + n * self.period
            now = clock.now()
            if end is not None and now >= end - _EPS:
                return
            if end is not None and deadline >= end - _EPS:
                deadline = end  # no cycle starts at or after the end: wait for the end only
            elif now >= deadline - _EPS:  # a sleep may end a rounding error short of it
                late = max(0.0, now - deadline)
                if late >= self.period:  # missed whole slots: skip them, do not burst
                    missed = int(late // self.period)
                    self.stats.skipped += missed
                    n += missed
                    deadline = t0 + n * self.period
                w0 = clock.wall()
                self.cycle(now)
                self.stats.record(now, clock.to_wall(max(0.0, now - deadline)), clock.wall() - w0)
                n += 1
                done += 1
                if max_cycles is not None and done >= max_cycles:
                    return
                continue
            target = deadline
            wake = self.wake_at() if self.wake_at else None
            if wake is not None and wake <= now + _EPS and self.on_wake:
                self.on_wake(now)
                wake = self.wake_at() if self.wake_at else None
            if wake is not None and now < wake < target:
                target = wake
            timeout = clock.to_wall(max(0.0, target - now))
            if self.idle is not None:
                self.idle(timeout)
            else:
                clock.sleep(target - now)
