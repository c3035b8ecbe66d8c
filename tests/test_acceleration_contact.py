"""Persistent contact at the acceleration level (``[contact] persistent = "acceleration"``) against answers
found without the code under test:

- a tall box tipping about its bottom edge on rough ground (μ = 1, ε = 0): its tilt against an independent
  one-degree-of-freedom solve of I_e θ̈ = m g d sin(θ − α) (DOP853 at rtol 1e-13), its energy, and the time
  at which friction can no longer hold the edge (μ f_n = |f_t|, with f = m a_cm − m g from that solve);
- a frictionless ball sliding round a block's sharp top edge: it leaves where the normal force vanishes,
  cos θ* = (v0²/(g r) + 2 cos θ0)/3, at the time of the quadrature ∫ r dθ / v(θ), and follows the circle
  and then the parabola.

The scenes and their answers are ``validation.persistent``'s, which ``rigid bench --only persistent`` times.

Tolerances (all far below the velocity level's errors on the same scenes: 1.8e-3 rad and 3e-4 of the
energy on the box, 5e-4 m and 3e-5 on the ball, measured with persistent = "velocity"):
TOL_ENERGY = 1e-9 relative and TOL_ANGLE = 1e-8 rad, the issue's targets for rk4 at dt = 1e-3 (measured
3.5e-12 and 6.6e-12); TOL_EVENT = 1e-9 relative for the times of slip and lift-off (measured 4e-12 and
9e-11); TOL_PATH = 1e-8 m (measured 6e-11); ORDER_RANGE = (10, 22) for the error ratio when dt halves
(rk4: 16; measured 15.9).
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from reference.scene import SceneError, load_scene, scene_from_dict
from reference.simulate import build_pipeline, simulate
from validation import persistent
from validation.persistent import ALPHA, G, H, M, R_BALL, W, box_scene, box_tilt, tilt

TOL_ENERGY = 1e-9
TOL_ANGLE = 1e-8
TOL_EVENT = 1e-9
TOL_PATH = 1e-8
ORDER_RANGE = (10.0, 22.0)


@pytest.fixture(scope="module")
def pivot_runs():
    scene = box_scene("acceleration", 0.46)
    return scene, simulate(scene, "rk4"), simulate(scene, "rk4", dt=2e-3)


def test_pivot_follows_the_independent_solve_at_order_four(pivot_runs):
    scene, fine, coarse = pivot_runs
    err_fine = np.max(np.abs(tilt(fine) - box_tilt(fine.t)))
    err_coarse = np.max(np.abs(tilt(coarse) - box_tilt(coarse.t)))
    assert err_fine <= TOL_ANGLE
    assert ORDER_RANGE[0] <= err_coarse / err_fine <= ORDER_RANGE[1]
    E = fine.mechanical_energy(scene.gravity)
    assert np.max(np.abs(E - E[0])) <= TOL_ENERGY * abs(E[0])
    assert np.max(np.abs(fine.x[:, 0, 1])) <= TOL_PATH  # on its mirror plane y = 0
    assert not fine.events  # nothing changes mode before 0.46 s


def test_pivot_slips_when_friction_cannot_hold_it():
    def margin(t):  # μ f_n − |f_t|, μ = 1 (the ground's normal is vertical)
        f = persistent.box_ground_force(t)
        return 1.0 * f[1] - abs(f[0])

    t_slip = brentq(margin, 0.40, 0.50, xtol=1e-15)
    traj = simulate(box_scene("acceleration", 0.48), "rk4")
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
    assert np.max(np.abs(tilt(traj)[before] - sol.sol(traj.t[before])[0])) <= TOL_ANGLE
    E = traj.mechanical_energy(scene.gravity)
    assert np.max(np.abs(E[before] - E[0])) <= TOL_ENERGY * abs(E[0])
    assert np.max(np.abs(traj.x[:, 0, 1])) <= TOL_PATH  # the scene is symmetric under y → −y: so is the run


def test_ball_leaves_the_edge_where_and_when_the_closed_form_says():
    scene = persistent.ball_scene("acceleration")
    traj = simulate(scene, "rk4")
    th_leave, t_leave = persistent.ball_leave()
    (leave,) = traj.events
    assert leave.classification == "lift-off" and leave.kind == "sphere-edge"
    assert abs(leave.time - t_leave) <= TOL_EVENT * t_leave
    assert abs(np.arctan2(leave.normal[0], leave.normal[2]) - th_leave) <= TOL_EVENT * th_leave
    # the circle about the edge, then the parabola from where it leaves
    assert np.max(np.linalg.norm(traj.x[:, 0] - persistent.ball_centre(traj.t), axis=1)) <= TOL_PATH
    E = traj.mechanical_energy(scene.gravity)
    assert np.max(np.abs(E - E[0])) <= TOL_ENERGY * abs(E[0])


def test_the_switch_is_checked_and_defaults_to_the_velocity_level():
    scene = persistent.ball_scene("acceleration")
    assert build_pipeline(scene, "rk4").contact.persistent == "acceleration"
    for method in ("exact", "splitting"):  # no stages to evaluate forces in: the velocity level
        assert build_pipeline(scene, method).contact.persistent == "velocity"
    data = scene.to_dict()
    with pytest.raises(SceneError, match=r"contact\.persistent.*acceleration"):
        scene_from_dict({**data, "contact": {**data["contact"], "persistent": "accel"}})
    data["contact"].pop("persistent")
    assert build_pipeline(scene_from_dict(data), "rk4").contact.persistent == "velocity"


def test_engines_are_held_against_the_acceleration_level_where_a_scene_asks_for_it():
    from validation.compare import best_method

    assert best_method(persistent.ball_scene("acceleration")) == ("rk4", {})  # not "exact": the velocity level
    assert best_method(persistent.ball_scene("velocity")) == ("exact", {})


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
    for scene, size in ((box_scene("acceleration", 0.3), 0.5 * np.sqrt(W ** 2 + 0.3 ** 2 + H ** 2)),
                        (persistent.ball_scene("acceleration"), R_BALL + np.sqrt(0.75)), (load_scene(tipping), 0.5)):
        worst.clear()
        simulate(scene, "rk4", duration=0.25)
        assert len(worst) >= 100 and max(worst) <= TOL_TOUCH * size  # (the ball leaves at 0.157 s)


@pytest.mark.parametrize("tilt_deg", [10.0, 25.0])
def test_a_rocking_box_never_gains_energy(tilt_deg):
    """A 0.2 × 0.3 × 0.6 box released at rest on one bottom edge, tilted below its balance angle (18.4°:
    it falls back, lands flat with ε = 0) or above it at 25° (it tips over): between samples the mechanical
    energy never rises by more than TOL_ENERGY of m g H (pivoting conserves it, landings only take it)."""
    scene = box_scene("acceleration", 0.6, tilt0=np.radians(tilt_deg))
    traj = simulate(scene, "rk4")
    E = traj.mechanical_energy(scene.gravity)
    assert np.max(np.diff(E)) <= TOL_ENERGY * M * G * H
    if tilt_deg < np.degrees(ALPHA):  # it falls back and lands on its face: the landing takes energy
        assert np.min(np.diff(E)) < -1e-3 * M * G * H


@pytest.mark.slow  # 70 s: eight runs of the pivot
@pytest.mark.parametrize("method, order", [("rkmk4", 4), ("rk4_body", 4), ("symplectic_euler", 1), ("adaptive", None)])
def test_every_stepping_method_holds_the_pivot_at_its_order(method, order):
    """The pivot (0–0.3 s) with each method: the tilt error against the independent solve falls by 2^order when
    dt halves (ORDER_RANGE for order 4; 1.6–2.5 for order 1), and DOP853 (``adaptive``, to its tolerances)
    is within 1e-11 rad. Measured: rkmk4 3.8e-11 → 2.4e-12, rk4_body 3.9e-11 → 2.5e-12, symplectic Euler
    2.1e-3 → 1.1e-3, adaptive 1.0e-13 rad."""
    scene = box_scene("acceleration", 0.3)
    errors = []
    for dt in ((2e-3, 1e-3) if order else (1e-3,)):
        traj = simulate(scene, method, dt=dt)
        assert not traj.events
        errors.append(np.max(np.abs(tilt(traj) - box_tilt(traj.t))))
    if order is None:
        assert errors[0] <= 1e-11
        return
    low, high = ORDER_RANGE if order == 4 else (1.6, 2.5)
    assert low <= errors[0] / errors[1] <= high
