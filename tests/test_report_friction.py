"""The report's friction section: its closed forms, that it runs and renders with its figures, and that its
verdicts are computed from the measured errors and the tolerances, not written in."""

import json
import math

import numpy as np
import pytest

from validation import report
from validation.report import friction

G = 9.81

# A small workload (a few tilts and yaws, short resting runs, two tipping steps: a few seconds); the report's
# own workload is run by the slow test below.
SMALL = friction.Workload(
    tilts_deg=(5.0, 10.0, 30.0, 45.0), yaws_deg=(0.0, 45.0, 100.0), roll_dts=(1e-2,), stop_integrators=("exact",),
    bounce_integrators=("exact",), stack_integrators=("exact",), stack_duration=1.0, stick_integrators=("exact",),
    stick_duration=0.5, tipping_dts=(2e-3, 1e-3), tipping_duration=0.06)
SUBSECTIONS = ("The incline", "Isotropy", "sliding to rolling", "sliding to a stop", "backspin", "At rest",
               "tipping over", "Every check")
FIGURES = ("friction-incline", "friction-isotropy", "friction-rolling", "friction-stop", "friction-rest",
           "friction-tipping")


# --- the closed forms ---------------------------------------------------------------------------------------


def test_incline_acceleration_slides_above_tan_theta_and_is_zero_below():
    mu = 0.3
    theta = np.radians([10.0, 30.0, 60.0])
    np.testing.assert_allclose(friction.incline_acceleration(theta, mu, G),
                               [0.0, G * (0.5 - mu * math.sqrt(3) / 2), G * (math.sqrt(3) / 2 - mu * 0.5)], rtol=1e-15)
    assert friction.incline_acceleration(np.radians(30), 0.3, G) == pytest.approx(2.35629, rel=1e-5)  # incline-slide


def test_pyramids_agree_with_the_cone_on_a_facet_and_differ_on_the_diagonal():
    theta, mu = math.radians(30), 0.3
    for kind in ("inscribed", "circumscribed"):
        assert friction.pyramid_support(0.0, kind) == 1.0
        assert friction.pyramid_ratio(theta, mu, math.pi / 2, kind) == pytest.approx(1.0, rel=1e-15)
    assert friction.pyramid_support(math.pi / 4, "inscribed") == pytest.approx(1 / math.sqrt(2), rel=1e-15)
    assert friction.pyramid_support(math.pi / 4, "circumscribed") == pytest.approx(math.sqrt(2), rel=1e-15)
    # the diamond |f1| + |f2| ≤ μ f_n: the support function is the largest f·u over its four vertices
    phis = np.linspace(-math.pi, math.pi, 37)
    vertices = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]])
    brute = [np.max(vertices @ [math.cos(p), math.sin(p)]) for p in phis]
    np.testing.assert_allclose(friction.pyramid_support(phis, "inscribed"), brute, rtol=1e-14)
    # the edges on the cone slide faster on the 45° diagonal: +31.7 % on the 30° incline with μ = 0.3
    assert friction.pyramid_ratio(theta, mu, math.pi / 4, "inscribed") - 1 == pytest.approx(0.317, abs=1e-3)


def test_sphere_roll_closed_form_is_the_description():
    c = friction.sphere_roll_closed(3.0, 0.2, G, 0.1, 1.0)
    assert c["t_star"] == pytest.approx(0.436872, rel=1e-6)
    assert c["x_star"] == pytest.approx(1.12339, rel=1e-5)
    assert c["v_roll"] == pytest.approx(2.142857, rel=1e-6)
    assert c["energy_lost"] == pytest.approx(1.28571, rel=1e-5)
    # ω r = (5/2) μ g t* meets v₀ − μ g t* there
    assert 2.5 * 0.2 * G * c["t_star"] == pytest.approx(3.0 - 0.2 * G * c["t_star"], rel=1e-15)


def test_backspin_closed_form_is_the_description_and_balances_energy():
    m, r, mu, eps = 1.0, 0.1, 0.4, 0.5
    c = friction.backspin_closed(m, r, 1.0, -80.0, 0.458716, mu, eps, G)
    assert c["gross_slip"] and c["slip_before"] == pytest.approx(9.0)
    assert c["V"] == pytest.approx(3.0, rel=1e-6) and c["t1"] == pytest.approx(0.305810, rel=1e-5)
    assert (c["v_x"], c["v_z"], c["omega_y"]) == pytest.approx((-0.8, 1.5, -35.0), rel=1e-5)
    assert c["t2"] == pytest.approx(0.611621, rel=1e-5)
    # ΔE from the velocities before and after (I = 2/5 m r²)
    I = 0.4 * m * r * r
    before = 0.5 * m * (1.0 + c["V"] ** 2) + 0.5 * I * 80.0**2
    after = 0.5 * m * (c["v_x"] ** 2 + c["v_z"] ** 2) + 0.5 * I * c["omega_y"] ** 2
    assert c["energy_change"] == pytest.approx(after - before, rel=1e-12)


def test_pivot_closed_form_is_the_description():
    rho, phi0, I_e, rate = friction.pivot_closed((0.4, 0.3, 0.2), 2.0, 0.05, G)
    assert rho == pytest.approx(0.111803, rel=5e-6) and I_e == pytest.approx(0.0583333, rel=1e-6)
    assert phi0 == pytest.approx(math.atan(0.5), rel=1e-15) and rate(0.0) == 0.0
    theta = 0.3
    assert 0.5 * I_e * rate(theta) ** 2 == pytest.approx(2.0 * G * rho * (math.cos(phi0) - math.cos(phi0 + theta)),
                                                         rel=1e-14)


# --- the section -------------------------------------------------------------------------------------------


def verdicts(data):
    return [(c["check"], c["meets_bound"]) for c in data["checks"] if c["meets_bound"] is not None]


@pytest.fixture(scope="module")
def small_report(tmp_path_factory):
    mp = pytest.MonkeyPatch()
    mp.setattr(friction, "WORKLOAD", SMALL)
    folder = tmp_path_factory.mktemp("friction")
    try:
        report.write_report(folder, only="friction", progress=lambda what: None)
    finally:
        mp.undo()
    text = (folder / "section-friction.md").read_text()
    data = json.loads((folder / "results-friction.json").read_text())["sections"]["friction"]
    return folder, text, data


def test_section_is_registered_after_collisions():
    keys = list(report.SECTIONS)
    assert keys.index("friction") == keys.index("collisions") + 1
    assert report.SECTIONS["friction"] is friction.section and friction.KEY == "friction"


def test_friction_section_renders_with_its_figures(small_report):
    folder, text, data = small_report
    for heading in SUBSECTIONS:
        assert heading in text, heading
    for name in FIGURES:
        assert f"![{name}](figures/{name}.png)" in text and (folder / "figures" / f"{name}.png").stat().st_size > 0
    assert "{figure:" not in text and "rigid report --only friction" in text
    assert data["seconds"] > 0


def test_the_text_links_the_friction_law_instead_of_writing_it_out(small_report):
    from .test_report_prose import FRICTION_EXPLANATION, anchors, docs_links

    _, text, _ = small_report
    assert not [line for line in FRICTION_EXPLANATION if line in text]
    links = docs_links(text)
    assert ("friction.md", None) in links and all(a is None or a in anchors(p) for p, a in links), links


def test_every_held_check_passes_and_the_residual_is_reported(small_report):
    _, text, data = small_report
    failed = [name for name, ok in verdicts(data) if not ok]
    assert verdicts(data) and not failed, failed
    assert 0.0 <= data["max_residual"] <= friction.TOL_RESIDUAL
    assert data["max_residual"] == max(data["residuals"].values())
    assert "largest De Saxcé residual" in text


def test_verdicts_are_the_errors_against_the_tolerances(small_report):
    _, _, data = small_report
    for c in data["checks"]:
        if c["tolerance"] is None:
            assert c["meets_bound"] is None
        else:
            assert c["meets_bound"] == (c["error"] is not None and c["error"] <= c["tolerance"]), c["check"]
    # the errors are the measured values against the expected ones where both are shown
    for c in data["checks"]:
        if c["expected"] and c["measured"] is not None and c["unit"] == "relative":
            assert c["error"] == pytest.approx(abs(c["measured"] / c["expected"] - 1.0), rel=1e-9, abs=1e-300), c
    rolling = [c for c in data["checks"] if c["group"] == "rolling" and c["check"].startswith("stick event")]
    assert rolling and all(np.isfinite(c["measured"]) for c in rolling)


def test_a_tighter_tolerance_turns_its_verdict(monkeypatch):
    # the verdict is computed at run time from the module's tolerance: one below the measured error fails
    monkeypatch.setattr(friction, "WORKLOAD", friction.Workload(
        tilts_deg=(30.0,), yaws_deg=(0.0,), roll_dts=(1e-2,), stop_integrators=("exact",), bounce_integrators=("exact",),
        stack_integrators=("exact",), stack_duration=0.2, stick_integrators=("exact",), stick_duration=0.2,
        tipping_dts=(2e-3,), tipping_duration=0.02))
    monkeypatch.setattr(friction, "TOL_ROLL_TIME", 0.0)
    monkeypatch.setattr(friction, "TOL_STACK", -1.0)
    section = friction.section(lambda what: None)
    by_name = {c["check"]: c for c in section.data["checks"]}
    roll = by_name["stick event, dt = 0.01 s"]
    assert roll["tolerance"] == 0.0 and roll["meets_bound"] is (roll["error"] <= 0.0)  # round-off: ~1e-15
    assert by_name["box-stack: largest displacement in 0.2 s, exact"]["meets_bound"] is False
    assert by_name["distance, exact"]["meets_bound"] is True
    assert "**no**" in section.markdown and "not met: " in section.markdown


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_friction_section_as_in_the_report(tmp_path):
    report.write_report(tmp_path, only="friction", progress=lambda what: None)
    data = json.loads((tmp_path / "results-friction.json").read_text())["sections"]["friction"]
    failed = [name for name, ok in verdicts(data) if not ok]
    assert verdicts(data) and not failed, failed
    assert len(data["incline"]["runs"]) == len(friction.WORKLOAD.tilts_deg)
    assert {r["dt"] for r in data["tipping"]["runs"]} == set(friction.WORKLOAD.tipping_dts)
    assert data["tipping"]["order_clean"] == pytest.approx(1.0, abs=0.1)  # first order at a pivot


# --- the figures: every line in its legend once, captions with the figure's own numbers (issue 24, items 7, 8) ---


def _legend_of_each_panel(fig):
    """[(panel title, labels of its lines, texts of its legend)] of every panel with a legend."""
    out = []
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None:
            out.append((ax.get_title(), [ln.get_label() for ln in ax.get_lines()],
                        [t.get_text() for t in legend.get_texts()]))
    return out


def _assert_every_line_once_in_its_legend(fig):
    for title, lines, texts in _legend_of_each_panel(fig):
        assert len(texts) == len(set(texts)), (title, texts)  # no label drawn twice
        assert sorted(lines) == sorted(texts), (title, lines, texts)  # each line in the legend, each entry a line


def test_the_tipping_figure_has_every_line_in_its_legend_once():
    """Without a contact event in the pivot the error "before the first event" is the error at the end: one line,
    one entry, labelled with the end's time (the figure drew it twice, the second labelled t_clean)."""
    w = friction.Workload(tipping_dts=(2e-3, 1e-3), tipping_duration=0.04)
    res, fig = friction._tipping(lambda what: None, w, friction.Checks())
    assert not res["clean_differs"] and not any(r["events"] for r in res["runs"])
    _assert_every_line_once_in_its_legend(fig)
    _, right = fig.axes
    labels = [ln.get_label() for ln in right.get_lines()]
    assert [label for label in labels if f"t = {w.tipping_duration:g} s" in label] == [labels[0]]
    assert not [label for label in labels if "before" in label]


def test_with_a_contact_event_the_tipping_figure_adds_the_error_before_it_labelled_with_its_time():
    """Made-up runs whose first contact event comes before the end: the second line is the error at the last sample
    before it, and its label says that time, not the duration."""
    dts = np.array([2e-3, 1e-3])
    theta = np.linspace(0.0, 0.2, 20)
    curves = {dt: (np.linspace(0.0, 0.1, 20), theta, np.sqrt(theta), np.sqrt(theta)) for dt in dts}
    res = {"duration": 0.1, "t_clean": 0.07, "order": 1.3, "order_clean": 1.0, "clean_differs": True}
    fig = friction._tipping_figure(curves, np.sqrt, dts, 4e-3 * dts / dts[0], 2e-3 * dts / dts[0], res)
    _assert_every_line_once_in_its_legend(fig)
    _, right = fig.axes
    labels = [ln.get_label() for ln in right.get_lines()]
    assert len(labels) == 3 and "t = 0.1 s" in labels[0] and "order 1.30" in labels[0]
    assert "t = 0.07 s, before any contact event" in labels[1] and "order 1.00" in labels[1]


def test_each_friction_figure_caption_says_what_to_look_at(small_report):
    _, text, _ = small_report
    for name in FIGURES:
        caption = text[text.index(f"![{name}](figures/{name}.png)"):].split("\n\n")[1]
        assert "look at" in caption, (name, caption)


def test_the_captions_quote_the_figures_own_numbers():
    """Made-up results: the incline's count of tilts under the tolerance, the tipping's rate errors and fitted order,
    the resting displacement — each in its caption, as the results have them."""
    tol = friction.TOL_ACCELERATION
    inc = {"mu": 0.3, "boundary_deg": 16.7, "max_relative_error_slide": 3 * tol, "max_acceleration_stick": 2e-18,
           "runs": [{"slides": True, "relative_error": 3 * tol, "absolute_error": 1.0},
                    {"slides": True, "relative_error": 1e-15, "absolute_error": 1e-15},
                    {"slides": False, "relative_error": None, "absolute_error": 2e-18},
                    {"slides": False, "relative_error": None, "absolute_error": 0.0}]}
    text = friction.incline_caption(inc)
    assert "3 of the 4 tilts under the dashed tolerance" in text and "at most 3.0e-04 relative" in text

    tp = {"duration": 0.16, "order": 0.987, "clean_differs": False, "t_clean": 0.16, "order_clean": 0.987,
          "runs": [{"dt": 2e-3, "rate_error_end": 2.4e-3, "theta_end": 0.23},
                   {"dt": 1e-3, "rate_error_end": 1.2e-3, "theta_end": 0.231}]}
    text = friction.tipping_caption(tp)
    assert "each of the 2 step sizes" in text and "θ = 0 … 0.231 rad" in text and "fitted 0.99" in text
    assert "2.40e-03 at dt = 0.002 s, 1.20e-03 at dt = 0.001 s" in text and "before the first contact" not in text
    tp.update(clean_differs=True, t_clean=0.12)
    assert "at t = 0.12 s, before the first contact event" in friction.tipping_caption(tp)

    rest = {"box-stack": {"runs": [{"integrator": "rk4", "duration": 10.0, "max_displacement": 3e-15},
                                   {"integrator": "exact", "duration": 10.0, "max_displacement": 7e-15}]}}
    assert "box-stack at most 7.0e-15 m in 10 s (exact" in friction.rest_caption(rest)
