"""Figures quoted in the hand-written docs pages agree with the results the report writes.

A page that quotes a measured number (an engine's error on a scene, the versions it was measured with) must
quote what `rigid report` measured, not a number measured by hand once. Each entry of ``QUOTES`` is a page,
its text around the figures with ``{}`` where each goes, and the function that takes the figures from the
report's results (docs/report/results.json, as committed) and formats them the way the page prints them.
The test reads the committed results, formats, and looks for the text in the page (white space folded, so a
quote may run over a line break). When the report is remade and a figure moves, the failure names the page,
the text it expected and the results key it came from; the page is then updated (or the figure dropped in
favour of a link to the report's section).

``DOCS_FIGURES_REPORT=DIR`` checks the pages against another report folder (DIR/results.json), e.g. a fresh
`rigid report --out DIR` before it is committed.

Covered: every figure of the engine and friction comparisons in docs/engines.md and docs/friction.md that
results.json holds, the table "Measured" of friction.md row by row (a row that is not a quote fails), the
free-flight table of engines.md cell by cell, and the collisions figures contact.md quotes. ``NOT_IN_RESULTS``
lists what the pages quote that results.json does not hold, with where it comes from instead; a test keeps
that list in step with the pages.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from typing import Callable

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOCS = os.path.join(ROOT, "docs")
REPORT = os.environ.get("DOCS_FIGURES_REPORT", os.path.join(DOCS, "report"))
RESULTS = os.path.join(REPORT, "results.json")


# --- reading the results ----------------------------------------------------------------------------------


def at(results, *path):
    """results[path[0]][path[1]]…; a step "label=NAME" picks the row of a list whose "label" is NAME.

    A missing key fails the test with the whole path, so a renamed metric or row shows as such."""
    node = results
    for i, step in enumerate(path):
        where = " → ".join(map(str, path[:i + 1]))
        if isinstance(step, str) and step.startswith("label=") and isinstance(node, list):
            rows = [r for r in node if r.get("label") == step[len("label="):]]
            assert rows, f"results: no row {step!r} at {where}"
            node = rows[0]
        else:
            try:
                node = node[step]
            except (KeyError, IndexError, TypeError):
                pytest.fail(f"results: no key {where}")
    return node


def ec_row(r, scene, label):
    """A configuration's row of an engine-contact scene."""
    return at(r, "sections", "engine-contact", "scenes", scene, "rows", f"label={label}")


def ec_error(r, scene, label, metric):
    """A configuration's error against the closed form of an engine-contact scene (engine − closed form)."""
    return at(ec_row(r, scene, label), "errors", metric)


def ec_relative(r, scene, label, metric):
    """The same error relative to the closed form, in %."""
    return 100 * ec_error(r, scene, label, metric) / at(r, "sections", "engine-contact", "scenes", scene,
                                                         "expected", metric)


def mapping(r):
    """The restitution mapping table of the engine-contact section: one dict per scene ε (0.5, 0.8, 0.9, 1)."""
    return at(r, "sections", "engine-contact", "restitution_mapping")


def mapping_miss(r, label, only=None):
    """The largest |achieved ε − ε|/ε over the mapping's rows (or at ε = only), in %."""
    return max(100 * abs(row[label] - row["restitution"]) / row["restitution"] for row in mapping(r)
               if only is None or row["restitution"] == only)


def free_flight_row(r, scene, engine, dt=None):
    """The engines section's row of ``scene`` and ``engine`` (a tuned one, or "mujoco defaults" when asked for), at
    ``dt`` if given (tumbling-projectile has pybullet at 1e-3 and 1e-4)."""
    rows = [row for row in at(r, "sections", "engines", "rows")
            if row["scene"] == scene and row["engine"] == engine and (dt is None or row["dt"] == dt)
            and (row.get("tuning") != "out of the box" or engine.endswith("defaults"))]
    assert rows, f"results: no row of scene {scene!r}, engine {engine!r} in sections → engines → rows"
    return rows[0]


def friction_check(r, name):
    """The friction section's check named ``name`` (its "check" column: "distance, rk4", …); a name ending in "…"
    is a prefix (the rest says which run, which round-off decides)."""
    rows = [c for c in at(r, "sections", "friction", "checks")
            if (c["check"].startswith(name[:-1]) if name.endswith("…") else c["check"] == name)]
    assert rows, f"results: no check {name!r} in sections → friction → checks"
    return rows[0]


def at_rest(r, scene, integrator):
    """The friction section's run of ``scene`` held at rest (box-stack, incline-stick) with ``integrator``."""
    runs = [run for run in at(r, "sections", "friction", "at_rest", scene, "runs") if run["integrator"] == integrator]
    assert runs, f"results: no {integrator} run of {scene!r} in sections → friction → at_rest"
    return runs[0]


def reference_relative(r, scene, metric):
    """The reference's exact row of an engine-contact scene: its error relative to the closed form (no %)."""
    return abs(ec_error(r, scene, "reference exact", metric) / at(r, "sections", "engine-contact", "scenes", scene,
                                                                   "expected", metric))


# --- formatting as the pages print -------------------------------------------------------------------------


def e0(v):
    """One significant digit, the page's way: 3e-4, 1e-15 (a round-off figure moves in its first digit)."""
    mantissa, exponent = f"{abs(v):.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def e1_short(v):
    """Two significant digits with the exponent as the pages write it: 2.0e-18, 1.5e-14; 0 for zero."""
    if v == 0:
        return "0"
    mantissa, exponent = f"{v:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def e2_short(v):
    """Three significant digits, the exponent as the pages write it: 9.81e-3."""
    mantissa, exponent = f"{v:.2e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def e1(v):
    """Two significant digits as the free-flight table prints them: 1.3e-11, 9.8e-03, 0 for zero."""
    return "0" if v == 0 else f"{v:.1e}"


def signed_e1(v):
    """A signed drift as the table prints it: +6.5e-03, −1.7e-12 (a minus sign, the exponent's hyphen kept)."""
    text = f"{v:+.1e}"
    return ("−" + text[1:]) if text.startswith("-") else text


def f(digits):
    return lambda v: f"{v:.{digits}f}"


def signed(digits):
    return lambda v: f"{v:+.{digits}f}"


def absolute(fmt):
    return lambda v: fmt(abs(v))


# --- what the pages quote ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Quote:
    page: str  # under docs/
    text: str  # the page's text with {} where each figure goes
    figures: Callable  # results -> tuple of values, one per {}
    formats: tuple  # one formatter per {}
    key: str  # where in results.json the figures come from (for the failure message)

    def expected(self, results):
        values = self.figures(results)
        return self.text.format(*(fmt(v) for fmt, v in zip(self.formats, values, strict=True)))


def _versions(r):
    v = at(r, "versions")
    return v["pybullet"], v["mujoco"], v["python"]


def _mapping_column(label):
    return lambda r: tuple(row[label] for row in mapping(r))


QUOTES = [
    # docs/engines.md: the versions, from the report's header
    Quote("engines.md", "Versions measured here (the report's, as its header and docs/report/results.json record "
          "them): pybullet {}, MuJoCo {}, Python {}.", _versions, (str, str, str), "versions"),
    # the restitution mapping (engine-contact section, table "restitution mapping")
    Quote("engines.md", "achieved ε = {} / {} / {} / {} for 0.5 / 0.8 / 0.9 / 1.0 with RK4",
          _mapping_column("mujoco rk4"), (f(3),) * 4, "engine-contact → restitution_mapping → mujoco rk4"),
    Quote("engines.md", "{} / {} / {} / {} with Euler", _mapping_column("mujoco euler"), (f(3),) * 4,
          "engine-contact → restitution_mapping → mujoco euler"),
    Quote("engines.md", "penetrating {}–{} mm at the 4.2 m/s impact",
          lambda r: (1e3 * min(row["penetration"] for row in mapping(r)),
                     1e3 * max(row["penetration"] for row in mapping(r))), (f(0), f(0)),
          "engine-contact → restitution_mapping → penetration"),
    Quote("engines.md", "ε is {} / {} / {} / {} for 0.5 / 0.8 / 0.9 / 1.0", _mapping_column("pybullet exact-eps"),
          (f(3),) * 4, "engine-contact → restitution_mapping → pybullet exact-eps"),
    # MuJoCo's friction
    Quote("engines.md", "box-slide-stop stops {} m too far with it, {} m with the ellipse",
          lambda r: (ec_error(r, "box-slide-stop", "mujoco rk4 pyramidal", "stopping distance [m]"),
                     ec_error(r, "box-slide-stop", "mujoco rk4", "stopping distance [m]")), (f(3), f(3)),
          "engine-contact → scenes → box-slide-stop → rows → mujoco rk4 pyramidal, mujoco rk4 → errors → "
          "stopping distance [m]"),
    Quote("engines.md", "(incline-stick: {} mm in 2 s)",
          lambda r: (1e3 * ec_error(r, "incline-stick", "mujoco rk4", "drift at rest [m]"),), (f(2),),
          "engine-contact → scenes → incline-stick → rows → mujoco rk4 → errors → drift at rest [m]"),
    # pybullet's friction
    Quote("engines.md", "the downhill acceleration is {} m/s² ({} %) above g(sin θ − μ cos θ), while along the "
          "box's edges (incline-slide) it is exact to {} m/s²",
          lambda r: (ec_error(r, "incline-yawed", "pybullet", "acceleration [m/s²]"),
                     ec_relative(r, "incline-yawed", "pybullet", "acceleration [m/s²]"),
                     ec_error(r, "incline-slide", "pybullet", "acceleration [m/s²]")), (f(3), signed(1), e0),
          "engine-contact → scenes → incline-yawed, incline-slide → rows → pybullet → errors → acceleration"),
    Quote("engines.md", "{} % too much friction in either direction, and the sliding box turns by {} rad",
          lambda r: (ec_relative(r, "incline-slide", "pybullet maximal", "acceleration [m/s²]"),
                     at(ec_row(r, "incline-slide", "pybullet maximal"), "metrics", "orientation vs best [rad]")),
          (absolute(f(1)), f(1)),
          "engine-contact → scenes → incline-slide → rows → pybullet maximal → errors → acceleration; metrics → "
          "orientation vs best [rad]"),
    # pybullet's contact defaults on a bounce
    Quote("engines.md", "on ball-drop the second apex misses by {} m ({} % low) and the third bounce never happens",
          lambda r: (ec_error(r, "ball-drop", "pybullet", "bottom apex 2 [m]"),
                     ec_relative(r, "ball-drop", "pybullet", "bottom apex 2 [m]")), (absolute(f(3)), absolute(f(1))),
          "engine-contact → scenes → ball-drop → rows → pybullet → errors → bottom apex 2 [m]"),
    Quote("engines.md", "the apexes are within {} mm",
          lambda r: (1e3 * max(abs(ec_error(r, "ball-drop", "pybullet exact-eps", f"bottom apex {i} [m]"))
                               for i in (1, 2, 3)),), (f(1),),
          "engine-contact → scenes → ball-drop → rows → pybullet exact-eps → errors → bottom apex 1–3 [m]"),
    # what both get wrong
    Quote("engines.md", "pybullet's sequential impulses tip it by {} rad; MuJoCo solves the contacts together and "
          "keeps it flat ({} rad)",
          lambda r: (at(ec_row(r, "box-flat-drop", "pybullet"), "metrics", "orientation vs best [rad]"),
                     at(ec_row(r, "box-flat-drop", "mujoco rk4"), "metrics", "orientation vs best [rad]")),
          (f(1), e0), "engine-contact → scenes → box-flat-drop → rows → pybullet, mujoco rk4 → metrics → "
                      "orientation vs best [rad]"),
    Quote("engines.md", "the last ball leaves {} % (MuJoCo, overlapping soft contacts) and {} % (pybullet) off the "
          "exact 1 m/s",
          lambda r: (ec_relative(r, "cradle-gaps", "mujoco rk4", "v ball5 [m/s]"),
                     ec_relative(r, "cradle-gaps", "pybullet", "v ball5 [m/s]")), (absolute(f(0)),) * 2,
          "engine-contact → scenes → cradle-gaps → rows → mujoco rk4, pybullet → errors → v ball5 [m/s]"),
    Quote("engines.md", "MuJoCo's Euler and pybullet land {} ms off the closed-form first impact of ball-drop (the "
          "free fall alone errs by ½ g dt t); MuJoCo's RK4 lands on it to {} s",
          lambda r: (1e3 * ec_error(r, "ball-drop", "mujoco euler", "impact 1 [s]"),
                     ec_error(r, "ball-drop", "mujoco rk4", "impact 1 [s]")), (absolute(f(2)), e0),
          "engine-contact → scenes → ball-drop → rows → mujoco euler, mujoco rk4 → errors → impact 1 [s]"),
    # the table "What each engine cannot represent"
    Quote("engines.md", "achieved ε within {} % with RK4 at τ = 10 dt (Euler: {} % at ε = 0.5)",
          lambda r: (mapping_miss(r, "mujoco rk4"), mapping_miss(r, "mujoco euler", only=0.5)), (f(0), f(0)),
          "engine-contact → restitution_mapping → mujoco rk4, mujoco euler"),
    Quote("engines.md", "ball-drop's second apex {} % low, the third bounce never happens); with "
          "contactBreakingThreshold 1e-4 and contactERP = erp = 0 within {} %",
          lambda r: (ec_relative(r, "ball-drop", "pybullet", "bottom apex 2 [m]"),
                     mapping_miss(r, "pybullet exact-eps")),
          (absolute(f(1)), f(1)),
          "engine-contact → scenes → ball-drop → rows → pybullet → errors → bottom apex 2 [m]; restitution_mapping"),
    Quote("engines.md", "the ε it achieves on the first bounce is within {}–{} % of the scene's ({} % high at ε = 1, "
          "{} % at ε = 0.5), while that bounce's apex misses by {} % (ball-drop) and {} % (bouncing-ball-05)",
          lambda r: (min(100 * abs(row["pybullet"] - row["restitution"]) / row["restitution"] for row in mapping(r)),
                     mapping_miss(r, "pybullet"), mapping_miss(r, "pybullet", only=1.0),
                     mapping_miss(r, "pybullet", only=0.5),
                     ec_relative(r, "ball-drop", "pybullet", "bottom apex 1 [m]"),
                     ec_relative(r, "bouncing-ball-05", "pybullet", "bottom apex 1 [m]")),
          (f(1), f(1), f(1), f(1), absolute(f(1)), absolute(f(1))),
          "restitution_mapping; engine-contact → scenes → ball-drop, bouncing-ball-05 → rows → pybullet → errors → "
          "bottom apex 1 [m]"),
    Quote("engines.md", "soft: bodies sink (a resting box {} m)",
          lambda r: (ec_error(r, "box-resting", "mujoco rk4", "drift at rest [m]"),), (e0,),
          "engine-contact → scenes → box-resting → rows → mujoco rk4 → errors → drift at rest [m]"),
    Quote("engines.md", "(pyramidal on request: {} % downhill acceleration on the 45°-yawed incline)",
          lambda r: (ec_relative(r, "incline-yawed", "mujoco rk4 pyramidal", "acceleration [m/s²]"),), (signed(0),),
          "engine-contact → scenes → incline-yawed → rows → mujoco rk4 pyramidal → errors → acceleration"),
    Quote("engines.md", "is still direction-dependent ({} % on the yawed incline, exact along the box's edges); "
          "maximal bodies always use two directions ({} % too strong, and a sliding box turns by {} rad)",
          lambda r: (ec_relative(r, "incline-yawed", "pybullet", "acceleration [m/s²]"),
                     ec_relative(r, "incline-slide", "pybullet maximal", "acceleration [m/s²]"),
                     at(ec_row(r, "incline-slide", "pybullet maximal"), "metrics", "orientation vs best [rad]")),
          (signed(1), absolute(f(1)), f(0)),
          "engine-contact → scenes → incline-yawed, incline-slide → rows → pybullet, pybullet maximal"),
    # docs/friction.md: the pyramid on the yawed incline, measured by the report
    Quote("friction.md", "MuJoCo's pyramidal cone slides {} % faster, pybullet with its cone friction {} %",
          lambda r: (ec_relative(r, "incline-yawed", "mujoco rk4 pyramidal", "acceleration [m/s²]"),
                     ec_relative(r, "incline-yawed", "pybullet", "acceleration [m/s²]")), (f(0), f(1)),
          "engine-contact → scenes → incline-yawed → rows → mujoco rk4 pyramidal, pybullet → errors → acceleration"),
    Quote("friction.md", "measured with MuJoCo {} and pybullet {}, the versions in the report's header",
          lambda r: (at(r, "versions", "mujoco"), at(r, "versions", "pybullet")), (str, str), "versions"),
    Quote("friction.md", "what a pyramid of four facets on the cone would give ({} % on the diagonal)",
          lambda r: (100 * at(r, "sections", "friction", "isotropy", "pyramid_inscribed_max"),), (signed(1),),
          "friction → isotropy → pyramid_inscribed_max"),
]

# docs/friction.md beyond the engines: its own figures, which the report's friction section measures
_STOP = "engine-contact → … ; friction → checks → "
QUOTES += [
    Quote("friction.md", "turning a scene about the vertical changes the sliding acceleration by {} relative over {} "
          "yaws",
          lambda r: (friction_check(r, "a(ψ) / a(0) − 1 over 24 yaws")["error"],
                     len(at(r, "sections", "friction", "isotropy", "runs"))), (e0, str),
          "friction → checks → a(ψ) / a(0) − 1 over 24 yaws; friction → isotropy → runs"),
    Quote("friction.md", "and {} m/s where four corners share a load at the friction limit",
          lambda r: (friction_check(r, "largest De Saxcé residual of all 58 runs …")["error"],),
          (e0,), "friction → checks → largest De Saxcé residual …"),
    Quote("friction.md", "the report's verdict is at {} m/s",
          lambda r: (friction_check(r, "largest De Saxcé residual of all 58 runs …")["tolerance"],),
          (e0,), "friction → checks → largest De Saxcé residual … → tolerance"),
    Quote("friction.md", "turns {} (relative) slower than its energy curve at t = 0.16 s at dt = 1e-3 and its centre "
          "is {} m off the circle about the edge, both halving with dt (fitted order {})",
          lambda r: (friction_check(r, "θ̇ at t = 0.16 s, dt = 0.001 s")["error"],
                     friction_check(r, "centre on its circle about the edge, dt = 1e-3 s")["error"],
                     friction_check(r, "order of the rate error at t = 0.16 s (3 step sizes)")["measured"]),
          (e0, e1_short, f(2)), "friction → checks → θ̇ at t = 0.16 s, dt = 0.001 s; centre on its circle …; order …"),
    Quote("friction.md", "here the sliding box stays on the plane to {} m (the report's incline, every tilt)",
          lambda r: (friction_check(r, "on the plane (every tilt)")["error"],), (e0,),
          "friction → checks → on the plane (every tilt)"),
    # the table "Measured", row by row
    Quote("friction.md", "| `incline-slide` (30°, μ = 0.3) | a = g (sin θ − μ cos θ) = {} m/s², {} m in 2 s | a to {} "
          "relative over {} tilts (rk4, dt = {} s, {} s each), n·x constant to {} m; exact over the 2 s: {} relative |",
          lambda r: (friction_check(r, "a(0), θ = 30°")["expected"], 2 * friction_check(r, "a(0), θ = 30°")["expected"],
                     friction_check(r, "a(θ), 15 tilts with tan θ > μ")["error"],
                     sum(run["slides"] for run in at(r, "sections", "friction", "incline", "runs")),
                     at(r, "sections", "friction", "incline", "dt"), at(r, "sections", "friction", "incline", "duration"),
                     friction_check(r, "on the plane (every tilt)")["error"],
                     reference_relative(r, "incline-slide", "acceleration [m/s²]")),
          (f(5), f(5), e0, str, "{:g}".format, "{:g}".format, e0, e0),
          "friction → checks, incline; engine-contact → scenes → incline-slide → rows → reference exact"),
    Quote("friction.md", "| `incline-stick` (μ = 0.7) | no motion | {} m in 2 s (exact: {} m) |",
          lambda r: (at_rest(r, "incline-stick", "rk4")["max_displacement"],
                     at_rest(r, "incline-stick", "exact")["max_displacement"]), (e1_short, e1_short),
          "friction → at_rest → incline-stick → runs → max_displacement"),
    Quote("friction.md", "| `incline-yawed` (45°) | the same as `incline-slide` | a(ψ) = a(0) to {} relative over {} "
          "yaws; exact over the 2 s: {} relative |",
          lambda r: (friction_check(r, "a(ψ) / a(0) − 1 over 24 yaws")["error"],
                     len(at(r, "sections", "friction", "isotropy", "runs")),
                     reference_relative(r, "incline-yawed", "acceleration [m/s²]")), (e0, str, e0),
          "friction → checks → a(ψ) / a(0) − 1; engine-contact → scenes → incline-yawed → rows → reference exact"),
    Quote("friction.md", "| `box-slide-stop` | v₀²/(2μg) = {} m at v₀/(μg) = {} s | distance {} relative (exact {}; the "
          "lecture's `euler` 1.5e-3, first order, in `tests/test_friction.py`), stop time {} relative (exact {}), {} m "
          "after |",
          lambda r: (friction_check(r, "distance, rk4")["expected"],
                     friction_check(r, "stop time (stick event), rk4")["expected"],
                     friction_check(r, "distance, rk4")["error"], friction_check(r, "distance, exact")["error"],
                     friction_check(r, "stop time (stick event), rk4")["error"],
                     friction_check(r, "stop time (stick event), exact")["error"],
                     max(friction_check(r, "motion after the stop, rk4")["error"],
                         friction_check(r, "motion after the stop, exact")["error"])),
          (f(6), f(6), e1_short, e1_short, e1_short, e1_short, e1_short), "friction → checks → stop"),
    Quote("friction.md", "| `sphere-roll` | rolls at 2v₀/(7μg) = {} s at 5v₀/7 | {} and {} relative (dt = 1e-3) |",
          lambda r: (friction_check(r, "stick event, dt = 0.001 s")["expected"],
                     friction_check(r, "stick event, dt = 0.001 s")["error"],
                     friction_check(r, "v and ω r after t*, dt = 0.001 s")["error"]), (f(6), e1_short, e1_short),
          "friction → checks → rolling, dt = 0.001 s"),
    Quote("friction.md", "| `backspin-bounce` | v = ({}, 0, {}) m/s, ω = (0, {}, 0) rad/s | to {} relative (exact: {}) |",
          lambda r: (at(r, "sections", "friction", "backspin", "v_x"), at(r, "sections", "friction", "backspin", "v_z"),
                     at(r, "sections", "friction", "backspin", "omega_y"),
                     max(c["error"] for c in at(r, "sections", "friction", "checks")
                         if c["group"] == "backspin" and c["check"].endswith(", rk4") and c["unit"] == "relative"),
                     max(c["error"] for c in at(r, "sections", "friction", "checks")
                         if c["group"] == "backspin" and c["check"].endswith(", exact") and c["unit"] == "relative")),
          (lambda v: f"{v:.1f}".replace("-", "−"), f(1), lambda v: f"{v:.0f}".replace("-", "−"), e1_short, e1_short),
          "friction → backspin; friction → checks → backspin (the relative ones)"),
    Quote("friction.md", "| `box-stack` (10 s at dt = 1e-2) | no motion, no energy | top box {} m, energy rise {} J "
          "(exact: {} m) |",
          lambda r: (at_rest(r, "box-stack", "rk4")["displacement"]["top"], at_rest(r, "box-stack", "rk4")["energy_rise"],
                     at_rest(r, "box-stack", "exact")["max_displacement"]), (e1_short, e1_short, e1_short),
          "friction → at_rest → box-stack → runs"),
]

# docs/engines.md: the figures of the contact mapping and of free flight that the report also measures
QUOTES += [
    Quote("engines.md", "(at τ = {} ms, ε = {}: {} at dt = 1e-3, {} at 1e-4, {} at 2.5e-5)",
          lambda r: (1e3 * at(r, "sections", "engine-contact", "mapping_step_limit", "tau"),
                     at(r, "sections", "engine-contact", "mapping_step_limit", "restitution"),
                     *(row["restitution"] for row in at(r, "sections", "engine-contact", "mapping_step_limit", "rows"))),
          ("{:g}".format, "{:g}".format, f(3), f(3), f(4)), "engine-contact → mapping_step_limit"),
    Quote("engines.md", "rises after its first impact to a centre height of {} m with the default damping {} and to "
          "{} m with the damping alone set to 0 (closed form {} m",
          lambda r: tuple(at(r, "sections", "engine-contact", "pybullet_damping", k)
                          for k in ("with", "damping", "without", "closed_form")), (f(3), "{:g}".format, f(3), f(3)),
          "engine-contact → pybullet_damping"),
    Quote("engines.md", "Wall times are not given here: the report's engines section times each run as the minimum of "
          "up to {} runs with their spread",
          lambda r: (max(row["runs"] for row in at(r, "sections", "engines", "rows")),), (str,),
          "engines → rows → runs"),
    Quote("engines.md", "(the kinetic energy grows: {} % over the 20 s tennis-racket run at dt = 1e-3)",
          lambda r: (100 * free_flight_row(r, "tennis-racket", "pybullet")["energy_drift"],), (signed(1),),
          "engines → rows → tennis-racket, pybullet → energy_drift"),
    Quote("engines.md", "bias ½ |g| dt t of semi-implicit Euler ({} m at t = 2 s)",
          lambda r: (free_flight_row(r, "spinning-projectile", "pybullet")["x"],), (e2_short,),
          "engines → rows → spinning-projectile, pybullet → x"),
    Quote("engines.md", "MuJoCo with RK4 reproduces the exact motion to {} rad or better over 10–20 s",
          lambda r: (max(row["orientation"] for row in at(r, "sections", "engines", "rows")
                         if row["engine"] == "mujoco rk4" and row["duration"] >= 10),), (e0,),
          "engines → rows → mujoco RK4 (10–20 s) → orientation"),
    Quote("engines.md", "so the first-order engines' orientation differs by up to {} rad there",
          lambda r: (max(free_flight_row(r, "tennis-racket", e)["orientation"]
                         for e in ("pybullet", "mujoco defaults")),), (f(2),),
          "engines → rows → tennis-racket, pybullet and mujoco defaults → orientation"),
    Quote("engines.md", "tumbling projectile (MuJoCo RK4 at dt = 1e-3: {} rad over 10 s; pybullet at dt = 1e-4: {} rad)",
          lambda r: (free_flight_row(r, "tumbling-projectile", "mujoco rk4", dt=1e-3)["orientation"],
                     free_flight_row(r, "tumbling-projectile", "pybullet", dt=1e-4)["orientation"]), (e1_short, f(3)),
          "engines → rows → tumbling-projectile, mujoco RK4 (dt 1e-3) and pybullet (dt 1e-4) → orientation"),
]


def rest_run(r, integrator):
    """The collisions section's run of the ball coming to rest (ε = 0.8) with ``integrator``."""
    runs = [run for run in at(r, "sections", "collisions", "rest", "runs") if run["integrator"] == integrator]
    assert runs, f"results: no {integrator} run in sections → collisions → rest → runs"
    return runs[0]


QUOTES += [
    Quote("engines.md", "both engines let it pass (no\n  continuous collision detection by default); the reference finds "
          "the hit at {} ms",
          lambda r: (1e3 * next(run["time"] for run in at(r, "sections", "collisions", "bullet", "runs")
                                if run["integrator"] == "exact"),), ("{:g}".format,),
          "collisions → bullet → runs → exact → time"),
    # docs/contact.md: the collisions section's figures
    Quote("contact.md", "(measured: `exact` rests {} s before t∞, `rk4` at dt = {} {} s before it)",
          lambda r: (rest_run(r, "exact")["early"], at(r, "sections", "collisions", "rest", "dt"),
                     rest_run(r, "rk4")["early"]),
          (e1_short, e0, e1_short), "collisions → rest → dt; runs → exact, rk4 → early"),
    Quote("contact.md", "Measured on `box-corner-drop` (`{}`, dt = {}): {} events, all before\n  t = 1 s, five position "
          "corrections, the mechanical energy never rises by more than {} J between\n  samples, and the box ends at "
          "rest on a face (|ω| = {} rad/s",
          lambda r: tuple(at(r, "sections", "collisions", "corner", k) for k in
                          ("integrator", "dt", "events", "max_energy_rise_between_samples", "omega_end")),
          (str, e0, str, e1_short, e0), "collisions → corner"),
]


# docs/engines.md, table "Measured deviations from the exact motion": the cells the report's free-flight engine
# table also has (the engines section: orientation and x of mujoco RK4 and the tuned pybullet, and the rotational
# energy drift where the scene has no gravity). The rest of that table (pybullet maximal, damped-spin, L, wall
# time) comes from the snippet under it.
FREE_FLIGHT_TABLE = "| scene (duration) | engine | orientation, rad | x, m | L, rel. | E_rot drift |"
# page's name -> the report's ("mujoco defaults" in free flight is MuJoCo's Euler: its other defaults act on contacts)
FREE_FLIGHT_ENGINES = {"mujoco rk4": "mujoco rk4", "mujoco Euler": "mujoco defaults", "pybullet": "pybullet"}


def _fold(text):
    return re.sub(r"\s+", " ", text)


def _page(name):
    with open(os.path.join(DOCS, name), encoding="utf-8") as fh:
        return fh.read()


@pytest.fixture(scope="module")
def results():
    if not os.path.exists(RESULTS):
        pytest.fail(f"no {RESULTS}: `rigid report` writes it")
    with open(RESULTS, encoding="utf-8") as fh:
        return json.load(fh)


@pytest.mark.parametrize("quote", QUOTES, ids=[f"{q.page}:{q.text[:40]}" for q in QUOTES])
def test_page_quotes_the_reports_figure(quote, results):
    expected = quote.expected(results)
    assert _fold(expected) in _fold(_page(quote.page)), (
        f"docs/{quote.page} should read {expected!r} (from results.json: {quote.key}); "
        "update the page to the report's figures or drop the figure and link the report's section")


def _free_flight_rows(page):
    """(scene, engine) -> cells of the page's table of measured deviations (the scene carried down blank cells)."""
    lines = page.splitlines()
    start = lines.index(FREE_FLIGHT_TABLE)
    rows, scene = {}, None
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        scene = cells[0].split(" (")[0] if cells[0] else scene
        rows[scene, cells[1]] = cells
    return rows


def test_free_flight_table_agrees_with_the_reports_engine_rows(results):
    rows = _free_flight_rows(_page("engines.md"))
    checked = 0
    for (scene, engine), cells in rows.items():
        if engine not in FREE_FLIGHT_ENGINES or not any(r["scene"] == scene for r in at(results, "sections",
                                                                                            "engines", "rows")):
            continue
        row = free_flight_row(results, scene, FREE_FLIGHT_ENGINES[engine])
        want = [e1(row["orientation"]), e1(row["x"])]
        got = cells[2:4]
        if row["energy_drift"] is not None:
            want.append(signed_e1(row["energy_drift"]))
            got.append(cells[5])
        assert got == want, f"docs/engines.md, {scene} {engine}: {got} where the report has {want}"
        checked += 1
    assert checked >= 9  # four scenes of the report's table, two engines each, and mujoco Euler on the projectile


# Figures the pages quote that results.json does not hold: each with where it comes from instead. The test below
# keeps the list honest (each text must still be on its page), so a figure that moves into the report, or off
# the page, is noticed here.
NOT_IN_RESULTS = [
    ("friction.md", "1e-16 to 1e-14 m/s on the built-in scenes",
     "residual of every built-in scene: the report's friction section runs 58 of them, not all (tests/test_friction.py)"),
    ("friction.md", "a tilted rod gains 16 % of its energy at ε = 1", "a naive law the code does not run "
     "(tests/test_friction_law.py)"),
    ("friction.md", "the lecture's `euler` 1.5e-3, first order", "the report runs box-slide-stop with rk4 and exact only"),
    ("engines.md", "MuJoCo measured +10 to +19 %", "the bilateral mapping, which the adapter does not use"),
    ("engines.md", "measured ε up to 6.6 for a target of 0.8", "the positive solref form, which the adapter does not use"),
    ("engines.md", "(0.491\n  for 0.7), with √ε with ε (0.7016)", "a hand check of the product rule (tests/test_engines_contact.py)"),
    ("engines.md", "2.5e-14 rad over the 2 s\nspinning-projectile run; 3.5e-9 rad over the 20 s tennis racket",
     "engine against engine: the report gives each against the exact motion (both 2.30e-02 on the projectile)"),
    ("engines.md", "Measured on an anisotropic tumbling body: 1e-11 rad from the reference",
     "damping: the report's engine scenes have none (tests/test_engines.py)"),
    ("engines.md", "(measured ratios 2.02 and 1.99 from dt = 1e-2 to 5e-3; RK4: 16.0)",
     "tests/test_engines.py's convergence check; the report's work-precision section fits orders on its own steps"),
    ("engines.md", "rk4's energy change over the 200 bounces −0.120 → −0.208 J",
     "the MuJoCo 4.1.0 → 4.2.0 comparison of the baselines (validation/baselines), not a report run"),
    ("engines.md", "all 518 of MuJoCo and 452 of 456 of pybullet", "the baselines' rerun of 2026-12-24, not a report run"),
    ("contact.md", "five position corrections", "the collisions section does not count them"),
    ("contact.md", "centre 1.3e-10 m below 0.1 m, within the\n  contact distance 2.7e-10 m",
     "the collisions section keeps box-corner-drop's final |ω| and energy, not its height"),
]


@pytest.mark.parametrize("page, text, why", NOT_IN_RESULTS, ids=[f"{p}:{t[:30]}" for p, t, _ in NOT_IN_RESULTS])
def test_figures_the_results_do_not_hold_are_still_where_the_list_says(page, text, why):
    assert _fold(text) in _fold(_page(page)), f"docs/{page} no longer says {text!r} ({why}): update NOT_IN_RESULTS"


def _table(page, heading):
    """The rows (lines) of the first table under ``heading`` in ``page``, header and rule left out."""
    lines = page[page.index(heading):].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append(line)
    return rows


def test_every_row_of_frictions_measured_table_is_the_reports(results):
    """friction.md's table "Measured" holds no figure of its own: each row is a quote of the report's results
    (so a row added by hand, or a figure edited in one, fails here or in the quotes above)."""
    quoted = {_fold(q.expected(results)) for q in QUOTES if q.page == "friction.md"}
    rows = _table(_page("friction.md"), "## Measured")
    assert len(rows) == 7
    for row in rows:
        assert _fold(row) in quoted, f"docs/friction.md, table Measured: {row!r} is not a quote of results.json"


def test_formats_print_as_the_pages_do():
    assert e0(3.1e-4) == "3e-4" and e0(-1.4e-15) == "1e-15" and e0(2.2e-16) == "2e-16"
    assert e1(0.0) == "0" and e1(1.27e-11) == "1.3e-11" and signed_e1(-1.7e-12) == "−1.7e-12"
    assert signed(1)(8.7) == "+8.7" and absolute(f(1))(-24.74) == "24.7"


# --- the report's header: what pairs a report with a baseline ---------------------------------------------


def test_report_header_gives_date_commit_machine_and_versions(tmp_path, monkeypatch):
    """A report says when, from which commit and on which machine it was made, with the versions of everything
    that made its figures; results.json holds the same but no clock time (so it stays comparable)."""
    import matplotlib.pyplot as plt

    from validation import report
    from validation.report import common

    def tiny(progress):
        fig, _ = plt.subplots()
        return report.Section("tiny", "A tiny section", "Text.", [report.Figure("tiny", fig, "A figure.")], {"v": 1})

    monkeypatch.setattr(report, "SECTIONS", {"tiny": tiny})
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1798070400")  # 2026-12-24 00:00 UTC
    report.write_report(tmp_path, progress=lambda what: None)
    header = (tmp_path / "index.md").read_text(encoding="utf-8").split("Contents:")[0]
    made = json.loads((tmp_path / "results.json").read_text(encoding="utf-8"))
    assert f"Made on 2026-12-24 (UTC) from commit {made['commit']} on " in header
    assert made["commit"] == common.commit() and made["commit"] != ""
    m = made["machine"]
    assert m["cpus"] == (os.cpu_count() or 1) and m["processor"] and m["system"] and m["architecture"]
    assert f"{m['processor']}, {m['cpus']} CPU" in header
    for package in ("python", "numpy", "scipy", "mujoco", "pybullet"):
        assert f"{package} {made['versions'][package]}" in header
    assert "2026-12-24" not in (tmp_path / "results.json").read_text(encoding="utf-8")


def test_commit_is_unknown_outside_a_checkout(tmp_path, monkeypatch):
    from validation.report import common

    from validation import provenance

    monkeypatch.setattr(provenance, "REPOSITORY", str(tmp_path))  # no .git here (nor, in a tmp dir, above)
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path.parent))
    assert common.commit() == "unknown"
