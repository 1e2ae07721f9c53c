"""The console scripts' entry points (pyproject.toml [project.scripts]).

Each imports its program inside the same Ctrl-C guard its ``main`` runs under: an interrupt
while the modules load (the first few tenths of a second after the command is typed, before
the program installs its own handlers) then ends the command quietly, as one while it runs
does, instead of with a traceback of the import.
"""

from __future__ import annotations

import importlib


def _start(module: str) -> int | None:
    try:
        main = importlib.import_module(module).main
    except KeyboardInterrupt:
        return 0  # nothing has started: nothing to stop or save
    return main()


def station() -> int | None:
    """astro-run: the operator station (docs/station.md)."""
    return _start("astro.station.cli")


def vehicle() -> int | None:
    """astro-vehicle: the vehicle's flight software (docs/vehicle.md)."""
    return _start("astro.vehicle.cli")


def experiments() -> int | None:
    """astro-experiments: the chapter 5 test programme (docs/experiments.md)."""
    return _start("astro.experiments.cli")


def plot() -> int | None:
    """astro-plot: plot a station data file (docs/experiments.md)."""
    return _start("astro.experiments.plot_file")
