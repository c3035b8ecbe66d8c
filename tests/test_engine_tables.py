"""The engine comparison tables of the report (issue 24, items 1–3): every table carries dt, duration and the
settings its runs used, every engine has an out-of-the-box row beside the tuned ones, the summary names every
configuration's worst failure, and every metric is labelled with its reference kind — "off" only against
closed forms.

The sections run on a few short scenes (ball-drop, the touching cradle, the billiard break, the stack) so that
each kind of reference shows up; the tables and findings are built by the same code as the full report.
"""

import json
import re

import pytest

from validation.report.common import heading_anchor

from validation import builtin, compare, report
from validation.engines.mujoco_adapter import MUJOCO_DEFAULTS
from validation.engines.pybullet_adapter import PYBULLET_DEFAULTS

KINDS = (compare.CLOSED, compare.LAW, compare.CHAOTIC)
TAGS = tuple(f"[{compare.KIND_TAGS[k]}]" for k in KINDS)
CONTACT_SCENES = ("ball-drop", "cradle-touching", "billiard-break", "box-stack")


def _needs_engines():
    pytest.importorskip("mujoco", reason="mujoco is not installed")
    pytest.importorskip("pybullet", reason="pybullet is not installed")


@pytest.fixture(scope="module")
def contact_section(tmp_path_factory):
    """The engine-contact section on CONTACT_SCENES: (markdown, results data)."""
    _needs_engines()
    from validation.report import engine_contact

    out = tmp_path_factory.mktemp("engine-contact")
    mp = pytest.MonkeyPatch()
    mp.setattr(engine_contact, "SCENES", CONTACT_SCENES)
    mp.setattr(engine_contact, "RESTITUTIONS", (0.8,))
    try:
        report.write_report(out, only="engine-contact", progress=lambda what: None, jobs=1)
    finally:
        mp.undo()
    data = json.loads((out / "results-engine-contact.json").read_text())["sections"]["engine-contact"]
    return (out / "section-engine-contact.md").read_text(), data


@pytest.fixture(scope="module")
def engines_section(tmp_path_factory):
    """The free-flight engines section on one scene: (markdown, results data)."""
    _needs_engines()
    from validation.report import engines

    out = tmp_path_factory.mktemp("engines")
    mp = pytest.MonkeyPatch()
    mp.setattr(engines, "ENGINE_SCENES", ("spinning-projectile",))
    try:
        report.write_report(out, only="engines", progress=lambda what: None)
    finally:
        mp.undo()
    data = json.loads((out / "results-engines.json").read_text())["sections"]["engines"]
    return (out / "section-engines.md").read_text(), data


def _tables(markdown):
    """[(heading, lines before the table since the heading, header cells, rows of cells)] of every table."""
    tables, heading, before, lines = [], None, [], markdown.splitlines()
    k = 0
    while k < len(lines):
        line = lines[k]
        if line.startswith("#"):
            heading, before = line.lstrip("# "), []
        if line.startswith("| ") and k + 1 < len(lines) and lines[k + 1].startswith("|---"):
            header = [c.strip() for c in line.strip("|").split("|")]
            rows = []
            k += 2
            while k < len(lines) and lines[k].startswith("| "):
                rows.append([c.strip() for c in lines[k].strip("|").split("|")])
                k += 1
            tables.append((heading, list(before), header, rows))
            before.append("(table)")
            continue
        before.append(line)
        k += 1
    return tables


def _seconds(line, name):
    """The value of "NAME = 1 ms" / "NAME = 2.5 s" in ``line``, in seconds."""
    value, unit = re.search(rf"\b{name} = ([0-9.e+-]+) (ms|s)\b", line).groups()
    return float(value) * (1e-3 if unit == "ms" else 1.0)


def _comparison_tables(markdown):
    """The tables that compare configurations on metrics (a "configuration" column and a COM error)."""
    return [t for t in _tables(markdown) if "configuration" in t[2] and any("COM" in h for h in t[2])]


# --- item 1: dt, duration and settings in every table; an out-of-the-box row per engine --------------------------


def test_every_engine_contact_table_states_dt_duration_and_each_rows_settings(contact_section):
    text, data = contact_section
    # the section's table of configurations gives every configuration's settings, read from the runs' meta, and
    # names those that depend on the scene (shown in each scene's table)
    (configs,) = [t for t in _tables(text) if t[0] == "The configurations and their settings"]
    per_scene = {r[0]: r[3] for r in configs[3]}
    assert {c.label for c in compare.COMPARED if c.engine in ("mujoco", "pybullet")} <= set(per_scene)
    assert all(r[2] not in ("", "—") for r in configs[3])
    tables = _comparison_tables(text)
    assert {t[0] for t in tables} == set(CONTACT_SCENES)
    for heading, before, header, rows in tables:
        scene = builtin.resolve(heading)
        step = next(line for line in before if line.startswith("dt = "))
        assert _seconds(step, "dt") == pytest.approx(scene.dt), step
        assert _seconds(step, "duration") == pytest.approx(scene.duration), step
        assert header[-1].startswith("settings"), header
        assert any(not r[0].startswith("reference") for r in rows), heading
        for r in rows:  # a row's scene-dependent settings are in its cell (none: all in the table above)
            assert (r[-1] not in ("", "—")) == (per_scene[r[0].rstrip(" ≈")] != "—"), (heading, r[0], r[-1])
    for row in data["scenes"]["ball-drop"]["rows"]:
        assert row["dt"] == 1e-3 and row["duration"] == builtin.resolve("ball-drop").duration
        assert row["settings"]["integrator"], row["label"]


def test_settings_in_the_tables_are_what_the_adapter_used(contact_section):
    """The tuned MuJoCo rows show the mapped solref (contact time 10 dt: 0.1 s on box-stack's 10 ms step), the
    tuned pybullet rows the restitution threshold |g| dt — both derived from the scene, so from the meta."""
    _, data = contact_section
    rows = {r["label"]: r for r in data["scenes"]["box-stack"]["rows"]}
    assert rows["mujoco rk4"]["settings"]["contact_time"] == pytest.approx(0.1)
    assert rows["mujoco rk4"]["settings"]["cone"] == "elliptic"
    assert rows["pybullet"]["settings"]["restitutionVelocityThreshold"] == pytest.approx(9.81e-2)


def test_every_engine_has_an_out_of_the_box_row_with_its_own_defaults(contact_section, engines_section):
    for text, data, scenes in ((*contact_section, CONTACT_SCENES), (*engines_section, None)):
        rows = ([r for name in scenes for r in data["scenes"][name]["rows"]] if scenes else data["rows"])
        by_label = {}
        for r in rows:
            by_label.setdefault(r.get("label", r.get("engine")), []).append(r)
        for engine in ("mujoco", "pybullet"):
            label = f"{engine} defaults"
            assert by_label.get(label), (engine, sorted(by_label))
            assert all(r["tuning"] == "out of the box" for r in by_label[label])
            assert f"| {label}" in text
        assert "with its defaults" not in text  # no tuned configuration is called that
    _, data = contact_section
    for name in CONTACT_SCENES:
        rows = {r["label"]: r for r in data["scenes"][name]["rows"]}
        mj, pb = rows["mujoco defaults"]["settings"], rows["pybullet defaults"]["settings"]
        assert mj["integrator"] == "mujoco Euler" and mj["cone"] == "pyramidal" and mj["solref"] == [0.02, 1.0]
        assert mj["solimp"] == list(MUJOCO_DEFAULTS["solimp"]) and mj["tolerance"] == 1e-8
        assert pb["restitutionVelocityThreshold"] == 0.2 and pb["linearDamping"] == 0.04
        assert pb["contactERP"] == PYBULLET_DEFAULTS["contactERP"] and pb["sleeping"].startswith("allowed")
        assert all(r["tuning"] in ("tuned", "reference") for label, r in rows.items() if "defaults" not in label)


def test_the_work_precision_sweep_has_the_out_of_the_box_rows_where_they_differ():
    """The sweep runs the tuned configurations and each engine out of the box: MuJoCo's only with contact (in
    free flight its settings act on no constraint: it is "mujoco euler"), pybullet's everywhere (its damping
    acts in free flight too)."""
    from validation import sweep

    def labels(name):
        return [c.label for c, _, _ in sweep.engine_configurations(builtin.resolve(name), ("mujoco", "pybullet"))]

    contact, free = labels("ball-drop"), labels("tennis-racket")
    assert "mujoco defaults" in contact and "pybullet defaults" in contact
    assert "mujoco defaults" not in free and "pybullet defaults" in free
    drop = builtin.resolve("ball-drop")
    assert {c.label for c in compare.CONFIGURATIONS if c.applies(drop)} <= set(contact)
    assert {c.label for c in compare.CONFIGURATIONS} < {c.label for c in compare.COMPARED}


def test_engines_section_table_has_dt_duration_and_a_settings_table(engines_section):
    text, data = engines_section
    (table,) = _comparison_tables(text)
    assert "dt [s]" in table[2] and "duration [s]" in table[2]
    (settings,) = [t for t in _tables(text) if t[2][:2] == ["configuration", "tuning"]]
    assert {r[0] for r in settings[3]} == {r["engine"] for r in data["rows"]}
    pb = next(r for r in settings[3] if r[0] == "pybullet defaults")
    assert "linearDamping=0.04" in pb[2] and "maxJointVelocity=100" in pb[2]


def test_the_contact_tables_have_no_wall_time_and_say_where_the_fair_timings_are(contact_section):
    """One run of each configuration, taken while other scenes ran beside it, is no fair timing (issue 24, item 6):
    no scene table has a wall column, and the section says once where the engines are timed fairly."""
    from validation.report import engine_contact, work_precision

    text, _ = contact_section
    tables = _comparison_tables(text)
    assert {t[0] for t in tables} == set(CONTACT_SCENES)
    for heading, _, header, _ in tables:
        assert not any("wall" in h for h in header), (heading, header)
    assert text.count(engine_contact.timings_sentence()) == 1  # jobs=1: no "beside other scenes' runs"
    assert f"(#{heading_anchor(work_precision.TITLE)})" in engine_contact.timings_sentence() and "`rigid bench`" in text
    assert "**one run**" not in text and "order of magnitude" not in text


def test_every_contact_scene_says_why_its_closed_form_is_what_it_is(contact_section):
    """Under each scene's closed-form values, its "Why:" line (``engine_contact.why_closed_form``), before the
    table."""
    from validation.report import engine_contact

    text, _ = contact_section
    for name in CONTACT_SCENES:
        block = text[text.index(f"### {name}"):]
        block = block[: block.index("| configuration")]
        why = engine_contact.why_closed_form(builtin.resolve(name))
        assert why.startswith("Why: ") and why in block, name


# --- item 2: every configuration's worst failure ------------------------------------------------------------


def test_summary_lists_every_configurations_worst_failure(contact_section):
    text, data = contact_section
    worst = {w["label"]: w for w in data["worst_failures"]}
    engine_labels = {r["label"] for name in CONTACT_SCENES for r in data["scenes"][name]["rows"]
                     if r["engine"] != "reference"}
    assert set(worst) == engine_labels
    (table,) = [t for t in _tables(text) if t[0] == "Each configuration's worst failure"]
    assert {r[0] for r in table[3]} == engine_labels
    # the recommended fix for restitution collapses the stack: that is its worst failure, not hidden
    stack = data["scenes"]["box-stack"]["rows"]
    drift = next(r for r in stack if r["label"] == "pybullet exact-eps")["metrics"]["drift at rest [m]"]
    if drift > 0.05:
        assert "box-stack" in [f["scene"] for f in worst["pybullet exact-eps"]["worst"]]
        cell = next(r[2] for r in table[3] if r[0] == "pybullet exact-eps")
        # the collapse shows in the drift and in the boxes sunk into each other: whichever is the larger miss
        assert "box-stack: drift at rest" in cell or "box-stack: penetration" in cell
    for label, w in worst.items():  # worst first, one per scene, always against a closed form
        misses = [f["miss"] for f in w["worst"]]
        assert misses == sorted(misses, reverse=True) and len({f["scene"] for f in w["worst"]}) == len(misses)
        assert all(data["scenes"][f["scene"]]["kinds"][f["metric"]] == compare.CLOSED for f in w["worst"])
        gains = {name: r["metrics"]["energy change [J]"] for name in CONTACT_SCENES
                 for r in data["scenes"][name]["rows"] if r["label"] == label}
        top = max(gains, key=gains.get)  # the largest energy gain is named, whichever scene it is in
        assert (w["gain"] is None) == (gains[top] <= 1e-6) and (w["gain"] is None or w["gain"]["scene"] == top)


# --- item 3: reference kinds, and "off" only against closed forms -----------------------------------------------


def test_every_metric_has_a_reference_kind(contact_section):
    text, data = contact_section
    for name in CONTACT_SCENES:
        result = data["scenes"][name]
        metrics = {m for r in result["rows"] for m in r["metrics"]}
        assert metrics <= set(result["kinds"]) and set(result["kinds"].values()) <= set(KINDS), name
    kinds = {name: data["scenes"][name]["kinds"] for name in CONTACT_SCENES}
    assert kinds["cradle-touching"]["v ball5 [m/s]"] == compare.LAW
    assert kinds["billiard-break"]["COM vs best [m]"] == compare.CHAOTIC
    assert kinds["billiard-break"]["horizontal momentum change [N s]"] == compare.CLOSED
    assert kinds["ball-drop"]["impact 1 [s]"] == compare.CLOSED
    for heading, _, header, _ in _comparison_tables(text):  # every metric column carries its kind
        for h in header:
            if h == "configuration" or h.startswith("settings"):
                continue
            assert h.endswith(TAGS), (heading, h)
            assert " error " not in h or h.endswith(f"[{compare.KIND_TAGS[compare.CLOSED]}]"), (heading, h)


def test_off_is_said_only_against_closed_forms(contact_section):
    text, data = contact_section
    for finding in data["findings"]:
        if re.search(r"\boff\b", finding["text"]):
            assert finding["quotes"], finding["text"]
            assert all(q["kind"] == compare.CLOSED for q in finding["quotes"]), finding
    for name in ("cradle-touching", "billiard-break"):
        block = text[text.index(f"### {name}"):]
        block = block[: block.find("\n### ", 1)] if "\n### " in block[1:] else block
        assert not re.search(r"\boff\b", block.replace("it is not off", "")), name
    # the first impact is the free fall before any contact, and the report says so once, in the section's intro
    # above every scene (not under each of the scenes that have the column)
    note = "impact 1 [s] is the free fall from the release to the first contact"
    assert text.count(note) == 1 and text.index(note) < text.index("### ball-drop")
    first_order = next(f["text"] for f in data["findings"] if "First-order" in f["text"])
    assert "free fall" in first_order and "penetration" in first_order


@pytest.mark.parametrize("name, metric, kind", [
    ("cradle-touching", "v ball5 [m/s]", compare.LAW),
    ("cradle-gaps", "v ball5 [m/s]", compare.CLOSED),
    ("billiard-break", "COM vs best [m]", compare.CHAOTIC),
    ("billiard-break", "horizontal momentum change [N s]", compare.CLOSED),
    ("box-tipping", "COM vs best [m]", compare.LAW),
    ("ball-drop", "COM vs best [m]", compare.CLOSED),
    ("tennis-racket", "orientation vs best [rad]", compare.CLOSED),
    ("damped-spin", "orientation vs best [rad]", compare.CLOSED),  # the unique ODE solution, to rtol 1e-12
    ("box-stack", "energy change [J]", compare.CLOSED),
])
def test_metric_kinds_of_the_built_in_scenes(name, metric, kind):
    scene = builtin.resolve(name)
    method, _ = compare.best_method(scene)
    assert compare.metric_kinds(scene, [metric], f"reference {method}")[metric] == kind


# Scenes whose whole motion is unique physics, so every metric of theirs is held against a closed form, whichever
# method the reference's best run is (the exact flow, or rk4 where the exact flow refuses the scene):
# sphere-roll — Coulomb friction on a sphere: it slips, then rolls at 5v₀/7 from t* = 2v₀/(7μg);
# backspin-bounce — one bounce of a sphere in gross slip: the normal and tangential impulses do not couple on a
#   sphere, and the friction is μ λ_n throughout, whatever the impact law;
# boxes-edge-on-edge — one frictionless impact at one point (edge on edge), then free flight.
UNIQUE_MOTION = ("sphere-roll", "backspin-bounce", "boxes-edge-on-edge")
# Scenes where the reference's run is one contact law of several: a landing on several corners at once
# (box-corner-drop, box-tipping's slide off the edge onto the floor), the touching cradle's simultaneous impact.
LAW_MOTION = ("box-corner-drop", "box-tipping", "cradle-touching")


@pytest.mark.parametrize("name, best", [("sphere-roll", "reference rk4"),  # its best: the exact flow refuses it
                                        ("sphere-roll", "reference exact"), ("backspin-bounce", "reference exact"),
                                        ("boxes-edge-on-edge", "reference exact")])
def test_a_unique_motion_is_held_as_a_closed_form_in_every_metric(name, best):
    assert name in UNIQUE_MOTION
    scene = builtin.resolve(name)
    metrics = [*compare.expected(scene, compare.CLOSED_FORMS[name]), *compare.CONTACT_METRICS]
    kinds = compare.metric_kinds(scene, metrics, best)
    assert set(kinds.values()) == {compare.CLOSED}, {m: k for m, k in kinds.items() if k != compare.CLOSED}


@pytest.mark.parametrize("name", LAW_MOTION)
def test_a_motion_of_our_law_is_not_called_closed_form_in_its_distances(name):
    scene = builtin.resolve(name)
    kinds = compare.metric_kinds(scene, ["COM vs best [m]", "orientation vs best [rad]"], "reference exact")
    assert set(kinds.values()) == {compare.LAW}


def test_text_table_of_rigid_compare_states_dt_kinds_and_settings():
    """``rigid compare``'s table (the reference rows only: no engine needed) has the same labels."""
    result = compare.compare(builtin.resolve("cradle-touching"), engines=())
    text = compare.format_table(result)
    assert "dt = 1 ms, duration = 500 ms" in text
    assert compare.LAW in text and "[our law]" in text and "v ball5 [m/s] error" not in text
    assert "settings (what each run used, from its meta):" in text and "integrator=exact" in text
