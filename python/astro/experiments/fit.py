"""Fit the simulator's free parameters so the thesis profile lands in the SPEC §5 bands.

    python -m astro.experiments.fit [--budget N] [--seeds 0,1] [--method es|cmaes]
                                    [--objective distance|count] [--write [--out FILE]
                                    [--force]] [--check]

Two stages, each a seeded search in normalised parameter space, over the parameters listed
in ``STAGES`` and inside the ranges given there (each inside the plant's own documented
plausible range, docs/plant.md; narrowed where the thesis says more).  Stage "sensors" fits
the §5.4 noise targets on the power-off runs; stage "dynamics" fits everything else on the
runs those targets need.  Search: a (1+1) evolution strategy (``es``, default) or a
separable CMA-ES with a population and restarts (``cmaes``).  Objective: the sum over
targets and seeds of the distance outside each band, in band widths (``distance``: linear,
so small misses still pull; "never" counts 10), or the number of targets × seeds out of
band, each plus its distance capped at one band width (``count``: what ``--check`` reports,
so one "never" does not outweigh several near misses).

``--write`` saves the result to fitted_params.toml (or ``--out FILE``) with, for every number,
its unit, range, the plant default it replaces and the targets that decided it, the command
as typed, and the header of the file it replaces (its history).  Without ``--out`` it writes
the checkout's file; an installed (not editable) package's copy is refused.  What is at the
file is checked before the search: a fitted set fit wrote is replaced, anything else only
with ``--force`` (whole), and a symbolic link, a device or pipe, or a file it cannot read
never (``replaced_text``).  ``--check`` only evaluates
the committed set and prints every target against its band (exit 1 on any miss).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import itertools
import math
import os
import shlex
import stat
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import run, scenarios
from .judge import judge
from .targets import TARGETS, runs_needed


@dataclass(frozen=True)
class Free:
    name: str
    lo: float
    hi: float
    unit: str
    log: bool = False  # search in log space (positive ranges spanning a decade or more)
    why: str = ""


SENSOR_TARGETS = ("gauge_noise", "gauge_spikes", "gauge_drift", "angle_noise", "rate_noise",
                  "rate_zero")

STAGES: dict[str, tuple[tuple[str, ...], tuple[Free, ...]]] = {
    "sensors": (SENSOR_TARGETS, (
        Free("gauge_noise_common", 0.3, 4.0, "counts", why="gauge ±5 counts (§5.4)"),
        Free("gauge_noise_indep", 0.1, 2.5, "counts", why="angle noise ±2–3° (§5.4)"),
        Free("gauge_spike_prob", 2e-4, 0.01, "1/sample", log=True, why="a few spikes (§5.4)"),
        Free("gauge_spike_counts", 15.0, 80.0, "counts", why="spikes visible above ±5"),
        Free("gauge_drift_rate", 0.05, 3.0, "counts/sqrt(min)", log=True, why="slow drift"),
        Free("gyro_noise", 1.0, 25.0, "counts", why="rate noise ±0.5–1 °/s (§5.4)"),
        Free("gyro_drift_rate", 0.2, 20.0, "counts/sqrt(min)", log=True,
             why="zero drifts between re-zeroings (§5.4)"),
    )),
    "dynamics": (tuple(t.key for t in TARGETS if t.key not in SENSOR_TARGETS), (
        Free("thrust_fwd_n", 8.0, 80.0, "N", log=True,
             why="step speed and overshoot (Fig. 5.2.2-3)"),
        Free("reverse_ratio", 0.4, 1.0, "1", why="unequal forward/reverse thrust (§2.1)"),
        Free("spinup_time_s", 0.05, 1.0, "s", log=True, why="phase lag: overshoot, limit cycles"),
        Free("inertia_xx", 8.0, 40.0, "kg m^2", why="roll step speed (Fig. 5.2.2)"),
        Free("inertia_yy", 8.0, 40.0, "kg m^2", why="pitch step speed (Fig. 5.2.3)"),
        Free("damp_lin_roll", 0.5, 60.0, "N m s/rad", log=True, why="roll decay"),
        Free("damp_lin_pitch", 0.5, 60.0, "N m s/rad", log=True, why="pitch decay"),
        Free("damp_quad_roll", 3.0, 200.0, "N m s^2/rad^2", log=True, why="roll decay"),
        Free("damp_quad_pitch", 3.0, 200.0, "N m s^2/rad^2", log=True, why="pitch decay"),
        Free("damp_quad_yaw", 3.0, 200.0, "N m s^2/rad^2", log=True, why="yaw rate (§6)"),
        # The flooded interior holds ~290 kg of water within r ~ 0.4 m: ~23 kg m^2 about the
        # roll axis if it all turned with the frame, so water_inertia (6) + slosh <= ~25.
        Free("slosh_inertia", 0.0, 19.0, "kg m^2", why="flooded frame's lagging water"),
        Free("slosh_time_s", 0.1, 4.0, "s", log=True, why="flooded frame's lagging water"),
        Free("cg_z_m", -0.01, 0.0, "m",
             why="righting moment: PD offset 3-5° (Fig. 5.1.1) needs CG only mm below CB"),
        # Trim residuals: lead and foam were set by hand so that the vehicle "stayed in any
        # given orientation" but "the balance was never perfect" (thesis §2.1).  A few mm of
        # CG offset from the CB (cb_x = -0.050 m, cb_y = 0) is a few N m on ~1.8 kN of weight,
        # the size of the PD offsets of Fig. 5.1.1.
        Free("cg_x_m", -0.056, -0.044, "m",
             why="pitch trim residual: PD pitch offset (Fig. 5.1.1b), pitch step"),
        Free("cg_y_m", -0.004, 0.004, "m", why="roll trim residual: PD roll offset (Fig. 5.1.1a)"),
        # Roll turns the octagonal tube about its own axis: the outside water adds little
        # (zero for a circular cylinder); most of the 0-30 plant range is the internal water
        # the frame drags round, which water_inertia and slosh_inertia also model.
        Free("added_inertia_x", 5.0, 30.0, "kg m^2",
             why="roll inertia: step speed, disturbance swing (Fig. 5.2.2, 5.2.7)"),
        Free("net_buoyancy_n", -15.0, 15.0, "N", why="depth hold band (§5.3)"),
        Free("gas_volume_l", 0.0, 6.0, "L", why="buoyancy change with depth (§5.3)"),
        Free("z_units_x_m", -0.2, 0.2, "m", why="heave-pitch coupling under depth hold"),
    )),
}


# The parameters of the plant's cross-parameter check (Params::check in
# crates/astro_core/src/plant/params.rs: each axis's inertia about the mass centre, the
# inertias and water_inertia less m·r² of the mass centre's offset, at least m × 0.15²).
CROSS_CHECKED = frozenset({
    "inertia_xx", "inertia_yy", "inertia_zz", "water_inertia", "mass_dry_kg",
    "water_carried_kg", "cg_x_m", "cg_y_m", "cg_z_m", "cb_x_m", "cb_y_m", "cb_z_m"})


def check_search_box(start: dict, stages=None, source: str = "the start") -> None:
    """ValueError (one line) if the search box of a stage to run holds parameter sets the
    plant refuses as a whole (its inertia check), so a fit does not fail partway: every
    corner of the stage's cross-checked free parameters, the others at ``start``. With the
    masses held (no stage frees them) the check's margin is linear in the inertias and
    concave in each CG coordinate, so its least value over the box is at a corner."""
    from .backend import check_params

    for stage, (_, frees) in STAGES.items():
        if stages and stage not in stages:
            continue
        box = [f for f in frees if f.name in CROSS_CHECKED]
        for corner in itertools.product(*((f.lo, f.hi) for f in box)):
            values = {f.name: v for f, v in zip(box, corner)}
            try:
                check_params({**start, **values})
            except ValueError as exc:
                at = ", ".join(f"{k} = {v:g}" for k, v in values.items())
                raise ValueError(
                    f"the {stage} stage's search box reaches {at} (its ranges are fit.STAGES'), "
                    f"which the plant refuses with {source}: {exc}") from None


def _encode(free, x):
    """Physical value → [0, 1] search coordinate."""
    if free.log:
        return (math.log(x) - math.log(free.lo)) / (math.log(free.hi) - math.log(free.lo))
    return (x - free.lo) / (free.hi - free.lo)


def _decode(free, u):
    u = min(1.0, max(0.0, u))
    if free.log:
        return math.exp(math.log(free.lo) + u * (math.log(free.hi) - math.log(free.lo)))
    return free.lo + u * (free.hi - free.lo)


def miss(target, value) -> float:
    """Distance outside the band in band widths (0 inside; 10 for "never"/nan)."""
    if value is None or not math.isfinite(value):
        return 10.0  # "never" (nan) or a degenerate ratio: judged a miss, as Target.holds does
    if target.holds(value):
        return 0.0
    width = (target.hi - target.lo) if math.isfinite(target.hi) else max(target.lo, 1e-9)
    d = (target.lo - value) / width if value <= target.lo else (value - target.hi) / width
    return max(d, 1e-9)  # on an open end (Target.lo_open, hi_open): out, if only just


def miss_count(target, value) -> float:
    """The "count" objective's term: 1 per target and seed out of band, plus the distance
    outside (capped at 1 band width) so that near misses still pull; 0 inside."""
    d = miss(target, value)
    return 0.0 if d == 0.0 else 1.0 + min(d, 1.0)


OBJECTIVES = {"distance": miss, "count": miss_count}


class Evaluator:
    """Runs what the given targets need, on several seeds, and scores a parameter set."""

    def __init__(self, keys, seeds, prog=None, objective: str = "distance"):
        self.keys = tuple(keys)
        self.seeds = tuple(seeds)
        self.prog = prog or scenarios.thesis()
        self.scns = [self.prog.get(n) for n in runs_needed(self.keys)]
        self.term = OBJECTIVES[objective]
        self.calls = 0

    def results(self, params, seed):
        runs = run.run_many(self.scns, seed=seed, params=params)
        return judge(runs, keys=self.keys)

    def score(self, params) -> float:
        self.calls += 1
        total = 0.0
        for s in self.seeds:
            for t, v, _ in self.results(params, s):
                total += self.term(t, v)
        return total


def _start(frees, base: dict) -> np.ndarray:
    """The start point in normalised coordinates; one outside a range (e.g. a plant default)
    is pulled to its edge."""
    return np.array([_encode(f, base.get(f.name, (f.lo + f.hi) / 2)) for f in frees]).clip(0, 1)


def _params_of(base: dict, frees, u) -> dict:
    """``base`` with the free parameters at normalised point ``u``."""
    p = dict(base)
    p.update({f.name: _decode(f, ui) for f, ui in zip(frees, u)})
    return p


def _log_best(log, evals: int, best: float, sigma: float, frees, u) -> None:
    log(f"  eval {evals}: score {best:.4f} (sigma {sigma:.3f}) "
        + " ".join(f"{f.name}={_decode(f, ui):.4g}" for f, ui in zip(frees, u)), flush=True)


def search(ev: Evaluator, frees, base: dict, budget: int, rng, log=print):
    """(1+1)-ES with the 1/5th success rule; returns (best params, best score)."""
    x = _start(frees, base)

    def params_of(u):
        return _params_of(base, frees, u)

    best = ev.score(params_of(x))
    sigma = 0.15
    log(f"  start score {best:.4f}", flush=True)
    for k in range(budget):
        if best == 0.0:
            break
        cand = (x + rng.normal(0, sigma, x.size)).clip(0, 1)
        sc = ev.score(params_of(cand))
        if sc <= best:
            x, best = cand, sc
            sigma = min(0.4, sigma * 1.5)
            _log_best(log, k + 1, best, sigma, frees, x)
        else:
            sigma *= 0.9
            if sigma < 0.02:  # collapsed: widen again around the best point (restart)
                sigma = 0.12
    return params_of(x), best


def search_pop(ev: Evaluator, frees, base: dict, budget: int, rng, log=print, lam: int = 8,
               sigma0: float = 0.12):
    """Separable CMA-ES (Ros & Hansen 2008) in the same normalised coordinates: a population
    of ``lam`` per generation, weighted recombination of the best half, per-coordinate
    variances and cumulative step-size adaptation; restarts from the best point with a fresh
    step size when the population stalls.  Returns (best params, best score).

    Less greedy than the (1+1)-ES: a population averages over the seed noise of single
    evaluations, and the recombined mean can cross ridges the 1/5th rule stalls on."""
    n = len(frees)

    def params_of(u):
        return _params_of(base, frees, u)

    mean = _start(frees, base)
    best_x, best = mean.copy(), ev.score(params_of(mean))
    log(f"  start score {best:.4f}", flush=True)
    mu = lam // 2
    w = np.log(mu + 0.5) - np.log(np.arange(1, mu + 1))
    w /= w.sum()
    mueff = 1.0 / np.sum(w ** 2)
    cs = (mueff + 2) / (n + mueff + 5)
    ds = 1 + 2 * max(0.0, math.sqrt((mueff - 1) / (n + 1)) - 1) + cs
    cc = 4 / (n + 4)
    c1 = 2 / ((n + 1.3) ** 2 + mueff) * (n + 2) / 3  # sep-CMA learning rates
    cmu = min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) ** 2 + mueff) * (n + 2) / 3)
    chi = math.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))

    def fresh():
        return sigma0, np.ones(n), np.zeros(n), np.zeros(n)

    sigma, diag, ps, pc = fresh()
    evals, gen, stall = 1, 0, 0
    while evals + lam <= budget and best > 0.0:
        gen += 1
        z = rng.normal(size=(lam, n))
        xs = (mean + sigma * np.sqrt(diag) * z).clip(0, 1)
        scores = np.array([ev.score(params_of(x)) for x in xs])
        evals += lam
        order = np.argsort(scores)
        if scores[order[0]] < best:
            best, best_x, stall = float(scores[order[0]]), xs[order[0]].copy(), 0
            _log_best(log, evals, best, sigma, frees, best_x)
        else:
            stall += 1
        # the clipped samples define the step actually taken
        y = (xs[order[:mu]] - mean) / (sigma * np.sqrt(diag))
        yw = w @ y
        mean = (mean + sigma * np.sqrt(diag) * yw).clip(0, 1)
        ps = (1 - cs) * ps + math.sqrt(cs * (2 - cs) * mueff) * yw
        hs = np.linalg.norm(ps) / math.sqrt(1 - (1 - cs) ** (2 * gen)) < (1.4 + 2 / (n + 1)) * chi
        pc = (1 - cc) * pc + hs * math.sqrt(cc * (2 - cc) * mueff) * np.sqrt(diag) * yw
        diag = ((1 - c1 - cmu) * diag + c1 * pc ** 2
                + cmu * diag * (w @ (y ** 2)))
        sigma = min(0.4, sigma * math.exp((cs / ds) * (np.linalg.norm(ps) / chi - 1)))
        if sigma * math.sqrt(diag.max()) < 0.01 or stall >= 6:  # stalled: restart at the best
            log(f"  eval {evals}: restart from the best (score {best:.4f})", flush=True)
            mean = best_x.copy()
            sigma, diag, ps, pc = fresh()
            stall = 0
    log(f"  {evals} evaluations, {gen} generations", flush=True)
    return params_of(best_x), best


METHODS = {"es": search, "cmaes": search_pop}


def fit(budget: int, seeds, start: dict, log=print, stages=None,
        method: str = "es", objective: str = "distance",
        sigma: float | None = None, source: str = "the start") -> tuple[dict, dict[str, float]]:
    check_search_box(start, stages, source)  # before any evaluation: no failure partway
    rng = np.random.default_rng(20261214)
    params = dict(start)
    scores = {}
    for stage, (keys, frees) in STAGES.items():
        if stages and stage not in stages:
            continue
        log(f"stage {stage}: {len(frees)} parameters, {len(keys)} targets")
        ev = Evaluator(keys, seeds, objective=objective)
        kw = {"sigma0": sigma} if sigma is not None and method == "cmaes" else {}
        params, scores[stage] = METHODS[method](ev, frees, params, budget, rng, log, **kw)
        log(f"stage {stage}: score {scores[stage]:.4f} after {ev.calls} evaluations")
    return params, scores


def print_table(params, seeds, out=None) -> bool:
    """Every target against its band for each seed (to ``out``: a stream, or a callable
    taking text; default the current stdout); True if all are in band."""
    from .report import table_text

    out = out or sys.stdout
    emit = out if callable(out) and not hasattr(out, "write") else out.write
    ok_all = True
    prog = scenarios.thesis()
    scns = [prog.get(n) for n in runs_needed()]
    per: dict[str, list] = {}
    for s in seeds:
        res = judge(run.run_many(scns, seed=s, params=params))
        ok_all &= all(ok for *_, ok in res)
        emit(f"seed {s}: {sum(ok for *_, ok in res)} of {len(res)} targets in band\n")
        emit(table_text(res) + "\n")
        for t, v, ok in res:
            per.setdefault(t.key, [t, [], 0])[1].append(v)
            per[t.key][2] += ok
    if len(seeds) > 1:
        emit(f"over seeds {','.join(map(str, seeds))}: target, values, in band\n")
        for key, (t, vals, n_ok) in per.items():
            emit(f"{key:<28} {' '.join(f'{v:8.3g}' for v in vals)}  band {t.band_text():<22}"
                 f" {n_ok}/{len(vals)}\n")
    return ok_all


def to_toml(params: dict, defaults: dict, seeds, scores, command: str, replaced: str = "") -> str:
    """A fitted_params.toml: the header (``command``, the fit's arguments as typed), the
    scores and the entries. ``replaced`` is the text of the file this one replaces: its
    comment block above ``[params]`` (the history of earlier fits) is kept below the new
    header, so a ``--write`` loses no provenance."""
    lines = [
        _HEADER_TEMPLATE[0],
        f"# Written by `python -m astro.experiments.fit {command}` on {_dt.date.today().isoformat()}"
        f" (seeds {','.join(map(str, seeds))}).",
        *_HEADER_TEMPLATE[1:],
        "# Scores (sum of band misses in band widths over seeds; 0 = all in band): "
        + ", ".join(f"{k} {v:.4f}" for k, v in scores.items()),
    ]
    head = replaced.partition("\n[params]\n")[0] if "\n[params]\n" in replaced else ""
    # the replaced header less the lines every written file has (this header's own), so
    # repeated writes keep each history once instead of stacking copies of the boilerplate
    own = set(_HEADER_TEMPLATE) | {KEPT_LINE}
    kept = [ln for ln in head.splitlines() if ln.startswith("#") and ln not in own]
    if kept:
        lines += [KEPT_LINE] + kept
    return "\n".join(lines + ["", "[params]"] + params_lines(params, defaults)) + "\n"


KEPT_LINE = "# The header of the file this one replaced, kept:"
_HEADER_TEMPLATE = (
    "# Plant parameters fitted so the thesis-profile controller lands in the SPEC §5 bands.",
    "# Each entry overrides the plant default of the same name (docs/plant.md) and stays",
    "# inside its plausible range; `targets` are the SPEC §5 rows that decided it.",
)


def installed_copy(path: Path) -> bool:
    """Whether ``path`` is inside an installed package (site-packages), not a source
    checkout: writing there changes what every later run flies and is lost on reinstall."""
    return any(part in ("site-packages", "dist-packages") for part in path.resolve().parts)


def params_lines(params: dict, defaults: dict) -> list[str]:
    """The entries of the ``[params]`` table, by stage: value, unit, range, the plant's
    default (``defaults``, from ``run.plant_defaults``), source and targets."""
    lines = []
    for stage, (keys, frees) in STAGES.items():
        lines.append(f"# stage {stage}")
        for f in frees:
            if f.name not in params:
                continue
            lines.append(
                f'{f.name} = {{ value = {params[f.name]:.6g}, unit = "{f.unit}", '
                f"range = [{f.lo:g}, {f.hi:g}], plant_default = {defaults.get(f.name, math.nan):g}, "
                f'source = "fit: {f.why}", targets = "{stage}: {" ".join(keys)}" }}')
    return lines


def refresh_plant_defaults(text: str, defaults: dict) -> str:
    """``text`` (a fitted_params.toml) with its entries rewritten from their values and
    today's plant ``defaults``; the comment block above ``[params]`` is kept as it is."""
    head, sep, _ = text.partition("\n[params]\n")
    if not sep:
        raise ValueError("no [params] table to refresh")
    from astro.toml_compat import tomllib

    params = {k: v["value"] if isinstance(v, dict) else v
              for k, v in tomllib.loads(text)["params"].items()}
    return head + sep + "\n".join(params_lines(params, defaults)) + "\n"


SIGMA_MAX = 1.0  # the normalised coordinates span 0..1: a first step beyond that is no step


def _sigma(s: str) -> float:
    """argparse type for --sigma: a step in normalised coordinates, 0 < S <= 1."""
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--sigma must be a number, got {s!r}") from None
    if not 0.0 < v <= SIGMA_MAX:  # also refuses nan
        raise argparse.ArgumentTypeError(
            f"--sigma must be > 0 and <= {SIGMA_MAX:g} (a step in normalised coordinates), "
            f"got {s!r}")
    return v


def _check_writable(out: Path) -> None:
    """ValueError unless --write can save to ``out``: not a directory, in a writable one."""
    from astro.station.datafile import folder_problem

    if out.is_dir():
        raise ValueError(f"--out {out} is a directory, not the file to write")
    if not out.parent.is_dir():
        raise ValueError(f"--out {out}: {out.parent} is not a directory")
    problem = folder_problem(str(out.parent))
    if problem:
        raise ValueError(f"--out {out}: {out.parent} {problem}")


_NOT_REGULAR = ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory"))


def fitted_problem(text: str) -> str:
    """Why ``text`` is not a fitted-parameter file fit writes ("" if it is one): valid TOML
    with a ``[params]`` table, and above that table the header's first line (``to_toml``)."""
    from astro.toml_compat import tomllib

    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        return f"not valid TOML: {exc}"
    if not isinstance(doc.get("params"), dict):
        return "no [params] table"
    head, sep, _ = ("\n" + text).partition("\n[params]\n")  # the line to_toml writes
    if not sep or _HEADER_TEMPLATE[0] not in head.splitlines():
        return "not the header fit writes above [params]"
    return ""


def replaced_text(out: Path, force: bool) -> str:
    """What ``--write`` replaces at ``out``, checked before any search (ValueError, one line,
    if it must not be replaced): "" for nothing there, or for a regular file that is not a
    fitted set (``fitted_problem``) with ``force``; the text of a fitted set, whose header
    ``to_toml`` keeps. A non-regular file (a symbolic link too, even a dangling one) or one
    that cannot be read is refused even with ``force``."""
    try:
        mode = os.lstat(out).st_mode
    except FileNotFoundError:
        return ""
    except OSError as exc:
        raise ValueError(f"--out {out}: cannot look at it: {exc.strerror or exc}") from None
    kind = next((what for test, what in _NOT_REGULAR if test(mode)), None)
    if kind is not None or not stat.S_ISREG(mode):
        raise ValueError(f"--out {out} is {kind or 'a special file'}, not a regular file: "
                         "fit --write replaces only a regular file (not even with --force)")
    try:
        text = out.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        problem = f"not UTF-8 text: byte {exc.start} is {exc.object[exc.start]:#04x}"
    except OSError as exc:
        raise ValueError(f"--out {out}: cannot read it ({exc.strerror or exc}), so cannot tell "
                         "whether it is a fitted set whose header to keep") from None
    else:
        problem = fitted_problem(text)
    if not problem:
        return text
    if force:
        return ""  # replaced whole: none of its lines pass for a fit's history
    raise ValueError(f"--out {out} exists and is not a fitted-parameter file fit writes "
                     f"({problem}); give --force to replace it whole")


def main(argv=None) -> int:
    from astro.cli_support import LosableOutput, at_least, tolerant_output

    say = LosableOutput()  # a lost stdout loses the table, never the fit's result file

    from .cli import _Parser, seed_value

    tolerant_output()  # the target table's en dashes on an ASCII or latin-1 stdout
    ap = _Parser(prog="python -m astro.experiments.fit", description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=at_least("--budget", 0, "evaluations per stage"), default=60,
                    help="evaluations per stage, >= 0 (default 60)")
    ap.add_argument("--seeds", default="0,1", help="plant seeds the score sums over")
    ap.add_argument("--from-defaults", action="store_true",
                    help="start from the plant defaults, not the committed fitted set")
    ap.add_argument("--stage", action="append", choices=list(STAGES),
                    help="fit only this stage (repeatable; default: all)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="start the search from this value (repeatable)")
    ap.add_argument("--method", choices=list(METHODS), default="es",
                    help="es: (1+1)-ES with the 1/5th rule (default); cmaes: separable CMA-ES "
                         "with a population of 8 and restarts")
    ap.add_argument("--objective", choices=list(OBJECTIVES), default="distance",
                    help="distance: sum of band misses in band widths, 'never' 10 (default); "
                         "count: targets x seeds out of band, each plus its distance capped at 1")
    ap.add_argument("--sigma", type=_sigma, default=None,
                    help="cmaes: initial step in normalised coordinates, 0 < S <= 1 "
                         "(default 0.12; smaller searches near the start)")
    ap.add_argument("--write", action="store_true", help="save fitted_params.toml")
    ap.add_argument("--out", default=None,
                    help="file --write saves to (default: the committed fitted set)")
    ap.add_argument("--force", action="store_true",
                    help="let --write replace an --out that is not a fitted set fit wrote "
                         "(replaced whole; never a file that is not a regular one)")
    ap.add_argument("--check", action="store_true", help="only evaluate the fitted set")
    args = ap.parse_args(argv)
    if args.sigma is not None and args.method != "cmaes":
        ap.error(f"--sigma sets the first step of --method cmaes; --method {args.method} "
                 "has no use for it")
    if args.out is not None and not args.write:
        ap.error("--out names the file --write saves to; give --write too")
    if args.force and not args.write:
        ap.error("--force lets --write replace its --out; give --write too")
    if args.check and args.write:
        ap.error("--check only evaluates the fitted set, so --write would save nothing new")
    if args.write and args.out is None and installed_copy(run.FITTED_FILE):
        ap.error(f"--write without --out would rewrite the installed package's "
                 f"{run.FITTED_FILE}; give --out FILE (or install a checkout with pip install -e .)")
    out = Path(args.out) if args.out is not None else run.FITTED_FILE
    try:
        seeds = tuple(seed_value(s.strip(), "--seeds entry") for s in args.seeds.split(","))
        again = next((s for k, s in enumerate(seeds) if s in seeds[:k]), None)
        if again is not None:  # counted twice it would pass for two seeds in band
            raise ValueError(f"--seeds entry {again} is repeated (each seed once)")
    except ValueError as exc:
        sys.stderr.write(f"{ap.prog}: error: {exc} (--seeds takes seeds separated by commas)\n")
        return 2
    try:
        start, note = run.resolve_params(None, use_defaults=args.from_defaults)
        for item in args.set:
            name, _, val = item.partition("=")
            try:
                value = float(val)
            except ValueError:
                raise ValueError(f"--set {item!r}: expected NAME=NUMBER") from None
            if not name.strip() or not math.isfinite(value):
                raise ValueError(f"--set {item!r}: expected NAME=NUMBER, a finite number")
            start[name.strip()] = value
        from .backend import check_params

        source = (f"the start ({note}"
                  + (", with" + "".join(f" --set {s}" for s in args.set) if args.set else "") + ")")
        check_params(start, source=source)  # refused by the plant: before any search or table
        if args.write:  # a search's result is not lost to a file it cannot write at the end
            _check_writable(out)
            replaced = replaced_text(out, args.force)  # nor a file it must not replace
        if args.check:
            say(f"plant parameters: {note}\n")
            ok = print_table(start, seeds, say)
            return say.status(ap.prog) or (0 if ok else 1)
        defaults = run.plant_defaults()
        params, scores = fit(args.budget, seeds, start, stages=args.stage, method=args.method,
                             objective=args.objective, sigma=args.sigma, source=source)
        ok = print_table(params, seeds, say)
        if args.write:
            from .figures import write_text_atomic

            command = " ".join(shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv))
            from astro.atomic import WriteFailed, write_failure_named

            try:
                with write_failure_named(out):
                    write_text_atomic(out, to_toml(params, defaults, seeds, scores, command,
                                                   replaced), force=True)
            except OSError as exc:  # a full disk, say: no user error (as astro-experiments)
                msg = exc if isinstance(exc, WriteFailed) else f"cannot write {out}: {exc.strerror or exc}"
                sys.stderr.write(f"{ap.prog}: error: {msg}\n")
                return 1
            say(f"wrote {out}\n")
    except (ValueError, run.RunnerUnavailable) as exc:
        sys.stderr.write(f"{ap.prog}: error: {exc}\n")
        return 2
    return say.status(ap.prog) or (0 if ok else 1)


if __name__ == "__main__":
    sys.exit(main())
