"""Figure hygiene (issue 24, item 8), checked on the figures' data, not their pixels: every line in a legend
and every legend entry a line, the legend off the data, one colour per method across figures, slope guides on
the work-precision diagram, an impact drawn as an instant, empty panels dropped, the whole run shown, and a
caption per scene that says what to look at.
"""

import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgba

import reference as rb
from reference.integrators import INTEGRATORS
from validation import builtin, compare, sweep
from validation.plots import METHOD_COLORS, comparison_figure, method_color
from validation.report import engine_contact
from validation.report.common import COLORS

OLD_CAPTION = "every configuration over time"


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def _labelled(fig):
    """Labels of the lines and collections drawn on the figure's axes (matplotlib's own '_child' ones left out)."""
    labels = []
    for ax in fig.axes:
        for artist in list(ax.get_lines()) + [c for c in ax.collections if isinstance(c, LineCollection)]:
            assert not artist.get_label().startswith("_"), f"a line without a legend entry on {ax.get_title()!r}"
            labels.append(artist.get_label())
    return labels


def _legend_texts(fig):
    assert len(fig.legends) == 1 and not any(ax.get_legend() for ax in fig.axes)  # one legend, off the axes
    return [t.get_text() for t in fig.legends[0].get_texts()]


def _colors(fig):
    return {ln.get_label(): to_rgba(ln.get_color()) for ax in fig.axes for ln in ax.get_lines()}


def _result(scene, runs):
    """A compare-like result from reference runs under the given labels and engines (no engine needed)."""
    rows = []
    for label, engine, integrator in runs:
        rows.append({"label": label, "engine": engine, "approximate": engine != "reference",
                     "traj": rb.simulate(scene, integrator=integrator)})
    return {"rows": rows}


DROP_RUNS = (("reference exact", "reference", "exact"), ("mujoco rk4", "mujoco", "rk4"),
             ("pybullet", "pybullet", "symplectic_euler"))


@pytest.fixture(scope="module")
def drop():
    scene = builtin.resolve("bouncing-ball-05").replace(duration=1.5)
    return scene, _result(scene, DROP_RUNS)


def test_every_method_has_one_colour_and_no_two_share_it():
    labels = [c.label for c in compare.COMPARED] + list(INTEGRATORS)
    assert all(method_color(label) == METHOD_COLORS[label.lower()] for label in labels)
    assert len({to_rgba(c) for c in METHOD_COLORS.values()}) == len(METHOD_COLORS)
    for name, color in COLORS.items():  # the report's integrator colours are the same table's
        assert to_rgba(METHOD_COLORS[name]) == to_rgba(color)
    assert method_color("reference rk4") == method_color("rk4") and method_color("mujoco RK4") == method_color(
        "mujoco rk4") and method_color("pybullet ≈") == method_color("pybullet")


def test_every_line_of_a_comparison_is_in_its_legend_and_every_entry_a_line(drop):
    scene, result = drop
    fig = comparison_figure(result, scene)
    labels, texts = _labelled(fig), _legend_texts(fig)
    assert set(labels) == set(texts) and len(texts) == len(set(texts))
    assert "reference's contact events" in texts  # the event ticks are one artist with one entry


def test_a_method_has_the_same_colour_in_every_panel_and_every_figure(drop):
    scene, result = drop
    fig = comparison_figure(result, scene)
    for ax in fig.axes:
        for ln in ax.get_lines():
            assert to_rgba(ln.get_color()) == to_rgba(method_color(ln.get_label()))
    diagram = sweep.figure({"scene": "x", "points": [
        {"method": "mujoco rk4", "engine": "mujoco", "dt": 1e-3, "seconds": 1e-3, "orientation_error": 1e-9,
         "timed": "C"},
        {"method": "rk4", "engine": "reference", "dt": 1e-3, "seconds": 1e-2, "orientation_error": 1e-10}]})
    colors = _colors(diagram)
    assert colors["mujoco rk4 (C)"] == _colors(fig)["mujoco rk4 ≈"] == to_rgba(METHOD_COLORS["mujoco rk4"])
    assert colors["rk4"] == to_rgba(COLORS["rk4"])


def test_an_impact_is_an_instant_not_a_ramp(drop):
    """The energy of the exact bouncing ball falls at each impact: the line breaks (NaN) at each of the reference's
    impacts instead of joining the samples either side."""
    scene, result = drop
    fig = comparison_figure(result, scene)
    energy = next(ln for ln in fig.axes[1].get_lines() if ln.get_label() == "reference exact")
    t, E = energy.get_data()
    events = result["rows"][0]["traj"].events
    assert events and np.isnan(E).sum() >= len({int(np.searchsorted(result["rows"][0]["traj"].t, e.time))
                                                for e in events})
    finite = ~np.isnan(E)
    assert np.all(np.abs(np.diff(E[finite][:5])) < 1e-9)  # flat in flight (the first samples, before the impact)


def test_an_empty_panel_is_dropped_and_the_whole_run_is_shown(drop):
    scene, result = drop
    fig = comparison_figure(result, scene)  # a ball dropped without spin: no |ω| panel
    assert len(fig.axes) == 2
    assert all(ax.get_xlim() == (0.0, scene.duration) for ax in fig.axes)
    spin = builtin.resolve("box-corner-drop").replace(duration=0.8)
    fig = comparison_figure(_result(spin, DROP_RUNS[:1]), spin)
    assert len(fig.axes) == 3 and "angular" in fig.axes[2].get_title()


def test_the_work_precision_diagram_has_labelled_slope_guides_and_a_legend_entry_per_line():
    pts = [{"method": m, "engine": e, "dt": dt, "seconds": s / dt, "orientation_error": dt ** p}
           for m, e, p, s in (("rk4", "reference", 4, 1e-5), ("euler", "reference", 1, 1e-6),
                              ("mujoco euler", "mujoco", 1, 1e-7)) for dt in (4e-3, 2e-3, 1e-3)]
    fig = sweep.figure({"scene": "x", "points": pts})
    labels, texts = _labelled(fig), _legend_texts(fig)
    assert set(labels) == set(texts)
    guides = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("guide")]
    assert [f"order {o}" in ln.get_label() for ln, o in zip(guides, sweep.SLOPE_ORDERS)] == [True] * 3
    for ln, order in zip(guides, sweep.SLOPE_ORDERS):  # each guide has the slope it names, on log–log axes
        x, y = ln.get_data()
        assert np.log(y[1] / y[0]) / np.log(x[1] / x[0]) == pytest.approx(-order)
    notes = {t.get_text() for t in fig.axes[0].texts}
    assert {f"−{o}" for o in sweep.SLOPE_ORDERS} <= notes


def test_a_method_that_diverged_everywhere_gets_no_line_and_no_entry():
    pts = [{"method": "euler", "engine": "reference", "dt": 1e-3, "seconds": float("nan"),
            "orientation_error": float("nan"), "diverged": "state not finite"},
           {"method": "rk4", "engine": "reference", "dt": 1e-3, "seconds": 0.1, "orientation_error": 1e-9}]
    texts = _legend_texts(sweep.figure({"scene": "x", "points": pts}))
    assert "euler" not in texts and "rk4" in texts


CONTACT = [n for n, _ in builtin.describe() if "contact" in builtin.resolve(n).effects]


def test_each_contact_scene_has_its_own_caption_saying_what_to_look_at():
    captions = {n: engine_contact.caption(builtin.resolve(n)) for n in CONTACT}
    assert set(engine_contact.LOOK_FOR) == set(CONTACT)  # a table entry per scene, none left over
    assert len(set(captions.values())) == len(CONTACT)
    for name, text in captions.items():
        scene = builtin.resolve(name)
        assert OLD_CAPTION not in text and "look at" in text
        assert f"t = 0 … {scene.duration:g} s" in text  # the figure shows the whole run, and says so


def test_a_sample_alone_between_two_impacts_is_drawn_as_a_point():
    """The struck ball of the cradle hits the next within the first output interval: its speed at t = 0 is a
    sample alone between the start and a break, drawn with a marker (a line alone would not show it)."""
    scene = builtin.resolve("cradle-gaps").replace(duration=0.1)
    fig = comparison_figure(_result(scene, DROP_RUNS[:1]), scene)
    speed = fig.axes[0].get_lines()[0]
    t, v = speed.get_data()
    assert np.isnan(v[1]) and v[0] == pytest.approx(1.0)
    assert speed.get_marker() == "o" and 0 in list(speed.get_markevery())
