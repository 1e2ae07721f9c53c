"""Flying one scenario: the zeroing, the pre-roll and the recorded run (see run.py).

This module is the only place that talks to ``astro_core.Plant`` / the controller; what a
scenario *means* is in scenarios.toml.  Times on the plant clock (s) start at 0 with the
zeroing; the record starts at ``t_rec0``.
"""

from __future__ import annotations

import math

import numpy as np

from .scenarios import PANEL_BITS, Scenario
from .trajectory import Trajectory

CENTRE = 0x80
ZERO_RESET = PANEL_BITS["zero_reset"]
PGADJ1, PGADJ4, PGADJ23 = 0x08, 0x04, 0x02  # in zero-reset mode (SPEC §3)
TAKE_DATA = PANEL_BITS["take_data"]

# §4.0 zeroing, as the divers did it: each position held ZERO_HOLD_S, the levelling bit on
# for the last ZERO_CAPTURE_S of it.  Level last, so the gyro zeros (recaptured in every
# zero-reset cycle) are taken with the vehicle still.
ZERO_POSITIONS = (((90.0, 0.0), PGADJ4), ((45.0, 0.0), PGADJ23), ((0.0, 0.0), PGADJ1))
ZERO_HOLD_S = 6.0
ZERO_CAPTURE_S = 1.2
RELEASE_HOLD_S = 3.0  # divers hold the run's start attitude, then let go as power comes on
BOTTOM_CLEARANCE_FT = 2.0  # §5.4: "weighted down and placed at the bottom of the pool"


def _core():
    try:
        import astro_core
    except ImportError as exc:  # pragma: no cover - environment problem
        from .run import RunnerUnavailable
        raise RunnerUnavailable(f"astro_core cannot be imported: {exc}") from None
    missing = [n for n in ("Plant", "Controller") if not hasattr(astro_core, n)]
    if missing:
        from .run import RunnerUnavailable
        raise RunnerUnavailable(
            f"astro_core has no {', '.join(missing)} yet (rebuild with `maturin develop --release`)")
    return astro_core


def hc_byte(level: int) -> int:
    """The hand-controller byte that JetSelect's strip reads as ``level`` (−15..15)."""
    level = max(-15, min(15, int(level)))
    return CENTRE + 8 * level if level >= 0 else CENTRE + 8 * (level - 1)


def pool_yaw_rate(roll_deg, pitch_deg, omega_dps):
    """Rotation rate about the pool vertical (°/s) from body rates [p q r]: row 3 of
    R = Rz·Ry·Rx (SPEC §2) dotted with ω."""
    g, b = math.radians(roll_deg), math.radians(pitch_deg)
    p, q, r = omega_dps
    return -math.sin(b) * p + math.cos(b) * math.sin(g) * q + math.cos(b) * math.cos(g) * r


def _wrap180(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


class _Schedule:
    """Panel byte and hold by plant time for the zeroing phase."""

    def __init__(self):
        self.zero_end = ZERO_HOLD_S * len(ZERO_POSITIONS)

    def panel(self, t: float) -> int:
        k = int(t // ZERO_HOLD_S)
        if k >= len(ZERO_POSITIONS):
            return 0
        bit = ZERO_POSITIONS[k][1] if t - k * ZERO_HOLD_S >= ZERO_HOLD_S - ZERO_CAPTURE_S else 0
        return ZERO_RESET | bit


def fly(scn: Scenario, *, seed: int, params: dict, profile: str = "thesis",
        core=None) -> Trajectory:
    """Fly ``scn`` cycle by cycle; ``core`` stands in for astro_core (tests pass a fake)."""
    core = core or _core()
    if profile != "thesis":
        raise ValueError(f"profile {profile!r} is not available")
    try:
        plant = core.Plant(seed=seed, params=dict(params) if params else None)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"plant parameters rejected: {exc}") from None
    pp = plant.params()
    counts_per_ft = float(pp["gauge_counts_per_ft"])
    depth_ft = scn.start_depth_ft
    if scn.hold is not None and scn.hold.at == "bottom":
        depth_ft = float(pp["pool_depth_ft"]) - BOTTOM_CLEARANCE_FT
    plant.set_pose(0.0, 0.0, 0.0, depth_ft, 0.0, 0.0)

    sched = _Schedule()
    for k, ((roll, pitch), _) in enumerate(ZERO_POSITIONS):
        plant.add_hold(k * ZERO_HOLD_S, ZERO_HOLD_S, roll, pitch)
    t_release = sched.zero_end + RELEASE_HOLD_S
    if scn.hold is not None:  # held for the whole run (power-off error analysis)
        plant.add_hold(sched.zero_end, 1e6, scn.hold.roll, scn.hold.pitch)
    else:
        plant.add_hold(sched.zero_end, RELEASE_HOLD_S, *scn.start_attitude)
    t_rec0 = t_release + scn.pre_roll_s
    for e in scn.events:
        plant.add_push(t_rec0 + e.t_s, e.duration_s, list(e.force_n), list(e.torque_nm),
                       e.frame == "pool")

    ctl = core.Controller()
    ctl.set_gains(p=scn.p, d=scn.d, i=scn.i, depth=scn.depth)
    dt = scn.cycle_s
    n_pre = int(round(t_rec0 / dt))
    n = scn.n_cycles
    rec = {k: [] for k in ("roll", "pitch", "gauges", "gyros", "motors", "troll", "tpitch",
                           "tdepth", "yawrate")}
    reading = plant.step([0] * 8, dt)
    truth = plant.truth()
    phase = None
    yaw0 = 0.0
    hold_counts = math.nan
    for k in range(n_pre + n):
        t = k * dt
        recording = k >= n_pre
        if t < sched.zero_end:
            panel = sched.panel(t)
        elif t < t_release:
            panel = 0
        elif not recording:
            panel = scn.panel & ~TAKE_DATA
        else:
            panel = scn.panel | TAKE_DATA
        if panel != phase:
            ctl.set_panel(panel)
            phase = panel
        if k == int(round(t_release / dt)):
            ctl.set_euler(*scn.desired_before)
        if k == n_pre:
            ctl.set_euler(*scn.desired)  # TX_Euler on the TKDATA up-clock (WPVSECS.C)
            yaw0 = truth.yaw
        thc = rhc = (CENTRE, CENTRE, CENTRE)
        tr = t - t_rec0
        if recording and scn.thc:
            row = [r for r in scn.thc if r[0] <= tr + 1e-9]
            if row:
                thc = tuple(row[-1][1:])
        w_pool = pool_yaw_rate(truth.roll, truth.pitch, truth.omega_dps)
        if recording and scn.yaw_correction is not None:
            op = scn.yaw_correction
            lv = -op.levels_per_deg * _wrap180(truth.yaw - yaw0) - op.levels_per_dps * w_pool
            lv = max(-op.max_levels, min(op.max_levels, round(lv)))
            rhc = (CENTRE, CENTRE, hc_byte(lv))
        out = ctl.step(list(reading.gauges), list(reading.gyros), thc=thc, rhc=rhc)
        if recording:
            if k == n_pre:
                hold_counts = float(ctl.hold_depth)
            rec["roll"].append(out.roll)
            rec["pitch"].append(out.pitch)
            rec["gauges"].append(out.pgauge)
            rec["gyros"].append(out.gyros)
            rec["motors"].append(out.motors)
            rec["troll"].append(truth.roll)
            rec["tpitch"].append(truth.pitch)
            rec["tdepth"].append(truth.depth)
            rec["yawrate"].append(w_pool)
        reading = plant.step(list(out.motors), dt)
        truth = plant.truth()
    a = {k: np.asarray(v, dtype=float) for k, v in rec.items()}
    return Trajectory(
        name=scn.name, t=np.arange(n) * dt, desired=tuple(map(float, scn.desired)),
        roll=a["roll"], pitch=a["pitch"], gauges=a["gauges"], gyros=a["gyros"],
        motors=a["motors"].astype(int), hold_counts=hold_counts, counts_per_ft=counts_per_ft,
        true_roll=a["troll"], true_pitch=a["tpitch"], true_depth_ft=a["tdepth"],
        yaw_rate_pool=a["yawrate"],
        releases=tuple(e.t_s + e.duration_s for e in scn.events),
    )
