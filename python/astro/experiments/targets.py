"""The SPEC §5 calibration bands as data, each with its thesis section and figure.

A target is a number measured from one or more runs of the programme (how: run.py
``MEASURES[key]``) and a band ``lo <= value <= hi`` it must land in, open at an end
(``lo_open``, ``hi_open``: ``lo < value``, ``value < hi``) where SPEC §5 says "<" or "larger".  Where SPEC §5
gives words ("same", "±5 counts") the band below is our reading of them, stated in ``note``.

Windows used throughout (s from the take-data up-clock, t = 0), as judge.py measures them:

- ``pitch_step_p95`` ("p95 error after settling"): from the run's own settle time, or from
  20 s (twice the thesis's ~10 s response) if it never settles.
- ``integral_11`` and the limit-cycle ratios (``limit_cycle_p12``, ``limit_cycle_d12``):
  from a fixed 20 s in both runs of the ratio.  This deviates on purpose from SPEC §5's
  "after settling": the runs compared are the noisy or limit-cycling ones, which by SPEC's
  own rule may never settle, and a per-run start would compare windows of different
  lengths (docs/experiments.md, "Targets and how they are measured").
- "offset" windows are the last half of the run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

INF = math.inf


@dataclass(frozen=True)
class Target:
    key: str
    test: str  # the SPEC §5 row
    figure: str  # thesis figure (or section) the band comes from
    thesis: str  # what the thesis says, in its words
    lo: float
    hi: float
    unit: str
    runs: tuple[str, ...]  # scenario/sweep-member names the measurement needs
    note: str = ""
    lo_open: bool = False  # lo itself is out of band (SPEC "larger": lo < value)
    hi_open: bool = False  # hi itself is out of band (SPEC "<": value < hi)

    def holds(self, value: float) -> bool:
        """True only for a finite value inside the band (lo and hi in it unless open);
        nan ("never") is a miss."""
        if value is None or not math.isfinite(value):
            return False
        above = self.lo < value if self.lo_open else self.lo <= value
        below = value < self.hi if self.hi_open else value <= self.hi
        return above and below

    def band_text(self) -> str:
        if self.hi == INF:
            return f"{'>' if self.lo_open else '≥'} {self.lo:g} {self.unit}".strip()
        if self.lo == 0.0:
            return f"{'<' if self.hi_open else '≤'} {self.hi:g} {self.unit}".strip()
        return f"{self.lo:g}–{self.hi:g} {self.unit}".strip()


_POWER_OFF = ("power_off_0_0", "power_off_45_0", "power_off_0_45")
_DEPTH_RUNS = (
    "regulation_0_0", "regulation_45_0", "regulation_0_45", "roll_step", "pitch_step",
    "roll_disturbance", "pitch_disturbance", "random_disturbance", "x_translation",
    "y_translation",
)

TARGETS: tuple[Target, ...] = (
    Target("gauge_noise", "gauge noise at rest, power off", "5.4.1 (§5.4)",
           "within ±5 points", 3.0, 7.0, "counts", _POWER_OFF,
           "99th percentile of |count − median| per gauge, median over gauges and runs"),
    Target("gauge_spikes", "gauge spikes at rest", "5.4.1 (§5.4)",
           "a few larger random spikes", 0.2, 6.0, "per minute", _POWER_OFF,
           "samples > 12 counts from their 9-sample median, all gauges, per minute of record"),
    Target("gauge_drift", "gauge drift at rest", "5.4.1 (§5.4)",
           "some drift ... fairly small", 0.25, 6.0, "counts/2 min", _POWER_OFF,
           "median |last-fifth median − first-fifth median| per gauge over a 120 s run"),
    Target("angle_noise", "angle noise at rest (thesis estimator)", "5.4.2 (§5.4)",
           "±2 to 3 degrees, occasional spike", 1.5, 4.0, "deg", _POWER_OFF,
           "99th percentile of |angle − median|, median over roll/pitch and runs"),
    Target("rate_noise", "rate noise at rest", "5.4.3-5.4.5 (§5.4)",
           "within ±0.5 to 1.0 degrees per second", 0.5, 1.0, "deg/s", _POWER_OFF,
           "99th percentile of |rate − median|, each axis's station formula on the stored "
           "(zero-adjusted) gyros, median over axes and runs"),
    Target("rate_zero", "gyro zero offset at rest", "5.4.3-5.4.5 (§5.4)",
           "values themselves were not zero", 0.05, 3.0, "deg/s", _POWER_OFF,
           "median over axes and runs of |median rate|, each axis's station formula on the "
           "stored gyros (zeroed at the run's zero reset, then drift)"),
    Target("pd_offset_roll", "PD only, 45° roll step, P 9 D 7", "5.1.1a",
           "offset from desired by approximately 3 to 5 degrees", 2.0, 8.0, "deg",
           ("pd_roll_step",), "|mean roll error| over the last half of the 45 s run"),
    Target("pd_offset_pitch", "PD only, 45° pitch step, P 9 D 7", "5.1.1b",
           "offset from desired by approximately 3 to 5 degrees", 2.0, 8.0, "deg",
           ("pd_pitch_step",), "|mean pitch error| over the last half of the 45 s run"),
    Target("limit_cycle_p12", "P gain 12 limit cycles", "§5.1",
           "gains (5 to 12) ... from very slight control to limit cycling", 1.5, INF, "×",
           ("pd_sweep_p_12", "pd_roll_step_final_pd"),
           "roll peak-to-peak after 20 s, P 12 D 7 over Table 5.2.1 P/D, both PD only"),
    Target("limit_cycle_d12", "D gain 12 limit cycles", "§5.1",
           "gains (5 to 12) ... from very slight control to limit cycling", 1.5, INF, "×",
           ("pd_sweep_d_12", "pd_roll_step_final_pd"),
           "roll peak-to-peak after 20 s, P 9 D 12 over Table 5.2.1 P/D, both PD only"),
    Target("roll_step_settle", "45° roll step, final gains: settle", "5.2.2",
           "response time within 10 seconds", 6.0, 14.0, "s", ("roll_step",),
           "time after which roll stays within ±7.5° of 45° (0.8 s spikes forgiven)"),
    Target("roll_step_overshoot", "45° roll step, final gains: overshoot", "5.2.2",
           "large overshoot in the roll angle (~35°)", 20.0, 50.0, "deg", ("roll_step",),
           "max(roll) − 45° after a running median of 3 (a one-sample spike is no overshoot)"),
    Target("pitch_step_settle", "45° pitch step: settle", "5.2.3",
           "a little over 10 seconds", 8.0, 16.0, "s", ("pitch_step",),
           "time after which pitch stays within ±7.5° of 45° (0.8 s spikes forgiven)"),
    Target("pitch_step_p95", "45° pitch step: error after settling", "5.2.3",
           "error oscillations closer to 7 to 10 degrees", 5.0, 12.0, "deg", ("pitch_step",),
           "p95 |pitch error| after settling"),
    Target("reg_0_0_roll", "regulation (0°,0°): roll", "5.2.4", "held within ±5°",
           2.5, 7.5, "deg", ("regulation_0_0",), "p95 |roll error|, 0.5–1.5× the ±5° band"),
    Target("reg_0_0_pitch", "regulation (0°,0°): pitch", "5.2.4", "held within ±5°",
           2.5, 7.5, "deg", ("regulation_0_0",), "p95 |pitch error|"),
    Target("reg_45_0_roll", "regulation (45°,0°): roll", "5.2.5",
           "slightly more noisy, ... within ±5 degrees", 2.5, 7.5, "deg",
           ("regulation_45_0",), "p95 |roll error|"),
    Target("reg_45_0_pitch", "regulation (45°,0°): pitch", "5.2.5", "within ±5 degrees",
           2.5, 7.5, "deg", ("regulation_45_0",), "p95 |pitch error|"),
    Target("reg_0_45_roll", "regulation (0°,45°): roll", "5.2.6",
           "roll angle range approximately ±7°", 3.5, 10.5, "deg", ("regulation_0_45",),
           "p95 |roll error|, 0.5–1.5× the ±7° band"),
    Target("reg_0_45_pitch", "regulation (0°,45°): pitch", "5.2.6",
           "pitch angle range approximately ±5 degrees", 2.5, 7.5, "deg",
           ("regulation_0_45",), "p95 |pitch error|"),
    Target("integral_11", "integral gain 11 vs 6", "5.2.1b",
           "much noisier and appeared unstable", 1.3, INF, "×",
           ("integral_sweep_pitch_11", "integral_sweep_pitch_6"),
           "p95 |pitch error| after 20 s, integral gains 11 over 6 (P 9 D 7)"),
    Target("roll_disturbance_recovery", "roll disturbance at (0°,0°)", "5.2.7",
           "returned to normal within about 5 seconds", 3.0, 8.0, "s", ("roll_disturbance",),
           "time after the diver lets go until both errors are within ±7.5° for 10 s"),
    Target("random_disturbance_recovery", "random disturbance at (0°,45°)", "5.2.9",
           "damped it out within approximately 10 seconds", 6.0, 15.0, "s",
           ("random_disturbance",),
           "time after the diver lets go until both errors are within ±7.5° for 10 s"),
    Target("yaw_rate_0_0", "yaw rate during regulation at (0°,0°)", "§6",
           "held to less than 1.0 degrees per second", 0.0, 1.0, "deg/s",
           ("regulation_0_0",), "mean |rotation rate about the pool vertical| (truth)",
           hi_open=True),  # SPEC §5: "< 1.0 °/s"
    Target("yaw_rate_ordering", "yaw rate larger at other attitudes", "§6",
           "greater when the teleoperator was in other orientations", 1.0, INF, "×",
           ("regulation_0_0", "regulation_45_0", "regulation_0_45"),
           "min(yaw rate at (45°,0°), (0°,45°)) over yaw rate at (0°,0°)",
           lo_open=True),  # SPEC §5: "larger at other attitudes", so 1× is no pass
    Target("depth_hold_best", "depth hold, all tests (best run)", "5.3.1 (§5.3)",
           "within ±0.5 feet of the desired depth most of the time", 0.3, 0.8, "ft",
           _DEPTH_RUNS, "smallest per-run p95 |gauge depth − hold depth|"),
    Target("depth_hold_worst", "depth hold, all tests (worst run)", "5.3.1 (§5.3)",
           "within ±0.5 feet of the desired depth most of the time", 0.3, 0.8, "ft",
           _DEPTH_RUNS, "largest per-run p95 |gauge depth − hold depth|"),
    Target("depth_full_thrust", "depth gain 40: full thrust", "§5.3",
           "maximum correctional thrust when the depth error is about 2 feet", 1.5, 3.0, "ft",
           ("regulation_0_0",),
           "depth error at which FDepthCtl's z command reaches 15 (gain 40, scale 75), "
           "through the simulated gauges' counts per foot"),
)

BY_KEY = {t.key: t for t in TARGETS}


def runs_needed(keys=None) -> tuple[str, ...]:
    """Names of the runs the given targets (default: all) need, in first-use order."""
    out: dict[str, None] = {}
    for t in TARGETS:
        if keys is None or t.key in keys:
            out.update(dict.fromkeys(t.runs))
    return tuple(out)
