"""Equivalent angle-axis error (FPropCtl, Eq. (14)-(15), Appendix C) in closed form.

Angles in radians. gammad/betad were built with PI = 3.14159 (RX_Euler), gammac/betac are
true atan2 values; the listing mixes them and so does this module.
"""

import math

from .csem import PI


def angle_axis(gammad, betad, gammac, betac, singc, cosgc):
    """Return (thetae rad, thetaed deg, k) of R_correction = R_desiredᵀ·R_current.

    Eq. (15)'s first component uses cos(βd−βc) (defect 7, as the code). The acos argument is
    clamped to [−1, 1] (defect 9). Inside the 1° window sintemp = 1.0, so k is the raw
    (r32−r23, r13−r31, r21−r12) and not a unit vector: kept from the listing (SPEC §3).
    """
    cdiffb = math.cos(betad - betac)
    cdiffg = math.cos(gammad - gammac)
    sdiffg = math.sin(gammad - gammac)
    sdiffb = math.sin(betad - betac)
    cosgd = math.cos(gammad)
    singd = math.sin(gammad)
    arg = (cdiffb * (1.0 + cdiffg) + cdiffg - 1.0) / 2.0
    arg = min(1.0, max(-1.0, arg))
    thetae = math.acos(arg)
    thetaed = thetae * 180.0 / PI
    if thetaed < 1.0 and thetaed > -1.0:
        sintemp = 1.0
    else:
        sintemp = 1.0 / (2.0 * math.sin(thetae))
    k = (
        sintemp * (-(sdiffg) * (cdiffb + 1.0)),
        sintemp * (-(sdiffb) * (cosgc + cosgd)),
        sintemp * (sdiffb * (singd + singc)),
    )
    return thetae, thetaed, k
