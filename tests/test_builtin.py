"""The built-in scenes: each loads, resolve() finds scenes by name or path, and each scene sets up the physics
its description promises (the right axis, the right symmetry, the right effects).
"""

import pathlib

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reference.scene import SceneError, load_scene, scene_from_dict
from validation import builtin

FREE_FLIGHT = ["damped-spin", "major-axis-spin", "spinning-projectile", "symmetric-top", "tennis-racket",
               "tumbling-projectile"]
CONTACT = ["ball-drop", "ball-over-edge", "billiard-break", "bouncing-ball-05", "bouncing-ball-09", "box-corner-drop",
           "box-flat-drop", "box-resting", "boxes-edge-on-edge", "bullet-wall", "cradle-gaps", "cradle-touching",
           "elastic-ball"]
FRICTION = ["backspin-bounce", "ball-incline-flat", "box-off-slab", "box-pivot", "box-rocking", "box-slide-stop",
            "box-stack", "box-tipping", "incline-slide", "incline-stick", "incline-yawed", "sphere-roll"]
EXPECTED = sorted(FREE_FLIGHT + CONTACT + FRICTION)

# A built-in scene must stay cheap for a fixed-step run: rk4 in numpy takes some 100 µs a step for one body.
MAX_STEPS = 20_000
# ... except the one whose point is length: 200 elastic bounces take 171.5 s of simulated time.
LONG = {"elastic-ball": 171_500}
# The summary line (what `rigid scenes` prints) must fit a terminal next to the name.
MAX_SUMMARY = 100
# Values computed from scene data by a few float operations.
TOL_ROUNDOFF = 1e-12


def principal(J0):
    """Principal moments (ascending) and axes (columns) of a body inertia."""
    return np.linalg.eigh(J0)


def body_frame_omega(scene, i=0):
    """ω in the body frame, Rᵀ ω."""
    s0 = scene.initial_state()
    return s0.R[i].T @ scene.bodies[i].angular_velocity


def test_names_are_sorted_and_complete():
    assert builtin.scene_names() == EXPECTED
    assert [name for name, _ in builtin.describe()] == EXPECTED


@pytest.mark.parametrize("name", EXPECTED)
def test_every_builtin_loads_by_name(name):
    scene = builtin.resolve(name)
    assert scene.name == name
    assert scene.source == f"<builtin:{name}>"
    assert builtin.scene_path(name) == builtin.SCENES_DIR / f"{name}.toml"
    summary, _, details = scene.description.partition("\n")
    assert 0 < len(summary) <= MAX_SUMMARY and "\n" not in details and len(details) > 200
    assert round(scene.duration / scene.dt) <= LONG.get(name, MAX_STEPS)
    assert scene_from_dict(scene.to_dict()).to_dict() == scene.to_dict()


@pytest.mark.parametrize("name", FREE_FLIGHT)
def test_free_flight_scenes_have_no_contact(name):
    scene = builtin.resolve(name)
    assert "contact" not in scene.effects and scene.contact is None
    assert scene.integrator == "rk4" and (scene.dt, scene.output_dt) == (1e-3, 1e-2)
    assert all(not b.static for b in scene.bodies)


def test_resolve_accepts_paths_and_scenes(tmp_path):
    path = builtin.scene_path("tennis-racket")
    for given in (path, str(path)):
        scene = builtin.resolve(given)
        assert scene.name == "tennis-racket" and scene.source == str(given)
    assert builtin.resolve(scene) is scene
    # a file wins over a built-in name
    own = tmp_path / "tennis-racket"
    own.write_text(path.read_text().replace('name = "tennis-racket"', 'name = "mine"'))
    assert builtin.resolve(str(own)).name == "mine"


def test_resolve_rejects_unknown_names_listing_the_builtins():
    with pytest.raises(SceneError) as info:
        builtin.resolve("tenis-racket")
    assert info.value.file == "tenis-racket"
    assert "no such file, and not a built-in scene" in str(info.value)
    assert ", ".join(EXPECTED) in str(info.value)
    with pytest.raises(SceneError, match="no such built-in scene; built-in scenes: backspin-bounce, ball-drop"):
        builtin.scene_path("nope")
    with pytest.raises(SceneError, match="expected a Scene, a path"):
        builtin.resolve(42)


def test_resolve_reports_errors_in_a_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nduration = 1.0\ndt = 0.0\n')
    with pytest.raises(SceneError, match=r"bad.toml: field 'dt': must be a finite number > 0 s"):
        builtin.resolve(bad)


def test_scenes_ship_as_package_data():
    pyproject = (pathlib.Path(__file__).parents[1] / "pyproject.toml").read_text()
    assert '"scenes/*.toml"' in pyproject
    assert sorted(p.stem for p in builtin.SCENES_DIR.glob("*.toml")) == EXPECTED


# --- each scene sets up the physics its description states ------------------------------------------------


def test_tennis_racket_spins_about_the_intermediate_axis():
    scene = builtin.resolve("tennis-racket")
    (racket,) = scene.bodies
    np.testing.assert_array_equal(racket.size, [0.1, 0.4, 0.8])
    Ixx, Iyy, Izz = np.diag(racket.J0)
    assert Ixx > Iyy > Izz  # y is the intermediate axis
    np.testing.assert_array_equal(racket.angular_velocity, [0.01, 5.0, 0.01])
    assert scene.effects == () and scene.duration == 20.0


def test_tennis_racket_flips_when_its_description_says():
    """Euler's equations I ω̇ = (I ω) × ω in the body frame: ω_y changes sign at 1.9 s, then every 4.36 s."""
    scene = builtin.resolve("tennis-racket")
    I = np.diag(scene.bodies[0].J0)
    sol = solve_ivp(lambda t, w: np.cross(I * w, w) / I, (0.0, scene.duration), body_frame_omega(scene),
                    method="DOP853", rtol=1e-10, atol=1e-12, dense_output=True)
    t = np.linspace(0.0, scene.duration, 20_001)
    flips = t[1:][np.diff(np.sign(sol.sol(t)[1])) != 0]
    TOL_FLIP_TIME = 0.05  # s: the description rounds to 0.1 s and 0.01 s
    assert abs(flips[0] - 1.9) < TOL_FLIP_TIME
    np.testing.assert_allclose(np.diff(flips), 4.36, atol=TOL_FLIP_TIME)


def test_major_axis_spin_is_about_the_largest_moment():
    scene = builtin.resolve("major-axis-spin")
    (body,) = scene.bodies
    w = body_frame_omega(scene)
    assert np.argmax(np.abs(w)) == np.argmax(np.diag(body.J0)) == 0
    assert np.linalg.norm(w[1:]) < 0.01 * abs(w[0])  # a small perturbation


def test_symmetric_top_is_axially_symmetric_tilted_and_spins_about_its_axis():
    scene = builtin.resolve("symmetric-top")
    (top,) = scene.bodies
    I = np.diag(top.J0)
    assert I[0] == I[1] != I[2]
    R = scene.initial_state().R[0]
    assert np.degrees(np.arccos(R[2, 2])) == pytest.approx(30.0)  # the symmetry axis is tilted by 30°
    w = body_frame_omega(scene)
    np.testing.assert_allclose(w, [1.0, 0.0, 10.0], atol=TOL_ROUNDOFF)
    # the closed-form numbers the description quotes
    L_body = I * w
    assert w[2] * (I[0] - I[2]) / I[0] == pytest.approx(8.0)  # body-frame precession Ω
    assert np.linalg.norm(L_body) / I[0] == pytest.approx(np.sqrt(5.0))  # world precession |L|/I1
    assert np.degrees(np.arccos(L_body[2] / np.linalg.norm(L_body))) == pytest.approx(np.degrees(np.arctan(0.5)))


def test_spinning_projectile_has_a_full_inertia_and_tumbles_off_axis():
    scene = builtin.resolve("spinning-projectile")
    (body,) = scene.bodies
    off_diagonal = body.J0 - np.diag(np.diag(body.J0))
    assert np.all(off_diagonal[~np.eye(3, dtype=bool)] != 0.0)
    moments, axes = principal(body.J0)
    assert moments[0] + moments[1] >= moments[2]
    np.testing.assert_allclose(moments, [0.0172, 0.0298, 0.0360], atol=1e-4)  # as the description says
    w_principal = axes.T @ body_frame_omega(scene)
    assert np.max(np.abs(w_principal)) < 0.9 * np.linalg.norm(w_principal)  # about no principal axis
    assert scene.effects == ("gravity",)
    np.testing.assert_array_equal(body.velocity, [3.0, 0.0, 8.0])
    apex_t = body.velocity[2] / -scene.gravity[2]
    apex_z = body.position[2] + 0.5 * body.velocity[2] * apex_t
    assert (round(apex_t, 2), round(apex_z, 2)) == (0.82, 4.26)
    assert scene.duration == 2.0


def test_damped_spin_uses_only_damping():
    scene = builtin.resolve("damped-spin")
    assert scene.effects == ("damping",)
    assert (scene.damping.linear, scene.damping.angular) == (0.5, 0.3)
    (ball,) = scene.bodies
    assert ball.shape == "sphere"
    np.testing.assert_allclose(ball.position + ball.velocity / scene.damping.linear, [4.0, 0.0, 2.0])
    assert np.linalg.norm(ball.velocity) > 0 and np.linalg.norm(ball.angular_velocity) > 0


@pytest.mark.parametrize("name", CONTACT)
def test_contact_scenes_declare_contact_without_friction(name):
    scene = builtin.resolve(name)
    assert "contact" in scene.effects and "friction" not in scene.effects
    assert 0.0 <= scene.contact.restitution <= 1.0


@pytest.mark.parametrize("name", FRICTION)
def test_friction_scenes_declare_contact_and_friction(name):
    scene = builtin.resolve(name)
    assert scene.effects == ("gravity", "contact", "friction")
    assert 0.0 < scene.contact.friction <= 1.0 and 0.0 <= scene.contact.restitution <= 1.0


def test_ball_drop_is_a_contact_example_that_loads():
    scene = builtin.resolve("ball-drop")
    assert scene.effects == ("gravity", "contact") and scene.contact.restitution == 0.8
    ball, ground = scene.bodies
    assert ground.shape == "plane" and ground.static and not ball.static
    model = scene.model()
    np.testing.assert_array_equal(model.inv_m, [1.0, 0.0])
    height = (ball.position - ground.position) @ ground.normal - ball.radius
    assert height == pytest.approx(0.9)
    assert np.sqrt(2 * height / 9.81) == pytest.approx(0.428, abs=1e-3)  # first impact, as described


def test_builtin_files_are_plain_scene_files():
    for name in EXPECTED:
        assert load_scene(builtin.scene_path(name)).name == name
