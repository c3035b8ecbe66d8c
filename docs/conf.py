"""Sphinx configuration: the documentation site.

    python -m pip install -e ".[docs]" && python -m sphinx -W docs docs/_build/html

The Markdown pages (reading guide, report, scenes, derivations, …) are read as they are by myst-parser; the
gallery runs docs/examples/plot_*.py with sphinx-gallery (one per built-in scene, written from
validation/gallery.py); the API reference of reference/ and validation/ is autosummary with numpydoc.
Warnings are errors (-W): a broken link or reference fails the build.
"""

import importlib.metadata
import os
import sys

sys.path.insert(0, os.path.abspath(".."))  # the package, also when it is not installed
sys.path.insert(0, os.path.abspath("_ext"))  # plain_docstrings: the project's plain-text docstrings as RST

project = "rigid-body reference"
author = "the rigid-body reference team"
copyright = "2026, " + author
try:
    release = importlib.metadata.version("rigid-reference")
except importlib.metadata.PackageNotFoundError:
    release = "unknown"

root_doc = "contents"
extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "plain_docstrings",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = [
    "_build",
    "_ext",
    "examples",  # the gallery's sources: sphinx-gallery turns them into auto_examples/
    "report/section-*.md",  # one section made alone (rigid report --only): not part of the site
    "**.ipynb_checkpoints",
]

# Markdown: the pages stay as they are on GitHub; $…$ maths and heading anchors for the links between them.
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

# The API reference: one page per module, the docstrings as numpydoc reads them.
autosummary_generate = True
# members defined in each module only (not what a package re-exports in __all__: reference.simulate the function
# and reference.simulate the module would be one name twice)
autodoc_default_options = {"members": True, "ignore-module-all": True}
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False

sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,  # an example that fails is a failed build, not a page with a traceback
    "download_all_examples": False,
    "remove_config_comments": True,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
}

# The text as written: "--scheduler" stays two hyphens, "(..., 3)" three dots, quotes straight.
smartquotes = False
# `x` in a docstring is code, as in Markdown (not a title in italics)
default_role = "literal"

html_theme = "pydata_sphinx_theme"
html_title = "rigid-body reference"
html_theme_options = {"navigation_depth": 2, "show_toc_level": 2}
html_static_path = []


# reference.simulate is a module and the function the package re-exports under the same name; autosummary
# takes the name for the function and writes its page with autofunction only. The module's page is written
# again here, after autosummary's (priority 500), with the module, the loop's docstring and every member.
SHADOWED_MODULES = ("reference.simulate",)


def _module_pages(app):
    for name in SHADOWED_MODULES:
        path = os.path.join(app.srcdir, "api", f"{name}.rst")
        text = f"{name}\n{'=' * len(name)}\n\n.. automodule:: {name}\n   :members:\n"
        old = open(path, encoding="utf-8").read() if os.path.exists(path) else None
        if old != text:  # unchanged: leave the file (and Sphinx's cache of it) alone
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(text)


def setup(app):
    app.connect("builder-inited", _module_pages, priority=900)
