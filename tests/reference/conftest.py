"""Fixtures for the known-answer tests: both implementations, and the SPEC §2 geometry.

Every test runs against the pure-Python reference and the Rust core. Nothing is skipped:
while astro_core has no Controller yet its parameter errors, which is the honest state.
"""

import importlib
import math

import pytest

#: Gauge spacing L (SPEC §2, thesis §3.2): 31.5 in, in feet.
L_FT = 31.5 / 12.0
#: Counts per foot of depth used to synthesise gauge readings. Large on purpose so that
#: rounding to whole counts moves the angles by < 0.1° (the vehicle's is ≈ 14).
CPF = 400.0
#: Count of a gauge at the body origin's depth.
C0 = 2048.0
#: Gauge body positions, feet (SPEC §2): g1 (+L/2,−L/2,0), g2 (+L/2,+L/2,0),
#: g3 (−L/2,0,+L/2), g4 (−L/2,0,−L/2).
GAUGES = (
    (L_FT / 2, -L_FT / 2, 0.0),
    (L_FT / 2, L_FT / 2, 0.0),
    (-L_FT / 2, 0.0, L_FT / 2),
    (-L_FT / 2, 0.0, -L_FT / 2),
)


@pytest.fixture(params=["reference", "core"])
def impl(request):
    """The implementation under test: astro.reference or astro_core (same API)."""
    name = {"reference": "astro.reference", "core": "astro_core"}[request.param]
    mod = importlib.import_module(name)
    missing = [n for n in ("Controller", "step") if not hasattr(mod, n)]
    if missing:
        pytest.fail(f"{name} does not provide {missing} yet")
    return mod


def _matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rotation(roll_deg, pitch_deg):
    """R = Rz(0)·Ry(β)·Rx(γ), body to pool (SPEC §2), built from the elementary rotations."""
    g, b = math.radians(roll_deg), math.radians(pitch_deg)
    rx = [[1, 0, 0], [0, math.cos(g), -math.sin(g)], [0, math.sin(g), math.cos(g)]]
    ry = [[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]]
    return _matmul(ry, rx)


def gauge_counts(roll_deg=0.0, pitch_deg=0.0, depth_ft=0.0, bias=(0, 0, 0, 0)):
    """Raw counts of the four gauges for a pose: depth = −z_pool, count = C0 + CPF·depth."""
    r = rotation(roll_deg, pitch_deg)
    out = []
    for p, db in zip(GAUGES, bias):
        z_pool = sum(r[2][j] * p[j] for j in range(3))
        out.append(int(round(C0 + CPF * (depth_ft - z_pool))) + db)
    return out


@pytest.fixture
def counts():
    """gauge_counts(roll_deg, pitch_deg, depth_ft, bias) -> 4 raw counts."""
    return gauge_counts
