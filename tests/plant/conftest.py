"""Shared helpers for the plant tests (tests/plant)."""

import pytest

astro_core = pytest.importorskip("astro_core")

#: A vehicle with CG on CB, exactly neutral and no gas: nothing should move it.
BALANCED = {
    "cg_x_m": -0.05,
    "cg_y_m": 0.0,
    "cg_z_m": 0.0,
    "cb_x_m": -0.05,
    "cb_y_m": 0.0,
    "cb_z_m": 0.0,
    "net_buoyancy_n": 0.0,
    "gas_volume_l": 0.0,
}

OFF = [0] * 8


@pytest.fixture
def balanced():
    """Parameter overrides for a perfectly balanced, neutral vehicle."""
    return dict(BALANCED)


@pytest.fixture
def balanced_plant():
    return astro_core.Plant(seed=1, params=BALANCED)
