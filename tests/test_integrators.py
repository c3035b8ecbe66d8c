"""Integrators: declared orders, what each preserves, and agreement with an independent solve."""

import re

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import reference as rb
from reference.algebra import orthonormality_error, quat_wxyz_to_matrix, rotation_angle_between
from reference.bodies import Model, box_inertia
from reference.dynamics import System
from reference.effects import Gravity
from reference.integrators import INTEGRATORS, integrate, output_steps
from reference.scene import scene_from_dict
from reference.simulate import output_times
from reference.state import State

from . import independent
from .strategies import rotations, spd_inertias, unit_vectors

# The asymmetric body of the "Done when" check: full (non-diagonal) inertia, tilted, off-axis spin, under
# gravity. Principal moments 0.0145, 0.0307, 0.0378: the triangle inequality holds.
J_FULL = np.array([[0.034, 0.004, -0.003], [0.004, 0.028, 0.005], [-0.003, 0.005, 0.021]])
Q_TILT = np.array([0.8988771, 0.2996257, -0.1997505, 0.2496881])
W0 = np.array([2.0, -3.0, 6.0])
X0, V0, G = np.array([0.0, 0.0, 1.0]), np.array([3.0, 0.0, 8.0]), np.array([0.0, 0.0, -9.81])

# Tolerances of the free-flight acceptance check (issue 2, "Done when"). The independent solve is good to
# ~1e-11 rad over 10 s (DOP853 at 1e-13), far below these.
TOL_EXACT_ANGLE = 1e-8  # rad
TOL_EXACT_POS = 1e-9  # m
TOL_RK4_ANGLE = 1e-5  # rad, rk4 at dt = 1e-3: error ~ C h⁴ T with C|ω|⁵ ≈ 1e3 gives a few 1e-7
# Allowed deviation of a measured convergence slope from the declared order (issue 2).
TOL_ORDER_SLOPE = 0.3
# R stays on SO(3) to round-off for the Lie-group methods: 1e5 steps × ~1e-16 per step, random walk.
TOL_SO3 = 1e-12


def thrown_scene(duration=10.0, dt=1e-3, output_dt=0.1, effects=("gravity",)):
    return scene_from_dict({
        "name": "thrown", "duration": duration, "dt": dt, "output_dt": output_dt, "effects": list(effects),
        "gravity": G.tolist(), "damping": {"linear": 0.1, "angular": 0.1},
        "bodies": [{"name": "b", "shape": "box", "size": [0.3, 0.4, 0.5], "mass": 1.0,
                    "inertia": J_FULL.tolist(), "position": X0.tolist(), "orientation": Q_TILT.tolist(),
                    "velocity": V0.tolist(), "angular_velocity": W0.tolist()}],
    })


@pytest.fixture(scope="module")
def independent_10s():
    scene = thrown_scene()
    t = output_times(scene.duration, scene.output_dt)
    x, R, w = independent.free_flight(J_FULL, Q_TILT, W0, X0, V0, G, t)
    return scene, t, x, R


@pytest.mark.parametrize("name", ["exact", "adaptive"])
def test_exact_and_adaptive_match_independent_solve(name, independent_10s):
    scene, t, x, R = independent_10s
    traj = rb.simulate(scene, integrator=name)
    np.testing.assert_allclose(traj.t, t)
    assert np.max(rotation_angle_between(traj.R[:, 0], R)) < TOL_EXACT_ANGLE
    assert np.max(np.linalg.norm(traj.x[:, 0] - x, axis=-1)) < TOL_EXACT_POS


def test_rk4_at_1ms_matches_independent_solve(independent_10s):
    scene, t, x, R = independent_10s
    traj = rb.simulate(scene, integrator="rk4", dt=1e-3)
    assert np.max(rotation_angle_between(traj.R[:, 0], R)) < TOL_RK4_ANGLE


@pytest.mark.parametrize("name", [n for n, it in INTEGRATORS.items() if it.fixed_step])
def test_measured_order_equals_declared_order(name):
    # 1 s of the tumbling body under gravity; error at t = 1 s against the exact solution.
    scene = thrown_scene(duration=1.0, output_dt=1.0)
    exact = rb.simulate(scene, integrator="exact")
    dts = [1e-2, 5e-3, 2.5e-3]
    errors = [rotation_angle_between(rb.simulate(scene, integrator=name, dt=dt).R[-1, 0], exact.R[-1, 0])
              for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert abs(slope - INTEGRATORS[name].order) < TOL_ORDER_SLOPE, (name, errors, slope)


# The tennis racket near the separatrix, 10 s at dt = 1e-3 against the exact flow (two flips). Measured: the
# lecture's rk4 1.0e-6 rad; rk4_body 7.2e-9 rad (20 s: 9.0e-9, MuJoCo's RK4 2.7e-9). rk4_body's error no longer
# falls with dt there (5.5e-9 / 9.0e-9 / 1.7e-8 at dt = 2e-3 / 1e-3 / 5e-4 over 20 s: it grows with the number
# of steps): round-off amplified by the flip, so the bound leaves a factor 4 above the measurement.
TOL_SEPARATRIX_RK4_BODY = 3e-8  # rad
SEPARATRIX_GAIN = 100  # rk4_body at least this much more accurate than rk4 there (measured 140)


def test_rk4_body_near_the_separatrix_beats_the_lectures_rk4():
    from validation import builtin

    scene = builtin.resolve("tennis-racket").replace(duration=10.0)
    exact = rb.simulate(scene, integrator="exact")
    err = {n: np.max(rotation_angle_between(rb.simulate(scene, integrator=n).R[:, 0], exact.R[:, 0]))
           for n in ("rk4", "rk4_body")}
    assert err["rk4_body"] < TOL_SEPARATRIX_RK4_BODY
    assert err["rk4"] > SEPARATRIX_GAIN * err["rk4_body"]


@pytest.mark.slow
def test_rk4_body_on_the_whole_racket_run_is_within_10x_of_mujocos_rk4():
    """Issue 9's figure, 20 s at dt = 1e-3: rk4_body 9.0e-9 rad, MuJoCo's RK4 2.7e-9 (measured). Its floor is
    round-off amplified by the flips, so it moves with anything that changes the rounding: projecting R
    every 1024 steps (which rk4_body does not need) raised it to 4.8e-8 and went unnoticed over 10 s."""
    from validation import builtin
    from validation.engines import run

    scene = builtin.resolve("tennis-racket")
    exact = rb.simulate(scene, integrator="exact")
    err = {label: np.max(rotation_angle_between(traj.R[:, 0], exact.R[:, 0])) for label, traj in (
        ("rk4_body", rb.simulate(scene, integrator="rk4_body", dt=1e-3)),
        ("mujoco rk4", run(scene, "mujoco", dt=1e-3, integrator="rk4")))}
    assert err["rk4_body"] <= 10 * err["mujoco rk4"], err


def test_rk4_body_keeps_world_L_to_fourth_order():
    """rk4_body integrates Λ = RᵀL in the body frame, so the world L = RΛ is not a state variable any more: it
    is kept to the method's order (measured slope 4.00, 1.7e-8 relative at dt = 1e-2 over 1 s), not to
    round-off as in the methods that step L itself."""
    system, s0 = _spin_system(J_FULL, W0)
    dts = [1e-2, 5e-3, 2.5e-3]
    errs = [np.linalg.norm(integrate("rk4_body", system, s0, np.array([0.0, 1.0]), dt)[-1].L - s0.L)
            / np.linalg.norm(s0.L) for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert abs(slope - 4) < TOL_ORDER_SLOPE, (errs, slope)


def test_rk4_body_is_the_quaternion_and_body_momentum_rk4():
    """One step against RK4 written out here on (q, Λ) for a torque-free body: q̇ = ½ q ⊗ (0, J0⁻¹Λ),
    Λ̇ = Λ × J0⁻¹Λ (Euler's equations), from scipy's quaternion conventions (not the integrator's helpers)."""
    from scipy.spatial.transform import Rotation

    J0 = J_FULL
    system, s0 = _spin_system(J0, W0)
    R0 = Rotation.from_quat([0.2, -0.1, 0.3, 0.9]).as_matrix()
    s0 = State(x=s0.x, R=R0[None], p=s0.p, L=(R0 @ J0 @ W0)[None])
    h = 1e-2

    def f(y):
        q, lam = y[:4], y[4:]
        w_b = np.linalg.solve(J0, lam)
        qw, qv = q[0], q[1:]
        qdot = 0.5 * np.concatenate([[-qv @ w_b], qw * w_b + np.cross(qv, w_b)])  # q ⊗ (0, ω_b)
        return np.concatenate([qdot, np.cross(lam, w_b)])

    xyzw = Rotation.from_matrix(R0).as_quat()
    y = np.concatenate([[xyzw[3]], xyzw[:3], R0.T @ s0.L[0]])
    k1 = f(y)
    k2 = f(y + h / 2 * k1)
    k3 = f(y + h / 2 * k2)
    k4 = f(y + h * k3)
    y1 = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    q1 = y1[:4] / np.linalg.norm(y1[:4])
    R1 = Rotation.from_quat([q1[1], q1[2], q1[3], q1[0]]).as_matrix()
    s1 = INTEGRATORS["rk4_body"].step(system, s0, h)
    np.testing.assert_allclose(s1.R[0], R1, atol=1e-14)
    np.testing.assert_allclose(s1.L[0], R1 @ y1[4:], atol=1e-14)


def test_ranking_of_accuracy_at_equal_step():
    # At one step size: Euler is worst, the fourth-order methods best (as MuJoCo's tests rank them).
    scene = thrown_scene(duration=1.0, output_dt=1.0)
    exact = rb.simulate(scene, integrator="exact")
    err = {n: rotation_angle_between(rb.simulate(scene, integrator=n, dt=5e-3).R[-1, 0], exact.R[-1, 0])
           for n in ("euler", "splitting", "rk4")}
    assert err["rk4"] < err["splitting"] < err["euler"]


def _spin_system(J0, w, n_bodies=1):
    model = Model.from_bodies([f"b{i}" for i in range(n_bodies)], [1.0] * n_bodies, [J0] * n_bodies)
    L = np.tile(J0 @ w, (n_bodies, 1))
    return System(model), State(x=np.zeros((n_bodies, 3)), R=np.tile(np.eye(3), (n_bodies, 1, 1)),
                                p=np.zeros((n_bodies, 3)), L=L)


@pytest.mark.parametrize("name", ["rkmk4", "rk4_body", "splitting", "symplectic_euler"])
def test_lie_group_methods_keep_R_orthonormal(name):
    # 1e4 steps here; the 1e5-step version is test_lie_group_methods_keep_R_orthonormal_1e5 (slow).
    system, s0 = _spin_system(box_inertia(1.0, (0.1, 0.4, 0.8)), np.array([0.3, 5.0, 1.0]))
    states = integrate(name, system, s0, np.array([0.0, 10.0]), 1e-3)
    assert orthonormality_error(states[-1].R)[0] < TOL_SO3


@pytest.mark.slow
@pytest.mark.timeout(1800)
@pytest.mark.parametrize("name", ["rkmk4", "splitting"])
def test_lie_group_methods_keep_R_orthonormal_1e5(name):
    system, s0 = _spin_system(box_inertia(1.0, (0.1, 0.4, 0.8)), np.array([0.3, 5.0, 1.0]))
    t = np.linspace(0.0, 100.0, 11)
    states = integrate(name, system, s0, t, 1e-3)
    assert sum(output_steps(t, 1e-3)) == 100_000
    assert max(orthonormality_error(s.R)[0] for s in states) < TOL_SO3


def test_exact_keeps_R_orthonormal_over_1e5_steps_worth_of_time():
    scene = thrown_scene(duration=100.0, output_dt=1e-3, effects=())
    traj = rb.simulate(scene, integrator="exact")
    assert len(traj.t) == 100_001
    assert np.max(orthonormality_error(traj.R[:, 0])) < TOL_SO3


def test_lecture_euler_grows_R_exactly_as_the_closed_form():
    # A pure spin about a principal axis: ω = L/I stays constant under the slide's update, so after n steps
    # R = (I + h[ω]×)ⁿ R₀ and ‖RᵀR − I‖_F = √2 ((1 + h²|ω|²)ⁿ − 1) exactly.
    J0 = box_inertia(1.0, (0.1, 0.4, 0.8))
    w = np.array([0.0, 0.0, 4.0])  # about the minor axis z
    system, s0 = _spin_system(J0, w)
    h, n = 1e-2, 500
    t = h * np.arange(0, n + 1, 50)
    states = integrate("euler", system, s0, t, h)
    steps = np.round(t / h)
    closed = np.sqrt(2.0) * ((1 + h * h * 16.0) ** steps - 1)
    measured = np.array([orthonormality_error(s.R)[0] for s in states])
    # n ≤ 500 matrix products, each exact to ~1e-16 relative: the two agree to ~1e-13; 1e-9 is far above that
    # and far below any real deviation (one wrong step changes the result by h²|ω|² = 1.6e-3 relative).
    np.testing.assert_allclose(measured[1:], closed[1:], rtol=1e-9)
    assert measured[-1] > 1.0  # the body has visibly inflated: the error is not subtle


def test_lecture_euler_gains_energy_every_step():
    system, s0 = _spin_system(box_inertia(1.0, (0.1, 0.4, 0.8)), np.array([0.3, 5.0, 1.0]))
    t = np.linspace(0, 2, 201)
    states = integrate("euler", system, s0, t, 1e-2)
    E = np.array([s.energy(system.model)[0] for s in states])
    assert np.all(np.diff(E) > 0)


def test_splitting_keeps_world_L_exactly_and_energy_bounded():
    # Torque-free: splitting moves R with L fixed, so L is exact; its energy error oscillates without drift.
    system, s0 = _spin_system(box_inertia(1.0, (0.1, 0.4, 0.8)), np.array([0.3, 5.0, 1.0]))
    t = np.linspace(0, 200, 401)
    states = integrate("splitting", system, s0, t, 2e-2)
    E = np.array([s.energy(system.model)[0] for s in states])
    dE = np.abs(E / E[0] - 1)
    np.testing.assert_array_equal(states[-1].L, s0.L)
    # Bounded: the error of the last quarter is no larger than the maximum of the first quarter (times 2).
    assert dE[300:].max() < 2 * dE[:101].max()
    assert dE.max() < 1e-2  # second order, h|ω| = 0.1: of order (h|ω|)² = 1e-2 at most


def test_rk4_is_exact_for_the_ballistic_parabola():
    # x(t) is quadratic in t, and RK4 integrates polynomials of degree ≤ 4 exactly.
    model = Model.from_bodies(["b"], [2.0], [np.eye(3)])
    system = System(model, (Gravity(G),))
    s0 = State(x=X0[None], R=np.eye(3)[None], p=2.0 * V0[None], L=np.zeros((1, 3)))
    t = np.linspace(0, 1.0, 11)
    states = integrate("rk4", system, s0, t, 0.05)
    for ti, s in zip(t, states):
        # exact up to round-off of ~20 steps on |x| ~ 5 m: ~1e-14 m
        np.testing.assert_allclose(s.x[0], X0 + V0 * ti + 0.5 * G * ti**2, rtol=0, atol=1e-13)


def test_output_steps_never_exceed_dt():
    t = np.array([0.0, 0.1, 0.25, 0.26])
    k = output_steps(t, 0.03)
    assert np.all(np.diff(t) / k <= 0.03 + 1e-15)
    assert list(output_steps(np.array([0.0, 0.01, 0.02]), 1e-3)) == [10, 10]


def test_output_steps_stay_equal_late_in_a_long_run():
    """Output times 10⁴ periods out carry an ulp of t: each interval of exactly 10 dt still takes 10 steps
    (before the fix one in eight took 11, and a symplectic method's energy error jumped with the step)."""
    from reference.simulate import output_times

    T = 1.7320508075688772  # s: any period that is not a round binary number
    k = output_steps(output_times(1e4 * T, T / 4), T / 40)
    assert k.min() == k.max() == 10


def test_exact_refuses_damping():
    scene = thrown_scene(duration=1.0, effects=("damping",))
    with pytest.raises(rb.SimulationError, match="exact"):
        rb.simulate(scene, integrator="exact")


# --------------------------------------------------------------------------------------------------
# Damping alone: closed forms for position and orientation, so the order of x and R is measurable
# --------------------------------------------------------------------------------------------------

# Decay rates of the damped tumbling body, 1/s: large enough that c·h and k·h dominate the error terms, so
# that a wrong weight or stage of x, p or L shows up in the measured order.
C_LIN, K_ANG = 2.0, 1.0
DAMPED_T = 1.0  # s
ORDER_DTS = [1e-2, 5e-3, 2.5e-3]  # s; the errors stay well above round-off and the referee (~1e-12)


def damped_scene():
    return scene_from_dict({
        "name": "damped", "duration": DAMPED_T, "dt": 1e-3, "output_dt": DAMPED_T, "effects": ["damping"],
        "damping": {"linear": C_LIN, "angular": K_ANG},
        "bodies": [{"name": "b", "shape": "box", "size": [0.3, 0.4, 0.5], "mass": 1.0,
                    "inertia": J_FULL.tolist(), "position": X0.tolist(), "orientation": Q_TILT.tolist(),
                    "velocity": V0.tolist(), "angular_velocity": W0.tolist()}],
    })


def damped_position(t):
    """ṗ = −c p alone: p(t) = p0 e^(−ct), so x(t) = x0 + (p0/m)(1 − e^(−ct))/c."""
    return X0 + V0 * (1.0 - np.exp(-C_LIN * t)) / C_LIN


def damped_orientation(t):
    """τ = −k L alone: L(t) = L0 e^(−kt), hence ω = J⁻¹L = e^(−kt) R J0⁻¹ Rᵀ L0 and dR/dt = e^(−kt) [J⁻¹L0]× R.

    In the slowed clock s = (1 − e^(−kt))/k (ds/dt = e^(−kt)) this is dR/ds = [J⁻¹L0]× R: the torque-free
    motion from the same R0 and L0. So R(t) = R_free(s(t)), which the independent referee gives.
    """
    s = (1.0 - np.exp(-K_ANG * t)) / K_ANG
    R0 = independent.quaternion_matrix(Q_TILT)
    _, R, _ = independent.reference_solve(J_FULL, R0, R0.T @ W0, np.array([s]))
    return R[-1]


@pytest.fixture(scope="module")
def damped_runs():
    """Final x and R of every fixed-step method at every step of ORDER_DTS (shared by the two order tests)."""
    scene = damped_scene()
    out = {}
    for name in (n for n, it in INTEGRATORS.items() if it.fixed_step):
        for dt in ORDER_DTS:
            traj = rb.simulate(scene, integrator=name, dt=dt)
            out[name, dt] = traj.x[-1, 0], traj.R[-1, 0]
    return out


# DOP853 at rtol = atol = 1e-13 is good to ~1e-12 (rad, m) over 1 s, like the referee: room for both.
TOL_DAMPED_ADAPTIVE = 1e-10


def test_damped_rotation_is_the_torque_free_rotation_in_a_slowed_clock():
    # The closed forms above against a tight adaptive solve of the full equations of motion.
    traj = rb.simulate(damped_scene(), integrator="adaptive", rtol=1e-13, atol=1e-13)
    assert rotation_angle_between(traj.R[-1, 0], damped_orientation(DAMPED_T)) < TOL_DAMPED_ADAPTIVE
    assert np.linalg.norm(traj.x[-1, 0] - damped_position(DAMPED_T)) < TOL_DAMPED_ADAPTIVE


@pytest.mark.parametrize("name", [n for n, it in INTEGRATORS.items() if it.fixed_step])
def test_measured_order_of_position_under_damping_equals_declared_order(name, damped_runs):
    # Under constant gravity rk4 and splitting are exact for x; under damping ẋ = p/m varies, so every
    # weight and stage offset of x and p counts.
    errors = [np.linalg.norm(damped_runs[name, dt][0] - damped_position(DAMPED_T)) for dt in ORDER_DTS]
    slope = np.polyfit(np.log(ORDER_DTS), np.log(errors), 1)[0]
    assert abs(slope - INTEGRATORS[name].order) < TOL_ORDER_SLOPE, (name, errors, slope)


@pytest.mark.parametrize("name", [n for n, it in INTEGRATORS.items() if it.fixed_step])
def test_measured_order_of_orientation_under_damping_equals_declared_order(name, damped_runs):
    R_true = damped_orientation(DAMPED_T)
    errors = [rotation_angle_between(damped_runs[name, dt][1], R_true) for dt in ORDER_DTS]
    slope = np.polyfit(np.log(ORDER_DTS), np.log(errors), 1)[0]
    assert abs(slope - INTEGRATORS[name].order) < TOL_ORDER_SLOPE, (name, errors, slope)


# The two Euler methods under constant gravity have discrete closed forms: p_n = p0 + n h m g exactly, and
#   explicit Euler   x_N = x0 + h Σ_{n<N} p_n/m   = x0 + v0 T + ½ g T (T − h)
#   symplectic Euler x_N = x0 + h Σ_{1≤n≤N} p_n/m = x0 + v0 T + ½ g T (T + h)
# (T = N h). Both are first order, so only the sign of the ±½ g T h term tells "move with the new p" from
# "move with the old p". Tolerance: round-off of 100 steps on metre-scale positions.
TOL_DISCRETE_X = 1e-12  # m


@pytest.mark.parametrize("name, sign", [("euler", -1.0), ("symplectic_euler", +1.0)])
def test_euler_positions_follow_their_discrete_closed_form_under_gravity(name, sign):
    model = Model.from_bodies(["b"], [2.0], [J_FULL])
    system = System(model, (Gravity(G),))
    s0 = State(x=X0[None], R=np.eye(3)[None], p=2.0 * V0[None], L=np.zeros((1, 3)))
    h, T = 1e-2, 1.0
    states = integrate(name, system, s0, np.array([0.0, T]), h)
    np.testing.assert_allclose(states[-1].x[0], X0 + V0 * T + 0.5 * G * T * (T + sign * h),
                               rtol=0, atol=TOL_DISCRETE_X)


def test_splitting_is_exact_for_the_ballistic_parabola():
    # Half kick, drift, half kick is velocity Verlet for the COM: x ← x + h (v + h g/2) is the exact
    # increment of a parabola, so x(t) = x0 + v0 t + ½ g t² to round-off at any step.
    model = Model.from_bodies(["b"], [2.0], [J_FULL])
    system = System(model, (Gravity(G),))
    s0 = State(x=X0[None], R=np.eye(3)[None], p=2.0 * V0[None], L=np.zeros((1, 3)))
    t = np.linspace(0, 1.0, 11)
    states = integrate("splitting", system, s0, t, 0.05)
    for ti, s in zip(t, states):
        np.testing.assert_allclose(s.x[0], X0 + V0 * ti + 0.5 * G * ti**2, rtol=0, atol=TOL_DISCRETE_X)


# --------------------------------------------------------------------------------------------------
# Splitting against the exact rotation for random bodies
# --------------------------------------------------------------------------------------------------

# A body whose principal frame from numpy's eigh (on J0⁻¹, as Model.principal_axes calls it) has det V = −1:
# the racket box with its long edge along x, turned by 0.3 rad about z so that J0 is not diagonal (a diagonal
# J0 keeps V = I and never reaches eigh). eigh sorts 1/I ascending: an odd permutation of the axes.
J_EIGH_REFLECTION = (lambda R: R @ box_inertia(1.0, (0.8, 0.4, 0.1)) @ R.T)(
    Rotation.from_rotvec([0.0, 0.0, 0.3]).as_matrix())
# Strang splitting is second order: each step errs by O(h³Ω³), where Ω = |L|/I_min bounds every rate
# L̄ₖ/Iₖ of the sub-flows, so after time T the angle error is ≤ C (hΩ)² ΩT. C = 1 is a generous constant
# for the double commutators of the BCH remainder (over 300 random bodies the measured C is below 0.1).
C_STRANG = 1.0
STRANG_STEPS = 100  # steps over T = 1/Ω: hΩ = 0.01, ΩT = 1, bound 1e-4 rad


@settings(max_examples=25)
@given(spd_inertias(), rotations(), unit_vectors(), st.floats(0.5, 5.0))
@example(J_EIGH_REFLECTION, np.eye(3), np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8]), 3.0)
# found by hypothesis: a symmetric body with 1e-18 of round-off off the diagonal of J0, spun about a
# transverse (major) axis; the exact rotation did not turn at all (free_rotation.TOL_NEARLY_STEADY)
@example(np.array([[8.46354167e-02, 0.0, -1.40223481e-18], [0.0, 2.60416667e-03, 0.0],
                   [-1.40223481e-18, 0.0, 8.46354167e-02]]), np.eye(3), np.array([0.0, 0.0, 1.0]), 1.0)
def test_splitting_matches_the_exact_rotation_to_second_order(J0, R0, axis, speed):
    model = Model.from_bodies(["b"], [1.0], [J0])
    L = R0 @ J0 @ R0.T @ (speed * axis)  # L = J ω
    s0 = State(x=np.zeros((1, 3)), R=R0[None], p=np.zeros((1, 3)), L=L[None])
    omega_max = np.linalg.norm(L) / np.linalg.eigvalsh(J0)[0]  # Ω = |L| / I_min
    T = 1.0 / omega_max
    h = T / STRANG_STEPS
    t = np.array([0.0, T])
    R_split = integrate("splitting", System(model), s0, t, h)[-1].R[0]
    R_exact = integrate("exact", System(model), s0, t, h)[-1].R[0]
    assert rotation_angle_between(R_split, R_exact) <= C_STRANG * (h * omega_max) ** 2 * omega_max * T


def test_the_example_body_has_a_reflected_eigh_frame():
    # Keeps the @example above meaningful: if numpy's eigh ever returns det +1 here, pick another body.
    model = Model.from_bodies(["b"], [1.0], [J_EIGH_REFLECTION])
    assert np.linalg.det(np.linalg.eigh(model.J0_inv)[1])[0] < 0
    assert not model.frames_principal  # so the splitting goes through eigh's frame, turned to det V = +1
    V, inv_I = model.principal_axes
    assert np.linalg.det(V[0]) > 0
    np.testing.assert_allclose(V[0] @ np.diag(inv_I[0]) @ V[0].T, model.J0_inv[0], atol=1e-12)


def test_principal_axes_of_a_body_given_in_its_principal_frame_are_its_own():
    model = Model.from_bodies(["box", "wall"], [1.0, 1.0], [box_inertia(1.0, (0.8, 0.4, 0.1)), np.eye(3)],
                              static=[False, True])
    V, inv_I = model.principal_axes
    assert model.frames_principal
    np.testing.assert_array_equal(V, np.tile(np.eye(3), (2, 1, 1)))
    np.testing.assert_array_equal(inv_I[0], np.diagonal(model.J0_inv[0]))
    np.testing.assert_array_equal(inv_I[1], 0.0)  # static: no inverse inertia
    lam = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    np.testing.assert_allclose(model.body_rate(lam), np.einsum("nij,nj->ni", model.J0_inv, lam), rtol=1e-15)


# --------------------------------------------------------------------------------------------------
# adaptive: the tolerances reach solve_ivp
# --------------------------------------------------------------------------------------------------

# DOP853's global error follows its error scale atol + rtol|y| (y: metre-, radian- and unit-scale numbers
# here). Loosening either tolerance from 1e-11 to 1e-4 must cost far more than 3 decades of accuracy
# (it costs ~7); the tight run must be near its tolerance.
TOL_ADAPTIVE_TIGHT = 1e-8  # rad over 2 s at rtol = atol = 1e-11
ADAPTIVE_LOOSE_FACTOR = 1e3


@pytest.mark.parametrize("loose", ["rtol", "atol"])
def test_loose_adaptive_tolerance_gives_a_much_larger_error(loose):
    scene = thrown_scene(duration=2.0, output_dt=0.1)
    exact = rb.simulate(scene, integrator="exact")
    tight = dict(rtol=1e-11, atol=1e-11)
    errors = {}
    for label, options in (("tight", tight), ("loose", {**tight, loose: 1e-4})):
        traj = rb.simulate(scene, integrator="adaptive", **options)
        errors[label] = np.max(rotation_angle_between(traj.R[:, 0], exact.R[:, 0]))
    assert errors["tight"] < TOL_ADAPTIVE_TIGHT
    assert errors["loose"] > ADAPTIVE_LOOSE_FACTOR * errors["tight"], errors


def test_adaptive_stops_when_the_derivative_takes_R_off_SO3(monkeypatch):
    """A skew matrix with one wrong sign makes Ṙ = [ω]× R grow R toward a blow-up in finite time; DOP853
    then shrinks its step without end (the whole suite once ran past 4 minutes on it). The solve stops at
    ‖RᵀR − I‖ = ADAPTIVE_SO3_LIMIT with an error naming the body, well within a second of simulated time."""
    import reference.dynamics as dynamics
    from reference.algebra import skew

    def wrong_skew(a):
        A = skew(a)
        A[..., 2, 0] = -A[..., 2, 0]  # one sign wrong: [a]× no longer antisymmetric
        return A

    monkeypatch.setattr(dynamics, "skew", wrong_skew)
    with pytest.raises(rb.SimulationError, match=r"body 'b' left SO\(3\).*derivative is wrong") as info:
        rb.simulate(thrown_scene(duration=2.0), integrator="adaptive")
    assert float(re.search(r"at t = ([0-9.e-]+) s", str(info.value)).group(1)) < 1.0


def test_adaptive_gives_up_after_its_evaluation_budget(monkeypatch):
    import reference.integrators as integrators

    monkeypatch.setattr(integrators, "ADAPTIVE_MAX_EVALUATIONS", 50)
    with pytest.raises(rb.SimulationError, match="gave up at t = .* after 5e\\+01 evaluations"):
        rb.simulate(thrown_scene(duration=2.0), integrator="adaptive")


@given(spd_inertias(), rotations(), st.floats(0.5, 3.0), st.floats(0.1, 2.0), st.floats(1e-3, 5e-2),
       st.integers(0, 2**32 - 1))
@settings(max_examples=40, deadline=None)
def test_symplectic_euler_step_is_its_update_written_out(J0, R0, m, c_ang, h, seed):
    """One step of symplectic Euler under a torque (angular damping τ = −c L) against the update written out
    here with scipy's matrix exponential: p₁ = p₀ + h f, L₁ = L₀ + h τ, x₁ = x₀ + h p₁/m,
    R₁ = expm(h [ω]×) R₀ with ω = R₀ J0⁻¹ R₀ᵀ L₁ — the kicked L, not L₀. Under a torque the two differ at
    O(h² c |ω|) per step, the size of the method's own error, so an order test cannot tell them apart."""
    from scipy.linalg import expm

    from reference.algebra import skew
    from reference.effects import Damping

    gen = np.random.default_rng(seed)
    model = Model.from_bodies(["b"], [m], [J0])
    system = System(model, (Gravity(np.array([0.0, 0.0, -9.81])), Damping(0.3, c_ang)))
    s0 = State(x=gen.normal(size=(1, 3)), R=R0[None], p=gen.normal(size=(1, 3)), L=gen.normal(size=(1, 3)) * 2.0)
    s1 = INTEGRATORS["symplectic_euler"].step(system, s0, h)

    f = m * np.array([0.0, 0.0, -9.81]) - 0.3 * s0.p[0]
    tau = -c_ang * s0.L[0]
    p1 = s0.p[0] + h * f
    L1 = s0.L[0] + h * tau
    omega = R0 @ np.linalg.solve(J0, R0.T @ L1)
    np.testing.assert_allclose(s1.p[0], p1, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(s1.L[0], L1, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(s1.x[0], s0.x[0] + h * p1 / m, rtol=1e-14, atol=1e-14)
    # Rodrigues' formula and scipy's expm (Padé with scaling and squaring) each round to ~1e-16 per unit of
    # the angle h|ω| (up to ~30 rad here), squaring included: 1e-14 (1 + h|ω|)²; the old-L mutant is off by
    # h² c |ω| ≥ 1e-7
    angle = h * np.linalg.norm(omega)
    np.testing.assert_allclose(s1.R[0], expm(h * skew(omega)) @ R0, rtol=0, atol=1e-14 * (1.0 + angle) ** 2)


@pytest.mark.parametrize("name", [n for n, it in INTEGRATORS.items() if it.fixed_step])
def test_march_records_the_same_samples_stacked_as_state_by_state(name):
    """``integrate(..., stacked=True)`` writes each sample into a StateSeries as the run goes (no State kept);
    its samples are bit for bit the States of the unstacked run, over uneven output intervals and past the
    SO(3) projection of step SO3_PROJECTION_STEPS."""
    from reference.integrators import SO3_PROJECTION_STEPS, StateSeries

    model = Model.from_bodies(["a", "b"], [1.0, 2.0], [J_FULL, box_inertia(2.0, [0.1, 0.4, 0.8])])
    R = Rotation.random(2, random_state=3).as_matrix()
    s0 = State(x=np.zeros((2, 3)), R=R, p=np.array([[1.0, 0.0, 8.0], [0.0, 2.0, 0.0]]),
               L=np.array([[0.1, -0.2, 0.3], [0.5, 0.4, -0.2]]))
    system = System(model, (Gravity(G),))
    dt = 1e-3
    t_out = np.concatenate([[0.0, 0.0105, 0.5], np.linspace(0.6, (SO3_PROJECTION_STEPS + 40) * dt, 7)])
    listed = integrate(name, system, s0, t_out, dt)
    stacked = integrate(name, system, s0, t_out, dt, stacked=True)
    assert isinstance(stacked, StateSeries) and stacked.x.shape == (len(t_out), 2, 3)
    for field, a in zip(StateSeries._fields, stacked):
        assert np.array_equal(a, StateSeries.of(listed)[StateSeries._fields.index(field)]), field
        assert not np.shares_memory(a, getattr(s0, field))  # copied in: the series owns its samples
