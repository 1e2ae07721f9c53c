"""One recorded run: what the station's data file held, plus the simulator's truth.

Arrays are per recorded control cycle (t = 0 at the take-data up-clock).  ``gauges`` are
the zero-adjusted gauge counts the vehicle stored (WPVASTRO.C ``data[count][]``, RdAtoD's
pgauge); ``gyros`` the raw gyro counts as sampled; ``roll``/``pitch`` the controller's gauge
estimates (deg), as the thesis's figures show them.  Truth comes from the plant and is used only where the
thesis had no sensor (yaw rate about the pool vertical, §6).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Station display formulas (WPVSECS.C / SPEC §2): rate °/s = a + b·count per axis.
GYRO_B = 0.043714
GYRO_A = -89.668
DEPTH_ZERO_COUNTS = 2048.0  # station calibration: mean gauge count at the surface


@dataclass
class Trajectory:
    name: str
    t: np.ndarray  # s
    desired: tuple[float, float]  # deg [roll, pitch] during the record
    roll: np.ndarray  # deg, controller estimate (gammac)
    pitch: np.ndarray  # deg, controller estimate (betac)
    gauges: np.ndarray  # (N, 4) counts, zero-adjusted (pgauge)
    gyros: np.ndarray  # (N, 3) counts, raw
    motors: np.ndarray  # (N, 8) levels -15..15
    hold_counts: float  # FDepthCtl ddepth (mean gauge count held), counts
    counts_per_ft: float  # simulated gauges' sensitivity, counts/ft
    true_roll: np.ndarray  # deg
    true_pitch: np.ndarray  # deg
    true_depth_ft: np.ndarray  # ft, positive down
    yaw_rate_pool: np.ndarray  # deg/s about the pool vertical (truth)
    releases: tuple[float, ...] = ()  # s: when each diver push ended
    extra: dict = field(default_factory=dict)

    @property
    def err_roll(self) -> np.ndarray:
        return self.roll - self.desired[0]

    @property
    def err_pitch(self) -> np.ndarray:
        return self.pitch - self.desired[1]

    @property
    def err_max(self) -> np.ndarray:
        """Larger of |roll error| and |pitch error| per sample (deg)."""
        return np.maximum(np.abs(self.err_roll), np.abs(self.err_pitch))

    @property
    def rates_dps(self) -> np.ndarray:
        """(N, 3) roll, pitch, yaw rates (°/s) by the station's display formulas."""
        return GYRO_A + GYRO_B * self.gyros.astype(float)

    @property
    def depth_ft(self) -> np.ndarray:
        """Mean gauge depth (ft), as Fig. 5.3.1 plots it, with the station's calibration
        (2048 counts at the surface, docs/station.md)."""
        return (self.gauges.mean(axis=1) - DEPTH_ZERO_COUNTS) / self.counts_per_ft

    @property
    def hold_ft(self) -> float:
        """The held depth (ft) on the same scale as :attr:`depth_ft`."""
        return (self.hold_counts - DEPTH_ZERO_COUNTS) / self.counts_per_ft

    @property
    def depth_err_ft(self) -> np.ndarray:
        """Mean gauge count minus the held count, in ft (positive: deeper than held)."""
        return (self.gauges.mean(axis=1) - self.hold_counts) / self.counts_per_ft
