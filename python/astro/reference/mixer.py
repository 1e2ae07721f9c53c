"""Thruster mixing and output: JetSelect, FireMotors, EngageMotors (ASTROFN1.C).

Motor order LSX, USX, LPX, UPX, LY, UY, SZ, PZ (indices 0..7); magnitudes 0..15 and a
direction byte (bit i set ⇔ motor i reversed). Table 2.1.1 gives the pairs used below.
"""

from dataclasses import dataclass

from .csem import TMAX


def strip(b: int) -> int:
    """A hand-controller byte (0..255, 0x80 centre) to a command −15..15.

    ``(b >> 3) − 16``, then negatives are moved one toward zero, so 120..135 all read 0.
    """
    s = (b >> 3) - 16
    return s + 1 if s < 0 else s


def jet_select(thc, rhc, prop, deriv, integ, depth):
    """Mix translation, depth and attitude commands into 8 magnitudes and a direction byte.

    Sums are wide integers (defect 4: the 1990 ``char`` sums could wrap past 127), then each
    motor is clipped to 15 on its own (kept: this bends the torque direction, SPEC §3).
    Returns (magnitudes as a tuple of 8 ints 0..15, signs byte).
    """
    t = [strip(v) for v in thc]
    r = [strip(v) for v in rhc]
    m = [t[0] + depth[0]] * 4 + [t[1] + depth[1]] * 2 + [t[2] + depth[2]] * 2
    roll = prop[0] + deriv[0] + integ[0] + r[0]  # +Roll: LY, PZ forward; UY, SZ reverse
    m[4] += roll
    m[7] += roll
    m[5] -= roll
    m[6] -= roll
    pitch = prop[1] + deriv[1] + integ[1] + r[1]  # +Pitch: UPX, USX forward; LPX, LSX reverse
    m[1] += pitch
    m[3] += pitch
    m[0] -= pitch
    m[2] -= pitch
    yaw = prop[2] + deriv[2] + r[2]  # +Yaw: USX, LSX forward; UPX, LPX reverse (no I term)
    m[0] += yaw
    m[1] += yaw
    m[2] -= yaw
    m[3] -= yaw
    signs = 0
    mags = []
    for i, v in enumerate(m):
        if v < 0:
            signs |= 1 << i
            v = -v
        mags.append(TMAX if v > TMAX else v)
    return tuple(mags), signs


def engage_motors(mags, signs):
    """The five port words: PORT1A UY|LY, PORT1B UPX|LPX, PORT1C USX|LSX, PORT2A PZ|SZ,
    PORT2C direction bits (defect 5: the listing wrote motormags[0] there)."""
    return (
        (mags[5] << 4) | mags[4],
        (mags[3] << 4) | mags[2],
        (mags[1] << 4) | mags[0],
        (mags[7] << 4) | mags[6],
        signs,
    )


@dataclass(frozen=True)
class Fired:
    """FireMotors result. flips = signs ^ old_signs; zero_step is None unless flips != 0."""

    mags: tuple
    signs: int
    flips: int
    zero_step: object
    ports: tuple


def fire_motors(mags, signs, old_signs) -> Fired:
    """Reverse motors only through zero: motors whose direction changed are first sent a
    zero magnitude (with the new direction bits), then the full command is sent."""
    flips = signs ^ old_signs
    zero_step = None
    if flips != 0:
        tmp = tuple(0 if flips & (1 << i) else mags[i] for i in range(8))
        zero_step = engage_motors(tmp, signs)
    return Fired(mags, signs, flips, zero_step, engage_motors(mags, signs))


def signed_motors(mags, signs):
    """Magnitudes and direction byte to signed commands −15..15."""
    return tuple(-mags[i] if signs & (1 << i) else mags[i] for i in range(8))
