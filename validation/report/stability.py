"""Report section ``stability``: the hard cases of ``validation.stability`` — each criterion, our figure, the
engines' figures beside it (and where they fail, why), and the contrast runs of methods known to fail.

One panel per case (``panel_data`` computes what it shows, ``_panel`` draws it): the case's metric with its
unit on a log axis, its bound as a line with the passing side shaded green, and one marker per run — ours,
each engine, each method known to fail — a green dot where it passes, a red cross where it fails, each with
its value written beside it. A value at or below zero (a bullet that stays in front of the wall) sits at the
left edge in the green; a run that blew up or failed sits at the right edge, marked and with its value.
"""

from __future__ import annotations

import math
import textwrap

from .. import stability
from .common import Figure, Runner, Section, md_table, remake

KEY = "stability"
TITLE = "Hard cases: what stays stable"

# What each case's figure measures, by the metric (or probe) function of validation.stability that computes
# it: the panel's axis label. tests/test_report_stability.py checks that every case has one.
METRICS = {
    "energy_drift_ratio": "energy-error growth: max |E − E0| over the run / over its first tenth",
    "orthonormality": "max ‖RᵀR − I‖ over the run",
    "tumble_fraction": "drift toward tumbling: max |T − T0| / (L²/(2 J2) − T0)",
    "referee_error": "max orientation error against an independent DOP853 solve",
    "impact_law_error": "relative error of v_rel⁺ = −ε v_rel⁻ and of total momentum",
    "grazing_error": "relative error of the rebound speed (1: ended below the plane)",
    "spin_after_landing": "max |ω| of the box over the run",
    "energy_gain": "largest energy rise (E − E0)/E0",
    "corner_tilt": "tilt of the cube's diagonal at the end",
    "apex_error": "max |apex − drop height| over the bounces",
    "tunnelled": "bullet's furthest surface x − wall's near face (< 0: stays in front)",
    "stack_drift": "top box's largest displacement (∞ if the energy rose)",
    "scale_spread": "largest relative deviation of t_k √(g/h0) from the closed form",
    "overflow_message": "0 if one clear error names body and time, else 1",
    "loader_failures": "tracebacks + rejections naming no field",
}
UNIT_WORDS = {"": "dimensionless", "×": "ratio"}
# Figures without a unit that are not ratios: what the number counts.
COUNTS = {"overflow_message": "0 or 1", "loader_failures": "count"}
# A finite figure this far above the bound (or above 1, for bounds below 1) is a run that blew up, not a
# measurement: drawn clipped at the panel's right edge with its value written beside it, never as a bar.
BLOW_UP_FACTOR = 1e6
DECADES_AROUND = 1.0  # each panel spans its values and its bound with this many decades to spare on each side
PASS, FAIL, BLEW_UP, FAILED = "pass", "fail", "blew up", "failed"


def _cell(value, unit=""):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "failed"
    return f"{value:.3g}" + (f" {unit}" if unit else "")


def _measure(name):
    case = stability.get_case(name)
    return (case.metric if case.metric is not None else case.probe).__name__


def metric_of(name):
    """The axis label of case ``name``: what its figure measures (``METRICS``, by its metric or probe; a new
    metric not yet listed there is labelled by the first line of its docstring, or its name)."""
    case = stability.get_case(name)
    fn = case.metric if case.metric is not None else case.probe
    return METRICS.get(fn.__name__) or ((fn.__doc__ or "").strip().splitlines() or [fn.__name__])[0]


def _short(note):
    """A failed run's note in a few words: when it blew up, or the error's first clause."""
    import re

    found = re.search(r"(blew up by t = \S+ s|no longer finite at t = \S+ s)", note or "")
    if found:
        return found.group(1)
    return (note or "no finite figure").split(" (")[0][:40]


def _verdict(value, bound):
    if value is None or not math.isfinite(value):
        return FAILED
    if value > BLOW_UP_FACTOR * max(bound, 1.0):
        return BLEW_UP
    return PASS if value <= bound else FAIL


def panel_data(r):
    """What one case's panel shows, from its ``run_case`` result ``r``: every field the drawing reads.

    {"name", "title", "metric", "unit", "bound", "bound_text", "passed", "xlim": (lo, hi), "rows": [{"label",
    "kind" (ours | engine | known to fail), "value", "verdict" (pass | fail | blew up | failed), "x" (where the
    marker is drawn), "text" (written beside it)}]}. A value ≤ 0 is drawn at lo, a blow-up or failure at hi.
    """
    unit = r["unit"]
    runs = [("ours", "ours", r["figure"], "")]
    runs += [(k, "engine", v, r.get("engine_notes", {}).get(k, "")) for k, v in r["engines"].items()]
    runs += [(k, "known to fail", v, r.get("contrast_notes", {}).get(k, "")) for k, v in r["contrast"].items()]
    bound = float(r["bound"])
    verdicts = [_verdict(v, bound) for _, _, v, _ in runs]
    shown = [v for (_, _, v, _), vd in zip(runs, verdicts) if vd in (PASS, FAIL) and v > 0.0]
    if bound > 0.0:
        shown.append(bound)
    if shown:
        lo = 10.0 ** (math.floor(math.log10(min(shown))) - DECADES_AROUND)
        hi = 10.0 ** (math.ceil(math.log10(max(shown))) + DECADES_AROUND)
    else:  # every figure is 0 against a bound of 0 (a count): a decade either side of 1
        lo, hi = 0.1, 10.0
    suffix = f" {unit}" if unit not in ("", "×") else ("×" if unit == "×" else "")
    rows = []
    for (label, kind, value, note), vd in zip(runs, verdicts):
        if vd == FAILED:
            x, text = hi, "failed: " + _short(note)
        elif vd == BLEW_UP:
            x, text = hi, f"blew up: {value:.3g}{suffix} (clipped)"
        else:
            x = value if value > 0.0 else lo
            text = (f"{value:.3g}{suffix}" if value != 0.0 else "0").replace("-", "−") + " — " + vd
        rows.append({"label": label, "kind": kind, "value": value, "verdict": vd, "x": x, "text": text})
    bound_text = (f"passes at ≤ {bound:g}{suffix}" if bound > 0.0 else "passes only at 0")
    return {"name": r["name"], "title": f"{r['name']}: ours {'passes' if r['passed'] else 'FAILS'}",
            "metric": metric_of(r["name"]),
            "unit": COUNTS.get(_measure(r["name"]), "dimensionless") if unit == "" else UNIT_WORDS.get(unit, unit),
            "bound": bound,
            "bound_text": bound_text, "passed": bool(r["passed"]), "xlim": (lo, hi), "rows": rows}


def _panel(ax, d):
    """Draw one case from ``panel_data``: pass zone green, markers by verdict, each value written beside."""
    import numpy as np

    lo, hi = d["xlim"]
    ax.set_xscale("log")
    ax.set_xlim(lo, hi)
    if d["bound"] > 0.0:
        ax.axvspan(lo, d["bound"], color="tab:green", alpha=0.10, lw=0)
        ax.axvspan(d["bound"], hi, color="tab:red", alpha=0.05, lw=0)
        ax.axvline(d["bound"], color="tab:green", ls="--", lw=1.2)
    else:
        ax.axvspan(lo, lo * 10 ** 0.15, color="tab:green", alpha=0.25, lw=0)  # only 0, drawn at the left edge
    y = np.arange(len(d["rows"]))
    styles = {PASS: dict(marker="o", color="tab:green"), FAIL: dict(marker="X", color="tab:red"),
              BLEW_UP: dict(marker=">", color="tab:red"), FAILED: dict(marker=">", color="tab:red")}
    for k, row in enumerate(d["rows"]):
        style = styles[row["verdict"]]
        marker = "<" if row["verdict"] == PASS and row["value"] <= 0.0 else style["marker"]
        ax.plot([row["x"]], [k], ls="none", marker=marker, ms=8, color=style["color"], clip_on=False, zorder=3)
        frac = (math.log10(row["x"]) - math.log10(lo)) / (math.log10(hi) - math.log10(lo))
        right = frac > 0.55
        note = ax.annotate(row["text"], (row["x"], k), xytext=(-9 if right else 9, 0), textcoords="offset points",
                           ha="right" if right else "left", va="center", fontsize=6.5, color=style["color"])
        note.set_in_layout(False)
    ax.set_yticks(y, [textwrap.fill(row["label"], 22) for row in d["rows"]], fontsize=7)
    colors = {"ours": "black", "engine": "tab:blue", "known to fail": "dimgrey"}
    for tick, row in zip(ax.get_yticklabels(), d["rows"]):
        tick.set_color(colors[row["kind"]])
        tick.set_fontweight("bold" if row["kind"] == "ours" else "normal")
        tick.set_fontstyle("italic" if row["kind"] == "known to fail" else "normal")
    ax.set_ylim(len(d["rows"]) - 0.5, -0.5)
    ax.set_title(d["title"], fontsize=8.5, color="tab:green" if d["passed"] else "tab:red", loc="left")
    ax.set_xlabel(textwrap.fill(f"{d['metric']} [{d['unit']}]; {d['bound_text']}", 75), fontsize=6.5)
    ax.tick_params(axis="x", labelsize=6.5)


def _figure(results):
    import matplotlib.pyplot as plt

    data = [panel_data(r) for r in results]
    cols = 3
    rows = (len(data) + cols - 1) // cols
    heights = [max(len(d["rows"]) for d in data[i:i + cols]) + 1.6 for i in range(0, len(data), cols)]
    fig, axes = plt.subplots(rows, cols, figsize=(16, 0.42 * sum(heights) + 0.8), constrained_layout=True,
                             gridspec_kw={"height_ratios": heights}, squeeze=False)
    for ax, d in zip(axes.ravel(), data):
        _panel(ax, d)
    for ax in axes.ravel()[len(data):]:
        fig.delaxes(ax)
    fig.suptitle("Each hard case against its bound: green dot = passes, red cross = fails, red ▶ at the right edge "
                 "= blew up or failed (value written);\ngreen shading = the passing side of the bound (dashed). "
                 "Rows: ours (bold), engines (blue), methods known to fail (grey, italic).", fontsize=9)
    return fig, data


def step_cell(r):
    """A case's "dt, duration" cell: "dt = 1e-3 s, 10 s" from its run, or a probe's own words."""
    if r.get("dt") is None:
        return r.get("step") or "—"
    return f"dt = {r['dt']:.4g} s, {r['duration']:.4g} s"


def settings_rows(results):
    """[configuration, settings common to every case it ran in, the differing ones per case] from the engine
    runs' settings (``run_case``'s "engine_settings"; a run that raised has none and is left out)."""
    from .. import compare

    per_label = {}  # each engine's runs with and without contact apart: a free flight has no contact settings
    for r in results:
        for label, st in r.get("engine_settings", {}).items():
            if st:
                free = st.get("contact") == "disabled" or "filtered" in str(st.get("collisions", ""))
                where = " (free-flight cases)" if free else " (contact cases)"
                per_label.setdefault(label + where, []).append((r["name"], st))
    rows = []
    for label, runs in per_label.items():
        names = list(dict.fromkeys(k for _, st in runs for k in st))
        same = [k for k in names if all(k in st and compare.same_setting(st[k], runs[0][1].get(k)) for _, st in runs)]
        common = {k: runs[0][1][k] for k in same}
        varying = "; ".join(f"`{case}`: " + compare.format_settings(st, [k for k in st if k not in same])
                            for case, st in runs if any(k not in same for k in st)) or "—"
        rows.append([label, compare.format_settings(common), varying])
    return rows


def section(progress, runner=None):
    runner = runner or Runner(jobs=1)
    results = stability.run_cases(jobs=runner.jobs, scheduler=runner.scheduler, progress=progress, short=True)
    passed = sum(r["passed"] for r in results)
    md = [
        "The cases that break simulators, each with its pass criterion, our figure and the engines' on the same "
        "scene at the same step (`validation.stability`: a case is a record of scene, method, metric and bound). "
        "Engines that fail a case are the point: their figure stands beside ours, and where their run failed "
        "(it blew up, or MuJoCo reset a state that blew up) the table says so instead of a number. The grey rows "
        "of the figure are methods known to fail the case, run on the same scene for contrast.", "",
        f"**{passed} of {len(results)} cases pass.** The longest cases run shortened here, to keep the report "
        "within its time (each says how in its criterion); `rigid stability` runs them in full.", "",
        "How to read the figure: each panel is one case, its axis the case's own metric and unit, its bound the "
        "dashed line with the passing side shaded green. A green dot passes, a red cross fails, whatever the "
        "size of the number: in `bullet-thin-wall` ours is −0.25 m (the sphere's surface never gets closer "
        "than 0.25 m to the wall's face at a sample: it bounced back in the step it hit), which passes and sits at "
        "the left edge. A figure more than "
        f"{BLOW_UP_FACTOR:g} times the bound (or 1) is a run that blew up: drawn at the right edge with its value "
        "written, not as a measurement.", "",
    ]
    rows = []
    for r in results:
        engines = "; ".join(f"{k}: {_cell(v, r['unit'])}" + (f" ({r['engine_notes'][k]})" if k in r["engine_notes"] else "")
                            for k, v in r["engines"].items()) or "—"
        contrast = "; ".join(f"{k}: {_cell(v, r['unit'])}" for k, v in r["contrast"].items()) or "—"
        rows.append([f"`{r['name']}`", r["criterion"], step_cell(r), _cell(r["figure"], r["unit"]),
                     f"{r['bound']:g}", "yes" if r["passed"] else "**no**", engines, contrast,
                     f"{r['seconds']:.1f}"])
    md += ["**Every case's step**: the dt and duration that ours and every engine ran at (the column *dt, "
           "duration*, as run here, shortened cases included); a probe that is not one simulation says how it "
           "steps. *wall [s]* is one run of the case with its engine and contrast runs, not a minimum of repeats: "
           "an order of magnitude" + ("; the cases ran side by side on several processes, sharing the machine"
                                      if runner.parallel else "") + ".", ""]
    md += md_table(["case", "criterion", "dt, duration", "ours", "bound", "passes", "engines", "known to fail",
                    "wall [s]"], rows)
    md += ["", "**The engines' settings in these cases** (what the adapters used, from each run's meta: "
           "`compare.run_settings`), in the names of `rigid compare`'s tuned configurations, whose settings the contact "
           "section explains; MuJoCo's contact time is 10 dt, so it follows each case's dt. A setting that differs "
           "between cases is listed per case.", ""]
    md += md_table(["engine configuration", "settings in every case it ran", "per case"], settings_rows(results))
    md += ["", "{figure:stability-cases}", "",
           f"Remake: `rigid stability --out DIR` (JSON; `--only NAME` for one case, `--fast` for those the default "
           f"tests run), or {remake(KEY)}.", ""]
    fig, panels = _figure(results)
    figure = Figure("stability-cases", fig, "Every hard case against its bound, one panel each with its metric, "
                    "unit and bound: look for red — a green dot is a pass, however large or negative its number; a "
                    "red ▶ at the right edge is a run that blew up, its value written beside it.")
    return Section(KEY, TITLE, "\n".join(md), [figure], {"cases": results, "panels": panels})
