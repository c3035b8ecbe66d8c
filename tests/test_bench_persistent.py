"""The bench's persistent section (``rigid bench --only persistent``): its rows and table, on a short run.
Wall times are printed by the bench, never asserted here."""

import json
import math

import numpy as np
import pytest

from validation import bench, persistent
from validation.cli import main
from validation.cli.bench import DEFAULT_SECTIONS, SECTIONS

KEYS = {"scene", "method", "engine", "persistent", "status", "message", "duration", "dt", "integrator", "repeats",
        "wall", "wall_max", "runs", "seconds_per_simulated_second", "ratio_to_mujoco", "error", "error_of",
        "energy_error", "engine_steps_wall"}


ERROR_OF = {"box-pivot": "tilt [rad]", "ball-over-edge": "centre [m]", "box-rocking": "energy after landing 1 [J]"}


@pytest.fixture(scope="module")
def rows():
    return bench.persistent_costs(repeats=1, duration=0.05)


def test_rows_have_every_figure_for_both_levels_on_both_scenes(rows):
    assert {r["scene"] for r in rows} == set(persistent.SCENES)
    for r in rows:
        assert set(r) == KEYS
        assert r["duration"] == 0.05 and r["dt"] == persistent.DT and r["repeats"] == 1
        if r["status"] == "done":
            assert r["runs"] == 1 and 0 < r["wall"] <= r["wall_max"]
            assert r["seconds_per_simulated_second"] == pytest.approx(r["wall"] / r["duration"])
            assert math.isfinite(r["energy_error"])
            # the rocking box's error is its energy after the first landing (at 0.29 s): after this short run
            assert math.isfinite(r["error"]) != (r["scene"] == "box-rocking")
            assert r["error_of"] == ERROR_OF[r["scene"]]
        else:
            assert r["message"]  # an engine that refused says why
    for scene in persistent.SCENES:
        levels = {r["persistent"]: r for r in rows if r["scene"] == scene and r["engine"] == "reference"}
        assert set(levels) == {"velocity", "acceleration"}
        vel, acc = levels["velocity"], levels["acceleration"]
        assert acc["energy_error"] < vel["energy_error"]
        assert scene == "box-rocking" or acc["error"] < vel["error"]
        mujoco = [r for r in rows if r["scene"] == scene and r["engine"] == "mujoco"]
        if mujoco and mujoco[0]["status"] == "done":
            assert mujoco[0]["ratio_to_mujoco"] == pytest.approx(1.0)
            assert vel["ratio_to_mujoco"] == pytest.approx(vel["wall"] / mujoco[0]["wall"])


def test_the_table_prints_every_row(rows):
    text = bench.format_persistent_costs(rows)
    assert "minimum of 1 interleaved runs" in text and "dt = 0.001" in text
    lines = text.splitlines()
    for r in rows:
        assert any(line.startswith(r["scene"]) and r["method"] in line for line in lines)


def test_the_answers_start_where_the_scenes_start():
    box, ball = persistent.box_scene(), persistent.ball_scene("acceleration")
    assert ball.contact.persistent == "acceleration" and box.contact.persistent == "velocity"
    R = box.initial_state().R[0]
    assert np.arctan2(R[0, 2], R[2, 2]) == pytest.approx(float(persistent.box_tilt(0.0)), abs=1e-15)
    np.testing.assert_allclose(ball.initial_state().x[0], persistent.ball_centre(0.0)[0], atol=1e-15)
    th, t = persistent.ball_leave()  # the circle meets the parabola at t*
    np.testing.assert_allclose(persistent.ball_centre([t])[0], persistent.ball_centre([t + 1e-9])[0], atol=1e-8)


def test_the_section_runs_only_when_named(monkeypatch, capsys):
    assert "persistent" in SECTIONS and "persistent" not in DEFAULT_SECTIONS
    fake = [{"scene": "box-pivot", "method": "ours rk4, velocity", "engine": "reference", "persistent": "velocity",
             "status": "done", "message": "", "duration": 0.05, "dt": 1e-3, "integrator": "rk4", "repeats": 1,
             "wall": 0.6, "wall_max": 0.6, "runs": 1, "seconds_per_simulated_second": 12.0, "ratio_to_mujoco": math.nan,
             "error": 1e-6, "error_of": "tilt [rad]", "energy_error": 1e-7, "engine_steps_wall": None}]
    monkeypatch.setattr(bench, "persistent_costs", lambda repeats, progress: fake)
    assert main(["bench", "--only", "persistent", "--repeats", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["persistent"][0]["method"] == "ours rk4, velocity" and doc["persistent"][0]["ratio_to_mujoco"] is None
    assert main(["bench", "--only", "persistent", "--repeats", "1"]) == 0
    assert "ours rk4, velocity" in capsys.readouterr().out
