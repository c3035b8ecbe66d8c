"""The broad phase: sweep and prune finds exactly the overlapping boxes (against all N² pairs), planes pair
with what reaches them, and two static bodies never pair."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.collision.broad_phase import BroadPhase, swept_boxes, sweep_and_prune
from reference.collision.shapes import Plane, Sphere, box


def brute_force(lo, hi):
    """Every pair whose boxes overlap on all three axes, by testing all N(N−1)/2 pairs."""
    return sorted((i, j) for i, j in itertools.combinations(range(len(lo)), 2)
                  if np.all(lo[i] <= hi[j]) and np.all(lo[j] <= hi[i]))


@given(st.integers(0, 2**32 - 1), st.integers(1, 40), st.booleans())
@settings(max_examples=60)
def test_sweep_and_prune_finds_exactly_the_overlapping_boxes(seed, n, on_grid):
    gen = np.random.default_rng(seed)
    centres = gen.uniform(0.0, 10.0, (n, 3))
    if on_grid:  # many equal lower bounds: ties in the sort
        centres = np.round(centres)
    half = gen.uniform(0.0, 1.5, (n, 1))
    lo, hi = centres - half, centres + half
    assert sweep_and_prune(lo, hi) == brute_force(lo, hi)


def test_touching_boxes_count_as_overlapping():
    lo = np.array([[0.0, 0, 0], [1.0, 0, 0]])
    hi = np.array([[1.0, 1, 1], [2.0, 1, 1]])
    assert sweep_and_prune(lo, hi) == [(0, 1)]


def test_swept_box_covers_both_ends_and_the_radius():
    lo, hi = swept_boxes(np.array([[0.0, 0, 0]]), np.array([[1.0, -2, 0]]), np.array([0.5]), 0.1)
    np.testing.assert_allclose(lo, [[-0.6, -2.6, -0.6]])
    np.testing.assert_allclose(hi, [[1.6, 0.6, 0.6]])


def test_planes_pair_with_the_bodies_that_reach_them_and_statics_never_pair():
    shapes = [Sphere(0.1), box([0.2, 0.2, 0.2]), Plane(np.array([0.0, 0.0, 1.0])), Sphere(0.1)]
    dynamic = np.array([True, True, False, False])  # the last sphere is static, resting on the plane
    bp = BroadPhase(shapes, dynamic)
    x0 = np.array([[0.0, 0, 0.5], [5.0, 0, 0.18], [0.0, 0, 0.0], [9.0, 0, 0.1]])
    x1 = x0 + [[0, 0, -0.45], [0, 0, 0], [0, 0, 0], [0, 0, 0]]  # the sphere falls to 0.05 m
    pairs = bp.pairs(x0, x1, 0.0)
    # sphere 0 reaches the plane (its swept sphere dips below z = 0); the box's bounding sphere
    # (ρ = 0.173) at 0.18 does not; the static sphere touches the static plane but is never paired
    assert pairs == [(0, 2)]
    assert bp.pairs(x0, x0, 0.0) == []  # before falling: sphere 0 is 0.4 m above


@given(st.integers(0, 2**32 - 1), st.integers(2, 50), st.sampled_from(["random", "rows", "one-giant"]))
@settings(max_examples=80)
def test_both_candidate_kinds_hold_every_overlapping_pair_once(seed, n, layout):
    """The sweep's and the grid's candidates each contain every overlapping pair, none twice, so the exact
    test after either finds the same pairs (the broad phase picks whichever has fewer)."""
    from reference.collision.broad_phase import _expand, _grid_ranges, _sweep_ranges

    gen = np.random.default_rng(seed)
    centres = gen.uniform(0.0, 10.0, (n, 3))
    half = gen.uniform(0.05, 1.0, (n, 1))
    if layout == "rows":  # bodies on a plane in rows: equal x and z bounds, the sweep's worst case
        centres = np.round(centres)
        centres[:, 2] = 0.0
    if layout == "one-giant":  # one body much larger than the rest: the grid's worst case
        half[0] = 50.0
    lo, hi = centres - half, centres + half
    expected = set(brute_force(lo, hi))
    for ranges in (_sweep_ranges(lo, hi), _grid_ranges(lo, hi)):
        i, j = _expand(*ranges)
        candidates = [(min(a, b), max(a, b)) for a, b in zip(i.tolist(), j.tolist())]
        assert len(candidates) == len(set(candidates))  # no pair twice
        assert expected <= set(candidates)


def test_grid_is_chosen_for_bodies_spread_over_a_plane_and_finds_no_pair_among_apart_ones():
    """1024 spheres 0.5 m apart on a 32 × 32 grid: the sweep has 15 872 candidates (whole rows overlap
    in x), the grid none; there are no overlapping pairs."""
    from reference.collision.broad_phase import _grid_ranges, _sweep_ranges

    k = np.arange(1024)
    centres = np.stack([0.5 * (k % 32), 0.5 * (k // 32), np.full(1024, 0.1)], axis=1)
    lo, hi = centres - 0.1, centres + 0.1
    assert _sweep_ranges(lo, hi)[3].sum() == 32 * (31 * 32 // 2)
    assert _grid_ranges(lo, hi)[3].sum() == 0
    assert sweep_and_prune(lo, hi) == []


def test_one_body_alone_has_no_pairs_and_its_scene_runs():
    """A single sphere with contact declared and nothing to meet: no pair (it used to fail on an empty list
    of candidate arrays), and the run is the free fall."""
    import reference as rb
    from reference.collision.broad_phase import BroadPhase
    from reference.collision.shapes import from_spec
    from reference.scene import scene_from_dict

    phase = BroadPhase([from_spec({"shape": "sphere", "radius": 0.1})], np.array([True]))
    assert phase.pair_array(np.zeros((1, 3)), np.ones((1, 3)), 0.0).shape == (0, 2)
    scene = scene_from_dict({"name": "alone", "duration": 0.1, "dt": 1e-2, "effects": ["gravity", "contact"],
                             "contact": {"restitution": 0.5},
                             "bodies": [{"name": "ball", "shape": "sphere", "radius": 0.1, "mass": 1.0}]})
    traj = rb.simulate(scene, integrator="rk4")
    assert traj.x[-1, 0, 2] == pytest.approx(-0.5 * 9.81 * 0.1**2, rel=1e-12)  # rk4 is exact on a parabola
