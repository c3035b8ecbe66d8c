import os

from hypothesis import HealthCheck, settings

# "ci": derandomized, so a CI run is reproducible; "fuzzing": many more examples, for a long local run:
#   HYPOTHESIS_PROFILE=fuzzing python -m pytest tests/test_properties.py
settings.register_profile("ci", derandomize=True, max_examples=40, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("fuzzing", max_examples=2000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


# Instructors: run the exercises' property tests against a student's submission in their own CI,
#   python -m pytest tests/test_exercises.py --impl skew=alice/skew.py --impl euler_step=alice/step.py:my_step
# (test_the_submission_passes_every_property; without --impl it is skipped).
def pytest_addoption(parser):
    parser.addoption("--impl", action="append", default=[], metavar="NAME=FILE.py[:FUNCTION]",
                     help="check a submission for exercise NAME with the exercise's properties (repeatable)")


def pytest_generate_tests(metafunc):
    if "submission" in metafunc.fixturenames:
        entries = metafunc.config.getoption("impl")
        for entry in entries:
            if "=" not in entry:
                raise ValueError(f"--impl {entry!r}: expected NAME=FILE.py[:FUNCTION]")
        metafunc.parametrize("submission", [tuple(e.split("=", 1)) for e in entries], ids=list(entries))
