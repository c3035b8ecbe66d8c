"""What every section of the report shares: the Section and Figure it returns, and a few plotting helpers.

Imported by the section modules and by the report's ``__init__`` (which runs and writes them); it imports
neither, so there is no import circle.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import matplotlib

matplotlib.use("Agg")  # files only, no display; set before any section imports pyplot

from reference.integrators import INTEGRATORS  # noqa: E402

__all__ = ["Figure", "Section", "Runner", "PLOT_FLOOR", "COLORS", "FIXED_STEP", "remake", "timed", "heading_anchor",
           "join", "docs_link", "commit", "machine"]

# Energy and momentum errors below this are round-off; the log plots clip there so a zero stays visible.
from ..plots import METHOD_COLORS, PLOT_FLOOR  # noqa: E402  (one floor and one colour table for every figure)

# One colour per integrator, the same in every figure of the report.
COLORS = {name: color for name, color in METHOD_COLORS.items() if name in INTEGRATORS}  # the integrators' colours

FIXED_STEP = [name for name, it in INTEGRATORS.items() if it.fixed_step]


@dataclass
class Figure:
    name: str  # file name without extension
    fig: object  # a matplotlib Figure
    caption: str


@dataclass
class Section:
    """What a section returns, and what each of its subsections returns to be joined into it (``join``)."""

    key: str
    title: str
    markdown: str  # may contain "{figure:NAME}" where a figure goes; the rest are appended
    figures: list = field(default_factory=list)
    data: dict = field(default_factory=dict)  # numbers for results.json
    files: dict = field(default_factory=dict)  # extra pages written beside index.md: name -> text
    assets: dict = field(default_factory=dict)  # files made already (animations): figures/NAME -> bytes
    page: str = ""  # a page of its own (the gallery): made only with --only, as OUT/PAGE with its own title
    checks: list = field(default_factory=list)  # verdict rows (dicts) the section is held to, in order


def join(key, title, intro, parts):
    """One section from its subsections, in order: the intro, then each part under ``### part.title``.

    intro: Markdown lines before the first subsection. Each part is a ``Section`` whose markdown is its body
    (without the heading); figures and checks are concatenated, data merged key by key — where two parts give
    a dict under the same key (the friction section's residuals per run), the dicts are merged.
    """
    lines = list(intro)
    figures, checks, data = [], [], {}
    for part in parts:
        lines += [f"### {part.title}", "", part.markdown]
        figures += part.figures
        checks += part.checks
        for k, value in part.data.items():
            both = isinstance(value, dict) and isinstance(data.get(k), dict)
            data[k] = {**data[k], **value} if both else value
    return Section(key, title, "\n".join(lines), figures, data, checks=checks)


def docs_link(page, heading=None):
    """A link from the report (docs/report/) to a hand-written page of docs/, at one of its headings."""
    return f"[{page}](../{page}" + ("" if heading is None else f"#{heading_anchor(heading)}") + ")"


@dataclass
class Runner:
    """Where a section's independent runs go: ``map(fn, items)`` is ``parallel.run_tasks`` with these settings."""

    jobs: int | None = None
    scheduler: str | None = None

    def map(self, fn, items, progress=None):
        from ..parallel import run_tasks

        return run_tasks(fn, items, jobs=self.jobs, scheduler=self.scheduler, progress=progress)

    @property
    def parallel(self):
        from ..parallel import default_jobs

        return self.scheduler is not None or (self.jobs or default_jobs()) > 1


def remake(key):
    """The command that remakes section ``key``, for captions."""
    return f"`rigid report --only {key} --out DIR`"


def timed(fn, *args, **kwargs):
    """(fn(*args, **kwargs), wall time in s)."""
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


# --- formatting shared by the sections ------------------------------------------------------------


def sci(value, digits=1):
    """value in scientific notation, or "—" when missing or not finite."""
    import numpy as np

    return "—" if value is None or not np.isfinite(value) else f"{value:.{digits}e}"


def verdict(ok):
    """A table's verdict cell: yes, **no**, or — (no tolerance)."""
    return "—" if ok is None else ("yes" if ok else "**no**")


def heading_anchor(title):
    """The anchor GitHub and myst-parser give a Markdown heading: lower case, punctuation dropped, spaces as -."""
    import re

    return re.sub(r"[^\w\- ]", "", title.strip().lower()).replace(" ", "-")


def md_table(headers, rows):
    """Markdown table lines."""
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


# --- where a report was made: the commit and the machine, for its header and results.json ------------------
# (``validation.provenance``, which the engine baselines record too)

from ..provenance import REPOSITORY, commit, machine, machine_line  # noqa: E402,F401
