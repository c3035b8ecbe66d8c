"""The seeded scenes of many bodies in contact (validation.piles) and the bench section that runs them
(``rigid bench --only contact-scale``): its rows are built and bounded as documented; wall times are never
asserted."""

import json
import math

import numpy as np
import pytest

from validation import bench, piles
from validation.cli import EXIT_BAD_INPUT, main
from validation.cli.bench import DEFAULT_SECTIONS

# The narrow phase's signed distance of two faces that touch exactly carries round-off of a few ulps of the
# positions (~0.1 m): well below 1e-12 m. A pile's smallest gap by construction is 20 mm less the reach of the
# tilts and jitters (module docstring of validation.piles): several mm.
TOL_TOUCHING = 1e-12  # m
MIN_PILE_GAP = 5e-3  # m
# The project's guarantee for ours (issue 22, item 5): no box deeper than this at any output time.
TOL_OURS_DEPTH = 1e-6  # m


def test_the_same_seed_gives_the_same_scene_digit_for_digit():
    for make in (piles.pile, piles.mixed):
        a, b, other = make(18, seed=3), make(18, seed=3), make(18, seed=4)
        assert json.dumps(a.to_dict(), sort_keys=True) == json.dumps(b.to_dict(), sort_keys=True)
        assert json.dumps(a.to_dict(), sort_keys=True) != json.dumps(other.to_dict(), sort_keys=True)


@pytest.mark.parametrize("n", piles.PILE_COUNTS)
def test_a_pile_is_layers_of_three_by_three_boxes_apart_at_the_start(n):
    scene = piles.pile(n)
    boxes = [b for b in scene.bodies if not b.static]
    assert len(boxes) == n and all(b.shape == "box" and tuple(b.size) == (piles.EDGE,) * 3 for b in boxes)
    heights = sorted({round(float(b.position[2]), 9) for b in boxes})
    assert len(heights) == math.ceil(n / 9)  # one height per layer
    assert piles.min_separation(scene) > MIN_PILE_GAP  # nothing touches, let alone overlaps, at t = 0
    assert scene.dt == piles.PILE_DT and scene.contact.friction == 0.5 and scene.contact.restitution == 0.2


def test_mixed_bodies_alternate_spheres_and_boxes_and_start_apart():
    scene = piles.mixed(9)
    shapes = [b.shape for b in scene.bodies if not b.static]
    assert shapes == ["sphere", "box"] * 4 + ["sphere"]
    assert piles.min_separation(scene) > MIN_PILE_GAP


@pytest.mark.parametrize("n", piles.COLUMN_COUNTS)
def test_a_column_is_spheres_one_above_another_between_four_walls_apart_at_the_start(n):
    scene = piles.column(n)
    spheres = [b for b in scene.bodies if not b.static]
    walls = [b for b in scene.bodies if b.static]
    r, half = piles.EDGE / 2, piles.COLUMN_WIDTH / 2
    assert len(spheres) == n and all(b.shape == "sphere" and b.radius == r for b in spheres)
    assert piles.COLUMN_WIDTH == pytest.approx(3 * r)  # Horak and Trinkle's column: 3 r wide
    # four walls facing the axis at ±3r/2 and the ground, every normal pointing into the column
    assert len(walls) == 5 and all(b.shape == "plane" for b in walls)
    for b in walls:
        assert np.dot(b.normal, -np.asarray(b.position)) >= 0.0
        assert abs(np.dot(b.normal, b.position)) == pytest.approx(half if b.normal[2] == 0.0 else 0.0)
    heights = [float(b.position[2]) for b in spheres]
    assert np.all(np.diff(heights) == pytest.approx(piles.COLUMN_PITCH))
    # each sphere inside the column's play and nothing touches at t = 0 (neighbours 0.2 r apart at least, the
    # walls as far as the jitter leaves)
    assert all(abs(c) < half - r for b in spheres for c in b.position[:2])
    assert piles.min_separation(scene) > 0.0
    assert (scene.dt, scene.contact.friction, scene.contact.restitution) == (1e-2, 0.3, 0.0)


def test_the_tower_and_the_row_touch_without_overlapping():
    for scene in (piles.tower(10), piles.row(100)):
        assert abs(piles.min_separation(scene)) <= TOL_TOUCHING  # resting: touching, not apart, not inside
    tower = piles.tower(10)
    assert [float(b.position[2]) for b in tower.bodies[:-1]] == pytest.approx(
        [piles.EDGE / 2 + piles.EDGE * k for k in range(10)])


def test_min_separation_sees_an_overlap():
    scene = piles.tower(2)
    state = scene.initial_state()
    x = np.array(state.x)
    x[1, 2] -= 0.01  # the upper cube 10 mm into the lower one
    assert piles.min_separation(scene, type(state)(x=x, R=state.R, p=state.p, L=state.L)) == pytest.approx(-0.01)


def test_a_generated_scene_written_as_a_file_reads_back_the_same(tmp_path):
    from reference.scene import load_scene

    for scene in (piles.pile(9, seed=1), piles.tower(10), piles.mixed(9)):
        path = tmp_path / f"{scene.name}.toml"
        path.write_text(piles.to_toml(scene), encoding="utf-8")
        again = load_scene(path)
        assert json.dumps(again.to_dict(), sort_keys=True) == json.dumps(scene.to_dict(), sort_keys=True)


def test_scenes_lists_each_kind_in_order_and_refuses_an_unknown_one():
    made = piles.scenes(("pile", "tower", "row", "mixed", "column"), counts=(4, 9), column_counts=(1, 15))
    assert [(k, s.name) for k, s in made] == [("pile", "pile-4"), ("pile", "pile-9"), ("tower", "tower-10"),
                                              ("row", "row-100"), ("mixed", "mixed-9"), ("column", "column-1"),
                                              ("column", "column-15")]
    with pytest.raises(ValueError, match="known"):
        piles.scenes(("heap",))


def test_a_contact_scale_row_has_every_figure_of_every_method():
    """Four boxes for 60 ms (the first layer lands at ~45 ms): every engine and each of our integrators ran to
    the end, with the figures the section reports; ours is no deeper than the project's guarantee."""
    row = bench.contact_scale_row("pile", piles.pile(4), duration=0.06, cap=600.0, repeats=1)
    assert row["scene"] == "pile-4" and row["bodies"] == 4 and row["duration"] == 0.06
    assert list(row["methods"]) == ["mujoco rk4", "pybullet"] + [f"ours {n}" for n in bench.SCALE_INTEGRATORS]
    for label, s in row["methods"].items():
        assert s["status"] == "done" and s["t_reached"] == pytest.approx(0.06), label
        assert s["steps"] == 60 and s["seconds_per_simulated_second"] > 0
        assert s["slowest_over_median"] >= 1.0
        assert s["ratio_to_mujoco"] == pytest.approx(
            s["seconds_per_simulated_second"] / row["methods"]["mujoco rk4"]["seconds_per_simulated_second"])
        assert s["max_penetration"] >= 0.0 and s["max_energy_rise"] >= 0.0  # the start itself counts: rise ≥ 0
    for name in bench.SCALE_INTEGRATORS:
        assert row["methods"][f"ours {name}"]["max_penetration"] <= TOL_OURS_DEPTH


def test_a_run_of_ours_over_the_cap_is_reported_with_the_time_it_reached():
    run = bench.run_ours(piles.pile(4), "symplectic_euler", duration=0.2, cap=0.0)
    summary = run.summary()
    assert summary["status"] == "over the cap" and "over the cap at t = " in summary["message"]
    assert summary["t_reached"] < 0.2


def test_the_section_is_not_in_the_default_run_and_its_json_has_the_rows(capsys):
    assert "contact-scale" not in DEFAULT_SECTIONS
    assert main(["bench", "--only", "contact-scale", "--scenes", "tower", "--duration", "0.03", "--repeats", "1",
                 "--integrators", "symplectic_euler", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    (row,) = doc["contact_scale"]["rows"]
    assert row["scene"] == "tower-10" and set(row["methods"]) == {"mujoco rk4", "pybullet", "ours symplectic_euler"}
    assert doc["contact_scale"]["blas"] and set(doc["contact_scale"]["openblas_env"]) == set(bench.OPENBLAS_ENV)
    text = bench.format_contact_scale(doc["contact_scale"])
    assert "tower-10" in text and "ours symplectic_euler" in text and "growth exponent" in text


def test_the_section_runs_ours_at_each_level_asked_for(capsys):
    """--persistent: a row of ours per integrator and level, each run to the end."""
    assert main(["bench", "--only", "contact-scale", "--scenes", "tower", "--duration", "0.03", "--repeats", "1",
                 "--integrators", "symplectic_euler", "--persistent", "velocity", "acceleration", "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)["contact_scale"]["rows"]
    ours = {label: s for label, s in row["methods"].items() if label.startswith("ours")}
    assert set(ours) == {"ours symplectic_euler, velocity", "ours symplectic_euler, acceleration"}
    assert all(s["status"] == "done" for s in ours.values())


def test_a_run_of_ours_at_a_level_is_that_level():
    seen = []

    def fake(scene, integrator, duration, cap, blas_threads, label=None):
        seen.append((scene.contact.persistent, label))
        return bench.ScaleRun(label)

    import unittest.mock

    with unittest.mock.patch.object(bench, "run_ours", fake), unittest.mock.patch.object(
            bench, "run_engine", lambda scene, engine, duration: bench.ScaleRun(engine)):
        bench.contact_scale_row("tower", piles.tower(), integrators=("rk4",), engines=(), repeats=1,
                                levels=(None, "acceleration"))
    assert seen == [(piles.tower().contact.persistent, "ours rk4"), ("acceleration", "ours rk4, acceleration")]


@pytest.mark.parametrize("bad", [["--cap", "0"], ["--duration", "-1"], ["--integrators", "adaptive"]])
def test_bad_contact_scale_options_are_one_line(capsys, bad):
    assert main(["bench", "--only", "contact-scale", *bad]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and bad[0] in err


def _row(kind, n, figures):
    """A made-up contact_scale row: {label: (status, wall per simulated second)}."""
    return {"scene": f"{kind}-{n}", "kind": kind, "bodies": n, "methods": {
        label: {"status": status, "seconds_per_simulated_second": value} for label, (status, value) in figures.items()}}


def test_the_growth_exponent_is_fitted_per_kind_over_the_runs_that_reached_the_end():
    # wall ∝ N² for "ours" over the columns, ∝ N for the engine; a run over the cap is left out of the fit
    rows = [_row("column", n, {"mujoco rk4": ("done", 0.01 * n), "ours rk4": ("done", 3.0 * n * n)}) for n in (1, 2, 4)]
    rows.append(_row("column", 8, {"mujoco rk4": ("done", 0.08), "ours rk4": ("over the cap", 1.0)}))
    rows.append(_row("pile", 4, {"mujoco rk4": ("done", 0.1), "ours rk4": ("done", 5.0)}))
    column = bench.growth_exponents(rows, "column")
    assert column["ours rk4"]["exponent"] == pytest.approx(2.0) and column["ours rk4"]["over"] == [1, 2, 4]
    assert column["mujoco rk4"]["exponent"] == pytest.approx(1.0) and column["mujoco rk4"]["over"] == [1, 2, 4, 8]
    assert math.isnan(bench.growth_exponents(rows, "pile")["ours rk4"]["exponent"])  # one pile: no slope


def test_the_plot_draws_each_kind_run_at_several_counts_and_refuses_none(tmp_path):
    rows = [_row("column", n, {"mujoco rk4": ("done", 0.01 * n), "ours rk4": ("done", 3.0 * n)}) for n in (1, 2, 4)]
    rows.append(_row("column", 8, {"mujoco rk4": ("done", 0.08), "ours rk4": ("over the cap", 20.0)}))
    result = {"duration": 1.0, "rows": rows}
    path = tmp_path / "scale.png"
    bench.plot_contact_scale(result, path)
    assert path.stat().st_size > 0
    with pytest.raises(ValueError, match="two or more counts"):
        bench.plot_contact_scale({"duration": 1.0, "rows": rows[:1]}, tmp_path / "none.png")
