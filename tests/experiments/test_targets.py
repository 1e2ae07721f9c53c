"""The SPEC §5 bands (targets.py): which ends are in band, and how a band is shown."""

import math

import pytest

from astro.experiments import fit
from astro.experiments.targets import BY_KEY


def test_yaw_rate_at_0_0_is_below_1_deg_s_exclusive():
    # GIVEN SPEC §5: "yaw rate during regulation at (0,0): < 1.0 °/s"
    t = BY_KEY["yaw_rate_0_0"]
    # THEN exactly 1.0 °/s is out of band, anything below it in, and the band reads "< 1"
    assert not t.holds(1.0)
    assert t.holds(0.999) and t.holds(0.0)
    assert t.band_text() == "< 1 deg/s"
    # AND the fit scores the edge as a miss, by a hair, in both objectives
    assert 0.0 < fit.miss(t, 1.0) < 1e-6
    assert fit.miss_count(t, 1.0) >= 1.0
    assert fit.miss(t, 0.5) == 0.0


def test_yaw_rate_ordering_must_be_larger_than_1x():
    # GIVEN SPEC §5: "larger at other attitudes", judged as a ratio to the (0,0) rate
    t = BY_KEY["yaw_rate_ordering"]
    # THEN a ratio of exactly 1 (the same, not larger) is out of band; above it, in
    assert not t.holds(1.0)
    assert t.holds(1.001) and t.holds(4.6)
    assert t.band_text() == "> 1 ×"
    assert fit.miss(t, 1.0) > 0.0 and fit.miss(t, 2.0) == 0.0


@pytest.mark.parametrize("key", sorted(set(BY_KEY) - {"yaw_rate_0_0", "yaw_rate_ordering"}))
def test_every_other_band_holds_its_ends(key):
    # GIVEN a band SPEC §5 gives as a range or a bound ("≥", "≤", "a–b")
    t = BY_KEY[key]
    # THEN its finite ends are in band, as they always were, and nan never is
    for end in (t.lo, t.hi):
        if math.isfinite(end):
            assert t.holds(end) and fit.miss(t, end) == 0.0
    assert not t.holds(math.nan)
    assert "<" not in t.band_text() and ">" not in t.band_text()
