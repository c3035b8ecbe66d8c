"""What a fresh read of the report found, each fixed where it appears: the engines figure's caption names the
line that hides another by the colours the figure draws; the stack figure draws MuJoCo in MuJoCo's colours and
no other method's; the work-precision text says which integrators each sweep runs (rkmk4 not on the racket, and
why); a tiny difference between Euler and symplectic Euler prints its size; the corner drop's description is
matched to half a unit in its last written digit; and docs/engines.md speaks to the reader with the figures the
report measured."""

from __future__ import annotations

import inspect
import json
import os
import re

import matplotlib.colors as mcolors
import numpy as np
import pytest

from validation import builtin
from validation.plots import METHOD_COLORS, SPARE_COLORS, method_color
from validation.report import collisions, engines, stability, work_precision

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _page(name):
    with open(os.path.join(ROOT, "docs", name), encoding="utf-8") as f:
        return " ".join(f.read().split())  # white space folded: a sentence may run over a line break


def _results():
    with open(os.path.join(ROOT, "docs", "report", "results.json"), encoding="utf-8") as f:
        return json.load(f)


# --- 1. engines.png: which line hides which, in the figure's colours ------------------------------------------


def _curves(hidden_pair=True):
    """Made-up error curves in the section's draw order: mujoco defaults and pybullet on one line (or apart)."""
    t = np.linspace(0.0, 2.0, 21)
    euler = 1e-4 * (1.0 + t)
    return {"mujoco RK4": (t, 1e-12 * t), "mujoco defaults": (t, euler), "pybullet defaults": (t, 1e-2 * (1.0 + t)),
            "pybullet": (t, euler * (1.0 if hidden_pair else 3.0)), "reference rk4": (t, 1e-13 * t)}


def test_engines_caption_says_which_line_hides_which_in_the_method_colours():
    caption = engines.figure_caption(_curves(), 2.0)
    under, over = engines.colour_name("mujoco defaults"), engines.colour_name("pybullet")
    # the words are METHOD_COLORS' names, not typed: "dark violet" is "darkviolet"
    assert under.replace(" ", "") == METHOD_COLORS["mujoco defaults"]
    assert over.replace(" ", "") == METHOD_COLORS["pybullet"]
    assert f"the {under} line of mujoco defaults is under the {over} one of pybullet" in caption
    assert "gold" not in caption and "slate-grey" not in caption
    assert f"pybullet defaults ({engines.colour_name('pybullet defaults')})" in caption


def test_engines_caption_claims_no_hidden_line_when_the_curves_differ():
    assert engines.hidden_lines(_curves(hidden_pair=False)) == []
    caption = engines.figure_caption(_curves(hidden_pair=False), 2.0)
    assert " is under " not in caption and "every configuration's line is visible" in caption


def test_mujoco_defaults_is_hidden_under_the_tuned_pybullet_on_the_spinning_projectile():
    """The real run: MuJoCo's default Euler and the tuned pybullet take the same semi-implicit Euler step, and
    pybullet, drawn later, hides it."""
    pytest.importorskip("mujoco")
    pytest.importorskip("pybullet")
    import reference as rb
    from reference.algebra import rotation_angle_between
    from validation import engines as adapters

    scene = builtin.resolve("spinning-projectile")
    exact = rb.simulate(scene, integrator="exact")
    curves = {}
    for label, engine, options, _ in engines.ENGINE_RUNS:
        traj = adapters.run(scene, engine=engine, **options)
        curves[label] = (traj.t, rotation_angle_between(traj.R[:, 0], exact.R[:, 0]))
    assert engines.hidden_lines(curves) == [("mujoco defaults", "pybullet")]


# --- 2. stability-stack-contact.png: MuJoCo's colours, and none of another method's ---------------------------


def _study():
    t = np.linspace(0.0, 3.0, 301)
    dz = -1e-3 * (1.0 + np.sin(10 * t))
    return {"dt": 1e-2, "taus": [0.02, 0.05, 0.1],
            "series": {"tuned (τ = 10 dt = 0.1 s, ε-damped)": (t, dz),
                       "defaults (Euler, time constant 0.02 s, ζ = 1)": (t, 0.5 * dz),
                       "tuned at dt = 0.001 s (τ held at 0.1 s)": (t, 0.2 * dz)},
            "drift": {"ε-damped": [1e-3, 2e-3, 3e-3], "ζ = 1": [2e-3, 3e-3, 4e-3]},
            "still_moving": {"ε-damped": [1e-4, 2e-4, 3e-4]}}


def test_stack_figure_draws_mujoco_in_its_own_colours_and_no_other_methods():
    fig = stability._stack_figure(_study())
    mujoco = {mcolors.to_rgb(c) for k, c in METHOD_COLORS.items() if k.startswith("mujoco")}
    others = {mcolors.to_rgb(c) for k, c in METHOD_COLORS.items() if not k.startswith("mujoco")}
    others |= {mcolors.to_rgb(c) for c in SPARE_COLORS}
    lines = [ln for ax in fig.axes for ln in ax.get_lines() if not ln.get_label().startswith("_")]
    assert lines
    for ln in lines:
        rgb = mcolors.to_rgb(ln.get_color())
        assert rgb not in others, f"{ln.get_label()!r} is drawn in another method's colour {ln.get_color()}"
        label = ln.get_label()
        if label.startswith(("tuned", "defaults", "ε-damped")):
            assert rgb in mujoco, f"{label!r}: a MuJoCo run not in a MuJoCo colour"
    # the finer step's run is the tuned configuration's colour, told apart by its line style
    by_label = {ln.get_label(): ln for ln in lines}
    fine = by_label["tuned at dt = 0.001 s (τ held at 0.1 s)"]
    tuned = by_label["tuned (τ = 10 dt = 0.1 s, ε-damped)"]
    assert fine.get_color() == tuned.get_color() == method_color("mujoco rk4")
    assert fine.get_linestyle() != tuned.get_linestyle()


# --- 3. work precision: which integrators each sweep runs ----------------------------------------------------


def test_work_precision_text_names_the_integrators_each_sweep_runs_and_why_rkmk4_is_not_on_the_racket():
    scenes = [builtin.resolve(name) for name in work_precision.SWEEP_SCENES]
    text = work_precision.swept_sentence(scenes)
    racket = builtin.resolve("tennis-racket")
    assert "rkmk4" not in work_precision.swept_methods(racket)
    assert re.search(r"on tennis-racket all but rkmk4 \([^)]*rkmk4 is left out to keep the section within", text)
    spin = work_precision.swept_methods(builtin.resolve("major-axis-spin"))
    assert "rkmk4" not in spin and "rk4_body" not in spin  # left to the racket and the projectile
    assert re.search(r"on major-axis-spin all but rk4_body and rkmk4 \([^)]*rk4_body and rkmk4 are left out", text)
    assert {"rkmk4", "rk4_body"} <= set(work_precision.swept_methods(builtin.resolve("spinning-projectile")))
    for scene in scenes:  # every scene named with exactly the methods it sweeps
        assert scene.name in text
    assert "Every reference integrator runs" not in inspect.getsource(work_precision.section)
    assert "swept_sentence(" in inspect.getsource(work_precision.section)


def test_work_precision_sweeps_the_methods_its_text_names(monkeypatch):
    """The section hands each sweep ``swept_methods``' list: the text and the figures cannot part."""
    seen = {}

    class Stop(Exception):
        pass

    def fake_sweep(scene, methods=None, **kwargs):
        seen[scene.name] = methods
        raise Stop

    monkeypatch.setattr(work_precision.sweep, "sweep", fake_sweep)
    with pytest.raises(Stop):
        work_precision.section(lambda message: None)
    first = builtin.resolve(work_precision.SWEEP_SCENES[0])
    assert seen == {first.name: work_precision.swept_methods(first)}


# --- 5. a small difference shows its size --------------------------------------------------------------------


def test_percent_shows_a_small_difference_and_keeps_one_decimal_above_a_twentieth():
    assert collisions.percent(2.3e-7) == "2.3e-05 %"
    assert collisions.percent(0.0) == "0 %"
    assert collisions.percent(0.023) == "2.3 %"
    text = collisions._euler_overlap_text({1e-4: 2.3e-7, 1e-2: 0.023})
    assert "2.3e-05 % at dt = 0.0001 s" in text and "2.3 % at dt = 0.01 s" in text
    assert "0.0 %" not in text


# --- 6. the corner drop's description, to half a unit in its last written digit ------------------------------


def test_a_value_matches_a_written_number_when_it_rounds_to_its_digits():
    assert collisions.matches_written(0.3192754283502003, 0.319275)  # 4.3e-7 ≤ 5e-7
    assert collisions.matches_written(-2.8304495141470873, -2.83045)
    assert not collisions.matches_written(3.614771925499001, 3.61478)  # rounds to 3.61477
    assert collisions.matches_written(3.614771925499001, 3.61477)
    assert collisions.matches_written(12.34, 12.3) and not collisions.matches_written(12.36, 12.3)  # 1 decimal
    assert not collisions.matches_written(float("nan"), 1.0)


def test_every_row_of_the_corner_table_matches_its_description_and_none_is_called_misprinted():
    # the scene's description gave Δp = 3.61478 where the closed form 3.6147719255 rounds to 3.61477 (found by
    # the stated rule, half a unit in the last written digit; the description is corrected)
    w = collisions.Workload(corner_duration=0.4)  # the first impact is at 0.319 s
    md = collisions.corner(lambda message: None, w).markdown
    for quantity in ("impact time", "v_rel⁻", "Δp", "ΔE"):
        line = next(line for line in md.splitlines() if line.startswith(f"| {quantity}"))
        assert line.rstrip(" |").endswith(collisions.verdict(True)), line
    assert "is not the closed form" not in md


def test_a_description_that_rounds_wrongly_is_said_to(monkeypatch):
    monkeypatch.setitem(collisions.CORNER_DESCRIPTION, "impulse", 3.61478)
    w = collisions.Workload(corner_duration=0.4)
    md = collisions.corner(lambda message: None, w).markdown
    row = next(line for line in md.splitlines() if line.startswith("| Δp"))
    assert row.rstrip(" |").endswith(collisions.verdict(False))
    assert "its Δp = 3.61478 is not the closed form 3.614771925 rounded to its digits" in md


# --- 7. docs/engines.md speaks to the reader, with the report's figures -------------------------------------


def test_engines_page_says_what_the_tumbling_figures_are():
    page = _page("engines.md")
    assert "Done-when" not in page
    assert "largest orientation error against the exact motion on the tumbling projectile" in page


def test_engines_page_gives_pybullets_first_bounce_as_its_restitution_and_its_apex_from_the_results():
    ec = _results()["sections"]["engine-contact"]
    misses = [100 * (row["pybullet"] / row["restitution"] - 1) for row in ec["restitution_mapping"]]
    at_one = next(m for m, row in zip(misses, ec["restitution_mapping"]) if row["restitution"] == 1.0)
    at_half = next(m for m, row in zip(misses, ec["restitution_mapping"]) if row["restitution"] == 0.5)

    def apex_miss(scene):
        s = ec["scenes"][scene]
        got = next(r for r in s["rows"] if r["label"] == "pybullet")["metrics"]["bottom apex 1 [m]"]
        return 100 * (got / s["expected"]["bottom apex 1 [m]"] - 1)

    drop, half = apex_miss("ball-drop"), apex_miss("bouncing-ball-05")
    assert min(misses) > 0 and drop > 0 and half > 0  # all high, as the page says
    page = _page("engines.md")
    assert (f"the ε it achieves on the first bounce is within {min(misses):.1f}–{max(misses):.1f} % of the scene's "
            f"({at_one:.1f} % high at ε = 1, {at_half:.1f} % at ε = 0.5), while that bounce's apex misses by "
            f"{drop:.1f} % (ball-drop) and {half:.1f} % (bouncing-ball-05), both high") in page
    assert "the first bounce is within 3 %" not in page


# --- 4. the grey event ticks are mentioned only where some are visible ---------------------------------------
# (validation/plots.py's comparison_figure names the ticks only when some fall after t = 0 in the window)


def _reference_only(name):
    from validation import compare

    scene = builtin.resolve(name)
    return compare.compare(scene, engines=()), scene


def test_cradle_touching_title_does_not_name_grey_ticks_that_all_sit_at_t0():
    from validation.plots import _events, comparison_figure

    result, scene = _reference_only("cradle-touching")
    assert _events(result) and all(e.time == 0.0 for e in _events(result))
    assert "grey" not in comparison_figure(result, scene).axes[0].get_title()


def test_ball_drop_title_names_the_grey_ticks_it_draws_after_t0():
    from validation.plots import comparison_figure

    result, scene = _reference_only("ball-drop")
    assert "grey: the reference's contact events" in comparison_figure(result, scene).axes[0].get_title()


def test_a_free_flight_sweeps_caption_names_the_integrators_it_does_not_sweep(monkeypatch):
    """The racket's figure says rkmk4 is not swept there, the stable spin's rk4_body and rkmk4; the projectile's,
    which sweeps every one, says none."""
    import matplotlib.pyplot as plt

    captions = {}

    class Stop(Exception):
        pass

    def fake_sweep(scene, methods=None, **kwargs):
        return {"points": [], "dts": [scene.dt]}

    def record(name, fig, caption):
        plt.close(fig)
        captions[name] = caption

    def stop(**kwargs):
        raise Stop

    monkeypatch.setattr(work_precision, "SWEEP_SCENES", ("tennis-racket", "major-axis-spin", "spinning-projectile"))
    monkeypatch.setattr(work_precision.sweep, "sweep", fake_sweep)
    monkeypatch.setattr(work_precision.sweep, "figure", lambda result: plt.figure())
    monkeypatch.setattr(work_precision.sweep, "undrawn", lambda result: [])
    for helper in ("_paragraph", "_timing_table", "_settings_table", "engine_settings"):
        monkeypatch.setattr(work_precision, helper, lambda *args, **kwargs: [])
    monkeypatch.setattr(work_precision, "Figure", record)
    monkeypatch.setattr(work_precision.race, "race", stop)
    with pytest.raises(Stop):
        work_precision.section(lambda message: None)
    assert "Not swept here: rkmk4" in captions["work-precision-tennis-racket"]
    assert "Not swept here: rk4_body, rkmk4" in captions["work-precision-major-axis-spin"]
    assert "Not swept here" not in captions["work-precision-spinning-projectile"]
