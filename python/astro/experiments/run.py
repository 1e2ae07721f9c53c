"""Run scenarios in the simulator and collect their trajectories.

A run follows the thesis's protocol (§4.0, §5.0): divers hold the vehicle for the gauge and
gyro zeroing (zero-reset with PGADJ1 level, PGADJ23 at 45° of roll, PGADJ4 port side
level), then the operator sets the panel, gains and desired angles and flies the pre-roll,
then raises take-data — which sends the (possibly new) desired angles, clearing the
integral (TX_Euler on the up-clock, WPVSECS.C) — and the recorded part begins.

Backends (backend.py): the Rust closed-loop runner when astro_core has it, or a
cycle-by-cycle loop over ``astro_core.Plant`` and ``astro_core.Controller`` that the
free-flight operator needs (its yaw stick reacts to each cycle).  Units: s, deg, ft, N.
"""

from __future__ import annotations

from astro.toml_compat import read_toml
import zlib
from collections.abc import Callable, Sequence
from pathlib import Path

from .scenarios import Programme, Scenario
from .trajectory import Trajectory

FITTED_FILE = Path(__file__).with_name("fitted_params.toml")


class RunnerUnavailable(RuntimeError):
    """astro_core lacks the plant or controller this needs (extension not built yet?)."""


def load_params(path: str | Path) -> dict[str, float]:
    """Plant overrides from a TOML file: ``[params] name = value`` or
    ``name = { value = v, source = "..." }`` (the fitted file's form, with provenance)."""
    path = Path(path)
    _, doc = read_toml(path, "parameter file")
    table = doc.get("params")
    if not isinstance(table, dict):
        raise ValueError(f"{path}: needs a [params] table")
    out = {}
    for name, v in table.items():
        if isinstance(v, dict):
            v = v.get("value")
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ValueError(f"{path}: params.{name} must be a number (or {{value = ...}})")
        out[name] = float(v)
    return out


def plant_defaults() -> dict[str, float]:
    """The plant's own default of every parameter, by name (``astro_core.plant_param_table``)."""
    from .backend import _core

    table = getattr(_core(), "plant_param_table", None)
    if table is None:
        raise RunnerUnavailable("astro_core has no plant_param_table (rebuild the extension)")
    return {row["name"]: float(row["default"]) for row in table()}


def _fitted_are_defaults(fitted: dict[str, float]) -> bool:
    """True when every value of the fitted set is the plant's default already (the plant
    took the fitted values over); False when any differs or the plant cannot be asked."""
    try:
        defaults = plant_defaults()
    except RunnerUnavailable:
        return False
    return bool(fitted) and all(defaults.get(k) == v for k, v in fitted.items())


def resolve_params(path: str | None, use_defaults: bool = False) -> tuple[dict[str, float], str]:
    """The plant overrides to fly and a note for the report saying where they came from
    (and, for the plant's defaults and the fitted set, whether those are the same numbers).
    fitted_params.toml is loaded only when it is the set to fly (no ``path``, not
    ``use_defaults``), and with ``use_defaults`` for the note, where a damaged file only
    drops the note's claim; with ``path`` it is not read."""
    if path and not use_defaults:  # the fitted file is not read: a damaged one is no matter
        return load_params(path), f"overrides from {path}"
    if use_defaults:
        try:  # only for the note: a fitted file that cannot be read is no reason to refuse
            fitted = load_params(FITTED_FILE) if FITTED_FILE.exists() else {}
        except ValueError:
            fitted = {}
        return {}, ("the plant's defaults (docs/plant.md)"
                    + (f", which are the fitted set {FITTED_FILE.name}"
                       if _fitted_are_defaults(fitted) else ""))
    fitted = load_params(FITTED_FILE) if FITTED_FILE.exists() else {}  # the set to fly
    same = _fitted_are_defaults(fitted)
    if fitted:
        return fitted, (f"the fitted set {FITTED_FILE.name} ({len(fitted)} overrides"
                        + (", each equal to the plant's default)" if same else ")"))
    return {}, "the plant's defaults (no fitted set committed)"


def select(prog: Programme, names: Sequence[str] | None) -> list[Scenario]:
    """The runs for the named scenarios/sweeps (all of them when ``names`` is None)."""
    if not names:
        return list(prog.all_runs())
    out = []
    for n in names:
        sweep = next((sw for sw in prog.sweeps if sw.name == n), None)
        out.extend(sweep.members if sweep else [prog.get(n)])
    return out


def run_seed(seed: int, name: str) -> int:
    """Each run its own stream: the user's seed mixed with the run's name (stable)."""
    return (seed * 1_000_003 + zlib.crc32(name.encode())) % 2**32


def simulate(scn: Scenario, *, seed: int = 0, params: dict[str, float] | None = None,
             profile: str = "thesis") -> Trajectory:
    """Fly one scenario and return its recorded trajectory."""
    from . import backend

    return backend.fly(scn, seed=run_seed(seed, scn.name), params=params or {}, profile=profile)


def run_many(scns: Sequence[Scenario], *, seed: int = 0, params: dict[str, float] | None = None,
             profile: str = "thesis",
             progress: Callable[[str], None] | None = None) -> dict[str, Trajectory]:
    out = {}
    for scn in scns:
        out[scn.name] = simulate(scn, seed=seed, params=params, profile=profile)
        if progress:
            progress(scn.name)
    return out
