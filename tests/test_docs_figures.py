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


def free_flight_row(r, scene, engine):
    rows = [row for row in at(r, "sections", "engines", "rows")
            if row["scene"] == scene and row["engine"] == engine and row.get("tuning") != "out of the box"]
    assert rows, f"results: no row of scene {scene!r}, engine {engine!r} in sections → engines → rows"
    return rows[0]


# --- formatting as the pages print -------------------------------------------------------------------------


def e0(v):
    """One significant digit, the page's way: 3e-4, 1e-15 (a round-off figure moves in its first digit)."""
    mantissa, exponent = f"{abs(v):.0e}".split("e")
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
    Quote("engines.md", "the first bounce is within {} %, later ones much worse",
          lambda r: (ec_relative(r, "ball-drop", "pybullet", "bottom apex 1 [m]"),), (absolute(f(0)),),
          "engine-contact → scenes → ball-drop → rows → pybullet → errors → bottom apex 1 [m]"),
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

# docs/engines.md, table "Measured deviations from the exact motion": the cells the report's free-flight engine
# table also has (the engines section: orientation and x of mujoco RK4 and the tuned pybullet, and the rotational
# energy drift where the scene has no gravity). The rest of that table (pybullet maximal, damped-spin, L, wall
# time) comes from the snippet under it.
FREE_FLIGHT_TABLE = "| scene (duration) | engine | orientation, rad | x, m | L, rel. | E_rot drift | wall, s |"
FREE_FLIGHT_ENGINES = {"mujoco RK4": "mujoco RK4", "pybullet": "pybullet"}  # page's name -> the report's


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
    assert checked >= 8  # four scenes of the report's table, two engines each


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

    monkeypatch.setattr(common, "REPOSITORY", str(tmp_path))  # no .git here (nor, in a tmp dir, above)
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path.parent))
    assert common.commit() == "unknown"
