"""The gallery: one entry per built-in scene, its picture and animation, the page, and the example scripts."""

import dataclasses
import io
import json
import pathlib
import re

import pytest
from PIL import Image

from validation import gallery
from validation.builtin import load, scene_names
from validation.pictures import QUANTITIES

DOCS = pathlib.Path(__file__).resolve().parent.parent / "docs"
EXAMPLES = DOCS / "examples"
QUICK = ("bullet-wall", "cradle-gaps")  # the two cheapest scenes (0.02 s and 0.15 s to simulate)


def test_every_builtin_scene_has_one_entry_and_nothing_else_has():
    assert sorted(e.scene for e in gallery.ENTRIES) == scene_names()


@pytest.mark.parametrize("entry", gallery.ENTRIES, ids=lambda e: e.scene)
def test_an_entry_asks_for_known_quantities_and_a_run_within_the_scenes(entry):
    assert entry.show and all(q in QUANTITIES or q == "events" for q in entry.show)
    scene = load(entry.scene)
    if entry.duration is None:
        assert not entry.why_short
    else:  # shortened: a real shortening, and the page says why
        assert 0 < entry.duration < scene.duration and entry.why_short
    duration = entry.duration or scene.duration
    times = gallery.pose_times(entry, duration)
    assert times and all(0 <= t <= duration for t in times)


def test_the_example_scripts_are_the_ones_the_table_makes():
    assert gallery.write_examples(EXAMPLES, check=True) == []
    on_disk = sorted(p.name for p in EXAMPLES.glob("plot_*.py"))
    assert on_disk == sorted(gallery.example_name(e) for e in gallery.ENTRIES)


def test_check_finds_a_changed_example_and_writes_nothing(tmp_path):
    gallery.write_examples(tmp_path)
    target = tmp_path / gallery.example_name(gallery.ENTRIES[0])
    target.write_text(target.read_text() + "# edited\n")
    assert gallery.write_examples(tmp_path, check=True) == [target.name]
    assert target.read_text().endswith("# edited\n")
    assert gallery.main([str(tmp_path), "--check"]) == 1
    assert gallery.main([str(tmp_path)]) == 0 and gallery.write_examples(tmp_path, check=True) == []


def test_every_example_compiles_without_a_warning():
    """An invalid escape in a docstring is a SyntaxWarning today and an error tomorrow: the docstrings are raw."""
    import warnings

    for path in sorted(EXAMPLES.glob("plot_*.py")):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            compile(path.read_text(encoding="utf-8"), str(path), "exec")


def _frame_durations(source):
    with Image.open(source) as gif:
        out = []
        for k in range(gif.n_frames):
            gif.seek(k)
            out.append(gif.info["duration"])
        return out


@pytest.mark.parametrize("name", QUICK)
def test_an_example_script_runs_and_leaves_its_two_figures(name):
    """What sphinx-gallery does with it: run the file, then collect the open figures."""
    import matplotlib.pyplot as plt

    plt.close("all")
    path = EXAMPLES / gallery.example_name(gallery.entry(name))
    namespace = {"__name__": "__main__"}
    exec(compile(path.read_text(), str(path), "exec"), namespace)
    assert namespace["traj"].meta["scene"] == name
    assert len(plt.get_fignums()) == 2  # the plot and the poses
    plt.close("all")


def _png(data):
    image = Image.open(io.BytesIO(data))
    assert image.format == "PNG"
    return image.size


@pytest.mark.parametrize("name", QUICK[:1])  # every scene: the slow test below
def test_render_makes_a_picture_and_an_animation_of_the_promised_size(name):
    r = gallery.render(gallery.entry(name))
    width, height = _png(r["png"])
    panels = len(gallery.entry(name).show)
    assert (width, height) == (9 * gallery.PNG_DPI, round((2.6 * panels + 0.6) * gallery.PNG_DPI))
    gif = Image.open(io.BytesIO(r["gif"]))
    frames = round(gallery.CLIP_SECONDS * gallery.FPS) + 1  # both ends of the run
    assert gif.format == "GIF" and gif.n_frames == frames == r["frames"]
    assert set(_frame_durations(io.BytesIO(r["gif"]))) == {1000 / gallery.FPS}  # it plays at FPS, as the page says
    assert gif.size == (round(4.2 * gallery.GIF_DPI),) * 2
    assert r["speed"] == pytest.approx(load(name).duration / gallery.CLIP_SECONDS)


def _page_files(page):
    return re.findall(r"\]\((figures/[^)]+)\)", page)


def test_the_page_has_every_scene_with_its_two_pictures(tmp_path, monkeypatch):
    """write_report(only="gallery") on the quickest entry: the page, its JSON and its files, nothing else."""
    from validation import report

    monkeypatch.setattr(gallery, "ENTRIES", tuple(gallery.entry(n) for n in QUICK[:1]))
    (tmp_path / "hand-written.md").write_text("keep me")
    path = report.write_report(tmp_path, only="gallery", progress=lambda what: None, jobs=1)
    page = pathlib.Path(path).read_text()
    assert pathlib.Path(path) == tmp_path / "gallery.md"
    name = QUICK[0]
    assert f"\n## {name}\n" in page and f"figures/gallery-{name}.gif" in page
    files = _page_files(page)
    assert len(files) == 2 and all((tmp_path / f).is_file() for f in files)
    data = json.loads((tmp_path / "gallery.json").read_text())
    assert set(data["sections"]["gallery"]["scenes"]) == {name} and data["versions"]["numpy"]
    facts = data["sections"]["gallery"]["scenes"][name]  # the caption tells what the run and the files hold
    caption = page[page.index(f"## {name}"):]
    assert f"{facts['moving_bodies']} moving body," in caption and f"{facts['events']} contact event" in caption
    assert facts["moving_bodies"] == 1 and facts["events"] == len(gallery.simulate(gallery.entry(name)).events)
    assert f"{facts['frames']} frames at {gallery.FPS} fps" in caption
    assert f"--fps {gallery.FPS} --speed {facts['speed']:.3g}" in caption
    assert (tmp_path / "hand-written.md").read_text() == "keep me"
    assert not list(tmp_path.glob(".report-partial-*")) and not (tmp_path / "index.md").exists()


def test_the_gallery_is_a_page_of_its_own_not_part_of_the_whole_report():
    from validation import report

    assert "gallery" in report.PAGES and "gallery" not in report.SECTIONS
    assert report.default_folder("gallery") == "docs" and report.default_folder(None) == "docs/report"


def test_docs_gallery_holds_every_builtin_scene_and_its_files_are_there():
    page = (DOCS / "gallery.md").read_text()
    for name in scene_names():
        assert f"\n## {name}\n" in page
        assert f"figures/gallery-{name}.png" in page and f"figures/gallery-{name}.gif" in page
    assert all((DOCS / f).is_file() for f in _page_files(page))
    for name in scene_names():  # what the page says about the animation is what the file holds
        gif = Image.open(DOCS / "figures" / f"gallery-{name}.gif")
        assert gif.n_frames == round(gallery.CLIP_SECONDS * gallery.FPS) + 1
        assert set(_frame_durations(DOCS / "figures" / f"gallery-{name}.gif")) == {1000 / gallery.FPS}


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_the_whole_gallery_renders_every_scene():
    """Every entry, as ``rigid report --only gallery`` runs them (one process here)."""
    first = None
    for entry in gallery.ENTRIES:
        r = gallery.render(entry)
        first = first or r
        assert _png(r["png"])[0] == 9 * gallery.PNG_DPI
        assert Image.open(io.BytesIO(r["gif"])).n_frames == r["frames"] == round(gallery.CLIP_SECONDS * gallery.FPS) + 1
    # same input, same bytes (no dates, no random state): the committed files move only when the motion or the
    # drawing does
    again = gallery.render(gallery.ENTRIES[0])
    assert (again["png"], again["gif"]) == (first["png"], first["gif"])


def test_a_shortened_entry_says_so_in_its_example():
    shortened = [e for e in gallery.ENTRIES if e.duration is not None]
    assert shortened
    for e in shortened:
        text = gallery.example_script(e)
        assert f"duration={e.duration!r}" in text and e.why_short in text
    full = dataclasses.replace(shortened[0], duration=None, why_short="")
    assert "duration=" not in gallery.example_script(full)
