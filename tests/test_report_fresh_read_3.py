"""What a third fresh read of the report found in the collisions, friction and free-flight sections, each checked
on what the sections' own functions return (small workloads, a few seconds each):

1. the free-flight table's `exact` row gives exact's orientation error against the independent referee, not 0
   against itself;
2. every table of these sections states the step and the duration of its runs;
3. every bound of the collisions tables is printed with its reason;
4. the figures: no legend or label on the data (friction-isotropy, friction-tipping-fall, contact-kinds), rk4 in
   its own colour on the racket flip, slope guides on the cost axis of the convergence figure, and ω r drawn so
   that v shows through it once the sphere rolls;
5. the rule of the wall times once per section, later tables "as above";
6. the lecture's symbols: J_e for a moment about an axis, Δp for an impulse, t_end for the end time (T is the
   kinetic energy), "step sizes" for a set of dt;
7. the Kollisionsart caption counts the slow rebounds as the text does;
8. the steps the text quotes are the ones the workload ran.
"""

from __future__ import annotations

import re

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.text import Text

import reference as rb
from validation import builtin
from validation.plots import METHOD_COLORS
from validation.referee import referee_error
from validation.report import collisions, free_flight, friction
from validation.report.common import COLORS
from validation.timing import Timing

from .test_figure_hygiene import _covers, legends_on_data
from .test_report_wall_columns import COLLISIONS, DURATION_SAID, FRICTION, prose, small_convergence, tables

QUIET = lambda *a, **k: None  # noqa: E731
RACKET_DURATION = 0.5  # s of the tennis racket: long enough for exact to be off the referee by more than 0


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


# --- the sections, each built once on a small workload ------------------------------------------------------


@pytest.fixture(scope="module")
def racket():
    """The racket's conservation subsection from the five runs its text needs (each timed as one run)."""
    scene = builtin.resolve("tennis-racket").replace(duration=RACKET_DURATION)
    runs = {n: rb.simulate(scene, integrator=n) for n in ("euler", "symplectic_euler", "rk4", "rk4_body", "exact")}
    seconds = {n: Timing(0.01, 0.012, 2) for n in runs if n != "exact"}
    return scene, runs, seconds, free_flight.conservation(scene, runs, seconds)


@pytest.fixture(scope="module")
def parts():
    """The subsections of collisions and friction these tests read, by name."""
    out = {
        "collisions.bounces": collisions.bounces(QUIET, COLLISIONS),
        "collisions.rest": collisions.rest(QUIET, COLLISIONS),
        "collisions.elastic": collisions.elastic(QUIET, COLLISIONS),
        "collisions.cradles": collisions.cradles(QUIET, COLLISIONS),
        "collisions.two_boxes": collisions.two_boxes(QUIET, COLLISIONS),
        "collisions.flat": collisions.flat(QUIET, COLLISIONS),
        "collisions.bullet": collisions.bullet(QUIET, COLLISIONS),
        "friction.rolling": friction.rolling(QUIET, FRICTION),
        "friction.stop": friction.stop(QUIET, FRICTION),
        "friction.backspin": friction.backspin(QUIET, FRICTION),
        "friction.at_rest": friction.at_rest(QUIET, FRICTION),
        "friction.tipping": friction.tipping(QUIET, FRICTION),
    }
    plt.close("all")
    return out


def _figure(section, name):
    return next(f for f in section.figures if f.name == name)


# --- 1. exact against the referee ----------------------------------------------------------------------------


def test_the_racket_tables_exact_row_is_against_the_referee_not_itself(racket):
    """Against itself exact's orientation error is 0 by construction; the row gives its error against the
    independent solve of Euler's equations, as the race and the sweep do, and says so."""
    scene, runs, _, section = racket
    row = section.data["tennis_racket_final_errors"]["exact"]
    expected = referee_error(scene, runs["exact"], [0])
    assert expected > 0.0
    assert row["orientation_max"] == pytest.approx(expected, rel=1e-12) and row["orientation_against"] == "referee"
    (line,) = [ln for ln in section.markdown.splitlines() if ln.startswith("| exact |")]
    assert f"{expected:.2e} (against the referee)" in line
    assert "validation.referee" in prose(section.markdown)


# --- 2. every table states its step and its duration ---------------------------------------------------------

DT_SAID = re.compile(r"\bdt = \d")
WITH_DT = ["collisions.cradles", "collisions.two_boxes", "collisions.flat", "collisions.bullet", "friction.rolling",
           "friction.stop", "friction.backspin"]


@pytest.mark.parametrize("name", WITH_DT)
def test_every_table_states_the_step_of_its_runs(parts, name):
    found = tables(parts[name].markdown)
    assert found, name
    for header, above in found:
        assert any(h.startswith("dt") for h in header) or DT_SAID.search(above), (
            f"{name}: the table {header[:3]}… states no dt, in a column or above it: {above[-200:]!r}")


def test_the_free_flight_tables_state_the_duration_of_their_runs(racket, monkeypatch):
    convergence = small_convergence(monkeypatch)
    for section in (racket[3], convergence):
        found = tables(section.markdown)
        assert found, section.key
        for header, above in found:
            assert DURATION_SAID.search(above), (section.key, above[-200:])
            assert DT_SAID.search(above) or any("dt" in h for h in header), (section.key, header)


# --- 3. every bound with its reason --------------------------------------------------------------------------

BOUND_REASONS = {"collisions.rest": "rest", "collisions.elastic": "elastic", "collisions.cradles": "cradle",
                 "collisions.two_boxes": "conserved", "collisions.flat": "flat"}


@pytest.mark.parametrize("name", BOUND_REASONS)
def test_every_bound_is_printed_with_its_reason(parts, name):
    text = " ".join(prose(parts[name].markdown).split())
    why = collisions.WHY[BOUND_REASONS[name]]
    assert why in text, name
    # each "Bound"/"slack" the text states is followed, in the same sentence, by a reason in parentheses
    for m in re.finditer(r"(Bounds?:|slack) ", text):
        sentence = text[m.start():].split(". ")[0]
        assert "(" in sentence and why in text[m.start():m.start() + 600], (name, sentence)


# --- 4. the figures ---------------------------------------------------------------------------------------------


def _projected(ax, xs, ys, zs):
    """3D data coordinates of a 3D axes as its 2D data coordinates (the projection of its last draw)."""
    from mpl_toolkits.mplot3d import proj3d

    x, y, _ = proj3d.proj_transform(np.asarray(xs, float), np.asarray(ys, float), np.asarray(zs, float),
                                    ax.get_proj())
    return x, y


def _texts_on_lines(ax):
    """[(text, line label)] for every text of ``ax`` (an annotation's text, not its arrow) whose box covers a point
    or segment of one of the lines drawn in ``ax``; in a 3D axes both as projected in its last draw."""
    from matplotlib import cbook
    from matplotlib.lines import Line2D

    renderer = ax.figure.canvas.get_renderer()
    lines = list(ax.get_lines())
    if ax.name == "3d":  # each 3D line as the 2D line it is drawn as
        lines = [Line2D(*_projected(ax, *ln.get_data_3d()), transform=ax.transData, label=ln.get_label())
                 for ln in lines]
    found = []
    for t in ax.texts:
        if not t.get_text().strip():
            continue
        if ax.name == "3d" and hasattr(t, "get_position_3d"):  # a Text3D: measured where it is drawn
            (x,), (y,) = _projected(ax, *([v] for v in t.get_position_3d()))
            with cbook._setattr_cm(t, _x=x, _y=y):
                box = Text.get_window_extent(t, renderer)
        else:
            box = Text.get_window_extent(t, renderer)
        found += [(t.get_text(), ln.get_label()) for ln in lines if _covers(ax, ln, box)]
    return found


def test_the_isotropy_legend_leaves_the_pyramids_dips_visible():
    w = friction.Workload(yaws_deg=(0.0, 45.0, 90.0))
    _, fig = friction._isotropy(QUIET, w, friction.Checks(), 9.81)
    assert legends_on_data(fig) == []


def test_the_racket_flip_draws_rk4_in_its_colour_and_the_exact_components_in_exacts(racket):
    # rk4 blue (it had been drawn black, exact's colour); the exact components in exact's black, told apart by line
    # style (a colour each had come close to a configuration's: olive to darkkhaki, pink to deeppink)
    scene, runs, seconds, _ = racket
    fig = _figure(free_flight.flip(scene, runs, seconds), "tennis-racket-flip").fig
    (ax,) = fig.axes
    exact = [ln for ln in ax.get_lines() if ln.get_label().startswith("ω")]  # "ω1 exact" …
    rk4 = [ln for ln in ax.get_lines() if ln not in exact]
    assert len(rk4) == 3 and len(exact) == 3
    assert all(to_rgba(ln.get_color()) == to_rgba(COLORS["rk4"]) for ln in rk4)
    assert all(to_rgba(ln.get_color(), 1.0) == to_rgba(METHOD_COLORS["exact"]) for ln in exact)
    assert len({ln.get_linestyle() for ln in exact}) == 3


def test_the_cost_axis_of_the_convergence_figure_has_slope_guides(monkeypatch):
    section = small_convergence(monkeypatch)  # euler and rk4: guides of order 1 and 4
    axO, axW = _figure(section, "convergence").fig.axes[:2]
    guides = [ln for ln in axW.get_lines() if ln.get_label().startswith("guide")]
    orders = sorted({free_flight.INTEGRATORS[n].order for n in free_flight.FIXED_STEP})
    assert len(guides) == len(orders) == 2
    for ln, order in zip(guides, orders):  # error ∝ (wall time)^−p on log–log axes
        x, y = ln.get_data()
        assert np.log(y[1] / y[0]) / np.log(x[1] / x[0]) == pytest.approx(-order)
    assert {f"−{o}" for o in orders} <= {t.get_text() for t in axW.texts}
    # one legend entry for the guide of each order in both panels
    assert {ln.get_label() for ln in guides} == {ln.get_label() for ln in axO.get_lines()
                                                  if ln.get_label().startswith("guide")}


def test_the_normal_label_of_the_contact_kinds_figure_crosses_no_edge():
    fig = collisions._contact_figure(collisions.contact_examples())
    fig.canvas.draw()
    for ax in fig.axes:
        labels = [t for t in ax.texts if t.get_text().startswith("red arrow: n = (")]
        assert len(labels) == 1, [t.get_text() for t in ax.texts]
        assert not [hit for hit in _texts_on_lines(ax) if hit[0].startswith("red arrow")], ax.get_title()


def test_the_tipping_fall_labels_and_legends_lie_off_the_outlines():
    res, run = friction._fall(QUIET)
    scene = builtin.resolve("box-tipping")
    fig = friction._fall_figure(res, run, scene.bodies[0], scene.bodies[1].size)
    assert legends_on_data(fig) == []  # (draws the figure)
    left, middle = fig.axes[:2]
    for ax in (left, middle):
        assert _texts_on_lines(ax) == [], ax.get_title()
    lever = next(t for t in left.texts if t.get_text().startswith("lever arm"))
    renderer = fig.canvas.get_renderer()
    assert not Text.get_window_extent(lever, renderer).overlaps(left.get_legend().get_window_extent(renderer))
    times = [t.get_text() for t in middle.texts if t.get_text().startswith("t = ")]
    assert len(times) >= 3 and times[0] == "t = 0.0 s", times  # a few outlines carry their time


def test_once_the_sphere_rolls_omega_r_is_dashed_over_v_and_the_legend_says_they_coincide(parts):
    fig = _figure(parts["friction.rolling"], "friction-rolling").fig
    left = fig.axes[0]
    t_star = parts["friction.rolling"].data["rolling"]["t_star"]
    lines = list(left.get_lines())
    v = next(ln for ln in lines if ln.get_label().startswith("v, rk4"))
    after = [ln for ln in lines[lines.index(v) + 1:] if np.size(ln.get_xdata()) and np.min(ln.get_xdata()) > t_star]
    assert after, "nothing drawn over v after t*"
    for ln in after:  # drawn on top of v's dots: a dashed line without markers, v showing through
        assert ln.get_linestyle() == "--" and ln.get_marker() in ("None", "", None), ln.get_label()
    assert any("coincide" in ln.get_label() for ln in after)
    assert "coincide" in _figure(parts["friction.rolling"], "friction-rolling").caption


# --- 5. the rule of the wall times once per section ------------------------------------------------------------

RULE = "with the spread to the slowest"  # words of the rule (``collisions.wall_note``), said once per section
FIRST = {"collisions": "collisions.bounces", "friction": "friction.rolling"}
LATER = {"collisions": ["collisions.rest", "collisions.elastic"],
         "friction": ["friction.stop", "friction.backspin", "friction.at_rest", "friction.tipping"]}


@pytest.mark.parametrize("section", FIRST)
def test_the_wall_rule_is_said_once_per_section_and_later_tables_refer_to_it(parts, section):
    assert prose(parts[FIRST[section]].markdown).count(RULE) == 1
    for name in LATER[section]:
        text = prose(parts[name].markdown)
        assert RULE not in text and "timed as above" in text, name


def test_the_free_flight_wall_rule_is_said_once(racket, monkeypatch):
    assert prose(racket[3].markdown).count(RULE) == 1
    text = prose(small_convergence(monkeypatch).markdown)
    assert RULE not in text and "timed as above" in text


# --- 6. the lecture's symbols -------------------------------------------------------------------------------------


def test_impulses_are_dp_and_moments_about_an_axis_are_j_e(parts):
    backspin = parts["friction.backspin"]
    assert "λ" not in backspin.markdown and "| Δp [N s] |" in backspin.markdown
    closed = [c["closed_form"] for c in backspin.checks]
    assert not any(re.search(r"\bJ = ", c) for c in closed) and any("J_e = ⅖ m r²" in c for c in closed)


def test_the_end_time_is_not_t_which_is_the_kinetic_energy(racket):
    text = racket[3].markdown
    assert "(T)" not in text and " at T " not in text and "t_end" in text


def test_a_set_of_steps_is_said_as_step_sizes(parts):
    tipping = parts["friction.tipping"]
    n = len(FRICTION.tipping_dts)
    assert f"at {n} steps" not in tipping.markdown and f"at {n} step sizes" in tipping.markdown
    assert not any(re.search(r"\(\d+ steps\)", c["check"]) for c in tipping.checks)
    assert f"each of the {n} step sizes" in _figure(tipping, "friction-tipping").caption


# --- 7. the Kollisionsart caption counts the slow rebounds -----------------------------------------------------


def _steps_result(slow):
    """A made-up bouncing-ball result: three impacts, the last ``slow`` of them rebounding slower than v_rest."""
    v_rest = 0.01
    after = [1.0, 0.5, 0.1][: 3 - slow] + [0.005] * slow
    events = [{"time": 0.4 * (k + 1), "class": "colliding", "v_rel_before": -2 * a, "v_rel_after": a, "impulse": 1.0}
              for k, a in enumerate(after)] + [{"time": 1.5, "class": "resting", "v_rel_before": -0.004,
                                                 "v_rel_after": 0.0, "impulse": 0.0}]
    return {"events": events, "resting_speed": v_rest,
            "separating": {"time": 0.0, "class": "separating", "v_rel_before": 4.2, "v_rel_after": 4.2,
                           "impulse": 0.0, "distance": 0.0}}


@pytest.mark.parametrize("slow, said", [(0, None), (1, "the last rebound, slower than v_rest, lands inside it"),
                                        (2, "the last 2 rebounds, slower than v_rest, land inside it")])
def test_the_kollisionsart_caption_counts_the_slow_rebounds_as_the_text_does(slow, said):
    res = _steps_result(slow)
    caption = collisions.kollisionsart_caption(res)
    colliding = [e for e in res["events"] if e["class"] == "colliding"]
    text = collisions._slow_rebounds(colliding, res["resting_speed"])
    if said is None:
        assert "slower than v_rest" not in caption and text == ""
    else:
        assert said in caption
        assert ("the last, at" in text) == (slow == 1)  # the text's count agrees


# --- 8. the steps quoted are the workload's -----------------------------------------------------------------------


def test_the_rolling_text_quotes_the_steps_it_ran():
    for dts, said in (((1e-2,), "at dt = 0.01 s,"), ((1e-2, 5e-3), "at dt = 0.01 and 0.005 s,")):
        text = prose(friction.rolling(QUIET, friction.Workload(roll_dts=dts)).markdown)
        assert said in text and "two steps" not in text, text[:600]


def test_the_bullet_text_quotes_the_step_it_ran():
    w = collisions.Workload(bullet_integrators=("exact", "rk4"), bullet_dt=5e-3)
    section = collisions.bullet(QUIET, w)
    text = prose(section.markdown)
    assert "dt = 0.005 s (0.5 m per step)" in text and "1e-2" not in text
    assert all(r["dt"] == 5e-3 for r in section.data["bullet"]["runs"] if r["integrator"] != "exact")


def test_the_bullet_table_states_its_bound_and_why():
    # "stays in front" had no bound beside it: it is 0 m, no slack, because one step moves the sphere 1 m
    section = collisions.bullet(lambda *a, **k: None, collisions.WORKLOAD)
    assert "never beyond the near face at any sample (bound 0 m, no slack: a step moves the sphere 1 m" in section.markdown
