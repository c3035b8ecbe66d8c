"""Sliding contacts at the acceleration level (``reference.collision.acceleration``, mode SLIDE; switch
``slide``) against answers found without it:

- a box sliding flat on a plane: every corner's friction is −μ f_n along its own slip, the rows are met, and a
  box sliding without spin decelerates at μ g along its slip and does not turn (Newton–Euler for a box pressed
  flat: the normal forces carry m g and balance the friction's moment);
- ``painleve_margin`` of one corner is its pivot written out with the body's inertia (the normal acceleration a
  unit f_n makes with its friction acting, over what it makes alone);
- Painlevé's rod: a thin rod at 60° sliding on the two corners of its lower end toward its foot's side with
  μ = 2 (above the critical μ* ≈ 0.58 of its foot, where the corners' forces stop being unique, and above the
  planar rod's 1.34, a line rod's 1.35) is Painlevé's case: ``choose`` says so and the run records a "painlevé"
  event and jams (the velocity level's tangential impact stops the slide at once); at μ = 0.5 it slides at the
  acceleration level, its foot on the ground;
- the slide held at the acceleration level follows the slab's edge at order 4 (box-off-slab's first landing
  against the independent solve), where the velocity level is first order.

Tolerances: TOL = 1e-10 of the quantity's scale for the algebra (floats, solves of condition ≲ 1e3); TOL_RATIO
= 1e-6 around the critical μ (the pivot is linear in μ; its round-off is ~1e-16); TOL_LANDING = 1e-8 s for the
first landing under rk4 at dt = 1e-3 (measured 1.8e-10 s, and 3.1e-9 at 2e-3; the velocity level's 4.4e-4 s).
"""

import dataclasses

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from reference.collision import acceleration as acc
from reference.collision import narrow_phase
from reference.collision.world import ContactSettings, ContactWorld
from reference.dynamics import System
from reference.effects import Gravity
from reference.scene import scene_from_dict
from reference.simulate import simulate

TOL = 1e-10
TOL_RATIO = 1e-6
TOL_LANDING = 1e-8
G = 9.81
GROUND = {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}


def _scene(bodies, mu, duration=0.05):
    return scene_from_dict({"name": "case", "duration": duration, "dt": 1e-3, "output_dt": 1e-3,
                            "gravity": [0.0, 0.0, -G], "effects": ["gravity", "contact", "friction"],
                            "contact": {"restitution": 0.0, "friction": mu, "persistent": "acceleration"},
                            "bodies": bodies})


def _held(scene):
    """The model, the initial state, gravity and the held contacts of the scene's first body on the ground."""
    model, state = scene.model(), scene.initial_state()
    gravity = Gravity(np.array(scene.gravity))
    world = ContactWorld.of(System(model, (gravity,)), None, ContactSettings(restitution=0.0, friction=1.0))
    found = narrow_phase.pair_contacts(world, state, np.array([[0, 1]]), np.array([1e-9]))
    return model, state, gravity, tuple(acc.held_contact(world, c, state) for c in found)


def _pivot_written_out(model, state, point, s_hat, mu, n=np.array([0.0, 0.0, 1.0])):
    """g_n·M⁻¹f_n / g_n·M⁻¹g_n for one contact of body 0 at ``point`` on the ground: g_n = [n, r × n] and
    f_n = [n − μ ŝ, r × (n − μ ŝ)], M⁻¹ = diag(1/m, J⁻¹) with J = R J0 Rᵀ."""
    J_inv = np.linalg.inv(state.R[0] @ model.J0[0] @ state.R[0].T)
    r = point - state.x[0]
    f = n - mu * s_hat
    own = 1.0 / model.m[0] + np.cross(r, n) @ J_inv @ np.cross(r, n)
    return (n @ f / model.m[0] + np.cross(r, n) @ J_inv @ np.cross(r, f)) / own


@pytest.mark.parametrize("seed", range(4))
def test_a_sliding_box_meets_its_rows_with_kinetic_friction_at_every_corner(seed):
    rng = np.random.default_rng(seed)
    mu = 0.4
    v = [float(x) for x in rng.normal(size=2)] + [0.0]
    spin = float(rng.normal()) if seed % 2 else 0.0
    scene = _scene([{"name": "box", "shape": "box", "size": [0.4, 0.3, 0.2], "mass": 2.0,
                     "position": [0.0, 0.0, 0.1], "velocity": v, "angular_velocity": [0.0, 0.0, spin]}, GROUND], mu)
    model, state, gravity, held = _held(scene)
    assert len(held) == 4
    sol = acc.solve(model, state, held, (acc.SLIDE,) * 4, *gravity.force_torque(model, state), friction=mu)
    assert sol.residual <= TOL * G  # every normal row met: g̈ = 0
    slip_hat = sol.slip / np.linalg.norm(sol.slip, axis=1)[:, None]
    assert np.allclose(sol.friction, -mu * sol.normal[:, None] * slip_hat, atol=TOL * model.m[0] * G)
    assert abs(sol.normal.sum() - model.m[0] * G) <= TOL * model.m[0] * G  # the plane carries the weight
    for k, c in enumerate(held):  # one corner alone: its margin is its own pivot, written out
        point = state.x[0] + state.R[0] @ c.point
        margin = acc.painleve_margin(model, state, held, [k], mu)
        assert abs(margin - _pivot_written_out(model, state, point, slip_hat[k], mu)) <= TOL
    assert acc.painleve_margin(model, state, held, range(4), mu) > 0.0  # no paradox: a flat box, μ = 0.4
    if spin == 0.0:  # one slip: the box decelerates at μ g along it and does not turn
        a = sol.f[0] / model.m[0] + np.array(scene.gravity)
        assert np.allclose(a, -mu * G * slip_hat[0], atol=TOL * G)
        assert np.allclose(sol.tau[0], 0.0, atol=TOL * model.m[0] * G)


def _rod(mu, theta=np.radians(60.0), v=-1.0, length=1.0, thick=0.02):
    """A thin rod (a box thick × thick × length, 1 kg) standing at θ to the ground, its top toward +x, its lower
    end's two corners on the ground, the whole rod moving at v along x (v < 0: the foot slides toward its own
    side, so friction pushes it toward the rod's centre)."""
    R = Rotation.from_rotvec([0.0, np.pi / 2 - theta, 0.0])
    lowest = min(R.apply([sx * thick / 2, 0.0, -length / 2])[2] for sx in (-1, 1))
    q = R.as_quat()  # x, y, z, w
    return _scene([{"name": "rod", "shape": "box", "size": [thick, thick, length], "mass": 1.0,
                    "position": [0.0, 0.0, -lowest], "orientation": [float(q[3]), *map(float, q[:3])],
                    "velocity": [v, 0.0, 0.0]}, GROUND], mu)


def _foot_matrices(model, state, held, mu, s_hat=np.array([-1.0, 0.0, 0.0]), n=np.array([0.0, 0.0, 1.0])):
    """A and B of the rod's foot written out from Newton–Euler: the normal acceleration at corner k that a unit
    normal force at corner j makes, alone (A) and with its kinetic friction −μ ŝ (B): n·(F/m + (J⁻¹(r_j × F)) ×
    r_k) for F = n and n − μ ŝ (the rod at rest but for its slide: no centripetal part)."""
    J_inv = np.linalg.inv(state.R[0] @ model.J0[0] @ state.R[0].T)
    corners = [state.R[0] @ c.point for c in held]

    def normal_acceleration(r_j, force, r_k):
        return n @ (force / model.m[0] + np.cross(J_inv @ np.cross(r_j, force), r_k))

    A = np.array([[normal_acceleration(r_j, n, r_k) for r_j in corners] for r_k in corners])
    B = np.array([[normal_acceleration(r_j, n - mu * s_hat, r_k) for r_j in corners] for r_k in corners])
    return A, B


def test_the_rods_critical_friction_is_painleves():
    """The foot's two corners pushing together act at the middle of the lower edge, in the rod's plane: the
    planar rod, whose foot's generalized eigenvalue B x = λ A x is 1 + (r_x² − μ r_x r_z)/(I_y/m + r_x²) and
    vanishes at Painlevé's μ = (I_y/m + r_x²)/(r_x r_z), 1.3396 here (a line rod's (1 + 3 cos²θ)/(3 sin θ cos θ),
    1.347 at 60°). Pushing against each other, the corners' friction is a couple about the vertical that twists
    the thin rod about its long axis (its moment there is m t²/6), and that mode's eigenvalue vanishes first, at
    μ* ≈ 0.58: above it the two corners' forces are not unique (det B < 0: B is no P-matrix; one corner alone,
    or both, hold the foot). ``painleve_margin`` is the least principal minor of B over A's, det B/det A =
    λ_together λ_against, 0 at μ* (a corner alone stays positive to μ ≈ 1.08); ``choose`` says Painlevé just
    above μ* and slides just below it."""
    theta = np.radians(60.0)
    line = (1 + 3 * np.cos(theta) ** 2) / (3 * np.sin(theta) * np.cos(theta))
    model, state, _, held = _held(_rod(1.0))
    r = state.R[0] @ np.array([0.01, 0.0, -0.5])  # the middle of the lower edge (body x = +t/2 is the low side)
    I_y = model.J0[0][1, 1]  # the rod turns in its plane about y, a principal axis
    planar = (I_y / model.m[0] + r[0] ** 2) / (r[0] * r[2])
    assert abs(planar - line) <= 0.01 * line  # the thickness moves it by O(t/L)
    together = np.array([1.0, 1.0])
    against = np.array([1.0, -1.0])
    eigen = {}
    for mu in (0.0, 1.0):  # both modes are eigenvectors (the rod's mirror y → −y swaps the corners); λ linear in μ
        A, B = _foot_matrices(model, state, held, mu)
        eigen[mu] = [(x @ B @ x) / (x @ A @ x) for x in (together, against)]
    crossing = [eigen[0.0][i] / (eigen[0.0][i] - eigen[1.0][i]) for i in range(2)]
    assert abs(crossing[0] - planar) <= TOL * planar  # the pair pushing together: the planar rod's Painlevé
    mu_star = crossing[1]
    assert 0.0 < mu_star < crossing[0]  # the twisting pair comes first
    for mu in (0.3, mu_star, 1.0, planar, 2.0):  # the least principal minor: a corner's own, or the pair's
        A, B = _foot_matrices(model, state, held, mu)
        written = min(B[0, 0] / A[0, 0], np.linalg.det(B) / np.linalg.det(A))
        assert abs(acc.painleve_margin(model, state, held, [0, 1], mu) - written) <= TOL, mu
    assert abs(acc.painleve_margin(model, state, held, [0, 1], mu_star)) <= TOL
    for scale, paradox in ((1 + TOL_RATIO, True), (1 - TOL_RATIO, False)):
        model, state, gravity, held = _held(_rod(mu_star * scale))
        chosen = acc.choose(model, state, held, mu_star * scale, (gravity,), 1e-12, step=1e-3)
        assert isinstance(chosen, acc.Painleve) == paradox, (scale, chosen)
        if not paradox:
            modes, sol = chosen
            assert set(modes) == {acc.SLIDE} and np.all(sol.normal > 0.0)


def test_painleves_rod_is_said_and_jams():
    traj = simulate(_rod(2.0), "rk4")
    said = [e for e in traj.events if e.classification == acc.PAINLEVE]
    assert said and said[0].time == 0.0 and set(said[0].bodies) == {"rod", "ground"}
    assert all(e.impulse == 0.0 for e in said)
    R, x = traj.R[:, 0], traj.x[:, 0]
    foot = np.einsum("tij,j->ti", R, [0.01, 0.0, -0.5]) + x  # a lower corner (body x +t/2 is the low side)
    v_foot = np.gradient(foot[:, 0], traj.t)
    assert abs(v_foot[5]) < 1e-2  # stopped at 5 ms to 1 % of its −1 m/s (measured 4e-4 m/s): a tangential impact
    E = traj.mechanical_energy(np.array([0.0, 0.0, -G]))
    assert E[-1] < E[0]


@pytest.mark.parametrize("seed", range(6))
def test_the_margin_is_positive_exactly_where_the_foot_is_a_p_matrix(seed):
    """The rod's foot sliding in a random direction across the ground at a random μ: ``painleve_margin`` > 0
    exactly where every principal minor of B (written out: ``_foot_matrices``) is positive."""
    rng = np.random.default_rng(seed)
    heading = rng.uniform(0.0, 2 * np.pi)
    mu = float(rng.uniform(0.2, 2.0))
    scene = _rod(mu, v=-1.0)
    data = scene.to_dict()
    data["bodies"][0]["velocity"] = [float(np.cos(heading)), float(np.sin(heading)), 0.0]
    scene = scene_from_dict(data)
    model, state, _, held = _held(scene)
    s_hat = np.array([np.cos(heading), np.sin(heading), 0.0])  # the whole rod moves: the foot's slip
    A, B = _foot_matrices(model, state, held, mu, s_hat=s_hat)
    p_matrix = B[0, 0] > 0.0 and B[1, 1] > 0.0 and np.linalg.det(B) > 0.0
    margin = acc.painleve_margin(model, state, held, [0, 1], mu)
    written = min(B[0, 0] / A[0, 0], B[1, 1] / A[1, 1], np.linalg.det(B) / np.linalg.det(A))
    assert abs(margin - written) <= TOL
    assert (margin > 0.0) == p_matrix


def test_a_rod_below_painleves_friction_slides_with_its_foot_on_the_ground(monkeypatch):
    picked = []
    choose = acc.choose

    def recording(*args, **kwargs):
        chosen = choose(*args, **kwargs)
        picked.append(chosen if chosen is None or isinstance(chosen, acc.Painleve) else chosen[0])
        return chosen

    monkeypatch.setattr(acc, "choose", recording)
    traj = simulate(_rod(0.5), "rk4")
    assert picked and all(modes == (acc.SLIDE, acc.SLIDE) for modes in picked)  # held sliding at every sub-step
    assert not [e for e in traj.events if e.classification == acc.PAINLEVE]
    R, x = traj.R[:, 0], traj.x[:, 0]
    low = np.min([np.einsum("tij,j->ti", R, [sx * 0.01, 0.0, -0.5])[:, 2] for sx in (-1, 1)], axis=0) + x[:, 2]
    assert np.max(np.abs(low)) <= TOL  # held on the ground (projected back onto g = 0 after each sub-step)
    E = traj.mechanical_energy(np.array([0.0, 0.0, -G]))
    assert np.all(np.diff(E) < 0.0)  # kinetic friction only takes energy


def test_the_slide_over_the_slabs_edge_is_held_at_the_acceleration_level():
    """The first landing at dt = 1e-3 within TOL_LANDING of the independent solve with the switch, first order
    without it (its order four: tests/test_builtin_persistent.py, slow)."""
    from validation import builtin, compare, persistent

    scene = builtin.resolve("box-off-slab")
    exact = persistent.slab_tip(*persistent.slab_of(scene))["t_ground"]
    kind = compare.CLOSED_FORMS["box-off-slab"]
    on = compare.MEASURES[kind](scene, simulate(scene.replace(duration=0.4)))["first landing [s]"]
    off_scene = scene.replace(contact=dataclasses.replace(scene.contact, off=frozenset({"slide"})), duration=0.4)
    off = compare.MEASURES[kind](off_scene, simulate(off_scene))["first landing [s]"]
    assert abs(on - exact) <= TOL_LANDING
    assert abs(off - exact) > 1e3 * TOL_LANDING  # without the switch the slide is the velocity level's, first order
