"""Metrics on synthetic signals whose answers are known in closed form."""

import math

import numpy as np
import pytest

from astro.experiments import metrics as m

DT = 0.4


def times(duration, dt=DT):
    return np.arange(0.0, duration + 1e-9, dt)


def second_order_step(t, target=45.0, zeta=0.3, wn=0.8):
    """Unit-step response of an underdamped 2nd-order system scaled to ``target``."""
    wd = wn * math.sqrt(1 - zeta**2)
    phi = math.acos(zeta)
    return target * (1 - np.exp(-zeta * wn * t) * np.sin(wd * t + phi) / math.sqrt(1 - zeta**2))


def test_hold_band_is_p95_of_abs_error():
    # GIVEN an error that is uniformly spread over -10..10 (1001 samples)
    t = np.arange(1001.0)
    err = np.linspace(-10, 10, 1001)
    # THEN p95 |e| is 9.5
    assert m.hold_band(t, err) == pytest.approx(9.5, abs=0.02)
    # AND the window excludes what lies before t_from (only the positive half remains)
    assert m.hold_band(t, err, t_from=500) == pytest.approx(9.5, abs=0.03)
    assert m.hold_band(t, err, t_from=900) == pytest.approx(10 - 0.05 * 2, abs=0.05)


def test_peak_overshoot_of_second_order_step_matches_closed_form():
    # GIVEN a 45° step through an underdamped 2nd-order response, zeta 0.3
    t = times(60, dt=0.01)
    y = second_order_step(t, 45.0, zeta=0.3)
    # THEN overshoot = 45·exp(-π ζ / sqrt(1-ζ²))
    expected = 45.0 * math.exp(-math.pi * 0.3 / math.sqrt(1 - 0.09))
    assert m.peak_overshoot(t, y, 45.0, 0.0) == pytest.approx(expected, rel=1e-3)
    # AND a step downwards is measured the other way
    assert m.peak_overshoot(t, -y, -45.0, 0.0) == pytest.approx(expected, rel=1e-3)
    # AND a monotone approach has no overshoot
    assert m.peak_overshoot(t, 45 * (1 - np.exp(-t)), 45.0, 0.0) == 0.0


def test_time_to_reach_and_settle_for_first_order_step():
    # GIVEN y = 45(1 - e^{-t/τ}), τ = 2 s, sampled finely
    t = times(40, dt=0.001)
    y = 45 * (1 - np.exp(-t / 2.0))
    # THEN it enters ±5° at t = τ ln(45/5) and never leaves
    expected = 2.0 * math.log(9.0)
    assert m.time_to_reach(t, y, 45.0, 5.0) == pytest.approx(expected, abs=2e-3)
    assert m.time_to_settle(t, y, 45.0, 5.0) == pytest.approx(expected, abs=2e-3)


def test_settle_waits_for_the_last_exit_of_an_oscillation():
    # GIVEN a decaying oscillation about 45 that last leaves ±7.5 late
    t = times(60, dt=0.01)
    y = second_order_step(t, 45.0, zeta=0.2, wn=1.0)
    env_outside = np.abs(y - 45) > 7.5
    last_out = t[np.nonzero(env_outside)[0][-1]]
    # THEN reach is the first entry, settle the sample after the last exit
    assert m.time_to_reach(t, y, 45.0, 7.5) < last_out
    assert m.time_to_settle(t, y, 45.0, 7.5) == pytest.approx(last_out + 0.01, abs=1e-6)


def test_settle_forgives_short_spikes_only_when_asked():
    # GIVEN a signal at rest inside ±5 with one 1-sample spike at 30 s
    t = times(60)
    y = np.zeros_like(t)
    k = int(30 / DT)
    y[k] = 20.0
    # THEN strictly it settles after the spike; with 0.8 s tolerance at once
    assert m.time_to_settle(t, y, 0.0, 5.0) == pytest.approx(t[k + 1])
    assert m.time_to_settle(t, y, 0.0, 5.0, tolerate_s=0.8) == 0.0
    # AND a long excursion (3 s) is not forgiven
    y[k:k + 8] = 20.0
    assert m.time_to_settle(t, y, 0.0, 5.0, tolerate_s=0.8) == pytest.approx(t[k + 8])


@pytest.mark.parametrize("t0", [0.0, 20.0, 45.2, 54.0])
def test_two_sample_spike_is_forgiven_whatever_the_time_grid_rounding(t0):
    # GIVEN times as a run records them, n·0.4 + t0 in floating point (the median step is
    # 0.4 ± 1e-14 depending on t0: 0.4000000000000057 at t0 = 54), and a two-sample spike
    t = np.arange(150) * DT + t0
    y = np.zeros_like(t)
    k = 75
    y[k:k + 2] = 20.0
    # WHEN settling and recovery are measured forgiving 0.8 s
    # THEN the spike is forgiven on every grid, and three samples are not
    assert m.time_to_settle(t, y, 0.0, 5.0, t_from=t0, tolerate_s=0.8) == 0.0
    assert m.recovery_time(t, y, t0, 5.0, tolerate_s=0.8, hold_s=40.0) == 0.0
    y[k + 2] = 20.0
    assert m.time_to_settle(t, y, 0.0, 5.0, t_from=t0, tolerate_s=0.8) == pytest.approx(t[k + 3] - t0)


def test_never_settling_or_reaching_is_nan():
    t = times(20)
    y = np.full_like(t, 30.0)
    assert math.isnan(m.time_to_reach(t, y, 45.0, 5.0))
    assert math.isnan(m.time_to_settle(t, y, 45.0, 5.0))
    # ending outside the band: never settled, unless it is a forgiven spike
    y2 = np.full_like(t, 45.0)
    y2[-1] = 0.0
    assert math.isnan(m.time_to_settle(t, y2, 45.0, 5.0))
    assert m.time_to_settle(t, y2, 45.0, 5.0, tolerate_s=0.8) == 0.0
    y2[-5:] = 0.0  # 2 s outside at the end is an exit, not a spike
    assert math.isnan(m.time_to_settle(t, y2, 45.0, 5.0, tolerate_s=0.8))


def test_recovery_time_measured_from_release():
    # GIVEN an error that jumps to 40° at release (t = 45) and decays with τ = 2 s
    t = times(120, dt=0.01)
    err = np.where(t < 45, 0.0, 40 * np.exp(-(t - 45) / 2.0))
    # THEN recovery into ±7.5 takes τ ln(40/7.5)
    assert m.recovery_time(t, err, 45.0, 7.5) == pytest.approx(2 * math.log(40 / 7.5), abs=0.02)


def test_steady_offset_and_peak_to_peak():
    # GIVEN a 4° offset with a ±3° sine on it
    t = times(200, dt=0.05)
    y = 4 + 3 * np.sin(2 * np.pi * t / 5)
    assert m.steady_offset(t, y) == pytest.approx(4.0, abs=0.02)
    # robust p2p of a sine: 2·3·sin(π(0.5 - 0.025)) = 6 cos(0.025π)
    assert m.peak_to_peak(t, y) == pytest.approx(6 * math.cos(0.025 * math.pi), abs=0.02)


def test_depth_band_and_mean_abs():
    t = np.arange(1001.0)
    depth = 6.0 + np.linspace(-1, 1, 1001)
    assert m.depth_band(t, depth, 6.0) == pytest.approx(0.95, abs=0.003)
    assert m.mean_abs(t, np.linspace(-1, 1, 1001)) == pytest.approx(0.5, abs=0.002)


def test_noise_band_spikes_and_drift():
    # GIVEN Gaussian noise σ = 2 on a slope of 3 units over the record, with 3 spikes
    rng = np.random.default_rng(1)
    x = rng.normal(0, 2.0, 20000)
    assert m.noise_band(x) == pytest.approx(1.96 * 2.0, rel=0.03)
    y = x.copy()
    y[[100, 5000, 15000]] += 40
    assert m.spike_count(y, 25.0) == 3
    ramp = np.linspace(0, 3, 20000)
    # the median of the last fifth minus the first fifth of a ramp is 0.8 of its rise
    assert m.drift(np.arange(20000), ramp) == pytest.approx(2.4, abs=0.01)


def test_limit_cycle_detects_sustained_sine_with_its_period():
    rng = np.random.default_rng(2)
    t = times(120)
    y = 6 * np.sin(2 * np.pi * t / 4.0) + rng.normal(0, 1.0, t.size)
    osc = m.limit_cycle(t, y, t_from=20)
    assert osc.sustained
    assert osc.period_s == pytest.approx(4.0, abs=0.41)


def test_limit_cycle_rejects_noise_and_decaying_ringing():
    rng = np.random.default_rng(3)
    t = times(120)
    assert not m.limit_cycle(t, rng.normal(0, 3.0, t.size)).sustained
    ringing = 20 * np.exp(-t / 10) * np.sin(2 * np.pi * t / 4.0)
    osc = m.limit_cycle(t, ringing)
    assert not osc.sustained
    assert osc.decay < 0.6


def test_limit_cycle_rejects_small_oscillation():
    t = times(120)
    assert not m.limit_cycle(t, 0.5 * np.sin(2 * np.pi * t / 4.0), min_amplitude=2.0).sustained


def test_window_shape_mismatch_is_a_clear_error():
    with pytest.raises(ValueError, match="equal length"):
        m.hold_band([0, 1, 2], [0, 1])


def test_recovery_with_hold_window_ignores_later_regulation_noise():
    # GIVEN a decay back from 40° (τ = 2 s) after release at 45 s, then one 2 s excursion
    # to 9° at 90 s (regulation noise, long after the disturbance)
    t = times(120, dt=0.01)
    err = np.where(t < 45, 0.0, 40 * np.exp(-(t - 45) / 2.0))
    err[(t >= 90) & (t < 92)] = 9.0
    back = 2 * math.log(40 / 7.5)
    # THEN "for the rest of the record" waits for the excursion, a 10 s hold does not
    assert m.recovery_time(t, err, 45.0, 7.5) == pytest.approx(92 - 45, abs=0.02)
    assert m.recovery_time(t, err, 45.0, 7.5, hold_s=10.0) == pytest.approx(back, abs=0.02)
    # AND a record too short to show 10 s back is "never"
    assert math.isnan(m.recovery_time(t[t < 50], err[t < 50], 45.0, 7.5, hold_s=10.0))


@pytest.mark.parametrize("t_end, expected", [(30.0, 14.8), (20.0, math.nan)])
def test_recovery_hold_window_judges_an_excursion_starting_in_its_last_samples_whole(
        t_end, expected):
    # GIVEN the 0.4 s grid, release at 0, back within ±7.5° at 2.0 s, and 9.6 s later
    # (inside the 10 s window, in its last 0.8 s) out again for 3.2 s, then back for good
    t = np.arange(round(t_end / 0.4)) * 0.4
    err = np.where(t < 1.9, 30.0, 0.0)
    err[(t > 11.5) & (t < 14.7)] = 12.0
    # WHEN the recovery with a 10 s hold (0.8 s spikes forgiven) is measured
    got = m.recovery_time(t, err, 0.0, 7.5, tolerate_s=0.8, hold_s=10.0)
    # THEN the long excursion is not forgiven: back only when it ends (14.8 s), or, on a
    # record too short to show 10 s after that, not yet
    if math.isnan(expected):
        assert math.isnan(got)
    else:
        assert got == pytest.approx(expected, abs=1e-9)
    # AND a two-sample excursion there is still a forgiven spike
    err2 = np.where(t < 1.9, 30.0, 0.0)
    err2[(t > 11.5) & (t < 12.1)] = 12.0
    assert m.recovery_time(t, err2, 0.0, 7.5, tolerate_s=0.8, hold_s=10.0) == pytest.approx(2.0)


def test_overshoot_ignores_a_one_sample_spike_but_not_a_real_peak():
    # GIVEN a clean first-order rise to 45° with a one-sample 120° gauge-spike artefact
    t = times(45)
    y = 45 * (1 - np.exp(-t / 2.0))
    y[80] = 120.0
    # THEN the spike is not an overshoot (unless asked to keep it)
    assert m.peak_overshoot(t, y, 45.0, 0.0) == pytest.approx(0.0, abs=1e-6)
    assert m.peak_overshoot(t, y, 45.0, 0.0, reject_spikes=False) == pytest.approx(75.0)
    # AND a two-sample peak to 70° is a real overshoot of 25°
    y[80] = 45.0
    y[40:42] = 70.0
    assert m.peak_overshoot(t, y, 45.0, 0.0) == pytest.approx(25.0)


def test_overshoot_is_nan_when_the_signal_or_target_holds_a_nan():
    # GIVEN a 45° step with a real 15° overshoot and one NaN sample later on
    t = times(20)
    y = np.where(t < 2, 0.0, 45.0)
    y[12:15] = 60.0
    assert m.peak_overshoot(t, y, 45.0, 0.0) == pytest.approx(15.0)
    y[20] = np.nan
    # THEN the overshoot is nan (not 0), with or without spike rejection, as hold_band is
    assert math.isnan(m.peak_overshoot(t, y, 45.0, 0.0))
    assert math.isnan(m.peak_overshoot(t, y, 45.0, 0.0, reject_spikes=False))
    assert math.isnan(m.hold_band(t, y - 45.0))
    # AND a NaN target gives nan too
    assert math.isnan(m.peak_overshoot(t, np.full_like(t, 45.0), float("nan"), 0.0))


def _ar1(seed, n, phi=0.9):
    rng = np.random.default_rng(seed)
    e = rng.standard_normal(n)
    y = np.zeros(n)
    for k in range(1, n):
        y[k] = phi * y[k - 1] + e[k]
    return 3.0 * y / y.std()


def _moving_average(seed, n, width=10):
    e = np.random.default_rng(1000 + seed).standard_normal(n + width)
    y = np.convolve(e, np.ones(width) / width, "valid")[:n]
    return 3.0 * y / y.std()


def test_limit_cycle_does_not_call_coloured_noise_sustained():
    # GIVEN 70 s windows of ±3° coloured noise: AR(1) (φ = 0.9) and a 10-sample moving
    # average, 50 seeds each (before the three-period / repeat rule: 6 and 10 "sustained")
    t = np.arange(20, 90, DT)
    ar = [m.limit_cycle(t, _ar1(s, t.size)) for s in range(50)]
    ma = [m.limit_cycle(t, _moving_average(s, t.size)) for s in range(50)]
    # THEN none of the AR(1) records and at most one moving average is called sustained
    assert sum(o.sustained for o in ar) == 0
    assert sum(o.sustained for o in ma) <= 1
    # AND the tester's record (seed 32, "period 50 s" in a 70 s window) is noise
    assert not m.limit_cycle(t, _ar1(32, t.size)).sustained
    # AND a period longer than a third of the window is never reported
    assert all(not o.sustained or o.period_s <= 70 / 3 for o in ar + ma)


def test_limit_cycle_still_finds_a_noisy_sine_of_a_few_periods():
    # GIVEN ±5° sines of 2 to 20 s period in ±1.5° noise over 70 s (3.5 to 35 periods)
    t = np.arange(20, 90, DT)
    rng = np.random.default_rng(7)
    for period in (2.0, 4.0, 8.0, 12.0, 20.0):
        for phase in range(5):
            y = 5 * np.sin(2 * np.pi * t / period + phase) + rng.normal(0, 1.5, t.size)
            osc = m.limit_cycle(t, y)
            # THEN each is sustained, at its period
            assert osc.sustained, (period, phase, osc)
            assert osc.period_s == pytest.approx(period, rel=0.1)
    # AND two periods in the window are too few to call it sustained
    assert not m.limit_cycle(t, 5 * np.sin(2 * np.pi * t / 35.0)).sustained


def test_spike_count_counts_spikes_on_the_first_and_last_samples():
    # GIVEN a flat record with one spike on its first sample, or on its last
    first, last, both = np.zeros(100), np.zeros(100), np.zeros(100)
    first[0] = 30.0
    last[99] = 30.0
    both[[0, 99]] = 30.0
    # THEN each is counted (its neighbourhood holds it once, not four more copies)
    assert m.spike_count(first, 12.0) == 1
    assert m.spike_count(last, 12.0) == 1
    assert m.spike_count(both, 12.0) == 2
    # AND a five-sample plateau at the start is no spike, as in the middle
    plateau = np.zeros(100)
    plateau[:5] = 30.0
    assert m.spike_count(plateau, 12.0) == 0


@pytest.mark.parametrize("bad_t, what", [
    ([0.0, 2.0, 1.0, 3.0, 4.0], "non-decreasing"),
    ([0.0, np.nan, 2.0, 3.0, 4.0], "finite"),
    ([0.0, 1.0, np.inf, 3.0, 4.0], "finite"),
])
@pytest.mark.parametrize("metric", [
    lambda t, x: m.hold_band(t, x),
    lambda t, x: m.time_to_settle(t, x, 45.0),
    lambda t, x: m.time_to_reach(t, x, 45.0),
    lambda t, x: m.peak_overshoot(t, x, 45.0, 0.0),
    lambda t, x: m.recovery_time(t, x, 0.0),
    lambda t, x: m.mean_abs(t, x),
    lambda t, x: m.drift(t, x),
    lambda t, x: m.limit_cycle(t, x),
])
def test_time_based_metrics_refuse_bad_sample_times(metric, bad_t, what):
    # GIVEN sample times that go backwards or hold a NaN / inf
    # WHEN a metric that uses t is asked
    # THEN it is a ValueError naming t
    with pytest.raises(ValueError, match=f"t must be {what}"):
        metric(np.array(bad_t), np.array([0.0, 45.0, 0.0, 45.0, 45.0]))


def test_drift_and_mean_abs_go_by_time_on_an_uneven_grid():
    # GIVEN a ramp x = t/12 over 120 s sampled every 0.01 s for 10 s, then every 1 s
    t = np.r_[np.arange(0, 10, 0.01), np.arange(10, 120.5, 1.0)]
    x = t / 12
    # THEN drift takes the first and last fifth by time (0..24 s, 96..120 s): medians
    # 5.07/12 (1015 samples, most in the first 10 s) and 108/12
    assert m.drift(t, x) == pytest.approx(9.0 - 5.07 / 12, abs=1e-9)
    # AND on an even grid it is still the median of the last minus the first fifth
    even = np.arange(300) * 0.4
    assert m.drift(even, even) == pytest.approx(np.median(even[-60:]) - np.median(even[:60]))
    # AND mean_abs is a mean over time: 10 s at 1 then 10 s at 3 is 2 however sampled
    tt = np.r_[np.arange(0, 10, 0.01), np.arange(10, 20.5, 1.0)]
    xx = np.where(tt < 10, 1.0, 3.0)
    assert m.mean_abs(tt, xx) == pytest.approx(2.0, abs=0.06)
    # AND on an even grid it is the plain sample mean
    assert m.mean_abs(even, np.sin(even)) == pytest.approx(np.mean(np.abs(np.sin(even))), rel=1e-12)


_NAN_SIGNAL_METRICS = {
    "hold_band": lambda t, e: m.hold_band(t, e),
    "steady_offset": lambda t, e: m.steady_offset(t, e),
    "peak_overshoot": lambda t, e: m.peak_overshoot(t, e, 45.0, 0.0),
    "time_to_reach": lambda t, e: m.time_to_reach(t, e, 0.0, 5.0),
    "time_to_settle": lambda t, e: m.time_to_settle(t, e, 0.0, 5.0),
    "recovery_time": lambda t, e: m.recovery_time(t, e, 1.0),
    "recovery_time hold_s": lambda t, e: m.recovery_time(t, e, 1.0, hold_s=10.0),
    "peak_to_peak": lambda t, e: m.peak_to_peak(t, e),
    "depth_band": lambda t, e: m.depth_band(t, e, 0.0),
    "mean_abs": lambda t, e: m.mean_abs(t, e),
    "noise_band": lambda t, e: m.noise_band(e),
    "spike_count": lambda t, e: m.spike_count(e, 12.0),
    "drift": lambda t, e: m.drift(t, e),
    "limit_cycle": lambda t, e: m.limit_cycle(t, e).amplitude,
}


@pytest.mark.parametrize("name", sorted(_NAN_SIGNAL_METRICS))
def test_every_metric_is_nan_when_the_signal_holds_a_nan(name):
    # GIVEN a flat zero error (every metric has a number for it) with one NaN sample
    t = np.arange(0, 30, 0.4)
    e = np.zeros_like(t)
    metric = _NAN_SIGNAL_METRICS[name]
    assert not math.isnan(metric(t, e))
    e[10] = np.nan
    # WHEN the metric is taken
    got = metric(t, e)
    # THEN it is nan (docs/experiments.md, metrics.py), not a number read off the rest
    assert math.isnan(got)
    if name == "limit_cycle":
        assert not m.limit_cycle(t, e).sustained


@pytest.mark.parametrize("name, metric", [
    ("time_to_reach target", lambda t, e: m.time_to_reach(t, e, math.nan, 5.0)),
    ("time_to_reach band", lambda t, e: m.time_to_reach(t, e, 0.0, math.nan)),
    ("time_to_settle target", lambda t, e: m.time_to_settle(t, e, math.nan, 5.0)),
    ("time_to_settle band", lambda t, e: m.time_to_settle(t, e, 0.0, math.nan)),
    ("recovery_time band", lambda t, e: m.recovery_time(t, e, 1.0, band=math.nan)),
    ("recovery_time hold_s band", lambda t, e: m.recovery_time(t, e, 1.0, math.nan, hold_s=5.0)),
    ("depth_band hold", lambda t, e: m.depth_band(t, e, math.nan)),
    ("spike_count threshold", lambda t, e: m.spike_count(e, math.nan)),
])
def test_a_nan_target_band_or_threshold_gives_nan(name, metric):
    # GIVEN a flat zero error and a NaN given as the target, band or threshold
    t = np.arange(0, 30, 0.4)
    # THEN the metric is nan
    assert math.isnan(metric(t, np.zeros_like(t)))


def test_a_nan_outside_the_window_does_not_spoil_the_metric():
    # GIVEN a NaN sample before the window starts
    t = np.arange(0, 30, 0.4)
    e = np.zeros_like(t)
    e[2] = np.nan
    # THEN metrics of the window after it are numbers
    assert m.time_to_settle(t, e, 0.0, 5.0, t_from=5.0) == pytest.approx(0.2, abs=1e-9)
    assert m.recovery_time(t, e, 5.0) == pytest.approx(0.2, abs=1e-9)
    assert m.hold_band(t, e, t_from=5.0) == 0.0
