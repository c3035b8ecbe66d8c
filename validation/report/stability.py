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
from .common import Figure, Runner, Section, heading_anchor, md_table, remake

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
# A run that blew up (``stability.verdict``: a finite figure more than 10⁶ × the bound) is drawn clipped at the
# panel's right edge with its value written beside it, never as a bar.
BLOW_UP_FACTOR = stability.BLOW_UP_FACTOR
DECADES_AROUND = 1.0  # each panel spans its values and its bound with this many decades to spare on each side
PASS, FAIL, BLEW_UP, FAILED = stability.PASS, stability.FAIL, stability.BLEW_UP, stability.FAILED
KINDS = ("ours", "out of the box", "tuned", "known to fail")  # the rows of a panel, in this order


def _measure(name):
    case = stability.get_case(name)
    return (case.metric if case.metric is not None else case.probe).__name__


def metric_of(name):
    """The axis label of case ``name``: what its figure measures (``METRICS``, by its metric or probe; a new
    metric not yet listed there is labelled by the first line of its docstring, or its name)."""
    case = stability.get_case(name)
    fn = case.metric if case.metric is not None else case.probe
    return METRICS.get(fn.__name__) or ((fn.__doc__ or "").strip().splitlines() or [fn.__name__])[0]


def panel_data(r):
    """What one case's panel shows, from its ``run_case`` result ``r``: every field the drawing reads.

    {"name", "title", "metric", "unit", "bound", "bound_text", "passed", "xlim": (lo, hi), "rows": [{"label",
    "kind" (ours | out of the box | tuned | known to fail), "value", "verdict" (pass | fail | blew up | failed),
    "x" (where the marker is drawn), "text" (written beside it)}]}. A value ≤ 0 is drawn at lo, a blow-up or
    failure at hi; an engine's row is "out of the box" (its own defaults) or "tuned" (``stability.tuning``).
    """
    unit = r["unit"]
    runs = [("ours", "ours", r["figure"], "")]
    runs += [(k, r.get("engine_tuning", {}).get(k) or stability.tuning(k), v, r.get("engine_notes", {}).get(k, ""))
             for k, v in r["engines"].items()]
    runs += [(k, "known to fail", v, r.get("contrast_notes", {}).get(k, "")) for k, v in r["contrast"].items()]
    bound = float(r["bound"])
    verdicts = [stability.verdict(v, bound, note) for _, _, v, note in runs]
    shown = [v for (_, _, v, _), vd in zip(runs, verdicts) if vd in (PASS, FAIL) and v > 0.0]
    if bound > 0.0:
        shown.append(bound)
    count = _measure(r["name"]) in COUNTS
    if count:  # a count of faults, 0 or a few: a linear axis of whole numbers, half a count to spare each side
        lo, hi = -0.5, max([1.0, *shown]) + 0.5
    elif shown:
        lo = 10.0 ** (math.floor(math.log10(min(shown))) - DECADES_AROUND)
        hi = 10.0 ** (math.ceil(math.log10(max(shown))) + DECADES_AROUND)
    else:  # every figure is 0 against a bound of 0 (a count): a decade either side of 1
        lo, hi = 0.1, 10.0
    suffix = unit
    rows = []
    for (label, kind, value, note), vd in zip(runs, verdicts):
        text = stability.value_text(value, suffix, bound, note)
        if vd == BLEW_UP and kind != "known to fail" and _blow_up_words(r, label, value):
            text = _blow_up_words(r, label, value)
        if vd in (FAILED, BLEW_UP):
            x = hi
        else:
            x = value if value > 0.0 or count else lo
            text = (text if value != 0.0 else "0").replace("-", "−") + " — " + vd
        rows.append({"label": label, "kind": kind, "value": value, "verdict": vd, "x": x, "text": text})
    bound_text = (f"passes at ≤ {bound:g}" + (f" {suffix}" if suffix else "") if bound > 0.0 else "passes only at 0")
    return {"name": r["name"], "title": f"{r['name']}: ours {'passes' if r['passed'] else 'FAILS'}",
            "metric": metric_of(r["name"]),
            "unit": COUNTS.get(_measure(r["name"]), "dimensionless") if unit == "" else UNIT_WORDS.get(unit, unit),
            "bound": bound,
            "bound_text": bound_text, "passed": bool(r["passed"]), "xlim": (lo, hi), "rows": rows,
            "scale": "linear" if count else "log"}


# The colour of a row's label: an engine configuration's its colour of every figure (``plots.method_color``), ours
# black and bold, a method known to fail grey and italic (neither is one configuration of the other figures).
OURS_COLOR, KNOWN_TO_FAIL_COLOR = "black", "dimgrey"


def label_color(row):
    """The colour of a panel row's label: its configuration's colour of every figure for an engine row."""
    from ..plots import method_color

    if row["kind"] == "ours":
        return OURS_COLOR
    if row["kind"] == "known to fail":
        return KNOWN_TO_FAIL_COLOR
    return method_color(row["label"])


# The marker of each verdict: a pass, a fail, a blow-up (its state not finite, or a figure above BLOW_UP_FACTOR ×
# the bound) and a failure with a finite state (a run that raised, or a metric ∞ by its definition: half the
# energy lost); the last two at the panel's right edge, told apart by their marker.
# A value's label sits on a white ground over the bound's dashed line and the green band, which a value near its
# bound would otherwise run across.
LABEL_BOX = dict(boxstyle="square,pad=0.15", facecolor="white", edgecolor="none", alpha=0.85)
VERDICT_STYLES = {PASS: dict(marker="o", color="tab:green", mfc="tab:green"),
                  FAIL: dict(marker="X", color="tab:red", mfc="tab:red"),
                  BLEW_UP: dict(marker=">", color="tab:red", mfc="tab:red"),
                  FAILED: dict(marker="s", color="tab:red", mfc="none")}


def _panel(ax, d):
    """Draw one case from ``panel_data``: pass zone green, markers by verdict, each value written beside."""
    import numpy as np

    lo, hi = d["xlim"]
    linear = d.get("scale") == "linear"
    ax.set_xscale("linear" if linear else "log")
    ax.set_xlim(lo, hi)
    if linear:  # a count: the whole numbers up to the bound pass (0 only, for a bound of 0)
        ax.axvspan(lo, d["bound"] + 0.5, color="tab:green", alpha=0.10, lw=0)
        ax.axvspan(d["bound"] + 0.5, hi, color="tab:red", alpha=0.05, lw=0)
        ax.set_xticks(range(math.ceil(lo), math.floor(hi) + 1))
    elif d["bound"] > 0.0:
        ax.axvspan(lo, d["bound"], color="tab:green", alpha=0.10, lw=0)
        ax.axvspan(d["bound"], hi, color="tab:red", alpha=0.05, lw=0)
        ax.axvline(d["bound"], color="tab:green", ls="--", lw=1.2)
    else:
        ax.axvspan(lo, lo * 10 ** 0.15, color="tab:green", alpha=0.25, lw=0)  # only 0, drawn at the left edge
    y = np.arange(len(d["rows"]))
    edge_notes = []  # (annotation, x left of which it must not reach): the runs written at the right edge
    for k, row in enumerate(d["rows"]):
        style = VERDICT_STYLES[row["verdict"]]
        marker = "<" if row["verdict"] == PASS and row["value"] <= 0.0 and not linear else style["marker"]
        ax.plot([row["x"]], [k], ls="none", marker=marker, ms=8, color=style["color"], mfc=style["mfc"],
                mew=1.5, clip_on=False, zorder=3)
        if linear:
            frac = (row["x"] - lo) / (hi - lo)
        else:
            frac = (math.log10(row["x"]) - math.log10(lo)) / (math.log10(hi) - math.log10(lo))
        right = frac > 0.55
        note = ax.annotate(row["text"], (row["x"], k), xytext=(-9 if right else 9, 0), textcoords="offset points",
                           ha="right" if right else "left", va="center", fontsize=6.5, color=style["color"],
                           zorder=4, bbox=LABEL_BOX)  # over the bound line and the band, not crossed by them
        note.set_in_layout(False)
        if row["verdict"] in (FAILED, BLEW_UP):
            edge_notes.append((note, _clear_of(d)))
    ax.set_yticks(y, [textwrap.fill(row["label"], 22) for row in d["rows"]], fontsize=7)
    for tick, row in zip(ax.get_yticklabels(), d["rows"]):
        tick.set_color(label_color(row))
        tick.set_fontweight("bold" if row["kind"] == "ours" else "normal")
        tick.set_fontstyle("italic" if row["kind"] == "known to fail" else "normal")
    ax.set_ylim(len(d["rows"]) - 0.5, -0.5)
    ax.set_title(d["title"], fontsize=8.5, color="tab:green" if d["passed"] else "tab:red", loc="left")
    ax.set_xlabel(textwrap.fill(f"{d['metric']} [{d['unit']}]; {d['bound_text']}", 75), fontsize=6.5)
    ax.tick_params(axis="x", labelsize=6.5)
    return edge_notes


def _clear_of(d):
    """The x (data) that a label written leftwards from the panel's right edge must stay right of: the bound's
    line and the green band (for a count, the band's edge half a count above the bound; for a bound of 0 on a log
    axis, the band at the left edge)."""
    lo, _ = d["xlim"]
    if d.get("scale") == "linear":
        return d["bound"] + 0.5
    return d["bound"] if d["bound"] > 0.0 else lo * 10 ** 0.15


LABEL_PAD = 3.0  # pt: the least gap between a right-edge label and the bound's line
WRAP_WIDTHS = (60, 48, 40, 34, 28, 24, 20, 16)  # characters a line: tried in turn until the label fits


def fit_edge_notes(fig, notes):
    """Wrap each right-edge label (``_panel``'s (annotation, x)) to the widest of WRAP_WIDTHS at which it stays
    clear of x, the bound's line and the green band, by LABEL_PAD; drawn once the layout is done."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for note, x in notes:
        text = note.get_text().replace("\n", " ")
        limit = note.axes.transData.transform((x, 0.0))[0] + LABEL_PAD * fig.dpi / 72.0
        for width in (len(text), *WRAP_WIDTHS):
            note.set_text(textwrap.fill(text, width))
            if note.get_window_extent(renderer).x0 >= limit:
                break


def _figure(results):
    import matplotlib.pyplot as plt

    data = [panel_data(r) for r in results]
    cols = 3
    rows = (len(data) + cols - 1) // cols
    heights = [max(len(d["rows"]) for d in data[i:i + cols]) + 1.6 for i in range(0, len(data), cols)]
    fig, axes = plt.subplots(rows, cols, figsize=(16, 0.42 * sum(heights) + 0.8), constrained_layout=True,
                             gridspec_kw={"height_ratios": heights}, squeeze=False)
    edge_notes = [note for ax, d in zip(axes.ravel(), data) for note in _panel(ax, d)]
    for ax in axes.ravel()[len(data):]:
        fig.delaxes(ax)
    fit_edge_notes(fig, edge_notes)
    fig.suptitle("Each hard case against its bound: green dot = passes, red cross = fails; at the right edge, red ▶ "
                 "= blew up (state not finite, energy > 10⁶ × its start, or figure > 10⁶ × the bound), red □ = failed with a "
                 "finite state (reason "
                 "written);\ngreen shading = the passing side of the bound (dashed). Row labels: ours (black, bold), "
                 "each engine configuration in its colour of every figure (\"… defaults\" out of the box), methods "
                 "known to fail (grey, italic).", fontsize=9)
    return fig, data


def failed_finite(panels):
    """["LABEL on CASE (why)", …]: the runs of ``panel_data``'s panels that failed with their state finite (FAILED,
    not BLEW_UP), as the caption names them."""
    return [f"{row['label']} on `{d['name']}` ({row['text'].removeprefix('failed: ')})"
            for d in panels for row in d["rows"] if row["verdict"] == FAILED]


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


# The note ``stability._engine_figure`` gives a run whose state blew up without saying which way; the report
# finds which of ``stability._blew_up``'s two conditions the run met first, and when (``blow_up_found``).
UNSAID_BLOW_UP = f"∞: {stability.INFINITE[None]}"


def blow_up_found(name, label, short=True):
    """Which condition of ``stability._blew_up`` engine run ``label`` of case ``name`` met first, and when, from a
    rerun of that run as the case runs it (``short``: as the report does): {"condition": "state" (a sample of x,
    p, R or L not finite) | "energy" (|E| above BLOW_UP_FACTOR × |E₀|, the state finite), "t": s, "ratio":
    |E|/|E₀| there (energy only)}, or None if the rerun does not blow up."""
    import numpy as np

    from ..engines import run

    case = stability.get_case(name)
    case = case.shortened() if short else case
    engine, options = next((e, o) for k, e, o in case.engines if k == label)
    scene = case.scene()
    keep = {k: case.options[k] for k in ("dt", "duration") if k in case.options}
    with np.errstate(all="ignore"):
        traj = run(scene, engine, **keep, **options)
        finite = np.all([np.all(np.isfinite(getattr(traj, q)).reshape(len(traj.t), -1), axis=1)
                         for q in ("x", "p", "R", "L")], axis=0)
        ratio = np.abs(stability._energy(scene, traj)) / abs(stability._energy(scene, traj)[0])
    lost = np.flatnonzero(~finite)
    high = np.flatnonzero(finite & (ratio > BLOW_UP_FACTOR))
    if len(high) and (not len(lost) or high[0] < lost[0]):
        return {"condition": "energy", "t": float(traj.t[high[0]]), "ratio": float(ratio[high[0]])}
    if len(lost):
        return {"condition": "state", "t": float(traj.t[lost[0]])}
    return None


def blow_up_text(found):
    """A blow-up in words from ``blow_up_found``: which condition it met, and when."""
    if found is None:
        return "blew up: ∞ (its state no longer finite, or its energy above 10⁶ × its start; a rerun did not say which)"
    if found["condition"] == "state":
        return f"blew up by t = {found['t']:.4g} s: its state no longer finite"
    return (f"blew up by t = {found['t']:.4g} s: its energy {stability._number(found['ratio'], 2)} × its start "
            f"(above {BLOW_UP_FACTOR:.0e} ×), its state finite").replace("1e+06", "10⁶")


def finite_blow_up_text(value, unit, bound):
    """A finite figure that reads as a blow-up (``stability.verdict``): its value, and the condition it meets."""
    limit = "the bound" if bound >= 1.0 else "1, the bound being below 1"
    return stability.value_text(value, unit, bound) + f": above 10⁶ × {limit}"


def add_blow_ups(results, short=True):
    """Put into each result, as "engine_blow_ups" {label: ``blow_up_found``}, how each engine run that blew up
    without saying how (note UNSAID_BLOW_UP) did."""
    for r in results:
        for label, note in r.get("engine_notes", {}).items():
            if note == UNSAID_BLOW_UP:
                r.setdefault("engine_blow_ups", {})[label] = blow_up_found(r["name"], label, short)
    return results


def _blow_up_words(r, label, value):
    """The words of an engine run of ``r`` that blew up, or None where ``stability.value_text``'s are the ones:
    which condition and when (``add_blow_ups``), or a finite figure with the condition it meets."""
    if label in r.get("engine_blow_ups", {}):
        return blow_up_text(r["engine_blow_ups"][label])
    if value is not None and math.isfinite(value) and stability.verdict(value, r["bound"]) == BLEW_UP:
        return finite_blow_up_text(value, r["unit"], r["bound"])
    return None


def run_cell(r, label):
    """One engine run of case ``r`` in the table: "mujoco rk4: 3.39e-3 m — fail"; a blow-up as one ("blew up:
    2.4e17 (bound 0.1)"), a run without a finite figure as "failed" with its reason."""
    value, note = r["engines"][label], r.get("engine_notes", {}).get(label, "")
    kind = stability.verdict(value, r["bound"], note)
    if kind == BLEW_UP and _blow_up_words(r, label, value):
        return f"{label}: {_blow_up_words(r, label, value)}"
    if kind == FAILED:
        return f"{label}: failed" + (f" ({note})" if note else "")
    if kind == BLEW_UP and not (value is not None and math.isfinite(value)):
        return f"{label}: " + (note if note.startswith("blew up")
                               else stability.value_text(value, "", r["bound"], note))
    text = stability.value_text(value, r["unit"], r["bound"])
    return f"{label}: {text}" + ("" if kind == BLEW_UP else f" — {kind}")


def engine_cells(r):
    """The case's engine runs for the table: (out of the box, tuned), each "; "-joined or "—"."""
    tuning = {k: r.get("engine_tuning", {}).get(k) or stability.tuning(k) for k in r["engines"]}
    return tuple("; ".join(run_cell(r, k) for k in r["engines"] if tuning[k] == which) or "—"
                 for which in ("out of the box", "tuned"))


# The cases' table: what each case asks and how every run fares, no wall time (``timings_sentence``).
TABLE_HEADERS = ["case", "criterion", "dt, duration", "ours", "bound, and why", "passes", "engines out of the box",
                 "engines tuned", "not run, and why", "known to fail"]


def case_cell(r):
    """The case's name, and the built-in scene it is where it runs one under its own name
    (``stability.builtin_text``)."""
    said = r.get("builtin") or ""
    return f"`{r['name']}`" + (f" ({said})" if said else "")


def bound_cell(r):
    """The bound with its unit, the metric's reference kind as a tag ("[closed form]", "[independent solve]",
    "[growth ratio]", "[count]") and the bound's reason (``Case.why``)."""
    unit = f" {r['unit']}" if r.get("unit") else ""
    tag = f" [{r['reference']}]" if r.get("reference") else ""
    return f"{r['bound']:g}{unit}{tag}" + (f": {r['why']}" if r.get("why") else "")


def _flat_options(config):
    """A ``compare.Configuration``'s options as one flat {name: value} (its engine settings beside the rest)."""
    flat = {k: v for k, v in config.options.items() if k != "settings"}
    flat.update(config.options.get("settings") or {})
    return flat


def left_out():
    """{label: (nearest, {option: value})} for every configuration of ``rigid compare`` (``compare.COMPARED``)
    that no stability case runs (none of ``stability.ENGINE_CONFIGURATIONS``): the configuration that runs,
    of the same engine, from which it differs in the fewest options, and those options as it sets them."""
    from .. import compare

    by_label = {c.label: c for c in compare.COMPARED}
    run = [by_label[row[0]] for row in stability.ENGINE_CONFIGURATIONS if row[0] in by_label]
    out = {}
    for config in compare.COMPARED:
        if config in run:
            continue
        mine = _flat_options(config)

        def differing(other):
            theirs = _flat_options(other)
            return {k: mine.get(k) for k in dict.fromkeys([*mine, *theirs]) if mine.get(k) != theirs.get(k)}

        nearest = min((c for c in run if c.engine == config.engine), key=lambda c: len(differing(c)))
        out[config.label] = (nearest.label, differing(nearest))
    return out


def _applies(label, scene):
    """Would ``rigid compare`` run configuration ``label`` on ``scene`` at all (``Configuration.applies``: a
    contact or friction setting only where the scene has contact or friction)?"""
    from .. import compare

    return next(c for c in compare.COMPARED if c.label == label).applies(scene)


def left_out_text(scene=None, brief=False):
    """Why the stability cases do not run ``left_out``'s configurations, from the configuration lists: each
    differs from one that runs in the options named alone (and, with ``scene``, one that would not act in it
    says so); they are compared on every contact scene in the engine-contact section. ``brief``: for a cell."""
    from .engine_contact import TITLE as CONTACT

    groups = {}
    for label, (nearest, options) in left_out().items():
        said = ", ".join(f"{k} {v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else f"{k} {v}"
                         for k, v in options.items())
        idle = scene is not None and not _applies(label, scene)
        groups.setdefault(nearest, []).append(f"{label} ({said}" + ("; it would not act here" if idle else "")
                                              + ")")
    parts = [f"{', '.join(labels)}: differ{'s' if len(labels) == 1 else ''} from {nearest} only in the options named"
             for nearest, labels in groups.items()]
    where = f"compared in [the engines on contact](#{heading_anchor(CONTACT)})"
    if brief:
        return "; ".join(parts) + f"; {where}" if parts else ""
    return ("; ".join(parts) + f" — each is {where}, on every built-in contact scene it acts in") if parts else ""


def tuned_run_text():
    """The tuned configurations the cases run (``stability.ENGINE_CONFIGURATIONS``), in words."""
    labels = [f"\"{row[0]}\"" for row in stability.ENGINE_CONFIGURATIONS if stability.tuning(row[0]) == "tuned"]
    count = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five"}.get(len(labels), str(len(labels)))
    return f"{count} of `rigid compare`'s tuned configurations, " + ", ".join(labels)


def not_run_cell(r):
    """The configurations the case leaves out, grouped by why (``stability.not_run_reasons``), then those of
    ``rigid compare`` that no case runs (``left_out_text``), or "—"."""
    by_why = {}
    for label, why in (r.get("not_run") or {}).items():
        by_why.setdefault(why or "no reason given", []).append(label)
    if len(by_why) == 1 and len(next(iter(by_why.values()))) == len(stability.ENGINE_CONFIGURATIONS):
        return f"every engine: {next(iter(by_why))}"
    own = "; ".join(f"{', '.join(labels)}: {why}" for why, labels in by_why.items())
    try:
        scene = stability.get_case(r["name"]).scene()
    except Exception:  # noqa: BLE001 — a result of a case no longer defined: the reasons without the scene's
        scene = None
    return "; ".join(x for x in (own, left_out_text(scene, brief=True)) if x) or "—"


def timings_sentence(parallel=False):
    """Why the cases' table has no wall time, and where the fair timings are: a case's run is ours, its engines'
    and its contrast runs together (``parallel``: beside other cases on several processes), no one method's time."""
    from .work_precision import TITLE as TIMED

    return ("The table has no wall times: a case's run times ours, every engine's and the contrast runs together, "
            + ("beside other cases on the other processes, " if parallel else "")
            + "which is no fair timing of any of them; the fair ones, each run alone and as the minimum of repeats "
            f"with its spread, are in [What accuracy costs in time](#{heading_anchor(TIMED)}) and from `rigid bench`.")


def case_table(results, parallel=False):
    """The lines of the cases' table (``TABLE_HEADERS``) from ``run_cases``' results, with the paragraph above it:
    how each case steps, and why no wall time (``timings_sentence``)."""
    rows = []
    for r in results:
        out_of_the_box, tuned = engine_cells(r)
        contrast = "; ".join(f"{k}: {stability.value_text(v, r['unit'], r['bound'], r['contrast_notes'].get(k, ''))}"
                             for k, v in r["contrast"].items()) or "—"
        ours = stability.value_text(r["figure"], r["unit"], r["bound"])
        rows.append([case_cell(r), r["criterion"], step_cell(r), ours, bound_cell(r),
                     "yes" if r["passed"] else "**no**", out_of_the_box, tuned, not_run_cell(r), contrast])
    return ["**Every case's step**: the dt and duration that ours and every engine ran at (the column *dt, "
            "duration*, as run here, shortened cases included); a probe that is not one simulation says how it "
            "steps. Each engine run reads pass or fail against the case's bound; the bound is tagged with what "
            "the figure is held against — **[closed form]**: an exact property or value of the motion (R a "
            "rotation, v⁺ = −ε v⁻, a body at rest, |L| and T kept), **[independent solve]**: the DOP853 referee "
            "(`validation.referee`), **[growth ratio]**: the run's own error over the run against its first tenth, "
            "**[count]**: faults counted — and given its reason. A case that runs a built-in scene under its own "
            "name says which; a configuration a case does not run is listed with why. " + timings_sentence(parallel),
            "", *md_table(TABLE_HEADERS, rows)]


SETTLED = 1e-9  # m: a box whose height stays this close to its last value is at rest (MuJoCo's sag is ~1e-4 m)
FIRST_DIP = 0.2  # s: the stack's first drop onto its contact springs (τ ≤ 0.1 s) is over by then


def _mm(x):
    return f"{1e3 * abs(x):.2g} mm"


def stack_paragraph(study, case_result=None):
    """Why MuJoCo's tuned contact moves box-stack's top box by millimetres and its defaults do not, in numbers
    from ``stability.stack_contact_time`` (and the case's row, if given)."""
    import numpy as np

    (tuned, (t_lo, t_hi)), (defaults, (d_lo, _)), (fine, (f_lo, _)) = study["settled"].items()
    eps, crit = study["drift"]["ε-damped"], study["drift"]["ζ = 1"]
    t, dz = (np.asarray(a) for a in study["series"][defaults])
    moving = np.flatnonzero(np.abs(dz - dz[-1]) > SETTLED)
    settles = float(t[moving[-1] + 1]) if len(moving) else 0.0
    early = t <= FIRST_DIP
    dips = [float(np.max(np.abs(np.asarray(z)[early]))) for label, (_, z) in study["series"].items() if label != fine]
    tenth = np.isclose((t * 10.0) % 1.0, 0.0, atol=1e-6) | np.isclose((t * 10.0) % 1.0, 1.0, atol=1e-6)
    at_tenths = float(np.max(np.abs(dz[tenth])))  # the defaults sampled as the contact section's table samples
    taus = ", ".join(f"{tau:g}" for tau in study["taus"])
    rows = ""
    if case_result is not None:
        got = {k: v for k, v in case_result["engines"].items() if k.startswith("mujoco")}
        rows = ("In the table (`box-stack-1e5`, its samples 1 s apart): " +
                ", ".join(f"{k} {_mm(v)}" for k, v in got.items()) + ". ")
    return (
        "**Why MuJoCo's tuned contact moves the stack and its defaults do not** (`box-stack-1e5`; the three boxes "
        "weigh 3, 2 and 1 kg: the 1e5 is the number of steps, not a mass ratio). " + rows +
        "The tuned contact is a spring of contact time τ = 10 dt = 0.1 s at this case's dt = 1e-2 s, damped only "
        "as much as ε = 0.5 asks (ζ ≈ 0.26), and resolved by 10 steps: it never comes to rest — the boxes keep "
        f"bouncing on it, the top box between {_mm(t_hi)} and {_mm(t_lo)} below its start in the last second as "
        f"in the first. MuJoCo's default contact (time constant 0.02 s, critically damped) settles within "
        f"{settles:.2g} s to a {_mm(d_lo)} sag. It is the under-damped spring against too few steps, not the "
        "stiffness alone: the "
        f"same tuned contact at dt = 1e-3 s (τ held at 0.1 s) rests at a {_mm(f_lo)} sag, and at dt = 1e-2 s over "
        f"τ = {taus} s the top box's deepest dip grows with τ, {' → '.join(_mm(x) for x in eps)} ε-damped, "
        f"{' → '.join(_mm(x) for x in crit)} critically damped (which then rests). Tuned and defaults "
        f"first sink {' and '.join(_mm(x) for x in dips)} within {FIRST_DIP:g} s, as the stack drops onto its "
        "springs at "
        "t = 0; a sample a second apart misses that dip, and samples 0.1 s apart, as the contact section's "
        f"box-stack table takes them, catch the defaults at {_mm(at_tenths)} on the way back up (figure below).")


NEUTRAL_GREY = "0.3"  # a line that is no method's (METHOD_COLORS, SPARE_COLORS and the event ticks are others)


def _stack_figure(study):
    """Left: the top box's height over the whole run in MuJoCo, tuned, defaults and tuned at dt = 1e-3, with the
    case's samples a second apart marked. Right: its deepest dip against the contact time, ε-damped and
    critically damped, and how much the ε-damped one still moves in the last second."""
    import matplotlib.pyplot as plt
    import numpy as np

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True,
                                 gridspec_kw={"width_ratios": [1.6, 1]})
    from ..plots import method_color

    # One colour per method across figures: tuned and defaults in MuJoCo's colours ("mujoco rk4" is the tuned
    # configuration), the tuned contact at the finer step in the tuned colour, dotted; the ζ = 1 spring, which
    # no configuration uses, in NEUTRAL_GREY, dash-dotted.
    colors = (method_color("mujoco rk4"), method_color("mujoco defaults"), method_color("mujoco rk4"))
    styles = ("-", "-", ":")
    for k, ((label, (t, dz)), color, ls) in enumerate(zip(study["series"].items(), colors, styles)):
        t, dz = np.asarray(t), np.asarray(dz) * 1e3
        ax.plot(t, dz, color=color, ls=ls, lw=1.0 if ls == "-" else 1.4, label=label)
        if k < 2:  # what the case sees: one sample a second
            each = np.flatnonzero(np.isclose(t % 1.0, 0.0, atol=1e-9) | np.isclose(t % 1.0, 1.0, atol=1e-9))
            ax.plot(t[each], dz[each], ls="none", marker="o", ms=4, color=color, mec="black", mew=0.5,
                    label=f"{label.split(' (')[0]}: the case's samples, 1 s apart")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("top box z − z₀ [mm]")
    ax.set_title("box-stack in MuJoCo (dt = 1e-2 s): the tuned contact never comes to rest", fontsize=9, loc="left")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=2, frameon=False)
    taus = np.asarray(study["taus"])
    bx.plot(taus, np.asarray(study["drift"]["ε-damped"]) * 1e3, color=colors[0], marker="o", lw=1.2,
            label="ε-damped (the tuned mapping): deepest dip")
    bx.plot(taus, np.asarray(study["still_moving"]["ε-damped"]) * 1e3, color=colors[0], marker="o", ls=":",
            mfc="none", lw=1.0, label="ε-damped: still moving in the last second (range)")
    bx.plot(taus, np.asarray(study["drift"]["ζ = 1"]) * 1e3, color=NEUTRAL_GREY, marker="s", ls="-.", lw=1.2,
            label="ζ = 1, the same spring: deepest dip (then at rest)")
    bx.axvline(0.1, color="grey", lw=0.8, ls="--")
    bx.annotate("tuned: τ = 10 dt", (0.1, 0.0), xytext=(4, 4), textcoords="offset points", fontsize=7, color="grey")
    bx.set_xticks(taus, [f"{x:g}" for x in taus])
    bx.set_ylim(bottom=0.0)
    bx.set_xlabel("contact time τ [s]")
    bx.set_ylabel("|z − z₀| of the top box [mm]")
    bx.set_title("against the contact time τ (every step)", fontsize=9, loc="left")
    bx.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.17), frameon=False)
    return fig


def section(progress, runner=None):
    runner = runner or Runner(jobs=1)
    results = stability.run_cases(jobs=runner.jobs, scheduler=runner.scheduler, progress=progress, short=True)
    progress and progress("stability: how the engine runs that blew up did (rerun)")
    add_blow_ups(results)
    progress and progress("stability: box-stack in MuJoCo against its contact time")
    study = stability.stack_contact_time()
    passed = sum(r["passed"] for r in results)
    md = [
        "The cases that break simulators, each with its pass criterion, our figure and the engines' on the same "
        "scene at the same step (`validation.stability`: a case is a record of scene, method, metric and bound). "
        "Engines that fail a case are the point: their figure stands beside ours, and where their run failed "
        "(it blew up, or MuJoCo reset a state that blew up) the table says so instead of a number. Each engine "
        "runs out of the box (\"mujoco defaults\", \"pybullet defaults\": every setting at the engine's own "
        "default, `compare.OUT_OF_THE_BOX`) and in " + tuned_run_text() + ", so what the tuning buys is in the "
        "table; `rigid compare`'s other tuned configurations are not run here (the column *not run, and why*): "
        + left_out_text() + ". The grey rows of the figure are methods known to fail the case, run on the same "
        "scene for contrast.", "",
        "Two metrics are held to what they mean where an engine run slipped past them: an energy error that "
        f"reaches {stability.ENERGY_GONE:g} of the energy is ∞, not a ratio (pybullet blows up on the 200 rad/s "
        "spin within the first tenth of the run, where the ratio of errors alone read 1.03, a pass), and an "
        "elastic ball not found flying for a whole flight period has lost its whole drop height (MuJoCo's default "
        "contact rests it inside the plane, where no sample is a flight to measure).", "",
        f"**{passed} of {len(results)} cases pass.** The longest cases run shortened here, to keep the report "
        "within its time (each says how in its criterion); `rigid stability` runs them in full.", "",
        "How to read the figure: each panel is one case, its axis the case's own metric and unit, its bound the "
        "dashed line with the passing side shaded green. A green dot passes, a red cross fails, whatever the "
        "size of the number: in `bullet-thin-wall` ours is −0.25 m (the sphere's surface never gets closer "
        "than 0.25 m to the wall's face at a sample: it bounced back in the step it hit), which passes and sits at "
        "the left edge. A run that blew up — its state no longer finite (MuJoCo resetting it included), its "
        "energy more than 10⁶ times its start, or its figure more than 10⁶ times the bound (or 1) — reads \"blew up\" in the table and is a red ▶ at the right "
        "edge with its value or its time written, not a measurement; a run that failed with its state finite (it "
        "raised, or its metric is ∞ by definition, such as an energy error of half the energy) reads \"failed\" "
        "with its reason and is a hollow red □ there.",
        "",
    ]
    md += case_table(results, runner.parallel)
    md += ["", "**The engines' settings in these cases** (what the adapters used, from each run's meta: "
           "`compare.run_settings`), in the names of `rigid compare`'s configurations: \"… defaults\" out of the "
           "box, the others tuned, whose settings the contact section explains; the tuned MuJoCo contact time is "
           "10 dt, so it follows each case's dt. A setting that differs between cases is listed per case.", ""]
    md += md_table(["engine configuration", "settings in every case it ran", "per case"], settings_rows(results))
    md += ["", "{figure:stability-cases}", "",
           stack_paragraph(study, next((r for r in results if r["name"] == "box-stack-1e5"), None)), "",
           "{figure:stability-stack-contact}", "",
           f"Remake: `rigid stability --out DIR` (JSON; `--only NAME` for one case, `--fast` for those the default "
           f"tests run), or {remake(KEY)}.", ""]
    fig, panels = _figure(results)
    figure = Figure("stability-cases", fig, "Every hard case against its bound, one panel each with its metric, "
                    "unit and bound: look for red — a green dot is a pass, however large or negative its number, a "
                    "red cross a fail; at the right edge a red ▶ is a run that blew up (its state no longer finite, "
                    "its energy more than 10⁶ × its start, or its figure more than 10⁶ × the bound), its value or when written beside it, and a hollow red "
                    "□ a run that failed with its state finite (it raised, or its metric is ∞ by definition)"
                    + (", here " + "; ".join(failed_finite(panels)) if failed_finite(panels) else "")
                    + ", its reason written beside it. Each engine row's label is in its "
                    "configuration's colour of every figure (\"… defaults\" out of the box, the others tuned); "
                    "ours black and bold, the methods known to fail grey and italic.")
    stack = Figure("stability-stack-contact", _stack_figure(study),
                   "box-stack's top box in MuJoCo, every step of 10 s at dt = 1e-2 s: look for the tuned contact's "
                   "bounce that never dies (left, pink) against the defaults and the tuned contact at dt = 1e-3 s "
                   "(dotted) coming to rest, and (right) for the deepest dip growing with the contact time τ, the "
                   "ε-damped spring still moving at the end (the ζ = 1 spring, grey dash-dot, then at rest).")
    summary = {k: study[k] for k in ("dt", "taus", "drift", "still_moving", "settled")}
    return Section(KEY, TITLE, "\n".join(md), [figure, stack], {"cases": results, "panels": panels,
                                                                "stack_contact_time": summary})
