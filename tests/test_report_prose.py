"""The report's prose: sections are a column of subsections joined into one, explanations live once in docs/
and the report links them (every link lands on a heading), and the friction law is written in one place."""

import inspect
import pathlib
import re

import matplotlib.pyplot as plt
import pytest

from validation.report import collisions, free_flight, friction
from validation.report.common import Figure, Section, heading_anchor, join

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"

# The longest a section() may grow while it stays the column of its subsection calls plus the join
# (they were 188, 216 and 283 lines of f-string prose).
COLUMN_LINES = 20


def anchors(page):
    """The anchors of a docs page's headings (## and ###, as myst_heading_anchors = 3 makes them)."""
    text = (DOCS / page).read_text(encoding="utf-8")
    return {heading_anchor(m.group(1)) for m in re.finditer(r"^#{1,3} (.+)$", text, flags=re.M)}


def docs_links(markdown):
    """(page, anchor or None) of every link from the report (docs/report/) to a hand-written page of docs/."""
    return [(m.group(1), m.group(2)) for m in re.finditer(r"\]\(\.\./([\w-]+\.md)(?:#([\w-]+))?\)", markdown)]


# --- the column ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("module", [free_flight, collisions, friction])
def test_section_is_a_column_of_subsections_plus_a_join(module):
    source = inspect.getsource(module.section)
    assert len(source.splitlines()) <= COLUMN_LINES, len(source.splitlines())
    assert "join(" in source and "f\"" not in source


def test_join_puts_each_part_under_its_heading_in_order_and_merges_its_numbers():
    fig, _ = plt.subplots()
    one = Section("one", "First part", "Text of one.\n\n{figure:f1}\n", [Figure("f1", fig, "A figure.")],
                  {"one": 1, "residuals": {"a": 1e-15}}, checks=[{"check": "a"}])
    two = Section("two", "Second part", "Text of two.\n", [], {"two": 2, "residuals": {"b": 2e-15}},
                  checks=[{"check": "b"}])
    section = join("key", "Title", ["Intro.", ""], [one, two])
    plt.close(fig)
    assert section.markdown == ("Intro.\n\n### First part\n\nText of one.\n\n{figure:f1}\n\n"
                                "### Second part\n\nText of two.\n")
    assert [f.name for f in section.figures] == ["f1"]
    assert [c["check"] for c in section.checks] == ["a", "b"]
    assert section.data == {"one": 1, "two": 2, "residuals": {"a": 1e-15, "b": 2e-15}}
    assert (section.key, section.title) == ("key", "Title")


# --- links into docs/ ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("page, heading", [
    ("friction.md", friction.FRICTION_SOLVE),
    ("friction.md", friction.FRICTION_LIMITS),
    ("contact.md", collisions.CONTACT_TIME_OF_IMPACT),
    ("contact.md", collisions.CONTACT_RESTING_SPEED),
    ("contact.md", collisions.CONTACT_IMPACTS),
    ("index.md", collisions.READING_GUIDE),
    ("index.md", free_flight.INTEGRATORS_AT_A_GLANCE),
    ("errata.md", free_flight.ERRATUM_EULER),
])
def test_every_heading_the_report_links_to_is_on_its_page(page, heading):
    assert heading_anchor(heading) in anchors(page), (page, heading)


# --- the friction law, explained once -----------------------------------------------------------------------

# Lines of the explanation that only a text explaining the law would write: the sliding rule and the time at
# which a sliding contact stops inside a step.
FRICTION_EXPLANATION = ("λ_t = −μ λ_n v_t⁺/|v_t⁺|", "τ* = h s(0)/(s(0) − s_kin(h))")
GENERATED = {"derivations.md", "gallery.md"}  # written by code, not by hand


def hand_written_sources():
    pages = [p for p in DOCS.glob("*.md") if p.name not in GENERATED]
    return pages + sorted((ROOT / "validation" / "report").glob("*.py"))


@pytest.mark.parametrize("line", FRICTION_EXPLANATION)
def test_the_friction_law_is_explained_in_docs_friction_md_only(line):
    holding = [p.relative_to(ROOT).as_posix() for p in hand_written_sources() if line in p.read_text(encoding="utf-8")]
    assert holding == ["docs/friction.md"]


def test_the_friction_module_links_the_explanation_rather_than_repeating_it():
    text = (ROOT / "reference" / "collision" / "friction.py").read_text(encoding="utf-8")
    assert "Painlevé's paradox" not in text and "Anitescu (2006)" not in text


def test_every_link_within_the_report_points_to_a_heading_on_it():
    # "[…](#work-precision)" had used a section's key, not its heading's anchor: the site's build (sphinx -W) fails on
    # it, and a reader's click goes nowhere
    import re

    from validation.report.common import heading_anchor

    page = pathlib.Path(__file__).resolve().parent.parent / "docs" / "report" / "index.md"
    text = page.read_text()
    anchors = {heading_anchor(line.lstrip("#").strip()) for line in text.splitlines() if line.startswith("#")}
    targets = set(re.findall(r"\]\(#([^)]+)\)", text))
    assert targets and targets <= anchors, sorted(targets - anchors)
