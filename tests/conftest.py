"""Shared pytest set-up: Hypothesis profiles.

`quick` (default) keeps the suite inside its time budget; `thorough` is selected with
ASTRO_HYPOTHESIS=thorough for long runs before a release.
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile("quick", max_examples=60, deadline=None)
settings.register_profile(
    "thorough",
    max_examples=5000,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("ASTRO_HYPOTHESIS", "quick"))
