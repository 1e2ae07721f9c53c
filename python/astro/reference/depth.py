"""Proportional depth control, FDepthCtl, Eq. (24) with scale 75.

Depth in gauge counts (grows with depth). The error is projected on the pool vertical in
body axes, zvector = (−sinβ, cosβ·sinγ, cosβ·cosγ), the third row of R (defect 6 sign).
"""

import math

from .csem import cdiv, clamp15, trunc


def mean_depth(pgauge) -> int:
    """The listing's ``long`` mean of the 4 adjusted gauges (counts, truncated toward zero)."""
    return cdiv(pgauge[0] + pgauge[1] + pgauge[2] + pgauge[3], 4)


def depth_cmd(pgauge, ddepth, betac, singc, cosgc, depthgain):
    """Depth term per translation axis (x, y, z): gain·(cdepth − ddepth)·z/75, clamped ±15.

    ddepth: hold depth (counts, integer). betac rad; singc/cosgc of the current roll.
    """
    cdepth = mean_depth(pgauge)
    zv = (-(math.sin(betac)), math.cos(betac) * singc, math.cos(betac) * cosgc)
    return tuple(
        clamp15(trunc(float(depthgain[i] * (cdepth - ddepth)) * zv[i] / 75.0))
        for i in range(3)
    )
