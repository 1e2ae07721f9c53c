"""Flying one scenario on astro_core: the Rust closed-loop runner, or cycle by cycle.

This is the only module that talks to ``astro_core``; what a scenario *means* is in
scenarios.toml.  Both paths follow the plant runner's protocol (crates/astro_core/src/
plant/runner.rs, docs/plant.md): §4.0 zeroing with the divers holding the vehicle
(level + PGADJ1, 90° roll + PGADJ4, 45° roll + PGADJ23, level again for the gyro zeros),
then the vehicle is put at the scenario's start pose at rest and runner time t = 0 begins;
each cycle samples the sensors, steps the controller, and keeps the previous thruster
command on for the first ``ACTUATION_DELAY`` of the period.

Our scenario's t = 0 (take data) is runner time ``pre_roll_s``: the pre-roll flies at
``desired_before`` with the scenario's panel, then take-data goes up and the desired angles
are sent again (TX_Euler on the up-clock, WPVSECS.C: this also clears the integral).

The cycle-by-cycle path exists for the free-flight operator, whose yaw stick reacts to
each cycle (a schedule cannot); it is cross-checked against the runner in the tests.

What the vehicle stored: the gauges come back zero-adjusted from both paths (the runner's
``pgauge``); the gyros the stepped path takes from the controller's output, while the
runner returns only the raw counts, so their zeros are recovered by replaying the same
seeded zeroing cycle by cycle (:func:`zero_adjusts`, checked against the runner's own gauge
adjusts).  The replay (≈ 20 ms, half of a 165 s run through the runner) is done only when a
run's gyros are first asked for.
Units: s, deg, ft, N, N·m, m.
"""

from __future__ import annotations

import math
import re

import numpy as np

from astro.reference.gauges import adjust_gauges

from .scenarios import PANEL_BITS, Scenario
from .trajectory import Trajectory

CENTRE = 0x80
TAKE_DATA = PANEL_BITS["take_data"]
ZERO_PHASES = ((0.0, 0x18), (90.0, 0x14), (45.0, 0x12), (0.0, 0x10))  # runner.rs `zero`
ZERO_PHASE_S = 6.0
ZERO_CAPTURE_CYCLES = 3
ZERO_CHECK_DEG = 10.0  # runner.rs: a held-level vehicle shown further off is zeroed again
ZERO_ATTEMPTS = 3
ACTUATION_DELAY = 0.75  # of the period: the 1990 loop computes before FireMotors (runner.rs)
BOTTOM_CLEARANCE_FT = 2.0  # §5.4: "weighted down and placed at the bottom of the pool"
HOLD_FOREVER_S = 1.0e5
HULL_REACH_M = 0.5  # farthest hull corner from the body origin, with margin (33.5 in long)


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
    """Rotation rate about the pool vertical (°/s) from body rates [p q r]: the third row
    of R = Rz·Ry·Rx (SPEC §2) dotted with ω.  Works elementwise on arrays."""
    g, b = np.radians(roll_deg), np.radians(pitch_deg)
    w = np.asarray(omega_dps, dtype=float)
    p, q, r = w[..., 0], w[..., 1], w[..., 2]
    return -np.sin(b) * p + np.cos(b) * np.sin(g) * q + np.cos(b) * np.cos(g) * r


def _wrap180(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


def start_depth(scn: Scenario, pool_depth_ft: float) -> float:
    if scn.hold is not None and scn.hold.at == "bottom":
        return pool_depth_ft - BOTTOM_CLEARANCE_FT
    return scn.start_depth_ft


def start_attitude(scn: Scenario) -> tuple[float, float]:
    return (scn.hold.roll, scn.hold.pitch) if scn.hold is not None else scn.start_attitude


def start_x(scn: Scenario, pool_length_m: float) -> float:
    """Pool x (m) where the vehicle is zeroed and released; ValueError if the hull would
    start in a wall."""
    lim = pool_length_m / 2.0 - HULL_REACH_M
    if abs(scn.start_x) > lim:
        raise ValueError(f"scenario {scn.name!r}: start_x = {scn.start_x:g} m puts the hull in "
                         f"the end wall (|start_x| must be ≤ {lim:.2f} m in a "
                         f"{pool_length_m:g} m pool)")
    return scn.start_x


def pre_roll(scn: Scenario) -> float:
    """The pre-roll rounded to whole control cycles (s): take-data rises on a cycle."""
    return round(scn.pre_roll_s / scn.cycle_s) * scn.cycle_s


def runner_scenario(scn: Scenario, pool_depth_ft: float, params: dict | None = None,
                    pool_length_m: float = math.inf) -> dict:
    """The scenario as ``astro_core.run_closed_loop``'s dict (docs/plant.md); runner time
    t = 0 is when the divers let go after zeroing."""
    pre = pre_roll(scn)
    roll0, pitch0 = start_attitude(scn)
    return {
        # half a cycle spare so the runner's floor(duration / period) keeps the last cycle
        "duration": pre + (scn.n_cycles + 0.5) * scn.cycle_s,
        "control_period": scn.cycle_s,
        "params": dict(params or {}),
        "panel": [[0.0, scn.panel & ~TAKE_DATA], [pre, scn.panel | TAKE_DATA]],
        "euler": [[0.0, *scn.desired_before], [pre, *scn.desired]],
        "gains": [[0.0, {"p": list(scn.p), "d": list(scn.d), "i": list(scn.i),
                         "depth": list(scn.depth)}]],
        "thc": [[pre + t, x, y, z] for t, x, y, z in scn.thc] or [[0.0, CENTRE, CENTRE, CENTRE]],
        "pushes": [{"t": pre + e.t_s, "duration": e.duration_s, "force": list(e.force_n),
                    "torque": list(e.torque_nm), "frame": e.frame} for e in scn.events],
        "holds": ([{"t": 0.0, "duration": HOLD_FOREVER_S, "roll": scn.hold.roll,
                    "pitch": scn.hold.pitch}] if scn.hold is not None else []),
        "initial": {"roll": roll0, "pitch": pitch0, "yaw": scn.start_yaw,
                    "depth": start_depth(scn, pool_depth_ft), "x": start_x(scn, pool_length_m),
                    "y": 0.0},
        "zero_first": True,
    }


def _trajectory(scn: Scenario, t, est_roll, est_pitch, gyros, motors, hold_depth,
                roll, pitch, depth, omega, counts_per_ft, pgauge, theta_e=None, position=None,
                gyros_stored=None, gyro_zeros=None) -> Trajectory:
    """Cut the record (runner t ≥ pre_roll_s) out of a whole run and shift t to 0 there."""
    t = np.asarray(t, dtype=float)
    k0 = int(np.searchsorted(t, pre_roll(scn) - 1e-6))
    sl = slice(k0, k0 + scn.n_cycles)
    hold = np.asarray(hold_depth, dtype=float)
    adj = np.asarray(pgauge, dtype=float)[sl]

    def cut(a, dtype=float):
        return None if a is None else np.asarray(a, dtype)[sl]

    return Trajectory(
        name=scn.name, t=t[sl] - t[k0], desired=tuple(map(float, scn.desired)),
        roll=np.asarray(est_roll, float)[sl], pitch=np.asarray(est_pitch, float)[sl],
        gauges=adj, gyros_raw=np.asarray(gyros, np.int64)[sl],
        motors=np.asarray(motors, int)[sl],
        hold_counts=float(hold[sl][0]) if hold.size else math.nan,
        counts_per_ft=counts_per_ft,
        true_roll=np.asarray(roll, float)[sl], true_pitch=np.asarray(pitch, float)[sl],
        true_depth_ft=np.asarray(depth, float)[sl],
        yaw_rate_pool=pool_yaw_rate(np.asarray(roll)[sl], np.asarray(pitch)[sl],
                                    np.asarray(omega, float)[sl]),
        releases=tuple(e.t_s + e.duration_s for e in scn.events),
        theta_e=cut(theta_e), true_position_m=cut(position),
        gyros_stored=cut(gyros_stored, np.int64), gyro_zeros=gyro_zeros,
    )


def fly(scn: Scenario, *, seed: int, params: dict, profile: str = "thesis",
        core=None) -> Trajectory:
    """Fly ``scn``: through the Rust runner when it can, else cycle by cycle."""
    core = core or _core()
    if profile != "thesis":
        raise ValueError(f"profile {profile!r} is not available")
    if scn.yaw_correction is None and hasattr(core, "run_closed_loop"):
        return fly_runner(scn, seed=seed, params=params, core=core)
    return fly_stepped(scn, seed=seed, params=params, core=core)


# the plant's own prefix ("params: ", 'params["name"]: '): the argument of its call, not
# the user's, so the message is given without it
_PLANT_ARG_PREFIX = re.compile(r'^params(\["[^"]*"\])?: ')


def _plant(core, seed, params):
    try:
        return core.Plant(seed=seed, params=dict(params) if params else None)
    except (TypeError, ValueError) as exc:
        msg = _PLANT_ARG_PREFIX.sub("", str(exc), count=1)
        # the plant's messages name "plant parameter(s)" already; say it once
        raise ValueError(msg if "plant parameter" in msg
                         else f"plant parameters rejected: {msg}") from None


def check_params(params: dict, core=None, source: str | None = None) -> None:
    """ValueError, naming the parameter, if the plant refuses ``params`` (an unknown name, a
    value outside its range, values that together make no body): asked before anything is
    flown or written. ``source`` (e.g. "--params p.toml") starts the message: where the
    user gave them."""
    try:
        _plant(core or _core(), 0, params)
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}" if source else str(exc)) from None


def check_starts(selected, params, source=None) -> None:
    """ValueError (one line, starting with ``source``, the programme file, when given) naming
    the first run whose start the plant refuses (zeroed or released outside the pool: a
    ``start_x`` in the end wall, a ``start_depth_ft`` through the bottom), asked of the
    plant as the run would place it, before --out is made or anything is flown."""
    plant = _core().Plant(seed=0, params=dict(params) if params else None)
    pp = plant.params()
    pool_depth, pool_length = float(pp["pool_depth_ft"]), float(pp.get("pool_length_m", math.inf))
    for scn in selected:
        try:
            depth, x = start_depth(scn, pool_depth), start_x(scn, pool_length)
            roll, pitch = start_attitude(scn)
            # zeroed level (at heading 0 stepped, at its heading by the runner), released
            for r, p, yaw in ((0.0, 0.0, 0.0), (0.0, 0.0, scn.start_yaw),
                              (roll, pitch, scn.start_yaw)):
                plant.set_pose(roll=r, pitch=p, yaw=yaw, depth=depth, x=x, y=0.0)
        except ValueError as exc:
            msg = str(exc) if str(exc).startswith("scenario ") else f"scenario {scn.name!r}: {exc}"
            raise ValueError(f"{source}: {msg}" if source else msg) from None


def fly_runner(scn: Scenario, *, seed: int, params: dict, core=None) -> Trajectory:
    core = core or _core()
    pp = _plant(core, seed, params).params()
    d = runner_scenario(scn, float(pp["pool_depth_ft"]), params,
                        float(pp.get("pool_length_m", math.inf)))
    try:
        out = core.run_closed_loop(d, seed=seed)
    except ValueError as exc:
        raise ValueError(f"scenario {scn.name!r}: the runner refused it: {exc}") from None
    raw0, adj0 = tuple(int(v) for v in out["gauges"][0]), tuple(int(v) for v in out["pgauge"][0])

    def gyro_zeros() -> tuple[int, int, int]:
        pgadj, gyroadj = zero_adjusts(scn, seed=seed, params=params, core=core)
        if adjust_gauges(raw0, pgadj) != adj0:  # the replay must be the runner's zeroing
            raise RuntimeError(f"scenario {scn.name!r}: the replayed zeroing does not match "
                               f"the runner's (gauge adjusts {pgadj})")
        return gyroadj

    return _trajectory(scn, out["t"], out["est_roll"], out["est_pitch"],
                       out["gyros"], out["motors"], out["hold_depth"], out["roll"],
                       out["pitch"], out["depth"], out["omega"],
                       float(pp["gauge_counts_per_ft"]), out["pgauge"], theta_e=out["theta_e"],
                       position=out["position"], gyro_zeros=gyro_zeros)


def zero_adjusts(scn: Scenario, *, seed: int, params: dict, core=None):
    """(pgadj, gyroadj): the gauge and gyro zeros the run's §4.0 zeroing captures, by
    replaying it cycle by cycle on the same seeded plant (the runner does not return them)."""
    core = core or _core()
    plant = _plant(core, seed, params)
    ctl = core.Controller()
    _start_zeroing(scn, plant, yaw=scn.start_yaw)  # where runner.rs zeroes: `initial`'s yaw
    _zero(plant, ctl, scn.cycle_s)
    return tuple(int(v) for v in ctl.pgadj), tuple(int(v) for v in ctl.gyroadj)


def _start_zeroing(scn: Scenario, plant, yaw: float) -> float:
    """Put the plant level at heading ``yaw`` (deg), the start depth and x, for the zeroing;
    returns that depth (ft)."""
    pp = plant.params()
    depth0 = start_depth(scn, float(pp["pool_depth_ft"]))
    x0 = start_x(scn, float(pp.get("pool_length_m", math.inf)))
    plant.set_pose(roll=0.0, pitch=0.0, yaw=yaw, depth=depth0, x=x0, y=0.0)
    return depth0


def _zero(plant, ctl, dt: float) -> float:
    """runner.rs `zero`: the §4.0 procedure with the divers holding, repeated (at most
    ``ZERO_ATTEMPTS`` times) while the station shows the level-held vehicle more than
    ``ZERO_CHECK_DEG`` off level; returns its length (s)."""
    n_zero = max(1, round(ZERO_PHASE_S / dt))
    t0 = 0.0
    for _ in range(ZERO_ATTEMPTS):
        for roll, bits in ZERO_PHASES:
            plant.hold(t0, ZERO_PHASE_S, roll=roll, pitch=0.0)
            ctl.set_panel(0x00)
            shown = []  # the capture cycles' display; the last phase's is judged
            for k in range(n_zero):
                if k == n_zero - ZERO_CAPTURE_CYCLES:
                    ctl.set_panel(bits)
                reading = _sample(plant)
                out = ctl.step(list(reading.gauges), list(reading.gyros))
                if k >= n_zero - ZERO_CAPTURE_CYCLES:
                    shown.append((out.roll, out.pitch))
                _advance(plant, [0] * 8, dt)
            t0 += n_zero * dt
        if zero_is_good(shown):
            break
    ctl.set_panel(0x00)
    return t0


def zero_is_good(shown) -> bool:
    """runner.rs `zero_is_good`, mirrored for the stepped path (parity is tested). The operator's look at the display in the last, level phase of the zeroing, whose
    attitude uses the gauge adjusts just taken: (roll, pitch) pairs in degrees. A gauge spike
    in a capture sample shows as a large steady error; the median ignores a one-sample one."""
    rolls = sorted(abs(r) for r, _ in shown)
    pitches = sorted(abs(p) for _, p in shown)
    mid = len(shown) // 2
    return rolls[mid] <= ZERO_CHECK_DEG and pitches[mid] <= ZERO_CHECK_DEG


def _sample(plant):
    """Sensors now; a plant without ``sample`` is sampled by a 1 ms step with thrust off."""
    return plant.sample() if hasattr(plant, "sample") else plant.step([0] * 8, 1e-3)


def _advance(plant, motors, dt: float) -> None:
    if hasattr(plant, "advance"):
        plant.advance(list(motors), dt)
    else:
        plant.step(list(motors), dt)


def fly_stepped(scn: Scenario, *, seed: int, params: dict, core=None) -> Trajectory:
    """The runner's protocol in Python, one control cycle at a time (see module doc)."""
    core = core or _core()
    plant = _plant(core, seed, params)
    pp = plant.params()
    dt = scn.cycle_s
    ctl = core.Controller()
    # Zeroed at heading 0, then turned to the start heading.  runner.rs zeroes at the start
    # heading, where the plant's yaw-free zeroing hold turns the vehicle by tens of degrees
    # (docs/experiments.md), so the two paths agree for start_yaw = 0 only; the runner never
    # flies a run with another heading.
    depth0 = _start_zeroing(scn, plant, yaw=0.0)
    t0 = _zero(plant, ctl, dt)
    roll0, pitch0 = start_attitude(scn)
    plant.set_pose(roll=roll0, pitch=pitch0, yaw=scn.start_yaw, depth=depth0,
                   x=scn.start_x, y=0.0)
    if scn.hold is not None:
        plant.hold(t0, HOLD_FOREVER_S, roll=scn.hold.roll, pitch=scn.hold.pitch)
    pre = pre_roll(scn)
    for e in scn.events:
        plant.push(t0 + pre + e.t_s, e.duration_s, force=list(e.force_n),
                   torque=list(e.torque_nm), frame=e.frame)
    ctl.set_gains(p=scn.p, d=scn.d, i=scn.i, depth=scn.depth)
    n_pre = int(round(pre / dt))
    rec = {k: [] for k in ("t", "er", "ep", "y", "m", "h", "r", "p", "d", "w", "pg",
                           "te", "x", "ys")}
    motors = [0] * 8
    yaw0 = 0.0
    op = scn.yaw_correction
    for k in range(n_pre + scn.n_cycles):
        t = k * dt
        reading = _sample(plant)
        truth = plant.truth()
        if k == 0:
            ctl.set_euler(*scn.desired_before)
            ctl.set_panel(scn.panel & ~TAKE_DATA)
        if k == n_pre:
            ctl.set_euler(*scn.desired)
            ctl.set_panel(scn.panel | TAKE_DATA)
            yaw0 = truth.yaw
        thc = rhc = (CENTRE, CENTRE, CENTRE)
        if k >= n_pre:
            rows = [r for r in scn.thc if r[0] <= t - pre + 1e-9]
            if rows:
                thc = tuple(rows[-1][1:])
            if op is not None:
                w = float(pool_yaw_rate(truth.roll, truth.pitch, truth.omega))
                lv = -op.levels_per_deg * _wrap180(truth.yaw - yaw0) - op.levels_per_dps * w
                rhc = (CENTRE, CENTRE, hc_byte(max(-op.max_levels, min(op.max_levels, round(lv)))))
        out = ctl.step(list(reading.gauges), list(reading.gyros), thc=thc, rhc=rhc)
        for key, v in (("t", t), ("er", out.roll), ("ep", out.pitch),
                       ("y", reading.gyros), ("m", out.motors), ("h", ctl.hold_depth),
                       ("r", truth.roll), ("p", truth.pitch), ("d", truth.depth),
                       ("w", truth.omega), ("pg", out.pgauge), ("te", out.theta_e),
                       ("x", getattr(truth, "position", (math.nan,) * 3)), ("ys", out.gyros)):
            rec[key].append(v)
        _advance(plant, motors, ACTUATION_DELAY * dt)
        motors = list(out.motors)
        _advance(plant, motors, (1.0 - ACTUATION_DELAY) * dt)
    return _trajectory(scn, rec["t"], rec["er"], rec["ep"], rec["y"], rec["m"],
                       rec["h"], rec["r"], rec["p"], rec["d"], rec["w"],
                       float(pp["gauge_counts_per_ft"]), rec["pg"], theta_e=rec["te"],
                       position=rec["x"], gyros_stored=rec["ys"])
