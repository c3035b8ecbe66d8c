"""The engine adapters: the same scene in MuJoCo and pybullet, checked against closed forms and the exact flow.

Each test states the physical setup, then asserts a property with a named tolerance that says where it comes
from. Measured figures (``python -m pytest tests/test_engines.py -s`` prints them) are in docs/engines.md.

The body used for rotation is the "spinning-projectile" box: a full (non-diagonal) inertia matrix, tilted,
tumbling about no principal axis.
"""

import numpy as np
import pytest

import reference as rb
from reference.algebra import rotation_angle_between
from reference.scene import scene_from_dict
from validation import builtin, engines
from validation.engines import EngineError

# --- scenes -------------------------------------------------------------------------------------------------

FULL_INERTIA = [[0.034, 0.004, -0.003], [0.004, 0.028, 0.005], [-0.003, 0.005, 0.021]]  # kg m², not diagonal
TILT = [0.8988771, 0.2996257, -0.1997505, 0.2496881]  # (w, x, y, z)
OMEGA0 = [2.0, -3.0, 6.0]  # rad/s, world: about no principal axis
G = np.array([0.0, 0.0, -9.81])
GROUND = {"name": "ground", "shape": "plane", "position": [0.0, 0.0, -50.0], "normal": [0.0, 0.0, 1.0]}


def _scene(name, bodies, effects=(), duration=1.0, dt=1e-3, **extra):
    return scene_from_dict({"name": name, "duration": duration, "dt": dt, "output_dt": 1e-2,
                            "effects": list(effects), "bodies": bodies, **extra})


def tumbling_body(**changes):
    body = {"name": "body", "shape": "box", "size": [0.3, 0.4, 0.5], "mass": 1.3, "inertia": FULL_INERTIA,
            "position": [0.5, -0.2, 1.0], "orientation": TILT, "velocity": [0.0, 0.0, 0.0],
            "angular_velocity": OMEGA0}
    body.update(changes)
    return body


def ballistic_scene():
    """A non-spinning box thrown under gravity, next to a static plane far below (never touched: no contact)."""
    box = {"name": "box", "shape": "box", "size": [0.1, 0.2, 0.3], "mass": 2.0, "position": [0.0, 1.0, 2.0],
           "velocity": [3.0, -1.0, 8.0]}
    return _scene("ballistic", [box, GROUND], effects=["gravity"], duration=2.0, gravity=G.tolist())


def torque_free_scene(duration=2.0):
    return _scene("tumbling", [tumbling_body()], duration=duration)


# --- engines and the orders of their integrators ----------------------------------------------------------------

# (engine, options, global order of its method on free flight)
FIRST_ORDER = [
    ("pybullet", {}),  # btMultiBody: semi-implicit Euler, explicit gyroscopic term
    ("pybullet", {"maximal_coordinates": True}),  # btRigidBody: semi-implicit Euler, implicit gyroscopic term
    ("mujoco", {"integrator": "Euler"}),  # semi-implicit Euler
]
FOURTH_ORDER = [("mujoco", {"integrator": "RK4"})]
ALL = FOURTH_ORDER + FIRST_ORDER


def _needs(engine):
    pytest.importorskip(engine, reason=f"{engine} is not installed: its adapter cannot be tested")


def _id(case):
    engine, options = case
    return engine + "".join(f"-{k}={v}" for k, v in options.items())


# --- tolerances ------------------------------------------------------------------------------------------------

# Round-off: a few hundred ulps of the largest magnitude involved (eigen-decomposition of J0, quaternion
# conversions, and ~2000 additions of the time stepping).
TOL_ROUNDOFF = 1e-11


def first_order_bound(omega, J0, T, dt):
    """Leading global error of a first-order method on the free rotation, rad: ½ κ |ω|² T dt.

    One step of a first-order method errs by ½ h² |ω̇| in angle; Euler's equations give
    |ω̇| = |J0⁻¹ ((J0 ω) × ω)| ≤ κ |ω|² with κ = I_max/I_min the condition number of J0; over T/h steps the
    errors add up to at most ½ κ |ω|² T h (growth of earlier errors is of higher order for these T).
    """
    I = np.linalg.eigvalsh(J0)
    return 0.5 * (I[-1] / I[0]) * np.dot(omega, omega) * T * dt


def fourth_order_bound(omega, T, dt):
    """A generous bound on RK4's global error, rad: (|ω| dt)⁴ |ω| T (an error constant of 1 per unit of phase).

    Loose on purpose (the true constant is far below 1); the sharp check is the order test, which asserts
    that halving dt divides the error by 2⁴.
    """
    w = np.linalg.norm(omega)
    return (w * dt) ** 4 * w * T


# --- ballistic flight ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", ALL, ids=_id)
def test_ballistic_box_follows_the_parabola(case):
    """A box thrown without spin: x(t) = x0 + v0 t + ½ g t².

    RK4 integrates a quadratic exactly (to round-off). Semi-implicit Euler (v ← v + h g, then x ← x + h v)
    gives x_n = x0 + v0 t + ½ g t² + ½ g h t exactly: its error is the bias ½ |g| dt t, at most ½ |g| dt T.
    """
    engine, options = case
    _needs(engine)
    scene = ballistic_scene()
    traj = engines.run(scene, engine, **options)
    i = traj.index("box")
    t = traj.t[:, None]
    x0, v0 = scene.bodies[0].position, scene.bodies[0].velocity
    closed = x0 + v0 * t + 0.5 * G * t**2
    error = np.abs(traj.x[:, i] - closed).max()
    scale = np.abs(closed).max()
    if options.get("integrator") == "RK4":
        assert error <= TOL_ROUNDOFF * scale
    else:
        bound = 0.5 * np.linalg.norm(G) * scene.dt * scene.duration  # ½ |g| dt T
        assert error <= bound * (1 + 1e-6) + TOL_ROUNDOFF * scale
        # and the error is exactly that bias, ½ g dt t, not just below it
        assert np.allclose(traj.x[:, i], closed + 0.5 * G * scene.dt * t, rtol=0, atol=TOL_ROUNDOFF * scale)
    print(f"\n{_id(case)}: ballistic max |x - closed form| = {error:.3e} m")
    # the static plane is recorded where it is, with zero momenta
    g = traj.index("ground")
    assert np.all(traj.x[:, g] == scene.bodies[1].position) and not np.any(traj.p[:, g]) and not np.any(traj.L[:, g])


# --- torque-free rotation of a general body ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def exact_tumbling():
    return rb.simulate(torque_free_scene(), integrator="exact")


@pytest.mark.parametrize("case", ALL, ids=_id)
def test_torque_free_spin_matches_the_exact_flow(case, exact_tumbling):
    """A tilted box with a full inertia matrix tumbling freely for 2 s, against the exact torque-free flow.

    The orientation error stays within the leading error of the engine's method (see the bounds above).
    """
    engine, options = case
    _needs(engine)
    scene = torque_free_scene()
    traj = engines.run(scene, engine, **options)
    error = rotation_angle_between(traj.R, exact_tumbling.R).max()
    J0 = np.asarray(FULL_INERTIA)
    if options.get("integrator") == "RK4":
        bound = fourth_order_bound(OMEGA0, scene.duration, scene.dt)
    else:
        bound = first_order_bound(OMEGA0, J0, scene.duration, scene.dt)
    print(f"\n{_id(case)}: max orientation error vs exact over {scene.duration} s at dt = {scene.dt}: "
          f"{error:.3e} rad (bound {bound:.1e})")
    assert error <= bound


@pytest.mark.parametrize("case", ALL, ids=_id)
def test_orientation_error_shrinks_with_the_order_of_the_method(case):
    """Halving dt divides the error by 2^order: 2 for semi-implicit Euler, 16 for RK4.

    The ratio of a method of order q is 2^q (1 + O(dt)); ±20 % allows for the O(dt) correction at these steps.
    dt is taken large enough (1e-2, 5e-3) that RK4's error is far above round-off.
    """
    engine, options = case
    _needs(engine)
    order = 4 if options.get("integrator") == "RK4" else 1
    scene = torque_free_scene(duration=1.0)
    errors = []
    for dt in (1e-2, 5e-3):
        exact = rb.simulate(scene, integrator="exact", dt=dt)
        errors.append(rotation_angle_between(engines.run(scene, engine, dt=dt, **options).R, exact.R).max())
    ratio = errors[0] / errors[1]
    print(f"\n{_id(case)}: error ratio dt 1e-2 / 5e-3 = {ratio:.2f} (order {order}: {2**order})")
    assert 0.8 * 2**order <= ratio <= 1.2 * 2**order


@pytest.mark.parametrize("case", ALL, ids=_id)
def test_torque_free_spin_conserves_L_and_energy_to_the_order_of_the_method(case):
    """World L and the kinetic energy are constant in the torque-free motion; the engines keep them to their order.

    RK4 (MuJoCo): within the fourth-order bound. Semi-implicit Euler: within the first-order bound, and with the
    drift of its gyroscopic handling documented in docs/engines.md: explicit (pybullet multibody, MuJoCo Euler)
    gains energy, implicit (pybullet maximal coordinates) loses it.
    """
    engine, options = case
    _needs(engine)
    scene = torque_free_scene()
    traj = engines.run(scene, engine, **options)
    L = traj.L[:, 0]
    E = traj.kinetic_energy()[:, 0]
    dL = np.linalg.norm(L - L[0], axis=1).max() / np.linalg.norm(L[0])
    dE = E[-1] / E[0] - 1
    print(f"\n{_id(case)}: max |L - L0|/|L0| = {dL:.2e}, E(T)/E(0) - 1 = {dE:+.2e}")
    if options.get("integrator") == "RK4":
        bound = fourth_order_bound(OMEGA0, scene.duration, scene.dt)
        assert dL <= bound and abs(dE) <= bound
        return
    bound = first_order_bound(OMEGA0, np.asarray(FULL_INERTIA), scene.duration, scene.dt)
    assert dL <= bound and abs(dE) <= bound
    if options.get("maximal_coordinates"):
        assert dE < 0  # implicit gyroscopic step: dissipative
    else:
        assert dE > 0  # explicit gyroscopic step: energy grows


@pytest.mark.parametrize("case", ALL, ids=_id)
def test_tennis_racket_flips_so_the_gyroscopic_term_is_included(case):
    """A spin about the intermediate axis turns over at about 1.9 s — but only if ω × Jω is integrated.

    Without the gyroscopic term a torque-free body would keep ω constant in the body frame and never flip.
    """
    engine, options = case
    _needs(engine)
    scene = builtin.resolve("tennis-racket")
    traj = engines.run(scene, engine, duration=3.0, **options)
    w_y = traj.body_omega()[:, 0, 1]
    assert w_y[0] > 4.9 and w_y.min() < -4.9  # ω_y has reversed: the flip


# --- frames ----------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("engine", ["mujoco", "pybullet"])
def test_world_angular_velocity_round_trips_through_the_engine(engine):
    """A tilted body with a non-diagonal J0: ω (world) in equals ω read back from the engine at t = 0.

    Catches a wrong frame anywhere on the way (MuJoCo's body-frame qvel, pybullet's principal base frame).
    """
    _needs(engine)
    scene = _scene("round-trip", [tumbling_body(velocity=[1.0, 2.0, -3.0])], duration=0.01)
    traj = engines.run(scene, engine)
    s0 = scene.initial_state()
    assert np.allclose(traj.omega()[0, 0], OMEGA0, rtol=0, atol=TOL_ROUNDOFF)
    assert np.allclose(traj.L[0], s0.L, rtol=0, atol=TOL_ROUNDOFF)
    assert np.allclose(traj.R[0], s0.R, rtol=0, atol=TOL_ROUNDOFF)
    assert np.allclose(traj.x[0], s0.x, rtol=0, atol=TOL_ROUNDOFF)
    assert np.allclose(traj.p[0], s0.p, rtol=0, atol=TOL_ROUNDOFF)


# --- damping -----------------------------------------------------------------------------------------------------


def damped_scene():
    return _scene("damped-tumbling", [tumbling_body(velocity=[2.0, 0.0, 1.0])], effects=["damping"],
                  duration=1.0, damping={"linear": 0.5, "angular": 0.3})


def test_mujoco_per_dof_damping_in_the_principal_frame_is_exact():
    """f = −c p, τ = −k L on an anisotropic body: MuJoCo's joint damping d = c m, k Iᵢ in the principal frame.

    With RK4 the result is the reference's exact ODE to fourth order, so the error against an adaptive
    (rtol 1e-12) reference is within the fourth-order bound; a mapping that were wrong for anisotropic bodies
    would err by O(k |ω| T) ≈ 0.2 rad.
    """
    _needs("mujoco")
    scene = damped_scene()
    ref = rb.simulate(scene, integrator="adaptive")
    traj = engines.run(scene, "mujoco")
    error = rotation_angle_between(traj.R, ref.R).max()
    dL = np.abs(traj.L - ref.L).max() / np.abs(ref.L).max()
    print(f"\nmujoco RK4 damped: orientation error {error:.2e} rad, L error {dL:.2e}")
    bound = fourth_order_bound(OMEGA0, scene.duration, scene.dt)
    assert error <= bound and dL <= bound
    assert np.abs(traj.p - ref.p).max() <= bound * np.abs(ref.p).max()


def test_pybullet_damping_as_external_force_is_first_order():
    """pybullet: the scene's damping applied as external force and torque each step is first order in dt.

    The error against the adaptive reference halves when dt halves (±20 %), which also shows that the torque
    goes in the world frame (a frame error would not shrink with dt).
    """
    _needs("pybullet")
    scene = damped_scene()
    errors = []
    for dt in (2e-3, 1e-3):
        ref = rb.simulate(scene, integrator="adaptive", dt=dt)
        traj = engines.run(scene, "pybullet", dt=dt)
        errors.append(np.abs(traj.L - ref.L).max() / np.abs(ref.L).max())
    ratio = errors[0] / errors[1]
    print(f"\npybullet damped: L errors {errors[0]:.2e}, {errors[1]:.2e}, ratio {ratio:.2f}")
    assert 1.6 <= ratio <= 2.4


# --- refusals, options and the record ---------------------------------------------------------------------------


@pytest.mark.parametrize("engine, options", [("mujoco", {"integrator": "verlet"}), ("mujoco", {"substeps": 2}),
                                             ("pybullet", {"integrator": "RK4"}), ("nonsense", {})])
def test_unknown_engine_or_option_is_an_engine_error(engine, options):
    if engine != "nonsense":
        _needs(engine)
    with pytest.raises(EngineError):
        engines.run(torque_free_scene(duration=0.01), engine, **options)


@pytest.mark.parametrize("engine", ["mujoco", "pybullet"])
def test_trajectory_records_engine_and_settings(engine, tmp_path):
    _needs(engine)
    scene = torque_free_scene(duration=0.05)
    traj = engines.run(scene, engine)
    reference = rb.simulate(scene)
    assert np.array_equal(traj.t, reference.t) and traj.names == reference.names
    for key in ("engine", "engine_version", "integrator", "dt", "versions", "scene"):
        assert key in traj.meta
    assert traj.meta["engine"] == engine and traj.meta["versions"][engine] == traj.meta["engine_version"]
    assert np.array_equal(traj.m, scene.model().m) and np.array_equal(traj.J0, scene.model().J0)
    traj.save(tmp_path / "t.npz")
    back = rb.Trajectory.load(tmp_path / "t.npz")
    assert back.meta["engine"] == engine and np.array_equal(back.R, traj.R)


def test_explain_names_every_translation_choice():
    scene = builtin.resolve("spinning-projectile")
    mj = engines.explain(scene, "mujoco")
    pb = engines.explain(scene, "pybullet")
    for word in ("principal", "BODY frame", "RK4", "gravity", "damping", "cannot represent"):
        assert word in mj
    for word in ("principal", "localInertiaDiagonal", "linearDamping = angularDamping = 0", "gyroscopic",
                 "fixedTimeStep", "cannot represent"):
        assert word in pb


def test_reference_engine_is_the_reference_simulator():
    scene = torque_free_scene(duration=0.05)
    a = engines.run(scene, "reference", integrator="rk4")
    b = rb.simulate(scene, integrator="rk4")
    assert np.array_equal(a.R, b.R) and a.meta["engine"] == "reference"


# --- engine choices from the command line -----------------------------------------------------------------------


@pytest.mark.parametrize("argv, message", [
    (["--engine", "mujoco", "--integrator", "verlet"], "allowed: rk4, euler, implicit, implicitfast"),
    (["--engine", "mujoco", "--set", "cone=round"], "elliptic | pyramidal"),
    (["--engine", "mujoco", "--set", "nonsense=1"], "allowed: cone, impratio"),
    (["--engine", "mujoco", "--set", "impratio=-1"], "impratio takes a number > 0"),
    (["--engine", "mujoco", "--set", "solref=1"], "2 numbers"),
    (["--engine", "pybullet", "--bodies", "soft"], "allowed: multibody, maximal"),
    (["--engine", "pybullet", "--integrator", "rk4"], "one integrator"),
    (["--engine", "pybullet", "--set", "numSolverIterations=2.5"], "a whole number >= 1"),
    (["--engine", "mujoco", "--bodies", "maximal"], "pybullet only"),
    (["--set", "cone=pyramidal"], "--set applies to --engine pybullet or mujoco only"),
])
def test_bad_engine_choices_are_one_line_listing_what_is_allowed(argv, message, capsys):
    from validation.cli import main

    assert main(["simulate", "ball-drop", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err


def test_chosen_settings_reach_the_engine_and_the_meta():
    _needs("mujoco")
    _needs("pybullet")
    scene = builtin.resolve("incline-slide").replace(duration=0.05)
    mj = engines.run(scene, "mujoco", integrator="euler", settings={"impratio": "5", "cone": "pyramidal"})
    assert mj.meta["engine_settings"]["given"] == {"impratio": 5.0, "cone": "pyramidal"}
    assert mj.meta["engine_settings"]["cone"] == "pyramidal" and mj.meta["integrator"] == "mujoco Euler"
    assert any("pyramidal" in a for a in mj.meta["approximate"])
    pb = engines.run(scene, "pybullet", bodies="maximal", settings={"numSolverIterations": 7})
    assert pb.meta["engine_settings"]["numSolverIterations"] == 7 and pb.meta["engine_settings"]["bodies"] == "maximal"
    assert "restitutionVelocityThreshold" in pb.meta["engine_settings"]


def test_pybullet_process_global_threshold_is_set_on_every_run():
    """contactBreakingThreshold is global in pybullet: a run after one with another value must not inherit it."""
    _needs("pybullet")
    scene = builtin.resolve("ball-drop").replace(duration=1.0)
    first = engines.run(scene, "pybullet")
    engines.run(scene, "pybullet", settings={"contactBreakingThreshold": 1e-4})
    again = engines.run(scene, "pybullet")
    assert np.array_equal(first.x, again.x)


@pytest.mark.parametrize("settings, message", [
    ({"contactERP": "nan"}, "contactERP takes a number >= 0"),
    ({"splitImpulsePenetrationThreshold": "inf"}, "a number finite"),
    ({"contactBreakingThreshold": 0.0}, "a number > 0"),
])
def test_pybullet_settings_reject_non_finite_and_zero(settings, message):
    from validation.engines import pybullet_adapter
    from validation.engines.settings import resolve

    with pytest.raises(EngineError, match=message):
        resolve("pybullet", pybullet_adapter.SETTINGS, settings)


@pytest.mark.parametrize("key, value", [("impratio", 0.0), ("impratio", "0"), ("solref", float("nan")),
                                        ("solref", [1.0, float("inf")]), ("solref", 0.02)])
def test_mujoco_settings_reject_zero_nan_and_wrong_shapes_through_the_api(key, value):
    from validation.engines import mujoco_adapter
    from validation.engines.settings import resolve

    with pytest.raises(EngineError) as info:
        resolve("mujoco", mujoco_adapter.SETTINGS, {key: value})
    assert "\n" not in str(info.value)


def test_pybullet_threshold_honours_an_explicit_resting_speed_of_zero():
    from dataclasses import replace

    from validation.engines import pybullet_adapter

    scene = builtin.resolve("ball-drop")
    scene = scene.replace(contact=replace(scene.contact, resting_speed=2e-3))
    params, _ = pybullet_adapter.engine_parameters(scene, 1e-3, {s.name: s.default for s in pybullet_adapter.SETTINGS})
    assert params["restitutionVelocityThreshold"] == 2e-3
