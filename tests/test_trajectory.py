"""The recorded trajectory and what it derives: kinetic energy, world and body angular velocity."""

import numpy as np
import pytest

import reference as rb
from reference.scene import scene_from_dict

from . import independent
from .test_state import J_FULL, M_BOX, Q_TILT, TOL_ROUNDOFF, V, W, hand_kinetic_energy

T_END, OUTPUT_DT = 1.0, 0.1  # s
# The exact free rotation against the independent referee (DOP853 at 1e-13): both good to ~1e-12 rad over
# 1 s; in ω, scaled by |ω| ≈ 7 rad/s, 1e-9 rad/s leaves ample room.
TOL_OMEGA = 1e-9  # rad/s


def free_scene():
    """The tilted tumbling box of tests/test_state.py in free flight, next to a static box."""
    return scene_from_dict({
        "name": "free", "duration": T_END, "dt": 1e-2, "output_dt": OUTPUT_DT, "effects": [],
        "bodies": [
            {"name": "box", "shape": "box", "size": [0.3, 0.4, 0.5], "mass": M_BOX, "inertia": J_FULL.tolist(),
             "orientation": Q_TILT.tolist(), "velocity": V.tolist(), "angular_velocity": W.tolist()},
            {"name": "ground", "shape": "box", "size": [1, 1, 1], "static": True, "position": [0, 0, -5]},
        ],
    })


@pytest.fixture(scope="module")
def traj():
    return rb.simulate(free_scene(), integrator="exact")


def test_kinetic_energy_is_half_m_v_squared_plus_half_omega_J_omega_at_every_sample(traj):
    # Free flight conserves T, so every sample must give the hand value of the initial data; the exact
    # integrator keeps it to round-off. The static box has none.
    expected = hand_kinetic_energy(M_BOX, J_FULL, independent.quaternion_matrix(Q_TILT), V, W)
    T = traj.kinetic_energy()
    assert T.shape == (len(traj.t), 2)
    np.testing.assert_allclose(T[:, 0], expected, rtol=TOL_ROUNDOFF)
    np.testing.assert_array_equal(T[:, 1], 0.0)


def test_kinetic_energy_is_the_same_from_the_saved_file(traj, tmp_path):
    traj.save(tmp_path / "t.npz")
    np.testing.assert_array_equal(rb.Trajectory.load(tmp_path / "t.npz").kinetic_energy(), traj.kinetic_energy())


def test_omega_at_t0_is_the_scene_angular_velocity(traj):
    np.testing.assert_allclose(traj.omega()[0, 0], W, rtol=TOL_ROUNDOFF)
    np.testing.assert_array_equal(traj.omega()[:, 1], 0.0)


def test_body_omega_is_R_transpose_times_world_omega(traj):
    R0 = independent.quaternion_matrix(Q_TILT)
    np.testing.assert_allclose(traj.body_omega()[0, 0], R0.T @ W, rtol=TOL_ROUNDOFF)
    # At every sample: ω_body = Rᵀ ω_world, written with an explicit transpose.
    world = traj.omega()
    by_hand = (np.swapaxes(traj.R, -1, -2) @ world[..., None])[..., 0]
    np.testing.assert_allclose(traj.body_omega(), by_hand, rtol=0, atol=TOL_ROUNDOFF * np.linalg.norm(W))


def test_body_omega_follows_the_independent_euler_equations(traj):
    # The referee integrates J0 ω̇ = (J0 ω) × ω for the body-frame ω directly.
    R0 = independent.quaternion_matrix(Q_TILT)
    w_body, _, _ = independent.reference_solve(J_FULL, R0, R0.T @ W, traj.t[1:])
    np.testing.assert_allclose(traj.body_omega()[1:, 0], w_body, rtol=0, atol=TOL_OMEGA)
