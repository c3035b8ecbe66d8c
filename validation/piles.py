"""Seeded scenes of many bodies in contact: piles, a tower, a row, mixed spheres and boxes (``rigid bench``).

    scene = pile(18, seed=0)       # 18 boxes of 0.1 m in layers of 3 × 3, slightly tilted, dropped on a plane
    scene = tower(10)              # 10 cubes standing still, each on the one below
    scene = row(100)               # 100 boxes resting flat on a plane, apart from each other
    scene = mixed(9, seed=0)       # spheres and boxes alternating in one dropped layer
    scene = column(15, seed=0)     # 15 spheres dropped into a square column 3 r wide between four walls
    min_separation(scene)          # the smallest signed distance between two bodies, m (< 0: overlap)
    text = to_toml(scene)          # the scene as a scene file, for ``rigid simulate FILE.toml``

Every scene is a ``reference.scene.Scene`` (through ``scene_from_dict``, so it is checked like a file), the
same scene that ours, MuJoCo and pybullet run through ``validation.engines``. The same arguments give the same
scene, digit for digit: the only randomness is ``numpy.random.default_rng(seed)``.

The layout of a pile (and of ``mixed``): cell k of a layer of 3 × 3 sits at

    x = PITCH_XY · (k mod 3 − 1) + jitter,   y = PITCH_XY · (⌊k/3⌋ mod 3 − 1) + jitter,
    z = EDGE/2 + DROP + PITCH_Z · ⌊k/9⌋

with a jitter uniform in ±JITTER and a tilt about a random axis by an angle uniform in [0, MAX_TILT]. A box
of half edge a tilted by θ reaches at most a·(1 + √2 sin θ) from its centre along any world axis (+3.5 mm at
θ = 0.05 rad), far inside the gaps PITCH_XY − EDGE = 20 mm and PITCH_Z − EDGE = 30 mm: nothing touches at
t = 0, and the first layer lands after √(2·DROP/g) ≈ 45 ms.

The column is the stacking experiment of Horak and Trinkle's comparison of contact models ("On the
similarities and differences among contact models in robot simulation", IEEE RA-L 2019): spheres of radius
r = EDGE/2 dropped one above another into a square column COLUMN_WIDTH = 3 r wide between four static walls
(planes), μ = 0.3, ε = 0, dt = 1e-2. Sphere k starts at z = r + DROP + COLUMN_PITCH·k, offset from the axis by a
jitter uniform in ±COLUMN_JITTER in x and y (inside the play COLUMN_WIDTH/2 − r = r/2, so it touches no wall);
COLUMN_PITCH = 2.2 r keeps neighbours 0.2 r apart whatever the jitter: nothing touches at t = 0. A column
cannot hold a straight stack: each sphere falls off the one below to a wall, and the spheres settle in a
zigzag, each touching a wall or two, its neighbours and (the lowest) the ground — a heavily indeterminate
load.
"""

from __future__ import annotations

import json

import numpy as np

__all__ = ["pile", "tower", "row", "mixed", "column", "scenes", "min_separation", "to_toml", "KINDS", "PILE_COUNTS", "EDGE",
           "FRICTION", "RESTITUTION"]

EDGE = 0.1  # m: the edge of every box (and the diameter of every sphere)
MASS = 1.0  # kg per body
FRICTION, RESTITUTION = 0.5, 0.2  # μ and ε of every pair (the piles)
PITCH_XY = EDGE + 0.02  # m: centre to centre within a layer (a gap of 20 mm)
PITCH_Z = EDGE + 0.03  # m: layer to layer (a gap of 30 mm)
DROP = 0.01  # m: the first layer's gap above the plane
JITTER = 2e-3  # m: the largest horizontal offset of a body from its cell
MAX_TILT = 0.05  # rad: the largest tilt of a body (about a random axis)
ROW_PITCH = EDGE + 0.05  # m: box to box along the row (apart: each touches only the plane)
PILE_DT, RESTING_DT = 1e-3, 1e-2  # s: dropped bodies, and bodies that stand still (the tower, the row)
OUTPUT_DT = 1e-2  # s: every scene is sampled every 10 ms

COLUMN_WIDTH = 1.5 * EDGE  # m: 3 r between opposite walls (r = EDGE/2)
COLUMN_PITCH = 1.1 * EDGE  # m: sphere to sphere at the start (2.2 r)
COLUMN_JITTER = 0.25 * EDGE  # m: the largest offset of a sphere from the column's axis, in x and in y (r/2)
COLUMN_FRICTION, COLUMN_RESTITUTION = 0.3, 0.0  # μ and ε of Horak and Trinkle's stacking experiment

KINDS = ("pile", "tower", "row", "mixed", "column")  # the scenes of ``scenes``
PILE_COUNTS = (4, 9, 18, 36, 72)  # boxes per pile (issue 22)
COLUMN_COUNTS = (1, 2, 4, 8, 15)  # spheres per column (the paper plots 1 to 15)

# What ``rigid bench --only contact-scale`` runs by default (``validation.bench`` reads these; they are here, in a
# module that imports only numpy, so that the command line names them in its help without importing the simulator)
BENCH_INTEGRATORS = ("symplectic_euler", "rk4")  # ours: fixed-step integrators (every one of them takes contact)
BENCH_DURATION = 0.2  # s simulated per run (the figures: 1 s); the piles land within it (≈ 45 ms)
BENCH_CAP = 60.0  # s of wall time per run of ours, counted from its first step (its start-up not included)


def pile(n, seed=0, dt=PILE_DT, duration=1.0):
    """n boxes of EDGE in layers of 3 × 3 (the last layer filled in cell order), slightly tilted and offset
    (module docstring), dropped on the plane z = 0: gravity, contact and friction, μ = 0.5, ε = 0.2."""
    return _dropped(f"pile-{n}", ["box"] * n, seed, dt, duration,
                    f"{n} boxes of {EDGE:g} m in layers of 3 x 3, slightly tilted, dropped on a plane (seed {seed})")


def mixed(n=9, seed=0, dt=PILE_DT, duration=1.0):
    """n bodies in the layout of ``pile``, spheres (diameter EDGE) and boxes alternating, dropped on the plane."""
    shapes = ["sphere" if k % 2 == 0 else "box" for k in range(n)]
    return _dropped(f"mixed-{n}", shapes, seed, dt, duration,
                    f"{n} spheres and boxes alternating in layers of 3 x 3, dropped on a plane (seed {seed})")


def tower(n=10, dt=RESTING_DT, duration=3.0):
    """n cubes of EDGE stacked exactly (each face on the one below, the lowest on the plane), at rest."""
    bodies = [_body(f"c{k}", "box", [0.0, 0.0, EDGE / 2 + EDGE * k]) for k in range(n)]
    return _scene(f"tower-{n}", f"{n} cubes of {EDGE:g} m standing still, one on another", bodies, dt, duration)


def row(n=100, dt=RESTING_DT, duration=1.0):
    """n boxes of EDGE flat on the plane along x, ROW_PITCH apart (each touches the plane only), at rest."""
    bodies = [_body(f"b{k}", "box", [ROW_PITCH * k, 0.0, EDGE / 2]) for k in range(n)]
    return _scene(f"row-{n}", f"{n} boxes of {EDGE:g} m resting on a plane in a row", bodies, dt, duration)


def scenes(kinds=KINDS, counts=PILE_COUNTS, seed=0, column_counts=COLUMN_COUNTS):
    """[(kind, scene)]: a pile per N in ``counts``, the tower of 10 cubes, the row of 100 boxes, 9 mixed spheres
    and boxes, a column per N in ``column_counts``, for each of ``kinds`` in that order."""
    made = {"pile": lambda: [pile(n, seed=seed) for n in counts], "tower": lambda: [tower(10)],
            "row": lambda: [row(100)], "mixed": lambda: [mixed(9, seed=seed)],
            "column": lambda: [column(n, seed=seed) for n in column_counts]}
    unknown = [k for k in kinds if k not in made]
    if unknown:
        raise ValueError(f"unknown scene kind(s) {unknown}; known: {', '.join(KINDS)}")
    return [(kind, scene) for kind in kinds for scene in made[kind]()]


def min_separation(scene, state=None):
    """The smallest signed distance between two bodies of ``scene`` (not both static), m: < 0 is the deepest
    overlap, 0 bodies touching, > 0 all apart (a lower bound of the smallest gap); +inf with fewer than two.

    state : a ``reference.state.State`` (default: the scene's initial state)

    Pairs whose bounding spheres are apart (|xi − xj| > ρi + ρj) are skipped: they cannot overlap, and their
    gap is larger than that of any pair which is measured by the narrow phase (``narrow_phase.distance``).
    """
    from reference.collision import narrow_phase
    from reference.collision.shapes import from_spec

    model = scene.model()
    state = scene.initial_state() if state is None else state
    shapes = [from_spec(s) for s in model.shapes]
    radius = np.array([np.inf if s.kind == "plane" else s.bounding_radius for s in shapes])
    x, R = np.asarray(state.x), np.asarray(state.R)
    i, j = np.triu_indices(model.n, k=1)
    near = (model.dynamic[i] | model.dynamic[j]) & (np.linalg.norm(x[i] - x[j], axis=1) <= radius[i] + radius[j])
    gaps = [narrow_phase.distance(shapes[a], x[a], R[a], shapes[b], x[b], R[b]) for a, b in zip(i[near], j[near])]
    return float(min(gaps, default=np.inf))


def to_toml(scene):
    """``scene`` as the text of a scene file (format v1) that ``load_scene`` reads back to the same scene:
    its ``to_dict()``, top-level keys, then the [contact] table, then one [[bodies]] table per body."""
    data = scene.to_dict()
    tables = {k: data.pop(k) for k in ("contact", "damping") if data.get(k) is not None}
    bodies = data.pop("bodies")
    lines = [f"# {scene.name}, made by validation.piles", *(f"{k} = {_toml(v)}" for k, v in data.items())]
    for name, table in tables.items():
        lines += ["", f"[{name}]", *(f"{k} = {_toml(v)}" for k, v in table.items())]
    for body in bodies:
        lines += ["", "[[bodies]]", *(f"{k} = {_toml(v)}" for k, v in body.items())]
    return "\n".join(lines) + "\n"


def _toml(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(float(value)) if isinstance(value, float) else str(int(value))


# --- building blocks --------------------------------------------------------------------------------------


def column(n, seed=0, dt=RESTING_DT, duration=1.0):
    """n spheres of radius EDGE/2 dropped one above another into a square column COLUMN_WIDTH wide between four
    static walls, on the plane z = 0 (module docstring): gravity, contact and friction, μ = 0.3, ε = 0."""
    gen = np.random.default_rng(seed)
    r = EDGE / 2
    bodies = []
    for k in range(n):
        x, y = gen.uniform(-COLUMN_JITTER, COLUMN_JITTER, 2)
        bodies.append(_body(f"s{k}", "sphere", [x, y, r + DROP + COLUMN_PITCH * k]))
    half = COLUMN_WIDTH / 2
    walls = [{"name": name, "shape": "plane", "position": [sx * half, sy * half, 0.0], "normal": [-sx, -sy, 0.0]}
             for name, sx, sy in (("wall-x-", -1.0, 0.0), ("wall-x+", 1.0, 0.0), ("wall-y-", 0.0, -1.0),
                                  ("wall-y+", 0.0, 1.0))]
    return _scene(f"column-{n}", f"{n} spheres of radius {r:g} m dropped into a column {COLUMN_WIDTH:g} m wide "
                  f"between four walls (seed {seed})", bodies + walls, dt, duration,
                  contact={"restitution": COLUMN_RESTITUTION, "friction": COLUMN_FRICTION})


def _dropped(name, shapes, seed, dt, duration, description):
    gen = np.random.default_rng(seed)
    bodies = []
    for k, shape in enumerate(shapes):
        cell, layer = k % 9, k // 9
        jitter = gen.uniform(-JITTER, JITTER, 2)
        position = [PITCH_XY * (cell % 3 - 1) + jitter[0], PITCH_XY * (cell // 3 - 1) + jitter[1],
                    EDGE / 2 + DROP + PITCH_Z * layer]
        bodies.append(_body(f"{shape[0]}{k}", shape, position, _tilt(gen)))
    return _scene(name, description, bodies, dt, duration)


def _tilt(gen):
    """A unit quaternion (w, x, y, z) turning by an angle uniform in [0, MAX_TILT] about a uniform random axis."""
    axis = gen.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = gen.uniform(0.0, MAX_TILT)
    return [float(np.cos(angle / 2)), *(float(c) for c in np.sin(angle / 2) * axis)]


def _body(name, shape, position, orientation=(1.0, 0.0, 0.0, 0.0)):
    geometry = {"shape": "box", "size": [EDGE] * 3} if shape == "box" else {"shape": "sphere", "radius": EDGE / 2}
    return {"name": name, **geometry, "mass": MASS, "position": [float(c) for c in position],
            "orientation": list(orientation)}


def _scene(name, description, bodies, dt, duration, contact=None):
    from reference.scene import scene_from_dict

    ground = {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}
    return scene_from_dict({
        "name": name, "description": description, "duration": float(duration), "dt": float(dt),
        "output_dt": max(OUTPUT_DT, float(dt)), "effects": ["gravity", "contact", "friction"],
        "gravity": [0.0, 0.0, -9.81],
        "contact": contact or {"restitution": RESTITUTION, "friction": FRICTION},
        "bodies": bodies + [ground]}, source=f"<validation.piles:{name}>")
