"""Hypothesis profiles.

``dev`` (the default) and ``ci`` draw random examples, so a property that fails for some
seed fails for a new user and for CI alike; a failure prints the seed and the
``@reproduce_failure`` blob to replay it.  ``ci`` draws at least as many examples as
``dev``.  ``thorough`` draws ten times as many.  Choose with ``HYPOTHESIS_PROFILE``.
"""

import os

from hypothesis import HealthCheck, settings

_COMMON = {"deadline": None, "print_blob": True,
           "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large]}

settings.register_profile("dev", max_examples=50, **_COMMON)
settings.register_profile("ci", max_examples=50, **_COMMON)
settings.register_profile("thorough", max_examples=500, **_COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))


def pytest_report_header(config):  # type: ignore[no-untyped-def]
    return f"hypothesis profile: {settings._current_profile}"
