"""The §5.4 power-off error analysis, simulated: the vehicle held still near the pool
bottom at (0°,0°), (45°,0°), (0°,45°), main power off, 1000 samples at the 0.40 s cycle.
Gauge, angle (through the thesis estimator Eq. (5)–(6), RdAtoD) and rate noise must land in
the SPEC §5 bands."""

import astro_core
import numpy as np
import pytest

from astro.reference import Controller

ATTITUDES = [(0, 0), (45, 0), (0, 45)]


def half_range(x, q=1.0):
    """Half the spread between the q-th and (100−q)-th percentiles (±x as the thesis reads
    its plots; spikes beyond it are the "occasional spikes")."""
    return (np.percentile(x, 100 - q, axis=0) - np.percentile(x, q, axis=0)) / 2


#: §5.4: "weighted down and placed at the bottom of the pool in several different
#: orientations" — as deep as set_pose allows at each (level or rolled 45° the flat rests on
#: the bottom at 10.667 ft; pitched 45° the lowest hull corner does at 10.073 ft).
DEPTH_FT = {(0, 0): 10.6, (45, 0): 10.6, (0, 45): 10.0}


def record(seed, roll, pitch):
    plant = astro_core.Plant(seed=seed, params={"net_buoyancy_n": -60.0})
    plant.set_pose(roll=roll, pitch=pitch, depth=DEPTH_FT[roll, pitch])
    plant.hold(0.0, 1e6, roll=roll, pitch=pitch)
    plant.advance([0] * 8, 30.0)
    ctl = Controller()  # power off: RdAtoD still computes γc, βc every cycle
    g, y, a = [], [], []
    for _ in range(1000):
        r = plant.step([0] * 8, 0.4)
        out = ctl.step(list(r.gauges), list(r.gyros))
        assert out.motors == (0,) * 8
        g.append(r.gauges)
        y.append(r.gyros)
        a.append((out.roll, out.pitch))
    return np.array(g, float), np.array(y, float), np.array(a)


@pytest.fixture(scope="module", params=[(s, *att) for s in (4, 5) for att in ATTITUDES],
                ids=lambda p: f"seed{p[0]}-{p[1]}-{p[2]}")
def run(request):
    return record(*request.param)


def test_gauge_noise_is_about_5_counts_with_occasional_spikes(run):
    g, _, _ = run
    dev = g - np.median(g, axis=0)
    assert np.all((half_range(dev) >= 2.5) & (half_range(dev) <= 6.5)), half_range(dev)
    assert np.abs(dev).max() > 8  # a spike somewhere in 4000 readings


def test_angle_noise_through_thesis_estimator_is_1_5_to_4_degrees(run):
    _, _, a = run
    hr = half_range(a - np.median(a, axis=0))
    assert 1.5 <= hr.mean() <= 4.0, hr


def running_median(x, n=25):
    """Median over a centred window of ``n`` samples (10 s at 0.4 s): the drifting zero."""
    pad = np.pad(x, ((n // 2, n // 2), (0, 0)), mode="edge")
    return np.median(np.lib.stride_tricks.sliding_window_view(pad, n, axis=0), axis=-1)


def test_rate_noise_is_half_to_one_degree_per_second_about_a_drifting_zero(run):
    _, y, _ = run
    # §5.4 reads ±0.5–1 °/s of noise about a zero that drifts: measure the noise about the
    # zero of the moment, and the drift as what that zero does over the record.
    zero = running_median(y)
    hr = half_range(y - zero) / 22.876
    assert np.all((hr >= 0.5) & (hr <= 1.0)), hr
    wander = (zero.max(axis=0) - zero.min(axis=0)) / 22.876
    assert np.all(wander > 0.05), wander


def test_gauge_drift_is_slow():
    g, _, _ = record(4, 0, 0)
    drift = g[-200:].mean(axis=0) - g[:200].mean(axis=0)
    assert np.abs(drift).max() < 5.0
