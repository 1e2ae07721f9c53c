"""Shared pytest set-up: Hypothesis profiles.

`quick` (default) keeps the suite inside its time budget; `thorough` is selected with
ASTRO_HYPOTHESIS=thorough for long runs before a release.
"""

import os

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("quick", max_examples=60, deadline=None)
settings.register_profile(
    "thorough",
    max_examples=5000,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
PROFILES = ("quick", "thorough")


def pytest_configure(config):
    # here, not at import: a UsageError raised while conftest loads comes with a traceback
    profile = os.environ.get("ASTRO_HYPOTHESIS", "").strip().lower() or "quick"
    if profile not in PROFILES:
        raise pytest.UsageError(f"ASTRO_HYPOTHESIS={os.environ['ASTRO_HYPOTHESIS']!r}: "
                                f"expected one of {', '.join(PROFILES)} (unset or empty: quick)")
    settings.load_profile(profile)
