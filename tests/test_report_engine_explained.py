"""The engine sections explain their numbers and time their runs fairly (the last open items of issue 24):

* the free-flight engines table times every run of at most ``engines.ONCE_ABOVE`` s at least twice (a longer one
  once, and its cell says so);
* pybullet out of the box, hundreds of metres off in the COM on the tumbling projectile, is explained under the
  table from runs that change one of its defaults at a time: its linear damping, a drag whose terminal speed the
  falling box reaches;
* every contact scene says why its closed form is what the physics gives (box-flat-drop: four corners at once,
  no spin, a point mass's bounces), with the scene's own numbers;
* the contact tables carry no wall time (one run beside other scenes' runs is no fair timing).
"""

from dataclasses import replace

import pytest

from validation.report.common import heading_anchor

from validation import builtin, compare, timing
from validation.closed_forms import drop_geometry
from validation.report import engine_contact, engines


# --- timing: every run of at most ONCE_ABOVE s at least twice -------------------------------------------------


class FakeClock:
    """A ``time`` stand-in for ``validation.timing``: each run advances it by its own duration, so a run "takes"
    exactly what the test says."""

    def __init__(self):
        self.now = 0.0

    def perf_counter(self):
        return self.now


@pytest.mark.parametrize("fraction", [0.02, 0.3, 0.6, 0.94, 1.0])
def test_every_engine_run_up_to_once_above_is_timed_at_least_twice(fraction, monkeypatch):
    """A run of at most ONCE_ABOVE s (the report's one rule, ``timing.ONCE_ABOVE``) is timed at least twice."""
    seconds = fraction * engines.ONCE_ABOVE
    clock = FakeClock()
    monkeypatch.setattr(timing, "time", clock)

    def run():
        clock.now += seconds

    _, took = engines.timed(run)
    assert 2 <= took.runs <= engines.TIMING_REPEATS, (seconds, took)
    assert took.min == pytest.approx(seconds)


def test_an_engine_run_over_once_above_is_timed_once_and_the_text_says_so(monkeypatch):
    clock = FakeClock()
    monkeypatch.setattr(timing, "time", clock)

    def run():
        clock.now += 1.2 * engines.ONCE_ABOVE

    _, took = engines.timed(run)
    assert took.runs == 1
    text = engines.timing_text([{"runs": 3}, {"runs": took.runs}])
    assert f"over {engines.ONCE_ABOVE:g} s is timed once" in text and "minimum of 3 timed runs" in text
    text = engines.timing_text([{"runs": 2}, {"runs": 3}])
    assert "minimum of 2–3 timed runs" in text and "so none is timed once" in text and "1 run" not in text


# --- why pybullet out of the box is far off ---------------------------------------------------------------------


def made_up_cause():
    """A ``defaults_cause`` result with numbers no run gives: the paragraph must quote these, not typed ones."""
    return {"scene": "tumbling-projectile", "dt": 2e-3, "defaults": {"x": 123.4, "orientation": 2.5},
            "tuned": {"x": 0.0123, "orientation": 0.456},
            "alone": [{"setting": "linearDamping", "default": 0.07, "value": 0.0, "x": 0.0123, "orientation": 2.5},
                      {"setting": "angularDamping", "default": 0.07, "value": 0.0, "x": 123.4, "orientation": 0.456},
                      {"setting": "sleeping", "default": 1, "value": "disabled", "x": 123.4, "orientation": 2.5}],
            "cause": "linearDamping", "orientation_cause": "angularDamping",
            "drag": {"c": 0.07, "g": 9.81, "terminal_speed": 11.35, "final_speed": 11.4, "exact_final_speed": 88.8,
                     "final_z": -77.7, "exact_final_z": -333.3}}


def test_the_cause_paragraph_quotes_its_runs():
    text = engines.cause_paragraph(made_up_cause())
    assert "1.23e+02 m off in the COM on tumbling-projectile" in text and "dt = 0.002 s" in text
    assert "linearDamping = 0 (default 0.07): 1.23e-02 m, 2.50e+00 rad" in text
    assert "sleeping = disabled (default 1)" in text
    assert "The cause is pybullet's default linearDamping = 0.07" in text and "1.23e-02 m, the tuned run's" in text
    assert "= 11.3 m/s: it ends the run at 11.4 m/s and z = -77.7 m" in text and "88.8 m/s and z = -333.3 m" in text
    assert "is angularDamping's: with angularDamping = 0 alone it is 4.56e-01 rad, the tuned run's" in text
    for typed in ("2.90e+02", "0.04", "15.2", "90.1", "4.91e-02"):  # the report's numbers, not this data's
        assert typed not in text, typed


def test_the_cause_is_the_one_the_runs_name():
    cause = made_up_cause()
    cause["cause"], cause["drag"] = "angularDamping", None
    cause["tuned"]["x"] = 100.0  # now no setting alone reaches the tuned COM error: the text says by how much
    text = engines.cause_paragraph(cause)
    assert "The cause is pybullet's default angularDamping = 0.07" in text and "(tuned: 1.00e+02 m)" in text
    assert "terminal speed" not in text


@pytest.fixture(scope="module")
def tumbling():
    """The engines section on the spinning projectile (the figure's scene) and the tumbling one, one timed run
    each: (markdown, data)."""
    pytest.importorskip("mujoco")
    pytest.importorskip("pybullet")
    mp = pytest.MonkeyPatch()
    mp.setattr(engines, "ENGINE_SCENES", ("spinning-projectile", "tumbling-projectile"))
    mp.setattr(engines, "EXTRA_RUNS", ())
    mp.setattr(engines, "TIMING_REPEATS", 1)
    try:
        section = engines.section(lambda what: None)
    finally:
        mp.undo()
    import matplotlib.pyplot as plt

    plt.close("all")
    return section.markdown, section.data


# The tuned run and the defaults with the one setting back agree to round-off of the same steps (measured: to
# every digit); 1e-9 relative leaves room for a pybullet build that sums in another order.
SAME_RUN = 1e-9
# pybullet out of the box against the tuned run on the tumbling projectile: 290 m against 0.049 m. A setting that
# is not the cause leaves the COM error at least this many times the tuned one's.
NOT_THE_CAUSE = 100.0
# The falling box's last speed against the drag's terminal speed: 15.17 against 15.16 m/s measured (the box
# approaches it with a time constant 1/(c(1 + 2v)) ≈ 0.8 s, and falls at it for the last ~5 s).
NEAR_TERMINAL = 0.01


def test_the_tumbling_projectile_row_of_pybullet_defaults_is_explained_by_its_runs(tumbling):
    text, data = tumbling
    cause = data["pybullet_defaults_cause"]
    rows = {(r["scene"], r["engine"]): r for r in data["rows"]}
    defaults, tuned = rows[("tumbling-projectile", "pybullet defaults")], rows[("tumbling-projectile", "pybullet")]
    assert cause["scene"] == "tumbling-projectile"  # the scene where pybullet out of the box is farthest off
    assert cause["defaults"]["x"] == defaults["x"] and cause["tuned"]["x"] == tuned["x"]
    # measured: the linear damping alone makes the difference in the COM, the angular one in the orientation
    alone = {a["setting"]: a for a in cause["alone"]}
    assert {"linearDamping", "angularDamping", "maxJointVelocity", "sleeping"} <= set(alone)
    assert cause["cause"] == "linearDamping" and cause["orientation_cause"] == "angularDamping"
    assert alone["linearDamping"]["x"] == pytest.approx(tuned["x"], rel=SAME_RUN)
    assert all(a["x"] > NOT_THE_CAUSE * tuned["x"] for name, a in alone.items() if name != "linearDamping")
    assert alone["angularDamping"]["orientation"] == pytest.approx(tuned["orientation"], rel=SAME_RUN)
    # a drag c(1 + |v|) v: the box ends at its terminal speed, far below the exact fall's
    drag = cause["drag"]
    c, g = drag["c"], drag["g"]
    assert c * drag["terminal_speed"] * (1.0 + drag["terminal_speed"]) == pytest.approx(g)
    assert drag["final_speed"] == pytest.approx(drag["terminal_speed"], rel=NEAR_TERMINAL)
    assert drag["exact_final_speed"] > 5.0 * drag["final_speed"]
    # the report says it under the table, with the row's own cell
    table_end = text.index("\n\n", text.index("| tumbling-projectile | reference rk4"))
    paragraph = text[table_end:].split("\n\n")[1]
    assert paragraph == engines.cause_paragraph(cause)
    assert f"| tumbling-projectile | pybullet defaults | 0.001 | 10 | {defaults['orientation']:.2e} | " \
           f"{defaults['x']:.2e} |" in text
    assert f"{defaults['x']:.2e} m off in the COM on tumbling-projectile" in paragraph


def test_without_a_pybullet_defaults_row_nothing_is_explained():
    rows = [{"scene": "spinning-projectile", "engine": "pybullet", "dt": 1e-3, "x": 0.01, "orientation": 0.02}]
    assert engines.defaults_cause(lambda what: None, rows, {}) is None


# --- why each contact scene's closed form is what it is -----------------------------------------------------------


def test_every_contact_scene_has_its_own_reason_for_its_closed_form():
    contact = [name for name, _ in builtin.describe() if "contact" in builtin.resolve(name).effects]
    assert set(contact) <= set(compare.CLOSED_FORMS)  # every scene of the section has a closed form (or our law)
    for name in contact:
        assert name in engine_contact.WHY_CLOSED_FORM, name  # written for the section, not the description's
        why = engine_contact.why_closed_form(builtin.resolve(name))
        assert why.startswith("Why: ") and why.endswith(".") and "{" not in why, name
    # our law is not called a closed form
    assert "our law's values, not a closed form" in engine_contact.why_closed_form(builtin.resolve("cradle-touching"))


def test_the_flat_box_says_why_it_bounces_as_a_point_mass_with_its_own_numbers():
    """box-flat-drop's closed form is the ball's (apex h₀ ε^(2k)): the text says why — four corners at once, no
    spin — with the scene's h₀ and ε; another ε and height follow the scene."""
    base = builtin.resolve("box-flat-drop")
    why = engine_contact.why_closed_form(base)
    for words in ("four bottom corners at once", "without spin", "as a point mass would", "h₀ ε^(2k)",
                  "t₁(1 + 2 Σ_(j<k) ε^j)"):
        assert words in why, words
    _, h0, _, eps, _, _ = drop_geometry(base)
    assert f"h₀ = {h0:.4g} m" in why and f"ε = {eps:g}" in why
    box = base.bodies[0]
    other = base.replace(contact=replace(base.contact, restitution=0.7),
                         bodies=[replace(box, position=[box.position[0], box.position[1], box.position[2] + 0.25]),
                                 *base.bodies[1:]])
    _, h1, _, _, _, _ = drop_geometry(other)
    text = engine_contact.why_closed_form(other)
    assert f"h₀ = {h1:.4g} m" in text and "ε = 0.7" in text and f"h₀ = {h0:.4g} m" not in text
    # the closed form it explains is the ball's formula, as closed_forms has it
    expected = compare.expected(other, "drop")
    assert expected["bottom apex 2 [m]"] == pytest.approx(h1 * 0.7 ** 4)


def test_a_scene_without_a_reason_of_its_own_gets_its_descriptions_closed_form():
    scene = builtin.resolve("box-flat-drop")
    text = engine_contact.why_closed_form(scene.replace(name="box-flat-drop-copy"))
    assert text.startswith("Why: Closed form: it lands at t1") and "Look for" not in text
    assert engine_contact.why_closed_form(scene.replace(name="a-copy", description="A box, dropped.")) == ""


# --- no wall time in the contact tables ---------------------------------------------------------------------------


def test_the_wall_column_is_taken_out_of_compares_table():
    headers = ["configuration", "COM vs best [m] [closed form]", "wall [s]", "settings"]
    rows = [["mujoco rk4", "1e-3", "0.05", "—"], ["pybullet", "2e-3", "0.07", "—"]]
    h, r = engine_contact.without_wall(headers, rows)
    assert h == ["configuration", "COM vs best [m] [closed form]", "settings"]
    assert r == [["mujoco rk4", "1e-3", "—"], ["pybullet", "2e-3", "—"]]


def test_the_timings_sentence_points_to_the_fair_timings():
    from validation.report import work_precision

    text = engine_contact.timings_sentence(parallel=True)
    assert f"[What accuracy costs in time](#{heading_anchor(work_precision.TITLE)})" in text and "`rigid bench`" in text
    assert "beside other scenes' runs" in text and "beside" not in engine_contact.timings_sentence()
    swept = [n for n in work_precision.SWEEP_SCENES if "contact" in builtin.resolve(n).effects]
    assert swept and all(n in text for n in swept)
