"""The report writer: whole files or nothing, and nothing else in the output folder is touched."""

import json
import os

import matplotlib.pyplot as plt
import pytest

from validation import report


def tiny_section(progress):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    return report.Section("tiny", "A tiny section", "Some text.\n\n{figure:line}\n", [report.Figure("line", fig, "A line.")],
                          {"value": 1.5}, files={"tiny-page.md": "# extra page\n"})


def broken_section(progress):
    raise RuntimeError("section failed")


@pytest.fixture
def sections(monkeypatch):
    monkeypatch.setattr(report, "SECTIONS", {"tiny": tiny_section, "broken": broken_section})


def test_full_report_leaves_other_files_alone(tmp_path, monkeypatch):
    monkeypatch.setattr(report, "SECTIONS", {"tiny": tiny_section})
    (tmp_path / "handwritten.md").write_text("keep me")
    path = report.write_report(tmp_path, progress=lambda what: None)
    assert os.path.basename(path) == "index.md"
    assert (tmp_path / "handwritten.md").read_text() == "keep me"
    text = (tmp_path / "index.md").read_text()
    assert "![line](figures/line.png)" in text and "*A line.*" in text and "{figure:" not in text
    assert (tmp_path / "figures" / "line.png").stat().st_size > 0
    assert (tmp_path / "tiny-page.md").read_text() == "# extra page\n"
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["sections"]["tiny"]["value"] == 1.5 and "numpy" in results["versions"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures", "handwritten.md", "index.md", "results.json",
                                                           "tiny-page.md"]


def test_one_section_never_overwrites_the_full_report(tmp_path, sections):
    (tmp_path / "index.md").write_text("the full report")
    path = report.write_report(tmp_path, only="tiny", progress=lambda what: None)
    assert os.path.basename(path) == "section-tiny.md"
    assert (tmp_path / "index.md").read_text() == "the full report"
    assert (tmp_path / "results-tiny.json").exists()


def test_a_failing_section_writes_nothing(tmp_path, sections):
    (tmp_path / "index.md").write_text("old report")
    with pytest.raises(RuntimeError, match="section failed"):
        report.write_report(tmp_path, progress=lambda what: None)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["index.md"]  # no partial folder, no new files
    assert (tmp_path / "index.md").read_text() == "old report"


def test_unknown_section_is_a_clear_error(tmp_path, sections):
    from validation.cli import CLIError

    with pytest.raises(CLIError, match="sections: tiny, broken"):
        report.write_report(tmp_path, only="nope")
