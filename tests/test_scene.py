"""Scene format v1: every bad input is one SceneError naming file, body and field; good input builds the
model and the initial state s0 = (x, R, p, L) of the lecture.
"""

import math
import pickle

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from reference import bodies
from reference.algebra import quat_wxyz_to_matrix
from reference.collision.shapes import Polytope, from_spec
from reference.scene import (
    EFFECTS,
    SHAPES,
    TOI_METHODS,
    TOL_QUAT_NORM,
    TOL_START_OVERLAP,
    SceneError,
    load_scene,
    scene_from_dict,
)
from tests.strategies import spd_inertias, unit_quaternions, vectors

# Values that pass through float arithmetic once (a product, a normalisation) agree to a few ulps.
TOL_ROUNDOFF = 1e-12

HEAD = 'name = "s"\nduration = 1.0\ndt = 0.01\n'
BOX = 'name = "b"\nshape = "box"\nsize = [0.1, 0.4, 0.8]\nmass = 1.0\n'
SPHERE = 'name = "b"\nshape = "sphere"\nradius = 0.1\nmass = 1.0\n'
PLANE = 'name = "b"\nshape = "plane"\nnormal = [0.0, 0.0, 1.0]\n'
STATIC_BOX = 'name = "b"\nshape = "box"\nsize = [1.0, 1.0, 1.0]\nstatic = true\n'
# A right-corner tetrahedron (0, a e₁, b e₂, c e₃) with a, b, c = 0.3, 0.5, 1.1, written about its corner,
# not its centre of mass (the scene's position is the COM; the loader shifts the vertices).
TET_ABC = (0.3, 0.5, 1.1)
TET_POINTS = [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 1.1]]
CONVEX = f'name = "b"\nshape = "convex"\nvertices = {TET_POINTS}\nmass = 2.0\n'


def corner_tetrahedron(edge):
    """The vertices of the tetrahedron (0, edge e₁, edge e₂, edge e₃), as TOML text."""
    return f"[[0, 0, 0], [{edge!r}, 0, 0], [0, {edge!r}, 0], [0, 0, {edge!r}]]"


def toml(head=HEAD, tables="", bodies=(BOX,)):
    """A scene's text: top-level keys, then tables ([contact], [damping]), then one [[bodies]] per body."""
    return head + tables + "".join("\n[[bodies]]\n" + b for b in bodies)


def write(tmp_path, text, name="scene.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def without(text, key):
    """The text with the line that sets ``key`` removed."""
    return "".join(line + "\n" for line in text.splitlines() if not line.startswith(key + " "))


# (id, scene text, body, field, part of the reason). The reason must say what is allowed.
BAD_TOP = [
    ("syntax", HEAD + "mass = \n", None, None, "TOML syntax error"),
    ("unknown-key", toml(HEAD + "durration = 2.0\n"), None, "durration", "did you mean 'duration'?"),
    ("missing-name", toml(without(HEAD, "name")), None, "name", "missing; required"),
    ("missing-duration", toml(without(HEAD, "duration")), None, "duration", "missing; required"),
    ("missing-dt", toml(without(HEAD, "dt")), None, "dt", "missing; required"),
    ("name-number", toml(HEAD.replace('"s"', "3")), None, "name", "must be a non-empty string"),
    ("name-empty", toml(HEAD.replace('"s"', '""')), None, "name", "must be a non-empty string"),
    ("description-number", toml(HEAD + "description = 1\n"), None, "description", "must be a string"),
    ("duration-zero", toml(HEAD.replace("duration = 1.0", "duration = 0.0")), None, "duration", "> 0 s, got 0.0"),
    ("duration-negative", toml(HEAD.replace("duration = 1.0", "duration = -1")), None, "duration", "got -1"),
    ("duration-nan", toml(HEAD.replace("duration = 1.0", "duration = nan")), None, "duration", "finite number > 0 s, got nan"),
    ("duration-inf", toml(HEAD.replace("duration = 1.0", "duration = inf")), None, "duration", "got inf"),
    ("duration-string", toml(HEAD.replace("duration = 1.0", 'duration = "1"')), None, "duration", "(a string)"),
    ("duration-bool", toml(HEAD.replace("duration = 1.0", "duration = true")), None, "duration", "(a boolean)"),
    ("dt-zero", toml(HEAD.replace("dt = 0.01", "dt = 0.0")), None, "dt", "must be a finite number > 0 s, got 0.0"),
    ("dt-minus-inf", toml(HEAD.replace("dt = 0.01", "dt = -inf")), None, "dt", "got -inf"),
    ("output_dt-zero", toml(HEAD + "output_dt = 0.0\n"), None, "output_dt", "> 0 s"),
    ("output_dt-below-dt", toml(HEAD + "output_dt = 0.001\n"), None, "output_dt", "must be >= dt = 0.01 s"),
    ("integrator-empty", toml(HEAD + 'integrator = ""\n'), None, "integrator", "non-empty string"),
    ("integrator-number", toml(HEAD + "integrator = 4\n"), None, "integrator", "non-empty string"),
    ("effects-string", toml(HEAD + 'effects = "gravity"\n'), None, "effects", "must be a list of effect names"),
    ("effects-number", toml(HEAD + "effects = [1]\n"), None, "effects", "must be a list of effect names"),
    ("effect-unknown", toml(HEAD + 'effects = ["gravty"]\n'), None, "effects", "(did you mean 'gravity'?); known effects"),
    ("effect-twice", toml(HEAD + 'effects = ["gravity", "gravity"]\n'), None, "effects", "twice"),
    ("friction-without-contact", toml(HEAD + 'effects = ["friction"]\n', "[contact]\nrestitution = 0.5\nfriction = 0.3\n"),
     None, "effects", '"friction" needs "contact"'),
    ("contact-without-table", toml(HEAD + 'effects = ["contact"]\n'), None, "contact", "restitution in [0, 1]"),
    ("friction-without-mu", toml(HEAD + 'effects = ["contact", "friction"]\n', "[contact]\nrestitution = 0.5\n"),
     None, "contact.friction", "Coulomb μ >= 0"),
    ("damping-without-table", toml(HEAD + 'effects = ["damping"]\n'), None, "damping", "linear and angular rates"),
    ("gravity-short", toml(HEAD + "gravity = [0.0, -9.81]\n"), None, "gravity", "list of 3 finite numbers"),
    ("gravity-nan", toml(HEAD + "gravity = [0.0, 0.0, nan]\n"), None, "gravity", "got [0.0, 0.0, nan]"),
    ("gravity-string", toml(HEAD + 'gravity = ["down", 0.0, 0.0]\n'), None, "gravity", "list of 3 finite numbers"),
    ("contact-not-table", toml(HEAD + "contact = 0.5\n"), None, "contact", "must be a table [contact]"),
    ("contact-unknown-key", toml(tables="[contact]\nrestitutoin = 0.5\n"), None, "contact.restitutoin",
     "allowed keys in [contact]: restitution, friction"),
    ("contact-missing-restitution", toml(tables="[contact]\nfriction = 0.5\n"), None, "contact.restitution", "missing"),
    ("restitution-above-1", toml(tables="[contact]\nrestitution = 1.5\n"), None, "contact.restitution", "in [0, 1]"),
    ("restitution-negative", toml(tables="[contact]\nrestitution = -0.1\n"), None, "contact.restitution", "in [0, 1]"),
    ("friction-negative", toml(tables="[contact]\nrestitution = 0.5\nfriction = -0.1\n"), None, "contact.friction", ">= 0"),
    ("damping-negative", toml(tables="[damping]\nlinear = -0.1\nangular = 0.0\n"), None, "damping.linear", ">= 0 1/s"),
    ("damping-missing-rate", toml(tables="[damping]\nlinear = 0.1\n"), None, "damping.angular", "missing"),
    ("damping-unknown-key", toml(tables="[damping]\nlinear = 0.1\nangular = 0.1\nquadratic = 1.0\n"),
     None, "damping.quadratic", "allowed keys in [damping]: linear, angular"),
    ("bodies-missing", toml(bodies=()), None, "bodies", "missing; required"),
    ("bodies-empty", toml(HEAD + "bodies = []\n", bodies=()), None, "bodies", "at least one"),
    ("bodies-one-table", toml(tables="[bodies]\n" + BOX, bodies=()), None, "bodies", "array of tables"),
    ("bodies-numbers", toml(HEAD + "bodies = [1, 2]\n", bodies=()), None, "bodies", "array of tables"),
    ("toi-unknown", toml(tables='[contact]\nrestitution = 0.5\ntoi = "bisect"\n'), None, "contact.toi",
     'must be "root" (exact root of the signed distance) or "bisection" (halving the step) (did you mean '),
    ("toi-number", toml(tables="[contact]\nrestitution = 0.5\ntoi = 1\n"), None, "contact.toi", 'or "bisection"'),
    ("resting-speed-zero", toml(tables="[contact]\nrestitution = 0.5\nresting_speed = 0.0\n"), None,
     "contact.resting_speed", "must be a finite number > 0 m/s (|v_rel| at or below it is resting contact), got 0.0"),
    ("resting-speed-negative", toml(tables="[contact]\nrestitution = 0.5\nresting_speed = -1e-3\n"), None,
     "contact.resting_speed", "> 0 m/s"),
    ("resting-speed-nan", toml(tables="[contact]\nrestitution = 0.5\nresting_speed = nan\n"), None,
     "contact.resting_speed", "got nan"),
    ("resting-speed-inf", toml(tables="[contact]\nrestitution = 0.5\nresting_speed = inf\n"), None,
     "contact.resting_speed", "got inf"),
    ("resting-speed-string", toml(tables='[contact]\nrestitution = 0.5\nresting_speed = "slow"\n'), None,
     "contact.resting_speed", "(a string)"),
]

BAD_BODY = [
    ("unknown-key", [BOX + "mas = 1.0\n"], "b", "mas", "did you mean 'mass'?"),
    ("missing-name", [without(BOX, "name")], "bodies[0]", "name", "missing; required"),
    ("name-number", [BOX.replace('"b"', "5")], "bodies[0]", "name", "non-empty string"),
    ("duplicate-name", [BOX, SPHERE], "b", "name", "duplicate: bodies[0] is already called 'b'"),
    ("missing-shape", [without(BOX, "shape")], "b", "shape", "one of box, sphere, plane"),
    ("unknown-shape", [BOX.replace('"box"', '"cube"')], "b", "shape", "must be one of box, sphere, plane"),
    ("missing-mass", [without(BOX, "mass")], "b", "mass", "missing; required"),
    ("mass-negative", [BOX.replace("mass = 1.0", "mass = -1.0")], "b", "mass", "must be a finite number > 0 kg, got -1.0"),
    # physical ranges: beyond them 1/m, the inertia or the energy leave double precision (found by fuzzing)
    ("mass-subnormal", [BOX.replace("mass = 1.0", "mass = 1e-320")], "b", "mass",
     "must be between 1e-50 and 1e+50 kg, so that 1/m, the inertia m r², the momenta and the energy stay finite"),
    ("mass-huge", [BOX.replace("mass = 1.0", "mass = 1e200")], "b", "mass", "must be between 1e-50 and 1e+50 kg"),
    ("sphere-radius-huge", [SPHERE.replace("radius = 0.1", "radius = 1e200")], "b", "radius",
     "must be between 1e-50 and 1e+50 m"),
    ("box-size-tiny", [BOX.replace("[0.1, 0.4, 0.8]", "[0.1, 1e-60, 0.8]")], "b", "size", "every edge at least 1e-50 m"),
    ("velocity-huge", [BOX + "velocity = [1e300, 0.0, 0.0]\n"], "b", "velocity", "every component at most 1e+50"),
    ("inertia-huge-entry", [BOX + "inertia = [[1e308, 0, 0], [0, 1e308, 0], [0, 0, 1e308]]\n"], "b", "inertia",
     "every entry at most 1e+150 kg m²"),
    ("inertia-tiny-moments", [BOX + "inertia = [1e-200, 1e-200, 1e-200]\n"], "b", "inertia",
     "principal moments between 1e-150 and 1e+150 kg m²"),
    ("mass-zero", [BOX.replace("mass = 1.0", "mass = 0")], "b", "mass", "> 0 kg, got 0"),
    ("mass-nan", [BOX.replace("mass = 1.0", "mass = nan")], "b", "mass", "got nan"),
    ("mass-inf", [BOX.replace("mass = 1.0", "mass = inf")], "b", "mass", "got inf"),
    ("mass-bool", [BOX.replace("mass = 1.0", "mass = true")], "b", "mass", "got true (a boolean)"),
    ("mass-string", [BOX.replace("mass = 1.0", 'mass = "1"')], "b", "mass", "got '1' (a string)"),
    ("box-missing-size", [without(BOX, "size")], "b", "size", "required for a box: size = [a, b, c]"),
    ("box-size-short", [BOX.replace("[0.1, 0.4, 0.8]", "[0.1, 0.4]")], "b", "size", "list of 3 finite numbers"),
    ("box-size-negative", [BOX.replace("[0.1, 0.4, 0.8]", "[0.1, -0.4, 0.8]")], "b", "size", "edge lengths > 0 m"),
    ("box-size-zero", [BOX.replace("[0.1, 0.4, 0.8]", "[0.1, 0.0, 0.8]")], "b", "size", "edge lengths > 0 m"),
    ("box-size-nan", [BOX.replace("[0.1, 0.4, 0.8]", "[0.1, nan, 0.8]")], "b", "size", "finite numbers"),
    ("box-with-radius", [BOX + "radius = 0.1\n"], "b", "radius", "a box has no radius"),
    ("sphere-missing-radius", [without(SPHERE, "radius")], "b", "radius", "required for a sphere"),
    ("sphere-radius-zero", [SPHERE.replace("radius = 0.1", "radius = 0.0")], "b", "radius", "finite number > 0 m"),
    ("sphere-radius-negative", [SPHERE.replace("radius = 0.1", "radius = -0.1")], "b", "radius", "> 0 m, got -0.1"),
    ("sphere-with-size", [SPHERE + "size = [1.0, 1.0, 1.0]\n"], "b", "size", "a sphere has no size"),
    ("sphere-with-normal", [SPHERE + "normal = [0.0, 0.0, 1.0]\n"], "b", "normal", "a sphere has no normal"),
    ("plane-missing-normal", [without(PLANE, "normal")], "b", "normal", "required for a plane"),
    ("plane-normal-zero", [PLANE.replace("[0.0, 0.0, 1.0]", "[0.0, 0.0, 0.0]")], "b", "normal", "non-zero"),
    ("plane-not-static", [PLANE + "static = false\n"], "b", "static", "a plane is always static"),
    ("plane-with-mass", [PLANE + "mass = 1.0\n"], "b", "mass", "a plane has no mass"),
    ("plane-with-inertia", [PLANE + "inertia = [1.0, 1.0, 1.0]\n"], "b", "inertia", "a plane has no inertia"),
    ("plane-with-velocity", [PLANE + "velocity = [1.0, 0.0, 0.0]\n"], "b", "velocity", "must be [0, 0, 0] or left out"),
    ("plane-with-spin", [PLANE + "angular_velocity = [0.0, 0.0, 1.0]\n"], "b", "angular_velocity", "never moves"),
    ("plane-tilted", [PLANE + "orientation = [0.0, 1.0, 0.0, 0.0]\n"], "b", "orientation", "leave orientation out"),
    ("plane-with-radius", [PLANE + "radius = 1.0\n"], "b", "radius", "a plane has no radius"),
    ("static-with-mass", [STATIC_BOX + "mass = 1.0\n"], "b", "mass", "a static body has no mass"),
    ("static-with-inertia", [STATIC_BOX + "inertia = [1.0, 1.0, 1.0]\n"], "b", "inertia", "set static = false"),
    ("static-moving", [STATIC_BOX + "velocity = [0.0, 0.0, -1.0]\n"], "b", "velocity", "a static body never moves"),
    ("static-spinning", [STATIC_BOX + "angular_velocity = [0.0, 1.0, 0.0]\n"], "b", "angular_velocity", "[0, 0, 0]"),
    ("static-string", [BOX + 'static = "yes"\n'], "b", "static", "must be true or false"),
    ("inertia-triangle", [BOX + "inertia = [1.0, 1.0, 3.0]\n"], "b", "inertia",
     "breaks the triangle inequality I1 + I2 >= I3"),
    ("inertia-not-positive", [BOX + "inertia = [1.0, -1.0, 1.0]\n"], "b", "inertia", "not positive definite"),
    ("inertia-zero", [BOX + "inertia = [0.0, 0.0, 0.0]\n"], "b", "inertia", "symmetric positive definite"),
    ("inertia-not-symmetric", [BOX + "inertia = [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n"],
     "b", "inertia", "not symmetric"),
    ("inertia-two-moments", [BOX + "inertia = [1.0, 1.0]\n"], "b", "inertia", "3 principal moments [I1, I2, I3] or a 3×3"),
    ("inertia-two-rows", [BOX + "inertia = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\n"], "b", "inertia", "or a 3×3 matrix"),
    ("inertia-nan", [BOX + "inertia = [1.0, nan, 1.0]\n"], "b", "inertia", "got [1.0, nan, 1.0]"),
    ("inertia-string", [BOX + 'inertia = "big"\n'], "b", "inertia", "(a string)"),
    ("orientation-zero", [BOX + "orientation = [0.0, 0.0, 0.0, 0.0]\n"], "b", "orientation", "zero quaternion"),
    ("orientation-not-unit", [BOX + "orientation = [1.0, 0.0, 0.0, 0.1]\n"], "b", "orientation",
     "unit quaternion [w, x, y, z] (norm within 1e-06 of 1), got norm 1.00498756"),
    ("orientation-three", [BOX + "orientation = [1.0, 0.0, 0.0]\n"], "b", "orientation", "list of 4 finite numbers"),
    ("position-short", [BOX + "position = [0.0, 0.0]\n"], "b", "position", "list of 3 finite numbers (m)"),
    ("position-number", [BOX + "position = 1.0\n"], "b", "position", "got 1.0"),
    ("velocity-string", [BOX + 'velocity = [0.0, "1", 0.0]\n'], "b", "velocity", "(m/s)"),
    ("angular-velocity-inf", [BOX + "angular_velocity = [0.0, 0.0, inf]\n"], "b", "angular_velocity", "rad/s"),
    ("second-body", [SPHERE.replace('"b"', '"a"'), BOX.replace("mass = 1.0", "mass = -2.0")], "b", "mass", "got -2.0"),
    # convex: the reasons of shapes.polytope_from_points, then what is allowed
    ("convex-missing-vertices", [without(CONVEX, "vertices")], "b", "vertices",
     "missing; required for a convex: vertices = [[x, y, z], ...], at least 4 distinct finite points"),
    ("convex-three-points", [CONVEX.replace(", [0.0, 0.0, 1.1]]", "]")], "b", "vertices",
     "needs at least 4 points to span a solid, got 3; must be vertices = [[x, y, z], ...]"),
    ("convex-empty", [CONVEX.replace(str(TET_POINTS), "[]")], "b", "vertices", "got 0"),
    ("convex-coplanar", [CONVEX.replace("[0.0, 0.0, 1.1]", "[0.3, 0.5, 0.0]")], "b", "vertices",
     "all points lie in one plane (or on one line): they span no volume"),
    ("convex-collinear", [CONVEX.replace(str(TET_POINTS), "[[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]]")],
     "b", "vertices", "(or on one line)"),
    ("convex-duplicate", [CONVEX.replace("[0.0, 0.0, 1.1]]", "[0.0, 0.0, 1.1], [0.3, 0.0, 0.0]]")], "b", "vertices",
     "point 1 ([0.3, 0.0, 0.0]) is given more than once"),
    ("convex-nan", [CONVEX.replace("[0.0, 0.0, 1.1]", "[0.0, 0.0, nan]")], "b", "vertices", "contains NaN or inf"),
    ("convex-inf", [CONVEX.replace("[0.0, 0.0, 1.1]", "[0.0, -inf, 1.1]")], "b", "vertices", "contains NaN or inf"),
    ("convex-pairs", [CONVEX.replace(str(TET_POINTS), "[[0, 0], [1, 0], [0, 1], [1, 1]]")], "b", "vertices",
     "must be a list of [x, y, z] points (m, body frame), got [[0, 0], [1, 0], [0, 1], [1, 1]]"),
    ("convex-flat-list", [CONVEX.replace(str(TET_POINTS), "[0.0, 0.0, 1.0]")], "b", "vertices",
     "must be a list of [x, y, z] points"),
    ("convex-number", [CONVEX.replace(str(TET_POINTS), "1.0")], "b", "vertices", "got 1.0"),
    ("convex-string-coordinate", [CONVEX.replace("[0.0, 0.0, 1.1]", '[0.0, 0.0, "1"]')], "b", "vertices",
     "[x, y, z] points"),
    ("convex-too-small", [CONVEX.replace(str(TET_POINTS), corner_tetrahedron(1e-120))],
     "b", "vertices", "volume 0 m³ is beyond the range of floating point"),
    ("convex-too-large",
     [CONVEX.replace(str(TET_POINTS), "[[1e300, 0, 0], [-1e300, 0, 0], [0, 1e300, 0], [0, 0, 1e300]]")],
     "b", "vertices", "must have every coordinate at most 1e+50 m in size, so that 1/m, the inertia"),
    ("convex-inertia-underflow", [CONVEX.replace(str(TET_POINTS), corner_tetrahedron(1e-100))],  # V > 0, J0 → 0
     "b", "vertices", "must span at least 1e-50 m, so that 1/m, the inertia m r²"),
    ("convex-with-size", [CONVEX + "size = [1.0, 1.0, 1.0]\n"], "b", "size", "a convex has no size (only a box has)"),
    ("convex-with-radius", [CONVEX + "radius = 1.0\n"], "b", "radius", "a convex takes vertices = [[x, y, z], ...]"),
    ("box-with-vertices", [BOX + f"vertices = {TET_POINTS}\n"], "b", "vertices", "a box has no vertices"),
    ("sphere-with-vertices", [SPHERE + f"vertices = {TET_POINTS}\n"], "b", "vertices", "a sphere has no vertices"),
    ("convex-inertia-triangle", [CONVEX + "inertia = [1.0, 1.0, 3.0]\n"], "b", "inertia", "triangle inequality"),
    ("static-convex-with-mass", [CONVEX.replace("mass = 2.0", "static = true\nmass = 1.0")], "b", "mass",
     "a static body has no mass"),
]


def load_error(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    return path, info.value


def assert_names(err, path, body, field, reason_part):
    assert err.file == str(path)
    assert err.body == body
    assert err.field == field
    assert reason_part in err.reason
    expected = [str(path)] + ([f"body '{body}'"] if body else []) + ([f"field '{field}'"] if field else [])
    assert str(err) == ": ".join(expected + [err.reason])
    assert "\n" not in str(err)


@pytest.mark.parametrize("text, body, field, reason_part", [c[1:] for c in BAD_TOP], ids=[c[0] for c in BAD_TOP])
def test_bad_scene_is_rejected_naming_the_field(tmp_path, text, body, field, reason_part):
    path, err = load_error(tmp_path, text)
    assert_names(err, path, body, field, reason_part)


@pytest.mark.parametrize("bodies_, body, field, reason_part", [c[1:] for c in BAD_BODY], ids=[c[0] for c in BAD_BODY])
def test_bad_body_is_rejected_naming_body_and_field(tmp_path, bodies_, body, field, reason_part):
    path, err = load_error(tmp_path, toml(bodies=bodies_))
    assert_names(err, path, body, field, reason_part)


def test_syntax_error_gives_line_and_column(tmp_path):
    path, err = load_error(tmp_path, 'name = "s"\nduration = 1.0\ndt 0.01\n')
    assert str(err).startswith(f"{path}: TOML syntax error: Expected '=' after a key")
    assert "(at line 3, column 4)" in str(err)


def test_unreadable_files_are_scene_errors(tmp_path):
    with pytest.raises(SceneError, match="cannot read the scene file") as info:
        load_scene(tmp_path / "missing.toml")
    assert info.value.file == str(tmp_path / "missing.toml")
    path = tmp_path / "latin1.toml"
    path.write_bytes('name = "caf\u00e9"\n'.encode("latin-1"))
    with pytest.raises(SceneError, match="UTF-8"):
        load_scene(path)


def test_name_for_errors_replaces_the_path(tmp_path):
    path = write(tmp_path, toml(bodies=[BOX.replace("mass = 1.0", "mass = -1.0")]))
    with pytest.raises(SceneError) as info:
        load_scene(path, name_for_errors="racket.toml")
    assert str(info.value) == "racket.toml: body 'b': field 'mass': must be a finite number > 0 kg, got -1.0"
    assert load_scene(write(tmp_path, toml()), name_for_errors="<builtin:x>").source == "<builtin:x>"


def test_only_the_first_error_is_reported(tmp_path):
    """Three problems (dt, a body's mass, an unknown effect): the message is about the first in reading order."""
    text = toml(HEAD.replace("dt = 0.01", "dt = -1.0") + 'effects = ["magic"]\n', bodies=[without(BOX, "mass")])
    _, err = load_error(tmp_path, text)
    assert err.field == "dt" and "magic" not in str(err)


def test_scene_error_pickles_and_formats_without_body_or_field():
    err = SceneError("s.toml", "line one\nline two", field="dt")
    assert str(err) == "s.toml: field 'dt': line one line two"
    back = pickle.loads(pickle.dumps(err))
    assert (back.file, back.body, back.field, back.reason) == (err.file, err.body, err.field, err.reason)
    assert str(SceneError("s.toml", "bad")) == "s.toml: bad"
    assert isinstance(err, ValueError)


# --- what is accepted, and the defaults ---------------------------------------------------------------


def test_defaults(tmp_path):
    scene = load_scene(write(tmp_path, toml(bodies=[BOX, SPHERE.replace('"b"', '"s"'), PLANE.replace('"b"', '"g"')])))
    assert (scene.name, scene.description, scene.duration, scene.dt) == ("s", "", 1.0, 0.01)
    assert scene.output_dt == scene.dt
    assert scene.integrator is None and scene.effects == ()
    assert scene.contact is None and scene.damping is None
    np.testing.assert_array_equal(scene.gravity, [0.0, 0.0, -9.81])
    assert scene.source == str(tmp_path / "scene.toml")
    box, sphere, plane = scene.bodies
    for b in scene.bodies:
        np.testing.assert_array_equal(b.position, np.zeros(3))
        np.testing.assert_array_equal(b.orientation, [1.0, 0.0, 0.0, 0.0])
        np.testing.assert_array_equal(b.velocity, np.zeros(3))
        np.testing.assert_array_equal(b.angular_velocity, np.zeros(3))
    assert not box.static and not sphere.static and plane.static
    np.testing.assert_allclose(box.J0, bodies.box_inertia(1.0, [0.1, 0.4, 0.8]), rtol=TOL_ROUNDOFF)
    np.testing.assert_allclose(sphere.J0, bodies.sphere_inertia(1.0, 0.1), rtol=TOL_ROUNDOFF)
    assert plane.mass == math.inf and plane.J0 is None
    assert (box.radius, box.normal, sphere.size, plane.size) == (None, None, None, None)
    assert sphere.radius == 0.1


def test_accepted_edge_cases(tmp_path):
    """Integers as numbers, output_dt = dt, near-unit quaternions, unused tables, a resting static body."""
    head = 'name = "s"\nduration = 2\ndt = 1\noutput_dt = 1\ngravity = [0, 0, -1]\n'
    tables = "[contact]\nrestitution = 1\nfriction = 0\n[damping]\nlinear = 0\nangular = 0\n"
    near_unit = 1.0 + 0.5 * TOL_QUAT_NORM
    bodies_ = [
        BOX.replace("mass = 1.0", "mass = 2") + f"orientation = [{near_unit!r}, 0.0, 0.0, 0.0]\n",
        STATIC_BOX.replace('"b"', '"wall"') + "velocity = [0.0, 0.0, 0.0]\n",
        PLANE.replace('"b"', '"g"').replace("[0.0, 0.0, 1.0]", "[0.0, 3.0, 4.0]")
        + "orientation = [1.0, 0.0, 0.0, 0.0]\nstatic = true\n",
    ]
    scene = load_scene(write(tmp_path, toml(head, tables, bodies_)))
    assert (scene.duration, scene.dt, scene.output_dt) == (2.0, 1.0, 1.0)
    assert scene.effects == () and scene.contact.restitution == 1.0 and scene.contact.friction == 0.0
    assert (scene.damping.linear, scene.damping.angular) == (0.0, 0.0)
    box, wall, plane = scene.bodies
    assert box.mass == 2.0 and isinstance(box.mass, float)
    np.testing.assert_array_equal(box.orientation, [1.0, 0.0, 0.0, 0.0])  # normalised
    assert wall.static and wall.mass == math.inf
    np.testing.assert_allclose(plane.normal, [0.0, 0.6, 0.8], rtol=TOL_ROUNDOFF)


def test_explicit_inertia_moments_and_matrix(tmp_path):
    J = [[0.034, 0.004, -0.003], [0.004, 0.028, 0.005], [-0.003, 0.005, 0.021]]
    sphere = SPHERE.replace('"b"', '"c"') + "inertia = [1, 2, 3]\n"
    scene = load_scene(write(tmp_path, toml(bodies=[BOX + f"inertia = {J}\n", sphere])))
    np.testing.assert_array_equal(scene.bodies[0].J0, J)
    np.testing.assert_array_equal(scene.bodies[1].J0, np.diag([1.0, 2.0, 3.0]))


def test_scene_is_immutable(tmp_path):
    scene = load_scene(write(tmp_path, toml()))
    with pytest.raises(ValueError):
        scene.bodies[0].position[0] = 1.0  # read-only array
    with pytest.raises(ValueError):
        scene.gravity[2] = 0.0
    with pytest.raises(AttributeError):
        scene.dt = 1.0
    faster = scene.replace(dt=1e-3, effects=("gravity",))
    assert (faster.dt, faster.effects, scene.dt, scene.effects) == (1e-3, ("gravity",), 0.01, ())


def test_scene_from_dict_validates_the_same_way():
    good = {"name": "d", "duration": 1.0, "dt": 0.1, "bodies": [
        {"name": "b", "shape": "sphere", "radius": np.float64(0.5), "mass": 1, "velocity": np.array([1.0, 2.0, 3.0])}]}
    scene = scene_from_dict(good)
    assert scene.source == "<dict>"
    np.testing.assert_array_equal(scene.bodies[0].velocity, [1.0, 2.0, 3.0])
    with pytest.raises(SceneError) as info:
        scene_from_dict({**good, "dt": True}, source="mine")
    assert str(info.value).startswith("mine: field 'dt': must be a finite number > 0 s, got true (a boolean)")
    with pytest.raises(SceneError, match="<dict>: a scene must be a table"):
        scene_from_dict([1, 2])
    with pytest.raises(SceneError, match="field 'mass'"):
        scene_from_dict({**good, "bodies": [{**good["bodies"][0], "mass": 10**400}]})  # beyond a float


def test_known_effects_and_shapes():
    assert EFFECTS == ("gravity", "contact", "friction", "damping")
    assert SHAPES == ("box", "sphere", "plane", "convex")
    assert TOI_METHODS == ("root", "bisection")


# --- the model and the initial state --------------------------------------------------------------------

TILTED = [0.8988771, 0.2996257, -0.1997505, 0.2496881]


def test_model_has_masses_inertias_and_shapes(tmp_path):
    box = BOX.replace("mass = 1.0", "mass = 2.0")
    scene = load_scene(write(tmp_path, toml(bodies=[box, SPHERE.replace('"b"', '"s"'), PLANE.replace('"b"', '"g"')])))
    model = scene.model()
    assert model.names == ("b", "s", "g") and model.n == 3
    np.testing.assert_array_equal(model.m, [2.0, 1.0, np.inf])
    np.testing.assert_array_equal(model.inv_m, [0.5, 1.0, 0.0])  # static: inverse mass 0
    np.testing.assert_array_equal(model.dynamic, [True, True, False])
    np.testing.assert_allclose(model.J0[0], bodies.box_inertia(2.0, [0.1, 0.4, 0.8]), rtol=TOL_ROUNDOFF)
    np.testing.assert_allclose(model.J0_inv[0] @ model.J0[0], np.eye(3), atol=TOL_ROUNDOFF)
    np.testing.assert_array_equal(model.J0_inv[2], np.zeros((3, 3)))
    assert model.shapes[0]["shape"] == "box" and list(model.shapes[0]["size"]) == [0.1, 0.4, 0.8]
    assert model.shapes[1] == {"shape": "sphere", "radius": 0.1}
    assert model.shapes[2]["shape"] == "plane" and list(model.shapes[2]["normal"]) == [0.0, 0.0, 1.0]


def test_initial_state_p_is_mv_and_L_is_J_omega_in_world(tmp_path):
    box = BOX + f"position = [1.0, 2.0, 3.0]\norientation = {TILTED}\nvelocity = [3.0, 0.0, 8.0]\n" \
                "angular_velocity = [2.0, -3.0, 6.0]\n"
    scene = load_scene(write(tmp_path, toml(bodies=[box.replace("mass = 1.0", "mass = 2.0"), PLANE.replace('"b"', '"g"')])))
    model, s0 = scene.model(), scene.initial_state()
    R = quat_wxyz_to_matrix(np.array(TILTED) / np.linalg.norm(TILTED))
    J0 = bodies.box_inertia(2.0, [0.1, 0.4, 0.8])
    np.testing.assert_array_equal(s0.x, [[1.0, 2.0, 3.0], [0.0, 0.0, 0.0]])
    np.testing.assert_allclose(s0.R[0], R, atol=TOL_ROUNDOFF)
    np.testing.assert_array_equal(s0.R[1], np.eye(3))
    np.testing.assert_allclose(s0.p[0], [6.0, 0.0, 16.0], rtol=TOL_ROUNDOFF)  # p = m v
    np.testing.assert_allclose(s0.L[0], R @ J0 @ R.T @ [2.0, -3.0, 6.0], rtol=TOL_ROUNDOFF)  # L = R J0 Rᵀ ω
    np.testing.assert_array_equal(s0.p[1], np.zeros(3))
    np.testing.assert_array_equal(s0.L[1], np.zeros(3))
    # and the state's derived quantities give back what the scene says
    np.testing.assert_allclose(s0.v(model)[0], [3.0, 0.0, 8.0], rtol=TOL_ROUNDOFF)
    np.testing.assert_allclose(s0.omega(model)[0], [2.0, -3.0, 6.0], rtol=1e-10)


# ω = J⁻¹ (J ω) loses about cond(J0) ulps; spd_inertias has cond(J0) ≤ 1600.
TOL_OMEGA_ROUNDTRIP = 1e-10


@given(q=unit_quaternions(), v=vectors(), w=vectors(), J0=spd_inertias(), mass=st.floats(0.1, 100.0))
def test_initial_state_gives_back_the_scene_velocities(q, v, w, J0, mass):
    """Whatever the orientation and inertia: v = p/m and ω = J⁻¹ L recover the scene's velocities."""
    scene = scene_from_dict({"name": "h", "duration": 1.0, "dt": 0.1, "bodies": [
        {"name": "b", "shape": "box", "size": [1.0, 1.0, 1.0], "mass": mass, "inertia": J0,
         "orientation": q, "velocity": v, "angular_velocity": w}]})
    model, s0 = scene.model(), scene.initial_state()
    np.testing.assert_allclose(s0.v(model)[0], v, rtol=TOL_ROUNDOFF, atol=TOL_ROUNDOFF)
    np.testing.assert_allclose(s0.omega(model)[0], w, atol=TOL_OMEGA_ROUNDTRIP * (1 + np.max(np.abs(w))))
    np.testing.assert_allclose(s0.R[0].T @ s0.R[0], np.eye(3), atol=TOL_ROUNDOFF)


# --- the full example of DESIGN.md, "Scene format v1" ------------------------------------------------------

DESIGN_EXAMPLE = """\
name = "tennis-racket"            # required
description = "Dzhanibekov flip" # optional
duration = 20.0                   # s, > 0
dt = 1e-3                         # s, > 0: step of fixed-step integrators
output_dt = 1e-2                  # optional: sampling of the recorded trajectory (default: dt)
integrator = "rk4"                # optional default integrator
effects = ["gravity", "contact", "friction"]   # only these are simulated
gravity = [0.0, 0.0, -9.81]       # m/s², used with "gravity"

[contact]                         # used with "contact"
restitution = 0.5                 # ε in [0, 1], for every pair
friction = 0.3                    # Coulomb μ ≥ 0, used with "friction"
# toi = "root"                    # time of impact: "root" (exact root of the signed distance) | "bisection"
# resting_speed = 1e-3            # m/s: |v_rel| below it is resting contact (default documented)

[[bodies]]
name = "racket"
shape = "box"                     # "box" | "sphere" | "plane" | "convex"
size = [0.1, 0.4, 0.8]            # box: full edge lengths, m
# radius = 0.1                    # sphere, m
# vertices = [[x, y, z], ...]     # convex: points in the body frame (hull taken; COM and J0 of the solid)
mass = 1.0                        # kg > 0 (not for static bodies)
# inertia = [Ixx, Iyy, Izz]       # optional, body frame about the COM: 3 principal moments or a 3×3 matrix;
                                  # default: uniform density of the shape
position = [0.0, 0.0, 0.0]        # m: COM; for a plane, a point on it
orientation = [1.0, 0.0, 0.0, 0.0]  # unit quaternion w, x, y, z: body → world
velocity = [0.0, 0.0, 0.0]        # m/s
angular_velocity = [0.01, 5.0, 0.01]  # rad/s, world frame
# normal = [0, 0, 1]              # plane only: outward normal; the solid is on the other side
# static = true                   # never moves; a plane is always static
"""


def assert_same_scene(a, b):
    assert a.to_dict() == b.to_dict()
    for x, y in zip(a.bodies, b.bodies):
        np.testing.assert_array_equal(x.J0, y.J0)


def test_design_example_loads_and_round_trips(tmp_path):
    scene = load_scene(write(tmp_path, DESIGN_EXAMPLE, "racket.toml"))
    assert (scene.name, scene.description) == ("tennis-racket", "Dzhanibekov flip")
    assert (scene.duration, scene.dt, scene.output_dt, scene.integrator) == (20.0, 1e-3, 1e-2, "rk4")
    assert scene.effects == ("gravity", "contact", "friction")
    assert (scene.contact.restitution, scene.contact.friction) == (0.5, 0.3)
    assert (scene.contact.toi, scene.contact.resting_speed) == ("root", None)  # the defaults
    (racket,) = scene.bodies
    assert (racket.name, racket.shape, racket.static, racket.mass) == ("racket", "box", False, 1.0)
    np.testing.assert_array_equal(racket.size, [0.1, 0.4, 0.8])
    np.testing.assert_array_equal(racket.angular_velocity, [0.01, 5.0, 0.01])
    assert_same_scene(scene_from_dict(scene.to_dict(), source=scene.source), scene)


def test_to_dict_round_trips_every_shape(tmp_path):
    tables = "[contact]\nrestitution = 0.2\n[damping]\nlinear = 0.1\nangular = 0.2\n"
    bodies_ = [BOX + f"orientation = {TILTED}\nangular_velocity = [1.0, 2.0, 3.0]\n", SPHERE.replace('"b"', '"s"'),
               PLANE.replace('"b"', '"g"') + "position = [0.0, 0.0, -1.0]\n", STATIC_BOX.replace('"b"', '"w"')]
    scene = load_scene(write(tmp_path, toml(HEAD + 'integrator = "euler"\n', tables, bodies_)))
    back = scene_from_dict(scene.to_dict())
    assert_same_scene(back, scene)
    np.testing.assert_array_equal(back.initial_state().L, scene.initial_state().L)


def test_design_example_with_its_optional_contact_keys(tmp_path):
    text = DESIGN_EXAMPLE.replace('# toi = "root"', 'toi = "bisection"').replace("# resting_speed", "resting_speed")
    scene = load_scene(write(tmp_path, text, "racket.toml"))
    assert (scene.contact.toi, scene.contact.resting_speed) == ("bisection", 1e-3)
    assert_same_scene(scene_from_dict(scene.to_dict()), scene)


# --- [contact]: toi and resting_speed ----------------------------------------------------------------------


def test_contact_toi_and_resting_speed(tmp_path):
    """toi defaults to the exact root and resting_speed to None (the documented default from g and dt);
    both are kept as given and written back by to_dict (toi always, so nothing depends on the default)."""
    default = load_scene(write(tmp_path, toml(tables="[contact]\nrestitution = 0.5\n"))).contact
    assert (default.toi, default.resting_speed) == ("root", None)
    tables = '[contact]\nrestitution = 0.5\ntoi = "bisection"\nresting_speed = 2\n'
    scene = load_scene(write(tmp_path, toml(tables=tables)))
    assert (scene.contact.toi, scene.contact.resting_speed) == ("bisection", 2.0)
    assert isinstance(scene.contact.resting_speed, float)
    assert scene.to_dict()["contact"] == {"restitution": 0.5, "toi": "bisection", "resting_speed": 2.0}
    assert scene_from_dict(scene.to_dict()).to_dict() == scene.to_dict()
    assert "resting_speed" not in scene.replace(contact=default).to_dict()["contact"]


# --- convex bodies: the hull of the vertices, its COM at the body's position ---------------------------------

# The tetrahedron's COM and J0 come out of sums over its faces: a few ulps each.
TOL_POLYHEDRON_ROUNDOFF = 1e-14


def right_tetrahedron_J0(m, a, b, c):
    """J0 about the centroid of the uniform tetrahedron (0, a e₁, b e₂, c e₃), from the textbook integrals."""
    return m / 80 * np.array([[3 * (b * b + c * c), a * b, a * c],
                              [a * b, 3 * (a * a + c * c), b * c],
                              [a * c, b * c, 3 * (a * a + b * b)]])


def test_convex_body_is_its_solid_about_the_centre_of_mass(tmp_path):
    """The tetrahedron written about its corner: its COM (for a tetrahedron, the mean of the four vertices)
    is put at the body's position, the vertices are held about it, and J0 is the solid's closed form."""
    scene = load_scene(write(tmp_path, toml(bodies=[CONVEX + "position = [1.0, 2.0, 3.0]\n"])))
    (b,) = scene.bodies
    centroid = np.mean(TET_POINTS, axis=0)
    assert b.shape == "convex" and b.mass == 2.0
    np.testing.assert_allclose(b.vertices, np.array(TET_POINTS) - centroid, atol=TOL_POLYHEDRON_ROUNDOFF)
    np.testing.assert_array_equal(b.position, [1.0, 2.0, 3.0])
    J0 = right_tetrahedron_J0(2.0, *TET_ABC)
    np.testing.assert_allclose(b.J0, J0, atol=TOL_POLYHEDRON_ROUNDOFF * np.max(J0))
    # the model's shape is what collision.shapes.from_spec reads: the same solid, about the COM
    model = scene.model()
    assert model.shapes[0]["shape"] == "convex"
    poly = from_spec(model.shapes[0])
    assert isinstance(poly, Polytope) and len(poly.vertices) == 4 and len(poly.faces) == 4
    np.testing.assert_allclose(np.mean(poly.vertices, axis=0), 0.0, atol=TOL_POLYHEDRON_ROUNDOFF)
    np.testing.assert_allclose(model.J0[0], J0, atol=TOL_POLYHEDRON_ROUNDOFF * np.max(J0))
    # so the corner written at the origin is, in the world, at position − centroid
    x_corner = scene.initial_state().x[0] + b.vertices[0]
    np.testing.assert_allclose(x_corner, np.array([1.0, 2.0, 3.0]) - centroid, atol=TOL_ROUNDOFF)


def test_convex_body_drops_interior_points_and_keeps_an_explicit_inertia(tmp_path):
    inside = [0.05, 0.1, 0.2]  # x/a + y/b + z/c < 1: inside the tetrahedron
    body = CONVEX.replace("[0.0, 0.0, 1.1]]", f"[0.0, 0.0, 1.1], {inside}]") + "inertia = [1.0, 2.0, 2.5]\n"
    (b,) = load_scene(write(tmp_path, toml(bodies=[body]))).bodies
    assert len(b.vertices) == 4  # the hull's vertices only
    np.testing.assert_allclose(b.vertices, np.array(TET_POINTS) - np.mean(TET_POINTS, axis=0),
                               atol=TOL_POLYHEDRON_ROUNDOFF)  # the COM is the solid's, whatever the inertia
    np.testing.assert_array_equal(b.J0, np.diag([1.0, 2.0, 2.5]))


def test_box_written_as_convex_equals_the_box(tmp_path):
    """A box's eight corners as a convex body: the same J0 as shape = "box" (to round-off)."""
    corners = [[sx * 0.05, sy * 0.2, sz * 0.4] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    convex = f'name = "c"\nshape = "convex"\nvertices = {corners}\nmass = 1.0\n'
    box, cvx = load_scene(write(tmp_path, toml(bodies=[BOX, convex]))).bodies
    np.testing.assert_allclose(cvx.J0, box.J0, atol=TOL_POLYHEDRON_ROUNDOFF * np.max(box.J0))
    np.testing.assert_array_equal(cvx.vertices, corners)  # already about their COM: not shifted


def test_static_convex_body(tmp_path):
    body = CONVEX.replace("mass = 2.0", "static = true")
    (b,) = load_scene(write(tmp_path, toml(bodies=[body]))).bodies
    assert b.static and b.mass == math.inf and b.J0 is None
    np.testing.assert_allclose(b.vertices, np.array(TET_POINTS) - np.mean(TET_POINTS, axis=0),
                               atol=TOL_POLYHEDRON_ROUNDOFF)


def test_convex_round_trips_bit_for_bit(tmp_path):
    """to_dict writes the vertices about the COM; reloading leaves them there (TOL_COM_AT_ORIGIN), so the
    solid, its COM, its position and J0 come back unchanged, and a second round trip is the identity."""
    moving = CONVEX + f"position = [1.0, 2.0, 3.0]\norientation = {TILTED}\nangular_velocity = [1.0, 2.0, 3.0]\n"
    ground = CONVEX.replace('"b"', '"rock"').replace("mass = 2.0", "static = true")
    scene = load_scene(write(tmp_path, toml(bodies=[moving, ground])))
    data = scene.to_dict()
    np.testing.assert_array_equal(data["bodies"][0]["vertices"], scene.bodies[0].vertices)
    back = scene_from_dict(data)
    assert_same_scene(back, scene)
    for a, b in zip(back.bodies, scene.bodies):
        np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(back.initial_state().L, scene.initial_state().L)
    assert scene_from_dict(back.to_dict()).to_dict() == data


# --- bodies that overlap at t = 0 --------------------------------------------------------------------

def contact_scene(bodies, effects=("gravity", "contact"), dt=1e-3, duration=3.0, **extra):
    return {"name": "s", "duration": duration, "dt": dt, "effects": list(effects), "contact": {"restitution": 0.5},
            "bodies": bodies, **extra}


GROUND = {"name": "ground", "shape": "plane", "normal": [0.0, 0.0, 1.0]}
CUBE = {"shape": "box", "size": [0.2, 0.2, 0.2], "mass": 1.0}
BALL = {"shape": "sphere", "radius": 0.1, "mass": 1.0}
TET = {"shape": "convex", "vertices": TET_POINTS, "mass": 1.0}
# (id, the lower body b, the upper body a as a shape, the height of a's centre at which the two touch; the
# corner tetrahedron's COM is c/4 = 0.275 m above its lowest face)
PAIRS = [
    ("box-box", {"name": "b", **CUBE, "position": [0.0, 0.0, 0.1]}, CUBE, 0.3),
    ("sphere-sphere", {"name": "b", **BALL, "position": [0.0, 0.0, 0.1]}, BALL, 0.3),
    ("sphere-box", {"name": "b", **CUBE, "position": [0.0, 0.0, 0.1]}, BALL, 0.3),
    ("box-plane", GROUND | {"name": "b"}, CUBE, 0.1),
    ("sphere-plane", GROUND | {"name": "b"}, BALL, 0.1),
    ("convex-plane", GROUND | {"name": "b"}, TET, 0.275),
]
OVERLAP = 0.05  # m, a quarter of the bodies' size


def upper(shape, z):
    return {"name": "a", **shape, "position": [0.0, 0.0, z]}


@pytest.mark.parametrize("lower, shape, touch", [p[1:] for p in PAIRS], ids=[p[0] for p in PAIRS])
def test_bodies_that_overlap_at_the_start_are_refused_naming_both_and_the_depth(tmp_path, lower, shape, touch):
    """The upper body sunk OVERLAP into the lower: one line naming the file, both bodies and the depth."""
    path = write(tmp_path, "", name="stack.toml")
    with pytest.raises(SceneError) as info:
        scene_from_dict(contact_scene([lower, upper(shape, touch - OVERLAP)]), source=path)
    err = info.value
    assert (err.body, err.field) == ("a", "position")
    assert str(err).startswith(f"{path}: body 'a': field 'position': overlaps body 'b' by 0.05 m at t = 0; ")
    assert "place them apart or touching" in str(err) and "\n" not in str(err)


@pytest.mark.parametrize("lower, shape, touch", [p[1:] for p in PAIRS], ids=[p[0] for p in PAIRS])
@pytest.mark.parametrize("gap", [0.0, 1e-7, OVERLAP])
def test_bodies_touching_or_apart_at_the_start_load(lower, shape, touch, gap):
    """Touching (to the round-off of touch ± a height), a hair apart, or well apart: all load."""
    scene = scene_from_dict(contact_scene([lower, upper(shape, touch + gap)]))
    assert [b.name for b in scene.bodies] == ["b", "a"]


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_the_start_overlap_tolerance_is_relative_to_the_pair_s_size(scale):
    """Two balls of radius 0.1·scale: an overlap of half TOL_START_OVERLAP × (ρa + ρb) is rounding and loads,
    twice that is refused, at every scale."""
    size = 0.2 * scale
    for factor, loads in ((0.5, True), (2.0, False)):
        depth = factor * TOL_START_OVERLAP * size
        bodies = [{"name": "b", **BALL, "radius": 0.1 * scale},
                  {"name": "a", **BALL, "radius": 0.1 * scale, "position": [size - depth, 0.0, 0.0]}]
        data = contact_scene(bodies, effects=("contact",))
        if loads:
            scene_from_dict(data)
        else:
            with pytest.raises(SceneError, match=f"overlaps body 'b' by {depth:.3g} m at t = 0"):
                scene_from_dict(data)


def test_the_moving_body_is_named_and_the_first_overlap_in_scene_order():
    """Three 0.2 m cubes 'stacked' with the top one at z = 0.15 (inside both below): the one placed last is
    named, with the first body it overlaps; a body sunk into the ground is named, not the ground, whichever
    comes first in the file."""
    cubes = [{"name": f"b{k}", **CUBE, "position": [0.0, 0.0, z]} for k, z in ((1, 0.1), (2, 0.3), (3, 0.15))]
    with pytest.raises(SceneError, match=r"body 'b3': field 'position': overlaps body 'b1' by 0\.15 m at t = 0"):
        scene_from_dict(contact_scene([GROUND] + cubes))
    for bodies in ([GROUND, upper(CUBE, 0.05)], [upper(CUBE, 0.05), GROUND]):
        with pytest.raises(SceneError, match=r"body 'a': field 'position': overlaps body 'ground' by 0\.05 m"):
            scene_from_dict(contact_scene(bodies))


def test_overlap_is_legal_without_contact_and_between_static_bodies():
    """Without "contact" bodies pass through each other by design; static bodies never move."""
    sunk = [GROUND, upper(CUBE, 0.0)]
    scene_from_dict(contact_scene(sunk, effects=("gravity",)))  # the [contact] table is there, unused
    table = {"name": "table", "shape": "box", "size": [0.2, 0.2, 0.2], "static": True, "position": [0.0, 0.0, 0.05]}
    wall = {"name": "wall", "shape": "plane", "normal": [1.0, 0.0, 0.0], "position": [-0.05, 0.0, 0.0]}
    box = {"name": "a", **CUBE, "position": [1.0, 0.0, 0.1]}
    scene_from_dict(contact_scene([GROUND, table, wall, box]))  # ground, table and wall overlap each other


def test_the_start_overlap_check_pays_only_for_pairs_the_broad_phase_finds(monkeypatch):
    """1000 spheres on a 10 × 10 × 10 lattice 0.5 m apart, the bottom layer resting on the ground: one
    narrow-phase call for each of the 100 that touch the plane, none for the 499 500 pairs of spheres."""
    from reference.collision import narrow_phase

    calls = []
    distance = narrow_phase.distance
    monkeypatch.setattr(narrow_phase, "distance", lambda *a: calls.append(1) or distance(*a))
    balls = [{"name": f"s{i}-{j}-{k}", **BALL, "position": [0.5 * i, 0.5 * j, 0.1 + 0.5 * k]}
             for i in range(10) for j in range(10) for k in range(10)]
    scene_from_dict(contact_scene(balls + [GROUND]))
    assert len(calls) == 100


# --- time steps that cannot work ------------------------------------------------------------------

def test_a_dt_larger_than_the_duration_is_refused_saying_what_to_do():
    """dt = 10 s for a 3 s scene would be one step (2 samples): refused by the time grid, for an override
    and for the scene's own dt; dt = duration is one step, and allowed."""
    import reference as rb

    scene = scene_from_dict(contact_scene([GROUND, upper(BALL, 1.0)]))
    message = ("dt = 10 s is larger than the duration 3 s: the run would be one step of 3 s (2 samples); "
               "use dt <= duration (e.g. 0.03 s for 100 steps), or a longer duration")
    with pytest.raises(rb.SimulationError) as info:
        rb.simulate(scene, dt=10.0)
    assert str(info.value) == message
    with pytest.raises(rb.SimulationError, match="dt = 10 s is larger than the duration 3 s"):
        rb.simulate(scene.replace(dt=10.0))
    rb.simulate(scene.replace(duration=0.002), dt=0.002)  # dt = duration: one step, allowed


def test_the_cli_refuses_dt_above_the_duration_in_one_line(capsys):
    from validation.cli import main

    assert main(["simulate", "ball-drop", "--dt", "10"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("rigid simulate: error: dt = 10 s is larger than the duration ") and err.count("\n") == 1


def ball_drop(dt):
    return scene_from_dict(contact_scene([upper(BALL, 1.0), GROUND], dt=dt, duration=20.0))


def box_on_ground(dt):
    return scene_from_dict(contact_scene([upper(CUBE, 0.1), GROUND], dt=dt, duration=20.0))


@pytest.mark.parametrize("make", [ball_drop, box_on_ground])
@pytest.mark.parametrize("dt", [10.0, 0.5])
def test_a_resting_speed_above_every_meeting_speed_warns_saying_what_to_do(make, dt):
    """|g|·dt = 98.1 or 4.9 m/s against a ball dropped from 1 m (hits at 4.2 m/s) or a box on the ground:
    every impact would be resting. One line, with a dt at which it no longer warns."""
    import re
    import warnings

    from reference.scene import RestingSpeedWarning
    from reference.simulate import build_pipeline

    scene = make(dt)
    with pytest.warns(RestingSpeedWarning) as record:
        build_pipeline(scene)
    (w,) = record
    message = str(w.message)
    assert "\n" not in message and f"the default resting speed |g|·dt = {9.81 * dt:.3g} m/s" in message
    assert "every impact would be treated as resting contact" in message
    assert "or set [contact] resting_speed below" in message
    good = float(re.search(r"use dt <= ([0-9.e-]+) s", message).group(1))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RestingSpeedWarning)
        build_pipeline(make(good))  # the dt it names works
        build_pipeline(scene, integrator="exact")  # exact's resting speed is not |g|·dt
        given = scene.replace(contact=scene.contact.__class__(restitution=0.5, friction=None, resting_speed=1e-3))
        build_pipeline(given)  # a resting speed the scene gives is the author's choice


def test_the_meeting_speed_is_the_initial_speeds_plus_the_drop_onto_what_does_not_fall():
    """A ball dropped from rest, centre 1 m over the ground: √(2|g|(1 m + r)), its top falling to the plane;
    two balls approaching at 1 m/s in free fall, with nothing static: gravity adds nothing."""
    assert ball_drop(1e-3).meeting_speed() == pytest.approx(math.sqrt(2 * 9.81 * 1.1), rel=TOL_ROUNDOFF)
    pair = [{"name": "l", **BALL, "velocity": [0.5, 0.0, 0.0]},
            {"name": "r", **BALL, "position": [1.0, 0.0, 0.0], "velocity": [-0.5, 0.0, 0.0]}]
    assert scene_from_dict(contact_scene(pair)).meeting_speed() == pytest.approx(1.0, rel=TOL_ROUNDOFF)


def test_a_first_landing_below_the_resting_speed_warns_and_the_dt_it_names_does_not():
    """A ball (r = 0.1 m) from z = 1.2 m lands at √(2|g|·1.1 m) = 4.65 m/s; |g|·dt = 4.91 m/s at dt = 0.5 s is
    above it (though not above the highest-point estimate 5.05 m/s): that landing would be plastic. A box tilted
    corner-down lands from its lowest corner; a body already touching the plane has no first landing."""
    import re
    import warnings

    from scipy.spatial.transform import Rotation

    from reference.scene import RestingSpeedWarning
    from reference.simulate import build_pipeline

    def ball(dt, z=1.2):
        return scene_from_dict(contact_scene([{"name": "ball", **BALL, "position": [0.0, 0.0, z]}, GROUND], dt=dt))

    ((body, plane, speed),) = ball(0.5).first_landings()
    assert (body, plane) == ("ball", "ground") and speed == pytest.approx(math.sqrt(2 * 9.81 * 1.1), rel=TOL_ROUNDOFF)
    assert ball(0.5).meeting_speed() > 9.81 * 0.5  # the other warning would not say it
    with pytest.warns(RestingSpeedWarning) as record:
        build_pipeline(ball(0.5))
    (w,) = record
    assert "the speed at which 'ball' first lands on 'ground'" in str(w.message) and "\n" not in str(w.message)
    good = float(re.search(r"use dt <= ([0-9.e-]+) s", str(w.message)).group(1))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RestingSpeedWarning)
        build_pipeline(ball(good))
    assert ball(0.5, z=0.1).first_landings() == []  # resting on the ground: nothing lands
    up = scene_from_dict(contact_scene([{"name": "ball", **BALL, "position": [0.0, 0.0, 1.2],
                                         "velocity": [0.0, 0.0, 3.0]}, GROUND], dt=1e-3))
    ((_, _, speed),) = up.first_landings()  # thrown up at 3 m/s, it comes back through 1.2 m at 3 m/s
    assert speed == pytest.approx(math.sqrt(3.0**2 + 2 * 9.81 * 1.1), rel=TOL_ROUNDOFF)
    tilt = Rotation.from_rotvec([0.0, 0.3, 0.0])
    corner = np.max(-(np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * 0.05)
                    @ tilt.as_matrix().T @ [0.0, 0.0, 1.0])
    box = {"name": "box", "shape": "box", "size": [0.1, 0.1, 0.1], "mass": 1.0, "position": [0.0, 0.0, 0.5],
           "orientation": np.roll(tilt.as_quat(), 1).tolist()}
    ((_, _, speed),) = scene_from_dict(contact_scene([box, GROUND], dt=1e-3)).first_landings()
    assert speed == pytest.approx(math.sqrt(2 * 9.81 * (0.5 - corner)), rel=TOL_ROUNDOFF)


def test_no_builtin_scene_warns_at_its_own_dt():
    import warnings

    from reference.scene import RestingSpeedWarning
    from reference.simulate import build_pipeline
    from validation import builtin

    with warnings.catch_warnings():
        warnings.simplefilter("error", RestingSpeedWarning)
        for name in builtin.scene_names():
            build_pipeline(builtin.resolve(name))


def test_the_cli_prints_the_resting_speed_warning_as_one_line(capsys):
    from validation.cli import main

    assert main(["simulate", "box-resting", "--dt", "0.5", "--explain"]) == 0
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("rigid simulate: warning: <builtin:box-resting>: the default "
                                                   "resting speed |g|·dt = 4.91 m/s (dt = 0.5 s) is above ")


def test_acting_gravity_is_the_scene_gravity_only_with_the_effect():
    falling = scene_from_dict({"name": "s", "duration": 1.0, "dt": 0.1, "effects": ["gravity"],
                               "gravity": [0.0, -1.0, -9.0], "bodies": [
                                   {"name": "b", "shape": "sphere", "radius": 0.1, "mass": 1.0}]})
    assert falling.acting_gravity.tolist() == [0.0, -1.0, -9.0]
    floating = falling.replace(effects=())
    assert floating.acting_gravity.tolist() == [0.0, 0.0, 0.0] and floating.gravity.tolist() == [0.0, -1.0, -9.0]
