"""P, D and I terms (FPropCtl, FDerFdBk, FIntgrlCtl) with the listings' scales and clamps.

Each term is an integer thruster command −15..15 per axis (roll, pitch, yaw).
"""

from .csem import ESUM_LIMIT, PI, TSAMPLE, clamp15, trunc


def prop_cmd(k, thetaed, propgain):
    """P term: −(k·θe[deg])·gain/10, truncated toward zero, clamped ±15 (k: 3 floats)."""
    return tuple(clamp15(trunc(-(k[i] * thetaed) * propgain[i] / 10.0)) for i in range(3))


def deriv_cmd(gyros, rategain):
    """D term: −(gyro − 2048 counts)·gain/250, truncated, clamped ±15.

    The product is a wide integer (the 1990 16-bit int overflowed for gains ≥ 16; see
    docs/controller.md D4).
    """
    return tuple(clamp15(trunc((-(gyros[i] - 2048) * rategain[i]) / 250.0)) for i in range(3))


def integral_step(esum, gammad, betad, gammac, betac, intgain):
    """I term: esum += error[deg]·0.395 s, esum clamped ±200 deg·s, cmd = esum·gain/60.

    No wrap of the roll error at ±180° and a fixed step (both kept, SPEC §3).
    Returns (new esum as a tuple of 2 floats, command as a tuple of 2 ints).
    """
    eangle = ((gammad - gammac) * 180.0 / PI, (betad - betac) * 180.0 / PI)
    new = []
    cmd = []
    for i in range(2):
        s = esum[i] + eangle[i] * TSAMPLE
        if s >= ESUM_LIMIT:
            s = ESUM_LIMIT
        elif s <= -ESUM_LIMIT:
            s = -ESUM_LIMIT
        new.append(s)
        cmd.append(clamp15(trunc(s * intgain[i] / 60.0)))
    return tuple(new), tuple(cmd)
