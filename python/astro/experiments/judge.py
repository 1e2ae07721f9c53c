"""How each SPEC §5 target (targets.py) is measured from the programme's runs.

``MEASURES[key](runs)`` takes the recorded trajectories by run name and returns the
target's value in its unit (``nan`` when the quantity never happened, e.g. a step that
never settles — judged a miss).  Windows are documented in targets.py.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from . import metrics as m
from .targets import BY_KEY, TARGETS, Target
from .trajectory import Trajectory

Runs = Mapping[str, Trajectory]

SETTLE_BAND_DEG = 7.5  # SPEC §5: "settles (stays within ±7.5° of 45°)"
SPIKE_FORGIVE_S = 0.8  # two 0.4 s samples: "except for an occasional spike" (§5.2)
RECOVERED_HOLD_S = 10.0  # "back within ±7.5°" = and staying so for 10 s
AFTER_S = 20.0  # s, 2× the ~10 s response: the p95-after-settling fallback, and the fixed
#                 start of the integral-11 and limit-cycle windows (targets.py: on purpose)
SPIKE_COUNTS = 12.0  # a gauge sample this far from its neighbourhood median is a spike
DEPTH_GAIN = 40  # Table 5.2.1 depth gain the §5.3 target is stated for


def _median(values) -> float:
    v = [x for x in values if np.isfinite(x)]
    return float(np.median(v)) if v else math.nan


def gauge_noise(runs: Runs) -> float:
    return _median(m.noise_band(r.gauges[:, k], 99) for r in _power_off(runs) for k in range(4))


def gauge_spikes(runs: Runs) -> float:
    n = sum(m.spike_count(r.gauges[:, k], SPIKE_COUNTS) for r in _power_off(runs) for k in range(4))
    minutes = sum(r.t[-1] - r.t[0] + (r.t[1] - r.t[0]) for r in _power_off(runs)) / 60.0
    return n / minutes


def gauge_drift(runs: Runs) -> float:
    # Scaled to 2 minutes of record so runs of other lengths compare with the band.
    return _median(abs(m.drift(r.t, r.gauges[:, k])) * 120.0 / max(r.t[-1] - r.t[0], 1e-9)
                   for r in _power_off(runs) for k in range(4))


def angle_noise(runs: Runs) -> float:
    return _median(m.noise_band(x, 99) for r in _power_off(runs) for x in (r.roll, r.pitch))


def rate_noise(runs: Runs) -> float:
    return _median(m.noise_band(r.rates_dps[:, k], 99) for r in _power_off(runs) for k in range(3))


def rate_zero(runs: Runs) -> float:
    return _median(abs(float(np.median(r.rates_dps[:, k]))) for r in _power_off(runs)
                   for k in range(3))


def _power_off(runs: Runs):
    return [runs[n] for n in BY_KEY["gauge_noise"].runs]


def _offset(run: Trajectory, axis: int) -> float:
    err = run.err_roll if axis == 0 else run.err_pitch
    return abs(m.steady_offset(run.t, err, t_from=run.t[-1] / 2))


def _settle(run: Trajectory, axis: int) -> float:
    y = run.roll if axis == 0 else run.pitch
    return m.time_to_settle(run.t, y, run.desired[axis], SETTLE_BAND_DEG, t_from=0.0,
                            tolerate_s=SPIKE_FORGIVE_S)


def _p2p_ratio(runs: Runs, key: str) -> float:
    a, b = (runs[n] for n in BY_KEY[key].runs)
    pa = m.peak_to_peak(a.t, a.roll, t_from=AFTER_S)
    pb = m.peak_to_peak(b.t, b.roll, t_from=AFTER_S)
    return pa / pb if pb > 0 else math.inf


def _p95_after_settle(run: Trajectory, axis: int) -> float:
    ts = _settle(run, axis)
    start = ts if np.isfinite(ts) else AFTER_S
    err = run.err_roll if axis == 0 else run.err_pitch
    return m.hold_band(run.t, err, t_from=start)


def _reg(name: str, axis: int) -> Callable[[Runs], float]:
    def f(runs: Runs) -> float:
        r = runs[name]
        return m.hold_band(r.t, r.err_roll if axis == 0 else r.err_pitch)
    return f


def integral_11(runs: Runs) -> float:
    hi, lo = (runs[n] for n in BY_KEY["integral_11"].runs)
    a = m.hold_band(hi.t, hi.err_pitch, t_from=AFTER_S)
    b = m.hold_band(lo.t, lo.err_pitch, t_from=AFTER_S)
    return a / b if b > 0 else math.inf


def _recovery(name: str) -> Callable[[Runs], float]:
    def f(runs: Runs) -> float:
        r = runs[name]
        return m.recovery_time(r.t, r.err_max, max(r.releases), SETTLE_BAND_DEG, SPIKE_FORGIVE_S,
                               hold_s=RECOVERED_HOLD_S)
    return f


def _yaw(r: Trajectory) -> float:
    return m.mean_abs(r.t, r.yaw_rate_pool)


def yaw_ordering(runs: Runs) -> float:
    base, a, b = (runs[n] for n in BY_KEY["yaw_rate_ordering"].runs)
    y0 = _yaw(base)
    return min(_yaw(a), _yaw(b)) / y0 if y0 > 0 else math.inf


def _depth_bands(runs: Runs) -> list[float]:
    return [m.hold_band(runs[n].t, runs[n].depth_err_ft) for n in BY_KEY["depth_hold_best"].runs]


def full_thrust_counts(gain: int = DEPTH_GAIN) -> int:
    """Smallest depth error (whole counts) at which the thesis controller's z thrusters reach
    15, found by flying the reference controller (FDepthCtl, Eq. (24)) level with depth hold
    engaged: the hold is captured at one count, then the gauges read deeper."""
    from astro.reference import Controller, step

    for dc in range(1, 4096 - 2000):
        ctl = Controller()
        ctl.set_gains(depth=(gain, gain, gain))
        ctl.set_panel(0x88)  # power + depth hold
        step(ctl, [2000] * 4, [2048] * 3)
        out = step(ctl, [2000 + dc] * 4, [2048] * 3)
        if abs(out.motors[6]) >= 15 and abs(out.motors[7]) >= 15:
            return dc
    raise RuntimeError("depth term never saturates")


def depth_full_thrust(runs: Runs) -> float:
    """Depth error (ft) at which gain 40 gives full thrust: counts over the simulated gauges'
    counts per foot (measured on the run, see run.py)."""
    return full_thrust_counts() / runs[BY_KEY["depth_full_thrust"].runs[0]].counts_per_ft


MEASURES: dict[str, Callable[[Runs], float]] = {
    "gauge_noise": gauge_noise,
    "gauge_spikes": gauge_spikes,
    "gauge_drift": gauge_drift,
    "angle_noise": angle_noise,
    "rate_noise": rate_noise,
    "rate_zero": rate_zero,
    "pd_offset_roll": lambda runs: _offset(runs["pd_roll_step"], 0),
    "pd_offset_pitch": lambda runs: _offset(runs["pd_pitch_step"], 1),
    "limit_cycle_p12": lambda runs: _p2p_ratio(runs, "limit_cycle_p12"),
    "limit_cycle_d12": lambda runs: _p2p_ratio(runs, "limit_cycle_d12"),
    "roll_step_settle": lambda runs: _settle(runs["roll_step"], 0),
    "roll_step_overshoot": lambda runs: m.peak_overshoot(runs["roll_step"].t,
                                                         runs["roll_step"].roll, 45.0, 0.0),
    "pitch_step_settle": lambda runs: _settle(runs["pitch_step"], 1),
    "pitch_step_p95": lambda runs: _p95_after_settle(runs["pitch_step"], 1),
    "reg_0_0_roll": _reg("regulation_0_0", 0),
    "reg_0_0_pitch": _reg("regulation_0_0", 1),
    "reg_45_0_roll": _reg("regulation_45_0", 0),
    "reg_45_0_pitch": _reg("regulation_45_0", 1),
    "reg_0_45_roll": _reg("regulation_0_45", 0),
    "reg_0_45_pitch": _reg("regulation_0_45", 1),
    "integral_11": integral_11,
    "roll_disturbance_recovery": _recovery("roll_disturbance"),
    "random_disturbance_recovery": _recovery("random_disturbance"),
    "yaw_rate_0_0": lambda runs: _yaw(runs["regulation_0_0"]),
    "yaw_rate_ordering": yaw_ordering,
    "depth_hold_best": lambda runs: min(_depth_bands(runs)),
    "depth_hold_worst": lambda runs: max(_depth_bands(runs)),
    "depth_full_thrust": depth_full_thrust,
}

assert set(MEASURES) == set(BY_KEY), "every target needs a measure"


def judge(runs: Runs, keys=None) -> list[tuple[Target, float, bool]]:
    """(target, value, in band) for every target whose runs are all present."""
    out = []
    for t in TARGETS:
        if keys is not None and t.key not in keys:
            continue
        if not all(n in runs for n in t.runs):
            continue
        v = float(MEASURES[t.key](runs))
        out.append((t, v, t.holds(v)))
    return out


def unjudged(runs: Runs) -> list[tuple[Target, list[str]]]:
    """(target, the runs it needs that are not in ``runs``) for every target ``judge``
    skips: what a selection of runs leaves out."""
    return [(t, [n for n in t.runs if n not in runs]) for t in TARGETS
            if not all(n in runs for n in t.runs)]
