"""Baselines store each run's dt, duration and settings beside its metrics, and a check reports a changed
setting as a changed setting — not as a metric regression (issue 24). Older baseline files, which hold metrics
only, are still read: their rows say "settings not recorded" instead of failing.

Most tests use hand-made rows (no engine needed); one runs MuJoCo through the command line.
"""

import json

import pytest

from validation import compare
from validation.cli import main
from validation.cli.compare import format_changes

SETTINGS = {"integrator": "mujoco RK4", "cone": "elliptic", "solref": [-98696.0, -44.4], "contact_time": 0.01}


def _result(scene="one", metrics=None, settings=None, dt=1e-3, duration=2.0, label="mujoco rk4"):
    row = {"label": label, "engine": "mujoco", "version": "9.9.9", "metrics": metrics or {"a": 1.0, "b": 2.0},
           "errors": {}, "seconds": 0.0, "approximate": [], "dt": dt, "duration": duration,
           "settings": dict(SETTINGS if settings is None else settings), "tuning": "tuned"}
    return {"scene": scene, "rows": [row]}


def test_baseline_round_trips_settings_and_dt(tmp_path):
    (path,) = compare.save_baseline([_result()], str(tmp_path))
    doc = json.loads(open(path).read())
    assert doc["format"] == compare.BASELINE_FORMAT
    assert doc["runs"]["one"]["mujoco rk4"] == {"dt": 1e-3, "duration": 2.0, "settings": SETTINGS}
    assert doc["scenes"]["one"]["mujoco rk4"] == {"a": 1.0, "b": 2.0}  # the metrics where they always were
    assert compare.check_baseline([_result()], str(tmp_path)) == ([], [])
    assert compare.baseline_verdicts([_result()], [], str(tmp_path)) == {"one": {"mujoco rk4": "pass"}}


def test_a_baseline_says_where_and_when_it_was_made(tmp_path):
    # so that it pairs with a report, whose header gives the same commit and machine
    import datetime

    from validation import provenance

    (path,) = compare.save_baseline([_result()], str(tmp_path))
    made = json.loads(open(path).read())["made"]
    assert made["commit"] == provenance.commit() and made["machine"] == provenance.machine()
    assert made["date"] == datetime.date.today().isoformat()


def test_a_changed_setting_is_reported_as_a_setting_not_as_a_regression(tmp_path):
    compare.save_baseline([_result()], str(tmp_path))
    changed = _result(settings={**SETTINGS, "cone": "pyramidal"}, metrics={"a": 1.5, "b": 2.0})
    changes, notes = compare.check_baseline([changed], str(tmp_path))
    kinds = {(c.kind, c.metric) for c in changes}
    assert kinds == {("setting", "cone"), ("metric", "a")} and notes == []
    setting = next(c for c in changes if c.kind == "setting")
    assert (setting.old, setting.new) == ("elliptic", "pyramidal")
    verdict = compare.baseline_verdicts([changed], changes, str(tmp_path))["one"]["mujoco rk4"]
    assert verdict == "settings changed: cone; 1 metric moved with them"
    text = format_changes(changes)
    assert "settings changed: cone: 'elliptic' -> 'pyramidal'" in text
    assert "moved with them: a: 1.0 -> 1.5" in text and "with the same settings" not in text


def test_a_changed_dt_is_a_changed_setting(tmp_path):
    compare.save_baseline([_result()], str(tmp_path))
    changes, _ = compare.check_baseline([_result(dt=5e-4)], str(tmp_path))
    assert [(c.kind, c.metric, c.old, c.new) for c in changes] == [("setting", "dt", 1e-3, 5e-4)]


def test_a_metric_that_moves_with_the_same_settings_is_a_regression(tmp_path):
    compare.save_baseline([_result()], str(tmp_path))
    changes, _ = compare.check_baseline([_result(metrics={"a": 1.5, "b": 2.0})], str(tmp_path))
    assert [(c.kind, c.metric) for c in changes] == [("metric", "a")]
    assert "1 metric(s) moved beyond tolerance with the same settings" in format_changes(changes)
    assert compare.baseline_verdicts([_result()], changes, str(tmp_path))["one"]["mujoco rk4"] == "moved: 1 metric"


def test_derived_settings_within_round_off_are_the_same():
    """A solref derived by brentq may differ in its last bit on another machine: not a changed setting."""
    assert compare.same_setting([-98696.0, -44.4], [-98696.0 * (1 + 1e-15), -44.4])
    assert not compare.same_setting([-98696.0, -44.4], [-98696.0, -40.0])
    assert not compare.same_setting("elliptic", "pyramidal") and compare.same_setting(None, None)


def test_an_old_baseline_without_settings_is_read_and_says_settings_not_recorded(tmp_path):
    """A format-1 file (metrics only, as committed before issue 24) is read: metrics are checked, settings are
    not, and the verdict and the notes say so instead of failing."""
    path = tmp_path / "mujoco-9.9.9.json"
    path.write_text(json.dumps({"engine": "mujoco", "version": "9.9.9",
                                "scenes": {"one": {"mujoco rk4": {"a": 1.0, "b": 2.0}}}}))
    changes, notes = compare.check_baseline([_result()], str(tmp_path))
    assert changes == [] and any(compare.NOT_RECORDED in n for n in notes)
    verdict = compare.baseline_verdicts([_result()], changes, str(tmp_path))["one"]["mujoco rk4"]
    assert verdict == f"pass ({compare.NOT_RECORDED})"
    moved = _result(metrics={"a": 3.0, "b": 2.0})
    changes, _ = compare.check_baseline([moved], str(tmp_path))
    assert [(c.kind, c.metric) for c in changes] == [("metric", "a")]
    # saving into it keeps its other scenes and adds the runs
    compare.save_baseline([_result(scene="two")], str(tmp_path))
    doc = json.loads(path.read_text())
    assert set(doc["scenes"]) == {"one", "two"} and set(doc["runs"]) == {"two"}


def _short_scene(tmp_path, name="box-resting", duration=0.3):
    from validation.builtin import scene_path

    text = scene_path(name).read_text()
    old = next(line for line in text.splitlines() if line.startswith("duration = "))
    path = tmp_path / f"{name}-short.toml"
    path.write_text(text.replace(old, f"duration = {duration}"))
    return str(path)


def test_check_baseline_from_the_command_line_names_a_changed_setting(tmp_path, capsys):
    pytest.importorskip("mujoco", reason="mujoco is not installed")
    scene = _short_scene(tmp_path)
    base = tmp_path / "baselines"
    argv = ["compare", scene, "--engines", "mujoco", "--jobs", "1", "--baselines", str(base)]
    assert main(argv + ["--save-baseline"]) == 0
    (path,) = base.glob("mujoco-*.json")
    runs = json.loads(path.read_text())["runs"]["box-resting"]
    assert runs["mujoco rk4"]["dt"] == 1e-3 and runs["mujoco rk4"]["settings"]["cone"] == "elliptic"
    assert runs["mujoco defaults"]["settings"]["cone"] == "pyramidal"
    capsys.readouterr()
    assert main(argv + ["--check-baseline"]) == 0
    capsys.readouterr()
    assert main(argv + ["--check-baseline", "--set", "mujoco:impratio=10"]) == 1  # exit 1: not the baseline
    out = capsys.readouterr().out
    assert "configuration(s) ran with changed settings — changed settings, not metric regressions" in out
    assert "mujoco rk4 (mujoco" in out and "settings changed: impratio: 1.0 -> 10.0" in out
    assert "with the same settings" not in out
    assert main(argv + ["--check-baseline", "--set", "mujoco:impratio=10", "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert {c["kind"] for c in doc["baseline"]["changes"]} <= {"setting", "metric"}
    verdicts = {r["label"]: r["baseline"] for r in doc["results"][0]["rows"]}
    assert verdicts["mujoco rk4"].startswith("settings changed: impratio")
