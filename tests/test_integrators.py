"""Integrators: declared orders, what each preserves, and agreement with an independent solve."""

import numpy as np
import pytest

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


@pytest.mark.parametrize("name", ["rkmk4", "splitting", "symplectic_euler"])
def test_lie_group_methods_keep_R_orthonormal(name):
    # 1e4 steps here; the 1e5-step version is test_lie_group_methods_keep_R_orthonormal_1e5 (slow).
    system, s0 = _spin_system(box_inertia(1.0, (0.1, 0.4, 0.8)), np.array([0.3, 5.0, 1.0]))
    states = integrate(name, system, s0, np.array([0.0, 10.0]), 1e-3)
    assert orthonormality_error(states[-1].R)[0] < TOL_SO3


@pytest.mark.slow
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
        np.testing.assert_allclose(s.x[0], X0 + V0 * ti + 0.5 * G * ti**2, rtol=0, atol=1e-13)


def test_output_steps_never_exceed_dt():
    t = np.array([0.0, 0.1, 0.25, 0.26])
    k = output_steps(t, 0.03)
    assert np.all(np.diff(t) / k <= 0.03 + 1e-15)
    assert list(output_steps(np.array([0.0, 0.01, 0.02]), 1e-3)) == [10, 10]


def test_exact_refuses_damping():
    scene = thrown_scene(duration=1.0, effects=("damping",))
    with pytest.raises(rb.SimulationError, match="exact"):
        rb.simulate(scene, integrator="exact")
