"""Report section "engine-contact": every built-in contact scene in MuJoCo and pybullet, against closed forms.

What ``rigid compare SCENE`` prints, for each scene with contact: each engine configuration's error on the
scene's closed-form quantity, its distance from the reference's best, energy change, penetration and wall
time, with a plot; and above them a list of what each engine gets wrong and why, each item with its
number from this run.

Remake: ``rigid report --only engine-contact`` (or one scene: ``rigid compare SCENE --out DIR``).
"""

from __future__ import annotations

import math

from .. import builtin, compare
from ..closed_forms import drop_geometry
from ..plots import comparison_figure
from .common import Figure, Runner, Section, md_table, remake, sci

KEY = "engine-contact"
SCENES = None  # the built-in scenes to run (None: every one with contact); the tests run a few


def _row(results, scene, label):
    result = results[scene]
    return next((r for r in result["rows"] if r["label"] == label), None)


def _metric(results, scene, label, metric, error=False):
    row = _row(results, scene, label)
    if row is None:
        return float("nan")
    return (row["errors"] if error else row["metrics"]).get(metric, float("nan"))


def findings(results):
    """What each engine gets wrong and why: (engine, finding with its numbers) from this run's results."""
    out = []
    g = lambda *a, **k: _metric(results, *a, **k)  # noqa: E731
    if "ball-drop" in results:
        h0 = 0.9
        eps_mj = math.sqrt(g("ball-drop", "mujoco rk4", "bottom apex 1 [m]") / h0)
        out.append(("MuJoCo", f"**No restitution coefficient.** Its contact is a spring–damper; ε = 0.8 mapped "
                    f"to solref through the unilateral spring–damper's closed form rebounds with ε = {eps_mj:.4f} "
                    f"(ball-drop, RK4, first apex), and the ball sinks "
                    f"{g('ball-drop', 'mujoco rk4', 'penetration [m]') * 1e3:.1f} mm into the plane on impact "
                    "(contact time 10 dt). The rest of the mapping error comes from finding contacts at step "
                    "starts only (tests/test_engines_contact.py: 0.5 → 0.512 at dt 1e-4, 0.4997 at 2.5e-5)."))
    if "box-resting" in results:
        out.append(("MuJoCo", f"**Soft contact at rest.** A box resting on the plane sinks "
                    f"{g('box-resting', 'mujoco rk4', 'drift at rest [m]'):.2e} m (RK4) and "
                    f"{g('box-resting', 'mujoco euler', 'drift at rest [m]'):.2e} m (Euler) over 10 s; the "
                    "reference's resting contact holds it to round-off."))
    if "box-slide-stop" in results:
        out.append(("MuJoCo", f"**The pyramidal cone depends on direction.** A box launched along (2.4, 1, 0) "
                    f"stops {g('box-slide-stop', 'mujoco rk4 pyramidal', 'stopping distance [m]', error=True):+.3f}"
                    f" m from the closed form with MuJoCo's default pyramidal cone, "
                    f"{g('box-slide-stop', 'mujoco rk4', 'stopping distance [m]', error=True):+.4f} m with the "
                    "elliptic one (used here by default)."))
    if "incline-yawed" in results and "incline-slide" in results:
        out.append(("MuJoCo", "**The pyramid on a yawed incline.** The same box on the same incline, turned 45° about "
                    "the normal, slides "
                    f"{g('incline-yawed', 'mujoco rk4 pyramidal', 'acceleration [m/s²]', error=True):+.3f} m/s² off "
                    "g(sin θ − μ cos θ) with the pyramidal cone (along its edges: "
                    f"{g('incline-slide', 'mujoco rk4 pyramidal', 'acceleration [m/s²]', error=True):+.1e}), "
                    f"{g('incline-yawed', 'mujoco rk4', 'acceleration [m/s²]', error=True):+.1e} with the elliptic one."))
        out.append(("pybullet", "**Friction depends on direction, even with the cone.** With enableConeFriction = 1 "
                    "the multibody box slides down the incline "
                    f"{g('incline-slide', 'pybullet', 'acceleration [m/s²]', error=True):+.1e} m/s² off the closed "
                    "form along its edges, but "
                    f"{g('incline-yawed', 'pybullet', 'acceleration [m/s²]', error=True):+.3f} m/s² off turned 45°. "
                    "Maximal-coordinates bodies ignore the setting (two friction directions per contact): "
                    f"{g('incline-slide', 'pybullet maximal', 'acceleration [m/s²]', error=True):+.3f} m/s² both ways, "
                    "and the box turns by "
                    f"{g('incline-slide', 'pybullet maximal', 'orientation vs best [rad]'):.2f} rad while it slides."))
    if "incline-stick" in results:
        out.append(("MuJoCo", f"**Soft friction creeps.** A box that static friction must hold on a 30° incline "
                    f"(μ = 0.7) creeps {g('incline-stick', 'mujoco rk4', 'drift at rest [m]') * 1e3:.2f} mm in "
                    "2 s (friction is regularised like the normal force)."))
    if "ball-drop" in results:
        out.append(("pybullet", "**Defaults that change restitution.** With its defaults (contactERP 0.08, "
                    "contactBreakingThreshold 0.02 m) the ball's second apex misses by "
                    f"{g('ball-drop', 'pybullet', 'bottom apex 2 [m]', error=True):+.3f} m and the third bounce "
                    + ("never happens" if math.isnan(g('ball-drop', 'pybullet', 'bottom apex 3 [m]')) else "is off")
                    + "; with contactBreakingThreshold 1e-4, contactERP 0 and erp 0 (\"pybullet exact-eps\") "
                    f"the apexes are within {max(abs(g('ball-drop', 'pybullet exact-eps', f'bottom apex {k} [m]', error=True)) for k in (1, 2, 3)):.1e} m. "
                    "Its restitution is the product of the two bodies' (each body gets √ε) and applies only above "
                    "restitutionVelocityThreshold (set to the reference's resting speed)."))
    if "box-flat-drop" in results:
        out.append(("pybullet", f"**Sequential impulses spin a flat landing.** A box landing flat on four corners "
                    f"turns by {g('box-flat-drop', 'pybullet', 'orientation vs best [rad]'):.3f} rad (multibody) "
                    "— contacts resolved one after another tip it, the failure the lecture's simultaneous impulse "
                    "avoids; MuJoCo's joint solve keeps it flat "
                    f"({sci(g('box-flat-drop', 'mujoco rk4', 'orientation vs best [rad]'))} rad)."))
    if "bullet-wall" in results:
        tunnel = [label for label in ("mujoco rk4", "pybullet") if g("bullet-wall", label, "tunnelled") == 1.0]
        out.append(("both", f"**Tunnelling.** A 1 cm ball at 100 m/s against a 1 cm wall at dt = 1e-2: "
                    + (", ".join(tunnel) + " let it pass through" if tunnel else "neither lets it pass")
                    + " (no continuous collision detection by default); the reference's time of impact finds "
                    "the hit at 5 ms."))
    if "cradle-gaps" in results:
        out.append(("both", "**Newton's cradle.** With 1 mm gaps and ε = 1 the last ball should leave at 1 m/s; "
                    f"it leaves {g('cradle-gaps', 'mujoco rk4', 'v ball5 [m/s]', error=True):+.3f} m/s off in "
                    f"MuJoCo (soft contacts overlap in time) and "
                    f"{g('cradle-gaps', 'pybullet', 'v ball5 [m/s]', error=True):+.3f} m/s in pybullet."))
    if "ball-drop" in results:
        out.append(("both", "**First-order time stepping.** MuJoCo's Euler and pybullet's semi-implicit Euler "
                    f"land {g('ball-drop', 'mujoco euler', 'impact 1 [s]', error=True) * 1e3:+.2f} ms off the "
                    "closed-form first impact (the free fall alone errs by ½ g dt t); MuJoCo's RK4 lands "
                    f"{sci(g('ball-drop', 'mujoco rk4', 'impact 1 [s]', error=True))} s off."))
    return out


RESTITUTIONS = (0.5, 0.8, 0.9, 1.0)
MAPPING_LABELS = ("mujoco rk4", "mujoco euler", "pybullet", "pybullet exact-eps")  # of compare.CONFIGURATIONS


def restitution_mapping(progress):
    """The ε each engine achieves for the scene's ε: ball-drop with ε = 0.5 … 1, 1.5 s (first bounce),
    measured as √(apex₁/h₀) — the rebound speed over the impact speed, from the ballistic apex."""
    from dataclasses import replace

    from .. import engines

    base = builtin.resolve("ball-drop").replace(duration=1.5)
    rows = []
    for eps in RESTITUTIONS:
        scene = base.replace(contact=replace(base.contact, restitution=eps))
        _, h0, _, _, _, _ = drop_geometry(scene)
        row = {"restitution": eps}
        for config in (c for c in compare.CONFIGURATIONS if c.label in MAPPING_LABELS):
            label, engine = config.label, config.engine
            progress(f"engine-contact: restitution {eps:g} {label}")
            traj = engines.run(scene, engine, **config.options)
            apex = compare.measure_drop(scene, traj)["bottom apex 1 [m]"]
            row[label] = math.sqrt(apex / h0) if apex == apex else float("nan")
            if engine == "mujoco" and "penetration" not in row:
                row["penetration"] = traj.meta["engine_contact"]["max_penetration"]
        rows.append(row)
    return rows


def section(progress, runner=None):
    names = SCENES or [n for n, _ in builtin.describe() if "contact" in builtin.resolve(n).effects]
    runner = runner or Runner(jobs=1)
    scenes = {name: builtin.resolve(name) for name in names}
    done = runner.map(compare.compare_task, [(scenes[name], ("mujoco", "pybullet"), None) for name in names],
                      progress=lambda k, n, task: progress(f"engine-contact: {task[0].name} ({k}/{n})"))
    results, figures = dict(zip(names, done)), []
    for name in names:
        scene = scenes[name]
        figures.append(Figure(f"engine-contact-{name}", comparison_figure(results[name], scene),
                              f"{name}: every configuration over time. Remake: `rigid compare {name} --out DIR`."))
    md = [
        "Every built-in scene with contact, in MuJoCo and pybullet through `validation.engines.run` with the "
        "translation of [engines.md](../engines.md), beside the reference's best (the exact flow where the scene "
        "allows it). The columns are each configuration's error on the scene's closed-form quantity "
        "(`validation.closed_forms`; an expected 0 shows the value itself), its largest COM distance and "
        "orientation angle from the reference's best, the change of T + V, the deepest penetration and the "
        "wall time. **≈** marks a configuration that only approximates the scene's contact law (every engine "
        "does: MuJoCo's contact is soft, pybullet's restitution depends on its thresholds); the reasons are in "
        "the trajectory's `meta[\"approximate\"]`. `rigid compare SCENE` prints the same table, "
        "`rigid compare --all --check-baseline` holds it against `validation/baselines/`."
        + (" The scenes ran side by side on several processes: their wall times share the machine."
           if runner.parallel else ""),
        "",
        "### What each engine gets wrong, and why",
        "",
    ]
    md += [f"- *{engine}*: {text}" for engine, text in findings(results)]
    mapping = restitution_mapping(progress)
    labels = list(MAPPING_LABELS)
    md += ["", "### How well each engine's restitution holds", "",
           "ball-drop with the scene's ε set to each value, dt = 1 ms; the achieved ε is √(apex₁/h₀), the rebound "
           "speed over the impact speed (from the ballistic apex, so the output sampling does not limit it). "
           "MuJoCo's ε is the solref mapping of `mujoco_adapter.damping_ratio` (the unilateral spring–damper's "
           "closed form, contact time 10 dt); pybullet's is √ε on each body with its default thresholds, and "
           "with contactBreakingThreshold 1e-4, contactERP = erp = 0 (exact-eps).", "",
           *md_table(["scene ε"] + [f"{label} ε" for label in labels] + ["MuJoCo rk4 penetration [mm]"],
                     [[f"{r['restitution']:g}"] + [f"{r[label]:.4f}" for label in labels]
                      + [f"{r['penetration'] * 1e3:.1f}"] for r in mapping]), ""]
    for name in names:
        result = results[name]
        headers, rows = compare.table_rows(result)
        against = ("closed form: " + ", ".join(f"{k} = {v:.6g}" for k, v in result["expected"].items())
                   if result["expected"] else f"no closed form: against {result['best']}")
        md += [f"### {name}", "", against, "", *md_table(headers, rows), "", f"{{figure:engine-contact-{name}}}", ""]
    md.append(f"Remake: {remake(KEY)}.")
    data = {"scenes": {n: compare.serialisable(r) for n, r in results.items()}, "restitution_mapping": mapping,
            "findings": [{"engine": e, "text": t} for e, t in findings(results)]}
    return Section(KEY, "Contact scenes in MuJoCo and pybullet", "\n".join(md), figures, data)
