"""The final review of the report's stability and engine-contact sections:

1. a configuration that damps its flights reads "not measurable: the flight is damped" in the restitution table,
   however low it rebounds, as the scene tables class the same runs;
2. a blow-up says which condition it met (its state not finite, or its energy above 10⁶ × its start) and when,
   or, for a finite figure, its value and the condition that value meets;
3. `rigid compare`'s tuned configurations that no stability case runs are named with why, from the lists;
4. box-corner-balance's tilt is read from the diagonal's horizontal part (arccos had a floor of 1.5e-8 rad over R's round-off);
5. moments of inertia are J_e, never I, and the backspin "Why:" defines its h;
6. the figure's right-edge labels stay clear of the bound's line and the green band, and a count has a linear axis.
"""

import math
import types

import matplotlib
import numpy as np
from scipy.spatial.transform import Rotation
import pytest

matplotlib.use("Agg")

from validation import closed_forms, compare, stability  # noqa: E402
from validation.report import engine_contact  # noqa: E402
from validation.report import stability as section  # noqa: E402


def _result(name, figure, engines=None, notes=None):
    """A run_case result for case ``name`` with the figures given (the shape run_case returns)."""
    case = stability.get_case(name)
    engines = dict(engines or {})
    notes = dict(notes or {})
    return {"name": name, "criterion": case.criterion, "figure": figure, "bound": case.bound, "unit": case.unit,
            "passed": bool(figure <= case.bound), "engines": engines, "engine_notes": notes,
            "engine_tuning": {k: stability.tuning(k) for k in engines},
            "engine_verdicts": {k: stability.verdict(v, case.bound, notes.get(k, "")) for k, v in engines.items()},
            "contrast": {}, "contrast_notes": {}, "seconds": 0.0, "not_run": stability.not_run_reasons(case),
            "why": case.why, "reference": case.reference}


# --- 1. the restitution table classes a damped flight as the scene tables do --------------------------------


def test_a_damped_configuration_reads_not_measurable_in_the_restitution_table_however_low_it_rebounds(monkeypatch):
    """pybullet out of the box on the ε = 0.5 drop rebounds below the 2 mm flight gap; its damping (0.04) makes
    no flight ballistic, so the scene tables (``not_found``) say "not measurable: the flight is damped" — and so
    must the restitution table, not "no rebound clear of the plane"."""
    monkeypatch.setattr(engine_contact, "RESTITUTIONS", (0.5,))
    monkeypatch.setattr(engine_contact, "MAPPING_LABELS", ("pybullet defaults",))
    (row,) = engine_contact.restitution_mapping(lambda *_: None)
    words = engine_contact._eps(row, "pybullet defaults")
    assert words.startswith("not measurable: the flight is damped"), words
    assert "clear of the plane" not in words
    scene_words, miss = engine_contact.not_found({"settings": {"linearDamping": 0.04}}, "bottom apex 1 [m]", 0.2)
    assert scene_words.startswith(words.split(" (")[0]) and miss is None  # one classification in both tables


def test_an_undamped_configuration_without_a_rebound_still_reads_no_rebound():
    row = {"mujoco defaults": math.nan}
    assert engine_contact._eps(row, "mujoco defaults").startswith("no rebound clear of the plane")


# --- 2. a blow-up says which condition and when ----------------------------------------------------------------


@pytest.fixture(scope="module")
def pybullet_blow_up():
    """pybullet (tuned) on fast-spin-energy as the report runs it: its energy passes 10⁶ × its start."""
    return section.blow_up_found("fast-spin-energy", "pybullet")


def test_the_blow_up_is_found_with_its_condition_and_time(pybullet_blow_up):
    found = pybullet_blow_up
    assert found is not None and found["condition"] == "energy"
    assert 0.0 < found["t"] < 10.0 and found["ratio"] > stability.BLOW_UP_FACTOR
    text = section.blow_up_text(found)
    assert f"by t = {found['t']:.4g} s" in text and "energy" in text and "10⁶" in text
    assert "no longer finite, or" not in text  # one condition, not both


def test_the_table_and_the_figure_say_which_condition_and_when(pybullet_blow_up):
    r = _result("fast-spin-energy", 1.0, engines={"pybullet": math.inf},
                notes={"pybullet": section.UNSAID_BLOW_UP})
    r["engine_blow_ups"] = {"pybullet": pybullet_blow_up}
    _, tuned = section.engine_cells(r)
    said = section.blow_up_text(pybullet_blow_up)
    assert tuned == f"pybullet: {said}"
    row = next(row for row in section.panel_data(r)["rows"] if row["label"] == "pybullet")
    assert row["verdict"] == stability.BLEW_UP and row["text"] == said


def test_a_finite_blow_up_says_its_value_and_the_condition_it_meets():
    """pybullet's tumble fraction 2.4e17 on fast-spin-1-100 (bound 0.1): above 10⁶ × max(bound, 1) = 10⁶."""
    r = _result("fast-spin-1-100", 0.0046, engines={"pybullet": 2.3872064939086387e17})
    _, tuned = section.engine_cells(r)
    assert "blew up: 2.4e17 (bound 0.1): above 10⁶ × 1" in tuned
    row = next(row for row in section.panel_data(r)["rows"] if row["label"] == "pybullet")
    assert "above 10⁶ × 1" in row["text"]


# --- 3. the configurations no case runs, and why ---------------------------------------------------------------


def test_every_compared_configuration_a_case_leaves_out_is_named_with_why():
    run = {row[0] for row in stability.ENGINE_CONFIGURATIONS}
    missing = [c.label for c in compare.COMPARED if c.label not in run]
    assert missing and set(section.left_out()) == set(missing)
    for label, (nearest, options) in section.left_out().items():
        assert nearest in run and options  # the configuration it differs from, in named options
    for case in stability.CASES:
        if case.scene is None:
            continue
        cell = section.not_run_cell(_result(case.name, 0.0))
        assert cell != "—" and all(label in cell for label in missing), case.name
        assert "only in the options named" in cell and "#contact-scenes-in-mujoco-and-pybullet" in cell
    mujoco_euler = section.left_out()["mujoco euler"]
    assert mujoco_euler == ("mujoco rk4", {"integrator": "euler"})
    assert "integrator euler" in section.left_out_text()


def test_the_paragraph_names_the_tuned_configurations_the_cases_run():
    text = section.tuned_run_text()
    for row in stability.ENGINE_CONFIGURATIONS:
        assert (f'"{row[0]}"' in text) == (stability.tuning(row[0]) == "tuned")


# --- 4. box-corner-balance: the metric resolves the tilt ---------------------------------------------------------


def test_the_corner_tilt_is_read_from_the_diagonals_horizontal_part_not_through_arccos():
    """Ours had read 5.4e-8 rad: arccos(d_z) resolves no angle below arccos(1 − 1 ulp) = 1.5e-8 rad, and R's
    round-off puts d_z a few ulps below 1. From d's horizontal part the tilt is what it is, ~1e-13 rad; a real tilt
    reads the same either way."""
    import reference as rb

    case = stability.get_case("box-corner-balance").shortened()
    scene = case.scene()
    traj = rb.simulate(scene, **case.options)
    floor = math.acos(1.0 - float(np.finfo(float).epsneg))
    assert stability.corner_tilt(scene, traj) < 1e-11 < floor
    tilted = types.SimpleNamespace(R=np.array([[[Rotation.from_rotvec([0.3, -0.2, 0.1]).as_matrix()]]])[0])
    d = tilted.R[-1, 0] @ (np.ones(3) / math.sqrt(3.0))
    assert math.isclose(stability.corner_tilt(scene, tilted), math.acos(d[2]), rel_tol=1e-12)
    why = stability.get_case("box-corner-balance").why
    assert "16/s" in why and "9/s" not in why


# --- 5. symbols: J_e for a moment of inertia; h defined ------------------------------------------------------------


def test_the_why_texts_and_closed_forms_write_a_moment_of_inertia_as_j_e():
    import re
    from pathlib import Path

    texts = {**engine_contact.WHY_CLOSED_FORM, "backspin_closed": closed_forms.backspin_closed.__doc__,
             "pivot_closed": closed_forms.pivot_closed.__doc__,
             "docs/stability.md": (Path(__file__).parents[1] / "docs" / "stability.md").read_text()}
    for name, text in texts.items():
        assert not re.search(r"\bI_e\b|\bI = |\(2I|/I\b|I₂", text), name
    assert "J_e = ⅖ m r²" in engine_contact.WHY_CLOSED_FORM["backspin-bounce"]
    assert "J_e" in engine_contact.WHY_CLOSED_FORM["box-tipping"]
    backspin = engine_contact.WHY_CLOSED_FORM["backspin-bounce"]
    assert backspin.index("bottom h above the plane") < backspin.index("√(2gh)")  # h defined before it is used


# --- 6. the figure: right-edge labels clear of the bound, counts on a linear axis ----------------------------------

LONG_FAILED = "∞: " + stability.INFINITE["energy_drift_ratio"]


def _edge_results():
    engines = {"mujoco defaults": math.nan, "mujoco rk4": 5.49, "pybullet": math.inf, "pybullet defaults": math.inf,
               "pybullet maximal": math.inf}
    notes = {"mujoco defaults": "blew up by t = 6.595 s and reset its state (its figure ...)",
             "pybullet": section.UNSAID_BLOW_UP, "pybullet defaults": LONG_FAILED, "pybullet maximal": LONG_FAILED}
    out = [_result(name, 1.0, engines, notes) for name in ("intermediate-axis-long", "fast-spin-energy")]
    for r in out:
        r["engine_blow_ups"] = {"pybullet": {"condition": "energy", "t": 0.95, "ratio": 6.9e15}}
    return out + [_result("overflow-stops-clearly", 0.0), _result("loader-fuzz", 0.0)]


def test_the_right_edge_labels_stay_clear_of_the_bound_line_and_the_green_band():
    fig, panels = section._figure(_edge_results())
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    checked = 0
    for ax, d in zip(fig.get_axes(), panels):
        limit = ax.transData.transform((section._clear_of(d), 0.0))[0]
        texts = {t.get_text().replace("\n", " "): t for t in ax.texts}
        for row in d["rows"]:
            if row["verdict"] in (stability.FAILED, stability.BLEW_UP):
                box = texts[row["text"]].get_window_extent(renderer)
                assert box.x0 > limit, (d["name"], row["label"], row["text"])
                checked += 1
    assert checked >= 8
    matplotlib.pyplot.close(fig)


def test_a_count_has_a_linear_axis_with_its_zero_drawn_at_zero():
    fig, panels = section._figure(_edge_results())
    for ax, d in zip(fig.get_axes(), panels):
        count = d["name"] in ("overflow-stops-clearly", "loader-fuzz")
        assert ax.get_xscale() == ("linear" if count else "log"), d["name"]
        if count:
            assert d["rows"][0]["x"] == 0.0 and d["xlim"][0] < 0.0 < 1.0 < d["xlim"][1]
    matplotlib.pyplot.close(fig)


def test_every_value_label_sits_on_a_white_ground_over_the_bound_line_and_the_band():
    # a pass near its bound had its label run across the dashed line and the green band's edge (the third check)
    fig, panels = section._figure(_edge_results())
    notes = [t for ax in fig.axes for t in ax.texts if t.get_text()]
    assert notes
    for t in notes:
        box = t.get_bbox_patch()
        assert box is not None and box.get_facecolor()[:3] == (1.0, 1.0, 1.0) and t.get_zorder() > 3
    import matplotlib.pyplot as plt

    plt.close(fig)
