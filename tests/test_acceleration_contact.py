"""Persistent contact at the acceleration level (``[contact] persistent = "acceleration"``) against answers
found without the code under test:

- a tall box tipping about its bottom edge on rough ground (μ = 1, ε = 0): its tilt against an independent
  one-degree-of-freedom solve of I_e θ̈ = m g d sin(θ − α) (DOP853 at rtol 1e-13), its energy, and the time
  at which friction can no longer hold the edge (μ f_n = |f_t|, with f = m a_cm − m g from that solve);
- a frictionless ball sliding round a block's sharp top edge: it leaves where the normal force vanishes,
  cos θ* = (v0²/(g r) + 2 cos θ0)/3, at the time of the quadrature ∫ r dθ / v(θ), and follows the circle
  and then the parabola.

Tolerances (all far below the velocity level's errors on the same scenes: 1.8e-3 rad and 3e-4 of the
energy on the box, 5e-4 m and 3e-5 on the ball, measured with persistent = "velocity"):
TOL_ENERGY = 1e-9 relative and TOL_ANGLE = 1e-8 rad, the issue's targets for rk4 at dt = 1e-3 (measured
3.5e-12 and 6.6e-12); TOL_EVENT = 1e-9 relative for the times of slip and lift-off (measured 4e-12 and
9e-11); TOL_PATH = 1e-8 m (measured 6e-11); ORDER_RANGE = (10, 22) for the error ratio when dt halves
(rk4: 16; measured 15.9).
"""

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from reference.scene import SceneError, load_scene
from reference.simulate import build_pipeline, simulate

TOL_ENERGY = 1e-9
TOL_ANGLE = 1e-8
TOL_EVENT = 1e-9
TOL_PATH = 1e-8
ORDER_RANGE = (10.0, 22.0)

G = 9.81
# the tall box: width w (x), depth 0.3 (y), height H, mass m, released at rest tilted by TH0 about its edge
W, H, M, TH0 = 0.2, 0.6, 1.0, np.radians(30.0)
D, ALPHA, I_EDGE = 0.5 * np.hypot(W, H), np.arctan2(W, H), M * (W * W + H * H) / 3.0
# the ball: radius r round the edge of a 1 m block, from TH_B0 off the top at v0 along the circle
R_BALL, TH_B0, V0 = 0.1, 0.05, 0.3


def _box_scene(tmp_path, duration, persistent="acceleration", mu=1.0):
    c, s = np.cos(TH0), np.sin(TH0)
    R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])  # about y: the top tips toward +x
    x = np.array([W / 2, 0, 0]) - R @ np.array([W / 2, 0, -H / 2])  # the edge x = W/2 on the ground
    text = f"""name = "box-pivot"
duration = {duration}
dt = 1e-3
output_dt = 1e-2
effects = ["gravity", "contact", "friction"]
gravity = [0.0, 0.0, {-G}]

[contact]
restitution = 0.0
friction = {mu}
persistent = "{persistent}"

[[bodies]]
name = "box"
shape = "box"
size = [{W}, 0.3, {H}]
mass = {M}
position = [{float(x[0])!r}, 0.0, {float(x[2])!r}]
orientation = [{float(np.cos(TH0 / 2))!r}, 0.0, {float(np.sin(TH0 / 2))!r}, 0.0]

[[bodies]]
name = "ground"
shape = "plane"
position = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
"""
    path = tmp_path / f"box-{persistent}.toml"
    path.write_text(text)
    return load_scene(path)


def _pivot_solution():
    """The independent solve of the pivot: θ(t) with its dense output, and the ground's force on the box."""
    def rhs(t, y):
        return [y[1], M * G * D * np.sin(y[0] - ALPHA) / I_EDGE]

    sol = solve_ivp(rhs, (0.0, 0.6), [TH0, 0.0], rtol=1e-13, atol=1e-14, method="DOP853", dense_output=True)

    def force(t):  # f = m a_cm − m g, (x, z); the centre at d (sin φ, cos φ) from the edge, φ = θ − α
        th, om = sol.sol(t)
        al = rhs(t, [th, om])[1]
        phi = th - ALPHA
        acc = D * al * np.array([np.cos(phi), -np.sin(phi)]) - D * om * om * np.array([np.sin(phi), np.cos(phi)])
        return M * acc + M * np.array([0.0, G])

    return sol, force


def _tilt(traj):
    return np.arctan2(traj.R[:, 0, 0, 2], traj.R[:, 0, 2, 2])


@pytest.fixture(scope="module")
def pivot_runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("pivot")
    scene = _box_scene(tmp, 0.46)
    return scene, simulate(scene, "rk4"), simulate(scene, "rk4", dt=2e-3)


def test_pivot_follows_the_independent_solve_at_order_four(pivot_runs):
    scene, fine, coarse = pivot_runs
    sol, _ = _pivot_solution()
    err_fine = np.max(np.abs(_tilt(fine) - sol.sol(fine.t)[0]))
    err_coarse = np.max(np.abs(_tilt(coarse) - sol.sol(coarse.t)[0]))
    assert err_fine <= TOL_ANGLE
    assert ORDER_RANGE[0] <= err_coarse / err_fine <= ORDER_RANGE[1]
    E = fine.mechanical_energy(scene.gravity)
    assert np.max(np.abs(E - E[0])) <= TOL_ENERGY * abs(E[0])
    assert np.max(np.abs(fine.x[:, 0, 1])) <= TOL_PATH  # on its mirror plane y = 0
    assert not fine.events  # nothing changes mode before 0.46 s


def test_pivot_slips_when_friction_cannot_hold_it(tmp_path):
    _, force = _pivot_solution()
    margin = lambda t: 1.0 * force(t)[1] - abs(force(t)[0])  # noqa: E731  μ f_n − |f_t|, μ = 1
    t_slip = brentq(margin, 0.40, 0.50, xtol=1e-15)
    traj = simulate(_box_scene(tmp_path, 0.48), "rk4")
    slips = [e for e in traj.events if e.classification == "slip"]
    assert slips  # a corner of the edge (from there the velocity level holds the slide)
    for e in slips:
        assert abs(e.time - t_slip) <= TOL_EVENT * t_slip
        assert e.impulse == 0.0


def test_builtin_box_tipping_pivots_on_its_energy_curve_until_it_slips(tmp_path):
    """``box-tipping`` with the switch on: the box (0.4 × 0.2 in x, z; 2 kg) turns about the table's edge, its
    centre ρ = √(0.05² + 0.1²) from it at φ0 = atan(0.05/0.1) past the vertical; I_e θ̈ = m g ρ sin(φ0 + θ)
    solved independently; it slips where μ f_n = |f_t| (μ = 0.8) about the box's face normal. The velocity level turns 1e-3 (relative)
    slower than this energy curve (docs/friction.md)."""
    from validation.builtin import scene_path

    text = scene_path("box-tipping").read_text().replace("friction = 0.8\n", 'friction = 0.8\npersistent = "acceleration"\n')
    path = tmp_path / "box-tipping.toml"
    path.write_text(text)
    scene = load_scene(path)
    m, mu = 2.0, 0.8
    rho, phi0 = np.hypot(0.05, 0.1), np.arctan2(0.05, 0.1)
    I_e = m * (0.4 ** 2 + 0.2 ** 2) / 12.0 + m * rho ** 2

    def rhs(t, y):
        return [y[1], m * G * rho * np.sin(phi0 + y[0]) / I_e]

    sol = solve_ivp(rhs, (0.0, 0.3), [0.0, 0.0], rtol=1e-13, atol=1e-14, method="DOP853", dense_output=True)

    def force(t):
        th, om = sol.sol(t)
        al, phi = rhs(t, [th, om])[1], phi0 + th
        acc = rho * al * np.array([np.cos(phi), -np.sin(phi)]) - rho * om * om * np.array([np.sin(phi), np.cos(phi)])
        return m * acc + m * np.array([0.0, G])

    def margin(t):  # μ f_n − |f_t| about the contact normal: the box's face normal (sin θ, cos θ) (the table's
        th = sol.sol(t)[0]  # edge touches the box's face), not the vertical
        f = force(t)
        return mu * (f[0] * np.sin(th) + f[1] * np.cos(th)) - abs(f[0] * np.cos(th) - f[1] * np.sin(th))

    t_slip = brentq(margin, 0.05, 0.3, xtol=1e-15)
    traj = simulate(scene, "rk4", duration=0.3)
    slips = [e for e in traj.events if e.classification == "slip"]
    assert slips and abs(slips[0].time - t_slip) <= TOL_EVENT * t_slip
    before = traj.t < slips[0].time
    assert np.max(np.abs(_tilt(traj)[before] - sol.sol(traj.t[before])[0])) <= TOL_ANGLE
    E = traj.mechanical_energy(scene.gravity)
    assert np.max(np.abs(E[before] - E[0])) <= TOL_ENERGY * abs(E[0])
    assert np.max(np.abs(traj.x[:, 0, 1])) <= TOL_PATH  # the scene is symmetric under y → −y: so is the run


def _ball_scene(tmp_path, persistent="acceleration"):
    c = np.array([0.5 + R_BALL * np.sin(TH_B0), 0.0, 1.0 + R_BALL * np.cos(TH_B0)])
    v = V0 * np.array([np.cos(TH_B0), 0.0, -np.sin(TH_B0)])
    text = f"""name = "ball-over-edge"
duration = 0.4
dt = 1e-3
output_dt = 5e-3
effects = ["gravity", "contact"]
gravity = [0.0, 0.0, {-G}]

[contact]
restitution = 0.0
persistent = "{persistent}"

[[bodies]]
name = "ball"
shape = "sphere"
radius = {R_BALL}
mass = 0.5
position = [{float(c[0])!r}, 0.0, {float(c[2])!r}]
velocity = [{float(v[0])!r}, 0.0, {float(v[2])!r}]

[[bodies]]
name = "block"
shape = "box"
size = [1.0, 1.0, 1.0]
static = true
position = [0.0, 0.0, 0.5]
"""
    path = tmp_path / f"ball-{persistent}.toml"
    path.write_text(text)
    return load_scene(path)


def test_ball_leaves_the_edge_where_and_when_the_closed_form_says(tmp_path):
    scene = _ball_scene(tmp_path)
    traj = simulate(scene, "rk4")
    th_leave = np.arccos((V0 ** 2 / (G * R_BALL) + 2.0 * np.cos(TH_B0)) / 3.0)

    def speed(th):
        return np.sqrt(V0 ** 2 + 2.0 * G * R_BALL * (np.cos(TH_B0) - np.cos(th)))

    t_leave = quad(lambda th: R_BALL / speed(th), TH_B0, th_leave, epsabs=0.0, epsrel=1e-13, limit=200)[0]
    (leave,) = traj.events
    assert leave.classification == "lift-off" and leave.kind == "sphere-edge"
    assert abs(leave.time - t_leave) <= TOL_EVENT * t_leave
    assert abs(np.arctan2(leave.normal[0], leave.normal[2]) - th_leave) <= TOL_EVENT * th_leave

    def exact(t):  # the circle about the edge (0.5, ·, 1), then the parabola from where it leaves
        if t <= t_leave:
            th = TH_B0 if t == 0.0 else solve_ivp(lambda s, y: [speed(y[0]) / R_BALL], (0.0, t), [TH_B0], rtol=1e-13,
                                                  atol=1e-15, method="DOP853").y[0, -1]
            return np.array([0.5 + R_BALL * np.sin(th), 0.0, 1.0 + R_BALL * np.cos(th)])
        p = np.array([0.5 + R_BALL * np.sin(th_leave), 0.0, 1.0 + R_BALL * np.cos(th_leave)])
        s = t - t_leave
        return p + speed(th_leave) * np.array([np.cos(th_leave), 0.0, -np.sin(th_leave)]) * s - 0.5 * G * s * s * np.array([0, 0, 1.0])

    worst = max(np.linalg.norm(traj.x[k, 0] - exact(t)) for k, t in enumerate(traj.t))
    assert worst <= TOL_PATH
    E = traj.mechanical_energy(scene.gravity)
    assert np.max(np.abs(E - E[0])) <= TOL_ENERGY * abs(E[0])


def test_the_switch_is_checked_and_defaults_to_the_velocity_level(tmp_path):
    scene = _ball_scene(tmp_path)
    assert build_pipeline(scene, "rk4").contact.persistent == "acceleration"
    for method in ("exact", "splitting"):  # no stages to evaluate forces in: the velocity level
        assert build_pipeline(scene, method).contact.persistent == "velocity"
    path = tmp_path / "bad.toml"
    path.write_text((tmp_path / "ball-acceleration.toml").read_text().replace('"acceleration"', '"accel"'))
    with pytest.raises(SceneError, match=r"contact\.persistent.*acceleration"):
        load_scene(path)
    path.write_text((tmp_path / "ball-acceleration.toml").read_text().replace('persistent = "acceleration"\n', ""))
    assert build_pipeline(load_scene(path), "rk4").contact.persistent == "velocity"


def test_engines_are_held_against_the_acceleration_level_where_a_scene_asks_for_it(tmp_path):
    from validation.compare import best_method

    assert best_method(_ball_scene(tmp_path)) == ("rk4", {})  # not "exact", which keeps the velocity level
    assert best_method(_ball_scene(tmp_path, "velocity")) == ("exact", {})


def test_no_force_acts_across_a_gap(tmp_path, monkeypatch):
    """Every contact the acceleration level loads at the start of a sub-step (where ``choose`` picks the modes,
    on the states the run reports) touches: its gap is within the touching distance TOL_TOUCH (ρa + ρb)
    (docs/contact.md), far inside the hold band (1e-6 of the size) that the velocity level lets a loaded
    contact drift to. (Inside a step the integrator's stages are off the contacts by O(h²), as any
    Runge–Kutta stage is off the solution.) Checked on the pivot, the ball over the edge and box-tipping."""
    from reference.collision import acceleration
    from reference.collision.world import TOL_TOUCH
    from validation.builtin import scene_path

    worst = []
    choose = acceleration.choose

    def recording(*args, **kwargs):
        chosen = choose(*args, **kwargs)
        if chosen is not None:
            sol = chosen[1]
            loaded = sol.normal > 0.0
            if np.any(loaded):
                worst.append(float(np.max(np.abs(sol.gap[loaded]))))
        return chosen

    monkeypatch.setattr(acceleration, "choose", recording)
    tipping = tmp_path / "tipping.toml"
    tipping.write_text(scene_path("box-tipping").read_text().replace("friction = 0.8\n",
                                                                      'friction = 0.8\npersistent = "acceleration"\n'))
    for scene, size in ((_box_scene(tmp_path, 0.3), 0.5 * np.sqrt(W ** 2 + 0.3 ** 2 + H ** 2)),
                        (_ball_scene(tmp_path), R_BALL + np.sqrt(0.75)), (load_scene(tipping), 0.5)):
        worst.clear()
        simulate(scene, "rk4", duration=0.25)
        assert len(worst) >= 100 and max(worst) <= TOL_TOUCH * size  # (the ball leaves at 0.157 s)


@pytest.mark.parametrize("tilt", [10.0, 25.0])
def test_a_rocking_box_never_gains_energy(tmp_path, tilt):
    """A 0.2 × 0.3 × 0.6 box released at rest on one bottom edge, tilted below its balance angle (18.4°:
    it falls back, lands flat with ε = 0) or above it at 25° (it tips over): between samples the mechanical
    energy never rises by more than TOL_ENERGY of m g H (pivoting conserves it, landings only take it)."""
    global TH0
    saved, TH0 = TH0, np.radians(tilt)
    try:
        scene = _box_scene(tmp_path, 0.6)
    finally:
        TH0 = saved
    traj = simulate(scene, "rk4")
    E = traj.mechanical_energy(scene.gravity)
    assert np.max(np.diff(E)) <= TOL_ENERGY * M * G * H
    if tilt < np.degrees(ALPHA):  # it falls back and lands on its face: the landing takes energy
        assert np.min(np.diff(E)) < -1e-3 * M * G * H


@pytest.mark.slow  # 70 s: eight runs of the pivot
@pytest.mark.parametrize("method, order", [("rkmk4", 4), ("rk4_body", 4), ("symplectic_euler", 1), ("adaptive", None)])
def test_every_stepping_method_holds_the_pivot_at_its_order(tmp_path, method, order):
    """The pivot (0–0.3 s) with each method: the tilt error against the independent solve falls by 2^order when
    dt halves (ORDER_RANGE for order 4; 1.6–2.5 for order 1), and DOP853 (``adaptive``, to its tolerances)
    is within 1e-11 rad. Measured: rkmk4 3.8e-11 → 2.4e-12, rk4_body 3.9e-11 → 2.5e-12, symplectic Euler
    2.1e-3 → 1.1e-3, adaptive 1.0e-13 rad."""
    scene = _box_scene(tmp_path, 0.3)
    sol, _ = _pivot_solution()
    errors = []
    for dt in ((2e-3, 1e-3) if order else (1e-3,)):
        traj = simulate(scene, method, dt=dt)
        assert not traj.events
        errors.append(np.max(np.abs(_tilt(traj) - sol.sol(traj.t)[0])))
    if order is None:
        assert errors[0] <= 1e-11
        return
    low, high = ORDER_RANGE if order == 4 else (1.6, 2.5)
    assert low <= errors[0] / errors[1] <= high
