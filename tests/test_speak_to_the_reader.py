"""The pages speak to their reader, not to the project's tracker: no page of docs/ and no part of the report names
an issue ("issue 22", "the issue's 5 %", "item 3 of the issue"). A reader has no tracker; a target is stated with
its reason where it is used."""

import pathlib
import re

import pytest

DOCS = pathlib.Path(__file__).resolve().parent.parent / "docs"
PAGES = sorted(DOCS.glob("*.md")) + [DOCS / "report" / "index.md"]

# "issue 22", "issues 20", "the issue's", "the issue asks", "of the issue": the project's tracker. A library's own
# bug tracker cited as a source ("scipy issue #25389") is a reference a reader can follow, and is allowed.
TRACKER = re.compile(r"\bissues? \d|\bthe issue\b|\bof the issue\b", re.IGNORECASE)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(DOCS).as_posix())
def test_no_page_names_an_issue_of_the_tracker(page):
    found = [f"{page.name}:{n}: {line.strip()[:80]}" for n, line in enumerate(page.read_text().splitlines(), 1)
             if TRACKER.search(line)]
    assert not found, "\n".join(found)


def test_the_check_finds_the_phrasings_it_is_for():
    for line in ("the spheres' margin to issue 9's 2×", "What the issue asks is still far", "item 3 of the issue",
                 "Issues 20 and 22"):
        assert TRACKER.search(line), line
    assert not TRACKER.search("scipy issue #25389, and was dropped")
