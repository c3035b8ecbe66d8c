"""The report's figures and sentences that a reader found wanting: symplectic_euler visible over the lecture's
Euler on the bounces, the friction cone's legend inside the figure, the collisions intro's punctuation, the
lecture's J for inertia in the stability criteria and the backspin check, the ε mapping's contact time and the
step limit it shows, and pybullet's default damping measured as what stops its bounce."""

import math
import re

import pytest

from validation import builtin, compare, stability
from validation.report import collisions, engine_contact, friction
from validation.report import stability as report_stability


def test_symplectic_euler_is_drawn_visibly_over_euler_and_the_caption_says_how_close():
    w = collisions.Workload(bounce_integrators=("euler", "symplectic_euler"), bounce_dts=(1e-2,), fine_dt=None)
    section = collisions.bounces(lambda m: None, w)
    apex = next(f for f in section.figures if f.name == "bounce-apex")
    lines = {line.get_label(): line for ax in apex.fig.axes for line in ax.get_lines()}
    s, e = lines["symplectic_euler"], lines["euler"]
    assert s.get_marker() != e.get_marker() and s.get_linestyle() != e.get_linestyle()
    assert s.get_zorder() > e.get_zorder() and s.get_markerfacecolor() == "none"  # open: euler shows through
    assert all(ax.get_legend() is None for ax in apex.fig.axes) and apex.fig.legends  # beside the panels
    worst = collisions.euler_overlap(section.data["bounces"], "apex_relative_error")
    assert set(worst) == {1e-2} and f"{100 * worst[1e-2]:.1f} % at dt = 0.01 s" in apex.caption


def test_euler_overlap_is_the_largest_relative_difference_per_step():
    runs = [{"integrator": "euler", "dt": 1e-3, "apex": [1.0, 2.0, float("nan")]},
            {"integrator": "symplectic_euler", "dt": 1e-3, "apex": [1.1, 1.9, 5.0]}]
    assert collisions.euler_overlap({0.5: {"runs": runs}}, "apex") == {1e-3: pytest.approx(0.1)}


def test_the_friction_cones_legend_lies_inside_the_figure_and_off_the_panels():
    fig = friction._cone_figure(0.3)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
    assert len(legends) == 1  # one legend for both panels
    box, frame = legends[0].get_window_extent(renderer), fig.bbox
    assert frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 and box.y1 <= frame.y1
    for ax in fig.axes:  # below every panel
        assert box.y1 <= ax.get_window_extent(renderer).y0 + 1.0


def test_the_collisions_intro_reads_cleanly():
    text = " ".join(collisions.intro())
    assert "; —" not in text and ";  —" not in text
    assert "A dash (—) under \"meets\" marks a method held to no bound" in text


# The lecture's J is the inertia tensor; its principal moments are J1, J2, J3 here, never I1 … or I_min, and L is
# the angular momentum (not Landau's M).
CLASH = re.compile(r"\bI(?:\d|_min|_max|_e)\b|\bM²|/ I\b")


def test_the_stability_criteria_and_the_backspin_check_use_the_lectures_symbols():
    for case in stability.CASES:
        assert not CLASH.search(case.criterion), (case.name, case.criterion)
    for name, label in report_stability.METRICS.items():
        assert not CLASH.search(label), (name, label)
    assert "m V / J_e, J_e = ⅖ m r²" in open(friction.__file__, encoding="utf-8").read()  # J_e: a moment about an axis
    assert CLASH.search("L²/(2 I2)") and CLASH.search("ω_y + r μ(1 + ε) m V / I")  # the check can fail


def test_the_elastic_ball_is_one_scene():
    """The stability case runs the built-in elastic-ball (not a second elastic ball of its own under another
    height), and its metric takes the drop height from the scene."""
    case = stability.get_case("elastic-ball-200")
    assert case.scene().to_dict() == builtin.load("elastic-ball").to_dict()
    from reference.scene import scene_from_dict

    import reference as rb

    data = {**builtin.load("elastic-ball").to_dict(), "duration": 3.0}
    scene = scene_from_dict(data)
    higher = scene_from_dict({**data, "bodies": [{**data["bodies"][0], "position": [0.0, 0.0, 1.5]},
                                                 data["bodies"][1]]})
    assert stability.apex_error(scene, rb.simulate(scene, integrator="exact")) < stability.TOL_APEX
    assert stability.apex_error(higher, rb.simulate(higher, integrator="exact")) < stability.TOL_APEX
    # held against the other scene's drop height the metric fails: 0.5 m off (1.4 m against 0.9 m)
    assert stability.apex_error(scene, rb.simulate(higher, integrator="exact")) > 0.4


# MuJoCo's RK4 at a 2 ms contact: ε = 0.5 measured 0.428 at dt = 1e-3, 0.512 at 1e-4, 0.4997 at 2.5e-5 (as
# tests/test_engines_contact.py's TOL_MUJOCO_BOUNCE_FINE holds it: within 2e-3 at the finest step).
TOL_STEP_LIMIT_FINEST = 2e-3
# pybullet out of the box on ball-drop: the centre rises to 0.122 m with its damping 0.04 and to 0.696 m without,
# the closed form 0.676 m (3 % below: its contact defaults' own restitution error, measured); "kills the bounce"
# is a rebound below a quarter of the closed form's height above the resting centre (0.1 m), "bounces" one
# within 10 % of the closed form.
TOL_UNDAMPED_BOUNCE = 0.10


def test_the_mapping_step_limit_and_pybullets_damping_are_measured_and_stated():
    pytest.importorskip("mujoco")
    pytest.importorskip("pybullet")
    steps = engine_contact.step_limit(lambda m: None)
    eps = [r["restitution"] for r in steps]
    assert [r["dt"] for r in steps] == list(engine_contact.STEP_LIMIT_DTS)
    assert abs(eps[-1] - 0.5) < TOL_STEP_LIMIT_FINEST < abs(eps[0] - 0.5)
    damping = engine_contact.damping_check(lambda m: None)
    rest, closed = 0.1, damping["closed_form"]
    assert damping["with"] - rest < 0.25 * (closed - rest)
    assert abs(damping["without"] / closed - 1.0) < TOL_UNDAMPED_BOUNCE
    scene = builtin.resolve("ball-drop")
    results = {"ball-drop": compare.compare(scene)}
    found = {text.split("**")[1]: text for _, text, _ in engine_contact.findings(results, steps, damping)}
    mapping = next(t for t in found.values() if "finding contacts at step starts" in t)
    assert "τ = 2 ms" in mapping and f"{eps[-1]:.4g} at dt = 2.5e-05 s" in mapping
    pyb = next(t for t in found.values() if "What kills the bounce" in t)
    assert f"{damping['with']:.3f} m with it" in pyb and f"{damping['without']:.3f} m" in pyb
    assert not math.isnan(damping["with"])
