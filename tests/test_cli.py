"""The command line: bad input gives one line on stderr and a non-zero exit, never a traceback."""

import json
import re
import subprocess
import sys

import numpy as np
import pytest

import reference as rb
from validation.cli import EXIT_BAD_INPUT, main

GOOD = """
name = "cli"
duration = 0.2
dt = 1e-2
effects = ["gravity"]
[[bodies]]
name = "box"
shape = "box"
size = [0.1, 0.2, 0.3]
mass = 1.0
angular_velocity = [0.0, 1.0, 2.0]
"""


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


BAD_SCENES = {
    "mass": GOOD.replace("mass = 1.0", "mass = -1.0"),
    "inertia": GOOD.replace("mass = 1.0", "mass = 1.0\ninertia = [1.0, 1.0, 3.0]"),
    "orientation": GOOD.replace("mass = 1.0", "mass = 1.0\norientation = [0.0, 0.0, 0.0, 0.0]"),
    "dt": GOOD.replace("dt = 1e-2", "dt = 0.0"),
    "velocity": GOOD.replace("mass = 1.0", "mass = 1.0\nvelocity = [nan, 0.0, 0.0]"),
    "masss": GOOD.replace("mass = 1.0", "mass = 1.0\nmasss = 2.0"),
    "effects": GOOD.replace('["gravity"]', '["gravity", "magnetism"]'),
}


@pytest.mark.parametrize("field", sorted(BAD_SCENES))
def test_bad_scene_exits_with_one_line_naming_the_field(tmp_path, capsys, field):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_SCENES[field])
    code, out, err = run(capsys, "simulate", str(path))
    assert code == EXIT_BAD_INPUT
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "bad.toml" in lines[0] and field in lines[0]
    assert "Traceback" not in err


def test_toml_syntax_error_is_one_line(tmp_path, capsys):
    path = tmp_path / "broken.toml"
    path.write_text("name = \n")
    code, _, err = run(capsys, "simulate", str(path))
    assert code == EXIT_BAD_INPUT and len(err.strip().splitlines()) == 1 and "broken.toml" in err


def test_bad_dt_on_the_command_line(tmp_path, capsys):
    path = tmp_path / "good.toml"
    path.write_text(GOOD)
    code, _, err = run(capsys, "simulate", str(path), "--dt", "0")
    assert code == EXIT_BAD_INPUT and "dt" in err and len(err.strip().splitlines()) == 1


def test_unknown_scene_name(capsys):
    code, _, err = run(capsys, "simulate", "no-such-scene")
    assert code == EXIT_BAD_INPUT and "tennis-racket" in err


def test_simulate_writes_a_trajectory(tmp_path, capsys):
    scene = tmp_path / "good.toml"
    scene.write_text(GOOD)
    out = tmp_path / "traj.npz"
    code, stdout, _ = run(capsys, "simulate", str(scene), "--integrator", "exact", "--out", str(out))
    assert code == 0
    traj = rb.Trajectory.load(out)
    assert traj.meta["integrator"] == "exact" and traj.x.shape == (21, 1, 3)
    np.testing.assert_allclose(traj.x[-1, 0, 2], -0.5 * 9.81 * 0.2**2, rtol=1e-12)


def test_explain_prints_the_pipeline(capsys):
    code, out, _ = run(capsys, "simulate", "tennis-racket", "--explain")
    assert code == 0
    assert "stages per step" in out and "collision code is never entered" in out
    assert "gravity: not declared" in out


def test_scenes_lists_the_builtins(capsys):
    code, out, _ = run(capsys, "scenes")
    assert code == 0
    for name in ("tennis-racket", "major-axis-spin", "symmetric-top", "spinning-projectile"):
        assert name in out


def test_installed_console_script_reports_errors_without_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_SCENES["mass"])
    proc = subprocess.run([sys.executable, "-m", "validation.cli", "simulate", str(path)],
                          capture_output=True, text=True)
    assert proc.returncode == EXIT_BAD_INPUT
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr


# The summary line "mechanical energy (T + V): ΔE = E(end) − E(0) = … J = … E_scale, E_scale = … J (…)": ΔE
# to 6 significant digits, ΔE / E_scale to 4.
ENERGY_LINE = re.compile(r"mechanical energy \(T \+ V\): ΔE = E\(end\) − E\(0\) = (\S+) J = (\S+) E_scale, "
                         r"E_scale = (\S+) J")
# exact keeps x, p, L and R to round-off; E ≈ 47 J is a sum of a few terms of that size: ~1e-15 relative.
TOL_ENERGY_ROUNDOFF = 1e-13
TOL_PRINTED = 1e-3  # relative: the change is printed as .3e


def printed_energy(out):
    """(ΔE in J, ΔE / E_scale, E_scale in J) as the summary prints them."""
    match = ENERGY_LINE.search(out)
    assert match, out
    return tuple(float(match.group(k)) for k in (1, 2, 3))


def printed_energy_change(out):
    return printed_energy(out)[1]


@pytest.mark.parametrize("mass", [None, "2.5"])
def test_summary_of_the_exact_projectile_conserves_mechanical_energy(capsys, tmp_path, mass):
    # Gravity at the COM: T_rot is constant and ½m|v|² + m g z is the parabola's invariant, so T + V is
    # conserved; exact reproduces it to round-off. The built-in projectile has m = 1 kg, so a copy with
    # m = 2.5 kg (same explicit inertia) checks that V carries the mass.
    scene = "spinning-projectile"
    if mass is not None:
        from pathlib import Path

        import validation

        text = (Path(validation.__file__).parent / "scenes" / "spinning-projectile.toml").read_text()
        assert text.count("mass = 1.0") == 1
        scene = tmp_path / "heavy.toml"
        scene.write_text(text.replace("mass = 1.0", f"mass = {mass}"))
    code, out, _ = run(capsys, "simulate", str(scene), "--integrator", "exact")
    assert code == 0
    assert abs(printed_energy_change(out)) < TOL_ENERGY_ROUNDOFF


def test_summary_prints_the_mechanical_energy_change_of_euler_at_a_large_step(capsys, tmp_path):
    # Explicit Euler at 10 ms visibly gains energy; the printed change must be T + V computed by hand from
    # the written trajectory: T = ½|p|²/m + ½ L·ω with the lecture's ω = R J0⁻¹ Rᵀ L (Euler's R has left
    # SO(3), so this is not (R J0 Rᵀ)⁻¹ L), and V = −m g·x.
    from validation.builtin import resolve

    path = tmp_path / "euler.npz"
    code, out, _ = run(capsys, "simulate", "spinning-projectile", "--integrator", "euler", "--dt", "1e-2",
                       "--out", str(path))
    assert code == 0
    change = printed_energy_change(out)
    assert abs(change) > 1e-3  # first order at h|ω| = 0.07: far from round-off (1e-13)

    traj = rb.Trajectory.load(path)
    g = np.asarray(resolve("spinning-projectile").gravity, dtype=float)
    m, J0 = traj.m[0], traj.J0[0]
    p, L, R, x = traj.p[:, 0], traj.L[:, 0], traj.R[:, 0], traj.x[:, 0]

    def energy(k):
        omega = R[k] @ np.linalg.inv(J0) @ R[k].T @ L[k]
        return 0.5 * p[k] @ p[k] / m + 0.5 * L[k] @ omega - m * g @ x[k]

    # the scale: the larger of the largest T of the run and m|g|ρ, ρ the box's half diagonal (its reach)
    def kinetic(k):
        return energy(k) + m * g @ x[k]

    size = np.asarray(resolve("spinning-projectile").bodies[0].size, dtype=float)
    scale = max(max(kinetic(k) for k in range(len(traj.t))), m * np.linalg.norm(g) * 0.5 * np.linalg.norm(size))
    delta, relative, printed_scale = printed_energy(out)
    assert delta == pytest.approx(energy(-1) - energy(0), rel=1e-5)  # printed to 6 significant digits
    assert printed_scale == pytest.approx(scale, rel=1e-5)
    assert change == pytest.approx((energy(-1) - energy(0)) / scale, rel=TOL_PRINTED)


# incline-slide: a 2 kg box from rest down a 30° plane, μ = 0.3, g = 9.81 m/s². It slides at a = g(sin θ − μ
# cos θ) and friction μ m g cos θ takes ΔE = −μ m g cos θ · ½ a t² out of T + V, wherever z = 0 is.
INCLINE = dict(m=2.0, g=9.81, theta=np.pi / 6, mu=0.3, t=0.5, size=(0.4, 0.3, 0.2))
# rk4 with resting contact follows the closed-form slide to ~1e-4 relative (the scene's own bound on a);
# ΔE is proportional to a: 1e-3 leaves room for that and the printed 6 digits.
TOL_INCLINE_ENERGY = 1e-3
LIFT = 100.0  # m: the incline and the box moved up together: the same motion with V(0) 1962 J larger


def _lifted_incline(tmp_path, dz):
    from validation.builtin import scene_path

    text = scene_path("incline-slide").read_text()
    for old in ("position = [0.05, 0.0, 0.08660254037844387]", "position = [0.0, 0.0, 0.0]"):
        assert text.count(old) == 1
        x, y, z = (float(c) for c in old.split("[")[1].rstrip("]").split(","))
        text = text.replace(old, f"position = [{x!r}, {y!r}, {z + dz!r}]")
    path = tmp_path / f"incline-{dz:g}.toml"
    path.write_text(text)
    return str(path)


def test_summary_energy_change_is_in_joules_and_does_not_depend_on_where_z_is_zero(capsys, tmp_path):
    c = INCLINE
    a = c["g"] * (np.sin(c["theta"]) - c["mu"] * np.cos(c["theta"]))
    closed = -c["mu"] * c["m"] * c["g"] * np.cos(c["theta"]) * 0.5 * a * c["t"] ** 2
    printed = []
    for dz in (0.0, LIFT):
        code, out, _ = run(capsys, "simulate", _lifted_incline(tmp_path, dz), "--duration", str(c["t"]))
        assert code == 0
        printed.append(printed_energy(out))
    (delta, relative, scale), lifted = printed
    assert delta == pytest.approx(closed, rel=TOL_INCLINE_ENERGY)
    # E_scale: at rest and slow, m|g|ρ (ρ = the box's half diagonal) outweighs the largest T = ½ m (a t)²
    reach = 0.5 * np.linalg.norm(c["size"])
    assert scale == pytest.approx(c["m"] * c["g"] * reach, rel=1e-5) and 0.5 * c["m"] * (a * c["t"]) ** 2 < scale
    assert relative == pytest.approx(closed / scale, rel=TOL_INCLINE_ENERGY)
    assert lifted == pytest.approx((delta, relative, scale), rel=1e-5)  # the same, to the printed digits


def test_summary_shows_no_momentum_for_a_static_body(capsys):
    code, out, _ = run(capsys, "simulate", "ball-drop", "--duration", "1.0", "--integrator", "exact")
    assert code == 0
    ball = next(line for line in out.splitlines() if line.strip().startswith("ball:"))
    ground = next(line for line in out.splitlines() if line.strip().startswith("ground:"))
    assert "L(T) =" in ball
    assert "L(T)" not in ground and "kg m²/s" not in ground and "static" in ground


# --- contact runs: the summary line and the events table --------------------------------------------------
# bouncing-ball-05 with exact: a 1 kg ball dropped with its bottom h0 = 0.9 m above the plane, g = 9.81 m/s²,
# ε = 0.5. Closed form: impact k at t_k = t1(1 + 2ε(1 − ε^(k−1))/(1 − ε)) at the speed ε^(k−1) v1, with
# t1 = √(2h0/g), v1 = g t1; the ball bounces while that speed exceeds the resting speed, then rests at t∞.
BALL = dict(h0=0.9, g=9.81, eps=0.5, m=1.0)
BALL_RUN = ("simulate", "bouncing-ball-05", "--duration", "1.5", "--integrator", "exact")
TOL_PRINTED_TIME = 1e-9  # s: event times are printed with 9 decimals (exact is right to ~1e-15 s)
TOL_PRINTED_REL = 1e-6  # relative: velocities and impulses are printed with 7 significant digits
# exact's residuals are round-off of speeds of a few m/s (~1e-16 · 4 m/s); 1e-12 m/s is far above that and far
# below any real complementarity violation.
TOL_RESIDUAL = 1e-12
SUMMARY = re.compile(r"contact: (\d+) events \((\d+) colliding, (\d+) resting, (\d+) separating\); "
                     r"first at t = (\S+) s, last at t = (\S+) s; max complementarity residual (\S+) m/s; "
                     r"resting speed (\S+) m/s")


def ball_closed_form(k):
    """(t_k, impact speed) of impact k = 1, 2, …"""
    h0, g, eps = BALL["h0"], BALL["g"], BALL["eps"]
    t1 = (2 * h0 / g) ** 0.5
    return t1 * (1 + 2 * eps * (1 - eps ** (k - 1)) / (1 - eps)), g * t1 * eps ** (k - 1)


def test_contact_summary_counts_the_bounces_above_the_resting_speed(capsys):
    from reference.simulate import EXACT_BOUNCE_HEIGHT

    code, out, _ = run(capsys, *BALL_RUN)
    assert code == 0
    assert "events:" not in out  # the table only with --events
    match = SUMMARY.search(out)
    assert match, out
    total, colliding, resting, separating = (int(match.group(k)) for k in range(1, 5))
    first, last, residual, v_rest = (float(match.group(k)) for k in range(5, 9))
    h0, g, eps = BALL["h0"], BALL["g"], BALL["eps"]
    # exact rests below √(2|g|·EXACT_BOUNCE_HEIGHT·X), X the scene's largest |x| + ρ (reference.simulate)
    X = 1.0 + 0.1  # the largest |x| + ρ: the ball's centre at 1 m, radius 0.1 m
    assert v_rest == pytest.approx((2 * g * EXACT_BOUNCE_HEIGHT * X) ** 0.5, rel=5e-3)  # printed to 3 digits
    # every impact faster than v_rest bounces: ε^(k−1) v1 > v_rest, then one landing ends in resting contact
    bounces = sum(1 for k in range(1, 200) if ball_closed_form(k)[1] > v_rest)
    assert (colliding, resting, separating, total) == (bounces, 1, 0, bounces + 1)
    assert first == pytest.approx(ball_closed_form(1)[0], abs=TOL_PRINTED_TIME)
    t_inf = (2 * h0 / g) ** 0.5 * (1 + 2 * eps / (1 - eps))
    bound = 2 * eps * v_rest / (g * (1 - eps))  # the bounces left out last this long together
    assert t_inf - bound - TOL_PRINTED_TIME <= last <= t_inf + TOL_PRINTED_TIME
    assert residual <= TOL_RESIDUAL


def test_events_prints_every_event_against_the_closed_form(capsys):
    code, out, _ = run(capsys, *BALL_RUN, "--events")
    assert code == 0
    total = int(SUMMARY.search(out).group(1))
    header, rows = _events_rows(out)
    assert out[out.index("events: "):].startswith(f"events: {total} in {total} impacts")  # one ball: one each
    for column in ("impact", "round", "time", "bodies", "kind", "class", "point", "normal", "v_rel⁻", "v_rel⁺",
                   "Δp"):
        assert column in header
    assert len(rows) == total and [int(r[0]) for r in rows] == list(range(1, total + 1))
    eps, m = BALL["eps"], BALL["m"]
    for k, row in enumerate(rows[:5], 1):
        number, impact, round_, time, bodies, kind, cls, point, normal, v_before, v_after, impulse = row
        assert (int(impact), round_) == (k, "1")  # each bounce is an impact of its own, its contact in round 1
        t_k, v_k = ball_closed_form(k)
        assert (bodies, kind, cls) == ("ball, ground", "sphere-plane", "colliding")
        assert float(time) == pytest.approx(t_k, abs=TOL_PRINTED_TIME)
        assert [float(c) for c in normal.strip("()").split(",")] == [0.0, 0.0, 1.0]  # from the ground up
        assert [float(c) for c in point.strip("()").split(",")] == pytest.approx([0, 0, 0], abs=1e-6)  # the ball's foot
        assert float(v_before) == pytest.approx(-v_k, rel=TOL_PRINTED_REL)
        assert float(v_after) == pytest.approx(eps * v_k, rel=TOL_PRINTED_REL)  # v_rel⁺ = −ε v_rel⁻
        assert float(impulse) == pytest.approx(m * (1 + eps) * v_k, rel=TOL_PRINTED_REL)  # Δp = m(1 + ε)|v_rel⁻|
    assert rows[-1][6] == "resting" and rows[-1][2] == "landing"  # the last, slow landing: plastic


def _events_rows(out):
    """(the column header, the rows split into cells) of the events table in ``out``."""
    lines = out[out.index("events: "):].splitlines()
    k = next(i for i, line in enumerate(lines) if line.lstrip().startswith("#  impact"))
    return lines[k], [re.split(r"\s{2,}", line.strip()) for line in lines[k + 1:]]


def test_events_table_says_which_impact_and_round_each_row_belongs_to(capsys):
    """Newton's cradle with the balls touching: at t = 0 only ball1 approaches ball2; the other three contacts
    are at rest (v_rel⁻ = 0, class resting) and get Δp only because the first impulse pushes ball2 into ball3,
    and so on down the row: one simultaneous impact, its first contact in round 1, the others in later rounds.
    The header says what a round is."""
    code, out, _ = run(capsys, "simulate", "cradle-touching", "--events")
    assert code == 0
    text = out[out.index("events: "):]
    assert text.startswith("events: 4 in 1 impact\n") and "round 1 takes the contacts approaching" in text
    _, rows = _events_rows(out)
    assert [(r[1], r[2], r[4], r[6]) for r in rows] == [
        ("1", "1", "ball1, ball2", "colliding"), ("1", "later", "ball2, ball3", "resting"),
        ("1", "later", "ball3, ball4", "resting"), ("1", "later", "ball4, ball5", "resting")]
    for r in rows[1:]:
        assert float(r[9]) >= 0.0 and float(r[11]) > 0.0  # did not approach, yet got an impulse


def _event(time, cls, v_before, v_after, impulse, point=(0.0, 0.0, 0.0)):
    from reference.trajectory import Event

    return Event(time=time, bodies=("box", "ground"), kind="vertex-face", impulse=impulse, classification=cls,
                 point=point, normal=(0.0, 0.0, 1.0), v_rel_before=v_before, v_rel_after=v_after)


def test_a_contact_still_approaching_after_its_bounce_lands_in_the_same_impact():
    """As the collision step records them (validation.events): at t = 1 corner P bounces but is left
    approaching (v_rel⁺ < 0) while corner Q, at rest, is pushed into a later round; the plastic landing of P
    follows at the same instant. At t = 2 a slow landing alone; a stick event (friction) is no impact."""
    from validation.events import impact_rounds

    P, Q = (0.1, 0.0, 0.0), (-0.1, 0.0, 0.0)
    events = [_event(1.0, "colliding", -1.0, -1e-3, 0.5, P), _event(1.0, "resting", 0.0, 0.2, 0.1, Q),
              _event(1.0, "resting", -1e-3, 0.0, 1e-3, P), _event(2.0, "resting", -1e-3, 0.0, 1e-3, P),
              _event(2.5, "stick", 0.0, 0.0, 0.0, P)]
    assert impact_rounds(events) == [(1, "1"), (1, "later"), (1, "landing"), (2, "landing"), (None, None)]


def test_events_of_a_scene_without_contact(tmp_path, capsys):
    path = tmp_path / "good.toml"
    path.write_text(GOOD)
    code, out, _ = run(capsys, "simulate", str(path), "--events")
    assert code == 0
    assert "events: none recorded" in out and "contact:" not in out  # no contact declared: no contact line


def test_explain_lists_the_collision_stages(capsys):
    code, out, _ = run(capsys, "simulate", "bouncing-ball-05", "--explain")
    assert code == 0
    for stage in ("broad phase", "contacts", "classify", "impulses", "resting contact", "time of impact"):
        assert stage in out
    assert "collision code is never entered" not in out


def test_console_script_points_at_console_main():
    # the installed `rigid` is console_main: BLAS pinned to one thread (validation.parallel), then main
    import importlib.metadata

    import validation.cli

    (script,) = [e for e in importlib.metadata.entry_points(group="console_scripts") if e.name == "rigid"]
    assert script.value == "validation.cli:console_main" and script.load() is validation.cli.console_main
