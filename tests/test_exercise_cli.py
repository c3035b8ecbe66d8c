"""rigid exercise: submissions checked in a child process — the known-wrong variants of tests/submissions get
their hints, stubs are "not started", and a function that loops, allocates without bound, raises, exits or
returns the wrong shape is reported as such within the limit, without the checker crashing."""

import csv
import io
import json
import os
import textwrap

import pytest

from validation.cli import main
from validation.exercises import exercises
from validation.exercises.core import check_exercise
from validation.exercises.sandbox import check_file
from validation.exercises.stubs import stub

SUBMISSIONS = os.path.join(os.path.dirname(__file__), "submissions")

# file -> (exercise, status, the mistake recognised): one verdict per file
EXPECTED = {
    "derivative_omega_L_over_I.py": ("derivative", "wrong", "omega-L-over-I"),
    "edge_normal_unnormalised.py": ("edge_edge_normal", "wrong", "unnormalised"),
    "euler_step_new_L.py": ("euler_step", "wrong", "R-with-new-L"),
    "euler_step_reference.py": ("euler_step", "passed", ""),
    "impulse_missing_one_plus_eps.py": ("impulse_magnitude", "wrong", "stop-only"),
    "impulse_reference.py": ("impulse_magnitude", "passed", ""),
    "impulse_slide_sign.py": ("impulse_magnitude", "crashed", "slide-sign"),  # 1/(wb − wa) on a head-on impact
    "inertia_world_no_transpose.py": ("inertia_world", "wrong", "no-transpose"),
    "notes.py": ("", "no exercise", ""),
    "relative_velocity_without_b.py": ("relative_velocity", "wrong", "without-B"),
    "skew_correct.py": ("skew", "passed", ""),
    "time_of_impact_upper_end.py": ("time_of_impact", "wrong", "upper-end"),  # d(τ) is a record that crosses
    "time_of_impact_correct.py": ("time_of_impact", "passed", ""),  # a bisection of the student's own
    "classify_no_tolerance.py": ("classify", "wrong", "no-tolerance"),  # a str answer crosses back
    "friction_square_cone.py": ("friction_impulse", "wrong", "square-cone"),
}

# Short limits for the misbehaving functions: each is caught at its first call, far below these.
TIME_LIMIT = 3.0  # s per property
MEMORY_LIMIT = 256 * 2**20


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_check_all_grades_the_known_wrong_variants_and_the_reference(capsys, tmp_path):
    out_csv = tmp_path / "grades.csv"
    code, _, err = run(capsys, "exercise", "check-all", SUBMISSIONS, "--out", str(out_csv), "--time-limit", "20")
    rows = list(csv.DictReader(io.StringIO(out_csv.read_text())))
    assert code == 0 and f"{len(EXPECTED)} rows" in err and len(rows) == len(EXPECTED)  # one verdict per file
    got = {r["file"]: (r["exercise"], r["status"], r["mistake"]) for r in rows}
    assert got == EXPECTED
    assert {r["file"] for r in rows if r["imports_solution"] == "True"} == {"impulse_reference.py",
                                                                          "euler_step_reference.py"}
    hints = {m.name: m.hint for e in exercises().values() for m in e.mistakes}
    for r in rows:
        if r["mistake"]:
            assert r["hint"] == hints[r["mistake"]]


def _write(tmp_path, name, body):
    path = tmp_path / name
    path.write_text(textwrap.dedent(body))
    return str(path)


MISBEHAVING = {
    "loops": ("def skew(a):\n    while True:\n        pass\n", ["timed out", "not run"], "did not return within"),
    "allocates": ("def skew(a):\n    x = []\n    while True:\n        x.append(bytearray(10**7))\n",
                  ["out of memory"] * 2, "MemoryError"),
    "raises": ("def skew(a):\n    return a[5]\n", ["crashed"] * 2, "IndexError"),
    "exits": ("import sys\ndef skew(a):\n    sys.exit(3)\n", ["crashed"] * 2, "SystemExit: 3"),
    "kills": ("import os\ndef skew(a):\n    os._exit(7)\n", ["crashed"] * 2, "exit code 7"),
    "shape": ("def skew(a):\n    return [1.0, 2.0]\n", ["bad output"] * 2, "shape (3, 3), got shape (2,)"),
    "syntax": ("def skew(a)\n    return a\n", ["crashed"] * 2, "does not parse"),
    "loops-on-load": ("while True:\n    pass\n", ["timed out"] * 2, "loading the file did not finish"),
    "missing": ("def skw(a):\n    return a\n", ["crashed"] * 2, "has no function 'skew'"),
}


@pytest.mark.parametrize("case", list(MISBEHAVING))
def test_a_misbehaving_function_is_reported_and_the_checker_goes_on(case, tmp_path):
    body, statuses, detail = MISBEHAVING[case]
    verdict = check_file("skew", _write(tmp_path, f"{case}.py", body), time_limit=TIME_LIMIT,
                         memory_limit=MEMORY_LIMIT)
    assert [r["status"] for r in verdict["properties"]] == statuses
    assert detail in verdict["properties"][0]["detail"] and not verdict["passed"]


def test_tracebacks_show_only_the_students_frames(tmp_path):
    path = _write(tmp_path, "deep.py", "def helper(a):\n    return a[5]\n\ndef skew(a):\n    return helper(a)\n")
    detail = check_file("skew", path, time_limit=20)["properties"][0]["detail"]
    assert detail.count('File "') == 2 and "deep.py" in detail and "validation" not in detail


def test_prints_do_not_garble_the_answer(tmp_path):
    path = _write(tmp_path, "chatty.py", """\
        import numpy as np
        print("loading")
        def skew(a):
            print("called with", a)
            a1, a2, a3 = a
            return np.array([[0.0, -a3, a2], [a3, 0.0, -a1], [-a2, a1, 0.0]])
        """)
    assert check_file("skew", path, time_limit=20)["passed"]


@pytest.mark.parametrize("name", list(exercises()))
@pytest.mark.parametrize("with_solution", [False, True], ids=["task", "with-solution"])
def test_a_fresh_stub_is_not_started_and_has_the_references_signature(name, with_solution):
    """Both stubs have the reference's signature and are "not started"; only the instructor's has the
    reference's docstring (with its formula): the student's states the task instead."""
    import inspect

    namespace = {}
    exec(compile(stub(name, with_solution=with_solution), f"<stub {name}>", "exec"), namespace)  # noqa: S102
    function, exercise = namespace[name], exercises()[name]
    assert inspect.signature(function) == inspect.signature(exercise.reference_function())
    same_doc = inspect.getdoc(function) == inspect.getdoc(exercise.reference_function())
    assert same_doc == with_solution
    results = check_exercise(exercise, function)
    assert {r["status"] for r in results} == {"not started"}


def test_stub_with_solution_and_did_you_mean_from_the_command_line(capsys):
    code, task, _ = run(capsys, "exercise", "stub", "impulse_magnitude")
    assert code == 0 and "(1 + ε)" not in task and "Parameters" in task and "5. Schritt: bestimme Δp" in task
    code, sheet, _ = run(capsys, "exercise", "stub", "impulse_magnitude", "--with-solution")
    assert code == 0 and "Δp = −(1 + ε) v_rel⁻ / (wa + wb)" in sheet
    code, out, err = run(capsys, "exercise", "stub", "impulse")
    assert code == 2 and not out and len(err.strip().splitlines()) == 1
    assert "unknown exercise 'impulse' (did you mean 'impulse_magnitude'?)" in err


def test_a_failed_check_from_the_command_line_labels_its_figures(capsys):
    """The issue's example: `expected v_rel⁺ …` and `your Δp gives …`, not `received`."""
    code, out, _ = run(capsys, "exercise", "check", "impulse_magnitude",
                       os.path.join(SUBMISSIONS, "impulse_missing_one_plus_eps.py"))
    lines = out.splitlines()
    expected = next(k for k, line in enumerate(lines) if line.strip().startswith("expected v_rel⁺"))
    assert code == 1 and lines[expected + 1].strip().startswith("your Δp gives") and "received" not in out
    # v_rel⁻ = −2, ε = 1, wa = wb = 1: v_rel⁺ should be 2; the Δp that only stops the bodies gives 0
    assert float(lines[expected].split()[-1]) == 2.0 and float(lines[expected + 1].split()[-1]) == 0.0


def test_stub_then_check_from_the_command_line(capsys, tmp_path):
    path = str(tmp_path / "mine.py")
    code, _, err = run(capsys, "exercise", "stub", "skew", "--out", path)
    assert code == 0 and "rigid exercise check skew" in err
    code, _, err = run(capsys, "exercise", "stub", "skew", "--out", path)
    assert code == 2 and "exists" in err  # a student's work is never overwritten
    code, out, _ = run(capsys, "exercise", "check", "skew", path)
    assert code == 1 and "not started" in out
    code, out, _ = run(capsys, "exercise", "check", "skew", os.path.join(SUBMISSIONS, "skew_correct.py"), "--json")
    doc = json.loads(out)
    assert code == 0 and doc["passed"] and [r["status"] for r in doc["properties"]] == ["passed", "passed"]


def test_a_function_of_another_name_is_named_after_the_colon(capsys, tmp_path):
    path = _write(tmp_path, "mine.py", "from reference.algebra import skew as my_skew\n")
    code, out, _ = run(capsys, "exercise", "check", "skew", f"{path}:my_skew")
    assert code == 0 and "2 of 2 properties pass" in out


def test_bad_requests_are_one_line(capsys, tmp_path):
    for argv, message in ((("check", "nope", __file__), "unknown exercise 'nope'"),
                          (("check", "skew", str(tmp_path / "absent.py")), "no such file"),
                          (("check", "skew", __file__, "--time-limit", "0"), "--time-limit must be > 0"),
                          (("check-all", str(tmp_path / "absent")), "not a folder")):
        code, _, err = run(capsys, "exercise", *argv)
        assert code == 2 and message in err and len(err.strip().splitlines()) == 1


# --- what the review found: a student's code cannot make a wrong function pass, nor stop the grading --------

HOSTILE = {
    # patching numpy in the child changes nothing: the comparisons are made in the checker's process
    "patches-numpy": ("import numpy as np\nnp.cross = lambda a, b: np.zeros(3)\nnp.allclose = lambda *a, **k: True\n"
                      "def skew(a):\n    return np.zeros((3, 3))\n", "wrong"),
    # a fake answer on every file descriptor, then a quiet exit: garbage or a death, never a pass
    "forges-answers": ("import os\ndef skew(a):\n    line = b'{\"value\": {\"array\": [1,0,0,0,1,0,0,0,1], "
                       "\"shape\": [3, 3], \"dtype\": \"f\"}}\\n'\n    for fd in range(1, 10):\n        try:\n"
                       "            os.write(fd, line)\n        except OSError:\n            pass\n    os._exit(0)\n",
                       None),  # read as data: the identity is not [a]×
    "garbles-the-channel": ("import os\ndef skew(a):\n    for fd in range(3, 10):\n        try:\n"
                            "            os.write(fd, b'not json\\n')\n        except OSError:\n            pass\n"
                            "    return [[0, 0, 0]] * 3\n", None),
    "leaves-a-thread": ("import threading, time, numpy as np\nthreading.Thread(target=time.sleep, args=(600,)).start()\n"
                        "def skew(a):\n    a1, a2, a3 = a\n    return np.array([[0, -a3, a2], [a3, 0, -a1], [-a2, a1, 0.0]])\n",
                        "passed"),
}


@pytest.mark.parametrize("case", list(HOSTILE))
def test_a_hostile_submission_cannot_pass_or_hang_the_checker(case, tmp_path):
    body, status = HOSTILE[case]
    verdict = check_file("skew", _write(tmp_path, f"{case}.py", body), time_limit=TIME_LIMIT)
    if status is None:
        assert not verdict["passed"]
    else:
        assert verdict["status"] == status


def test_modules_beside_the_submission_do_not_replace_the_checkers(tmp_path):
    for name in ("numpy", "copy", "json", "hypothesis", "inspect"):
        (tmp_path / f"{name}.py").write_text("raise SystemExit('shadowed')\n")
    assert check_file("skew", os.path.join(SUBMISSIONS, "skew_correct.py"), time_limit=20)["passed"]
    path = _write(tmp_path, "mine.py", "import numpy as np\ndef skew(a):\n"
                  "    a1, a2, a3 = a\n    return np.array([[0, -a3, a2], [a3, 0, -a1], [-a2, a1, 0.0]])\n")
    (tmp_path / "numpy.py").unlink()
    assert check_file("skew", path, time_limit=20)["passed"]  # its own folder's copy.py does not break it


def test_correct_answers_in_other_forms_pass_and_float32_is_told(tmp_path):
    w = _write(tmp_path, "w.py", "import numpy as np\ndef effective_inverse_mass(inv_m, J_inv, r, n):\n"
               "    rn = np.cross(r, n).reshape(3, 1)\n    return inv_m + rn.T @ J_inv @ rn\n")  # a (1, 1) array
    assert check_file("effective_inverse_mass", w, time_limit=20)["passed"]
    step = _write(tmp_path, "s.py", "import numpy as np\nfrom reference.integrators import euler_step as ref\n"
                  "def euler_step(model, state, force, torque, h):\n    new = ref(model, state, force, torque, h)"
                  "\n    return (model.m[:, None] * state.x + h * state.p) / model.m[:, None], new.R, new.p, new.L\n")
    assert check_file("euler_step", step, time_limit=20)["passed"]  # (m x + h p)/m: x to round-off at h = 0
    f32 = _write(tmp_path, "f.py", "import numpy as np\ndef skew(a):\n    a1, a2, a3 = a\n"
                 "    return np.array([[0, -a3, a2], [a3, 0, -a1], [-a2, a1, 0]], dtype=np.float32)\n")
    result = check_file("skew", f32, time_limit=20)["properties"][0]
    assert result["status"] == "bad output" and "float32" in result["detail"]


def test_an_unwritten_branch_is_a_crash_and_a_changed_input_has_its_own_hint(tmp_path):
    branch = _write(tmp_path, "b.py", "import numpy as np\ndef skew(a):\n    if a[0] > 0.5:\n"
                    "        raise NotImplementedError\n    a1, a2, a3 = a\n"
                    "    return np.array([[0, -a3, a2], [a3, 0, -a1], [-a2, a1, 0.0]])\n")
    verdict = check_file("skew", branch, time_limit=20)
    assert verdict["status"] == "crashed" and "NotImplementedError" in verdict["properties"][0]["detail"]
    changes = _write(tmp_path, "c.py", "from reference.collision.impulse import apply_impulse as ref\n"
                     "def apply_impulse(p_a, L_a, p_b, L_b, r_a, r_b, n, dp):\n    out = ref(p_a, L_a, p_b, L_b, r_a, r_b, n, dp)"
                     "\n    p_a += 1.0\n    return out\n")
    result = check_file("apply_impulse", changes, time_limit=20)["properties"][0]
    assert result["status"] == "wrong" and "`p_a` in place" in result["detail"] and "does not change its inputs" in result["hint"]


def test_the_json_verdict_is_strict_json(capsys, tmp_path):
    path = _write(tmp_path, "inf.py", "import numpy as np\ndef skew(a):\n    return np.full((3, 3), np.inf)\n")
    code, out, _ = run(capsys, "exercise", "check", "skew", path, "--json")
    json.loads(out, parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))
    assert code == 1


def test_check_all_goes_on_when_one_file_breaks_the_checker(capsys, tmp_path, monkeypatch):
    import validation.exercises.sandbox as sandbox

    original = sandbox.check_file

    def flaky(name, path, *args, **kwargs):
        if path.endswith("broken.py"):
            raise RuntimeError("the checker failed here")
        return original(name, path, *args, **kwargs)

    monkeypatch.setattr(sandbox, "check_file", flaky)
    for name in ("broken.py", "fine.py"):
        (tmp_path / name).write_text("from reference.algebra import skew\n")
    code, out, _ = run(capsys, "exercise", "check-all", str(tmp_path))
    rows = {r["file"]: r for r in csv.DictReader(io.StringIO(out))}
    assert code == 0 and rows["broken.py"]["status"] == "checker error" and rows["fine.py"]["status"] == "passed"
