"""The stability section's figure: the data each panel is drawn from marks every pass as a pass (however large
or negative the number), every blow-up as a blow-up at the panel's edge with its value written, and each
panel names its case's metric, unit and bound."""

import math

import matplotlib
import pytest

matplotlib.use("Agg")

from validation import stability  # noqa: E402
from validation.report import stability as section  # noqa: E402


def _result(name, figure, engines=None, contrast=None, notes=None):
    """A run_case result for case ``name`` with the figures given (the shape run_case returns)."""
    case = stability.get_case(name)
    return {"name": name, "criterion": case.criterion, "figure": figure, "bound": case.bound, "unit": case.unit,
            "passed": bool(figure <= case.bound), "engines": dict(engines or {}), "engine_notes": dict(notes or {}),
            "contrast": dict(contrast or {}), "contrast_notes": {}, "seconds": 0.0}


def _rows(panel):
    return {row["label"]: row for row in panel["rows"]}


def test_every_case_has_a_metric_a_unit_and_a_bound_on_its_panel():
    for case in stability.CASES:
        assert section._measure(case.name) in section.METRICS, case.name  # a short label written for it
        panel = section.panel_data(_result(case.name, 0.5 * case.bound))
        assert panel["metric"] and panel["unit"], case.name
        assert (f"{case.bound:g}" in panel["bound_text"]) if case.bound > 0 else ("0" in panel["bound_text"])


def test_the_drawn_panel_is_labelled_with_metric_unit_and_bound():
    results = [_result(c.name, 0.0) for c in stability.CASES]
    fig, panels = section._figure(results)
    axes = fig.get_axes()
    assert len(axes) == len(stability.CASES)  # one panel per case, no empty ones
    for ax, panel in zip(axes, panels):
        label = ax.get_xlabel().replace("\n", " ")
        assert panel["metric"] in label and f"[{panel['unit']}]" in label and panel["bound_text"] in label
        assert panel["name"] in ax.get_title(loc="left")
        assert ax.get_xscale() == "log"
        assert [t.get_text().replace("\n", " ") for t in ax.get_yticklabels()] == [r["label"] for r in panel["rows"]]
    matplotlib.pyplot.close(fig)


def test_the_bullet_in_front_of_the_wall_is_drawn_as_a_pass():
    """The measured case: ours ends −0.25 m from the wall's face (in front of it), far below 1e-9 m."""
    r = stability.run_case(stability.get_case("bullet-thin-wall"), engines=False)
    assert r["figure"] < 0.0 and r["passed"]
    panel = section.panel_data(r)
    ours = _rows(panel)["ours"]
    lo, hi = panel["xlim"]
    assert ours["verdict"] == "pass" and "pass" in ours["text"] and "−0.25 m" in ours["text"]
    assert ours["x"] == lo < panel["bound"]  # at the left edge, inside the green, not a bar past the bound
    assert panel["title"].endswith("passes")


@pytest.mark.parametrize("value", [0.0, -0.25, 1e-30, 0.999e-9, 1e-9])
def test_every_figure_within_the_bound_is_a_pass_wherever_it_is_drawn(value):
    r = _result("bullet-thin-wall", value, engines={"engine": value}, contrast={"known": value})
    panel = section.panel_data(r)
    lo, hi = panel["xlim"]
    for row in panel["rows"]:
        assert row["verdict"] == "pass" and row["text"].endswith("pass")
        assert lo <= row["x"] <= panel["bound"]


def test_a_blow_up_is_clipped_at_the_edge_with_its_value_and_a_failure_is_named():
    r = _result("fast-spin-1-100", 0.004586, engines={"mujoco rk4": 0.004586, "pybullet": 2.3872e17,
                                                       "mujoco euler": math.nan},
                contrast={"splitting": 1.05},
                notes={"mujoco euler": "blew up by t = 0.95 s and reset its state (its figure ...)"})
    rows = _rows(section.panel_data(r))
    lo, hi = section.panel_data(r)["xlim"]
    assert rows["ours"]["verdict"] == rows["mujoco rk4"]["verdict"] == "pass"
    assert rows["pybullet"]["verdict"] == "blew up" and rows["pybullet"]["x"] == hi
    assert "2.39e+17" in rows["pybullet"]["text"] and "blew up" in rows["pybullet"]["text"]
    assert hi < 1e6  # the axis is not stretched to the blow-up
    assert rows["mujoco euler"]["verdict"] == "failed" and "blew up by t = 0.95 s" in rows["mujoco euler"]["text"]
    assert rows["splitting"]["verdict"] == "fail" and rows["splitting"]["x"] == 1.05 > 0.1


def test_a_count_that_must_be_zero_passes_at_zero_and_fails_at_one():
    assert section.panel_data(_result("loader-fuzz", 0.0))["rows"][0]["verdict"] == "pass"
    panel = section.panel_data(_result("loader-fuzz", 1.0))
    assert panel["rows"][0]["verdict"] == "fail" and panel["title"].endswith("FAILS")
    assert panel["unit"] == "count"
