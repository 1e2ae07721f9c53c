"""Data taking and the 1990 dump sequence (WPVASTRO.C "Data Acquisition Stuff", thesis §4.0).

While the take-data switch (TKDATA, 0x01) is on, every control cycle stores one sample of seven
12-bit values: four gauges and three gyros. The 1990 array held 1000 (``data[2000][7]`` was
declared); ours grows as needed, up to ``max_samples`` (RXCOUNT has 16 bits, so 65535 at most
can be announced; beyond that samples are dropped and counted, and the dump sends the first
65535).

On the switch's release the flight software turns main power off and starts the dump:

1. RXCOUNT with the number of samples;
2. RXSTATS with bit 0 (DUMPING) set;
3. each TXPGAUGE / TXGYROS request is answered with the next stored sample's gauges / gyros
   (two independent cursors, ``p`` and ``g``, as in ASTROMSG.C);
4. when both cursors have passed the last sample, bit 0 is cleared (RXSTATS again).

The 1990 loop ended the dump at ``p >= count + 1`` — one answer more than there were samples,
because its station asked once more after the last one; we end as soon as all are sent (SPEC
§4: "when all are sent it clears bit 0") and answer a late request with live data.
While dumping the switch panel is ignored (all off: SPEC §3.1 defect 2).
"""

from __future__ import annotations

from typing import Sequence

__all__ = ["DataTaker"]


def _clamp12(v: int) -> int:
    # Zero adjustments can carry a gauge past the 12-bit range; the wire has 12 bits.
    return 0 if v < 0 else 4095 if v > 4095 else int(v)


class DataTaker:
    """Recording buffer and dump cursors. Not thread-safe: the flight loop owns it."""

    def __init__(self, max_samples: int = 65535):
        if not 1 <= max_samples <= 65535:
            raise ValueError(f"max_samples = {max_samples!r} is outside 1..65535")
        self.max_samples = max_samples
        self.samples: list[tuple[int, ...]] = []
        self.recording = False
        self.dumping = False
        self.dropped = 0
        self.runs = 0
        self.started_at: float | None = None
        self.stopped_at: float | None = None
        self._p = 0
        self._g = 0

    @property
    def count(self) -> int:
        """Samples of the current (or last) run."""
        return len(self.samples)

    def start(self, t: float) -> None:
        """TKDATA switched on at loop time ``t``: a fresh run (``count = 0``)."""
        self.samples = []
        self.dropped = 0
        self.recording = True
        self.started_at = t
        self.runs += 1

    def record(self, gauges: Sequence[int], gyros: Sequence[int]) -> bool:
        """Store one cycle's sample; False if the buffer is full (sample dropped)."""
        if not self.recording:
            return False
        if len(self.samples) >= self.max_samples:
            self.dropped += 1
            return False
        self.samples.append(tuple(_clamp12(v) for v in (*gauges, *gyros)))
        return True

    def stop(self, t: float) -> int:
        """TKDATA released: stop recording and begin the dump; returns the count."""
        self.recording = False
        self.stopped_at = t
        self.dumping = True
        self._p = self._g = 0
        return self.count

    @property
    def duration(self) -> float:
        """Loop seconds from start to stop (the 1990 ``deltat``)."""
        if self.started_at is None or self.stopped_at is None:
            return 0.0
        return self.stopped_at - self.started_at

    def next_gauges(self) -> tuple[int, int, int, int] | None:
        """Gauges of sample ``p`` (then ``p += 1``), or None once all are sent."""
        if not self.dumping or self._p >= self.count:
            return None
        s = self.samples[self._p]
        self._p += 1
        return s[0], s[1], s[2], s[3]

    def next_gyros(self) -> tuple[int, int, int] | None:
        """Gyros of sample ``g`` (then ``g += 1``), or None once all are sent."""
        if not self.dumping or self._g >= self.count:
            return None
        s = self.samples[self._g]
        self._g += 1
        return s[4], s[5], s[6]

    @property
    def progress(self) -> tuple[int, int]:
        """``(p, g)``: gauge and gyro samples sent so far."""
        return self._p, self._g

    def finished(self) -> bool:
        """Every sample's gauges and gyros have been sent."""
        return self.dumping and self._p >= self.count and self._g >= self.count

    def end_dump(self) -> None:
        self.dumping = False
