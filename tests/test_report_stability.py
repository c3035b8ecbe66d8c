"""The stability section's figure: the data each panel is drawn from marks every pass as a pass (however large
or negative the number), every blow-up as a blow-up at the panel's edge with its value written, and each
panel names its case's metric, unit and bound."""

import math

import matplotlib
import pytest

from validation.report.common import heading_anchor

matplotlib.use("Agg")

from validation import stability  # noqa: E402
from validation.report import stability as section  # noqa: E402


def _result(name, figure, engines=None, contrast=None, notes=None):
    """A run_case result for case ``name`` with the figures given (the shape run_case returns)."""
    case = stability.get_case(name)
    engines = dict(engines or {})
    return {"name": name, "criterion": case.criterion, "figure": figure, "bound": case.bound, "unit": case.unit,
            "passed": bool(figure <= case.bound), "engines": engines, "engine_notes": dict(notes or {}),
            "engine_tuning": {k: stability.tuning(k) for k in engines},
            "engine_verdicts": {k: stability.verdict(v, case.bound) for k, v in engines.items()},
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
        assert ax.get_xscale() == ("linear" if panel["unit"] in section.COUNTS.values() else "log")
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


# The measured blow-up: pybullet's tumble fraction on fast-spin-1-100 (1 would be a full tumble).
PYBULLET_BLOW_UP = 2.3872064939086387e17


def _blown_up_result():
    return _result("fast-spin-1-100", 0.004586, engines={"mujoco defaults": math.nan, "mujoco rk4": 0.004586,
                                                          "pybullet defaults": 199.0, "pybullet": PYBULLET_BLOW_UP},
                   contrast={"splitting": 1.05},
                   notes={"mujoco defaults": "blew up by t = 0.95 s and reset its state (its figure ...)"})


def test_a_blow_up_is_clipped_at_the_edge_with_its_value_and_a_failure_is_named():
    r = _blown_up_result()
    rows = _rows(section.panel_data(r))
    lo, hi = section.panel_data(r)["xlim"]
    assert rows["ours"]["verdict"] == rows["mujoco rk4"]["verdict"] == "pass"
    assert rows["pybullet"]["verdict"] == "blew up" and rows["pybullet"]["x"] == hi
    assert rows["pybullet"]["text"].startswith("blew up: 2.4e17") and "e+" not in rows["pybullet"]["text"]
    assert hi < 1e6  # the axis is not stretched to the blow-up
    assert rows["mujoco defaults"]["verdict"] == "blew up" and rows["mujoco defaults"]["x"] == hi  # reset by MuJoCo
    assert rows["mujoco defaults"]["text"] == "blew up by t = 0.95 s"
    assert rows["pybullet defaults"]["verdict"] == "fail" and rows["pybullet defaults"]["text"].endswith("fail")
    assert rows["splitting"]["verdict"] == "fail" and rows["splitting"]["x"] == 1.05 > 0.1


@pytest.mark.parametrize("unit,bound", [("", 0.1), ("m", 1e-9), ("rad/s", 1e-9), ("×", 2.0)])
def test_a_blow_up_reads_as_one_with_its_unit_and_bound(unit, bound):
    """Any figure past 10⁶ × max(bound, 1) reads "blew up: <value> <unit> (bound ...)", never a bare number; a
    figure that is not finite reads "failed"; a measured one is the number with its unit."""
    text = stability.value_text(PYBULLET_BLOW_UP, unit, bound)
    assert text.startswith("blew up: 2.4e17") and "e+" not in text
    assert (f"2.4e17 {unit} (bound" in text) if unit else ("2.4e17 (bound" in text)
    for value in (math.nan, math.inf):
        assert stability.value_text(value, unit, bound).startswith("failed")
    measured = stability.value_text(0.5 * bound, unit, bound)
    assert "blew up" not in measured and "failed" not in measured and measured.endswith(unit)


def test_the_table_reads_a_blow_up_as_one_and_every_engine_run_with_its_verdict():
    """The case table's engine cells, out of the box and tuned apart: a blow-up reads "blew up" (not 2.39e+17),
    a failed run "failed" with its reason, a measured one its value and pass or fail."""
    out_of_the_box, tuned = section.engine_cells(_blown_up_result())
    assert "mujoco defaults: blew up by t = 0.95 s" in out_of_the_box
    assert "pybullet defaults: 199 — fail" in out_of_the_box
    assert "mujoco rk4: 0.00459 — pass" in tuned
    assert "pybullet: blew up: 2.4e17 (bound 0.1)" in tuned
    assert "2.39e+17" not in out_of_the_box + tuned and "defaults" not in tuned


def test_out_of_the_box_rows_are_drawn_apart_from_the_tuned_ones():
    """In each panel every engine row is labelled in its configuration's colour of every figure
    (``plots.method_color``), so an engine's out-of-the-box row differs from its tuned ones."""
    from validation.plots import method_color

    fig, panels = section._figure([_blown_up_result()])
    ax = fig.get_axes()[0]
    colors = {t.get_text(): t.get_color() for t in ax.get_yticklabels()}
    for label in ("mujoco defaults", "pybullet defaults", "mujoco rk4", "pybullet"):
        assert colors[label] == method_color(label), label
    assert colors["mujoco defaults"] != colors["mujoco rk4"] and colors["pybullet defaults"] != colors["pybullet"]
    assert [row["kind"] for row in panels[0]["rows"]][:3] == ["ours", "out of the box", "tuned"]
    matplotlib.pyplot.close(fig)


def test_a_count_that_must_be_zero_passes_at_zero_and_fails_at_one():
    assert section.panel_data(_result("loader-fuzz", 0.0))["rows"][0]["verdict"] == "pass"
    panel = section.panel_data(_result("loader-fuzz", 1.0))
    assert panel["rows"][0]["verdict"] == "fail" and panel["title"].endswith("FAILS")
    assert panel["unit"] == "count"


def test_the_cases_table_has_no_wall_time_and_says_where_the_fair_timings_are():
    """A case's run is ours, its engines' and its contrast runs together, beside other cases on the other
    processes: no fair timing of any of them (issue 24, item 6). The table has no wall column, and the paragraph
    above it says so and where the fair timings are (the work-precision section, ``rigid bench``)."""
    from validation.report import work_precision

    results = [_result(c.name, 0.5 * c.bound, engines={"mujoco rk4": 0.5 * c.bound}) for c in stability.CASES[:3]]
    for parallel in (False, True):
        lines = section.case_table(results, parallel)
        header = next(line for line in lines if line.startswith("| case"))
        cells = [c.strip() for c in header.strip("|").split("|")]
        assert cells == section.TABLE_HEADERS and not any("wall" in c or "[s]" in c for c in cells)
        rows = [line for line in lines if line.startswith("| `")]
        assert len(rows) == len(results) and all(row.endswith("| — |") for row in rows)  # last: known to fail
        prose = lines[0]
        assert section.timings_sentence(parallel) in prose and "no wall times" in prose
        assert f"[What accuracy costs in time](#{heading_anchor(work_precision.TITLE)})" in prose and "`rigid bench`" in prose
        assert ("beside other cases" in prose) == parallel
