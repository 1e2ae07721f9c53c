"""RdAtoD (ASTROFN2.C): zero adjusts, gyro flips, roll and pitch by Eq. (5)-(6).

Counts are 12-bit A/D values (0..4095). A gauge's count grows with its depth; with the
SPEC §2 gauge positions ``y = C·L·cosβ·sinγ``, ``x = C·L·cosβ·cosγ``, ``q = −C·L·sinβ``.
"""

import math
from dataclasses import dataclass

from .csem import PI, cdiv, trunc


@dataclass(frozen=True)
class Reading:
    """One RdAtoD result.

    pgauge: adjusted gauges (counts). gyros: adjusted, flipped gyros (counts, 2048 ≈ 0 °/s).
    gammac, betac: current roll and pitch (radians, true atan2 values).
    singc, cosgc: sin and cos of gammac, as the listing caches them.
    """

    pgauge: tuple
    gyros: tuple
    gammac: float
    betac: float
    singc: float
    cosgc: float


def adjust_gauges(adnum, pgadj):
    """Apply the zero adjusts: pgadj[0] levels 1 to 2, pgadj[1] 4 to 3, pgadj[2] 2 to 3."""
    return (
        adnum[0] + pgadj[0] + pgadj[2],
        adnum[1] + pgadj[2],
        adnum[2],
        adnum[3] - pgadj[1],
    )


def adjust_gyros(raw, gyroadj):
    """Subtract the gyro zeros (floored at 0 for a non-negative zero), flip roll and yaw.

    The flip ``-g + 0xFFF`` makes the listing's rate sense match the body axes; the final
    ``& 0xFFF`` is C's AND on a two's-complement long, which Python's ``&`` reproduces.
    """
    out = []
    for i in range(3):
        if gyroadj[i] >= 0:
            g = 0 if raw[i] <= gyroadj[i] else raw[i] - gyroadj[i]
        else:
            g = raw[i] - gyroadj[i]
        if i in (0, 2):
            g = -g + 0xFFF
        out.append(g & 0xFFF)
    return tuple(out)


def attitude(pgauge):
    """Roll and pitch (radians) from adjusted gauges: Eq. (5), Eq. (6) with the 80°–100° branch.

    Near ±90° of roll cos γ is small, so Δp12/sin γ stands in for Δp34/cos γ (Eq. (6) gives
    both); the branch test uses degrees computed with PI = 3.14159, as the listing does.
    """
    y = pgauge[0] - pgauge[1]
    x = pgauge[3] - pgauge[2]
    gammac = math.atan2(float(y), float(x))
    q = cdiv(pgauge[2] + pgauge[3], 2) - cdiv(pgauge[0] + pgauge[1], 2)
    gd = gammac * 180.0 / PI
    if (gd > 80.0 and gd < 100.0) or (gd < -80.0 and gd > -100.0):
        q2 = trunc(float(y) / math.sin(gammac))  # q2 is `long` in RdAtoD: truncates
    else:
        q2 = trunc(float(x) / math.cos(gammac))
    betac = math.atan2(float(-q), float(q2))
    return gammac, betac


def rd_atod(gauges, gyros, pgadj, gyroadj) -> Reading:
    """RdAtoD on one raw sample (gauges: 4 counts, gyros: 3 counts roll/pitch/yaw)."""
    pgauge = adjust_gauges(gauges, pgadj)
    g = adjust_gyros(gyros, gyroadj)
    gammac, betac = attitude(pgauge)
    return Reading(pgauge, g, gammac, betac, math.sin(gammac), math.cos(gammac))


def gyro_zeros(gyros_unadjusted):
    """New gyro zeros (WPVASTRO.C reset branch) from a read taken with gyroadj = 0.

    Roll and yaw were flipped by RdAtoD, so their offsets are negated back; afterwards the
    same raw rates read 2048.
    """
    adj = [g - 0x800 for g in gyros_unadjusted]
    adj[0] = -adj[0]
    adj[2] = -adj[2]
    return tuple(adj)


def gauge_zeros(panel, adnum, pgadj):
    """New gauge adjusts from raw counts; panel bits 0x08/0x04/0x02 = PGADJ1/PGADJ4/PGADJ23."""
    new = list(pgadj)
    if panel & 0x08:
        new[0] = adnum[1] - adnum[0]
    if panel & 0x04:
        new[1] = adnum[3] - adnum[2]
    if panel & 0x02:
        new[2] = adnum[2] - adnum[1]
    return tuple(new)
