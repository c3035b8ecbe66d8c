"""Broad phase (before "alle Kontakte bestimmen"): which pairs of bodies can touch during a step at all.

Each finite body is enclosed over the whole step by an axis-aligned box: the box around its bounding
sphere (centre of mass, radius ρ = max |r̄| over the solid) at the start and at the end of the step, grown
by ``margin``. A body's COM moves along a smooth path between the two ends; under constant forces the path
is a parabola whose sag over a step of h is at most ½|a|h², which the caller includes in ``margin``.

The boxes that overlap are found among candidates of one of two kinds, whichever are fewer (both counts
cost an O(N log N) sort and binary searches; then only the chosen candidates are tested on all three axes):

* sweep and prune: sort the boxes' lower x bounds; a box's candidates are the boxes after it whose x
  interval has begun before its own ends. The cost is the sort plus the number of x-overlapping pairs, not
  N², but bodies spread over a plane overlap in x along whole rows (~N^1.5/2: 15 872 candidates for 1024
  spheres on a 32 × 32 grid);
* a uniform grid of cells as wide as the widest box: a box's candidates are the boxes in its cell and the
  neighbouring ones, O(N) for bodies of similar size however they are spread, and poor when one body is much
  larger than the rest (every body then shares a few cells), which the sweep handles well.

Planes are infinite: they are not boxes. Every finite body is paired with every plane whose half-space its
swept bounding sphere reaches (n·x − ρ ≤ margin at either end): O(N·P), and scenes have few planes.
Two static bodies never make a pair (nothing can move them).
"""

from __future__ import annotations

import numpy as np

__all__ = ["swept_boxes", "sweep_and_prune", "BroadPhase", "candidate_pairs", "candidates", "prediction",
           "pairs_along", "covered", "clear_ahead", "APART_HORIZON_STEPS"]

# While every body is apart, the broad phase looks up to this many steps ahead at once, so that a scene with
# contact declared and nothing touching pays for its broad phase about once per this many steps.
APART_HORIZON_STEPS = 64


def swept_boxes(x0, x1, radius, margin):
    """Axis-aligned boxes enclosing each bounding sphere over a step: (lo, hi), each (N, 3), m.

    x0, x1 : (N, 3) centres of mass at the start and end of the step;  radius : (N,) bounding radii ρ;
    margin : scalar or (N,) extra growth (the path's sag, the contact distance).
    """
    grow = (np.asarray(radius, dtype=float) + margin)[:, None]
    return np.minimum(x0, x1) - grow, np.maximum(x0, x1) + grow


def sweep_and_prune(lo, hi):
    """All pairs (i, j), i < j, whose boxes [lo, hi] overlap on every axis, sorted. lo, hi : (N, 3)."""
    return [tuple(p) for p in _sweep_and_prune(lo, hi).tolist()]


def _sweep_and_prune(lo, hi):
    """``sweep_and_prune`` as a (P, 2) int array, rows sorted: the exact overlap test on the candidates of
    the sweep along x or of the uniform grid, whichever has fewer (module docstring)."""
    if len(lo) < 2:
        return np.zeros((0, 2), dtype=int)
    ranges = [_sweep_ranges(lo, hi)]
    grid = _grid_ranges(lo, hi) if ranges[0][3].sum() > GRID_WORTH * len(lo) else None
    if grid is not None and grid[3].sum() < ranges[0][3].sum():
        ranges = [grid]
    i, j = _expand(*ranges[0])
    overlap = np.all(lo[i] <= hi[j], axis=1) & np.all(lo[j] <= hi[i], axis=1)
    return _sorted_rows(np.minimum(i, j)[overlap], np.maximum(i, j)[overlap])


def _expand(order, rows, lower, count):
    """The candidate pairs (order[r_k], order[lower_k + m]) for m < count_k, over all k: (i, j) arrays."""
    first = np.repeat(rows, count)
    start = np.repeat(np.cumsum(count) - count, count)
    second = np.repeat(lower, count) + (np.arange(len(first)) - start)
    return order[first], order[second]


def _sweep_ranges(lo, hi):
    """Sweep along x: sorted by the lower x bound, box k overlaps in x exactly the boxes after it in that
    order whose lower bound is ≤ its upper bound, counted by one binary search each (``searchsorted``).
    -> (order, rows, lower, count) for ``_expand``."""
    n = len(lo)
    order = np.argsort(lo[:, 0], kind="stable")
    last = np.searchsorted(lo[order, 0], hi[order, 0], side="right")  # order[k+1 : last[k]] overlap k in x
    rows = np.arange(n)
    return order, rows, rows + 1, np.maximum(last - rows - 1, 0)


# The grid is tried only when the sweep has more than this many candidates per box: below, its own count
# (fourteen binary searches per box) would cost more than it could save.
GRID_WORTH = 4
# The grid's cell is this much wider than the widest box, so that a box never reaches past the next cell
# even with the round-off of (lo − origin)/cell (relative 1e-16 of up to GRID_MAX_CELLS cells).
GRID_GROWTH = 1.01
GRID_MAX_CELLS = 2.0 ** 60  # cells of the grid's bounding box, so that a cell's index fits an int64
_FORWARD = np.array([o for o in np.ndindex(3, 3, 3) if tuple(np.subtract(o, 1)) > (0, 0, 0)]) - 1  # 13 offsets


def _grid_ranges(lo, hi):
    """Uniform grid: cells of the widest box's size (times GRID_GROWTH), each box in the cell of its lower
    corner. A box spans at most its own cell and the next along each axis, so overlapping boxes sit in the
    same or in neighbouring cells; each pair is found once, from the box whose cell comes first (the same
    cell, or one of the 13 neighbours that follow it in index order). -> ``_expand``'s arrays, or None where
    the grid would have more cells than an int64 indexes (bodies very far apart: the sweep does there)."""
    cell = float(np.max(hi - lo)) * GRID_GROWTH
    origin = lo.min(axis=0)
    span = (lo.max(axis=0) - origin) / cell
    if not (cell > 0.0 and np.all(np.isfinite(span)) and np.prod(span + 3.0) < GRID_MAX_CELLS):
        return None
    q = np.floor((lo - origin) / cell).astype(np.int64) + 1  # 1 … ; the neighbours q ± 1 stay ≥ 0
    dims = q.max(axis=0) + 2
    key = (q[:, 0] * dims[1] + q[:, 1]) * dims[2] + q[:, 2]
    order = np.argsort(key, kind="stable")
    key = key[order]
    n = len(key)
    run_end = np.searchsorted(key, key, "right")  # the boxes of a cell: sorted positions k … run_end[k] − 1
    step = (_FORWARD[:, 0] * dims[1] + _FORWARD[:, 1]) * dims[2] + _FORWARD[:, 2]  # (13,) key offsets
    wanted = (key[:, None] + step).ravel()
    first = np.minimum(np.searchsorted(key, wanted), n - 1)  # the first box of each neighbouring cell, if any
    found = key[first] == wanted
    lower = np.concatenate([np.arange(1, n + 1), first])
    count = np.concatenate([run_end - np.arange(1, n + 1), np.where(found, run_end[first] - first, 0)])
    rows = np.concatenate([np.arange(n), np.repeat(np.arange(n), len(step))])
    return order, rows, lower, count


def _sorted_rows(a, b):
    """The pairs (a_k, b_k) as a (P, 2) int array in lexicographic order."""
    pairs = np.stack([np.asarray(a, dtype=int), np.asarray(b, dtype=int)], axis=1).reshape(-1, 2)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


class BroadPhase:
    """The constant part of the broad phase for one model (which bodies are planes, their bounding radii),
    so that a step pays only for the arithmetic on positions.

    shapes : N shape objects (``shapes.Sphere | Plane | Polytope``);  dynamic : (N,) bool
    """

    def __init__(self, shapes, dynamic):
        self.dynamic = np.asarray(dynamic, dtype=bool)
        self.planes = [k for k, s in enumerate(shapes) if s.kind == "plane"]
        self.normals = [shapes[k].normal for k in self.planes]
        self.finite = np.array([k for k, s in enumerate(shapes) if s.kind != "plane"], dtype=int)
        self.radius = np.array([shapes[k].bounding_radius for k in self.finite])

    def pairs(self, x0, x1, margin):
        """The pairs of bodies that may touch during the step, sorted: finite pairs by sweep and prune, and
        (body, plane) pairs by the half-space test.

        x0, x1 : (N, 3) positions at the start and end of the step (for a plane: a point on it);
        margin : (N,) or scalar growth, m.
        """
        return [tuple(p) for p in self.pair_array(x0, x1, margin).tolist()]

    def pair_array(self, x0, x1, margin):
        """``pairs`` as a (P, 2) int array, rows (i, j) with i < j in lexicographic order."""
        finite = self.finite
        if len(finite) == 0:
            return np.zeros((0, 2), dtype=int)
        margin = np.broadcast_to(np.asarray(margin, dtype=float), (len(self.dynamic),))
        radius = self.radius + margin[finite]
        found = []
        if len(finite) > 1:
            lo, hi = swept_boxes(x0[finite], x1[finite], radius, 0.0)
            found.append(finite[_sweep_and_prune(lo, hi)])
        for p, normal in zip(self.planes, self.normals):
            lowest = np.minimum((x0[finite] - x0[p]) @ normal, (x1[finite] - x0[p]) @ normal) - radius
            k = finite[lowest <= 0.0]
            found.append(np.stack([np.minimum(k, p), np.maximum(k, p)], axis=1))
        pairs = np.concatenate(found).reshape(-1, 2) if found else np.zeros((0, 2), dtype=int)  # one body, no plane
        pairs = pairs[self.dynamic[pairs[:, 0]] | self.dynamic[pairs[:, 1]]]
        return _sorted_rows(pairs[:, 0], pairs[:, 1])


def candidate_pairs(shapes, dynamic, x0, x1, margin):
    """``BroadPhase(shapes, dynamic).pairs(x0, x1, margin)`` in one call (see there)."""
    return BroadPhase(shapes, dynamic).pairs(x0, x1, margin)


# --- the contact step's stage "candidates" ---------------------------------------------------------------
# world: the contact step's constants (``world.ContactWorld``: system, broad (a BroadPhase), g and accel
# (gravity per body and |g|), damping, touch_margin); state: the bodies' State.

def candidates(world, state, h):
    """The pairs (P, 2) that can meet over the sub-step h from ``state``, and the prediction they came from
    (x0, x1, margin), against which the motion as taken is checked (``covered``)."""
    predicted = (state.x,) + prediction(world, state, h)
    return predicted, world.broad.pair_array(*predicted)


def prediction(world, state, h):
    """Where the broad phase looks before a sub-step is taken: each COM from x to the ballistic
    x + h v + ½ h² g, grown by the path's sag a h²/8 and by a h² for the integrator's deviation from it
    (first-order methods are off by O(a h²)), a = |g| + (damping rate)·|v| per body. -> (x1, margin)."""
    v = state.v(world.system.model)
    a = world.accel + (world.damping * np.linalg.norm(v, axis=1) if world.damping else 0.0)
    return state.x + h * v + 0.5 * h * h * world.g, 1.125 * a * h * h + world.touch_margin


def pairs_along(world, s0, s1, h):
    """The pairs over the sub-step as taken from s0 to s1 (positions), grown by the path's sag and the
    contact distance."""
    sag = world.accel * h * h / 8.0  # a parabola leaves its chord by at most a h²/8
    return world.broad.pair_array(s0.x, s1.x, sag + world.touch_margin)


def covered(world, predicted, s0, s1, h):
    """Did the prediction's swept spheres contain those of the motion as taken from s0 to s1 over h
    (``pairs_along``), so that the broad phase along the motion can find no pair it did not?

    predicted = (x0, x1, margin). The segments x0 → x1 and s0.x → s1.x are, at each fraction of the way,
    at most δ = max(|Δx0|, |Δx1|) apart; so the taken capsule (radius ρ + m) lies in the predicted one
    (radius ρ + margin) if δ + m ≤ margin, and then so do their boxes and their reach towards a plane.
    """
    x0, x1, margin = predicted
    m = world.accel * h * h / 8.0 + world.touch_margin
    delta = np.maximum(np.linalg.norm(s0.x - x0, axis=1), np.linalg.norm(s1.x - x1, axis=1))
    return bool(np.all(delta + m <= margin))


def clear_ahead(world, state, t, h, horizon):
    """Look further ahead while everything is apart: if the predicted boxes over a horizon H of many steps
    meet no pair, no broad phase is needed until t + H. H doubles from 2h up to APART_HORIZON_STEPS steps
    while it stays clear, and starts again from h when a look-ahead is not clear (a step in contact leaves
    it as it was: the next spell apart starts from the last H, checked afresh). The prediction's margins
    (sag and the integrator's O(a H²) deviation from the ballistic path) hold over H as over one step.
    horizon: the last H. -> (t + H, H) if clear, else (None, h)."""
    H = min(max(2.0 * horizon, 2.0 * h), APART_HORIZON_STEPS * h)
    if not len(world.broad.pair_array(state.x, *prediction(world, state, H))):
        return t + H, H
    return None, h
