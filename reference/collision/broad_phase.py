"""Broad phase (before "alle Kontakte bestimmen"): which pairs of bodies can touch during a step at all.

Each finite body is enclosed over the whole step by an axis-aligned box: the box around its bounding
sphere (centre of mass, radius ρ = max |r̄| over the solid) at the start and at the end of the step, grown
by ``margin``. A body's COM moves along a smooth path between the two ends; under constant forces the path
is a parabola whose sag over a step of h is at most ½|a|h², which the caller includes in ``margin``.

Sweep and prune: sort the boxes' lower x bounds, walk them once keeping the boxes whose x interval is still
open, and test y and z overlap only for those. The cost is the O(N log N) sort plus the number of
x-overlapping pairs, not N².

Planes are infinite: they are not boxes. Every finite body is paired with every plane whose half-space its
swept bounding sphere reaches (n·x − ρ ≤ margin at either end): O(N·P), and scenes have few planes.
Two static bodies never make a pair (nothing can move them).
"""

from __future__ import annotations

import numpy as np

__all__ = ["swept_boxes", "sweep_and_prune", "BroadPhase", "candidate_pairs"]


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
    """``sweep_and_prune`` as a (P, 2) int array, rows sorted.

    Sorted by the lower x bound, box k overlaps in x exactly the boxes after it in that order whose lower
    bound is ≤ its upper bound: one binary search each (``searchsorted``) counts them, so boxes that overlap
    nothing in x cost no work beyond the sort. Only the x-overlapping pairs are tested in y and z.
    """
    n = len(lo)
    order = np.argsort(lo[:, 0], kind="stable")
    lo_sorted = lo[order, 0]
    last = np.searchsorted(lo_sorted, hi[order, 0], side="right")  # boxes order[k+1 : last[k]] overlap k in x
    count = np.maximum(last - np.arange(n) - 1, 0)
    if not count.any():
        return np.zeros((0, 2), dtype=int)
    first = np.repeat(np.arange(n), count)
    start = np.repeat(np.cumsum(count) - count, count)
    second = first + 1 + (np.arange(len(first)) - start)  # k+1, k+2, … for each k
    i, j = order[first], order[second]
    overlap = np.all(lo[i, 1:] <= hi[j, 1:], axis=1) & np.all(lo[j, 1:] <= hi[i, 1:], axis=1)
    return _sorted_rows(np.minimum(i, j)[overlap], np.maximum(i, j)[overlap])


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
        pairs = np.concatenate(found).reshape(-1, 2)
        pairs = pairs[self.dynamic[pairs[:, 0]] | self.dynamic[pairs[:, 1]]]
        return _sorted_rows(pairs[:, 0], pairs[:, 1])


def candidate_pairs(shapes, dynamic, x0, x1, margin):
    """``BroadPhase(shapes, dynamic).pairs(x0, x1, margin)`` in one call (see there)."""
    return BroadPhase(shapes, dynamic).pairs(x0, x1, margin)
