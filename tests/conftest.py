import os

from hypothesis import HealthCheck, settings

# "ci": derandomized, so a CI run is reproducible; "fuzzing": many more examples, for a long local run:
#   HYPOTHESIS_PROFILE=fuzzing python -m pytest tests/test_properties.py
settings.register_profile("ci", derandomize=True, max_examples=40, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("fuzzing", max_examples=2000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
