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
    # an error that does not fall with every smaller step is not in the asymptotic range: no order
    assert math.isnan(sweep.fitted_order(dts[:3], [3.0e-8, 2.4e-8, 4.1e-8]))  # rk4_body on the racket: round-off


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


def test_sweep_refuses_a_scene_without_an_exact_answer(capsys, tmp_path):
    assert main(["sweep", "damped-spin"]) == 2
    err = capsys.readouterr().err.strip()
    assert "damping" in err and "\n" not in err
    mine = tmp_path / "mine.toml"  # a contact scene of one's own: no closed form to hold it against
    mine.write_text(builtin.scene_path("ball-drop").read_text().replace('name = "ball-drop"', 'name = "my-drop"'))
    assert main(["sweep", str(mine)]) == 2
    assert "no closed form" in capsys.readouterr().err
    assert main(["sweep", "spinning-projectile", "--repeats", "0"]) == 2


# The first apex of a drop: the reference's impacts are exact roots and its flights parabolas (rk4 and exact
# to round-off, measured 3e-15 m); the lecture's Euler errs at first order (measured 3e-3 m at dt = 1 ms).
TOL_DROP_APEX = 1e-12


def test_contact_sweep_holds_each_method_against_the_closed_form():
    scene = builtin.resolve("ball-drop").replace(duration=1.0)
    result = sweep.sweep(scene, engines=(), factors=(2.0, 1.0), repeats=1)
    assert result["quantity"] == "bottom apex 1 [m]" and result["closed_form"] == pytest.approx(0.576)
    err = {(p["method"], p.get("dt")): p["quantity_error"] for p in result["points"]}
    assert err[("exact", None)] < TOL_DROP_APEX and err[("rk4", 1e-3)] < TOL_DROP_APEX
    assert err[("euler", 1e-3)] > 1e-3 and err[("euler", 2e-3)] > err[("euler", 1e-3)]
    assert abs(result["orders"]["euler"]["measured"] - 1.0) < TOL_ORDER
    assert "bottom apex 1" in sweep.format_table(result)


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
    assert len(rows) == len(doc["points"]) and {"euler", "adaptive"} <= {r["method"] for r in rows}
    assert (tmp_path / "sweep-spinning-projectile.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob("*.tmp*"))
