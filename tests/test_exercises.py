"""Course exercises: every property holds for the reference, and catches every known mistake with its hint.

The properties are the exercises' own (validation/exercises): the test suite hands them the reference, the
checker a student's function — they are written once. Here they run in this process; tests/test_exercise_cli.py
runs submissions through the sandboxed checker.
"""

import numpy as np
import pytest

from validation import exercises
from validation.exercises.core import (BAD_OUTPUT, CRASHED, NOT_STARTED, PASSED, WRONG, Verdict, as_array,
                                       call_text, check_exercise, check_property)

CATALOG = exercises.exercises()
MISTAKES = [(name, m) for name, e in CATALOG.items() for m in e.mistakes]


def test_the_catalog_has_every_step_the_issue_names():
    assert list(CATALOG) == ["skew", "particle_body", "box_inertia", "inertia_world", "derivative", "euler_step",
                             "face_normal", "edge_edge_normal", "relative_velocity", "effective_inverse_mass",
                             "impulse_magnitude", "apply_impulse"]
    for e in CATALOG.values():
        assert e.properties and e.mistakes and e.slide and e.gloss and callable(e.reference_function())


@pytest.mark.parametrize("name", list(CATALOG))
def test_the_reference_passes_every_property(name):
    exercise = CATALOG[name]
    results = check_exercise(exercise, exercise.reference_function())
    assert [r["status"] for r in results] == [PASSED] * len(exercise.properties), results


@pytest.mark.parametrize("name, mistake", MISTAKES, ids=[f"{n}-{m.name}" for n, m in MISTAKES])
def test_each_known_mistake_fails_with_its_own_hint(name, mistake):
    results = check_exercise(CATALOG[name], mistake.function)
    failed = [r for r in results if r["status"] != PASSED]
    assert failed, f"{name}: the mistake {mistake.name!r} passes every property"
    assert {r["mistake"] for r in failed} == {mistake.name}, failed
    assert all(r["hint"] == mistake.hint for r in failed)
    assert all(r["status"] in (WRONG, CRASHED) and r["call"].endswith(")") for r in failed)


def test_a_stub_is_not_started():
    def stub(a):
        raise NotImplementedError

    verdict = Verdict("skew", check_exercise(CATALOG["skew"], stub))
    assert verdict.status == NOT_STARTED and not verdict.passed


def test_the_smallest_failing_input_is_a_call_to_paste():
    """The transposed skew matrix fails on the lecture's first example; the call text rebuilds it."""
    exercise = CATALOG["skew"]
    result = check_property(exercise, exercise.properties[0], exercise.mistakes[0].function)
    assert result["status"] == WRONG and result["error"] == pytest.approx(2.0)
    namespace = {}
    *setup, call = result["call"].splitlines()
    exec("\n".join(setup), namespace)  # noqa: S102 — our own generated text
    np.testing.assert_array_equal(namespace["a"], [1.0, 0.0, 0.0])
    assert call == "skew(a)"


def test_a_state_input_is_pasteable_python():
    """Model and State inputs print as constructor calls with their imports."""
    exercise = CATALOG["derivative"]
    args = exercise.properties[0].examples[0]
    namespace = {}
    *setup, call = call_text("derivative", exercise.parameters, args).splitlines()
    exec("\n".join(setup), namespace)  # noqa: S102
    np.testing.assert_array_equal(namespace["state"].R, args[1].R)
    np.testing.assert_array_equal(namespace["model"].J0_inv, args[0].J0_inv)
    assert call == "derivative(model, state, force, torque)"


def test_wrong_shapes_and_types_are_their_own_message():
    exercise = CATALOG["skew"]
    result = check_property(exercise, exercise.properties[0], lambda a: np.zeros(3))
    assert result["status"] == BAD_OUTPUT and "shape (3, 3), got shape (3,)" in result["detail"]
    result = check_property(exercise, exercise.properties[0], lambda a: "matrix")
    assert result["status"] == BAD_OUTPUT and "got str" in result["detail"]
    assert as_array([[1, 2, 3]] * 3, (3, 3)).dtype == float


def test_a_changed_input_is_reported():
    def in_place(a):
        a *= -1.0  # the student's array, changed
        return np.zeros((3, 3))

    exercise = CATALOG["skew"]
    result = check_property(exercise, exercise.properties[1], in_place)
    assert result["status"] == WRONG and "changed its input `a` in place" in result["detail"]


def test_the_verdict_is_the_same_on_every_run():
    exercise = CATALOG["impulse_magnitude"]
    wrong = exercise.mistakes[1].function
    first, second = check_exercise(exercise, wrong), check_exercise(exercise, wrong)
    assert first == second


def test_the_submission_passes_every_property(submission):
    """Only with --impl NAME=FILE.py[:FUNCTION] (tests/conftest.py): the submission, checked in a child process
    with the checker's limits; on a failure the message is the checklist a student would see."""
    from validation.cli.exercise import format_checklist
    from validation.exercises.sandbox import check_file, parse_target

    name, target = submission
    path, function = parse_target(target)
    verdict = check_file(name, path, function)
    assert verdict["passed"], "\n" + format_checklist(verdict)


def test_docs_exercises_md_is_what_the_catalog_says():
    """docs/exercises.md is generated (python -m validation.exercises.docs docs/exercises.md): remake it when
    an exercise changes, so the page never describes checks that are not made."""
    import pathlib

    from validation.exercises.docs import markdown

    page = pathlib.Path(__file__).resolve().parent.parent / "docs" / "exercises.md"
    assert page.read_text(encoding="utf-8") == markdown()
