"""The documentation site: Sphinx builds it with warnings as errors, and its gallery shows every scene.

Slow (about 3 min: sphinx-gallery runs every example) and needs the ``docs`` extra; the build runs on a copy
of docs/ (beside links to the rest of the repository) so that nothing it generates (auto_examples/, api/) lands
in the working tree, and so that it starts as on a fresh clone, with no example run before.
"""

import html
import pathlib
import re
import shutil
import subprocess
import sys

import pytest
from PIL import Image

from validation import gallery

DOCS = pathlib.Path(__file__).resolve().parent.parent / "docs"
GENERATED = ("_build", "auto_examples", "api", "sg_execution_times.rst")

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1800)]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    for module in ("sphinx", "sphinx_gallery", "numpydoc", "myst_parser", "pydata_sphinx_theme"):
        pytest.importorskip(module, reason='the site needs the docs extra: python -m pip install -e ".[docs]"')
    root = tmp_path_factory.mktemp("site")
    source = root / "docs"
    shutil.copytree(DOCS, source, ignore=shutil.ignore_patterns(*GENERATED))
    for item in DOCS.parent.iterdir():  # the pages link to ../reference/*.py and the like: the rest as it is
        if item.name not in ("docs", ".git"):
            (root / item.name).symlink_to(item)
    out = root / "html"
    done = subprocess.run([sys.executable, "-m", "sphinx", "-W", "-q", str(source), str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, f"sphinx -W failed:\n{done.stderr[-4000:]}"
    assert done.stderr.strip() == ""  # -q: any line left is a warning that -W let through
    return out


def _png_ok(path):
    with Image.open(path) as image:
        image.verify()
        return image.format == "PNG"


@pytest.mark.parametrize("entry", gallery.ENTRIES, ids=lambda e: e.scene)
def test_each_example_is_a_page_with_its_figure_and_poses(site, entry):
    stem = gallery.example_name(entry)[: -len(".py")]
    page = (site / "auto_examples" / f"{stem}.html").read_text(encoding="utf-8")
    for k in (1, 2):  # the plot, then the poses: sphinx-gallery's names for the figures the script leaves
        image = f"sphx_glr_{stem}_{k:03d}.png"
        assert image in page and _png_ok(site / "_images" / image)
    gif = f"gallery-{entry.scene}.gif"
    assert gif in page and Image.open(site / "_images" / gif).n_frames > 1


def test_the_gallery_index_shows_every_scene(site):
    index = html.unescape((site / "auto_examples" / "index.html").read_text(encoding="utf-8"))
    for entry in gallery.ENTRIES:
        assert f"{gallery.example_name(entry)[:-3]}.html" in index
        thumb = re.search(rf'src="[^"]*sphx_glr_{gallery.example_name(entry)[:-3]}_thumb\.png"', index)
        assert thumb, entry.scene


def test_the_markdown_gallery_page_and_the_reading_guide_are_in_the_site(site):
    page = (site / "gallery.html").read_text(encoding="utf-8")
    for entry in gallery.ENTRIES:
        for name in gallery.asset_names(entry):
            assert name in page and (site / "_images" / name).is_file()
    assert (site / "index.html").is_file() and (site / "report" / "index.html").is_file()


def _text(path):
    page = re.sub(r"<script.*?</script>|<style.*?</style>", "", path.read_text(encoding="utf-8"), flags=re.S)
    return html.unescape(re.sub(r"<[^>]+>", " ", page))


def _squeezed(text):
    """Text without white space and the marks RST escapes or renders away (`` \\ * |), to compare."""
    return re.sub(r"\s+", "", re.sub(r"[`\\*|]", "", text))


def _modules():
    import importlib
    import pkgutil

    names = []
    for package in ("reference", "validation"):
        root = importlib.import_module(package)
        names += [package] + [m.name for m in pkgutil.walk_packages(root.__path__, package + ".")
                              if not m.name.endswith("__main__")]
    return names


@pytest.mark.parametrize("module", _modules())
def test_every_module_has_a_page_with_its_docstring(site, module):
    import importlib
    import inspect

    doc = inspect.getdoc(importlib.import_module(module)) or ""
    page = site / "api" / f"{module}.html"
    assert page.is_file()
    assert _squeezed(doc.splitlines()[0] if doc else "") in _squeezed(_text(page))


def test_plain_docstrings_render_as_written(site):
    """What the reader of the code sees, on the site: the formula block, the rows a line each, the heading."""
    algebra = (site / "api" / "reference.algebra.html").read_text(encoding="utf-8")
    blocks = [html.unescape(re.sub(r"<[^>]+>", "", b)) for b in re.findall(r"<pre.*?</pre>", algebra, flags=re.S)]
    assert any("exp([θ]×) = I + (sin|θ| / |θ|) [θ]×" in b for b in blocks)  # a literal block, not run into prose
    bodies = (site / "api" / "reference.bodies.html").read_text(encoding="utf-8")
    assert '<div class="line">names   : N body names</div>' in bodies
    narrow = _text(site / "api" / "reference.collision.narrow_phase.html")
    assert "Polyhedra: the separating-axis test" in narrow and "----" not in narrow
    simulate = _text(site / "api" / "reference.simulate.html")  # the module, not only the function of its name
    assert "build_pipeline" in simulate and "SimulationError" in simulate
    assert "--scheduler" in _text(site / "api" / "validation.cli.common.html")  # no smart dashes
