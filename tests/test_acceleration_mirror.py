"""Mirror symmetry at the acceleration level: a contact scene and its mirror image under y → −y give mirrored
trajectories (x → M x, R → M R M, M = diag(1, −1, 1)), a property over random scenes of a box tumbling onto
rough ground (random size, tilt, spin, μ): it lands, rocks, slides and pivots on its corners and edges.

Tolerance: TOL_MIRROR = 1e-9 m, the issue's bound: the two runs differ by round-off only if every stage is
mirror-equivariant (the mode choice, the least squares, the events' order). Measured: 0 m exactly on four
seeded examples at both levels (negating y is exact in floating point, and so is every stage's arithmetic
under it), so any asymmetry a stage brings in shows at once.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.scene import scene_from_dict
from reference.simulate import simulate
from validation import builtin

TOL_MIRROR = 1e-9
M = np.diag([1.0, -1.0, 1.0])


def _quat(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return [float(np.cos(angle / 2))] + [float(v) for v in np.sin(angle / 2) * axis]


def _mirror_quat(q):
    """The rotation M R M of the quaternion (w, x, y, z): (w, −x, y, −z)."""
    return [q[0], -q[1], q[2], -q[3]]


def _scene(name, size, q, x, v, w, mu):
    floats = lambda a: [float(c) for c in a]  # noqa: E731
    return scene_from_dict({
        "name": name, "duration": 0.15, "dt": 1e-3, "output_dt": 1e-2, "effects": ["gravity", "contact", "friction"],
        "gravity": [0.0, 0.0, -9.81], "contact": {"restitution": 0.0, "friction": mu, "persistent": "acceleration"},
        "bodies": [
            {"name": "box", "shape": "box", "size": floats(size), "mass": 1.0, "position": floats(x),
             "orientation": floats(q), "velocity": floats(v), "angular_velocity": floats(w)},
            {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}]})


floats = dict(allow_nan=False, allow_infinity=False)


@settings(max_examples=3, deadline=None)
@given(st.tuples(*[st.floats(0.1, 0.4, **floats)] * 3), st.tuples(*[st.floats(-1, 1, **floats)] * 3).filter(
    lambda a: np.linalg.norm(a) > 0.1), st.floats(0.0, 1.0, **floats), st.tuples(*[st.floats(-2, 2, **floats)] * 3),
       st.floats(0.2, 1.0, **floats))
def test_a_tumbling_box_and_its_mirror_image(size, axis, angle, w, mu):
    size = [float(s) for s in size]
    q = _quat(axis, angle)
    x = [0.05, 0.02, 0.5 * float(np.linalg.norm(size)) + 0.01]  # above the ground whatever the tilt
    v = [0.3, -0.2, 0.0]
    scene = _scene("box", size, q, x, v, w, mu)
    Mw = list(-(M @ np.asarray(w, dtype=float)))  # ω is a pseudovector: ω → det(M) M ω
    mirror = _scene("mirror", size, _mirror_quat(q), M @ np.asarray(x), M @ np.asarray(v), Mw, mu)
    a, b = simulate(scene, "rk4"), simulate(mirror, "rk4")
    assert np.max(np.abs(np.einsum("ij,tnj->tni", M, a.x) - b.x)) <= TOL_MIRROR
    assert np.max(np.abs(M @ a.R[:, 0] @ M - b.R[:, 0])) <= TOL_MIRROR / max(size)


# --- the order of the bodies -------------------------------------------------------------------------------

TOL_PERMUTED = 1e-12  # m, N s: test_collision's bound for the velocity level's permutation property


@pytest.mark.slow  # ~12 s: billiard-break's rack and break at the acceleration level, in two orders
def test_permuting_the_bodies_permutes_the_result_at_the_acceleration_level():
    """billiard-break at the acceleration level, its bodies in two orders, to just after the break (0.0886 s). The
    rack's balls touch with no load between them (the table carries their weight): their normal forces are
    round-off about 0, which once crossed 0 as lift-off events — 16 of them before the cue ball arrived, in one
    order and none in the other, and 12× the time. A force within round-off of zero at the start of a sub-step
    now lifts off only when it would pull beyond it (``first_change``)."""
    d = builtin.resolve("billiard-break").to_dict()
    d["contact"]["persistent"], d["duration"] = "acceleration", 0.1
    scene = scene_from_dict(d)
    perm = np.random.default_rng(3).permutation(len(scene.bodies))
    other = scene.replace(bodies=tuple(scene.bodies[k] for k in perm))
    a, b = simulate(scene, integrator="rk4"), simulate(other, integrator="rk4")
    np.testing.assert_allclose(b.x, a.x[:, perm], atol=TOL_PERMUTED)
    np.testing.assert_allclose(b.p, a.p[:, perm], atol=TOL_PERMUTED)
    assert len(a.events) == len(b.events)
    assert not [e for e in a.events + b.events if e.classification == "lift-off"]  # none in 0.1 s: the rack rests
