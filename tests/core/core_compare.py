"""Core-versus-reference comparison of one cycle's Output (SPEC §3.2, docs/controller.md §5.1).

The reference (astro.reference) is the oracle. Everything except the P term is computed by the
same expressions in both, so it must be identical. The P term comes from two derivations (the
core reads θe and k off R_correction, the reference uses Eq. (14)–(15)), so where the
reference's value before truncation sits on a knife edge the two may legitimately differ:

- ``integer``: −(k·θe)·Kp/10 within EDGE of a non-zero integer in −15..15 (truncation or the
  ±15 clamp can then go either way: one step);
- ``window``: θe within EDGE of the 1° ``sintemp`` window edge (k switches between the raw skew
  part and a unit vector, so P may differ by more than one step);
- ``half_turn``: θe within ~6e-4° of 180° (sin θe < 1e-5), where k = skew/(2 sin θe) is
  nearly 0/0 and its rounding error (~ulp/sin θe) exceeds EDGE: a component counts when its
  −(k·θe)·Kp/10 lies within that error bound of a non-zero integer in −15..15; and always when
  sin θe ≤ 1e-15 (k's sign itself is rounding). Not in SPEC §3.2's list; counted separately
  so the report can say how often it happens.

A boundary cycle may differ in the P term, the motors, the direction bits and port words; the
next FireMotors call may then differ in its reversal bookkeeping (OldSigns), which the caller
tracks with ``Tally.signs_may_differ``.

Angles: roll, pitch, esum and θe must agree within 1e-9° everywhere (near 0° and 180° both
take θe by atan2 instead of acos, docs/controller.md §5.1). k is not compared where
sin θe < HALF_TURN_SIN outside the window (k is nearly 0/0 there); those cycles are counted as
``k_skipped``.
"""

import math
from dataclasses import dataclass, field

ANGLE_TOL = 1e-9  # degrees (SPEC §3.2)
EDGE = 1e-9  # distance from an integer / the window edge that makes a cycle a boundary case
HALF_TURN_SIN = 1e-5  # sin θe below this outside the window: the axis is 0/0 (≈ 6e-4° of 180°)
PI = 3.14159  # the listing's pi, used by both for degrees

EXACT = ("deriv", "integ", "depth", "pgauge", "gyros")
P_DEPENDENT = ("motors", "signs", "port_words")
REVERSAL = ("flips", "reversal", "zero_step_ports")


@dataclass
class Tally:
    """Counts over a comparison run."""

    cycles: int = 0
    integer: int = 0
    window: int = 0
    half_turn: int = 0
    k_skipped: int = 0  # sin θe < HALF_TURN_SIN outside the window: k not compared (0/0)
    differed: int = 0  # boundary cycles where the P term really came out different
    signs_may_differ: bool = False
    examples: list = field(default_factory=list)

    @property
    def boundary(self) -> int:
        return self.integer + self.window + self.half_turn


def p_ran(ref) -> bool:
    """FPropCtl ran this cycle (theta_e and k are reported as zeros otherwise)."""
    return ref.theta_e != 0.0 or any(v != 0.0 for v in ref.k)


def boundary_kind(ref, p_gains):
    """Which knife edge, if any, the reference's P term sits on (see module docstring)."""
    if not p_ran(ref):
        return None
    th = ref.theta_e
    if abs(th - 1.0) <= EDGE:
        return "window"
    s = math.sin(th * PI / 180.0)
    outside = th >= 1.0
    if outside and s <= 1e-15:
        return "half_turn"  # k's very sign is rounding
    # Outside the window k = skew/(2 sin θe): its error is ~ulp/sin θe, which near a half turn
    # exceeds EDGE; the edge a component must clear grows with it.
    cond = 8 * 2.0**-53 / s if outside else 0.0
    for i in range(3):
        v = -(ref.k[i] * th) * p_gains[i] / 10.0
        n = round(v)
        if n == 0 or abs(n) > 15:
            continue
        if abs(v - n) <= EDGE:
            return "integer"
        if s < HALF_TURN_SIN and abs(v - n) <= EDGE + cond * th * p_gains[i] / 10.0 * (1.0 + abs(ref.k[i])):
            return "half_turn"
    return None


def _close(a, b, tol):
    return all(abs(x - y) <= tol for x, y in zip(a, b, strict=True))


def compare(core, ref, p_gains, tally: Tally, fired: bool, where: str = ""):
    """Assert core Output == reference Output under SPEC §3.2; update tally.

    ``fired``: FireMotors ran this cycle (power on or zero-reset mode), so OldSigns is
    re-synchronised by it.
    """
    tally.cycles += 1
    ctx = f"{where}\ncore={core!r}\nref ={ref!r}"
    for name in EXACT:
        assert getattr(core, name) == getattr(ref, name), f"{name} differs {ctx}"
    assert abs(core.roll - ref.roll) <= ANGLE_TOL, f"roll {ctx}"
    assert abs(core.pitch - ref.pitch) <= ANGLE_TOL, f"pitch {ctx}"
    assert _close(core.esum, ref.esum, ANGLE_TOL), f"esum {ctx}"

    assert abs(core.theta_e - ref.theta_e) <= ANGLE_TOL, f"theta_e {ctx}"

    kind = boundary_kind(ref, p_gains)
    if kind is not None:
        setattr(tally, kind, getattr(tally, kind) + 1)
        if len(tally.examples) < 20:
            tally.examples.append((kind, where, ref.theta_e, ref.k))
        if kind == "integer":
            assert all(abs(a - b) <= 1 for a, b in zip(core.prop, ref.prop)), f"prop {ctx}"
        tally.differed += core.prop != ref.prop
        tally.signs_may_differ = True
        return kind

    # k: inside the window the raw skew part (well conditioned); outside, k = skew/(2 sin θe),
    # whose error near a half turn is the skew's ulp over sin θe. Within ~6e-4° of the half
    # turn (sin θe < HALF_TURN_SIN) k is nearly 0/0: there only prop and the motors are
    # compared, and the cycle is counted, as docs/controller.md §5.1 says.
    if p_ran(ref):
        s = math.sin(ref.theta_e * PI / 180.0)
        if ref.theta_e >= 1.0 and s < HALF_TURN_SIN:
            tally.k_skipped += 1
        else:
            s = max(s, HALF_TURN_SIN)
            ktol = 1e-9 * max(1.0, max(abs(v) for v in ref.k)) + 16 * 2.0**-53 / s
            assert _close(core.k, ref.k, ktol), f"k {ctx}"
    assert core.prop == ref.prop, f"prop {ctx}"
    for name in P_DEPENDENT:
        assert getattr(core, name) == getattr(ref, name), f"{name} differs {ctx}"
    if tally.signs_may_differ and fired:
        # the previous boundary cycle may have left a different OldSigns; this FireMotors
        # call re-synchronises it, so only its reversal bookkeeping may differ
        tally.signs_may_differ = False
    elif not tally.signs_may_differ:
        for name in REVERSAL:
            assert getattr(core, name) == getattr(ref, name), f"{name} differs {ctx}"
    return None


def compare_state(core_ctl, ref_ctl, where=""):
    """Controller state attributes agree."""
    assert core_ctl.panel == ref_ctl.panel, where
    assert core_ctl.gains == ref_ctl.gains, where
    assert core_ctl.hold_depth == ref_ctl.hold_depth, where
    assert core_ctl.pgadj == ref_ctl.pgadj, where
    assert core_ctl.gyroadj == ref_ctl.gyroadj, where
    assert _close(core_ctl.esum, ref_ctl.esum, ANGLE_TOL), where
