"""DIR/report.md: the simulated chapter 5 beside the thesis's figures, and one table.

The table has one row per SPEC §5 target: test, thesis figure, what the thesis says, the
band, the simulated thesis-profile value and whether it is in the band.  Then one section
per run with its PNG (figures.py) and its own numbers.  Nothing is overwritten unless
``force`` (then the replaced report's figures this one does not show are removed, if that
report is this tool's and they are PNGs this tool writes: see ``write``); every file is
written atomically, after removing a stale temporary of it that a killed run left, and a
file that cannot be written is named (astro.atomic.WriteFailed: ``_save``).
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable, Collection, Mapping, Sequence
from pathlib import Path

import numpy as np

from astro.atomic import remove_stale_temps, taken, write_failure_named

from . import metrics as m
from .figures import (DEPTH_BAND_FT, attitude_figure, error_angle_figure, save_png,
                      sensor_figure, write_text_atomic)
from .scenarios import Programme, Scenario, figure_label, thesis
from .targets import Target
from .trajectory import Trajectory

import matplotlib.pyplot as plt  # noqa: E402  (figures.py selected the Agg backend)


def _fmt(v: float) -> str:
    if v is None or not math.isfinite(v):
        return "never" if v is not None and math.isnan(v) else "∞"
    return f"{v:.3g}"


def run_summary(scn: Scenario, r: Trajectory) -> dict[str, float]:
    """The per-run numbers the report lists (deg, s, ft, °/s)."""
    out = {
        "p95 |roll error| (deg)": m.hold_band(r.t, r.err_roll),
        "p95 |pitch error| (deg)": m.hold_band(r.t, r.err_pitch),
    }
    if scn.depth_hold:
        out["p95 |depth error| (ft)"] = m.hold_band(r.t, r.depth_err_ft)
    out["mean |yaw rate about pool vertical| (°/s)"] = m.mean_abs(r.t, r.yaw_rate_pool)
    for axis, name in ((0, "roll"), (1, "pitch")):
        if scn.desired[axis] != scn.desired_before[axis]:
            y = r.roll if axis == 0 else r.pitch
            out[f"{name}: time to ±5° (s)"] = m.time_to_reach(r.t, y, scn.desired[axis], 5.0, 0.0)
            out[f"{name}: settles within ±7.5° (s)"] = m.time_to_settle(
                r.t, y, scn.desired[axis], 7.5, 0.0, tolerate_s=0.8)
            out[f"{name}: peak overshoot (deg)"] = m.peak_overshoot(
                r.t, y, scn.desired[axis], scn.desired_before[axis])
            out[f"{name}: offset, last half (deg)"] = m.steady_offset(
                r.t, r.err_roll if axis == 0 else r.err_pitch, t_from=r.t[-1] / 2)
            osc = m.limit_cycle(r.t, y, t_from=20.0)
            out[f"{name}: sustained oscillation after 20 s (1 = yes)"] = float(osc.sustained)
            out[f"{name}: peak-to-peak after 20 s (deg)"] = m.peak_to_peak(r.t, y, t_from=20.0)
    if scn.error_figure and r.theta_e is not None:
        # Fig. 5.1.2: "The magnitude of these error angles varied from 3 to 20 degrees"
        out["error angle φe, mean over the last half (deg)"] = m.steady_offset(
            r.t, r.theta_e, t_from=r.t[-1] / 2)
    if not scn.powered:
        # §5.4's error analysis: the sensors themselves (Figs. 5.4.1, 5.4.3–5.4.5)
        for k in range(4):
            out[f"gauge {k + 1} noise, p99 |x − median| (counts)"] = m.noise_band(r.gauges[:, k], 99)
        for k, name in enumerate(("roll", "pitch", "yaw")):
            out[f"{name} rate noise, p99 |x − median| (°/s)"] = m.noise_band(r.rates_dps[:, k], 99)
    if r.releases:
        out["back within ±7.5° (for 10 s) after release (s)"] = m.recovery_time(
            r.t, r.err_max, max(r.releases), 7.5, 0.8, hold_s=10.0)
        if scn.depth_hold:
            # the depth disturbances (Figs. 5.3.2–5.3.4): each push judged from its release
            # until the next push starts
            starts = [e.t_s for e in scn.events] + [np.inf]
            for n, (rel, end) in enumerate(zip(r.releases, starts[1:]), 1):
                w = r.t < end
                tt, e = r.t[w], r.depth_err_ft[w]
                out[f"push {n}: peak |depth error| after release (ft)"] = m.hold_band(
                    tt, e, t_from=rel, q=100.0)
                out[f"push {n}: back within ±0.5 ft (for 10 s) after release (s)"] = (
                    m.recovery_time(tt, e, rel, DEPTH_BAND_FT, 0.8, hold_s=10.0))
    return out


def _save(path: Path, save: Callable[[], Path]) -> Path:
    """Write one of the report's files with ``save()``: first remove the stale temporaries
    of ``path`` a killed run left (older than astro.atomic.STALE_TEMP_AGE_S, so a concurrent
    writer's is kept); an OSError writing it becomes astro.atomic.WriteFailed naming it."""
    remove_stale_temps(path)
    with write_failure_named(path):
        return save()


def _figure(scn: Scenario, r: Trajectory, path: Path, force: bool) -> Path:
    fig = attitude_figure(
        r.t, r.roll, r.pitch, scn.desired,
        f"{figure_label(scn.figure)} (simulated): {scn.title}",
        depth_ft=r.depth_ft if scn.powered else None,
        hold_ft=r.hold_ft if scn.depth_hold else None)
    return _save(path, lambda: save_png(fig, path, force=force))


def _whole_sweeps(prog: Programme, names: Collection[str]):
    """The sweeps all of whose members are among the runs ``names``."""
    return [sw for sw in prog.sweeps if all(mm.name in names for mm in sw.members)]


def _sections(prog: Programme, names: Collection[str]) -> list[Scenario]:
    """The runs that get their own section, in programme order: a sweep member only when
    run without the rest of its sweep (a whole sweep is the sweeps figure)."""
    whole = {mm.name for sw in _whole_sweeps(prog, names) for mm in sw.members}
    return [scn for scn in prog.all_runs() if scn.name in names and scn.name not in whole]


SWEEPS_PNG = "sweeps.png"


def _png(scn: Scenario, what: str = "") -> str:
    """A run's figure file name: its attitude figure, or ``what`` ("sensors", "error")."""
    return f"{scn.name}_{what}.png" if what else f"{scn.name}.png"


def planned_files(prog: Programme, names: Collection[str]) -> list[str]:
    """Every file, relative to --out, a report on the runs ``names`` may write: report.md,
    then figures/: the sweeps figure, each section's attitude figure, a power-off run's
    sensors and a run with an error figure's error angle (drawn when the run recorded φe)."""
    figs = [SWEEPS_PNG] if _whole_sweeps(prog, names) else []
    for scn in _sections(prog, names):
        figs.append(_png(scn))
        if not scn.powered:
            figs.append(_png(scn, "sensors"))
        if scn.error_figure:
            figs.append(_png(scn, "error"))
    return ["report.md"] + [f"figures/{f}" for f in figs]


def check_free(out_dir: str | Path, prog: Programme, names: Collection[str],
               force: bool = False) -> None:
    """ValueError (one line) naming the first file the report would write that is a
    directory, or that exists when not ``force``: checked before anything is flown."""
    out = Path(out_dir)
    for rel in planned_files(prog, names):
        path = out / rel
        if path.is_dir():
            raise ValueError(f"{path} is a directory, not a file the report can write")
        if taken(str(path)) and not force:  # a dangling symlink too (astro.atomic.taken)
            raise ValueError(f"{path} exists (use --force to replace it)")


_FIGURE_LINK = re.compile(r"\]\(figures/([^)/\\]+)\)")

TITLE = "# ASTRO chapter 5 test programme, simulated"
# The line every report.md this tool writes carries (an HTML comment: not rendered), so
# that --force knows the report it replaces, and the figures that report shows, are ours.
MARKER = "<!-- written by astro-experiments (python/astro/experiments/report.py) -->"


def programme_title(source) -> str:
    """report.md's first line for a programme that is not the thesis's (a user's file)."""
    return f"# ASTRO test programme {Path(source).name}, simulated (not the thesis programme)"


def programme_line(prog: Programme) -> str:
    """The report's line naming the programme file flown: its path and the first 12 hex
    digits of its SHA-256; for another file than the thesis programme's, that it is not
    that one and what that means for the targets."""
    path = os.path.abspath(prog.source)
    builtin = thesis()
    if prog.is_thesis:
        same = "" if Path(path) == Path(os.path.abspath(builtin.source)) else (
            ", the same bytes as the built-in one")
        return f"Programme: the thesis programme, `{path}` (sha256 {prog.sha256[:12]}{same})."
    return (f"Programme: `{path}` (sha256 {prog.sha256[:12]}), a user's programme, **not** the "
            f"thesis programme (`{builtin.source.name}`, sha256 {builtin.sha256[:12]}): a SPEC §5 "
            "target is judged only when the file defines each run it needs as the thesis "
            "programme does.")


def is_ours(text: str) -> bool:
    """True when ``text`` is a report.md this tool wrote: it carries MARKER, or (a report
    from before the marker) it starts with TITLE and has the "Controller profile **" line
    that follows it."""
    lines = text.splitlines()
    if MARKER in lines:
        return True
    return bool(lines) and lines[0] == TITLE and any(
        ln.startswith("Controller profile **") for ln in lines[1:5])


def own_figures(prog: Programme) -> set[str]:
    """Every figure name (in figures/) a report on some selection of ``prog`` may write:
    planned_files for each run alone (its section's PNGs) and for all runs (sweeps.png)."""
    names = [scn.name for scn in prog.all_runs()]
    files = set(planned_files(prog, names))
    for n in names:
        files.update(planned_files(prog, [n]))
    return {f.removeprefix("figures/") for f in files
            if f.startswith("figures/") and f.endswith(".png")}


def _named_figures(report: Path) -> tuple[list[str], bool]:
    """The figure files an earlier report.md shows (its ``](figures/NAME)`` links), and
    whether that report is one this tool wrote (is_ours)."""
    try:
        text = report.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return [], False
    return list(dict.fromkeys(_FIGURE_LINK.findall(text))), is_ours(text)


def _replaced(prog: Programme, figdir: Path, old: list[str], ours: bool,
              written: Collection[str]) -> tuple[list[str], list[str]]:
    """The old report's figures the new one does not write, split into those to remove
    (a PNG name own_figures lists, a file, and the old report is_ours) and those kept."""
    # a report of the thesis programme replaced by one of a user's file: its figures too
    mine = (own_figures(prog) | own_figures(thesis())) if ours else set()
    left = [n for n in old if n not in written and os.path.lexists(figdir / n)]
    stale = [n for n in left if n in mine and n.endswith(".png") and (figdir / n).is_file()]
    return stale, [n for n in left if n not in stale]


def _sweep_figure(prog: Programme, runs: Mapping[str, Trajectory], path: Path, force: bool):
    sweeps = _whole_sweeps(prog, runs)
    if not sweeps:
        return None
    fig, axes = plt.subplots(1, len(sweeps), figsize=(3.2 * len(sweeps), 3.0), squeeze=False)
    for ax, sw in zip(axes[0], sweeps):
        axis = 0 if sw.members[0].desired[0] else 1
        p2p = [m.peak_to_peak(runs[mm.name].t, (runs[mm.name].roll, runs[mm.name].pitch)[axis],
                              t_from=20.0) for mm in sw.members]
        p95 = [m.hold_band(runs[mm.name].t, (runs[mm.name].err_roll, runs[mm.name].err_pitch)[axis],
                           t_from=20.0) for mm in sw.members]
        ax.plot(sw.values, p2p, "o-", color="k", label="peak-to-peak")
        ax.plot(sw.values, p95, "s--", color="tab:blue", label="p95 |error|")
        ax.set_xlabel(f"{sw.gain.upper()} gain")
        ax.set_ylabel("degrees after 20 s")
        ax.set_title(f"{sw.name} ({figure_label(sw.figure)})", fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(path, lambda: save_png(fig, path, force=force))


def write(out_dir: str | Path, prog: Programme, runs: Mapping[str, Trajectory],
          results: Sequence[tuple[Target, float, bool]], *, profile: str, seed: int,
          params_note: str, force: bool = False, runtime_s: float | None = None,
          skipped: Sequence[tuple[Target, Sequence[str]]] = ()) -> Path:
    """Write report.md and figures/ into ``out_dir``; returns the report's path.

    ``skipped``: the targets left unjudged and the runs each lacks (judge.unjudged), listed
    under the table.  Replacing a report (``force``), the figures the old report.md showed
    and this one does not are removed once the new report is written, and the new report
    names them; only those, and of them only PNG names this tool writes for some run of
    ``prog`` (own_figures), and only when the old report.md is this tool's (is_ours).  Any
    other file the old report showed is kept and the new report lists it as kept."""
    out = Path(out_dir)
    report = out / "report.md"
    if taken(str(report)) and not force:
        raise FileExistsError(f"{report} exists (use --force to replace it)")
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    old_figures, old_ours = _named_figures(report) if report.is_file() else ([], False)

    passed = sum(ok for _, _, ok in results)
    own = not prog.is_thesis  # a user's programme
    flown = [scn for scn in prog.all_runs() if scn.name in runs]
    cycles = sorted({scn.cycle_s for scn in flown}) or [thesis().scenarios[0].cycle_s]
    cycle = (f"{cycles[0]:.2f} s cycle" if len(cycles) == 1
             else "cycles of " + ", ".join(f"{c:g}" for c in cycles) + " s")
    lines = [
        programme_title(prog.source) if own else TITLE,
        MARKER,
        "",
        f"Controller profile **{profile}**, plant seed {seed}, {cycle}; plant parameters: "
        f"{params_note}.  Thesis: W. M. Power, MIT 1990, chapter 5"
        + (".  Figures are labelled as the programme file labels them."
           if own else " (figures cited by number)."),
    ]
    if runtime_s is not None:
        lines.append(f"The {len(runs)} runs took {runtime_s:.1f} s of simulation (figures and "
                     "this report not included).")
    if prog.source is not None:
        lines += ["", programme_line(prog)]
    lines += [
        "",
        f"## Targets (SPEC §5): {passed} of {len(results)} in band",
        "",
        "| test | thesis figure | thesis | band | simulated (" + profile + ") | in band |",
        "|---|---|---|---|---|---|",
    ]
    for t, v, ok in results:
        lines.append(f"| {t.test} | {t.figure} | {t.thesis} | {t.band_text()} | "
                     f"{_fmt(v)} {t.unit} | {'yes' if ok else '**no**'} |")
    if skipped:
        why = ("their runs were not in this selection, or not defined in the programme file "
               "as the thesis programme defines them." if own
               else "their runs were not in this selection.")
        lines += ["", f"Not judged here ({len(skipped)} targets): {why}", ""]
        lines += [f"- `{t.key}` ({t.test}): needs {', '.join(f'`{n}`' for n in need)}"
                  for t, need in skipped]
    lines += ["", "How each value is measured:", ""]
    lines += [f"- `{t.key}`: {t.note}" for t, _, _ in results]

    written: list[str] = []
    sweep_png = _sweep_figure(prog, runs, figdir / SWEEPS_PNG, force)
    if sweep_png:
        written.append(sweep_png.name)
        where = ", ".join(dict.fromkeys(figure_label(sw.figure)
                                        for sw in _whole_sweeps(prog, runs)))
        lines += ["", f"## Gain sweeps ({where})", "",
                  f"![gain sweeps](figures/{sweep_png.name})", ""]

    lines += ["", "## Runs", ""]
    for scn in _sections(prog, runs):
        r = runs[scn.name]
        png = _figure(scn, r, figdir / _png(scn), force)
        sensors = error = None
        if not scn.powered:
            label = figure_label(scn.sensor_figure or scn.figure)
            fig = sensor_figure(r.t, r.gauges, r.rates_dps, f"{label} (simulated): {scn.title}")
            path = figdir / _png(scn, "sensors")
            sensors = _save(path, lambda: save_png(fig, path, force=force))
        if scn.error_figure and r.theta_e is not None:
            fig = error_angle_figure(
                r.t, r.theta_e, f"{figure_label(scn.error_figure)} (simulated): {scn.title}",
                "Error Angle φe (equivalent angle-axis)")
            path = figdir / _png(scn, "error")
            error = _save(path, lambda: save_png(fig, path, force=force))
        written += [p.name for p in (png, sensors, error) if p is not None]
        figs = figure_label(scn.figure) + "".join(
            f", {what} {figure_label(f)}" for what, f in (
                ("depth", scn.depth_figure), ("sensors", scn.sensor_figure),
                ("error angle", scn.error_figure)) if f)
        lines += [f"### {scn.title} ({figs})", "",
                  f"`{scn.name}`: {scn.record_s:g} s recorded after {scn.pre_roll_s:g} s of "
                  f"pre-roll; desired ({scn.desired[0]}°, {scn.desired[1]}°); gains P "
                  f"{'/'.join(map(str, scn.p))} D {'/'.join(map(str, scn.d))} I "
                  f"{'/'.join(map(str, scn.i))} depth {'/'.join(map(str, scn.depth))}; "
                  f"panel 0x{scn.panel:02X}.", "",
                  f"![{scn.name}](figures/{png.name})", ""]
        if sensors is not None:
            lines += [f"![{scn.name} sensors](figures/{sensors.name})", ""]
        if error is not None:
            lines += [f"![{scn.name} error angle](figures/{error.name})", ""]
        lines += [f"- {k}: {_fmt(v)}" for k, v in run_summary(scn, r).items()]
        lines.append("")
    # An earlier report's figures this one does not show would pass for this run's: removed,
    # but only PNGs this tool could have written, named by a report this tool wrote; any
    # other file the old report showed is left alone and listed as kept.
    stale, kept = _replaced(prog, figdir, old_figures, old_ours, written)
    if stale or kept:
        lines += ["## Figures of the replaced report", ""]
        if stale:
            lines += ["This report replaced an earlier one here; its figures that this report "
                      "does not show were removed: " + ", ".join(f"`{n}`" for n in stale) + ".",
                      ""]
        if kept:
            why = ("they are not figures this tool writes" if old_ours
                   else "the replaced report.md is not one this tool wrote")
            lines += ["Files in figures/ that the replaced report showed and this one does "
                      f"not were kept, not removed ({why}): "
                      + ", ".join(f"`{n}`" for n in kept) + ".", ""]
    text = "\n".join(lines) + "\n"
    _save(report, lambda: write_text_atomic(report, text, force=force))
    for n in stale:
        try:
            (figdir / n).unlink()
        except FileNotFoundError:
            pass
    return report


def table_text(results: Sequence[tuple[Target, float, bool]],
               skipped: Sequence[tuple[Target, Sequence[str]]] = ()) -> str:
    """The targets as plain text lines (value against band), for the terminal; then one
    line per target left unjudged (``skipped``, judge.unjudged) with the runs it lacks."""
    w = max((len(t.key) for t, _ in [*((t, 0) for t, _, _ in results), *skipped]), default=10)
    rows = [f"{t.key:<{w}}  {_fmt(v):>8} {t.unit:<12} band {t.band_text():<22} "
            f"{'ok' if ok else 'MISS'}" for t, v, ok in results]
    rows += [f"{t.key:<{w}}  not judged: needs {', '.join(need)}" for t, need in skipped]
    return "\n".join(rows)


__all__ = ["write", "table_text", "run_summary"]
