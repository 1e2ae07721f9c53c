"""Response metrics of the thesis's chapter 5, on sampled signals (pure numpy).

Every function takes the sample times ``t`` (s, finite and non-decreasing: anything else
is a ValueError naming ``t``) and the signal sampled at them.  Angles are degrees, depths feet, rates °/s; the unit of a result is the unit of
its input unless stated.  Windows are ``t_from <= t <= t_to`` in the same clock as ``t``.
Times returned are measured from ``t_from`` (or from the disturbance release); ``nan``
means "never" — the caller judges that as a miss, never as a pass.  A NaN among the
samples judged (the window's) or in a target, band or threshold also gives ``nan``
(``spike_count`` too), as does an empty window.

"Settles" follows SPEC §5: the error stays inside the band for the rest of the run.  The
thesis judged its plots "except for an occasional spike" (§5.2, §5.4): excursions shorter
than ``tolerate_s`` may be ignored by passing it (default 0: nothing ignored).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NAN = float("nan")


def _times(t, x):
    """``t`` and ``x`` as float arrays, checked: 1-D, equal length, ``t`` finite and
    non-decreasing (ValueError naming ``t`` and the first bad sample)."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.shape != x.shape or t.ndim != 1:
        raise ValueError(f"t and signal must be 1-D of equal length, got {t.shape} and {x.shape}")
    bad = np.nonzero(~np.isfinite(t))[0]
    if bad.size:
        raise ValueError(f"t must be finite: t[{bad[0]}] = {t[bad[0]]}")
    back = np.nonzero(np.diff(t) < 0)[0]
    if back.size:
        k = back[0] + 1
        raise ValueError(f"t must be non-decreasing: t[{k}] = {t[k]:g} after t[{k - 1}] = {t[k - 1]:g}")
    return t, x


def _has_nan(x, *scalars) -> bool:
    """True when the samples ``x`` or any of ``scalars`` (a target, band, threshold) hold a
    NaN: every metric then gives ``nan``, never a number read off the other samples."""
    return bool(np.isnan(x).any() or np.isnan(np.asarray(scalars, dtype=float)).any())


def _window(t, x, t_from=-np.inf, t_to=np.inf):
    t, x = _times(t, x)
    m = (t >= t_from) & (t <= t_to)
    return t[m], x[m]


def abs_percentile(x, q: float = 95.0) -> float:
    """The ``q``-th percentile of |x| (``nan`` for an empty signal)."""
    x = np.asarray(x, dtype=float)
    return float(np.percentile(np.abs(x), q)) if x.size else NAN


def hold_band(t, err, t_from=-np.inf, t_to=np.inf, q: float = 95.0) -> float:
    """SPEC §5 "p95": the 95th percentile of |error| inside the window (error's unit)."""
    return abs_percentile(_window(t, err, t_from, t_to)[1], q)


def steady_offset(t, err, t_from=-np.inf, t_to=np.inf) -> float:
    """Mean error in the window (signed): the §5.1 offset the PD controller left."""
    x = _window(t, err, t_from, t_to)[1]
    return float(np.mean(x)) if x.size else NAN


def median3(x) -> np.ndarray:
    """Running median of three (ends kept): removes one-sample spikes, keeps the rest."""
    x = np.asarray(x, dtype=float)
    if x.size < 3:
        return x.copy()
    out = x.copy()
    out[1:-1] = np.median(np.stack([x[:-2], x[1:-1], x[2:]]), axis=0)
    return out


def peak_overshoot(t, y, target: float, start: float, t_from=-np.inf, t_to=np.inf,
                   reject_spikes: bool = True) -> float:
    """How far ``y`` passes ``target`` going away from ``start`` (≥ 0; 0 if it never does).

    For a 45° step from 0 this is max(y) − 45 (Fig. 5.2.2's "~35°" overshoot).  A
    one-sample angle spike from a gauge spike (§5.2, §5.4) is not an overshoot: with
    ``reject_spikes`` the signal passes a running median of three first.  ``nan`` when
    ``y`` in the window, ``target`` or ``start`` holds a NaN (as the other metrics)."""
    x = _window(t, y, t_from, t_to)[1]
    if not x.size or _has_nan(x, target, start):
        return NAN
    if reject_spikes:
        x = median3(x)
    direction = 1.0 if target >= start else -1.0
    return float(max(0.0, np.max(direction * (x - target))))


def time_to_reach(t, y, target: float, band: float = 5.0, t_from=-np.inf) -> float:
    """First time after ``t_from`` that |y − target| ≤ band (§5.1's "response time")."""
    tt, x = _window(t, y, t_from)
    if _has_nan(x, target, band):
        return NAN
    hit = np.nonzero(np.abs(x - target) <= band)[0]
    if not hit.size:
        return NAN
    return float(tt[hit[0]] - (t_from if np.isfinite(t_from) else tt[0]))


# Sample times are sums like 45.2 + n·0.4, off the grid by ~1e-14 s either way: durations are
# compared with this slack, far below one sample, so "two samples (0.8 s) forgiven" means two
# samples in every run whatever its pre-roll.
TIME_EPS_S = 1e-6


def _settle_index(tt, inside, tolerate_s: float) -> int | None:
    """Index from which ``inside`` holds for the rest, ignoring short outside runs."""
    n = inside.size
    if n == 0:
        return None
    dt = float(np.median(np.diff(tt))) if n > 1 else 0.0
    settle = 0
    k = 0
    while k < n:
        if inside[k]:
            k += 1
            continue
        j = k
        while j < n and not inside[j]:
            j += 1
        # A run of (j - k) samples outside lasts (j - k)·dt.  One touching the end of the
        # record is judged the same way: a last-sample gauge spike is still a spike.
        if (j - k) * dt > tolerate_s + TIME_EPS_S:
            settle = j
        k = j
    return settle if settle < n else None


def time_to_settle(t, y, target: float, band: float = 5.0, t_from=-np.inf,
                   tolerate_s: float = 0.0) -> float:
    """Time after ``t_from`` from which |y − target| ≤ band for the rest of the record."""
    tt, x = _window(t, y, t_from)
    if _has_nan(x, target, band, tolerate_s):
        return NAN
    k = _settle_index(tt, np.abs(x - target) <= band, tolerate_s)
    if k is None:
        return NAN
    return float(tt[k] - (t_from if np.isfinite(t_from) else tt[0]))


def recovery_time(t, err, t_release: float, band: float = 7.5, tolerate_s: float = 0.0,
                  hold_s: float | None = None) -> float:
    """Time after a disturbance ends (``t_release``) until |err| is back within ``band``.

    "Back" means: stays within for the rest of the record (``hold_s`` None, the SPEC's
    "settles"), or for at least ``hold_s`` seconds (the vehicle is back to regulating; a
    later excursion is regulation noise, not the disturbance).  An excursion that starts
    inside the ``hold_s`` window is judged whole: the window runs on to its end, so one that
    leaves in the window's last ``tolerate_s`` and stays out longer is not forgiven."""
    if hold_s is None:
        return time_to_settle(t, err, 0.0, band, t_from=t_release, tolerate_s=tolerate_s)
    tt, x = _window(t, err, t_release)
    if _has_nan(x, band, tolerate_s, hold_s):
        return NAN
    inside = np.abs(x) <= band
    n = inside.size
    for k in np.nonzero(inside)[0]:
        if tt[-1] < tt[k] + hold_s - TIME_EPS_S:
            return NAN  # not enough record left to show it stayed back
        end = int(np.searchsorted(tt, tt[k] + hold_s + TIME_EPS_S, side="right"))  # exclusive
        while end < n and not inside[end - 1]:
            end += 1  # the window ends outside the band: take in the rest of that excursion
        if _settle_index(tt[k:end], inside[k:end], tolerate_s) == 0:
            return float(tt[k] - t_release)
    return NAN


def peak_to_peak(t, y, t_from=-np.inf, t_to=np.inf, q: float = 2.5) -> float:
    """Robust peak-to-peak: the (100−q)th minus the q-th percentile in the window.

    Percentiles rather than max − min so one gauge spike does not decide a limit cycle."""
    x = _window(t, y, t_from, t_to)[1]
    if not x.size:
        return NAN
    return float(np.percentile(x, 100.0 - q) - np.percentile(x, q))


def depth_band(t, depth_ft, hold_ft: float, t_from=-np.inf, t_to=np.inf) -> float:
    """p95 of |depth − hold depth| (ft): §5.3's "within ±0.5 feet most of the time"."""
    tt, x = _window(t, depth_ft, t_from, t_to)
    return abs_percentile(x - hold_ft)


def _sample_weights(t) -> np.ndarray:
    """The time each sample stands for: half the gap to each neighbour, a whole gap at the
    two ends (all equal on an even grid, so a weighted mean is the plain mean there)."""
    if t.size < 2:
        return np.ones_like(t)
    gaps = np.diff(t)
    w = np.empty_like(t)
    w[1:-1] = 0.5 * (gaps[:-1] + gaps[1:])
    w[0], w[-1] = gaps[0], gaps[-1]
    return w if w.sum() > 0 else np.ones_like(t)


def mean_abs(t, x, t_from=-np.inf, t_to=np.inf) -> float:
    """Mean |x| over time in the window, e.g. the yaw rate about the pool vertical (°/s)
    of §6: each sample weighted by the time it stands for (``_sample_weights``)."""
    tt, x = _window(t, x, t_from, t_to)
    return float(np.average(np.abs(x), weights=_sample_weights(tt))) if x.size else NAN


def noise_band(x, q: float = 95.0) -> float:
    """Noise half-range about the median: q-th percentile of |x − median(x)|.

    §5.4 read "±5 points", "±2 to 3 degrees", "±0.5 to 1.0 degrees per second" off plots of
    signals at rest; this is that half-width with the rare spikes left out by the percentile."""
    x = np.asarray(x, dtype=float)
    return abs_percentile(x - np.median(x), q) if x.size else NAN


def spike_count(x, threshold: float) -> int | float:
    """Samples farther than ``threshold`` from the median of their 9-sample neighbourhood
    (the sample and up to four either side; near the ends only the samples there are, so
    a spike on the first or last sample counts too).  ``nan`` when ``x`` or ``threshold``
    holds a NaN, as the other metrics: a lost sample is not "no spike"."""
    x = np.asarray(x, dtype=float)
    if _has_nan(x, threshold):
        return NAN
    if x.size < 3:
        return 0
    pad = np.pad(x, 4, mode="constant", constant_values=np.nan)  # nothing beyond the ends
    windows = np.lib.stride_tricks.sliding_window_view(pad, 9)
    med = np.nanmedian(windows, axis=1)  # the padding's NaN only: x holds none
    return int(np.count_nonzero(np.abs(x - med) > threshold))


def drift(t, x, frac: float = 0.2) -> float:
    """Median of the last ``frac`` of the record minus the median of the first (x's unit),
    both by time: the samples within ``frac`` of the record's duration of its first and of
    its last sample (each holds at least that sample)."""
    t, x = _times(t, x)
    if not x.size:
        return NAN
    span = frac * (t[-1] - t[0])
    first = t <= t[0] + span + TIME_EPS_S
    last = t >= t[-1] - span - TIME_EPS_S
    return float(np.median(x[last]) - np.median(x[first]))


@dataclass(frozen=True)
class Oscillation:
    """Result of :func:`limit_cycle`."""

    sustained: bool
    period_s: float  # nan when no periodicity was found
    amplitude: float  # half the robust peak-to-peak of the detrended window
    correlation: float  # normalised autocorrelation at the period
    decay: float  # RMS of the second half over the first (≈1 sustained, → 0 decaying)


def limit_cycle(t, y, t_from=-np.inf, t_to=np.inf, min_amplitude: float = 2.0,
                min_correlation: float = 0.4, min_decay: float = 0.6) -> Oscillation:
    """Detect a sustained oscillation (a limit cycle, §5.1) in ``y`` inside the window.

    Sustained means: the detrended signal's autocorrelation has a clear peak after its
    first zero crossing (periodic, not noise), the amplitude is at least ``min_amplitude``
    (y's unit) and the second half of the window is not much quieter than the first.  A
    clear peak: the top of the first positive lobe after the first zero crossing is at
    least ``min_correlation``, at a lag (the period) no longer than a third of the window
    (three whole periods in it), the trough before it reaches ``−min_correlation`` and the
    autocorrelation repeats near twice the period (at least ``min_correlation`` within a
    quarter period of it).  Coloured noise (AR(1), moving averages) has a lobe like the
    first but not the rest."""
    tt, x = _window(t, y, t_from, t_to)
    n = x.size
    if n < 8 or _has_nan(x):
        return Oscillation(False, NAN, NAN, NAN, NAN)
    x = x - np.polyval(np.polyfit(tt, x, 1), tt)
    amp = 0.5 * float(np.percentile(x, 97.5) - np.percentile(x, 2.5))
    half = n // 2
    r1, r2 = np.sqrt(np.mean(x[:half] ** 2)), np.sqrt(np.mean(x[half:] ** 2))
    decay = float(r2 / r1) if r1 > 0 else NAN
    f = np.fft.rfft(x, 2 * n)
    ac = np.fft.irfft(f * np.conj(f))[:n]
    if ac[0] <= 0:
        return Oscillation(False, NAN, amp, NAN, decay)
    ac = ac / ac[0] * n / (n - np.arange(n))  # unbiased estimate, normalised to 1 at lag 0
    lim = (3 * n) // 4  # long lags rest on few products
    neg = np.nonzero(ac[1:lim] < 0)[0]
    if not neg.size:
        return Oscillation(False, NAN, amp, NAN, decay)
    # The period is the top of the first positive lobe after the first zero crossing.
    start = neg[0] + 1
    pos = np.nonzero(ac[start:lim] > 0)[0]
    if not pos.size:
        return Oscillation(False, NAN, amp, NAN, decay)
    lobe_start = start + pos[0]
    after = np.nonzero(ac[lobe_start:lim] <= 0)[0]
    lobe_end = lobe_start + (after[0] if after.size else lim - lobe_start)
    lag = lobe_start + int(np.argmax(ac[lobe_start:lobe_end]))
    corr = float(ac[lag])
    dt = float(np.median(np.diff(tt)))
    periodic = bool(np.isfinite(corr) and corr >= min_correlation and 3 * lag <= n
                    and np.min(ac[1:lag]) <= -min_correlation
                    and np.max(ac[2 * lag - lag // 4:2 * lag + lag // 4 + 1]) >= min_correlation)
    sustained = bool(periodic and amp >= min_amplitude and np.isfinite(decay) and decay >= min_decay)
    return Oscillation(sustained, lag * dt if periodic else NAN, amp, corr, decay)
