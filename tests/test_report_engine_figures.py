"""The engine-contact section's figures and findings (issue 24, items 2, 3, 7 and 8): the tunnelling finding names
exactly the configurations that tunnel in bullet-wall's own table, and each figure's caption says what to look at
with the figure's own numbers, computed from the scene and the run (none typed in).

Every table here is synthetic (a few rows of made-up metrics), so no engine is needed and the expected names and
numbers are known by construction.
"""

import math
import re

import pytest

from validation import builtin, compare
from validation.closed_forms import drop_geometry
from validation.report import engine_contact

# --- the tunnelling finding ---------------------------------------------------------------------------------------


def bullet_wall(tunnelled):
    """bullet-wall's table with one reference row and an engine row per {label: tunnelled (1.0 or 0.0)}."""
    rows = [{"label": "reference exact", "engine": "reference", "metrics": {"tunnelled": 0.0}}]
    rows += [{"label": label, "engine": label.split()[0], "metrics": {"tunnelled": value}}
             for label, value in tunnelled.items()]
    return {"bullet-wall": {"rows": rows, "dt": 1e-2, "expected": {"tunnelled": 0.0},
                            "kinds": {"tunnelled": compare.CLOSED}}}


def named_as_tunnelling(text):
    """The configurations the finding says let the ball through: the list in parentheses before "pass through"."""
    found = re.search(r"\(([^()]*)\),? lets? it pass through", text)
    return found.group(1).split(", ") if found else []


@pytest.mark.parametrize("tunnelled", [
    {"mujoco rk4": 1.0, "mujoco euler": 0.0, "pybullet maximal": 1.0, "pybullet exact-eps": 0.0},  # some of them
    {"mujoco defaults": 1.0, "mujoco rk4": 1.0, "pybullet defaults": 1.0, "pybullet": 1.0},  # all (the report's)
    {"mujoco rk4": 0.0, "pybullet": 0.0},  # none
])
def test_the_tunnelling_finding_names_exactly_the_rows_that_tunnel(tunnelled):
    (engine, text, quotes), = engine_contact.findings(bullet_wall(tunnelled))
    through = [label for label, value in tunnelled.items() if value == 1.0]
    held = [label for label, value in tunnelled.items() if value == 0.0]
    assert "Tunnelling" in text and named_as_tunnelling(text) == through, text
    if through and held:
        assert f"{len(through)} of the {len(tunnelled)}" in text and text.index(", ".join(held)) > text.index(
            "pass through"), text
    if not through:
        assert f"none of the {len(tunnelled)}" in text
    if not held:
        assert f"all {len(tunnelled)}" in text
    # every row's verdict is a quoted number, each against the closed form "it does not tunnel"
    assert sorted(q[1] for q in quotes) == sorted(tunnelled) and {q[3] for q in quotes} == {compare.CLOSED}


def test_the_tunnelling_finding_quotes_the_step_and_the_reference_hit_of_the_run():
    class Event:
        classification, time = "colliding", 0.0045

    results = bullet_wall({"mujoco rk4": 1.0})
    results["bullet-wall"]["dt"] = 2e-3
    results["bullet-wall"]["rows"][0]["traj"] = type("Traj", (), {"events": [Event()]})()
    (_, text, _), = engine_contact.findings(results)
    assert "dt = 0.002 s" in text and "at 4.5 ms" in text


# --- captions: what to look at, with the figure's own numbers -----------------------------------------------------


def test_the_look_for_lines_quote_the_scenes_numbers_not_typed_ones():
    """bouncing-ball-05 with another ε and elastic-ball dropped from another height: the captions follow the scene."""
    from dataclasses import replace

    base = builtin.resolve("bouncing-ball-05")
    eps = 0.6
    scene = base.replace(contact=replace(base.contact, restitution=eps))
    _, h0, g, _, _, _ = drop_geometry(scene)
    t_inf = math.sqrt(2.0 * h0 / g) * (1.0 + eps) / (1.0 - eps)  # t₁ + 2 t₁ Σ εᵏ
    text = engine_contact.caption(scene)
    assert f"ε² = {eps**2:.4g}" in text and f"t∞ = t₁(1 + ε)/(1 − ε) = {t_inf:.4g} s" in text
    assert "0.25" not in text and "1.285" not in text  # the scene's own ε = 0.5 numbers are gone

    elastic = builtin.resolve("elastic-ball")
    ball = elastic.bodies[0]
    higher = elastic.replace(bodies=[replace(ball, position=[0.0, 0.0, 1.5]), *elastic.bodies[1:]])
    text = engine_contact.caption(higher)
    # the first panel draws the centre: its apex is the start height 1.5 m, the bottom's 1.5 − r above the plane
    assert "centre's height at each apex staying at 1.5 m" in text
    assert f"the bottom's {1.5 - ball.radius:.4g} m above the plane" in text


def row(label, engine, **metrics):
    return {"label": label, "engine": engine, "metrics": metrics}


def test_the_caption_names_the_closest_and_farthest_configuration_and_the_energy_range():
    """A made-up ball-drop table: the apex the engines miss most, the configurations nearest and farthest from its
    closed form, and the energy at the end — the reference's and the engines' lowest and highest."""
    scene = builtin.resolve("ball-drop")
    expected = {"bottom apex 1 [m]": 0.5, "bottom apex 2 [m]": 0.3}
    result = {"expected": expected, "energy": "≤ 0", "kinds": {k: compare.CLOSED for k in expected}, "rows": [
        row("reference exact", "reference", **{"bottom apex 1 [m]": 0.5, "bottom apex 2 [m]": 0.3,
                                               "energy change [J]": -7.25}),
        row("mujoco rk4", "mujoco", **{"bottom apex 1 [m]": 0.49, "bottom apex 2 [m]": 0.21,
                                       "energy change [J]": -7.5}),
        row("pybullet", "pybullet", **{"bottom apex 1 [m]": 0.52, "bottom apex 2 [m]": 0.29,
                                       "energy change [J]": 1.25}),
    ]}
    text = engine_contact.in_numbers(result, scene)
    # apex 2 is missed most (mujoco rk4 by 30 %); pybullet is closest to it (0.29 against 0.3)
    assert "bottom apex 2: closed form 0.3, the reference 0.3, closest pybullet 0.29, farthest mujoco rk4 0.21" in text
    assert "the reference -7.25 J" in text and "from -7.5 J (mujoco rk4) to +1.25 J (pybullet)" in text
    # a bounce an engine never made (no damping: no rebound clear of the plane) is its worst miss, said as such
    result["rows"][1]["metrics"]["bottom apex 1 [m]"] = None
    assert "farthest mujoco rk4 no rebound clear of the plane by 2 mm" in engine_contact.in_numbers(result, scene)


def test_our_law_is_not_called_a_closed_form_in_a_caption():
    scene = builtin.resolve("cradle-touching")
    result = {"expected": {"v ball5 [m/s]": 1.0}, "energy": "= 0", "kinds": {"v ball5 [m/s]": compare.LAW}, "rows": [
        row("reference exact", "reference", **{"v ball5 [m/s]": 1.0, "energy change [J]": 0.0}),
        row("mujoco rk4", "mujoco", **{"v ball5 [m/s]": 0.5, "energy change [J]": -0.5})]}
    text = engine_contact.in_numbers(result, scene)
    assert "v ball5: our law 1" in text and "closed form 1" not in text


def test_an_energy_range_that_rounds_to_one_number_is_said_once():
    scene = builtin.resolve("ball-drop")
    result = {"expected": {}, "energy": "≤ 0", "kinds": {}, "rows": [
        row("reference exact", "reference", **{"energy change [J]": -8.8290}),
        row("mujoco rk4", "mujoco", **{"energy change [J]": -8.8291}),
        row("pybullet", "pybullet", **{"energy change [J]": -8.8289})]}
    text = engine_contact.in_numbers(result, scene)
    assert "every engine -8.83 J" in text and "from" not in text
