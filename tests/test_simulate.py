"""The simulation loop: the pipeline follows the scene's effects, and nothing undeclared is computed."""

import numpy as np
import pytest

import reference as rb
from reference import effects as effects_module
from reference.scene import scene_from_dict
from reference.simulate import output_times

BOX = {"name": "b", "shape": "box", "size": [0.2, 0.3, 0.5], "mass": 2.0, "position": [0, 0, 1],
       "velocity": [1.0, 0.0, 2.0], "angular_velocity": [0.5, 1.0, 3.0]}


def scene(effects=(), **extra):
    data = {"name": "s", "duration": 1.0, "dt": 1e-2, "effects": list(effects), "bodies": [dict(BOX)]}
    data.update(extra)
    return scene_from_dict(data)


def _forbid(monkeypatch, cls):
    def boom(self, model, state):
        raise AssertionError(f"{cls.__name__} was computed although the scene did not declare it")

    monkeypatch.setattr(cls, "force_torque", boom)


@pytest.mark.parametrize("integrator", ["euler", "rk4", "splitting", "adaptive", "exact"])
def test_undeclared_effects_are_never_computed(monkeypatch, integrator):
    # Free flight: neither gravity nor damping code may run, not even to return zero.
    _forbid(monkeypatch, effects_module.Gravity)
    _forbid(monkeypatch, effects_module.Damping)
    traj = rb.simulate(scene(), integrator=integrator)
    assert len(traj.t) == 101


def test_declared_effect_is_computed_and_the_other_is_not(monkeypatch):
    _forbid(monkeypatch, effects_module.Damping)
    traj = rb.simulate(scene(["gravity"]), integrator="rk4")
    # gravity acted: vz dropped by g·t
    assert traj.p[-1, 0, 2] == pytest.approx(2.0 * (2.0 - 9.81 * 1.0), rel=1e-12)


def test_collision_code_is_not_imported_for_free_flight():
    import sys

    sys.modules.pop("reference.collision.impulse", None)
    rb.simulate(scene(), integrator="rk4")
    assert "reference.collision.impulse" not in sys.modules


def test_explain_lists_stages_and_skipped_effects():
    text = rb.build_pipeline(scene(["gravity"]), "rk4").explain()
    assert "gravity: f = m g" in text
    assert "damping: not declared" in text
    assert "collision code is never entered" in text
    assert "rk4" in text


def test_friction_is_simulated_only_where_declared():
    # The same scene with and without "friction": μ reaches the contact settings only when declared, and the
    # explanation names Coulomb's law only then.
    with_mu = scene(["gravity", "contact", "friction"], contact={"restitution": 0.5, "friction": 0.3})
    without = scene(["gravity", "contact"], contact={"restitution": 0.5, "friction": 0.3})
    assert rb.build_pipeline(with_mu, "rk4").contact.friction == 0.3
    assert rb.build_pipeline(without, "rk4").contact.friction == 0.0
    assert "Coulomb" in rb.build_pipeline(with_mu, "rk4").explain()
    assert "Coulomb" not in rb.build_pipeline(without, "rk4").explain()


def test_damping_matches_its_closed_form():
    # f = −c p, τ = −c L alone: p(t) = p0 e^(−c t), L(t) = L0 e^(−c t) exactly; rk4 at h = 1e-2 is accurate
    # to (c h)⁴/120 per unit time ≈ 1e-12 relative.
    s = scene(["damping"], damping={"linear": 0.5, "angular": 0.3})
    traj = rb.simulate(s, integrator="rk4")
    t = traj.t[:, None]
    # rk4: relative error (c h)⁵/120 per step, ~3e-12 over 100 steps at c h = 5e-3; 1e-10 leaves room above it
    np.testing.assert_allclose(traj.p[:, 0], traj.p[0, 0] * np.exp(-0.5 * t), rtol=1e-10)
    np.testing.assert_allclose(traj.L[:, 0], traj.L[0, 0] * np.exp(-0.3 * t), rtol=1e-10)


@pytest.mark.parametrize("bad", [0.0, -1e-3, float("nan"), float("inf")])
def test_bad_dt_is_rejected(bad):
    with pytest.raises(rb.SimulationError, match="dt"):
        rb.simulate(scene(), dt=bad)


def test_bad_duration_is_rejected():
    with pytest.raises(rb.SimulationError, match="duration"):
        rb.simulate(scene(), duration=0.0)


def test_unknown_integrator_lists_the_known_ones():
    with pytest.raises(rb.SimulationError, match="known: euler"):
        rb.simulate(scene(), integrator="verlet")


def test_unknown_option_is_rejected():
    with pytest.raises(rb.SimulationError, match="rtol"):
        rb.simulate(scene(), integrator="rk4", rtol=1e-3)


def test_output_times_cover_the_duration():
    np.testing.assert_allclose(output_times(1.0, 0.25), [0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(output_times(1.0, 0.3), [0, 0.3, 0.6, 0.9, 1.0])


def test_same_input_same_output():
    a = rb.simulate(scene(["gravity"]), integrator="rkmk4")
    b = rb.simulate(scene(["gravity"]), integrator="rkmk4")
    np.testing.assert_array_equal(a.R, b.R)
    np.testing.assert_array_equal(a.x, b.x)


def test_trajectory_round_trip_and_meta(tmp_path):
    traj = rb.simulate(scene(["gravity"]), integrator="rk4")
    path = tmp_path / "out.npz"
    traj.save(path)
    back = rb.Trajectory.load(path)
    for name in ("t", "x", "R", "p", "L"):
        np.testing.assert_array_equal(getattr(back, name), getattr(traj, name))
    assert back.names == ("b",)
    assert back.meta["engine"] == "reference" and back.meta["integrator"] == "rk4"
    assert set(back.meta["versions"]) >= {"python", "numpy", "scipy"}
    with np.load(path) as raw:
        assert raw["x"].shape == (101, 1, 3) and raw["R"].shape == (101, 1, 3, 3)
    assert [p.name for p in tmp_path.iterdir()] == ["out.npz"]  # no temporary file left behind


def test_failed_save_leaves_nothing(tmp_path, monkeypatch):
    traj = rb.simulate(scene(), integrator="euler")

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", broken)
    with pytest.raises(OSError):
        traj.save(tmp_path / "out.npz")
    assert list(tmp_path.iterdir()) == []


TOL_TIME = 1e-14  # s: a few ulp of times ≤ 1 s (output times are k·output_dt, rounded once)
TOL_EULER_Z = 1e-12  # m: round-off of 20 Euler steps on metre-scale positions


@pytest.mark.parametrize("integrator", list(rb.INTEGRATORS))
def test_static_bodies_stay_put(integrator):
    # A static body has inverse mass and inertia 0: gravity gives it no force, so every integrator,
    # the closed-form "exact" included, must leave it where it is, unturned, with p = L = 0 exactly.
    s = scene_from_dict({"name": "s", "duration": 0.5, "dt": 1e-2, "effects": ["gravity"],
                         "bodies": [dict(BOX), {"name": "fixed", "shape": "box", "size": [1, 1, 1], "static": True,
                                                "position": [5, 0, 0]}]})
    traj = rb.simulate(s, integrator=integrator)
    np.testing.assert_array_equal(traj.x[:, 1], np.tile([5.0, 0, 0], (len(traj.t), 1)))
    np.testing.assert_array_equal(traj.R[:, 1], np.tile(np.eye(3), (len(traj.t), 1, 1)))
    np.testing.assert_array_equal(traj.p[:, 1], 0.0)
    np.testing.assert_array_equal(traj.L[:, 1], 0.0)
    assert traj.x[-1, 0, 2] < traj.x[0, 0, 2] + 2.0 * 0.5  # while the dynamic box does fall: z < z0 + vz t


def test_a_step_larger_than_output_dt_samples_every_step():
    # output_dt = 0.01 s but dt = 0.05 s: output falls back to every step, t = 0, 0.05, 0.10, … 1.0, and each
    # interval is one step of 0.05 s. Explicit Euler under gravity has the discrete closed form
    # z_N = z0 + vz T + ½ g T (T − h) (p exact, x moved with the old p), which pins h = 0.05 s.
    s = scene(["gravity"], output_dt=0.01)
    traj = rb.simulate(s, integrator="euler", dt=0.05)
    np.testing.assert_allclose(traj.t, 0.05 * np.arange(21), rtol=0, atol=TOL_TIME)
    assert traj.meta["output_dt"] == 0.05 and traj.meta["max_step"] == pytest.approx(0.05, rel=TOL_TIME)
    h, g = 0.05, -9.81
    z = 1.0 + 2.0 * traj.t + 0.5 * g * traj.t * (traj.t - h)
    np.testing.assert_allclose(traj.x[:, 0, 2], z, rtol=0, atol=TOL_EULER_Z)


def test_the_first_sample_that_is_not_finite_is_named_and_a_sum_that_overflows_is_not_one():
    """``_check_finite`` first sums each recorded array (one pass: a NaN or an infinity makes the sum non-finite)
    and searches sample by sample only when a sum is not finite; a sum can overflow with every value finite,
    and that search then finds nothing to report."""
    from reference.simulate import SimulationError, _check_finite
    from reference.trajectory import Trajectory

    T, N = 5, 3
    arrays = {"x": np.zeros((T, N, 3)), "R": np.tile(np.eye(3), (T, N, 1, 1)), "p": np.zeros((T, N, 3)),
              "L": np.zeros((T, N, 3))}

    def traj(**changed):
        return Trajectory(t=0.1 * np.arange(T), names=("a", "b", "c"), **{**arrays, **changed})

    huge = np.zeros((T, N, 3))
    huge[:, :, 0] = 1e308  # finite, but their sum is inf
    _check_finite(traj(x=huge))  # no error
    R = arrays["R"].copy()
    R[3, 1, 2, 0] = np.nan
    R[4, 2, 0, 0] = np.inf  # later: not the first
    with pytest.raises(SimulationError, match=r"body 'b' is no longer finite at t = 0\.3 s"):
        _check_finite(traj(R=R))
