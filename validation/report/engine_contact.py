"""Report section "engine-contact": every built-in contact scene in MuJoCo and pybullet, against closed forms.

What ``rigid compare SCENE`` prints, for each scene with contact: each engine configuration's error on the
scene's closed-form quantity, its distance from the reference's best, energy change and penetration (not its
wall time, one run beside other scenes' runs: ``timings_sentence`` says where the fair timings are), with a
plot and why the closed form is what it is (``why_closed_form``); and above them a list of what each engine
gets wrong and why, each item with its number from this run.

Remake: ``rigid report --only engine-contact`` (or one scene: ``rigid compare SCENE --out DIR``).
"""

from __future__ import annotations

import math

from .. import builtin, compare, plots
from ..closed_forms import drop_geometry
from ..engines.mujoco_adapter import CONTACT_STEPS
from ..plots import comparison_figure
from .common import Figure, Runner, Section, heading_anchor, md_table, remake, sci

KEY = "engine-contact"
TITLE = "Contact scenes in MuJoCo and pybullet"  # the heading; links use heading_anchor(TITLE)
SCENES = None  # the built-in scenes to run (None: every one with contact); the tests run a few

# What to look at in each scene's figure (its panels: the scene's own quantity, E(t) − E(0), |ω|), from the
# "Look for:" line of the scene's description, said for the figure. A scene missing here gets its description's
# "Look for:" line (``caption``).
LOOK_FOR = {
    "backspin-bounce": "the energy lost in the one bounce (slip work plus the (1 − ε²) of the normal part) and "
                       "how |ω| changes in it: the reference's spin jumps at the impact instant, the engines' over "
                       "their contact time",
    "ball-drop": "the apex heights after each impact (the restitution each engine achieves), the energy falling in "
                 "steps at the impacts only, and a clean rest on the plane once the bounces accumulate",
    "billiard-break": "the energy each configuration loses over the break and the cue ball's height staying on "
                      "the table, not the distance between the lines (the break is chaotic: runs part after the "
                      "first contacts)",
    "bouncing-ball-05": "the apexes falling by ε² = {eps2:.4g} per bounce, the energy falling in steps at the grey "
                        "impact times only, and the ball at rest after t∞ = t₁(1 + ε)/(1 − ε) = {t_inf:.4g} s (no "
                        "jitter, no sinking)",
    "bouncing-ball-09": "the apexes falling by ε² = {eps2:.4g} per bounce over the run, and where the engines' bounces "
                        "drift off the grey impact times of the reference",
    "box-corner-drop": "the first corner impact, the energy never rising between impacts, and |ω| after each impact "
                       "until the box rests on a face",
    "box-flat-drop": "|ω|: zero in the reference after every impact (the simultaneous impulse on four corners), "
                     "pybullet's sequential impulses spinning the box up",
    "box-resting": "the drift from the start on a log axis: the reference at round-off, the engines' soft or "
                   "iterative contact moving the box by micrometres or more; and E(t) − E(0), which should stay 0",
    "box-slide-stop": "the speed falling linearly to zero at the stop time v₀/(μ g) and staying zero, and the "
                      "energy lost to friction",
    "box-stack": "the top box's drift (log axis): the reference at round-off, which engines creep and which collapse "
                 "the stack (energy lost)",
    "box-tipping": "the height of the box while it pivots over its edge and falls, and the energy never rising",
    "box-pivot": "the height of the box while it pivots about its edge (the energy flat until the edge lets go at "
                 "the slip), then the slide, the landing on its side, and the energy never rising",
    "ball-over-edge": "the energy staying flat (no friction, no impact) while the ball slides round the edge and "
                      "flies off: any drift is the contact model's",
    "ball-incline-flat": "the speed rising in a straight line while the ball rolls down the slope ((5/7) g sin θ), "
                         "the drop at the landing to v' = v (5 cos θ + 2)/7, constant after it; and the energy "
                         "flat but for the one step at the landing (rolling does no work)",
    "box-off-slab": "the height flat while the box slides along the slab, then its fall over the end and its landing, and "
                    "the energy falling in a straight line while it slides (friction's work, μ m g v per second) and "
                    "never rising: no bounce off the slab's edge, no chatter of landings on the ground",
    "box-rocking": "the energy flat between landings and falling by the same fraction r² of what is above the rest "
                   "at each, never rising; the engines' soft or velocity-level contact rocking with other losses",
    "boxes-edge-on-edge": "the upper box's height and |ω| across the edge–edge impact (|ω| jumps at the impact "
                          "instant) and the energy lost in it (ε = {eps:g}: (1 − ε²) of the normal part)",
    "bullet-wall": "the speed at the impact (the grey tick): a configuration whose speed never changes let the ball "
                   "tunnel through the wall",
    "cradle-gaps": "the speed of ball 1 (the struck one) falling to zero at its impact, as an instant in the "
                   "reference, and the energy kept (ε = 1) while the impacts pass along the row",
    "cradle-touching": "the speed of ball 1 after the simultaneous impact (the reference's impacts in rounds are one "
                       "law of several: a difference is not an error) and the energy kept",
    "elastic-ball": "the centre's height at each apex staying at {apex_centre:.4g} m (the bottom's {h0:.4g} m above "
                    "the plane, the tables' \"bottom apex\", plus the radius {offset:g} m) and the energy staying "
                    "constant: a line that climbs gains energy at the impacts (MuJoCo's dips are samples inside its "
                    "soft contact, whose spring energy T + V leaves out)",
    "incline-slide": "the distance downhill growing as ½ a t² with a = g(sin θ − μ cos θ), the energy falling "
                     "by the friction work μ m g cos θ times that distance, and |ω|, which should stay 0",
    "incline-stick": "the drift from the start (log axis): static friction should hold the box, soft friction lets it "
                     "creep",
    "incline-yawed": "the distance downhill matching incline-slide's (the box turned 45° about the normal): a "
                     "direction-dependent friction slides at another rate (MuJoCo's pyramidal cone ahead of the rest)",
    "sphere-roll": "the speed falling while the sphere slips, then constant from the start of rolling, and the energy "
                   "lost in the slip, m v₀²/7",
}


# Why each scene's closed-form values (``compare.expected``, from ``validation.closed_forms``) are what the physics
# gives, in a sentence or two under the scene's "closed form:" line; its numbers the scene's own (``scene_facts``).
# A scene missing here gets the "Closed form:" part of its description (``why_closed_form``).
BALL_DROP_WHY = ("the ball falls from rest, its bottom h₀ = {h0:.4g} m above the plane, and lands at t₁ = √(2h₀/g); "
                 "each impact is on the one point below its centre and frictionless, so it only sends the ball back "
                 "up at ε = {eps:g} times its landing speed, without spin: each flight is the one before scaled by "
                 "ε, the bottom's apex after bounce k is h₀ ε^(2k), and impact k comes at t₁(1 + 2 Σ_(j<k) ε^j) "
                 "(`closed_forms.apex_heights`, `impact_times`)")
WHY_CLOSED_FORM = {
    "ball-drop": BALL_DROP_WHY,
    "bouncing-ball-05": BALL_DROP_WHY,
    "bouncing-ball-09": BALL_DROP_WHY,
    "elastic-ball": BALL_DROP_WHY,
    "box-flat-drop": "the box falls from rest without turning, its bottom h₀ = {h0:.4g} m above the plane, and "
                     "lands flat, its four bottom corners at once and at one speed. The simultaneous impact sends "
                     "each corner back up at ε = {eps:g} times that speed; a rigid box whose four bottom corners "
                     "rise alike does not tilt, and frictionless (vertical) impulses cannot turn it about the "
                     "vertical, so it leaves without spin, lands flat again, and bounces as a point mass would: the "
                     "bottom's apex after bounce k is h₀ ε^(2k), impact k at t₁(1 + 2 Σ_(j<k) ε^j) with "
                     "t₁ = √(2h₀/g) (`closed_forms.apex_heights`, `impact_times`)",
    "box-corner-drop": "the box falls from rest without turning until its lowest corner, r from the centre, "
                       "touches at t₁ = √(2 z/g) (z that corner's height) at V = g t₁; that impact is at one point "
                       "and frictionless, so its impulse along the normal n is the slide's "
                       "Δp = (1 + ε) V / w, w = 1/m + (r × n)ᵀ J⁻¹ (r × n), ε = {eps:g} "
                       "(`closed_forms.corner_impact`); the later landings, on several corners at once, are our "
                       "law's",
    "backspin-bounce": "the ball, released with its bottom h above the plane, no vertical speed, a forward v_x and backspin "
                       "ω_y, lands at V = √(2gh) "
                       "with its contact point slipping forwards at v_x − ω_y r, "
                       "faster than the impact's friction can stop ((7/2) μ (1 + ε) V, μ = {mu:g}), so it slips "
                       "through the whole impact: the normal impulse is (1 + ε) m V and friction's μ times that, "
                       "against the slip, which give v_x and ω_y after it (J_e = ⅖ m r², the ball's moment of "
                       "inertia about a diameter) and the apex (εV)²/(2g) (`closed_forms.backspin_closed`)",
    "billiard-break": "every ball–ball normal is horizontal (all centres at one height) and the frictionless table "
                      "pushes only vertically, so no horizontal impulse comes from outside: whatever the impact "
                      "law, the horizontal momentum cannot change (the break itself is chaotic: only such conserved "
                      "quantities compare)",
    "boxes-edge-on-edge": "in free space the only impulse is the one between the boxes, equal and opposite at the "
                          "one point where the edges cross, so the total momentum and the angular momentum about "
                          "any point cannot change, whatever that impulse is",
    "box-tipping": "while friction holds the edge the box turns about it as an inverted pendulum, and the edge's "
                   "force does no work, so energy gives the rate: ½ J_e θ̇² = m g ρ (cos φ₀ − cos(φ₀ + θ)), ρ the "
                   "centre's distance from the edge, φ₀ its angle from the vertical at rest, J_e the box's moment of "
                   "inertia about the edge (`closed_forms.pivot_closed`), taken at θ = {pivot_angle:g} rad, while it "
                   "still pivots",
    "box-pivot": "while friction holds the edge the box is a pendulum about it and the edge's force does no work: "
                 "J_e θ̈ = m g d sin(θ − α), J_e = m (w² + h²)/3 its moment of inertia about the edge, d = ½ √(w² + h²), "
                 "α = atan(w/h), solved independently to rtol 1e-13 (`persistent.box_tilt`) and taken at "
                 "{pivot_time:g} s, before the edge lets go; and the energy is conserved until then",
    "ball-over-edge": "on the circle about the edge the frictionless ball keeps its energy, "
                      "v² = v₀² + 2 g r (cos θ₀ − cos θ), and its normal force m g cos θ − m v²/r vanishes at "
                      "cos θ* = (v₀²/(g r) + 2 cos θ₀)/3; from there it flies on the parabola from that point and "
                      "velocity (`persistent.ball_centre`): the largest distance from that path is the error, and "
                      "with no friction and no impact the energy cannot change",
    "ball-incline-flat": "rolling without slipping, the contact point is still, so friction does no work: "
                         "m a = m g sin θ − f and ⅖ m r² a/r = f r give a = (5/7) g sin θ. The ball lands on the "
                         "ground when its centre is r above it, plastically (ε = 0) and sticking (it needs "
                         "{landing_friction:.2g} of the normal impulse, inside μ = {mu:g}); the slope's contact "
                         "leaves at once, so the ground's impulse acts alone at its contact point and keeps the "
                         "angular momentum about it: v' = v (5 cos θ + 2)/7, and it rolls on at v' "
                         "(`persistent.roll_closed`)",
    "box-off-slab": "sliding flat, the slab pushes up with m g and friction pulls back with μ m g, so "
                    "x = x₀ + v₀ t − ½ μ g t² exactly; friction acts at the bottom face, h/2 below the centre, and "
                    "its moment is balanced by the normal force's, whose centre of pressure lies μ h/2 = "
                    "{pressure_ahead:g} m ahead of the box's centre: it slides flat until that point reaches the "
                    "slab's end (`persistent.slab_closed`). Then it slides over the end's edge, the edge's force "
                    "found from holding the gap at g̈ = 0 (it stays positive: no lift-off), until its rear corner "
                    "reaches the edge, and flies to the ground: solved independently (DOP853 at rtol 1e-13, then "
                    "the parabola; `persistent.slab_tip`) for the first landing. With ε = 0 it comes to rest on a "
                    "face, its centre h/2 above the ground, and nothing in it can add energy",
    "box-rocking": "between landings the box is a pendulum about one bottom edge (energy conserved); each landing "
                   "is a plastic impact at the new edge only, which keeps the angular momentum about it, so "
                   "ω⁺ = r ω⁻, r = 1 − (3/2) sin²α, and the energy above the rest falls by r² per landing "
                   "(Housner 1963; `persistent.rocking_closed`, the landing times from independent 1-DOF solves)",
    "incline-slide": "on a plane tilted by θ = {theta:g}° the box slides (tan θ > μ = {mu:g}) under gravity's "
                     "m g sin θ down the slope and kinetic friction μ m g cos θ against it: "
                     "a = g (sin θ − μ cos θ) (`closed_forms.incline_acceleration`)",
    "incline-yawed": "incline-slide's incline (θ = {theta:g}°, μ = {mu:g}) turned about the vertical: Coulomb's "
                     "cone |f_t| ≤ μ f_n is round, so no direction of sliding is favoured and the box slides "
                     "straight down the turned slope at the same a = g (sin θ − μ cos θ)",
    "incline-stick": "on a plane tilted by θ = {theta:g}°, tan θ < μ = {mu:g}: the slope's pull m g sin θ is inside "
                     "the friction cone μ m g cos θ, so static friction holds the box and nothing moves (drift 0)",
    "box-resting": "the plane's contact forces carry the weight m g at rest and do no work, so nothing moves "
                   "(drift 0; how the four corners share the weight is not determined, and not measured)",
    "box-stack": "each contact carries the weight of everything above it and friction needs no force between flat "
                 "faces at rest, so no box moves (drift 0)",
    "box-slide-stop": "on flat ground kinetic friction μ m g (μ = {mu:g}) acts against the motion, a constant "
                      "deceleration μ g along a straight line, so the box stops after v₀²/(2 μ g); then static "
                      "friction needs no force, so it stays (final speed 0)",
    "sphere-roll": "friction at the contact point slows the slide and spins the ball up until v = ω r; it acts at "
                   "that point, and gravity and the normal force along the vertical through it, so no force has a "
                   "torque about it and the angular momentum about that point, m v₀ r, is kept: "
                   "m v r + (2/5) m r² v/r = m v₀ r gives the rolling speed 5 v₀/7, whatever μ is",
    "cradle-gaps": "with the gaps the impacts come one pair at a time, each between two equal masses with "
                   "ε = {eps:g}, which exchanges their velocities: the first ball's velocity passes down the row to "
                   "the last, the others end at rest",
    "cradle-touching": "these are our law's values, not a closed form: the balls touch, so the impact is "
                       "simultaneous and several laws fit it; the reference's impacts in rounds pass the velocity "
                       "along as the gaps do (the last ball at v₀), one complementarity solve over all contacts "
                       "would set several balls moving",
    "bullet-wall": "a frictionless head-on impact on a fixed wall reverses the velocity along the normal times "
                   "ε = {eps:g}, v⁺ = −ε v⁻, and a rigid ball cannot pass through the wall (tunnelled 0)",
}


def scene_facts(scene):
    """The scene's own numbers a LOOK_FOR or WHY_CLOSED_FORM entry quotes ({eps}, {eps2}; {mu} with friction;
    {theta} on a tilted plane; {pivot_angle}, {pivot_time}; for a drop {h0}, {offset}, {apex_centre}, {t_inf}; for the
    ball from the incline onto the flat {landing_friction}, the tangential over the normal impulse its landing needs;
    for the box off the slab {pressure_ahead}, how far ahead of its centre the slab's centre of pressure lies, m), computed from
    the scene, never typed in: ε, ε², μ, the plane's tilt θ (degrees), the angle box-tipping's rate is taken at
    (``compare.PIVOT_ANGLE``, rad), the bottom's drop height h₀ and its depth below the centre (m), the centre's
    apex at ε = 1 (plane + offset + h₀, m) and the time the bounces accumulate, t∞ = t₁(1 + ε)/(1 − ε) with
    t₁ = √(2h₀/g) (s)."""
    facts = {"eps": float(scene.contact.restitution), "eps2": float(scene.contact.restitution) ** 2,
             "pivot_angle": compare.PIVOT_ANGLE, "pivot_time": compare.PIVOT_TIME}
    if scene.contact.friction is not None:
        facts["mu"] = float(scene.contact.friction)
    plane = next((b for b in scene.bodies if b.shape == "plane"), None)
    if plane is not None and "gravity" in scene.effects and not math.isclose(abs(float(plane.normal[2])), 1.0):
        facts["theta"] = math.degrees(math.acos(abs(float(plane.normal[2])) / math.hypot(*map(float, plane.normal))))
    if compare.CLOSED_FORMS.get(scene.name) == "incline-to-flat":
        from ..persistent import roll_closed, roll_of

        facts["landing_friction"] = float(roll_closed(*roll_of(scene))["friction_ratio"])
    if compare.CLOSED_FORMS.get(scene.name) == "off-slab":
        from ..persistent import slab_of

        _, _, mu, _, _, h, _, _ = slab_of(scene)
        facts["pressure_ahead"] = 0.5 * mu * h
    if compare.CLOSED_FORMS.get(scene.name) == "drop":
        _, h0, g, eps, offset, plane_z = drop_geometry(scene)
        t1 = math.sqrt(2.0 * h0 / g)
        facts.update(h0=h0, offset=offset, apex_centre=plane_z + offset + h0,
                     t_inf=t1 * (1.0 + eps) / (1.0 - eps) if eps < 1.0 else float("inf"))
    return facts


def why_closed_form(scene):
    """Why the scene's closed-form values are what the physics gives, in a sentence or two: WHY_CLOSED_FORM's entry
    with the scene's numbers (``scene_facts``), else the "Closed form:" part of its description (up to its "Look
    for:"), else "" (a scene without a closed form)."""
    why = WHY_CLOSED_FORM.get(scene.name)
    if why is not None:
        return "Why: " + why.format(**scene_facts(scene)) + "."
    d = " ".join((scene.description or "").split())
    if "Closed form" not in d:
        return ""
    why = d[d.find("Closed form"):]
    return "Why: " + why[: why.find("Look for:")].strip() if "Look for:" in why else "Why: " + why


def _value(v, digits=4):
    return "not found" if v != v else f"{v:.{digits}g}"


# The quantities ``compare`` reads from ballistic flights (``compare._flights``: v_z falling by exactly g Δt between
# samples): an apex, an impact time extrapolated from the last free sample, an impulse between two flights, the
# velocities after a bounce.
FLIGHT_MEASURED = ("bottom apex", "impact", "impulse", "v_x after", "omega_y after")
DAMPED = "not measurable: the flight is damped, not ballistic"


def damped(row):
    """Does the row's configuration damp the motion in flight (a linear or angular damping above 0 among the
    settings it ran with: pybullet's defaults, 0.04)? Then no flight is ballistic, and nothing FLIGHT_MEASURED
    can be read from it."""
    for name, value in (row.get("settings") or {}).items():
        if name.endswith("Damping"):
            try:
                if float(value) > 0.0:
                    return True
            except (TypeError, ValueError):
                continue
    return False


def not_found(row, metric, expected):
    """Why ``metric`` has no value in ``row`` (NaN, or None once serialised), and what that scores:
    (words, miss), miss None where the quantity is not measurable rather than missed.

    * damped flight (``damped``): the body lands and bounces, but no flight is ballistic: not measurable;
    * an apex without damping: no flight rose clear of the plane by compare.FLIGHT_GAP, so the apex is below it:
      a miss of at least (expected − gap)/expected;
    * a later impact without damping: no rebound came before it, so it never came: a 100 % miss;
    * anything else (the first impact, an impulse or the velocities after a bounce with no free flight on either
      side to read them from): not measurable."""
    if damped(row) and metric.startswith(FLIGHT_MEASURED):
        return DAMPED, None
    gap = compare.FLIGHT_GAP
    if metric.startswith("bottom apex"):
        return (f"no rebound clear of the plane by {gap * 1e3:g} mm",
                max(abs(expected) - gap, 0.0) / abs(expected) if expected else 1.0)
    if metric.startswith("impact") and not metric.startswith("impact 1 "):
        return "never came: no rebound before it", 1.0
    if metric.startswith("impact"):
        return "not measurable: no free fall before it to read it from", None
    return "not measurable: no free flight after the contact to read it from", None


def missing_line(result):
    """What each "—" of an engine row in the scene's table means (``not_found``), one clause per reason:
    "" if every engine row has every closed-form quantity."""
    reasons = {}
    for row in result["rows"]:
        if row["engine"] == "reference":
            continue
        for metric, exp in result["expected"].items():
            v = row["metrics"].get(metric)
            if v is None or v != v:
                words, _ = not_found(row, metric, exp)
                reasons.setdefault(words, {}).setdefault(row["label"], []).append(metric.split(" [")[0])
    if not reasons:
        return ""
    return "— in an engine row: " + "; ".join(
        f"{words}: " + ", ".join(f"{label} ({', '.join(metrics)})" for label, metrics in rows.items())
        for words, rows in reasons.items()) + "."


def _unmeasured_clause(unmeasured):
    """" (not measurable in A: why; in B: why)" from {words: [labels]} (``not_found``'s words), or ""."""
    if not unmeasured:
        return ""
    return " (not measurable in " + "; in ".join(
        f"{', '.join(labels)}: {words.removeprefix('not measurable: ')}" for words, labels in unmeasured.items()) + ")"


def in_numbers(result, scene):
    """What the figure's lines come to in this run, from its rows (the table's numbers): the closed-form (or our
    law's) quantity the engines miss most, with the closest and the farthest configuration; E(t) − E(0) at the
    end, the reference's and the engines' range; and for contact the largest |ω| of the first moving body, where
    its panel is drawn. "" without engine rows."""
    import numpy as np

    from ..compare import _moving

    engines = [r for r in result["rows"] if r["engine"] != "reference"]
    if not engines:
        return ""
    ref = result["rows"][0]
    kinds = result.get("kinds", {})
    said = []

    def value(row, metric):  # NaN (or None, once serialised): the quantity was not found
        v = row["metrics"].get(metric)
        return float("nan") if v is None else v

    def miss(row, metric, exp):  # as the table of worst failures counts it (``not_found`` where there is no value)
        v = value(row, metric)
        if v != v:
            words, m = not_found(row, metric, exp)
            return m, words
        return abs(v - exp) / _scale(scene, metric, exp), _value(v)

    misses, unmeasured = {}, {}
    for metric, exp in result["expected"].items():
        if kinds.get(metric, compare.CLOSED) == compare.CHAOTIC:
            continue
        for r in engines:
            if metric not in r["metrics"]:
                continue
            m, said_value = miss(r, metric, exp)
            if m is None:
                unmeasured.setdefault(metric, {}).setdefault(said_value, []).append(r["label"])
            else:
                misses.setdefault(metric, []).append((m, said_value, r["label"]))
    misses = {metric: sorted(m) for metric, m in misses.items()}
    if misses:
        metric = max(misses, key=lambda k: misses[k][-1][0])  # the quantity the engines miss most
        kind = "closed form" if kinds.get(metric, compare.CLOSED) == compare.CLOSED else "our law"
        (_, best, best_label), (_, worst, worst_label) = misses[metric][0], misses[metric][-1]
        said.append(f"{metric.split(' [')[0]}: {kind} {_value(result['expected'][metric])}, the reference "
                    f"{_value(value(ref, metric))}, closest {best_label} {best}, farthest {worst_label} {worst}"
                    + _unmeasured_clause(unmeasured.get(metric)))
    energy = sorted((r["metrics"]["energy change [J]"], r["label"]) for r in engines)
    (low, low_label), (high, high_label) = energy[0], energy[-1]
    said.append(f"E − E(0) at the end (closed form {result.get('energy', '≤ 0')} J): the reference "
                f"{ref['metrics']['energy change [J]']:+.3g} J, "
                + (f"every engine {low:+.3g} J" if f"{low:+.3g}" == f"{high:+.3g}" else
                   f"the engines from {low:+.3g} J ({low_label}) to {high:+.3g} J ({high_label})"))
    if "contact" in scene.effects and all("traj" in r for r in result["rows"]):
        i = _moving(scene)[0]
        spin = {r["label"]: float(np.nanmax(np.linalg.norm(r["traj"].omega()[:, i], axis=-1)))
                for r in result["rows"]}
        top = max((label for label in spin if label != ref["label"]), key=spin.get)
        if max(spin.values()) > plots.EMPTY_PANEL:
            said.append(f"the largest |ω|: the reference {spin[ref['label']]:.3g} rad/s, {top} {spin[top]:.3g} rad/s")
    return "In this run — " + "; ".join(said) + "."


def caption(scene, result=None):
    """The figure's caption: what to look at (LOOK_FOR, its numbers the scene's: ``scene_facts``), what the lines
    come to in this run (``in_numbers``), the span it shows (the whole run, or the first panel's window:
    ``plots.window``), the lone dots it draws (``plots.lone_samples``: what they are), and how to remake it."""
    look = LOOK_FOR.get(scene.name)
    if look is None:
        d = " ".join((scene.description or "").split())
        look = d[d.find("Look for:") + len("Look for:"):].strip().rstrip(".") if "Look for:" in d else \
            "each configuration against the reference"
    else:
        look = look.format(**scene_facts(scene))
    span = plots.window(result, scene) if result is not None else None
    where = (f"The whole run, t = 0 … {scene.duration:g} s" if span is None else
             f"The first panel shows t = {span[0]:.4g} … {span[1]:.4g} s only, the last {span[2]} of the reference's "
             f"{span[3]} impacts (the whole run's bounces would fill it solid), the other panels the whole run, "
             f"t = 0 … {scene.duration:g} s")
    lone = plots.lone_samples(result, scene) if result is not None else {}
    engines = [label for label in lone if not label.startswith("reference")]
    dots = ""
    if lone:  # what the dots are is said once, in the section's intro (HOW_TO_READ)
        dots = " Dots on the energy lines are lone samples (see the section's intro): " + "; ".join(
            [f"{', '.join(engines)} while the engine's soft contact lasts"] * bool(engines)
            + ["the reference where the bounces accumulate"] * any(label.startswith("reference") for label in lone)
        ) + "."
    numbers = in_numbers(result, scene) if result is not None else ""
    return (f"{scene.name}: look at {look}. " + (numbers + " " if numbers else "") + f"{where}.{dots} "
            f"Remake: `rigid compare {scene.name} --out DIR`.")


# How to read every scene's figure and table, said once above them (the captions and tables refer back to it).
HOW_TO_READ = (
    "**How to read each scene below.** Its figure draws the reference solid and the engines dashed, each "
    "configuration in its colour of every figure; velocities, energy and |ω| break at each impact (an instant). "
    "Dots on the energy lines are lone samples, with an impact on either side (a line needs two): an engine's are "
    "samples taken while its soft contact lasts (it spans several steps; on ball-drop every such sample has the "
    "ball's bottom below the plane, as tests/test_plots.py checks), where T + V leaves out the energy the contact "
    "stores, so E dips; the reference's are samples between impacts less than one output interval apart, where "
    "the bounces accumulate. In the tables, {notes}; a \"—\" in an engine row is a quantity the run does not "
    "give, and the line under the table says why (a damped flight is no ballistic one to read an apex or an "
    "impact time from; no rebound clear of the plane leaves no apex).")


VS_BEST = ("COM vs best [m]", "orientation vs best [rad]")


def best_is_a_run(result):
    """Is the scene's reference best a time-stepped run that ``compare`` counts as the closed-form motion
    (``compare.OWN_BEST_IS_CLOSED_FORM``: sphere-roll's rk4), rather than the exact flow? Then its "vs best"
    columns are closed-form distances only through that run."""
    kinds = result.get("kinds", {})
    return (result.get("contact", True) and result.get("best") != "reference exact"
            and any(kinds.get(m) == compare.CLOSED for m in VS_BEST))


def scene_reference_lines(result):
    """``compare.reference_lines`` for the section: without the metric notes (said once in the intro,
    HOW_TO_READ), and where the best is a run counted as the closed form (``best_is_a_run``) saying so, with how
    far that run is from the closed-form quantities."""
    notes = set(compare.METRIC_NOTES.values())
    lines = [line for line in compare.reference_lines(result) if line not in notes]
    if best_is_a_run(result) and lines:
        ref = result["rows"][0]
        off = max((abs(v) for v in (ref.get("errors") or {}).values() if v is not None and v == v), default=None)
        lines[-1] += (", which `compare` counts as the closed-form motion (`OWN_BEST_IS_CLOSED_FORM`: the exact flow "
                      "refuses this scene, and rk4 integrates the slip's constant forces exactly"
                      + (f", {sci(off)} off the closed-form quantity here" if off is not None else "")
                      + f"), so those columns are tagged [closed form, via {result['best']}]")
    return lines


def retagged(headers, rows, result):
    """The table's (headers, rows) with the "vs best" columns tagged [closed form, via reference rk4] where the
    best is a run counted as the closed form (``best_is_a_run``), not the closed-form motion itself."""
    if not best_is_a_run(result):
        return headers, rows
    tag = f"[{compare.KIND_TAGS[compare.CLOSED]}]"
    via = f"[{compare.KIND_TAGS[compare.CLOSED]}, via {result['best']}]"
    return [h.replace(tag, via) if h.startswith(VS_BEST) else h for h in headers], rows


def _row(results, scene, label):
    result = results[scene]
    return next((r for r in result["rows"] if r["label"] == label), None)


def _metric(results, scene, label, metric, error=False):
    row = _row(results, scene, label)
    if row is None:
        return float("nan")
    return (row["errors"] if error else row["metrics"]).get(metric, float("nan"))


def _kind(results, scene, metric):
    return results[scene].get("kinds", {}).get(metric, compare.CLOSED)


def findings(results, steps=None, damping=None):
    """What each engine gets wrong and why, from this run's results: [(engine, finding with its numbers, quotes)],
    quotes = [(scene, configuration, metric, reference kind)] of every number the finding quotes — so that a
    finding that calls an engine "off" can be checked to quote closed forms only. ``steps``: ``step_limit``'s
    rows (the mapping's error at a 2 ms contact, by dt); ``damping``: ``damping_check``'s apexes."""
    out, quoted = [], []

    def g(scene, label, metric, error=False):
        quoted.append((scene, label, metric, _kind(results, scene, metric)))
        return _metric(results, scene, label, metric, error=error)

    def add(engine, text):
        out.append((engine, text, list(quoted)))
        quoted.clear()

    def never(scene, label, metric):
        return math.isnan(g(scene, label, metric))

    if "ball-drop" in results:
        h0 = 0.9
        eps_mj = math.sqrt(g("ball-drop", "mujoco rk4", "bottom apex 1 [m]") / h0)
        add("MuJoCo", f"**No restitution coefficient.** Its contact is a spring–damper; ε = 0.8 mapped "
            f"to solref through the unilateral spring–damper's closed form (the tuned rows: contact time "
            f"{CONTACT_STEPS} dt = {CONTACT_STEPS * results['ball-drop']['dt'] * 1e3:g} ms here, "
            f"solimp 0.99) rebounds with ε = {eps_mj:.4f} (ball-drop, RK4, first apex), and the ball sinks "
            f"{g('ball-drop', 'mujoco rk4', 'penetration [m]') * 1e3:.1f} mm into the plane on impact. "
            "The rest of the mapping error comes from finding contacts at step starts only: with the contact "
            f"time held at τ = {STEP_LIMIT_TAU * 1e3:g} ms, ε = {STEP_LIMIT_EPS:g} (RK4) gives "
            + (", ".join(f"{r['restitution']:.4g} at dt = {r['dt']:g} s" for r in steps) + " (this run"
               if steps else "0.512 at dt = 1e-4 s, 0.4997 at 2.5e-5 s (measured")
            + "; tests/test_engines_contact.py holds the same).")
        if _row(results, "ball-drop", "mujoco defaults") is not None:
            add("MuJoCo", "**Out of the box, nothing bounces.** With MuJoCo's own solref (0.02 s, damping ratio 1: "
                "critically damped whatever the scene's ε), solimp (0.9, 0.95) and Euler (\"mujoco defaults\") the "
                "ball of ball-drop "
                + ("shows no free flight after its first impact (no bounce clear of the plane; its largest "
                   f"distance from the exact motion is {g('ball-drop', 'mujoco defaults', 'COM vs best [m]'):.3f} m, "
                   "the height of the first apex)" if never("ball-drop", "mujoco defaults", "bottom apex 1 [m]") else
                   f"rebounds to {g('ball-drop', 'mujoco defaults', 'bottom apex 1 [m]'):.3f} m")
                + f" and sinks {g('ball-drop', 'mujoco defaults', 'penetration [m]') * 1e3:.1f} mm: the restitution "
                "mapping of the tuned rows is what makes MuJoCo bounce at all.")
    if "box-resting" in results:
        defaults = _row(results, "box-resting", "mujoco defaults") is not None
        add("MuJoCo", "**Soft contact at rest.** A box resting on the plane moves (it sinks into the soft contact) "
            f"up to {g('box-resting', 'mujoco rk4', 'drift at rest [m]'):.2e} m from where it started (mujoco rk4) "
            f"and {g('box-resting', 'mujoco euler', 'drift at rest [m]'):.2e} m (mujoco euler) over 10 s with the "
            "tuned solimp 0.99"
            + (f", {g('box-resting', 'mujoco defaults', 'drift at rest [m]'):.2e} m with MuJoCo's defaults"
               if defaults else "")
            + " (the drift column); its deepest contact is "
            f"{g('box-resting', 'mujoco rk4', 'penetration [m]'):.2e} m and "
            f"{g('box-resting', 'mujoco euler', 'penetration [m]'):.2e} m into the plane"
            + (f", {g('box-resting', 'mujoco defaults', 'penetration [m]'):.2e} m" if defaults else "")
            + " (the penetration column, MuJoCo's deepest contact distance, which need not be the centre's drift)"
            "; the reference's resting contact holds it to round-off.")
    if "box-slide-stop" in results:
        add("MuJoCo", f"**The pyramidal cone depends on direction.** A box launched along (2.4, 1, 0) "
            f"stops {g('box-slide-stop', 'mujoco rk4 pyramidal', 'stopping distance [m]', error=True):+.3f}"
            f" m off the closed form with MuJoCo's default pyramidal cone (RK4, the rest tuned), "
            f"{g('box-slide-stop', 'mujoco rk4', 'stopping distance [m]', error=True):+.4f} m with the "
            "elliptic one (the tuned rows' choice)"
            + (f", {g('box-slide-stop', 'mujoco defaults', 'stopping distance [m]', error=True):+.3f} m with every "
               "setting MuJoCo's own" if _row(results, "box-slide-stop", "mujoco defaults") else "") + ".")
    if "incline-yawed" in results and "incline-slide" in results:
        add("MuJoCo", "**The pyramid on a yawed incline.** The same box on the same incline, turned 45° about "
            "the normal, slides "
            f"{g('incline-yawed', 'mujoco rk4 pyramidal', 'acceleration [m/s²]', error=True):+.3f} m/s² off "
            "g(sin θ − μ cos θ) with the pyramidal cone (along its edges: "
            f"{g('incline-slide', 'mujoco rk4 pyramidal', 'acceleration [m/s²]', error=True):+.1e}), "
            f"{g('incline-yawed', 'mujoco rk4', 'acceleration [m/s²]', error=True):+.1e} with the elliptic one.")
        add("pybullet", "**Friction depends on direction, even with the cone.** With enableConeFriction = 1 "
            "the multibody box slides down the incline "
            f"{g('incline-slide', 'pybullet', 'acceleration [m/s²]', error=True):+.1e} m/s² off the closed "
            "form along its edges, but "
            f"{g('incline-yawed', 'pybullet', 'acceleration [m/s²]', error=True):+.3f} m/s² off turned 45°. "
            "Maximal-coordinates bodies ignore the setting (two friction directions per contact): "
            f"{g('incline-slide', 'pybullet maximal', 'acceleration [m/s²]', error=True):+.3f} m/s² both ways, "
            "and the box turns by "
            f"{g('incline-slide', 'pybullet maximal', 'orientation vs best [rad]'):.2f} rad while it slides "
            "(straight down in the closed form).")
    if "incline-stick" in results:
        add("MuJoCo", f"**Soft friction creeps.** A box that static friction must hold on a 30° incline "
            f"(μ = 0.7) creeps {g('incline-stick', 'mujoco rk4', 'drift at rest [m]') * 1e3:.2f} mm in "
            "2 s (friction is regularised like the normal force).")
    if "ball-drop" in results:
        add("pybullet", "**What its contact defaults do to restitution.** With pybullet's own contactERP 0.08 and "
            "contactBreakingThreshold 0.02 m (kept in the row \"pybullet\", which is tuned otherwise: "
            "restitutionVelocityThreshold at the reference's resting speed, damping 0, no velocity clamp, no "
            "sleeping) the ball's second apex misses by "
            f"{g('ball-drop', 'pybullet', 'bottom apex 2 [m]', error=True):+.3f} m and the third bounce "
            + ("never happens" if never('ball-drop', 'pybullet', 'bottom apex 3 [m]') else "is off")
            + "; with contactBreakingThreshold 1e-4, contactERP 0 and erp 0 (\"pybullet exact-eps\") "
            f"the apexes are within {max(abs(g('ball-drop', 'pybullet exact-eps', f'bottom apex {k} [m]', error=True)) for k in (1, 2, 3)):.1e} m. "
            "Its restitution is the product of the two bodies' (each body gets √ε) and applies only above "
            "restitutionVelocityThreshold."
            + (" Out of the box (\"pybullet defaults\": threshold 0.2 m/s, damping 0.04, the 100 m/s clamp, "
               "sleeping allowed) the ball "
               + ("hardly bounces: its largest distance from the exact motion is "
                  f"{g('ball-drop', 'pybullet defaults', 'COM vs best [m]'):.3f} m, about the first apex height, and "
                  "with the damping no flight is ballistic, so its table shows no apex or impact time"
                  if never('ball-drop', 'pybullet defaults', 'bottom apex 1 [m]')
                  else f"misses the first apex by {g('ball-drop', 'pybullet defaults', 'bottom apex 1 [m]', error=True):+.3f} m")
               + (f". What kills the bounce is the default damping {damping['damping']:g}: with every other "
                  "default kept, the ball's centre rises after the first impact to "
                  f"{damping['with']:.3f} m with it and to {damping['without']:.3f} m with the damping alone set "
                  f"to 0 (closed form: {damping['closed_form']:.3f} m; this run)." if damping else
                  " (measured: without the default damping 0.04 it bounces).")
               if _row(results, "ball-drop", "pybullet defaults") else ""))
    if "box-stack" in results and "elastic-ball" in results and _row(results, "box-stack", "pybullet exact-eps"):
        collapses = g("box-stack", "pybullet exact-eps", "drift at rest [m]") > STACK_COLLAPSE
        add("pybullet", "**The exact-restitution settings break other scenes.** The same \"pybullet exact-eps\" "
            "(no speculative margin, no push-out) " + ("lets box-stack collapse" if collapses else "holds box-stack")
            + ": the boxes, which should stay at rest, "
            f"drift {g('box-stack', 'pybullet exact-eps', 'drift at rest [m]'):.2f} m and the stack loses "
            f"{-g('box-stack', 'pybullet exact-eps', 'energy change [J]'):.1f} J; on the elastic ball it gains "
            f"{g('elastic-ball', 'pybullet exact-eps', 'energy change [J]'):+.1f} J over the run (energy must "
            "stay constant). Its better restitution costs resting contact: no one configuration of pybullet "
            "passes every scene (the table of worst failures below).")
    if "box-flat-drop" in results:
        add("pybullet", f"**Sequential impulses spin a flat landing.** A box landing flat on four corners "
            f"turns by {g('box-flat-drop', 'pybullet', 'orientation vs best [rad]'):.3f} rad (multibody) "
            "— contacts resolved one after another tip it, the failure the lecture's simultaneous impulse "
            "avoids (by symmetry the closed form stays flat); MuJoCo's joint solve keeps it flat "
            f"({sci(g('box-flat-drop', 'mujoco rk4', 'orientation vs best [rad]'))} rad).")
    if "bullet-wall" in results:
        add("both", tunnelling_finding(results["bullet-wall"], g))
    if "cradle-gaps" in results:
        add("both", "**Newton's cradle.** With 1 mm gaps and ε = 1 the impacts come one pair at a time and the "
            "last ball should leave at 1 m/s (closed form); "
            f"it leaves {g('cradle-gaps', 'mujoco rk4', 'v ball5 [m/s]', error=True):+.3f} m/s off in "
            f"MuJoCo (soft contacts overlap in time) and "
            f"{g('cradle-gaps', 'pybullet', 'v ball5 [m/s]', error=True):+.3f} m/s in pybullet.")
    if "cradle-touching" in results:
        add("both", "**The touching cradle has no unique answer.** When the balls touch, the impact is "
            "simultaneous and its outcome depends on the law: the reference's impacts in rounds send the last "
            "ball away at 1 m/s, one law of several. Its table shows each engine's velocities beside that law's "
            f"(mujoco rk4's last ball: {g('cradle-touching', 'mujoco rk4', 'v ball5 [m/s]'):.3f} m/s, pybullet's "
            f"{g('cradle-touching', 'pybullet', 'v ball5 [m/s]'):.3f} m/s), differences, not errors.")
    if "billiard-break" in results:
        key = "horizontal momentum change [N s]"
        change = {r["label"]: g("billiard-break", r["label"], key) for r in results["billiard-break"]["rows"]}
        kept = [v for v in change.values() if v <= MOMENTUM_KEPT]
        lost = {label: v for label, v in change.items() if v > MOMENTUM_KEPT}
        add("both", "**The billiard break is chaotic.** Its distances from the reference's run (mujoco rk4 "
            f"{g('billiard-break', 'mujoco rk4', 'COM vs best [m]'):.2f} m) say nothing about correctness; only "
            "statistics and conserved quantities compare: "
            + (f"{len(kept)} of the {len(change)} rows (the reference's included) conserve the horizontal momentum to "
               f"{sci(max(kept))} N s" if kept else "no configuration conserves the horizontal momentum")
            + ("; " + ", ".join(f"{label} changes it by {v:.2g} N s" for label, v in lost.items())
               + " (pybullet's default damping 0.04 takes momentum)" * any("pybullet defaults" == k for k in lost)
               if lost else "") + ".")
    if "ball-drop" in results:
        add("both", "**First-order time stepping, before any contact.** The first impact time is the free fall "
            "from the release: it tests the integrator, not the contact. MuJoCo's Euler and pybullet's "
            f"semi-implicit Euler land {g('ball-drop', 'mujoco euler', 'impact 1 [s]', error=True) * 1e3:+.2f} ms "
            "off its closed form (the free fall alone errs by ½ g dt t); MuJoCo's RK4 lands "
            f"{sci(g('ball-drop', 'mujoco rk4', 'impact 1 [s]', error=True))} s off — and then sinks "
            f"{g('ball-drop', 'mujoco rk4', 'penetration [m]') * 1e3:.1f} mm into the plane: what the contact "
            "does shows in the apexes and the penetration.")
    return out


def tunnelling(result):
    """(the engine configurations whose "tunnelled" is 1, those whose is 0) in bullet-wall's table ``result``, in
    its row order: the rows the tunnelling finding names."""
    engine_rows = [r for r in result["rows"] if r["engine"] != "reference"]
    through = [r["label"] for r in engine_rows if r["metrics"].get("tunnelled") == 1.0]
    held = [r["label"] for r in engine_rows if r["metrics"].get("tunnelled") == 0.0]
    return through, held


def tunnelling_finding(result, g=None):
    """The tunnelling finding, from bullet-wall's own table: it names exactly the configurations that let the
    ball pass (``tunnelling``), those that stop it, and when the reference finds the hit (its first contact
    event, if the rows carry their trajectories). ``g``: ``findings``' quoting reader (each number quoted)."""
    through, held = tunnelling(result)
    if g is not None:  # the finding quotes every row's verdict
        for label in through + held:
            g("bullet-wall", label, "tunnelled")
    n = len(through) + len(held)
    dt = result.get("dt")
    said = (f"every engine configuration, all {n} ({', '.join(through)}), lets it pass through" if through and not held
            else f"{len(through)} of the {n} engine configurations ({', '.join(through)}) let it pass through, "
                 f"{', '.join(held)} stop{'s' * (len(held) == 1)} it" if through
            else f"none of the {n} engine configurations lets it pass")
    ref = next((r for r in result["rows"] if r["engine"] == "reference"), None)
    events = getattr(ref.get("traj"), "events", None) if ref is not None else None
    hit = next((e.time for e in events or () if getattr(e, "classification", "colliding") == "colliding"), None)
    return ("**Tunnelling.** A 1 cm ball at 100 m/s against a 1 cm wall"
            + (f" at dt = {dt:g} s" if dt else "") + f": {said} (no continuous collision detection by default, "
            "the step jumps the wall); the reference's time of impact finds the hit"
            + (f" at {hit * 1e3:.3g} ms." if hit is not None else "."))


MOMENTUM_KEPT = 1e-9  # N s: conserved (round-off over the break's impacts is ~1e-16 N s)
STACK_COLLAPSE = 0.05  # m: a drift of a quarter of the stack's 0.2 m boxes is a collapse, not a creep


def _size(scene):
    """The smallest dimension of the scene's moving bodies, m (a box's shortest side, a sphere's diameter)."""
    sizes = []
    for b in scene.bodies:
        if b.static:
            continue
        if b.shape == "box":
            sizes.append(float(min(b.size)))
        elif b.shape == "sphere":
            sizes.append(2.0 * float(b.radius))
        elif b.shape == "convex":
            import numpy as np

            v = np.asarray(b.vertices, dtype=float)
            sizes.append(float(np.min(v.max(axis=0) - v.min(axis=0))))
    return min(sizes) if sizes else 1.0


def _scale(scene, metric, expected):
    """What a closed-form quantity's miss is measured in: |expected| if it is not 0, else the scale of the
    scene (the smallest body for a drift, the fastest initial speed for a velocity, Σ m|v₀| for a momentum)."""
    import numpy as np

    if expected:
        return abs(expected)
    moving = [b for b in scene.bodies if not b.static]
    if metric.startswith("drift"):
        return _size(scene)
    if metric.startswith(("v ", "final speed")):
        return max(float(np.linalg.norm(b.velocity)) for b in moving) or 1.0
    if "angular momentum" in metric:
        return sum(float(np.linalg.norm(np.cross(b.position, b.mass * np.asarray(b.velocity)))) for b in moving) \
            + sum(float(np.linalg.norm(b.angular_velocity)) * float(np.max(np.linalg.eigvalsh(b.J0)))
                  for b in moving) or 1.0
    if "momentum" in metric:
        return sum(b.mass * float(np.linalg.norm(b.velocity)) for b in moving) or 1.0
    return 1.0


WORST = 3  # misses listed per configuration, each in another scene (tunnelling alone would hide the rest)


def _reach(result, scene):
    """m: what a COM distance from the best run is measured against: the farthest any moving body of the best run
    gets from where it started (its rows' "traj"), at least the smallest body's size (``_size``; all there is
    without the trajectory)."""
    import numpy as np

    from ..compare import _moving

    size = _size(scene)
    traj = result["rows"][0].get("traj") if result["rows"] else None
    if traj is None:
        return size
    ids = _moving(scene)
    reach = float(np.nanmax(np.linalg.norm(traj.x[:, ids] - traj.x[:1, ids], axis=-1)))
    return max(reach, size)


def _energy_scale(result, scene):
    """J: what an energy change is measured against: the largest kinetic energy of the best run (its rows'
    "traj"; without it the initial one), at least Σ m |g| × the smallest body's size (a body at rest), else 1."""
    import numpy as np

    from ..compare import _g, _moving

    moving = [scene.bodies[i] for i in _moving(scene)]
    floor = sum(float(b.mass) for b in moving) * _g(scene) * _size(scene)
    traj = result["rows"][0].get("traj") if result["rows"] else None
    if traj is not None:
        T = float(np.nanmax(np.nansum(traj.kinetic_energy()[:, _moving(scene)], axis=1)))
    else:
        T = sum(0.5 * float(b.mass) * float(np.dot(b.velocity, b.velocity)) for b in moving)
    return max(T, floor) or 1.0


def scored_columns(result, scene):
    """{metric: (expected, scale, what the scale is)} of every column of the scene's table tagged [closed form]
    (``result["kinds"]``), as the table of worst failures scores them: a closed-form quantity against |expected|
    (or, where that is 0, the scene's scale: ``_scale``); a COM distance from the best against the farthest the
    best run's bodies travel (``_reach``); an orientation angle against π (the largest angle between two
    orientations); a penetration against the smallest body (``_size``); an energy change against the best run's
    largest kinetic energy (``_energy_scale``), where it must be 0 its size, where it must be ≤ 0 only a gain.
    The "vs best" columns are scored only where ``compare.metric_kinds`` tags them closed form (the best run is
    the closed-form motion); elsewhere they are our law's or chaotic, no error."""
    kinds = result.get("kinds", {})
    out = {}
    for metric, exp in result["expected"].items():
        if kinds.get(metric, compare.CLOSED) == compare.CLOSED:
            out[metric] = (exp, _scale(scene, metric, exp), None)
    if kinds.get("COM vs best [m]") == compare.CLOSED:
        reach = _reach(result, scene)
        out["COM vs best [m]"] = (0.0, reach, f"of the {reach:.3g} m the bodies travel")
    if kinds.get("orientation vs best [rad]") == compare.CLOSED:
        out["orientation vs best [rad]"] = (0.0, math.pi, "of π")
    if kinds.get("penetration [m]") == compare.CLOSED:
        size = _size(scene)
        out["penetration [m]"] = (0.0, size, f"of the {size:.3g} m smallest body")
    if kinds.get("energy change [J]") == compare.CLOSED:
        scale = _energy_scale(result, scene)
        out["energy change [J]"] = (0.0, scale, f"of the {scale:.3g} J the motion carries")
    return out


def worst_failures(results, scenes, count=WORST):
    """Per engine configuration, over every scene it ran: its ``count`` worst misses of a column tagged [closed
    form], each in a different scene, scored as ``scored_columns`` says (a quantity the run does not give is scored
    as ``not_found`` says: a bounce that never came is a miss, a flight that is damped rather than ballistic is not
    measurable and not ranked); its quantities not measurable; and its largest energy gain (nothing in these
    scenes adds energy). Returns [{label, engine, tuning, worst: [{scene, metric, value, expected, miss, of,
    why}, …] worst first, unmeasured: [{scene, metric, why}], gain: {scene, joules} | None}] in the order of
    compare.COMPARED."""
    out = {c.label: None for c in compare.COMPARED}  # the order of the configurations
    for name, result in results.items():
        scene = scenes[name]
        columns = scored_columns(result, scene)
        energy = result.get("energy", "≤ 0")
        for row in result["rows"]:
            if row["engine"] == "reference":
                continue
            if out.get(row["label"]) is None:
                out[row["label"]] = {"label": row["label"], "engine": row["engine"],
                                     "tuning": row.get("tuning", "tuned"), "per_scene": {}, "unmeasured": [],
                                     "gain": None}
            entry = out[row["label"]]
            for metric, (exp, scale, of) in columns.items():
                value = row["metrics"].get(metric, float("nan"))
                value = float("nan") if value is None else value
                why = None
                if value != value:
                    if metric not in row["metrics"] and metric not in result["expected"]:
                        continue  # a column this engine has no value for (no penetration recorded)
                    why, miss = not_found(row, metric, exp)
                    if miss is None:
                        entry["unmeasured"].append({"scene": name, "metric": metric, "why": why})
                        continue
                elif metric == "energy change [J]":
                    miss = (abs(value) if energy.startswith("=") else max(value, 0.0)) / scale
                else:
                    miss = abs(value - exp) / scale
                best = entry["per_scene"].get(name)
                if best is None or miss > best["miss"]:
                    entry["per_scene"][name] = {"scene": name, "metric": metric, "value": value, "expected": exp,
                                                "miss": miss, "of": of, "why": why,
                                                "bound": energy if metric == "energy change [J]" else None}
            gain = row["metrics"].get("energy change [J]", 0.0)
            if gain is not None and gain > ENERGY_GAIN_FLOOR and (entry["gain"] is None
                                                                   or gain > entry["gain"]["joules"]):
                entry["gain"] = {"scene": name, "joules": gain}
    done = []
    for entry in out.values():
        if entry is None:
            continue
        per_scene = entry.pop("per_scene")
        entry["worst"] = sorted(per_scene.values(), key=lambda f: -f["miss"])[:count]
        done.append(entry)
    return done


ENERGY_GAIN_FLOOR = 1e-6  # J: an energy change above it is a gain (round-off over a run stays below 1e-9 J)


def _miss(f):
    share = f"{f['miss'] * 100:.0f} %" + (f" {f['of']}" if f.get("of") else "")
    if f["value"] != f["value"]:
        at_least = "≥ " if f["metric"].startswith("bottom apex") else ""
        return f"{f['scene']}: {f['metric']} {f['why']}, {at_least}{share}"
    closed = f"closed form {f['bound']}" if f.get("bound") else f"closed form {f['expected']:.4g}"
    return f"{f['scene']}: {f['metric']} {f['value']:.4g} ({closed}), {share}"


def _unmeasured(w):
    """The configuration's quantities not measurable (not ranked), grouped by why: each scene with the quantities
    (their number where more than two)."""
    by_why = {}
    for u in w.get("unmeasured", []):
        by_why.setdefault(u["why"], {}).setdefault(u["scene"], []).append(u["metric"].split(" [")[0])
    return "; ".join(f"{why.removeprefix('not measurable: ')}: " + ", ".join(
        f"{scene} ({', '.join(metrics) if len(metrics) <= 2 else f'{len(metrics)} quantities'})"
        for scene, metrics in scenes.items()) for why, scenes in by_why.items()) or "—"


def _worst_table(worst):
    rows = [[w["label"], w["tuning"], "; ".join(_miss(f) for f in w["worst"]) or "—", _unmeasured(w),
             "none" if w["gain"] is None else f"{w['gain']['joules']:+.3g} J ({w['gain']['scene']})"]
            for w in worst]
    return md_table(["configuration", "tuning", f"worst closed-form misses (the {WORST} worst scenes, worst first)",
                     "not measurable (not ranked)", "largest energy gain"], rows)


def settings_split(results):
    """({label: (tuning, settings common to every scene it ran)}, {label: names of the settings that vary from
    scene to scene}), from the rows' settings (the runs' meta)."""
    per_label, tuning = {}, {}
    for result in results.values():
        for row in result["rows"]:
            per_label.setdefault(row["label"], []).append(row.get("settings") or {})
            tuning[row["label"]] = row.get("tuning", "tuned")
    order = {c.label: k for k, c in enumerate(compare.COMPARED)}
    common, varying = {}, {}
    for label, all_settings in sorted(per_label.items(), key=lambda item: order.get(item[0], -1)):
        names = list(dict.fromkeys(k for st in all_settings for k in st))
        same = [k for k in names if all(k in st and compare.same_setting(st[k], all_settings[0].get(k))
                                        for st in all_settings)]
        common[label] = (tuning[label], {k: all_settings[0][k] for k in same})
        varying[label] = [k for k in names if k not in same]
    return common, varying


RESTITUTIONS = (0.5, 0.8, 0.9, 1.0)
MAPPING_LABELS = ("mujoco defaults", "mujoco rk4", "mujoco euler", "pybullet defaults", "pybullet",
                  "pybullet exact-eps")  # of compare.COMPARED


def restitution_mapping(progress):
    """The ε each engine achieves for the scene's ε: ball-drop with ε = 0.5 … 1, 1.5 s (first bounce),
    measured as √(apex₁/h₀) — the rebound speed over the impact speed, from the ballistic apex (NaN: no
    rebound above the flight gap)."""
    from dataclasses import replace

    from .. import engines

    base = builtin.resolve("ball-drop").replace(duration=1.5)
    rows = []
    for eps in RESTITUTIONS:
        scene = base.replace(contact=replace(base.contact, restitution=eps))
        _, h0, _, _, _, _ = drop_geometry(scene)
        row = {"restitution": eps}
        for config in (c for c in compare.COMPARED if c.label in MAPPING_LABELS):
            label = config.label
            progress(f"engine-contact: restitution {eps:g} {label}")
            traj = engines.run(scene, config.engine, **config.options)
            apex = compare.measure_drop(scene, traj)["bottom apex 1 [m]"]
            row[label] = math.sqrt(apex / h0) if apex == apex else float("nan")
            if apex != apex and damped({"settings": compare.run_settings(traj)}):
                # not_found's classification: a configuration that damps its flights has no ballistic apex to
                # read, however high (or low) it rebounds; the height it did rise to is said beside
                row[label + " rebound"] = damped_rebound(scene, traj)  # m: the bounce no ballistic fit reads
            if label == "mujoco rk4":
                row["penetration"] = traj.meta["engine_contact"]["max_penetration"]
        rows.append(row)
    return rows


# The mapping's remaining error is the step's: contacts are found at step starts. Shown on a contact short enough
# for that to matter at the report's steps: τ = 2 ms (2 steps of 1 ms per contact), ε = 0.5, MuJoCo's RK4.
STEP_LIMIT_EPS = 0.5
STEP_LIMIT_TAU = 2e-3  # s
STEP_LIMIT_DTS = (1e-3, 1e-4, 2.5e-5)


def _first_rebound(traj, radius, g):
    """Rebound speed over impact speed of the first contact, each the ballistic speed at touching height from the
    samples either side of it (NaN if the run shows no complete first contact)."""
    import numpy as np

    z, vz = traj.x[:, 0, 2], traj.p[:, 0, 2] / traj.m[0]
    inside = np.flatnonzero(z < radius)
    if not len(inside):
        return float("nan")
    run = inside[: int(np.argmax(np.diff(np.append(inside, inside[-1] + 2)) != 1)) + 1]  # the first contact
    before, after = run[0] - 1, run[-1] + 1
    if before < 0 or after >= len(z) or not vz[before] < 0.0 < vz[after]:
        return float("nan")
    v_in = math.sqrt(vz[before] ** 2 + 2.0 * g * (z[before] - radius))
    v_out = math.sqrt(vz[after] ** 2 + 2.0 * g * (z[after] - radius))
    return v_out / v_in


def step_limit(progress):
    """[{"dt", "restitution"}]: the ε MuJoCo's RK4 achieves on ball-drop's first bounce for ε = STEP_LIMIT_EPS
    with the contact time held at τ = STEP_LIMIT_TAU, at each of STEP_LIMIT_DTS (every step sampled)."""
    from dataclasses import replace

    from .. import engines

    base = builtin.resolve("ball-drop")
    _, _, g, _, radius, plane_z = drop_geometry(base)
    rows = []
    for dt in STEP_LIMIT_DTS:
        progress(f"engine-contact: mapping at tau = {STEP_LIMIT_TAU:g} s, dt = {dt:g}")
        scene = base.replace(duration=0.6, dt=dt, output_dt=dt,
                             contact=replace(base.contact, restitution=STEP_LIMIT_EPS))
        traj = engines.run(scene, "mujoco", integrator="rk4", settings={"contact_time": STEP_LIMIT_TAU})
        rows.append({"dt": dt, "restitution": _first_rebound(traj, radius + plane_z, g)})
    return rows


def damping_check(progress):
    """pybullet out of the box on ball-drop, with its default damping and with the damping alone set to 0: the
    ball's largest centre height in the first flight after the first impact (m), each; and the closed form's."""
    import numpy as np

    from .. import engines
    from ..engines.pybullet_adapter import PYBULLET_DEFAULTS

    scene = builtin.resolve("ball-drop")
    _, h0, g, eps, radius, plane_z = drop_geometry(scene)
    out = {"closed_form": plane_z + radius + h0 * eps**2, "damping": PYBULLET_DEFAULTS["linearDamping"]}
    for key, damping in (("with", PYBULLET_DEFAULTS["linearDamping"]), ("without", 0.0)):
        progress(f"engine-contact: pybullet defaults, damping {damping:g}")
        settings = {**PYBULLET_DEFAULTS, "linearDamping": damping, "angularDamping": damping}
        traj = engines.run(scene, "pybullet", bodies="multibody", settings=settings)
        z, vz, t = traj.x[:, 0, 2], traj.p[:, 0, 2], traj.t
        hit = int(np.flatnonzero(vz > 0.0)[0])  # the first sample moving up: after the first impact
        flight = t <= t[hit] + 2.0 * math.sqrt(2.0 * g * h0) / g  # at most a full rebound's flight
        out[key] = float(np.max(z[hit:][flight[hit:]]))
    return out


def without_wall(headers, rows):
    """``compare.table_rows``' (headers, rows) without its wall-time column: one run of each configuration, taken
    while other scenes ran beside it, is no fair timing (``timings_sentence`` says where the fair ones are)."""
    keep = [k for k, h in enumerate(headers) if not h.startswith("wall")]
    return [headers[k] for k in keep], [[r[k] for k in keep] for r in rows]


def timings_sentence(parallel=False):
    """Where the engines' fair timings are, since these tables have none: the work-precision section's sweeps of
    the contact scenes (``work_precision.SWEEP_SCENES``), each run alone, the minimum of repeats with its spread.
    ``parallel``: the scenes ran side by side on several processes."""
    from . import work_precision

    swept = [n for n in work_precision.SWEEP_SCENES if "contact" in builtin.resolve(n).effects]
    return ("**No wall times here**: one run of each configuration (translation and compilation included"
            + (", beside other scenes' runs on the other processes" if parallel else "") + ") is no fair timing; "
            "the engines are timed fairly, each run alone and as the minimum of repeats with its spread, in "
            f"[What accuracy costs in time](#{heading_anchor(work_precision.TITLE)}) (these configurations"
            + (f" on {' and '.join(swept)}" if swept else "") + ", over a range of steps) and by `rigid bench`.")


def damped_rebound(scene, traj):
    """m: the highest the bottom rises above the plane after the first impact, within a full rebound's flight time
    (a damped flight is no parabola to fit: the largest sample is all there is)."""
    import numpy as np

    i, h0, g, _, offset, plane_z = drop_geometry(scene)
    z, vz, t = traj.x[:, i, 2] - offset - plane_z, traj.p[:, i, 2], traj.t
    up = np.flatnonzero(vz > 0.0)
    if not len(up):
        return 0.0
    hit = int(up[0])
    flight = (t >= t[hit]) & (t <= t[hit] + 2.0 * math.sqrt(2.0 * g * h0) / g)
    return float(max(np.max(z[flight]), 0.0))


def _eps(row, label):
    value = row[label]
    if value == value:
        return f"{value:.4f}"
    rebound = row.get(label + " rebound")  # present where the configuration damps its flights (``damped``)
    if rebound is not None:
        height = (f"rebound to {rebound * 1e3:.3g} mm" if rebound > compare.FLIGHT_GAP
                  else f"no rebound above {compare.FLIGHT_GAP * 1e3:g} mm")
        return f"{DAMPED.split(',')[0]} ({height}, not ballistic)"
    return f"no rebound clear of the plane by {compare.FLIGHT_GAP * 1e3:g} mm"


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
                              caption(scene, results[name])))
    common, varying = settings_split(results)
    steps = step_limit(progress) if "ball-drop" in results else None
    damping = damping_check(progress) if "ball-drop" in results else None
    found = findings(results, steps, damping)
    worst = worst_failures(results, scenes)
    md = [
        "Every built-in scene with contact, in MuJoCo and pybullet through `validation.engines.run` with the "
        "translation of [engines.md](../engines.md), beside the reference's best (the exact flow where the scene "
        "allows it). Each engine runs **out of the box** (\"mujoco defaults\", \"pybullet defaults\": every "
        "setting at the engine's own value, only the scene translated) beside the **tuned** configurations "
        "(settings chosen here to represent the scene better), so that what the tuning buys is visible; the "
        "settings each configuration actually ran with, from its trajectories' meta, are in the table below and, "
        "where they depend on the scene, in each scene's table. The columns are each configuration's error on "
        "the scene's closed-form quantity (`validation.closed_forms`; an expected 0 shows the value itself), its "
        "largest COM distance and orientation angle from the reference's best, the change of T + V and the "
        "deepest penetration; under each scene's closed-form values, why they are what the physics gives. **≈** "
        "marks a configuration that only approximates the scene's contact "
        "law (every engine does: MuJoCo's contact is soft, pybullet's restitution depends on its thresholds); the "
        "reasons are in the trajectory's `meta[\"approximate\"]`. `rigid compare SCENE` prints the same table, "
        "`rigid compare --all --check-baseline` holds it against `validation/baselines/` (settings and dt "
        "included).",
        "",
        timings_sentence(runner.parallel),
        "",
        HOW_TO_READ.format(notes="; ".join(compare.METRIC_NOTES.values())),
        "",
        "Every column is tagged with what its reference is: **[closed form]** — unique physics (a difference is "
        "an error, and only here is an engine called *off*); **[our law]** — our law (one of several): the "
        "reference's answer where the mechanics leaves a choice (a simultaneous impact, how contacts share an "
        "impulse), so a difference is a difference, not an error; **[chaotic]** — chaotic — statistics only: a "
        "distance between two runs means nothing, only conserved quantities compare. Energy change is held "
        "to the closed-form bound (nothing here adds energy: = 0 where ε = 1 without friction or at rest, "
        "≤ 0 otherwise), penetration to 0 (rigid bodies).",
        "",
        "### The configurations and their settings",
        "",
        *md_table(["configuration", "tuning", "settings (the same in every scene)", "set per scene"],
                  [[label, tuning, compare.format_settings(st), ", ".join(varying[label]) or "—"]
                   for label, (tuning, st) in common.items()]),
        "",
        "### What each engine gets wrong, and why",
        "",
    ]
    md += [f"- *{engine}*: {text}" for engine, text, _ in found]
    md += ["", "### Each configuration's worst failure", "",
           f"Over every scene above, each engine configuration's {WORST} worst misses of a column tagged "
           "[closed form], each in another scene, ranked by the miss as a share of the quantity's scale: a "
           "closed-form quantity relative to its expected value, or where that is 0 to the scene's scale (a drift "
           "to the smallest body, a velocity to the initial speed, a momentum to Σ m|v₀|); a COM distance from the "
           "best run (closed form only where that run is the closed-form motion) relative to the farthest the best "
           "run's bodies travel; an orientation angle from it relative to π; a penetration relative to the "
           "smallest body; an energy change relative to the largest kinetic energy of the best run (its size where "
           "it must be 0, only a gain where it must be ≤ 0). A bounce that never came is a miss (an apex missing "
           f"for want of a rebound clear of the plane by {compare.FLIGHT_GAP * 1e3:g} mm, at least (h − "
           f"{compare.FLIGHT_GAP * 1e3:g} mm)/h); a quantity read from ballistic flights where the flight is "
           "damped (pybullet's default damping) is not measurable, listed apart and not ranked. Beside them, its "
           "largest energy gain. A configuration that fixes one scene can break another.", "",
           *_worst_table(worst), ""]
    mapping = restitution_mapping(progress)
    labels = list(MAPPING_LABELS)
    md += ["### How well each engine's restitution holds", "",
           "ball-drop with the scene's ε set to each value, dt = 1 ms, 1.5 s; the achieved ε is √(apex₁/h₀), the "
           "rebound speed over the impact speed (from the ballistic apex, so the output sampling does not limit "
           "it). MuJoCo's tuned ε is the solref mapping of `mujoco_adapter.damping_ratio` (the unilateral "
           "spring–damper's closed form, contact time 10 dt = 10 ms here, solimp 0.99); out of the box its solref (0.02 s, "
           "critically damped) ignores ε. pybullet's is √ε on each body: with its contact defaults (\"pybullet\": "
           "contactERP 0.08, contactBreakingThreshold 0.02, the restitution threshold at the resting speed), with "
           "contactBreakingThreshold 1e-4, contactERP = erp = 0 (exact-eps), and out of the box (restitution "
           "threshold 0.2 m/s, damping 0.04: the damping is what stops its bounce, as the pybullet finding above "
           "measures). Where no ε is given, the cell says why: no rebound clear of the plane by "
           f"{compare.FLIGHT_GAP * 1e3:g} mm (MuJoCo's critically damped default contact), or a damped flight, "
           "with the height the bottom did rebound to, however low (pybullet's default damping: no flight is "
           "ballistic, so no apex can be fitted and no ε read from it; the scene tables class the same runs "
           "alike).", "",
           *md_table(["scene ε"] + [f"{label} ε" for label in labels] + ["mujoco rk4 penetration [mm]"],
                     [[f"{r['restitution']:g}"] + [_eps(r, label) for label in labels]
                      + [f"{r['penetration'] * 1e3:.1f}"] for r in mapping]), ""]
    for name in names:
        result, scene = results[name], scenes[name]
        headers, rows = without_wall(*compare.table_rows(result, settings=varying))
        headers[-1] = "settings set for this scene"
        missing = missing_line(result)
        md += [f"### {name}", "", compare.step_line(result) + ".", "",
               *[line + "." if not line.endswith(".") else line for line in scene_reference_lines(result)], "",
               *([why_closed_form(scene), ""] if why_closed_form(scene) else []),
               *md_table(*retagged(headers, rows, result)), "", *([missing, ""] if missing else []),
               f"{{figure:engine-contact-{name}}}", ""]
    md.append(f"Remake: {remake(KEY)}.")
    data = {"scenes": {n: compare.serialisable(r) for n, r in results.items()},
            "restitution_mapping": compare.clean(mapping),
            "mapping_step_limit": {"tau": STEP_LIMIT_TAU, "restitution": STEP_LIMIT_EPS,
                                   "rows": compare.clean(steps)} if steps else None,
            "pybullet_damping": damping,
            "findings": [{"engine": e, "text": t, "quotes": [dict(zip(("scene", "configuration", "metric", "kind"), q))
                                                             for q in quotes]} for e, t, quotes in found],
            "worst_failures": compare.clean(worst),
            "configurations": {label: {"tuning": tuning, "settings": st, "set per scene": varying[label]}
                               for label, (tuning, st) in common.items()}}
    return Section(KEY, TITLE, "\n".join(md), figures, data)
