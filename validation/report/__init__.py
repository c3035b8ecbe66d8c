"""The report: the main job. Every number and figure in it is computed here, by code anyone can rerun.

A section is one module with ``section(progress) -> Section``: Markdown text plus figures (``common.Section``).
``write_report`` runs the sections, renders the figures to PNG and writes ``index.md`` (its header: the date, the
commit, the machine and the versions, ``provenance()``) and ``results.json`` (the same provenance without the
date, then each section's numbers — what docs pages quote, held to them by tests/test_docs_figures.py) into the
output folder — all into a fresh folder first, whose files then replace the old ones whole, so a
report is never half written.

    rigid report --out docs/report            # everything: index.md, results.json, figures/
    rigid report --only collisions            # one section: section-collisions.md, its figures
    rigid report --only gallery --out docs    # a page of its own: docs/gallery.md, gallery.json, its figures

    free_flight.py    integrators against the exact free motion
    engines.py        the same scenes in MuJoCo and pybullet
    derivations.py    the sympy checks and the slides' errata
    collisions.py     bounces, resting, impacts and the conserved quantities against closed forms
    friction.py       Coulomb friction: inclines, isotropy, rolling, stopping, backspin, stacking, tipping
    persistent.py     persistent contact at the velocity and the acceleration level beside the engines: pivot, ball
    engine_contact.py the contact scenes in MuJoCo and pybullet against closed forms, what each gets wrong
    work_precision.py what accuracy costs in time: sweeps, the accuracy race, cost beside mj_step, each effect
    stability.py      the hard cases: criterion, our figure, the engines' beside, methods known to fail
    gallery.py        (a page of its own, made only with --only) every built-in scene: a picture, an animation
"""

from __future__ import annotations

import inspect
import json
import os
import shutil
import sys
import tempfile
import time

# common first: it selects the Agg backend
from .common import PLOT_FLOOR, Figure, Runner, Section, commit, heading_anchor, machine, machine_line  # noqa: F401

import matplotlib.pyplot as plt  # noqa: E402

from reference.trajectory import jsonable  # noqa: E402

from ..errors import UserError  # noqa: E402
from . import (collisions, derivations, engine_contact, engines, free_flight, friction, gallery,  # noqa: E402
               persistent, stability, work_precision)

__all__ = ["Figure", "Section", "SECTIONS", "PAGES", "write_report", "versions", "provenance", "default_folder"]

# key -> section(progress) -> Section, in the order of the report
SECTIONS = {
    free_flight.KEY: free_flight.section,
    engines.KEY: engines.section,
    derivations.KEY: derivations.section,
    collisions.KEY: collisions.section,
    friction.KEY: friction.section,
    persistent.KEY: persistent.section,
    engine_contact.KEY: engine_contact.section,
    work_precision.KEY: work_precision.section,
    stability.KEY: stability.section,
}

# The sections whose wall times are context beside their checks (what a run cost), not the figures themselves:
# with more than one worker they run at the same time, one per core, before the others (``write_report``).
# The rest run alone, one after another: work-precision and engines, whose figures are timings, and
# engine-contact and stability, which share out their own runs on every core. On this 2-core machine two runs at
# once each take ~1.3× as long as alone (measured: the racket's rk4 at 2 ms over 10 s, 1.82 s alone, 2.34 s
# each with two at once), so these sections' wall times read up to that much slower than alone; their ratios
# within a table hold. The report's header says which sections ran so.
CONCURRENT = (collisions.KEY, free_flight.KEY, persistent.KEY, friction.KEY, derivations.KEY)

# key -> section(progress) -> Section with a page of its own: made only when asked for (--only), never as part
# of the whole report (the gallery's 26 animations would take the main job past its time budget).
PAGES = {
    gallery.KEY: gallery.section,
}


def default_folder(only=None):
    """Where a report goes by default: docs/report, or docs for a page of its own (docs/gallery.md)."""
    return "docs" if only in PAGES else "docs/report"


def versions():
    """Versions of everything that made the report: the simulator's, plus what the report and engines use."""
    import importlib.metadata as md

    from reference.simulate import package_versions

    out = package_versions()
    for pkg in ("clarabel", "sympy", "matplotlib", "mujoco", "pybullet"):  # clarabel: the contact step's cone programs
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def provenance():
    """What a report pairs with a baseline by: the commit it was made from, the machine, and ``versions()``.

    Written into results.json (and the header of index.md, which adds the date): no clock time here, so two
    renders of the same commit on the same machine give the same provenance.
    """
    return {"commit": commit(), "machine": machine(), "versions": versions()}


def made_date():
    """The day a report is made, UTC (``SOURCE_DATE_EPOCH`` when set, for reproducible builds)."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    return time.strftime("%Y-%m-%d", time.gmtime(int(epoch) if epoch and epoch.isdigit() else None))


def write_report(out=None, only=None, progress=None, jobs=None, scheduler=None):
    """Run the sections and write ``out/index.md``, ``out/results.json`` and ``out/figures/*.png``
    (with ``only``: ``out/section-SECTION.md`` and ``out/results-SECTION.json`` instead of the first two; for a
    page of its own, ``out/PAGE`` and its JSON, e.g. gallery.md and gallery.json). ``out`` defaults to
    ``default_folder(only)``: docs/report, or docs for the gallery.

    Everything is made in a temporary folder first and moved into ``out`` only when complete; other files
    in ``out`` are never touched. ``jobs`` / ``scheduler``: where a section's independent runs go
    (``parallel.run_tasks``; default all cores); sections that time things run their timings alone.
    """
    makers = {**SECTIONS, **PAGES}
    keys = list(SECTIONS) if only is None else [only]
    unknown = [k for k in keys if k not in makers]
    if unknown:
        raise UserError(f"unknown section {unknown[0]!r}; sections: {', '.join(makers)}")
    if progress is None:
        progress = _stderr_progress()
    out = os.path.abspath(default_folder(only) if out is None else out)
    os.makedirs(out, exist_ok=True)
    work = tempfile.mkdtemp(prefix=".report-partial-", dir=out)  # same file system: renames are atomic
    try:
        os.makedirs(os.path.join(work, "figures"))
        made_together = _concurrent_sections([k for k in keys if k in CONCURRENT], jobs, progress)
        sections = []
        for k in keys:
            if k in made_together:
                sections.append(made_together[k])
                continue
            t0 = time.perf_counter()
            fn = makers[k]
            if "runner" in inspect.signature(fn).parameters:  # a section with independent runs to share out
                section = fn(progress, runner=Runner(jobs, scheduler))
            else:
                section = fn(progress)
            section.data["seconds"] = time.perf_counter() - t0
            sections.append(section)
        # The whole report is index.md + results.json; one section alone (--only) goes to section-SECTION.md +
        # results-SECTION.json, so that remaking one figure never truncates the full report.
        made = provenance()
        page, data_file = ("index.md", "results.json") if only is None else (f"section-{only}.md", f"results-{only}.json")
        if sections[0].page:  # a page of its own: OUT/PAGE and OUT/PAGE-STEM.json
            page = sections[0].page
            data_file = os.path.splitext(page)[0] + ".json"
            text = _render_page(sections[0], work)
        else:
            text = _render(sections, work, made)
        with open(os.path.join(work, page), "w", encoding="utf-8") as fh:
            fh.write(text)
        extra = []
        for section in sections:
            for name, text_of_page in section.files.items():
                with open(os.path.join(work, name), "w", encoding="utf-8") as fh:
                    fh.write(text_of_page)
                extra.append(name)
        results = {**made, "sections": {s.key: s.data for s in sections}}
        with open(os.path.join(work, data_file), "w", encoding="utf-8") as fh:
            json.dump(results, fh, indent=2, sort_keys=True, default=jsonable)
        _swap_into_place(work, out, (page, data_file) + tuple(extra))
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    progress(None)
    return os.path.join(out, page)


def _concurrent_sections(keys, jobs, progress):
    """{key: Section} of the CONCURRENT sections among ``keys``, made at the same time on ``jobs`` worker
    processes (``parallel.run_tasks``: spawned, one BLAS thread each), each with ``data["seconds"]`` its own wall
    time and ``data["concurrent"]`` the sections it ran beside; {} where there are fewer than two or one worker
    (they are then made one after another with the rest, alone)."""
    from ..parallel import default_jobs, run_tasks

    lanes = min(default_jobs() if jobs is None else jobs, len(keys))
    if lanes < 2:
        return {}
    progress(f"{', '.join(keys)}: {lanes} at a time, one per core")
    made = run_tasks(_section_task, keys, jobs=lanes,
                     progress=lambda done, total, key: progress(f"section {key} done ({done}/{total} at a time)"))
    out = {}
    for key, (section, seconds) in zip(keys, made):
        section.data["seconds"] = seconds
        section.data["concurrent"] = [k for k in keys if k != key]
        out[key] = section
    return out


def _section_task(key):
    """(Section, wall time in s) of one section, made in a worker: its progress goes to stderr, named."""
    t0 = time.perf_counter()

    def progress(what):
        if what is not None:
            print(f"[report {key} {time.perf_counter() - t0:6.1f}s] {what}", file=sys.stderr, flush=True)

    section = SECTIONS[key](progress)
    return section, time.perf_counter() - t0


def _render(sections, folder, made=None):
    lines = [
        "# Rigid-body reference: report",
        "",
        "Generated by `rigid report`; every figure and number below is computed by the code in this repository "
        "(see each caption for the command that remakes it).",
        "",
        *_header_lines(provenance() if made is None else made),
        "",
        "Contents: " + ", ".join(f"[{s.title}](#{heading_anchor(s.title)})" for s in sections),
        "",
    ]
    together = [s.key for s in sections if s.data.get("concurrent")]
    if together:
        lines += [f"Sections {', '.join(together)} were made at the same time, one per core: their wall times "
                  "(context beside their checks, not the section's figures) read up to ~1.3× slower than alone on "
                  "this machine, their ratios within a table hold. The others ran alone, one after another.", ""]
    for s in sections:
        _write_assets(s, folder)
        lines += [f'<a id="{s.key}"></a>', "", f"## {s.title}", ""]
        lines += [_with_figures(s, folder), ""]
    return "\n".join(lines)


def _versions_line(v=None):
    return "Versions: " + ", ".join(f"{k} {val}" for k, val in (versions() if v is None else v).items()) + "."


def _header_lines(made):
    """The report's header: when, from which commit, on which machine and with which versions it was made — what
    pairs it with a baseline (validation/baselines/ stores the versions) and with another report's timings."""
    return [f"Made on {made_date()} (UTC) from commit {made['commit']} on {machine_line(made['machine'])}.", "",
            _versions_line(made["versions"])]


def _with_figures(section, folder):
    """The section's text with its figures rendered to folder/figures/NAME.png, each at its {figure:NAME} token
    (or appended), with its caption."""
    body = section.markdown
    for f in section.figures:
        f.fig.savefig(os.path.join(folder, "figures", f"{f.name}.png"), dpi=110, metadata={"Software": None})
        plt.close(f.fig)
        block = f"![{f.name}](figures/{f.name}.png)\n\n*{f.caption}*"
        token = "{figure:" + f.name + "}"
        body = body.replace(token, block) if token in body else body + "\n\n" + block
    return body


def _write_assets(section, folder):
    """A section's files made already (animations) into the figures folder."""
    for name, data in section.assets.items():
        with open(os.path.join(folder, "figures", name), "wb") as fh:
            fh.write(data)


def _render_page(section, folder):
    """A section that is a page of its own: its title, the versions, its text with figures and assets."""
    _write_assets(section, folder)
    lines = [f"# {section.title}", "", _versions_line(), ""]
    return "\n".join(lines + [_with_figures(section, folder), ""])


def _swap_into_place(work, out, files):
    """Move the finished report from ``work`` into ``out``, touching nothing else there.

    Each file is renamed over its old version, so it appears whole or not at all. Figures of sections not
    remade (``--only``) and other files in ``out`` (hand-written docs, say) are left alone.
    """
    figures = os.path.join(out, "figures")
    os.makedirs(figures, exist_ok=True)
    for name in sorted(os.listdir(os.path.join(work, "figures"))):
        os.replace(os.path.join(work, "figures", name), os.path.join(figures, name))
    for name in files:
        os.replace(os.path.join(work, name), os.path.join(out, name))
    shutil.rmtree(work, ignore_errors=True)


def _stderr_progress():
    start = time.perf_counter()

    def progress(what):
        if what is None:
            print(f"[report {time.perf_counter() - start:6.1f}s] done", file=sys.stderr)
        else:
            print(f"[report {time.perf_counter() - start:6.1f}s] {what}", file=sys.stderr, flush=True)

    return progress
