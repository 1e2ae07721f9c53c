"""One recorded run: what the station's data file held, plus the simulator's truth.

Arrays are per recorded control cycle (t = 0 at the take-data up-clock).  ``gauges`` and
``gyros`` are what the vehicle stored (WPVASTRO.C ``data[count][i]`` = RdAtoD's pgauge,
``data[count][i+4]`` = its gyros): the gauges zero-adjusted, the gyros less the zeros of the
last zero reset, roll and yaw flipped, masked to 12 bits (2048 ≈ at rest since the reset);
``gyros_raw`` the A/D counts as sampled.  ``roll``/``pitch`` are the controller's gauge
estimates (deg), as the thesis's figures show them, ``theta_e`` its equivalent angle-axis
error (deg, Fig. 5.1.2).  Truth comes from the plant and is used only where the thesis had
no sensor (yaw rate about the pool vertical, §6; the position in the pool).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from astro.reference.gauges import adjust_gyros
from astro.station.state import GYRO_FORMULAS

# Station display formulas (SECSMSGS.C RX_Gyros, SPEC §2 "and its two siblings"):
# rate °/s = a + b·count, per axis (roll, pitch, yaw), applied to the stored counts.
GYRO_A = np.array([a for a, _ in GYRO_FORMULAS])
GYRO_B = np.array([b for _, b in GYRO_FORMULAS])
DEPTH_ZERO_COUNTS = 2048.0  # station calibration: mean gauge count at the surface


def stored_gyros(raw, gyro_zeros) -> np.ndarray:
    """(N, 3) stored gyro counts from raw A/D counts and the zeros a zero reset captured
    (RdAtoD's adjustment, astro.reference.gauges.adjust_gyros, row by row)."""
    raw = np.asarray(raw, dtype=np.int64).reshape(-1, 3)
    return np.array([adjust_gyros(tuple(int(v) for v in r), tuple(gyro_zeros)) for r in raw],
                    dtype=np.int64).reshape(len(raw), 3)


@dataclass
class Trajectory:
    name: str
    t: np.ndarray  # s
    desired: tuple[float, float]  # deg [roll, pitch] during the record
    roll: np.ndarray  # deg, controller estimate (gammac)
    pitch: np.ndarray  # deg, controller estimate (betac)
    gauges: np.ndarray  # (N, 4) counts, zero-adjusted (pgauge)
    gyros_raw: np.ndarray  # (N, 3) counts, as sampled
    motors: np.ndarray  # (N, 8) levels -15..15
    hold_counts: float  # FDepthCtl ddepth (mean gauge count held), counts
    counts_per_ft: float  # simulated gauges' sensitivity, counts/ft
    true_roll: np.ndarray  # deg
    true_pitch: np.ndarray  # deg
    true_depth_ft: np.ndarray  # ft, positive down
    yaw_rate_pool: np.ndarray  # deg/s about the pool vertical (truth)
    releases: tuple[float, ...] = ()  # s: when each diver push ended
    theta_e: np.ndarray | None = None  # deg, equivalent angle-axis error (0 with P off)
    true_position_m: np.ndarray | None = None  # (N, 3) m, pool frame (x along the length)
    # The stored gyros: given (the controller's output, cycle by cycle), or computed on first
    # use from ``gyros_raw`` and the zeros that ``gyro_zeros`` returns (the runner path,
    # which does not return them: backend.py replays the zeroing only when they are asked).
    gyros_stored: np.ndarray | None = None
    gyro_zeros: Callable[[], tuple[int, int, int]] | None = None
    extra: dict = field(default_factory=dict)

    @cached_property
    def gyros(self) -> np.ndarray:
        """(N, 3) gyro counts as the vehicle stored them (see the module doc)."""
        if self.gyros_stored is not None:
            return np.asarray(self.gyros_stored, dtype=np.int64).reshape(-1, 3)
        if self.gyro_zeros is None:
            raise ValueError(f"{self.name}: neither stored gyros nor their zeros are known")
        return stored_gyros(self.gyros_raw, self.gyro_zeros())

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
        """(N, 3) roll, pitch, yaw rates (°/s): each axis's station formula on the stored
        counts, as the station showed the dumped data (Figs. 5.4.3-5.4.5)."""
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
