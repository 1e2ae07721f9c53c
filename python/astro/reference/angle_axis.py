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
    # (r32 - r23, r13 - r31, r21 - r12) of R_correction = 2 sin(thetae) k, Appendix C
    skew = (
        -(sdiffg) * (cdiffb + 1.0),
        -(sdiffb) * (cosgc + cosgd),
        sdiffb * (singd + singc),
    )
    thetae = theta_of(arg, skew)
    thetaed = thetae * 180.0 / PI
    if thetaed < 1.0 and thetaed > -1.0:
        sintemp = 1.0
    else:
        sintemp = 1.0 / (2.0 * math.sin(thetae))
    k = tuple(sintemp * v for v in skew)
    return thetae, thetaed, k


def theta_of(arg, skew):
    """thetae (rad): the listing's acos(arg), except within 0.06 deg of 0 or 180 deg.

    There (sin thetae < 1e-3) acos's slope 1/sin(thetae) turns the last bit of arg into up to
    ~1e-8 deg, more than SPEC §3.2's 1e-9 deg between two derivations of arg, so thetae is
    atan2(|skew|/2, arg), exact to an ulp at any angle (the core does the same).
    """
    if (1.0 - arg) * (1.0 + arg) <= 1e-6:
        return math.atan2(0.5 * math.sqrt(skew[0] ** 2 + skew[1] ** 2 + skew[2] ** 2), arg)
    return math.acos(arg)
