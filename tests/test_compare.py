"""``rigid compare``: the closed-form metrics, the regression baselines, and the Done-when of the engines issue.

The closed-form metrics are checked on the reference's exact flow (whose impacts are exact roots), so an
error in the extraction (flights, ballistic invariants) shows up as a difference from the closed form.
"""

import json
import math

import numpy as np
import pytest

import reference as rb
from reference.algebra import rotation_angle_between
from validation import builtin, compare, engines
from validation.cli import main

# The exact flow's impacts are roots to ~1e-15 s and its flights closed forms: the extracted apexes and impact
# times may differ from the closed form by round-off of a few operations on numbers of order 1 (m, s).
TOL_CLOSED_FORM = 1e-12


def _needs(engine):
    pytest.importorskip(engine, reason=f"{engine} is not installed")


@pytest.mark.parametrize("name", ["ball-drop", "bouncing-ball-05", "box-flat-drop"])
def test_drop_metrics_of_the_exact_flow_match_the_closed_form(name):
    scene = builtin.resolve(name)
    traj = rb.simulate(scene, integrator="exact")
    measured = compare.measure_drop(scene, traj)
    exp = compare.expected(scene, "drop")
    assert set(measured) == set(exp) and len(exp) == 2 * compare.BOUNCES
    for key, value in exp.items():
        assert abs(measured[key] - value) <= TOL_CLOSED_FORM, (key, measured[key], value)


@pytest.mark.parametrize("name, integrator", [("box-corner-drop", "rk4"), ("backspin-bounce", "exact"),
                                              ("billiard-break", "exact"), ("boxes-edge-on-edge", "exact")])
def test_impact_metrics_of_the_reference_match_their_closed_forms(name, integrator):
    """Corner-first impulse, backspin bounce (gross slip), conservation of momentum in the break and of
    momentum and angular momentum between the two boxes. rk4 is exact on the corner box's parabola."""
    scene = builtin.resolve(name)
    kind = compare.CLOSED_FORMS[name]
    measured = compare.MEASURES[kind](scene, rb.simulate(scene, integrator=integrator))
    for key, value in compare.expected(scene, kind).items():
        assert abs(measured[key] - value) <= TOL_CLOSED_FORM * max(1.0, abs(value)), (key, measured[key], value)


# The pivot of box-tipping is first order in dt with velocity-level resting contact (docs/friction.md): at
# dt = 1e-3 the rate is 1e-3 of itself off (measured 1.04e-3 at 0.2 rad); 2e-3 leaves room, 1e-2 would not see
# a pivot about the wrong point (ρ off by a centimetre changes the rate by ~3e-2).
TOL_PIVOT = 2e-3


@pytest.mark.slow  # 16-21 s (box-tipping in full); the friction report section measures the same pivot
def test_pivot_rate_of_the_reference_is_the_closed_form_to_first_order():
    scene = builtin.resolve("box-tipping")
    measured = compare.measure_pivot(scene, rb.simulate(scene, integrator="rk4"))
    (key, value), = compare.expected(scene, "pivot").items()
    assert abs(measured[key] / value - 1.0) <= TOL_PIVOT


def test_drop_metrics_see_a_wrong_restitution():
    """The same extraction on a run with ε = 0.7 instead of 0.8 misses the closed form by the apex ratio."""
    scene = builtin.resolve("ball-drop")
    wrong = scene.replace(contact=scene.contact.__class__(**{**scene.contact.__dict__, "restitution": 0.7}))
    measured = compare.measure_drop(scene, rb.simulate(wrong, integrator="exact"))
    exp = compare.expected(scene, "drop")
    assert measured["bottom apex 1 [m]"] == pytest.approx(exp["bottom apex 1 [m]"] * (0.7 / 0.8) ** 2, rel=1e-12)


def test_incline_metric_of_the_exact_flow_is_the_closed_form():
    scene = builtin.resolve("incline-slide")
    traj = rb.simulate(scene, integrator="exact")
    a = compare.measure_incline(scene, traj)["acceleration [m/s²]"]
    g, mu = 9.81, scene.contact.friction
    theta = math.acos(scene.bodies[1].normal[2])
    assert a == pytest.approx(g * (math.sin(theta) - mu * math.cos(theta)), abs=1e-12)


def test_compare_rows_and_approximations_for_a_contact_scene():
    _needs("mujoco")
    result = compare.compare(builtin.resolve("box-resting"), engines=("mujoco",))
    labels = [r["label"] for r in result["rows"]]
    assert labels[0].startswith("reference") and "mujoco rk4" in labels and "mujoco euler" in labels
    mj = next(r for r in result["rows"] if r["label"] == "mujoco rk4")
    assert mj["approximate"] and "restitution" in mj["approximate"][0]
    assert mj["metrics"]["penetration [m]"] > 0.0  # soft contact penetrates
    text = compare.format_table(result)
    assert "mujoco rk4 ≈" in text and "approximate" in text
    json.dumps(compare.serialisable(result))  # no trajectories, plain JSON


def test_baseline_passes_unchanged_and_flags_a_changed_setting(tmp_path):
    _needs("mujoco")
    scene = builtin.resolve("box-resting").replace(duration=0.5)
    base = [compare.compare(scene, engines=("mujoco",))]
    paths = compare.save_baseline(base, str(tmp_path))
    assert [p.split("/")[-1] for p in paths] == [f"mujoco-{engines._adapter('mujoco').version()}.json"]
    doc = json.loads(open(paths[0]).read())
    assert "versions" in doc and scene.name in doc["scenes"]
    again = [compare.compare(scene, engines=("mujoco",))]
    assert compare.check_baseline(again, str(tmp_path)) == ([], [])
    changed = [compare.compare(scene, engines=("mujoco",), overrides={"mujoco": {"contact_time": 0.02}})]
    changes, _ = compare.check_baseline(changed, str(tmp_path))
    metrics = {c[4] for c in changes}
    assert "penetration [m]" in metrics and all(c[2] == scene.name for c in changes)


def test_unknown_version_is_compared_with_the_nearest_stored_one(tmp_path):
    for v in ("3.1.0", "4.0.1", "4.2.0"):
        (tmp_path / f"mujoco-{v}.json").write_text(json.dumps({"scenes": {}}))
    path, stored, exact = compare.nearest_baseline(str(tmp_path), "mujoco", "4.1.0")
    assert stored in ("4.0.1", "4.2.0") and not exact
    path, stored, exact = compare.nearest_baseline(str(tmp_path), "mujoco", "3.1.5")
    assert stored == "3.1.0"
    assert compare.nearest_baseline(str(tmp_path), "pybullet", "3.2.7") == (None, None, False)


def test_moved_treats_nan_and_tolerance_as_stated():
    assert not compare.moved(1.0, 1.0 + 0.5e-6) and compare.moved(1.0, 1.0 + 2e-6)
    assert not compare.moved(float("nan"), float("nan")) and compare.moved(float("nan"), 1.0)
    assert not compare.moved(0.0, 1e-10) and compare.moved(0.0, 1e-8)


def test_committed_baselines_hold_for_one_scene_on_this_install(capsys):
    """The committed baselines (validation/baselines) pass for an installed engine version they were made
    with; a changed setting exits 1 and names the metric."""
    _needs("mujoco")
    from validation.engines import mujoco_adapter

    import os

    if not os.path.exists(os.path.join(os.path.dirname(compare.__file__), "baselines",
                                       f"mujoco-{mujoco_adapter.version()}.json")):
        pytest.skip("no committed baseline for this MuJoCo version")
    assert main(["compare", "box-slide-stop", "--engines", "mujoco", "--check-baseline"]) == 0
    capsys.readouterr()
    assert main(["compare", "box-slide-stop", "--engines", "mujoco", "--check-baseline",
                 "--set", "mujoco:cone=pyramidal"]) == 1
    out = capsys.readouterr().out
    assert "box-slide-stop, mujoco rk4 (mujoco" in out and "stopping distance [m]" in out


@pytest.mark.parametrize("argv, message", [
    (["compare"], "one SCENE or --all"),
    (["compare", "ball-drop", "--all"], "one SCENE or --all"),
    (["compare", "ball-drop", "--set", "cone=pyramidal"], "ENGINE:KEY=VALUE"),
    (["compare", "ball-drop", "--set", "mujoco:cone=round"], "elliptic | pyramidal"),
    (["compare", "ball-drop", "--engines", "pybullet", "--set", "mujoco:cone=pyramidal"], "not among --engines"),
])
def test_bad_compare_requests_are_one_line(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err


def test_compare_writes_plot_and_table(tmp_path):
    _needs("mujoco")
    assert main(["compare", "ball-drop", "--engines", "mujoco", "--out", str(tmp_path), "--json"]) == 0
    png = (tmp_path / "ball-drop.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    table = json.loads((tmp_path / "ball-drop.json").read_text())
    assert table["closed_form"] == "drop" and not list(tmp_path.glob("*.tmp*"))


# --- Done-when: a tilted body with a full inertia matrix spinning off-axis under gravity for 10 s -----------

TOL_MUJOCO_RK4 = 1e-8  # rad: the bound for MuJoCo's RK4 at dt = 1e-3 (measured 5.1e-11)
PYBULLET_FIRST_ORDER = 0.1  # rad: "within its first-order error (about 0.1 rad)" at dt = 1e-4 (measured 0.054)


def test_tumbling_projectile_in_mujoco_rk4_and_pybullet_against_the_exact_motion(tmp_path):
    _needs("mujoco")
    _needs("pybullet")
    scene = builtin.resolve("tumbling-projectile")
    exact = rb.simulate(scene, integrator="exact")
    assert main(["simulate", "tumbling-projectile", "--engine", "mujoco", "--integrator", "rk4", "--dt", "1e-3",
                 "--out", str(tmp_path / "mj.npz")]) == 0
    mj = rb.Trajectory.load(tmp_path / "mj.npz")
    assert mj.meta["integrator"] == "mujoco RK4" and np.array_equal(mj.t, exact.t)
    assert rotation_angle_between(mj.R[:, 0], exact.R[:, 0]).max() <= TOL_MUJOCO_RK4
    pb = engines.run(scene, "pybullet", dt=1e-4)
    err = rotation_angle_between(pb.R[:, 0], exact.R[:, 0]).max()
    assert 1e-3 < err <= PYBULLET_FIRST_ORDER  # first order: visibly wrong, but within its bound


# --- the metrics see what happens mid-run, not only at the end (from the mutation review) ---------------------


def _copy(traj):
    """A writable stand-in for a trajectory (what the metrics read, arrays copied), to perturb."""
    from types import SimpleNamespace

    return SimpleNamespace(t=traj.t, m=traj.m, J0=traj.J0,
                           **{name: np.array(getattr(traj, name), copy=True) for name in ("x", "R", "p", "L")})


def test_rest_drift_and_distance_from_best_are_maxima_over_the_run():
    scene = builtin.resolve("box-resting").replace(duration=1.0)
    best = rb.simulate(scene, integrator="exact")
    moved = _copy(best)
    k = len(moved.t) // 2
    moved.x[k, 0] += [0.0, 3e-3, 0.0]  # away and back: the end is where it started
    assert compare.measure_rest(scene, moved)["drift at rest [m]"] == pytest.approx(3e-3, rel=1e-9)
    x_err, _ = compare.against(moved, best)
    assert x_err == pytest.approx(3e-3, rel=1e-9)
    from scipy.spatial.transform import Rotation

    moved.R[k, 0] = Rotation.from_rotvec([0.0, 0.0, 0.02]).as_matrix() @ moved.R[k, 0]
    assert compare.against(moved, best)[1] == pytest.approx(0.02, rel=1e-9)


def test_momentum_under_gravity_ignores_the_ground_push():
    scene = builtin.resolve("billiard-break")
    traj = rb.simulate(scene, integrator="exact")
    pushed = _copy(traj)
    pushed.p[len(traj.t) // 2, 0, 2] += 1.0  # vertical: the ground may do this
    assert compare.measure_momentum(scene, pushed)["horizontal momentum change [N s]"] < 1e-12
    pushed.p[len(traj.t) // 2, 0, 0] += 1e-3  # horizontal: nothing may
    assert compare.measure_momentum(scene, pushed)["horizontal momentum change [N s]"] == pytest.approx(1e-3, rel=1e-9)


def test_drop_apex_is_robust_to_one_bad_sample_and_an_unfinished_flight_has_no_impact():
    scene = builtin.resolve("ball-drop")
    traj = rb.simulate(scene, integrator="exact")
    exp = compare.expected(scene, "drop")
    bad = _copy(traj)
    runs = compare._flights(bad.p[:, 0, 2] / bad.m[0], bad.t, 9.81)
    a, b = runs[1]
    bad.x[a, 0, 2] += 0.05  # one sample off in the second flight; its neighbours still fall freely...
    # ... so the flight splits there; the apex is the median of the rest and stays the closed form
    assert abs(compare.measure_drop(scene, bad)["bottom apex 1 [m]"] - exp["bottom apex 1 [m]"]) < 1e-9
    cut = scene.replace(duration=0.9)  # ends in the second flight (impact 2 at 1.114 s)
    measured = compare.measure_drop(cut, rb.simulate(cut, integrator="exact"))
    assert math.isnan(measured["impact 2 [s]"]) and not math.isnan(measured["bottom apex 1 [m]"])


def test_incline_fit_leaves_out_the_settling_quarter():
    scene = builtin.resolve("incline-slide")
    traj = rb.simulate(scene, integrator="exact")
    early = _copy(traj)
    n = int(0.2 * len(traj.t))
    _, downhill, _ = compare._incline(scene)
    early.p[:n, 0] += 0.5 * early.m[0] * downhill  # a transient in the first fifth only
    a = compare.measure_incline(scene, early)["acceleration [m/s²]"]
    assert a == pytest.approx(compare.expected(scene, "incline")["acceleration [m/s²]"], abs=1e-12)


def test_save_baseline_keeps_other_scenes_and_check_reports_a_vanished_metric(tmp_path):
    row = {"label": "mujoco rk4", "engine": "mujoco", "version": "9.9.9", "metrics": {"a": 1.0, "b": 2.0},
           "errors": {}, "seconds": 0.0, "approximate": []}
    first = {"scene": "one", "rows": [row]}
    second = {"scene": "two", "rows": [dict(row, metrics={"a": 3.0})]}
    compare.save_baseline([first], str(tmp_path))
    (path,) = compare.save_baseline([second], str(tmp_path))
    doc = json.loads(open(path).read())
    assert set(doc["scenes"]) == {"one", "two"}
    gone = {"scene": "one", "rows": [dict(row, metrics={"a": 1.0})]}
    changes, notes = compare.check_baseline([gone], str(tmp_path))
    assert [(c[2], c[4], c[5], c[6]) for c in changes] == [("one", "b", 2.0, None)] and notes == []


# --- a comparison a script can trust (issue 23, item 4) ----------------------------------------------------


def _short_scene(tmp_path, name="box-resting", duration=0.3):
    """A copy of built-in ``name`` that runs ``duration`` s (a TOML file: the command line takes it)."""
    from validation.builtin import scene_path

    text = scene_path(name).read_text()
    old = next(line for line in text.splitlines() if line.startswith("duration = "))
    path = tmp_path / f"{name}-short.toml"
    path.write_text(text.replace(old, f"duration = {duration}"))
    return str(path)


def _table_lines(out, scene):
    """The row lines of ``scene``'s text table in ``out``: from below the header (the line that starts with
    "configuration") to the settings block."""
    block = out[out.index(f"{scene} — "):].split("\n\n")[0].splitlines()
    first = next(k for k, line in enumerate(block) if line.startswith("configuration")) + 1
    last = next(k for k, line in enumerate(block) if line.startswith("settings ("))
    return block[first:last]


def _rows(out, scene):
    """The text table of ``scene`` in ``out``: {configuration label: its line}."""
    return {line.split("  ")[0].rstrip(" ≈"): line for line in _table_lines(out, scene)}


def test_compare_out_makes_a_folder_that_is_not_there(tmp_path, capsys):
    _needs("mujoco")
    out = tmp_path / "a" / "new" / "dir"
    assert main(["compare", _short_scene(tmp_path), "--engines", "mujoco", "--jobs", "1", "--out", str(out)]) == 0
    assert (out / "box-resting.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((out / "box-resting.json").read_text())["scene"] == "box-resting"
    assert not list(out.glob("*.tmp*"))


@pytest.mark.parametrize("where", ["file", "under-a-file"])
def test_compare_out_that_cannot_be_a_folder_is_refused_before_any_run(tmp_path, capsys, monkeypatch, where):
    def must_not_run(*args, **kwargs):
        raise AssertionError("a run started before --out was checked")

    monkeypatch.setattr(compare, "compare", must_not_run)
    blocker = tmp_path / "taken"
    blocker.write_text("a file")
    out = blocker if where == "file" else blocker / "sub"
    assert main(["compare", "ball-drop", "--engines", "mujoco", "--jobs", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("rigid compare: error: --out ") and str(out) in err and "\n" not in err


def test_compare_table_names_every_rows_version_and_says_no_baseline_was_checked(tmp_path, capsys):
    _needs("mujoco")
    from reference.simulate import package_versions
    from validation.engines import mujoco_adapter

    assert main(["compare", _short_scene(tmp_path), "--engines", "mujoco", "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    rows = _rows(out, "box-resting")
    assert "mujoco rk4" in rows and any(label.startswith("reference") for label in rows)
    for label, line in rows.items():
        version = f"reference {package_versions()['reference']}" if label.startswith("reference") else \
            f"mujoco {mujoco_adapter.version()}"
        assert version in line, line
    footer = out[out.index("box-resting — "):].split("\n\n")[0].splitlines()[-1]
    assert footer.startswith("baseline: not checked")


# A doctored baseline metric is moved by this many tolerances (BASELINE_RTOL |old| + BASELINE_ATOL): well
# outside, so only the doctoring can fail the check.
DOCTORED = 100.0


def test_check_baseline_gives_each_row_a_verdict_and_fails_on_a_doctored_metric(tmp_path, capsys):
    _needs("mujoco")
    scene = _short_scene(tmp_path)
    base = tmp_path / "baselines"
    argv = ["compare", scene, "--engines", "mujoco", "--jobs", "1", "--baselines", str(base)]
    assert main(argv + ["--save-baseline"]) == 0
    capsys.readouterr()
    assert main(argv + ["--check-baseline"]) == 0  # engines are deterministic: the same run passes
    out = capsys.readouterr().out
    verdicts = {label: line.split()[-1] for label, line in _rows(out, "box-resting").items()}
    assert all(v == "pass" for label, v in verdicts.items() if label.startswith("mujoco")), verdicts
    assert all(v == "—" for label, v in verdicts.items() if label.startswith("reference")), verdicts

    (path,) = base.glob("mujoco-*.json")
    doc = json.loads(path.read_text())
    metrics = doc["scenes"]["box-resting"]["mujoco euler"]
    old = metrics["energy change [J]"]
    metrics["energy change [J]"] = old + DOCTORED * (compare.BASELINE_RTOL * abs(old) + compare.BASELINE_ATOL)
    path.write_text(json.dumps(doc))
    assert main(argv + ["--check-baseline"]) == 1
    out = capsys.readouterr().out
    rows = _rows(out, "box-resting")
    assert rows["mujoco euler"].endswith("moved: 1 metric") and rows["mujoco rk4"].endswith("pass")
    assert "box-resting, mujoco euler (mujoco" in out and "energy change [J]" in out
    assert main(argv + ["--check-baseline", "--json"]) == 1
    result = json.loads(capsys.readouterr().out)["results"][0]
    assert {r["label"]: r["baseline"] for r in result["rows"]}["mujoco euler"] == "moved: 1 metric"


def test_check_baseline_without_a_stored_baseline_fails_and_says_so(tmp_path, capsys):
    _needs("mujoco")
    assert main(["compare", _short_scene(tmp_path), "--engines", "mujoco", "--jobs", "1", "--check-baseline",
                 "--baselines", str(tmp_path / "none")]) == 1
    out = capsys.readouterr().out
    rows = _rows(out, "box-resting")
    assert rows["mujoco rk4"].endswith("no baseline")
    assert "0 of 4 engine rows pass, 4 do not" in out  # mujoco defaults, rk4, euler, implicitfast


def test_the_best_run_held_against_itself_is_zero_and_another_method_is_not():
    """The reference's best row is the run every other row is measured from: its distances are exactly 0 (not
    the 1e-16 rad round-off of R Rᵀ); the scene's own rk4 run is a real, small distance from it."""
    scene = builtin.resolve("tennis-racket").replace(duration=1.0)
    result = compare.compare(scene, engines=())
    best, = [r for r in result["rows"] if r["label"] == result["best"]]
    assert best["metrics"]["COM vs best [m]"] == 0.0 and best["metrics"]["orientation vs best [rad]"] == 0.0
    other = [r for r in result["rows"] if r["label"] != result["best"]]
    assert other and all(r["metrics"]["orientation vs best [rad]"] > 0.0 for r in other)
    assert "0.000e+00" in _table_lines(compare.format_table(result), scene.name)[0]
