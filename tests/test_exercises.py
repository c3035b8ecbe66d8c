"""Course exercises: every property holds for the reference, and catches every known mistake with its hint.

The properties are the exercises' own (validation/exercises): the test suite hands them the reference, the
checker a student's function — they are written once. Here they run in this process; tests/test_exercise_cli.py
runs submissions through the sandboxed checker.
"""

import re

import numpy as np
import pytest

from validation import exercises
from validation.exercises.core import (BAD_OUTPUT, CRASHED, NOT_STARTED, PASSED, WRONG, Verdict, as_array,
                                       call_text, check_exercise, check_property)

CATALOG = exercises.exercises()
MISTAKES = [(name, m) for name, e in CATALOG.items() for m in e.mistakes]


def test_the_catalog_has_every_step_the_issue_names():
    """In lecture order; the collision steps as the slides number them (issue 23 added the time of impact by
    bisection, the classification by v_rel and the Coulomb friction impulse)."""
    assert list(CATALOG) == ["skew", "particle_body", "box_inertia", "inertia_world", "derivative", "euler_step",
                             "time_of_impact", "face_normal", "edge_edge_normal", "relative_velocity", "classify",
                             "effective_inverse_mass", "impulse_magnitude", "friction_impulse", "apply_impulse"]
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


# --- issue 23, item 7: exercises that teach ------------------------------------------------------------------

@pytest.mark.parametrize("name, mistake", MISTAKES, ids=[f"{n}-{m.name}" for n, m in MISTAKES])
def test_a_failed_check_labels_its_figures(name, mistake):
    """Every wrong figure says what it is: the quantity compared, and where the received one comes from (the
    answer itself, or what the checker computed from it), never a bare "received"."""
    failed = [r for r in check_exercise(CATALOG[name], mistake.function) if r["status"] == WRONG]
    for r in failed:
        if r["expected"] or r["received"]:
            assert r["quantity"] and r["received_as"] and r["received_as"] != "received", r


def test_the_impulse_checklist_says_what_its_figures_are():
    """The issue's example: the figure compared is v_rel⁺, computed from the student's Δp."""
    from validation.cli.exercise import format_checklist

    exercise = CATALOG["impulse_magnitude"]
    stop_only = next(m for m in exercise.mistakes if m.name == "stop-only")
    results = check_exercise(exercise, stop_only.function)
    assert results[0]["quantity"] == "v_rel⁺" and results[0]["received_as"] == "your Δp gives"
    text = format_checklist({"exercise": exercise.name, "file": "mine.py", "function": exercise.name,
                             "status": WRONG, "passed": False, "properties": results})
    expected = next(line for line in text.splitlines() if "expected v_rel⁺" in line)
    yours = next(line for line in text.splitlines() if "your Δp gives" in line)
    assert expected.split()[-1] == results[0]["expected"] and yours.split()[-1] == results[0]["received"]
    assert "received" not in text


def _formula_lines(text):
    """The lines of a docstring that state a formula (an equation, an update, a product of symbols)."""
    return [line.strip() for line in text.splitlines() if any(sign in line for sign in ("=", "←", "×"))
            and len(line.strip()) > 8]


# What the issue found in today's stubs, and the like: none of it may be in a student's stub.
ANSWERS = {
    "impulse_magnitude": ["(1 + ε)", "1 + restitution", "(wa + wb)", "wb − wa"],
    "euler_step": ["x ← x", "p + h f", "R + h", "h m⁻¹"],
    "effective_inverse_mass": ["(r × n)ᵀ", "J⁻¹ (r × n)", "1/m +"],
    "apply_impulse": ["r_a × (Δp n)", "p_a + Δp", "L_a ← "],
    "inertia_world": ["R J0 Rᵀ"],
    "box_inertia": ["m/12", "b² + c²"],
    "derivative": ["m⁻¹ p", "(J⁻¹L)×", "J⁻¹ L"],
    "relative_velocity": ["v + ω × r", "ω × r"],
    "edge_edge_normal": ["ea × eb"],
    "time_of_impact": ["(a + b)/2", "b ← m"],
    "classify": ["v_rel > tol", "< −tol"],
    "friction_impulse": ["−v_t / w_t", "−v_t/w_t", "v_t/|v_t|", "v − (v·n) n"],
}


@pytest.mark.parametrize("name", list(CATALOG))
def test_a_students_stub_holds_no_formula_of_the_solution(name):
    """The default stub states the task, not the answer: no formula line of the reference's docstring, none of
    the instructor's task text where that holds a formula, no hint (hints name the formula), and none of the
    answers the issue found in today's stubs."""
    import inspect

    from validation.exercises.stubs import stub

    exercise = CATALOG[name]
    text = stub(name)
    for line in _formula_lines(inspect.getdoc(exercise.reference_function()) or ""):
        assert line not in text, line
    for hint in [p.hint for p in exercise.properties] + [m.hint for m in exercise.mistakes]:
        assert hint not in text
    for answer in ANSWERS.get(name, []):
        assert answer not in text, answer


UNITS = re.compile(r"\b(kg|m|s|rad|N|no unit|unit of a|units of state|any unit)\b|1/s|m/s|1/kg|kg m")


@pytest.mark.parametrize("name", list(CATALOG))
def test_a_students_stub_states_the_task(name):
    """Inputs (each parameter of the reference, in order, with a unit), what to return (with a unit), the
    slide, every property the checker runs, and the command that checks it."""
    import inspect

    from validation.exercises.stubs import stub

    exercise = CATALOG[name]
    assert tuple(entry[0] for entry in exercise.inputs) == exercise.parameters
    assert exercise.returns
    for param, kind, meaning in (*exercise.inputs, *exercise.returns):
        assert kind and UNITS.search(meaning), (param, meaning)
    namespace = {}
    text = stub(name)
    exec(compile(text, f"<stub {name}>", "exec"), namespace)  # noqa: S102 — our generated text
    doc = inspect.getdoc(namespace[name])
    for param in exercise.parameters:
        assert f"\n{param} : " in f"\n{doc}", param
    assert "Returns\n-------" in doc and exercise.slide in " ".join(text.split())
    for prop in exercise.properties:
        assert prop.name in text and " ".join(prop.brief.split()) in " ".join(text.split())
    assert f"rigid exercise check {name} THIS_FILE.py" in text


@pytest.mark.parametrize("name", ["impulse_magnitude", "euler_step", "time_of_impact", "friction_impulse"])
def test_the_instructors_stub_keeps_the_formula(name):
    """--with-solution is today's stub: the reference's docstring, with its formula, and the task in full."""
    import inspect

    from validation.exercises.stubs import stub

    exercise = CATALOG[name]
    text = stub(name, with_solution=True)
    namespace = {}
    exec(compile(text, f"<stub {name}>", "exec"), namespace)  # noqa: S102
    assert inspect.getdoc(namespace[name]) == inspect.getdoc(exercise.reference_function())
    assert " ".join(exercise.task.split()) in " ".join(text.split())
    assert _formula_lines(inspect.getdoc(exercise.reference_function()))


@pytest.mark.parametrize("typed, suggested", [
    ("impulse", "'impulse_magnitude'"), ("Impulse-Magnitude", "'impulse_magnitude'"), ("skwe", "'skew'"),
    ("friction", "'friction_impulse'"), ("normal", "'face_normal' or 'edge_edge_normal'")])
def test_an_unknown_name_gets_did_you_mean(typed, suggested):
    with pytest.raises(exercises.ExerciseError, match=f"did you mean {suggested}\\?"):
        exercises.get(typed)
    with pytest.raises(exercises.ExerciseError) as nothing_alike:
        exercises.get("quaternion")
    assert "did you mean" not in str(nothing_alike.value) and "known: skew" in str(nothing_alike.value)


def test_the_contact_times_of_the_time_of_impact_exercise_are_roots():
    """The checker's closed forms (the quadratic formula, the arcsine) are the contact times of the signed
    distances it hands out: d(τ*) = 0 to round-off, and d > 0 just before, over the inputs it draws."""
    from hypothesis import given, settings

    from validation.exercises.impact import _steps

    @settings(max_examples=200, deadline=None, derandomize=True, database=None)
    @given(_steps())
    def contact_is_a_root(step):
        d, t0, t1, tol = step
        contact = d.contact()
        assert t0 < contact < t1 and d(t0) > 0.0 >= d(t1)
        speed = abs(d(contact + 1e-7) - d(contact - 1e-7)) / 2e-7  # |ḋ| at the contact
        assert abs(d(contact)) <= 1e-13 * (1.0 + abs(contact)) * max(speed, 1.0)
        assert speed >= 1e-2  # not grazing: the contact time is well defined to TOL_CONTACT_TIME

    contact_is_a_root()


def test_an_independent_bisection_and_the_closed_form_friction_pass():
    """Solutions written here from the lecture's words — halving on "do they touch?", Coulomb's stick-or-slide
    — pass every property, as the reference does: the checks test the law, not one way of writing it."""
    def bisection(d, t0, t1, tol):
        a, b = t0, t1
        while b - a > tol:
            a, b = (a, 0.5 * (a + b)) if d(0.5 * (a + b)) <= 0.0 else (0.5 * (a + b), b)
        return a

    def coulomb(n, v, w_t, dp, mu):
        v_t = v - np.dot(v, n) * n
        stop = -v_t / w_t
        return stop if np.linalg.norm(stop) <= mu * dp else -mu * dp * v_t / np.linalg.norm(v_t)

    def by_sign(v_rel, tol):
        return "resting" if abs(v_rel) <= tol else ("colliding" if v_rel < 0 else "separating")

    for name, impl in (("time_of_impact", bisection), ("friction_impulse", coulomb), ("classify", by_sign)):
        assert [r["status"] for r in check_exercise(CATALOG[name], impl)] == [PASSED] * len(CATALOG[name].properties)


def test_the_classes_are_the_simulators():
    from reference.collision.impulse import COLLIDING, RESTING, SEPARATING
    from validation.exercises.impact import CLASSES

    assert set(CLASSES) == {SEPARATING, COLLIDING, RESTING}
    result = check_property(CATALOG["classify"], CATALOG["classify"].properties[0], lambda v, tol: "Colliding")
    assert result["status"] == BAD_OUTPUT and "'separating', 'colliding', 'resting'" in result["detail"]
