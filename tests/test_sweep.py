"""``rigid sweep``: the work-precision points, the fitted orders, and the command's files and errors.

No test asserts a wall time (a benchmark prints them); the tests check what was measured against what, and
that the errors behave as the methods' orders say.
"""

import csv
import json
import math

import numpy as np
import pytest

from validation import builtin, sweep
from validation.cli import main

# Slopes over dt = 4, 2, 1 × 1 ms on 0.5 s of the spinning projectile: the largest steps are not yet in the
# asymptotic range (|ω| dt up to 0.03), measured 0.85–0.88 for the first-order methods, 3.5–3.6 for RK4-type
# ones and 1.74 for splitting over 2 s; 0.6 allows that and still tells order 1 from 2 from 4.
TOL_ORDER = 0.6


def test_fitted_order_is_the_slope_and_ignores_the_noise_floor():
    dts = [4e-3, 2e-3, 1e-3, 5e-4]
    assert sweep.fitted_order(dts, [3.0 * d**4 for d in dts]) == pytest.approx(4.0, abs=1e-12)
    floor = [3.0 * d**4 for d in dts[:2]] + [1e-15, 1e-16]  # the last two at round-off
    assert sweep.fitted_order(dts, floor) == pytest.approx(4.0, abs=1e-12)
    assert math.isnan(sweep.fitted_order(dts, [1e-15] * 4))


def test_sweep_points_and_orders_of_the_spinning_projectile():
    pytest.importorskip("mujoco")
    scene = builtin.resolve("spinning-projectile").replace(duration=0.5)
    result = sweep.sweep(scene, engines=("mujoco",), repeats=1)
    by = {}
    for p in result["points"]:
        by.setdefault(p["method"], []).append(p)
        assert p["seconds"] > 0 and p["orientation_error"] >= 0 and p["energy_error"] >= 0
    assert len(by["rk4"]) == len(sweep.STEP_FACTORS) and len(by["adaptive"]) == len(sweep.RTOLS)
    assert "exact" not in by and {"mujoco rk4", "mujoco euler", "mujoco implicitfast"} <= set(by)
    for name, o in result["orders"].items():
        assert abs(o["measured"] - o["declared"]) < TOL_ORDER, (name, o)
    # smaller steps, smaller errors, for every fixed-step method
    for name, pts in by.items():
        if "dt" in pts[0]:
            errs = [p["orientation_error"] for p in sorted(pts, key=lambda p: -p["dt"])]
            assert all(a > b for a, b in zip(errs, errs[1:])), (name, errs)


def test_sweep_refuses_a_scene_without_an_exact_motion(capsys):
    assert main(["sweep", "ball-drop"]) == 2
    err = capsys.readouterr().err.strip()
    assert "contact" in err and "\n" not in err
    assert main(["sweep", "spinning-projectile", "--repeats", "0"]) == 2


def test_sweep_writes_json_csv_and_png_whole(tmp_path, monkeypatch):
    monkeypatch.setattr(sweep, "STEP_FACTORS", (2.0, 1.0))
    monkeypatch.setattr(sweep, "RTOLS", (1e-6,))
    short = tmp_path / "short.toml"
    text = builtin.scene_path("spinning-projectile").read_text().replace("duration = 2.0", "duration = 0.2")
    short.write_text(text)
    assert main(["sweep", str(short), "--engines", "--repeats", "1", "--out", str(tmp_path), "--json"]) == 0
    doc = json.loads((tmp_path / "sweep-spinning-projectile.json").read_text())
    assert doc["versions"]["numpy"] == np.__version__ and doc["points"]
    rows = list(csv.DictReader((tmp_path / "sweep-spinning-projectile.csv").open()))
    assert len(rows) == len(doc["points"]) and rows[0]["method"] == "euler"
    assert (tmp_path / "sweep-spinning-projectile.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob("*.tmp*"))
