"""docs/_ext/plain_docstrings: the project's plain-text docstrings as reStructuredText, rendered by docutils
as the site shows them (what the reader sees, and no warning, since the site builds with -W)."""

import html
import io
import pathlib
import re
import sys

import pytest
from docutils.core import publish_parts  # the test extra has docutils

pytestmark = pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")  # docutils 0.22 on writer_name
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "docs" / "_ext"))
from plain_docstrings import plain_to_rst  # noqa: E402


def rendered(text):
    err = io.StringIO()
    body = publish_parts("\n".join(plain_to_rst(text.splitlines())), writer_name="html5",
                         settings_overrides={"warning_stream": err, "report_level": 2})["body"]
    assert err.getvalue() == "", err.getvalue()
    return body


def visible(body):
    return html.unescape(re.sub(r"<[^>]+>", "", body))


def test_norms_products_and_names_are_text():
    body = rendered("The speed |v| of a * b, at plot_* files and ``x*y|z``.")
    assert visible(body).strip() == "The speed |v| of a * b, at plot_* files and x*y|z."


def test_emphasis_and_strong_stay_markup():
    body = rendered("It is *not* the slide's, and **never** a * b.")
    assert "<em>not</em>" in body and "<strong>never</strong>" in body and "a * b" in visible(body)


def test_a_name_colon_table_keeps_one_row_a_line():
    body = rendered("x  : (3,) position, m\nv  : (3,) velocity, m/s")
    assert "<p>" not in body and body.count('class="line"') == 2


def test_a_hanging_continuation_of_a_row_stays_with_its_row():
    body = rendered("dt : step, s; the last interval to\n     ``duration`` is split equally\nduration : s")
    assert "``" not in visible(body) and "docutils literal" in body and "<pre" not in body


def test_an_indented_block_after_a_line_is_a_literal_block():
    body = rendered("The rotation, by Rodrigues' formula\n\n    exp([θ]×) = I + (sin|θ| / |θ|) [θ]×\n\nback.")
    assert "<pre" in body and "exp([θ]×) = I + (sin|θ| / |θ|) [θ]×" in visible(body)


def test_an_indented_block_with_literals_shows_them_as_code():
    body = rendered("Use:\n\n    ``rigid report``      the main job\n    ``rigid plot``        a figure")
    assert "<pre" in body and "``" not in visible(body) and body.count("docutils literal") == 2


def test_an_indented_list_is_a_list():
    assert "<li>" in rendered("Branches:\n  - one\n  - two")


def test_a_list_item_wrapped_with_a_deeper_indent_stays_one_item():
    body = rendered("- first item that wraps\n    onto the next line\n- second")
    assert "<pre" not in body and body.count("<li>") == 2


def test_a_literal_over_two_lines_shows_no_backslash():
    assert "\\" not in visible(rendered("one ``{\"a\": x *\ny | z}`` document"))


def test_escapes_do_not_show_in_literal_blocks_or_doctests():
    assert "\\" not in visible(rendered(">>> a * b\n6"))


def test_an_option_like_line_is_text():
    body = rendered("-x  the x option")
    assert "<kbd" not in body and "option-list" not in body and "-x" in visible(body)


def test_an_underlined_heading_is_a_rubric():
    body = rendered("Text.\n\nPolyhedra: the separating-axis test\n-----------------------------------\nAlong u.")
    assert "rubric" in body and "Polyhedra: the separating-axis test" in visible(body)


def test_a_block_already_marked_for_rst_stays_one_literal_block():
    body = rendered("Formula\n\n::\n\n    a | b * c")
    assert body.count("<pre") == 1 and "a | b * c" in visible(body)
