"""Report section ``stability``: the hard cases of ``validation.stability`` — each criterion, our figure, the
engines' figures beside it (and where they fail, why), and the contrast runs of methods known to fail.

One figure per case: our figure, each engine's and each contrast run's, against the case's bound, on a log
scale (a figure of 0 is drawn at the plot floor; a failed run is marked and named).
"""

from __future__ import annotations

import math

import numpy as np

from .. import stability
from .common import PLOT_FLOOR, Figure, Runner, Section, md_table, remake

KEY = "stability"
TITLE = "Hard cases: what stays stable"


def _cell(value, unit=""):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "failed"
    return f"{value:.3g}" + (f" {unit}" if unit else "")


def _panel(ax, r):
    """One case: ours, the engines and the contrast runs as bars against the bound (log scale)."""
    labels = ["ours"] + list(r["engines"]) + list(r["contrast"])
    values = [r["figure"]] + list(r["engines"].values()) + list(r["contrast"].values())
    kinds = ["ours"] + ["engine"] * len(r["engines"]) + ["contrast"] * len(r["contrast"])
    colors = {"ours": "black", "engine": "tab:blue", "contrast": "tab:red"}
    heights = [max(abs(v), PLOT_FLOOR) if v is not None and math.isfinite(v) else np.nan for v in values]
    y = np.arange(len(labels))
    finite = [h if np.isfinite(h) else PLOT_FLOOR for h in heights]
    ax.barh(y, finite, color=[colors[k] for k in kinds], alpha=0.8)
    for k, h in enumerate(heights):
        if not np.isfinite(h):
            ax.text(PLOT_FLOOR * 3, y[k], "failed (blew up or refused)", va="center", fontsize=7, color="tab:red")
    if r["bound"] > 0:
        ax.axvline(r["bound"], color="tab:green", linestyle="--", linewidth=1.2)
    ax.set_xscale("log")
    ax.set_yticks(y, labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_title(f"{r['name']} ({'pass' if r['passed'] else 'FAIL'})", fontsize=9)
    ax.tick_params(axis="x", labelsize=7)


def _figure(results):
    import matplotlib.pyplot as plt

    n = len(results)
    cols = 3
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(13, 2.1 * rows), constrained_layout=True)
    for ax, r in zip(axes.ravel(), results):
        _panel(ax, r)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.suptitle("Each case's figure (ours black, engines blue, methods known to fail red) against its bound "
                 "(dashed green; ≤ passes); log scale, 0 drawn at the floor", fontsize=10)
    return fig


def section(progress, runner=None):
    runner = runner or Runner(jobs=1)
    results = stability.run_cases(jobs=runner.jobs, scheduler=runner.scheduler, progress=progress, short=True)
    passed = sum(r["passed"] for r in results)
    md = [
        "The cases that break simulators, each with its pass criterion, our figure and the engines' on the same "
        "scene at the same step (`validation.stability`: a case is a record of scene, method, metric and bound). "
        "Engines that fail a case are the point: their figure stands beside ours, and where their run failed "
        "(it blew up, or MuJoCo reset a state that blew up) the table says so instead of a number. The red rows "
        "of the figure are methods known to fail the case, run on the same scene for contrast.", "",
        f"**{passed} of {len(results)} cases pass.** The longest cases run shortened here, to keep the report "
        "within its time (each says how in its criterion); `rigid stability` runs them in full.", "",
    ]
    rows = []
    for r in results:
        engines = "; ".join(f"{k}: {_cell(v, r['unit'])}" + (f" ({r['engine_notes'][k]})" if k in r["engine_notes"] else "")
                            for k, v in r["engines"].items()) or "—"
        contrast = "; ".join(f"{k}: {_cell(v, r['unit'])}" for k, v in r["contrast"].items()) or "—"
        rows.append([f"`{r['name']}`", r["criterion"], _cell(r["figure"], r["unit"]), f"{r['bound']:g}",
                     "yes" if r["passed"] else "**no**", engines, contrast, f"{r['seconds']:.1f}"])
    md += md_table(["case", "criterion", "ours", "bound", "passes", "engines", "known to fail", "wall [s]"], rows)
    md += ["", "{figure:stability-cases}", "",
           f"Remake: `rigid stability --out DIR` (JSON; `--only NAME` for one case, `--fast` for those the default "
           f"tests run), or {remake(KEY)}.", ""]
    fig = Figure("stability-cases", _figure(results), "Every hard case against its bound: ours, the engines, and "
                 "methods known to fail it.")
    return Section(KEY, TITLE, "\n".join(md), [fig], {"cases": results})
