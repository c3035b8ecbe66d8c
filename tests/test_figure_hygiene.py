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


# --- no legend on the data (the free-flight and collisions figures) ------------------------------------------

def _drawn(ax, artist):
    """What ``artist`` draws, in display coordinates: [(points (n, 2), joined?)], one entry per polyline (a line's
    samples, or each segment of a line collection); joined: drawn with a line style, so its segments count too."""
    from matplotlib.collections import LineCollection

    if isinstance(artist, LineCollection):
        return [(artist.get_transform().transform(np.asarray(seg, dtype=float)), True)
                for seg in artist.get_segments()]
    xy = artist.get_transform().transform(np.asarray(artist.get_xydata(), dtype=float))
    return [(xy, artist.get_linestyle() not in ("None", "", " ", "none"))]


def _segments_cross(p, q, box):
    """Which segments p[k]→q[k] (display coordinates, (n, 2) each) pass through the open rectangle ``box``: the
    part of each inside the box's x and y slabs (Liang–Barsky) is not empty."""
    lo, hi = np.zeros(len(p)), np.ones(len(p))
    d = q - p
    for axis, (a, b) in enumerate(((box.x0, box.x1), (box.y0, box.y1))):
        with np.errstate(divide="ignore", invalid="ignore"):
            t0, t1 = (a - p[:, axis]) / d[:, axis], (b - p[:, axis]) / d[:, axis]
        flat = d[:, axis] == 0
        inside = (p[:, axis] > a) & (p[:, axis] < b)
        lo = np.where(flat, np.where(inside, lo, np.inf), np.maximum(lo, np.minimum(t0, t1)))
        hi = np.where(flat, np.where(inside, hi, -np.inf), np.minimum(hi, np.maximum(t0, t1)))
    return lo < hi


def _covers(ax, artist, box):
    """Whether ``box`` covers a point or a segment that ``artist`` draws inside ``ax`` (NaN breaks left out; what
    lies outside the axes is clipped, so only the part inside the axes counts)."""
    frame = ax.bbox
    clip = type(box).from_extents(max(box.x0, frame.x0), max(box.y0, frame.y0), min(box.x1, frame.x1),
                                  min(box.y1, frame.y1))
    if clip.x0 >= clip.x1 or clip.y0 >= clip.y1:
        return False
    for xy, joined in _drawn(ax, artist):
        ok = np.all(np.isfinite(xy), axis=1)
        pts = xy[ok]
        if np.any((pts[:, 0] > clip.x0) & (pts[:, 0] < clip.x1) & (pts[:, 1] > clip.y0) & (pts[:, 1] < clip.y1)):
            return True
        if joined and len(xy) > 1:
            both = ok[:-1] & ok[1:]
            if np.any(_segments_cross(xy[:-1][both], xy[1:][both], clip)):
                return True
    return False


def legends_on_data(fig):
    """[(legend's first entry, line label)] for every legend box (the figure's and the axes') that covers a drawn
    point or segment of some line or line collection: empty when every legend lies off the data."""
    from matplotlib.collections import LineCollection

    if not hasattr(fig.canvas, "get_renderer"):  # a figure closed by pyplot (the fixture above) has lost its canvas
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert legends, "the figure has no legend"
    found = []
    for legend in legends:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            artists = list(ax.get_lines()) + [c for c in ax.collections if isinstance(c, LineCollection)]
            found += [(legend.get_texts()[0].get_text(), a.get_label()) for a in artists if _covers(ax, a, box)]
    return found


def test_the_helper_finds_a_legend_on_the_data():
    """The check can fail: a legend put in the middle of a line is found, one beside the panel is not."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(layout="constrained")
    t = np.linspace(0.0, 1.0, 50)
    ax.plot(t, 0.5 + 0.0 * t, label="level")  # across the middle, sampled densely
    ax.axvline(0.95, label="vertical")  # two samples, at the bottom and the top: only its segment is inside
    ax.set_xlim(0.0, 1.0)
    ax.legend(loc="center")
    assert legends_on_data(fig) == [("level", "level")]
    ax.get_legend().remove()
    ax.legend(loc="upper right")
    assert legends_on_data(fig) == [("level", "vertical")]
    ax.get_legend().remove()
    fig.legend(loc="outside right center")
    assert legends_on_data(fig) == []


RACKET_CHECK = 3.0  # s of the tennis racket: past its first flip (~2 s), a few seconds of runs for every integrator


@pytest.fixture(scope="module")
def racket_runs():
    from validation.report import free_flight

    racket = builtin.resolve("tennis-racket").replace(duration=RACKET_CHECK)
    runs, seconds = free_flight._racket_runs(lambda m: None, racket)
    return racket, runs, seconds


def _figure(section, name):
    return next(f for f in section.figures if f.name == name)


def test_the_free_flight_legends_lie_off_the_data(racket_runs):
    from validation.report import free_flight

    racket, runs, seconds = racket_runs
    for section, name in ((free_flight.conservation(racket, runs, seconds), "conservation"),
                          (free_flight.orthonormality(lambda m: None, runs), "orthonormality"),
                          (free_flight.flip(racket, runs, seconds), "tennis-racket-flip")):
        assert legends_on_data(_figure(section, name).fig) == [], name


# A small collisions workload (a few seconds): the figures' layout does not depend on how many integrators ran
SMALL_COLLISIONS = dict(rest_integrators=("exact", "rk4", "symplectic_euler", "euler"), elastic_duration=10.0,
                        bounce_integrators=("exact", "rk4", "rkmk4"), bounce_dts=(1e-2,), fine_dt=None)


@pytest.fixture(scope="module")
def collision_sections():
    from validation.report import collisions

    w = collisions.Workload(**SMALL_COLLISIONS)
    quiet = lambda m: None  # noqa: E731
    return {s.key: s for s in (collisions.rest(quiet, w), collisions.elastic(quiet, w), collisions.corner(quiet, w),
                               collisions.bounces(quiet, w), collisions.steps(quiet, w))}


@pytest.mark.parametrize("part, name", [("rest", "rest"), ("elastic", "elastic"), ("corner", "corner-energy"),
                                        ("bounces", "bounce-apex"), ("steps", "kollisionsart")])
def test_the_collisions_legends_lie_off_the_data(collision_sections, part, name):
    assert legends_on_data(_figure(collision_sections[part], name).fig) == []


def test_rk4_and_rkmk4_are_both_visible_on_the_bounces_and_the_caption_says_they_coincide(collision_sections):
    """rkmk4 moves the centre of mass with rk4's tableau: the same apexes, so rkmk4 is drawn on top, dashed with
    open markers (rk4 shows through), and the caption says the two coincide."""
    from validation.report import collisions

    section = collision_sections["bounces"]
    for name in ("bounce-apex", "bounce-impact-times"):
        figure = _figure(section, name)
        for ax in figure.fig.axes:
            lines = {ln.get_label(): ln for ln in ax.get_lines()}
            top, under = lines["rkmk4"], lines["rk4"]
            np.testing.assert_array_equal(top.get_ydata(), under.get_ydata())  # the curves do coincide
            assert top.get_marker() != under.get_marker() and top.get_linestyle() != under.get_linestyle()
            assert top.get_zorder() > under.get_zorder() and top.get_markerfacecolor() == "none"
        assert "rk4 (blue dots) and rkmk4 (green, dashed, open diamonds) coincide" in figure.caption
    worst = collisions.overlap(section.data["bounces"], "apex_relative_error", "rkmk4", "rk4")
    assert worst == {1e-2: 0.0}
