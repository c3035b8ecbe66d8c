"""The report: the writer (whole files or nothing, nothing else in the output folder touched), the package's
layering, and the collisions section's closed forms and content."""

import json
import math
import os
import subprocess
import sys

import matplotlib.pyplot as plt
import numpy as np
import pytest

from validation import report
from validation.report import collisions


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


def test_sections_made_at_the_same_time_are_said_so_and_the_others_are_not(tmp_path):
    alone = report.Section("alone", "Alone", "Ran alone.", data={"seconds": 1.0})
    together = report.Section("together", "Together", "Ran beside another.", data={"seconds": 2.0,
                                                                                   "concurrent": ["other"]})
    (tmp_path / "figures").mkdir()
    text = report._render([alone, together], str(tmp_path))
    assert "Sections together were made at the same time, one per core" in text  # (exactly that one named)
    assert "made at the same time" not in report._render([alone], str(tmp_path))


def test_the_concurrent_sections_are_the_ones_whose_wall_times_are_context():
    # the timing sections and those that share out their own runs on every core run alone
    assert set(report.CONCURRENT) <= set(report.SECTIONS)
    assert not {"work-precision", "engines", "engine-contact", "stability"} & set(report.CONCURRENT)


@pytest.mark.slow  # ~45 s: the derivations and persistent sections on two spawned workers
def test_sections_made_at_the_same_time_give_the_numbers_of_one_made_here():
    here = report.SECTIONS["derivations"](lambda what: None)
    made = report._concurrent_sections(["derivations", "persistent"], 2, lambda what: None)
    section = made["derivations"]
    assert section.markdown == here.markdown
    assert {k: v for k, v in section.data.items() if k not in ("seconds", "concurrent")} == here.data
    assert section.data["concurrent"] == ["persistent"] and made["persistent"].data["concurrent"] == ["derivations"]
    assert made["persistent"].figures  # a section's figures come back from its worker
    assert report._concurrent_sections(["derivations"], 2, lambda what: None) == {}  # one alone: made with the rest
    assert report._concurrent_sections(["derivations", "persistent"], 1, lambda what: None) == {}  # one worker


def test_unknown_section_is_a_clear_error(tmp_path, sections):
    from validation.errors import UserError

    with pytest.raises(UserError, match="sections: tiny, broken"):
        report.write_report(tmp_path, only="nope")
    assert not list(tmp_path.iterdir())  # checked before anything is written


def test_unknown_section_from_the_command_line_is_one_line(tmp_path, capsys):
    from validation.cli import EXIT_BAD_INPUT, main

    assert main(["report", "--out", str(tmp_path), "--only", "nope"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "collisions" in err and "Traceback" not in err


# --- layering: the errors below both, no import circles ----------------------------------------------------


def imported_after(statement):
    """The validation.* modules loaded by running ``statement`` in a fresh interpreter."""
    code = f"import sys; {statement}; print(' '.join(m for m in sys.modules if m.startswith('validation')))"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(proc.stdout.split())


@pytest.mark.parametrize("statement", ["import validation.report, validation.cli",
                                       "import validation.cli, validation.report",
                                       "import validation.report.collisions",
                                       "from validation.cli import simulate"])
def test_packages_import_in_any_order(statement):
    assert "validation.errors" in imported_after(statement)  # check=True: the import itself succeeded


def test_report_never_imports_the_command_line_and_errors_import_neither():
    assert not any(m.startswith("validation.cli") for m in imported_after("import validation.report"))
    assert imported_after("import validation.errors") == {"validation", "validation.errors"}


def test_every_section_is_a_module_with_its_key():
    import importlib

    for key, fn in report.SECTIONS.items():
        module = importlib.import_module(fn.__module__)
        assert module.KEY == key and module.section is fn
    assert list(report.SECTIONS) == ["free-flight", "engines", "derivations", "collisions", "friction",
                                     "persistent", "engine-contact", "work-precision", "stability"]


# --- collisions: the closed forms the section compares with --------------------------------------------------
# A ball dropped from rest with its bottom h0 above the plane: t1 = √(2h0/g); each bounce leaves with ε times the
# speed it arrived with, so flight k lasts 2 ε^k t1 and rises h0 ε^(2k).
H0, G = 0.9, 9.81


@pytest.mark.parametrize("eps", [0.5, 0.8, 0.9])
def test_impact_times_are_the_geometric_series(eps):
    t1 = math.sqrt(2 * H0 / G)
    t = collisions.impact_times(H0, G, eps, 6)
    closed = [t1 * (1 + 2 * eps * (1 - eps ** (k - 1)) / (1 - eps)) for k in range(1, 7)]
    np.testing.assert_allclose(t, closed, rtol=1e-14)
    np.testing.assert_allclose(np.diff(t), [2 * eps**k * t1 for k in range(1, 6)], rtol=1e-13)
    # the impacts accumulate at t∞: the series' limit
    assert collisions.impact_times(H0, G, eps, 400)[-1] == pytest.approx(collisions.time_of_rest(H0, G, eps),
                                                                        rel=1e-14)


def test_elastic_impacts_are_odd_multiples_of_t1():
    t1 = math.sqrt(2 * H0 / G)
    np.testing.assert_allclose(collisions.impact_times(H0, G, 1.0, 5), t1 * np.array([1, 3, 5, 7, 9]), rtol=1e-15)


def test_apex_heights_and_rest_bound():
    np.testing.assert_allclose(collisions.apex_heights(H0, 0.5, 3), [0.225, 0.05625, 0.0140625], rtol=1e-15)
    # a ball that stops bouncing below v_rest leaves out flights of 2v/g for v = ε v_rest, ε² v_rest, …
    eps, v_rest = 0.8, 1e-2
    left_out = sum(2 * eps**j * v_rest / G for j in range(1, 400))
    assert collisions.rest_bound(eps, G, v_rest) == pytest.approx(left_out, rel=1e-12)


def test_effective_inverse_mass_of_a_box_hit_off_centre():
    # a box with J = diag(1, 2, 3) kg m², m = 4 kg, hit along z at r = (0.5, 0, 0): r × n = (0, −0.5, 0), so the
    # impulse turns it about y: w = 1/m + 0.25/J_yy
    J_inv = np.linalg.inv(np.diag([1.0, 2.0, 3.0]))
    w = collisions.effective_inverse_mass(4.0, J_inv, np.array([0.5, 0, 0]), np.array([0, 0, 1.0]))
    assert w == pytest.approx(0.25 + 0.25 / 2.0, rel=1e-15)
    assert collisions.effective_inverse_mass(math.inf, np.zeros((3, 3)), np.ones(3), np.array([0, 0, 1.0])) == 0


def test_apex_at_mid_flight_reads_the_parabola():
    # a synthetic flight: leaves z = r at t = 0.1 s with v = 2 m/s upwards; its bottom rises v²/(2g)
    import reference as rb
    from reference.trajectory import Event

    r, v, t0 = 0.1, 2.0, 0.1
    t = np.linspace(0.0, 0.6, 61)
    tau = np.clip(t - t0, 0.0, None)
    z = r + v * tau - 0.5 * G * tau**2
    vz = np.where(t > t0, v - G * tau, 0.0)
    x = np.zeros((61, 1, 3))
    x[:, 0, 2] = z
    p = np.zeros((61, 1, 3))
    p[:, 0, 2] = 2.0 * vz  # m = 2 kg
    traj = rb.Trajectory(t=t, x=x, R=np.tile(np.eye(3), (61, 1, 1, 1)), p=p, L=np.zeros((61, 1, 3)),
                         names=("ball",), events=(Event(t0, ("ball", "ground"), "sphere-plane", 1.0, "colliding"),),
                         m=np.array([2.0]), J0=np.array([np.eye(3)]))
    (flight,) = collisions.flights(traj, 0, end_time=t0 + 2 * v / G)
    assert flight == pytest.approx((t0, t0 + 2 * v / G))
    assert collisions.apex_at_mid_flight(traj, 0, flight, G, r) == pytest.approx(v * v / (2 * G), rel=1e-14)
    assert math.isnan(collisions.apex_at_mid_flight(traj, 0, (0.201, 0.2015), G, r))  # no sample inside


# --- collisions: the section itself ------------------------------------------------------------------------
# A small workload (one dt, two integrators, short runs: a few seconds) for the default test run; the report's
# own workload is run by the slow test below.
SMALL = collisions.Workload(
    bounce_integrators=("exact", "rk4", "euler"), bounce_dts=(1e-2,), fine_dt=None, rest_integrators=("exact",),
    elastic_runs=(("exact", None),), elastic_duration=10.0, corner_duration=0.5, cradle_integrators=("exact",),
    two_box_integrators=("exact",), flat_integrators=("exact",), bullet_integrators=("exact", "rk4"))
SUBSECTIONS = ("Bouncing ball", "Coming to rest", "elastic ball", "corner first", "Newton's cradle",
               "edge on edge", "landing flat", "bullet", "Events of")
FIGURES = ("bounce-apex", "bounce-impact-times", "rest", "elastic", "corner-energy")


def verdicts(data):
    """Every "meets_bound" / "within" / "stays_in_front" verdict in the section's data, with its path."""
    out = []

    def walk(node, path):
        if isinstance(node, dict):
            for k, v in node.items():
                if k in ("meets_bound", "within", "stays_in_front") and v is not None:
                    out.append((path, v))
                else:
                    walk(v, f"{path}/{k}")
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, f"{path}/{v.get('integrator', i) if isinstance(v, dict) else i}")

    walk(data, "")
    return out


def check_collisions_report(folder):
    text = (folder / "section-collisions.md").read_text()
    for heading in SUBSECTIONS:
        assert heading in text, heading
    for name in FIGURES:
        assert f"![{name}](figures/{name}.png)" in text and (folder / "figures" / f"{name}.png").stat().st_size > 0
    assert "{figure:" not in text and "rigid report --only collisions" in text
    from .test_report_prose import anchors, docs_links

    links = docs_links(text)  # how contact is simulated: linked from docs/contact.md, each link on a heading
    assert links and all(anchor in anchors(page) for page, anchor in links), links
    data = json.loads((folder / "results-collisions.json").read_text())["sections"]["collisions"]
    failed = [path for path, ok in verdicts(data) if not ok]
    assert verdicts(data) and not failed, failed
    return text, data


def test_collisions_section_renders_with_a_small_workload(tmp_path, monkeypatch):
    monkeypatch.setattr(collisions, "WORKLOAD", SMALL)
    report.write_report(tmp_path, only="collisions", progress=lambda what: None)
    text, data = check_collisions_report(tmp_path)
    # the first-order euler is shown with its error and held to no bound
    (euler,) = [r for r in data["bounces"]["0.5"]["runs"] if r["integrator"] == "euler"]
    assert euler["meets_bound"] is None and min(euler["apex_relative_error"][:3]) > 1e-3
    # the corner drop's first impact against the description's printed closed form
    assert all(data["corner"]["matches_description"].values())
    assert "| 8 | " in text and "| 9 | " not in text  # the events table: the first 8 events


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_collisions_section_as_in_the_report(tmp_path):
    report.write_report(tmp_path, only="collisions", progress=lambda what: None)
    _, data = check_collisions_report(tmp_path)
    runs = data["bounces"]["0.9"]["runs"]
    assert {r["integrator"] for r in runs} == set(collisions.ALL_INTEGRATORS)
    assert {r["dt"] for r in runs} == {1e-2, 1e-3, 1e-4}


# --- engine-contact: the contact scenes in both engines --------------------------------------------------------


# MuJoCo's achieved ε at τ = 10 dt: contacts found at step starts cost up to 4 % (docs/engines.md: 0.482 for
# 0.5); pybullet with its exact-restitution settings: measured 0.8020 for 0.8.
TOL_MUJOCO_EPS = 0.05
TOL_PYBULLET_EXACT_EPS = 0.01


def test_engine_contact_section_renders_its_tables_findings_and_figures(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    pytest.importorskip("pybullet")
    from validation.report import engine_contact

    monkeypatch.setattr(engine_contact, "SCENES", ("ball-drop", "box-slide-stop", "box-flat-drop", "bullet-wall"))
    monkeypatch.setattr(engine_contact, "RESTITUTIONS", (0.8,))
    report.write_report(tmp_path, only="engine-contact", progress=lambda what: None)
    text = (tmp_path / "section-engine-contact.md").read_text()
    for name in engine_contact.SCENES:
        assert f"### {name}" in text and (tmp_path / "figures" / f"engine-contact-{name}.png").stat().st_size > 0
    assert "{figure:" not in text and "rigid report --only engine-contact" in text
    data = json.loads((tmp_path / "results-engine-contact.json").read_text())["sections"]["engine-contact"]
    engines_found = {f["engine"] for f in data["findings"]}
    assert {"MuJoCo", "pybullet", "both"} <= engines_found
    for f in data["findings"]:  # every finding carries a number from this run, none a missing one
        assert any(ch.isdigit() for ch in f["text"]) and "nan" not in f["text"]
    for name in engine_contact.SCENES:  # every engine row is marked approximate, every reference row is not
        for row in data["scenes"][name]["rows"]:
            assert bool(row["approximate"]) == (row["engine"] != "reference"), (name, row["label"])
    assert "mujoco rk4 ≈" in text and "| reference exact |" in text
    (mapping,) = data["restitution_mapping"]
    assert abs(mapping["mujoco rk4"] - 0.8) < TOL_MUJOCO_EPS
    assert abs(mapping["pybullet exact-eps"] - 0.8) < TOL_PYBULLET_EXACT_EPS


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_work_precision_section_renders_diagrams_tables_and_commands(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    from validation import bench
    from validation.report import work_precision as wp

    monkeypatch.setattr(wp, "SWEEP_SCENES", ("spinning-projectile", "ball-drop"))
    monkeypatch.setattr(wp, "GROWTH_COUNTS", (1, 2))
    monkeypatch.setattr(wp, "RESTING_COUNTS", (1,))
    monkeypatch.setattr(wp, "EFFECT_BODIES", 2)
    monkeypatch.setattr(wp, "RACE_SCENES", ("spinning-projectile",))
    monkeypatch.setattr(bench, "STEP_BUDGET", 20)
    monkeypatch.setattr(bench, "MAX_STEPS", 20)
    report.write_report(tmp_path, only="work-precision", progress=lambda what: None)
    text = (tmp_path / "section-work-precision.md").read_text()
    for name in wp.SWEEP_SCENES:
        assert f"### {name}" in text and f"rigid sweep {name} --out DIR" in text
        assert (tmp_path / "figures" / f"work-precision-{name}.png").stat().st_size > 0
    for command in ("rigid bench --only race", "rigid bench --only growth", "rigid bench --only resting",
                    "rigid bench --only effects"):
        assert command in text
    assert "{figure:" not in text and "nan" not in text.lower()
    data = json.loads((tmp_path / "results-work-precision.json").read_text())["sections"]["work-precision"]
    assert set(data["sweeps"]) == set(wp.SWEEP_SCENES)
    assert data["race"][0]["scene"] == "spinning-projectile" and data["race"][0]["ratio"] > 0
    assert data["growth"]["counts"] == [1, 2] and "mujoco euler" in data["growth"]["us_per_step"]
    assert [r["effects"] for r in data["effects"]][0] == "free flight"


# Dependencies that make no figure of the report: a progress bar, the test generator, the BLAS thread limit.
NOT_A_RESULT = {"tqdm", "hypothesis", "threadpoolctl"}


def test_the_report_records_the_version_of_every_dependency_that_makes_its_results():
    # a report pairs with a baseline by its versions; clarabel solves the contact step's cone programs, so a
    # change of it can move a figure and must show in the header
    import re
    import tomllib

    from validation.report import versions

    with open(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "pyproject.toml"), "rb") as f:
        deps = tomllib.load(f)["project"]["dependencies"]
    names = {re.split(r"[<>=!~ \[]", d, maxsplit=1)[0].lower() for d in deps} - NOT_A_RESULT
    assert names <= set(versions()), names - set(versions())
