"""The report section "persistent": the velocity and the acceleration level of persistent contact beside MuJoCo and
pybullet, on the pivoting box and the ball round the block's edge (``validation.report.persistent``).

The fast tests hold the section's pure parts (checks, tables, text, captions, figures) on synthetic numbers shaped
as a run gives them (about what rk4 measures at dt = 1e-3), and show that each verdict flips when its number is
moved past its tolerance; the slow one runs the whole section once (~30 s) and holds its structure and every check.
"""

import copy
import json
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from reference.trajectory import jsonable
from validation import persistent as P
from validation.report import SECTIONS
from validation.report import persistent as section_module
from validation.report.common import PLOT_FLOOR, Section, sci
from validation.report.persistent import (ACCELERATION, KEY, ORDER_ACCELERATION, ORDER_VELOCITY, TOL_ENERGY,
                                          TOL_LEAVE, TOL_PATH, TOL_TILT, VELOCITY, ball_checks, ball_text, box_checks,
                                          box_text, caption, every_check, figure, table)

ROOT = Path(__file__).resolve().parents[1]
T_STAR, TH_STAR = 0.15684491786278948, 0.80040719652832  # ball_leave() of the default ball


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _run(label, engine, persistent, path, energy, **events):
    row = {"label": label, "engine": engine, "persistent": persistent, "contact": "how it holds contact",
           "path_error": path, "energy_error": energy, "events": 0, "slips": 0, "lift_offs": 0, "lift_off_time": None,
           "lift_off_angle": None, "last_event_time": None, "seconds": 1.0, "seconds_max": 1.1, "runs": 2}
    row.update(events)
    return row


def box_res():
    """Synthetic numbers of the pivot, about those measured (tilt 6.6e-12 rad and energy 3.5e-12 at the acceleration
    level, 1.8e-3 rad at the velocity level, orders 0.99 and 3.99)."""
    return {"scene": "box-pivot", "dt": 1e-3, "duration": 0.46, "quantity": "tilt [rad]", "slip_time": 0.4698619,
            "runs": [_run(VELOCITY, "reference", "velocity", 1.8e-3, 3.0e-4),
                     _run(ACCELERATION, "reference", "acceleration", 6.6e-12, 3.5e-12),
                     _run("mujoco rk4", "mujoco", "velocity", 1.4e-3, 2.6e-4),
                     _run("pybullet", "pybullet", "velocity", 1.6e-3, 1.6e-3)],
            "order": {"dt_coarse": 2e-3, "velocity": {"path_error_coarse": 3.6e-3, "order": 0.99},
                      "acceleration": {"path_error_coarse": 1.0e-10, "order": 3.99}}}


def ball_res():
    """Synthetic numbers of the ball: path 5.6e-11 m, energy 4.3e-12, lift-off 9e-11 relative off t*."""
    return {"scene": "ball-over-edge", "dt": 1e-3, "duration": 0.4, "quantity": "centre [m]",
            "leave_time_closed": T_STAR, "leave_angle_closed": TH_STAR,
            "runs": [_run(VELOCITY, "reference", "velocity", 4.3e-4, 3.1e-5, events=140, last_event_time=0.1483),
                     _run(ACCELERATION, "reference", "acceleration", 5.6e-11, 4.3e-12, events=1, lift_offs=1,
                          lift_off_time=T_STAR * (1 + 9e-11), lift_off_angle=TH_STAR * (1 - 1e-10),
                          last_event_time=T_STAR),
                     _run("mujoco rk4", "mujoco", "velocity", 7.7e-4, 3.3e-6),
                     _run("pybullet", "pybullet", "velocity", 5.9e-3, 1.4e-3)]}


def _verdicts(rows):
    return {c["check"]: c["meets_bound"] for c in rows}


def _acceleration_row(res):
    return next(r for r in res["runs"] if r["label"] == ACCELERATION)


# --- the checks: each holds on the measured numbers and fails when its number is moved ------------------------


def test_every_check_holds_on_numbers_like_the_measured_ones():
    for rows in (box_checks(box_res()), ball_checks(ball_res())):
        held = [c for c in rows if c["meets_bound"] is not None]
        assert held and all(c["meets_bound"] for c in held)
        # the velocity level and the engines are shown, held to nothing
        shown = [c for c in rows if c["check"].endswith((VELOCITY, "mujoco rk4", "pybullet"))]
        assert len(shown) == 6 and all(c["tolerance"] is None and c["meets_bound"] is None for c in shown)


@pytest.mark.parametrize("field, value, check", [
    ("path_error", 2 * TOL_TILT, "tilt, acceleration level"),
    ("energy_error", 2 * TOL_ENERGY, "energy, acceleration level"),
    ("events", 1, "events before 0.46 s, acceleration level"),
    ("path_error", float("nan"), "tilt, acceleration level"),  # a run that went wrong never passes
])
def test_a_pivot_number_past_its_tolerance_fails_its_check(field, value, check):
    res = box_res()
    _acceleration_row(res)[field] = value
    verdicts = _verdicts(box_checks(res))
    assert verdicts[check] is False
    assert sum(v is False for v in verdicts.values()) == 1  # and only that one


@pytest.mark.parametrize("level, order", [("velocity", ORDER_VELOCITY[0] - 0.05), ("velocity", 2.0),
                                          ("acceleration", ORDER_ACCELERATION[1] + 0.05), ("acceleration", 3.0)])
def test_an_order_outside_its_range_fails(level, order):
    res = box_res()
    res["order"][level]["order"] = order
    name = f"order of the tilt error, {level} level (dt 0.001, 0.002)"
    assert _verdicts(box_checks(res))[name] is False


@pytest.mark.parametrize("field, value, check", [
    ("path_error", 2 * TOL_PATH, "centre, acceleration level"),
    ("energy_error", 2 * TOL_ENERGY, "energy, acceleration level"),
    ("lift_off_time", T_STAR * (1 + 2 * TOL_LEAVE), "lift-off time, acceleration level"),
    ("lift_off_angle", TH_STAR * (1 - 2 * TOL_LEAVE), "lift-off angle, acceleration level"),
    ("lift_offs", 2, "one lift-off event, acceleration level"),
])
def test_a_ball_number_past_its_tolerance_fails_its_check(field, value, check):
    res = ball_res()
    _acceleration_row(res)[field] = value
    verdicts = _verdicts(ball_checks(res))
    assert verdicts[check] is False
    assert sum(v is False for v in verdicts.values()) == 1


def test_a_missing_lift_off_fails_its_time_and_angle():
    res = ball_res()
    _acceleration_row(res).update(lift_offs=0, lift_off_time=None, lift_off_angle=None)
    verdicts = _verdicts(ball_checks(res))
    assert not any(verdicts[f"lift-off {what}, acceleration level"] for what in ("time", "angle"))


def test_every_check_counts_the_verdicts_and_names_a_failure():
    good = every_check([Section("a", "A", "", checks=box_checks(box_res()))])
    assert "5 of 5 checks meet their tolerance." in good.markdown
    res = box_res()
    _acceleration_row(res)["energy_error"] = 1e-6
    bad = every_check([Section("a", "A", "", checks=box_checks(res))])
    assert "4 of 5 checks meet their tolerance; not met: energy, acceleration level." in bad.markdown
    assert bad.data["failed"] == ["energy, acceleration level"] and "**no**" in bad.markdown


# --- tables, text and captions: made from the numbers, never typed in -----------------------------------------


def test_the_table_has_a_row_per_run_with_its_numbers():
    res = ball_res()
    lines = table(res)
    assert len(lines) == 2 + len(res["runs"])
    assert "largest centre error [m]" in lines[0] and "leaves the edge [s]" in lines[0]
    assert lines[0].endswith("| wall, min of 2 runs |")  # every synthetic run: the minimum of 2
    by_label = {line.split(" | ")[0].lstrip("| "): line for line in lines[2:]}
    assert sci(5.6e-11) in by_label[ACCELERATION] and f"{T_STAR * (1 + 9e-11):.9f} (lift-off" in by_label[ACCELERATION]
    assert "last of 140 contact events at 0.1483" in by_label[VELOCITY]
    assert "no events" in by_label["pybullet"] and sci(5.9e-3) in by_label["pybullet"]
    assert "slip" in table(box_res())[0] and "tilt error [rad]" in table(box_res())[0]


def test_the_text_says_the_numbers_it_is_given():
    res = box_res()
    text = box_text(res)
    assert "order 0.99" in text and "order 3.99" in text and sci(6.6e-12) in text and "0.4699 s" in text
    _acceleration_row(res)["path_error"] = 7.7e-12  # a number moved: the text moves with it
    res["order"]["velocity"]["order"] = 1.04
    moved = box_text(res)
    assert sci(7.7e-12) in moved and "order 1.04" in moved and sci(6.6e-12) not in moved
    ball = ball_text(ball_res())
    assert f"t* = {T_STAR:.9f} s" in ball and sci(9e-11) in ball and "(of 140)" in ball
    assert f"{(T_STAR - 0.1483) * 1e3:.1f} ms before t*" in ball


def test_the_engines_are_said_as_ratios_of_the_velocity_level():
    text = box_text(box_res())
    assert f"{1.4e-3 / 1.8e-3:.2g} and {1.6e-3 / 1.8e-3:.2g} times the velocity level's error" in text
    assert f"{sci(1.4e-3 / 6.6e-12)} times the acceleration level's or more" in text


def test_the_caption_says_what_to_look_at_and_how_to_remake_it():
    cap = caption(ball_res())
    assert f"{TOL_PATH:g}" in cap and f"{TOL_ENERGY:g}" in cap and "t*" in cap
    assert f"between {sci(4.3e-4)} and {sci(5.9e-3)}" in cap and "rigid report --only persistent" in cap


def test_the_figure_draws_every_run_and_keeps_an_exact_zero_on_the_log_axis():
    res = ball_res()
    t = np.linspace(0.0, 0.4, 5)
    series = {r["label"]: (t, np.array([0.0, 1e-12, 1e-11, 1e-11, 1e-10]), np.zeros(5)) for r in res["runs"]}
    fig = figure(res, series)
    top, bottom = fig.axes
    labels = [ln.get_label() for ln in top.get_lines()]
    assert [r["label"] for r in res["runs"]] == labels[:4] and "t*: the ball leaves (closed form)" in labels
    assert top.get_yscale() == "log" and bottom.get_yscale() == "log"
    assert all(np.min(ln.get_ydata()) == PLOT_FLOOR for ln in bottom.get_lines()[:4])  # zero drawn at the floor
    assert len(fig.legends) == 1 and not any(ax.get_legend() for ax in fig.axes)
    legend = [tx.get_text() for tx in fig.legends[0].get_texts()]
    assert len(legend) == len(set(legend)) and set(labels) <= set(legend)


def test_the_section_is_a_column_of_its_parts_plus_a_join():
    import inspect

    source = inspect.getsource(section_module.section)
    assert len(source.splitlines()) <= 20 and "join(" in source and 'f"' not in source  # as test_report_prose's


def test_the_section_is_registered_after_friction_and_links_a_heading_that_exists():
    keys = list(SECTIONS)
    assert keys.index(KEY) == keys.index("friction") + 1 and SECTIONS[KEY] is section_module.section
    contact = (ROOT / "docs" / "contact.md").read_text(encoding="utf-8")
    assert f"## {section_module.CONTACT_HEADING}\n" in contact


# --- the whole section, once -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def made():
    said = []
    section = section_module.section(said.append)
    yield section, said
    plt.close("all")


@pytest.mark.slow
def test_the_section_runs_every_run_and_meets_every_check(made):
    section, said = made
    assert section.key == KEY and section.title == section_module.TITLE
    assert [f.name for f in section.figures] == ["persistent-box-pivot", "persistent-ball-over-edge"]
    for f in section.figures:
        assert "{figure:" + f.name + "}" in section.markdown and "rigid report --only persistent" in f.caption
    for heading in ("The box pivoting", "The ball sliding", "Every check", "What the acceleration level does not do"):
        assert f"### {heading}" in section.markdown
    assert sum(s.startswith(f"{KEY}: ") for s in said) == 2 * len(section_module.RUNS) + 2  # + the two order runs
    held = [c for c in section.checks if c["meets_bound"] is not None]
    assert len(held) == 10 and all(c["meets_bound"] for c in held), [c["check"] for c in held if not c["meets_bound"]]
    assert section.data["checks"] == section.checks and section.data["failed"] == []
    json.loads(json.dumps(section.data, default=jsonable, allow_nan=False))  # results.json takes it


@pytest.mark.slow
def test_the_section_orders_the_levels_as_the_text_says(made):
    section, _ = made
    box, ball = section.data["box-pivot"], section.data["ball-over-edge"]
    for res in (box, ball):
        rows = {r["label"]: r for r in res["runs"]}
        acc = rows[ACCELERATION]
        # the acceleration level far below every other run, on both the path and the energy
        assert all(acc["path_error"] * 1e4 < r["path_error"] and acc["energy_error"] * 1e4 < r["energy_error"]
                   for label, r in rows.items() if label != ACCELERATION)
        assert sci(acc["path_error"]) in section.markdown  # the text's numbers are this run's
    assert math.isclose(ball["leave_time_closed"], P.ball_leave()[1], rel_tol=1e-15)
    assert box["order"]["velocity"]["order"] == pytest.approx(1.0, abs=0.1)
    assert box["order"]["acceleration"]["order"] == pytest.approx(4.0, abs=0.3)


@pytest.mark.slow
def test_a_moved_number_of_the_run_flips_its_verdict(made):
    section, _ = made
    res = copy.deepcopy(section.data["ball-over-edge"])
    assert all(c["meets_bound"] is not False for c in ball_checks(res))
    _acceleration_row(res)["lift_off_time"] *= 1 + 10 * TOL_LEAVE
    assert _verdicts(ball_checks(res))["lift-off time, acceleration level"] is False
