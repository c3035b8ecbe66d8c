"""Captions that say what to look at (issue 24, items 7 and 8), in the free-flight and collisions sections: each
names what the reader should notice with the figure's own number, and a panel that stops before the run does
says where. The expected numbers are read off the drawn figure (its lines' data), not from the caption's code."""

import math

import numpy as np
import pytest

from reference.algebra import rotation_angle_between
from validation import builtin
from validation.report import collisions, free_flight

QUIET = lambda m: None  # noqa: E731
RACKET_CHECK = 3.0  # s of the tennis racket: past its first flip (~2 s), a few seconds for every integrator
# The workload: enough integrators for each caption's sentence (one that rests within its bound, a first-order
# one that rests early, euler that never rests), and short runs.
W = collisions.Workload(rest_integrators=("exact", "rk4", "symplectic_euler", "euler"), elastic_duration=10.0)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def _figure(section, name):
    return next(f for f in section.figures if f.name == name)


def _line(ax, label):
    return next(ln for ln in ax.get_lines() if ln.get_label() == label)


def _data_end(ax):
    """The last time at which a line of ``ax`` (not a vertical marker line) has a finite point."""
    ends = []
    for ln in ax.get_lines():
        x, y = (np.asarray(v, dtype=float) for v in ln.get_data())
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() > 2 and np.ptp(x[ok]) > 0:
            ends.append(float(np.max(x[ok])))
    return max(ends)


@pytest.fixture(scope="module")
def racket():
    scene = builtin.resolve("tennis-racket").replace(duration=RACKET_CHECK)
    runs, seconds = free_flight._racket_runs(QUIET, scene)
    return scene, runs, seconds


def test_the_flip_caption_counts_the_sign_changes_the_figure_shows(racket):
    scene, runs, seconds = racket
    figure = _figure(free_flight.flip(scene, runs, seconds), "tennis-racket-flip")
    w2 = _line(figure.fig.axes[0], "ω2 exact").get_ydata()
    flips = int(np.sum(np.diff(np.sign(w2)) != 0))
    assert flips >= 1
    assert "Look at ω₂" in figure.caption and f"{flips} sign change" in figure.caption
    assert f"±{np.max(np.abs(w2)):.3g} rad/s" in figure.caption
    rk4 = float(np.max(rotation_angle_between(runs["rk4"].R, runs["exact"].R)))
    assert f"within {rk4:.1e} rad of the exact orientation" in figure.caption
    assert f"t = 0 … {RACKET_CHECK:g} s" in figure.caption  # the whole run, and it says so


# ‖RᵀR − I‖ at or below this is round-off over the racket's steps, as the caption calls it (free_flight's bound:
# the test holds the caption to the figure, not to the constant)
SO3_ROUNDOFF = free_flight.TOL_SO3_ROUNDOFF


def test_the_orthonormality_caption_gives_the_figures_own_numbers(racket):
    scene, runs, seconds = racket
    figure = _figure(free_flight.orthonormality(QUIET, runs), "orthonormality")
    left, right = figure.fig.axes
    tops = {ln.get_label(): float(np.max(ln.get_ydata())) for ln in left.get_lines()}
    assert f"euler climbing to ‖RᵀR − I‖ = {tops['euler']:.2g}" in figure.caption
    kept = [name for name, top in tops.items() if top <= SO3_ROUNDOFF]
    assert {"rkmk4", "splitting", "exact"} <= set(kept)  # they move R by rotations only
    assert f"{', '.join(kept)} stay at round-off" in figure.caption
    measured, closed = (np.asarray(_line(right, label).get_ydata()) for label in
                        ("euler, measured", "√2((1 + h²|ω|²)ⁿ − 1)"))
    gap = float(np.max(np.abs(measured[1:] / closed[1:] - 1.0)))
    assert f"at most {gap:.1e} apart" in figure.caption and "look at the measured line" in figure.caption


@pytest.fixture(scope="module")
def sections():
    return {s.key: s for s in (collisions.rest(QUIET, W), collisions.elastic(QUIET, W), collisions.corner(QUIET, W),
                               collisions.steps(QUIET, W))}


def test_the_rest_caption_says_which_window_it_shows_and_what_rests_where(sections):
    """The rest figure shows a window around t∞, not the whole run: the caption gives the window and the run's
    duration, then what rests within its bound and what does not."""
    figure = _figure(sections["rest"], "rest")
    (ax,) = figure.fig.axes
    t0, t1 = ax.get_xlim()
    duration = builtin.resolve("ball-drop").duration
    assert t1 < duration  # the panel is cut ...
    assert f"t = {t0:.3g} … {t1:.3g} s of its {duration:g} s" in figure.caption  # ... and the caption says where
    assert "Look at exact, rk4 lying on one another" in figure.caption
    assert "euler never rests" in figure.caption and "symplectic_euler (first order" in figure.caption


def test_the_elastic_caption_says_how_far_under_the_bound_every_apex_stays(sections):
    figure = _figure(sections["elastic"], "elastic")
    (ax,) = figure.fig.axes
    points = [ln for ln in ax.get_lines() if ln.get_linestyle() == "None"]  # the runs' apexes, one dot each
    worst = max(float(np.max(ln.get_ydata())) for ln in points)
    bounces = max(len(ln.get_ydata()) for ln in points)
    assert f"within {worst:.1e} of h0" in figure.caption and f"{bounces} bounces" in figure.caption
    decades = math.floor(math.log10(collisions.BOUND_ELASTIC_APEX / worst))
    assert decades >= 6 and f"{decades} decades under the dashed bound" in figure.caption


def test_the_corner_energy_figure_shows_the_whole_run_and_says_where_its_right_panel_stops(sections):
    figure = _figure(sections["corner"], "corner-energy")
    left, right = figure.fig.axes
    end = _data_end(left)  # T + V is drawn at every sample: the run's end
    for ax in (left, right):
        assert ax.get_xlim() == pytest.approx((0.0, end))  # both panels over the whole run
    last = max(float(np.max(ln.get_xdata())) for ln in right.get_lines() if ln.get_linestyle() == "None"
               and len(ln.get_xdata()))
    assert last < 0.5 * end  # the changes stop long before the run does ...
    assert f"none changes after t = {last:.3g} s" in figure.caption  # ... and the caption says when
    assert f"t = 0 … {end:g} s" in figure.caption and "Look at T + V" in figure.caption
    rises = [ln for ln in right.get_lines() if ln.get_label().startswith("rise")]
    top = float(np.max(rises[0].get_ydata())) if rises and len(rises[0].get_ydata()) else 0.0
    assert f"by more than {top:.1e} J" in figure.caption


def test_the_kollisionsart_caption_names_all_three_kinds_with_the_separating_contacts_speed(sections):
    figure = _figure(sections["steps"], "kollisionsart")
    (ax,) = figure.fig.axes
    sep = _line(ax, "v_rel⁻: separating")
    (v,) = sep.get_ydata()
    assert f"v_rel = +{v:.3g} m/s above the band" in figure.caption
    for kind in ("(colliding)", "(resting", "separating from the start"):
        assert kind in figure.caption
    red = sum(len(ln.get_xdata()) for ln in ax.get_lines() if ln.get_color() == "tab:red" and ln.get_marker() == "o")
    assert red >= 1 and f"the {red} red impacts below the band" in figure.caption
