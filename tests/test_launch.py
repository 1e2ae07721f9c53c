"""The console scripts' entry points (astro/launch.py)."""

import importlib
from pathlib import Path

import pytest

from astro import launch
from astro.toml_compat import tomllib

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"


def test_every_console_script_starts_a_program_with_a_main():
    # GIVEN the console scripts pyproject.toml installs
    scripts = tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))["project"]["scripts"]
    assert set(scripts) == {"astro-run", "astro-vehicle", "astro-experiments", "astro-plot"}
    for name, target in scripts.items():
        # THEN each names a launcher here, whose program module has a main
        mod, _, func = target.partition(":")
        assert mod == "astro.launch" and callable(getattr(launch, func)), name


@pytest.mark.parametrize("func", ["station", "vehicle", "experiments", "plot"])
def test_ctrl_c_while_a_program_loads_ends_it_quietly(func, monkeypatch, capsys):
    # GIVEN a Ctrl-C that lands while the program's modules are imported
    def interrupted(name):
        raise KeyboardInterrupt

    monkeypatch.setattr(importlib, "import_module", interrupted)
    # WHEN its launcher runs THEN it returns 0 with nothing printed (no traceback)
    assert getattr(launch, func)() == 0
    assert capsys.readouterr() == ("", "")
