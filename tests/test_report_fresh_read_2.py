"""What a second fresh read of the report found, each held here on synthetic tables (no engine needed) or on the
case definitions:

* the table of worst failures ranks every column tagged [closed form] — the distances from the best run where
  that run is the closed-form motion, the penetration, the energy change — not only the scene's own quantities;
  a "vs best" column measured from a time-stepped best (sphere-roll's reference rk4) says so in its tag;
* a quantity read from ballistic flights is "not measurable" where the configuration damps its flights (pybullet's
  defaults), not a 100 % miss nor "never";
* what every scene's figure and table share is said once, in the section's intro, not under each scene;
* a stability run that fails with its state finite is told apart from one that blew up, in marker and words, and
  the figure's labels take the configurations' colours of every other figure;
* the bullet's criterion quotes the distance a tunnelling bullet ends at, from the scene;
* every stability case with a scene runs every engine configuration or says why not, tags its metric with what
  it is held against and gives its bound's reason; a case that is a built-in scene under another name says which;
* one spelling of each configuration: the free-flight engines table uses `rigid compare`'s names.
"""

import math

import matplotlib
import pytest

matplotlib.use("Agg")

from validation import builtin, compare, stability  # noqa: E402
from validation.plots import method_color  # noqa: E402
from validation.report import engine_contact, engines  # noqa: E402
from validation.report import stability as stability_section  # noqa: E402

DAMPED_SETTINGS = {"linearDamping": 0.04, "angularDamping": 0.04}  # pybullet's defaults
UNDAMPED_SETTINGS = {"linearDamping": 0.0, "angularDamping": 0.0}  # the tuned rows


def row(label, engine, settings=None, **metrics):
    return {"label": label, "engine": engine, "tuning": "tuned", "settings": dict(settings or {}), "metrics": metrics}


def scene_result(name, expected, kinds, rows, best="reference exact", energy="≤ 0"):
    return {name: {"scene": name, "expected": expected, "kinds": kinds, "rows": rows, "best": best,
                   "energy": energy, "contact": True}}


# --- 1. the worst failures rank every [closed form] column --------------------------------------------------------


def test_an_orientation_miss_tagged_closed_form_is_ranked_among_the_worst():
    """sphere-roll in pybullet's defaults: the rolling speed is off by 23 %, the orientation by 2.195 rad (70 % of
    π): the table's worst for that scene is the orientation, which it skipped before. Mutation: scoring only the
    scene's own closed-form quantities (dropping the "vs best" block of ``scored_columns``) fails it."""
    name = "sphere-roll"
    scene = builtin.resolve(name)
    closed = {m: compare.CLOSED for m in ("rolling speed [m/s]", "COM vs best [m]", "orientation vs best [rad]",
                                          "energy change [J]", "penetration [m]")}
    results = scene_result(name, {"rolling speed [m/s]": 2.14286}, closed, [
        row("reference rk4", "reference", **{"rolling speed [m/s]": 2.14286, "COM vs best [m]": 0.0,
                                             "orientation vs best [rad]": 0.0, "energy change [J]": -1.28}),
        row("pybullet defaults", "pybullet", DAMPED_SETTINGS,
            **{"rolling speed [m/s]": 1.66, "COM vs best [m]": 0.0, "orientation vs best [rad]": 2.195,
               "energy change [J]": -2.57, "penetration [m]": 1e-5})], best="reference rk4")
    (entry,) = engine_contact.worst_failures(results, {name: scene})
    (worst,) = entry["worst"]
    assert worst["metric"] == "orientation vs best [rad]" and worst["miss"] == pytest.approx(2.195 / math.pi)
    text = engine_contact._miss(worst)
    assert "orientation vs best [rad] 2.195" in text and "70 % of π" in text


def test_a_penetration_and_a_lost_energy_that_must_be_kept_are_ranked():
    """box-corner-drop's 33 mm penetration (MuJoCo's defaults) is scored against the box's smallest side; on the
    elastic ball (energy = 0) a run that loses all of it misses by 100 % of the energy the motion carries, while a
    loss where the energy may fall (≤ 0) is no miss."""
    name = "box-corner-drop"
    scene = builtin.resolve(name)
    kinds = {"impact 1 [s]": compare.CLOSED, "penetration [m]": compare.CLOSED, "energy change [J]": compare.CLOSED,
             "COM vs best [m]": compare.LAW, "orientation vs best [rad]": compare.LAW}
    results = scene_result(name, {"impact 1 [s]": 0.319}, kinds, [
        row("reference rk4", "reference", **{"impact 1 [s]": 0.319, "energy change [J]": -12.17}),
        row("mujoco defaults", "mujoco", **{"impact 1 [s]": 0.319, "COM vs best [m]": 0.1,
                                            "orientation vs best [rad]": 3.0, "energy change [J]": -12.17,
                                            "penetration [m]": 0.033})])
    (entry,) = engine_contact.worst_failures(results, {name: scene})
    (worst,) = entry["worst"]
    assert worst["metric"] == "penetration [m]"  # not the our-law orientation, however large
    assert worst["miss"] == pytest.approx(0.033 / engine_contact._size(scene))

    name = "elastic-ball"
    scene = builtin.resolve(name)
    kinds = {"energy change [J]": compare.CLOSED}
    for energy, expect in (("= 0", 1.0), ("≤ 0", 0.0)):
        results = scene_result(name, {}, kinds, [
            row("reference exact", "reference", **{"energy change [J]": 0.0}),
            row("mujoco defaults", "mujoco", **{"energy change [J]": -8.83})], energy=energy)
        (entry,) = engine_contact.worst_failures(results, {name: scene})
        scale = engine_contact._energy_scale(results[name], scene)
        assert entry["worst"][0]["miss"] == pytest.approx(expect * 8.83 / scale), energy


def test_a_distance_from_a_time_stepped_best_is_tagged_as_such():
    """sphere-roll's best is reference rk4 (the exact flow refuses the scene), counted as the closed-form motion:
    its "vs best" columns read [closed form, via reference rk4], and the line above the table says why.
    Mutation: ``retagged`` returning the headers unchanged fails it."""
    kinds = {"rolling speed [m/s]": compare.CLOSED, "COM vs best [m]": compare.CLOSED,
             "orientation vs best [rad]": compare.CLOSED, "energy change [J]": compare.CLOSED,
             "penetration [m]": compare.CLOSED}
    result = scene_result("sphere-roll", {"rolling speed [m/s]": 2.14286}, kinds, [
        {**row("reference rk4", "reference", **{"rolling speed [m/s]": 2.14286, "COM vs best [m]": 0.0,
                                                "orientation vs best [rad]": 0.0, "energy change [J]": -1.28}),
         "errors": {"rolling speed [m/s]": 5.9e-14}, "approximate": [], "seconds": 0.0}],
        best="reference rk4")["sphere-roll"]
    headers, _ = engine_contact.retagged(*compare.table_rows(result), result)
    assert "COM vs best [m] [closed form, via reference rk4]" in headers
    assert "orientation vs best [rad] [closed form, via reference rk4]" in headers
    assert "rolling speed [m/s] error [closed form]" in headers  # its own quantity is the closed form itself
    line = engine_contact.scene_reference_lines(result)[-1]
    assert "OWN_BEST_IS_CLOSED_FORM" in line and "5.9e-14" in line
    exact = {**result, "best": "reference exact"}
    assert engine_contact.retagged(*compare.table_rows(exact), exact)[0] == compare.table_rows(exact)[0]


# --- 2. a damped flight is not measurable, not a failure --------------------------------------------------------


def backspin(defaults_impact):
    kinds = {m: compare.CLOSED for m in ("impact 1 [s]", "bottom apex 1 [m]")}
    return scene_result("backspin-bounce", {"impact 1 [s]": 0.3058, "bottom apex 1 [m]": 0.1147}, kinds, [
        row("reference exact", "reference", **{"impact 1 [s]": 0.3058, "bottom apex 1 [m]": 0.1147,
                                               "energy change [J]": -1.0}),
        row("pybullet", "pybullet", UNDAMPED_SETTINGS, **{"impact 1 [s]": 0.3053, "bottom apex 1 [m]": 0.11,
                                                          "energy change [J]": -1.0}),
        row("pybullet defaults", "pybullet", DAMPED_SETTINGS,
            **{"impact 1 [s]": defaults_impact, "bottom apex 1 [m]": None, "energy change [J]": -1.1})])


def test_a_quantity_of_a_damped_flight_is_not_measurable_rather_than_missed():
    """pybullet's defaults on backspin-bounce: the ball lands, but with its damping no flight is ballistic, so the
    impact time and apex cannot be read. The table of worst failures lists them as not measurable and ranks no
    100 % miss for them; the caption names them as such, never "never (no free flight)". Mutation: ``damped``
    returning False (the old reading: a quantity not found is a 100 % miss) fails it."""
    results = backspin(None)
    scene = builtin.resolve("backspin-bounce")
    entries = {e["label"]: e for e in engine_contact.worst_failures(results, {"backspin-bounce": scene})}
    defaults = entries["pybullet defaults"]
    assert defaults["worst"] == []  # nothing it was measured on
    assert {u["metric"] for u in defaults["unmeasured"]} == {"impact 1 [s]", "bottom apex 1 [m]"}
    cells = "\n".join(engine_contact._worst_table(list(entries.values())))
    assert "the flight is damped, not ballistic: backspin-bounce (impact 1, bottom apex 1)" in cells
    assert "100 %" not in cells
    text = engine_contact.in_numbers(results["backspin-bounce"], scene)
    assert "never" not in text and "not measurable in pybullet defaults: the flight is damped, not ballistic" in text
    line = engine_contact.missing_line(results["backspin-bounce"])
    assert line == ("— in an engine row: not measurable: the flight is damped, not ballistic: pybullet defaults "
                    "(impact 1, bottom apex 1).")


def test_an_apex_that_never_came_is_a_miss_of_at_least_the_drop_less_the_flight_gap():
    """Without damping, an apex not found is a bounce that never rose 2 mm clear of the plane (MuJoCo's
    critically damped defaults): a miss of at least (h − 2 mm)/h, said so."""
    words, miss = engine_contact.not_found({"settings": {}}, "bottom apex 1 [m]", 0.576)
    assert "no rebound clear of the plane by 2 mm" == words
    assert miss == pytest.approx((0.576 - compare.FLIGHT_GAP) / 0.576)
    assert engine_contact.not_found({"settings": {}}, "impact 2 [s]", 1.1)[1] == 1.0
    assert engine_contact.not_found({"settings": DAMPED_SETTINGS}, "impact 2 [s]", 1.1)[1] is None
    f = {"scene": "ball-drop", "metric": "bottom apex 1 [m]", "value": math.nan, "expected": 0.576, "miss": miss,
         "of": None, "why": words}
    assert engine_contact._miss(f) == "ball-drop: bottom apex 1 [m] no rebound clear of the plane by 2 mm, ≥ 100 %"


def test_the_restitution_table_says_why_no_eps_is_given():
    assert engine_contact._eps({"a": 0.5}, "a") == "0.5000"
    assert engine_contact._eps({"a": math.nan}, "a") == "no rebound clear of the plane by 2 mm"
    damped = engine_contact._eps({"a": math.nan, "a rebound": 0.0222}, "a")
    assert damped == "not measurable: the flight is damped (rebound to 22.2 mm, not ballistic)"


# --- 3. what every scene shares is said once ------------------------------------------------------------------


def test_the_shared_sentences_are_in_the_intro_once_not_under_each_scene():
    """The metric notes ("impact 1 [s] is the free fall …"), the line styles and colours and what the dots are:
    in HOW_TO_READ, none of them under a scene. Mutation: keeping the metric notes in ``scene_reference_lines``
    fails it."""
    note = compare.METRIC_NOTES["impact 1 [s]"]
    kinds = {"impact 1 [s]": compare.CLOSED}
    result = scene_result("ball-drop", {"impact 1 [s]": 0.428}, kinds, [
        row("reference exact", "reference", **{"impact 1 [s]": 0.428, "energy change [J]": -8.8})])["ball-drop"]
    assert note in compare.reference_lines(result)
    assert note not in engine_contact.scene_reference_lines(result)
    intro = engine_contact.HOW_TO_READ.format(notes=note)
    assert note in intro and "each configuration in its colour of every figure" in intro
    assert "Dots on the energy lines are lone samples" in intro
    for name in ("ball-drop", "box-corner-drop", "elastic-ball"):
        text = engine_contact.caption(builtin.resolve(name))
        assert "each configuration in its colour of every figure" not in text
        assert "break at each impact" not in text and "T + V leaves out the energy the contact" not in text


# --- 9. the resting box: drift and penetration, each its own column -------------------------------------------


def test_the_resting_box_finding_quotes_the_drift_as_the_drift_and_the_penetration_as_the_penetration():
    kinds = {m: compare.CLOSED for m in ("drift at rest [m]", "penetration [m]")}
    rows = [row("reference exact", "reference", **{"drift at rest [m]": 2.6e-16})]
    rows += [row(label, "mujoco", **{"drift at rest [m]": drift, "penetration [m]": depth})
             for label, drift, depth in (("mujoco rk4", 1.061e-5, 1.155e-5), ("mujoco euler", 1.539e-5, 2.31e-5))]
    results = scene_result("box-resting", {"drift at rest [m]": 0.0}, kinds, rows)
    ((_, text, quotes),) = engine_contact.findings(results)
    assert "1.54e-05 m (mujoco euler)" in text and "(the drift column)" in text
    assert "2.31e-05 m into the plane" in text and "(the penetration column" in text
    assert "sinks 1.54e-05" not in text
    assert ("box-resting", "mujoco euler", "penetration [m]", compare.CLOSED) in quotes


# --- 4. stability: failed (finite) is not blew up; the labels in the configurations' colours --------------------


def _stability_result(name, engines, notes):
    case = stability.get_case(name)
    return {"name": name, "criterion": case.criterion, "figure": 1.0, "bound": case.bound, "unit": case.unit,
            "passed": True, "engines": dict(engines), "engine_notes": dict(notes),
            "engine_tuning": {k: stability.tuning(k) for k in engines}, "contrast": {}, "contrast_notes": {},
            "dt": 1e-3, "duration": 10.0}


def test_a_finite_failure_is_drawn_and_said_apart_from_a_blow_up():
    """fast-spin-energy: pybullet's defaults lose half the energy to their clamp and damping (∞ by the metric's
    definition, the state finite): "failed", a hollow square; pybullet tuned leaves the numbers: "blew up", a ▶.
    Mutation: ``verdict`` ignoring the note (every ∞ FAILED, as before) fails it."""
    finite = "∞: " + stability.INFINITE["energy_drift_ratio"]
    blown = "∞: " + stability.INFINITE[None]
    r = _stability_result("fast-spin-energy", {"pybullet defaults": math.inf, "pybullet": math.inf},
                          {"pybullet defaults": finite, "pybullet": blown})
    panel = stability_section.panel_data(r)
    rows = {row["label"]: row for row in panel["rows"]}
    assert rows["pybullet defaults"]["verdict"] == stability.FAILED
    assert rows["pybullet"]["verdict"] == stability.BLEW_UP
    assert rows["pybullet defaults"]["x"] == rows["pybullet"]["x"] == panel["xlim"][1]
    styles = stability_section.VERDICT_STYLES
    assert styles[stability.FAILED]["marker"] != styles[stability.BLEW_UP]["marker"]
    assert rows["pybullet defaults"]["text"].startswith("failed: ∞: its energy error reached half its energy")
    assert rows["pybullet"]["text"].startswith("blew up")
    out_of_the_box, tuned = stability_section.engine_cells(r)
    finite_words = "pybullet defaults: failed (∞: its energy error reached half its energy, the state finite)"
    assert finite_words in out_of_the_box
    assert tuned.startswith("pybullet: blew up: ∞, its state no longer finite")
    failed = stability_section.failed_finite([panel])
    assert failed == ["pybullet defaults on `fast-spin-energy` (∞: its energy error reached half its energy, the "
                      "state finite)"]
    assert stability.verdict(math.nan, 2.0, "blew up by t = 0.95 s and reset its state") == stability.BLEW_UP
    assert stability.verdict(math.nan, 2.0, "RuntimeError: no contact") == stability.FAILED


def test_the_stability_labels_take_each_configurations_colour_of_every_figure():
    r = _stability_result("fast-spin-1-100", {"mujoco defaults": 1.0, "mujoco rk4": 1e-3, "pybullet defaults": 1.0,
                                              "pybullet": 1.0}, {})
    fig, (panel,) = stability_section._figure([r])
    colors = {t.get_text(): t.get_color() for t in fig.get_axes()[0].get_yticklabels()}
    for label in ("mujoco defaults", "mujoco rk4", "pybullet defaults", "pybullet"):
        assert colors[label] == method_color(label), label
    assert colors["ours"] == stability_section.OURS_COLOR
    matplotlib.pyplot.close(fig)


# --- 5. the bullet's criterion says the distance measured ---------------------------------------------------------


def test_the_bullet_criterion_quotes_where_a_tunnelling_bullet_ends():
    """A bullet that never meets the wall flies on at 100 m/s for the 0.05 s run: its surface ends 4.5 m beyond the
    wall's face (what every engine reads), 0.5 m after the first step. Mutation: the old text ("ends 0.5 m
    beyond") fails it."""
    first, end = stability.tunnel_distances()
    scene = builtin.resolve("bullet-wall")
    ball, wall = scene.bodies
    face = wall.position[0] - 0.5 * wall.size[0]
    assert end == pytest.approx(ball.position[0] + ball.radius + ball.velocity[0] * scene.duration - face)
    assert end == pytest.approx(4.5) and first == pytest.approx(0.5)
    criterion = stability.get_case("bullet-thin-wall").criterion
    assert f"{end:.3g} m at the end of the run" in criterion and "ends 0.5 m beyond" not in criterion


# --- 6, 7, 8. every case: its engines or why not, its reference kind and bound's reason, its built-in name -------


@pytest.mark.parametrize("case", stability.CASES, ids=lambda c: c.name)
def test_every_case_runs_every_configuration_or_says_why_not(case):
    """Mutation: dropping pybullet from a case's engines (the old intermediate-axis-long) fails it."""
    labels = [row[0] for row in stability.ENGINE_CONFIGURATIONS]
    missing = stability.not_run_reasons(case)
    ran = [row[0] for row in case.engines]
    assert sorted(ran + list(missing)) == sorted(labels)
    assert all(missing.values()), missing  # each with its reason
    if case.scene is None:
        assert not ran and set(missing) == set(labels)


@pytest.mark.parametrize("case", stability.CASES, ids=lambda c: c.name)
def test_every_case_tags_its_reference_and_gives_its_bounds_reason(case):
    assert case.reference in stability.REFERENCE_KINDS, case.name
    assert case.why and len(case.why) < 160, case.name  # one short phrase
    r = {"bound": case.bound, "unit": case.unit, "reference": case.reference, "why": case.why}
    assert stability_section.bound_cell(r) == f"{case.bound:g}" + (f" {case.unit}" if case.unit else "") \
        + f" [{case.reference}]: {case.why}"


def test_the_referee_cases_are_tagged_as_an_independent_solve_and_the_ratios_as_growth():
    assert stability.get_case("degenerate-bodies-exact").reference == stability.INDEPENDENT
    assert stability.get_case("separatrix-exact").reference == stability.INDEPENDENT
    assert stability.get_case("intermediate-axis-long").reference == stability.GROWTH
    assert stability.get_case("loader-fuzz").reference == stability.COUNT


def test_a_case_that_is_a_built_in_scene_says_which():
    said = {c.name: stability.builtin_text(c) for c in stability.CASES}
    assert said["box-flat-landing"] == "the built-in `box-flat-drop`"
    assert said["bullet-thin-wall"] == "the built-in `bullet-wall`"
    assert said["elastic-ball-200"] == "the built-in `elastic-ball`"
    assert said["box-stack-1e5"] == "the built-in `box-stack`, duration 1000 s, output_dt 1 s"
    assert stability.builtin_text(stability.get_case("box-stack-1e5").shortened()).endswith(
        "output_dt 1 s; run here for 10 s, the built-in's own duration")
    assert said["mass-ratio-1e6"] == ""
    cell = stability_section.case_cell({"name": "box-flat-landing", "builtin": said["box-flat-landing"]})
    assert cell == "`box-flat-landing` (the built-in `box-flat-drop`)"


def test_the_free_flight_engines_table_spells_each_configuration_as_rigid_compare_does():
    """"mujoco rk4", not "mujoco RK4": the free-flight table's labels are `rigid compare`'s configuration names
    where the configuration is one of them. Mutation: the old label fails it."""
    compared = {c.label for c in compare.COMPARED}
    for label, engine, _, _ in engines.ENGINE_RUNS:
        if engine != "reference":
            assert label in compared, label
