"""Engineering units the station shows: roll, pitch [deg] and depth [ft] from uplinked gauges.

The arithmetic is the reference's (astro.reference.gauges.attitude, Eq. (5)–(6);
astro.reference.depth.mean_depth), applied to the gauges the vehicle uplinks (already
zero-adjusted on board, as TX_PGauge sends pgauge[]). Depth is the mean gauge count
converted with the [station] calibration (counts_per_foot, depth_zero_counts).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from astro.reference.depth import mean_depth
from astro.reference.gauges import attitude


def gauge_attitude(
    gauges: Sequence[int], counts_per_foot: float = 14.0, zero_counts: float = 2048.0
) -> tuple[float, float, float]:
    """Gauge counts (4, 0–4095) → roll [deg], pitch [deg], depth [ft]."""
    gamma, beta = attitude(tuple(gauges))
    depth = (mean_depth(tuple(gauges)) - zero_counts) / counts_per_foot
    return math.degrees(gamma), math.degrees(beta), depth


def attitude_fn(counts_per_foot: float, zero_counts: float) -> Callable[[Sequence[int]], tuple[float, float, float]]:
    """`gauge_attitude` with a fixed depth calibration (for datafile.write_run)."""
    return lambda g: gauge_attitude(g, counts_per_foot, zero_counts)
