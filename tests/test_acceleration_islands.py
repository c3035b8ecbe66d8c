"""The acceleration level's rows solved by islands (``acceleration.Rows``): A = G M⁻¹ Gᵀ is block diagonal over
the sets of moving bodies the rows link, so each island's least squares of minimum norm is solved on its own,
and islands of the same number of rows are solved together.

The answers here are independent of that code: the dense G over every body, written out row by row from its
definition (G_r = [d, lever × d] on one, −[d, lever × d] on two), A = G M⁻¹ Gᵀ by matrix products, and numpy's
dense least squares of minimum norm. Tolerance: TOL_SOLVE = 1e-12 relative, round-off of solves of blocks whose
condition numbers are ≲ 1e3 (the random rows here are drawn well conditioned, each block full rank or with an
exact duplicate row, whose minimum-norm share is the same either way).
"""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.collision.acceleration import Rows
from validation import piles

TOL_SOLVE = 1e-12


class _Model:  # the two things Rows reads of a model: the body count and the inverse masses
    def __init__(self, inv_m):
        self.inv_m = np.asarray(inv_m, dtype=float)
        self.n = len(self.inv_m)


def _random_rows(rng, n_bodies, n_rows, static):
    inv_m = rng.uniform(0.5, 2.0, n_bodies)
    inv_m[list(static)] = 0.0
    J_inv = np.zeros((n_bodies, 3, 3))
    for b in range(n_bodies):
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        J_inv[b] = Q @ np.diag(rng.uniform(0.5, 2.0, 3)) @ Q.T if inv_m[b] > 0 else 0.0
    one = rng.integers(0, n_bodies, n_rows)
    two = (one + rng.integers(1, n_bodies, n_rows)) % n_bodies  # never the same body
    d = rng.normal(size=(n_rows, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return _Model(inv_m), J_inv, one, two, d, rng.normal(size=(n_rows, 3)), rng.normal(size=(n_rows, 3))


def _dense(model, J_inv, one, two, d, lever1, lever2):
    """G (R, 6N) and M⁻¹ (6N, 6N), written out."""
    n = model.n
    G = np.zeros((len(d), 6 * n))
    for r in range(len(d)):
        G[r, 6 * one[r]:6 * one[r] + 6] += np.concatenate([d[r], np.cross(lever1[r], d[r])])
        G[r, 6 * two[r]:6 * two[r] + 6] -= np.concatenate([d[r], np.cross(lever2[r], d[r])])
    Minv = np.zeros((6 * n, 6 * n))
    for b in range(n):
        Minv[6 * b:6 * b + 3, 6 * b:6 * b + 3] = model.inv_m[b] * np.eye(3)
        Minv[6 * b + 3:6 * b + 6, 6 * b + 3:6 * b + 6] = J_inv[b]
    return G, Minv


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), n_bodies=st.integers(2, 7), n_rows=st.integers(1, 9),
       n_static=st.integers(0, 2))
def test_the_islands_solve_is_the_dense_minimum_norm_solve(seed, n_bodies, n_rows, n_static):
    rng = np.random.default_rng(seed)
    args = _random_rows(rng, n_bodies, n_rows, range(min(n_static, n_bodies - 1)))
    model = args[0]
    rows = Rows(*args)
    G, Minv = _dense(*args)
    A = G @ Minv @ G.T
    # b in the range of A (rows that share a body may be dependent: more than 6 on one body, or a row between
    # two static bodies, which is 0): the least squares of minimum norm is then unique, and block diagonal over
    # the islands, so the islands' λ must be the dense one whatever A's rank
    b = A @ rng.normal(size=n_rows)
    expected = np.linalg.lstsq(A, b, rcond=1e-10)[0]
    lam = rows.solve(b)
    sigma = np.linalg.svd(A, compute_uv=False)
    kept = sigma[sigma > 1e-10 * sigma[0]] if sigma[0] > 0 else np.ones(1)
    scale = max(1.0, np.max(np.abs(expected)))
    np.testing.assert_allclose(A @ lam, b, atol=TOL_SOLVE * scale * max(1.0, np.max(np.abs(A))))
    np.testing.assert_allclose(lam, expected, atol=TOL_SOLVE * scale * kept[0] / kept[-1])
    static_only = (model.inv_m[args[2]] == 0.0) & (model.inv_m[args[3]] == 0.0)
    assert np.all(lam[static_only] == 0.0)
    # the wrench Gᵀ λ per body, the static ones' reactions included
    u = rng.normal(size=(model.n, 6))
    np.testing.assert_allclose(rows.rates(u), G @ u.reshape(-1), atol=1e-12 * np.max(np.abs(G)) * 6 * model.n)
    np.testing.assert_allclose(rows.wrench(lam, model.n).reshape(-1), G.T @ lam, atol=1e-12 * scale * np.max(np.abs(G)))


def test_two_rows_on_one_moving_body_and_rows_on_static_bodies_only():
    # rows between two static bodies belong to no island and carry no force; a moving body touched by two
    # rows makes one island of both
    model = _Model([0.0, 1.0, 0.0])
    J_inv = np.stack([np.zeros((3, 3)), np.eye(3), np.zeros((3, 3))])
    z = np.array([0.0, 0.0, 1.0])
    rows = Rows(model, J_inv, np.array([1, 1, 0]), np.array([0, 2, 2]), np.stack([z, z, z]),
                np.zeros((3, 3)), np.zeros((3, 3)))
    assert [g.shape for g in rows.islands] == [(1, 2)]
    lam = rows.solve(np.array([1.0, 1.0, 5.0]))
    # two equal rows on one body: the minimum-norm share halves the load between them; the static pair gets 0
    np.testing.assert_allclose(lam, [0.5, 0.5, 0.0], atol=1e-15)


def test_a_row_of_boxes_is_one_island_per_box(monkeypatch):
    # (a whole run: it also depends on the modes the scene's contacts take, sticking at μ = 0.5)
    import dataclasses

    import reference as rb
    from reference.collision import acceleration

    scene = piles.row(5, duration=0.02)
    scene = scene.replace(contact=dataclasses.replace(scene.contact, persistent="acceleration"))
    seen = []
    original = acceleration.Rows.solve

    def recording(self, b):
        seen.append([g.shape for g in self.islands])
        return original(self, b)

    monkeypatch.setattr(acceleration.Rows, "solve", recording)
    rb.simulate(scene, "rk4")
    # each box rests on its four bottom corners, sticking (μ = 0.5): a normal and two tangent rows each, so five
    # islands of twelve rows, solved as one stack (the projection's positions: the four normal rows of each)
    assert [(5, 12)] in seen and all(shapes in ([(5, 12)], [(5, 4)]) for shapes in seen)
