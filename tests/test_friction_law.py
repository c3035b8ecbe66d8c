"""Coulomb's law at the level of ``collision.friction`` (``project_cone``, ``coulomb_residual``,
``solve_coulomb``, ``ContactProblem``, ``impact_impulse``) and of ``response.impact_rounds(..., friction=μ)``.

Every expected value is computed here from its closed form or independently of the code under test: the
cone projection against a numerical minimisation and Moreau's decomposition with a polar projection written
from angles; the law checked contact by contact from λ and v (never through the module's residual); the
Delassus matrix, contact velocities and velocity changes from the point mobility (1/m) I − [r]× J⁻¹ [r]×; a
single contact against an independent enumeration of all its solutions; the sphere and the box from hand
derivations.
"""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq, minimize

from reference.bodies import Model, box_inertia, sphere_inertia
from reference.collision.friction import (
    APART,
    SLIDE,
    STICK,
    ContactProblem,
    coulomb_residual,
    impact_impulse,
    project_cone,
    solve_coulomb,
)
from reference.collision import response
from reference.collision.contact_space import ContactPoint, contact_frames, delassus, frame_jacobian, tangent_basis
from reference.collision.response import impact_rounds, solve_normal_lcp
from reference.state import State

from .strategies import contact_problems, finite, rotations, spd_inertias, unit_vectors, vectors

# Round-off of sums of a few products of O(1) numbers (velocities, momenta, energies, projections).
TOL_ROUNDOFF = 1e-12
# Coulomb's law checked from λ and v, relative to the problem's speed scale (m/s): the solver accepts its
# modes where the law holds to TOL_MODE = 1e-10 of max |v_free| (friction.py); ten times that is the
# largest misfit a solution it returns may show. (Written out, not imported: a test must not loosen with the
# code it tests.)
TOL_LAW = 1e-9
# Velocities recomputed from momenta through J⁻¹ = R J0⁻¹ Rᵀ of the strategies' inertias (box edges 0.05–2 m:
# condition numbers up to (2² + 2²)/(2 · 0.05²) = 1.6e3), compared with the solver's v_free + W λ: ten times
# TOL_ROUNDOFF.
TOL_VELOCITY = 1e-11
# One contact against its hand-derived closed form (the sphere: a 3×3 W of condition 3.5): measured to agree
# to 1.2e-14 of the impulse and velocity scales over 200 random spheres; a hundred times that.
TOL_CLOSED_FORM = 1e-12
# The box on four corners: W (12 × 12) has rank 6, the share of the impulses is found by least squares and
# (then SLSQP, now Clarabel's cone program), and sliding directions to 1e-14 rad (then a halfway iteration, now
# Newton's method). Its velocity change was measured to agree with the closed form to 3.6e-12 of g h over 200
# random boxes with the former; thirty times that.
TOL_BOX = 1e-10
# impact_rounds stops when no touching contact approaches faster than 1e-12 of the impact's largest speed
# (response.TOL_ROUND_SPEED); ten times that for velocities recomputed from the momenta.
TOL_ROUNDS_END = 1e-11
# A violation of the law by O(0.1) (in units of O(1) data) must raise the residual at least this far: three
# orders above TOL_LAW, the most a solution may show, and five below the violation.
TOL_VIOLATION_SEEN = 1e-6
# μ → 0⁺ through the public path: at most 3 contacts with |λ_t| ≤ μ λ_n, each changing p by |λ_t| and L by
# |r × λ_t| with |r| ≤ 2√3 m (points and centres in [−1, 1]³): within SMALL_MU_BOUND · μ of the impulse scale.
SMALL_MU = 1e-9
SMALL_MU_BOUND = 100.0
# Isotropy: a rotated problem is the same linear algebra in other coordinates, so its answer agrees to
# round-off times the conditioning of the contact equations (1e-12, the figure asked of the law).
TOL_ISOTROPY = 1e-12
# Two exact solvers of the same frictionless problem (BVLS / least squares against the active set of
# friction.py): round-off times the conditioning of W for contacts on a 1 mm grid with 3-digit normals.
# Measured below 1e-13 (relative to the speeds) over 400 random problems where the active set settles;
# ten times that.
TOL_EXACT = 1e-12
# What an exact (active-set) solve leaves of the law: "the active set's linear solve leaves ~1e-15" of the
# speed scale (friction.py, at TOL_MODE); a hundred times that. The iterative fallback (projected Gauss–Seidel,
# stopped at TOL_PGS = 1e-12) leaves up to 1e-12, so this tells the two apart.
TOL_ACTIVE_SET = 1e-13
# L-BFGS-B on a squared distance, stopped at ftol = gtol = 1e-15: its minimiser is good to ~1e-7 of |λ|
# (square root of the objective's resolution); a projection must be at least as near as that minimiser.
TOL_MINIMISER = 1e-6
# The independent enumeration of a single contact: sliding directions found by brentq to xtol = 1e-14 rad,
# so impulses agree to ~1e-13 of their scale; the solver's own mode tolerance dominates (TOL_LAW).
TOL_ENUMERATION = TOL_LAW

# Solvable problems (see ``liftable_problems``): contact normals within this tilt of +z, and μ up to
# MU_MAX_LIFTABLE, so that tan(tilt) < 1/μ (tan 30° = 0.577 < 1/1.5 = 0.667).
TILT_MAX = np.radians(30.0)
MU_MAX_LIFTABLE = 1.5
G = 9.81  # m/s², gravity of the box-on-the-floor closed form


# --------------------------------------------------------------------------------------------------
# Independent helpers: rigid-body mechanics written out with numpy alone
# --------------------------------------------------------------------------------------------------


def _skew(r):
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def _state(model, x, R, v, w):
    """The State of bodies at x with rotations R, COM velocities v and angular velocities ω (world); static
    bodies get p = L = 0."""
    x, R, v, w = (np.asarray(a, dtype=float) for a in (x, R, v, w))
    J = np.einsum("nij,njk,nlk->nil", R, model.J0, R)
    dyn = model.dynamic
    p = np.where(dyn[:, None], np.where(dyn, model.m, 0.0)[:, None] * v, 0.0)
    L = np.where(dyn[:, None], np.einsum("nij,nj->ni", J, w), 0.0)
    return State(x=x, R=R, p=p, L=L)


def _inv_inertia(model, s, i):
    """J⁻¹ = R J0⁻¹ Rᵀ of body i in the world (0 for a static body)."""
    return s.R[i] @ model.J0_inv[i] @ s.R[i].T


def _velocities(model, s):
    """(v, ω) per body (N, 6) from (p, L): v = p/m, ω = J⁻¹L."""
    v = model.inv_m[:, None] * s.p
    w = np.array([_inv_inertia(model, s, i) @ s.L[i] for i in range(model.n)])
    return np.concatenate([v, w], axis=1)


def _point_velocity(model, s, i, point):
    u = _velocities(model, s)[i]
    return u[:3] + np.cross(u[3:], point - s.x[i])


def _contact_velocities(model, s, contacts, frames):
    """(K, 3) relative velocities ẋa − ẋb at each contact, in its frame rows (n, t1, t2)."""
    return np.array([frames[k] @ (_point_velocity(model, s, c.a, c.point) - _point_velocity(model, s, c.b, c.point))
                     for k, c in enumerate(contacts)]).reshape(-1, 3)


def _apply(model, s, contacts, impulses):
    """The state after world impulse vectors Λ_k (K, 3): A gets +Λ at the contact point, B −Λ."""
    p, L = np.array(s.p), np.array(s.L)
    for c, lam in zip(contacts, impulses):
        for i, sign in ((c.a, 1.0), (c.b, -1.0)):
            p[i] += sign * lam
            L[i] += sign * np.cross(c.point - s.x[i], lam)
    return s.replace(p=p, L=L)


def _energy(model, s):
    u = _velocities(model, s)
    dyn = model.dynamic
    return 0.5 * float(np.sum(s.p[dyn] * u[dyn, :3]) + np.sum(s.L[dyn] * u[dyn, 3:]))


def _angular_momentum(s):
    """Σ (x × p + L) over all bodies, static ones included (they take up the reactions)."""
    return (np.cross(s.x, s.p) + s.L).sum(axis=0)


def _world_impulses(lam, frames):
    """λ (K, 3) in the frames (K, 3, 3) rows (n, t1, t2) -> world vectors λ_n n + λ_t1 t1 + λ_t2 t2."""
    return np.einsum("kd,kdi->ki", np.asarray(lam).reshape(-1, 3), frames)


def _mobility(model, s, i, r_from, r_to):
    """Velocity change of body i's point at r_to (from its COM) per unit impulse at r_from:
    (1/m) I − [r_to]× J⁻¹ [r_from]× (0 for a static body)."""
    if not model.dynamic[i]:
        return np.zeros((3, 3))
    return model.inv_m[i] * np.eye(3) - _skew(r_to) @ _inv_inertia(model, s, i) @ _skew(r_from)


def _delassus(model, s, contacts, frames):
    """W (3K, 3K) assembled from point mobilities: block (k, l) = F_k (Σ_bodies ±K) F_lᵀ."""
    K = len(contacts)
    W = np.zeros((3 * K, 3 * K))
    for k, ck in enumerate(contacts):
        for l, cl in enumerate(contacts):
            M = np.zeros((3, 3))
            for i in range(model.n):
                sk = (i == ck.a) - (i == ck.b)
                sl = (i == cl.a) - (i == cl.b)
                if sk and sl:
                    M += sk * sl * _mobility(model, s, i, cl.point - s.x[i], ck.point - s.x[i])
            W[3 * k:3 * k + 3, 3 * l:3 * l + 3] = frames[k] @ M @ frames[l].T
    return W


def _own_frame(n, angle=0.0):
    """Rows (n, t1, t2), right-handed, built differently from ``tangent_basis`` and turned by angle about n."""
    n = np.asarray(n, float) / np.linalg.norm(n)
    helper = np.array([0.0, 1.0, 0.0]) if abs(n[1]) < 0.6 else np.array([1.0, 0.0, 0.0])
    t1 = helper - (helper @ n) * n
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    c, sn = np.cos(angle), np.sin(angle)
    return np.array([n, c * t1 + sn * t2, -sn * t1 + c * t2])


def _coulomb_misfits(lam, v, mu, w):
    """The misfits of Coulomb's law at each contact, from λ (K, 3) and v⁺ (K, 3) alone, with λ̄ = w λ in m/s
    (w = W_nn, the speed a contact's normal impulse alone gives it):

        cone         |λ̄_t| − μ λ̄_n            ≤ 0
        pull         −λ̄_n                     ≤ 0
        penetration  −v_n                     ≤ 0
        complement   |λ̄_n v_n|                = 0   ((m/s)²)
        friction     |λ̄_t |v_t| + μ λ̄_n v_t|   = 0   ((m/s)²): with λ in the cone this is exactly "v_t = 0
                                                     (sticking) or λ_t = −μ λ_n v_t/|v_t| (sliding)"
    """
    lb = np.asarray(w)[:, None] * np.asarray(lam).reshape(-1, 3)
    v = np.asarray(v).reshape(-1, 3)
    ln, lt, vn, vt = lb[:, 0], lb[:, 1:], v[:, 0], v[:, 1:]
    slip = np.linalg.norm(vt, axis=1)
    return dict(cone=np.linalg.norm(lt, axis=1) - mu * ln, pull=-ln, penetration=-vn,
                complement=np.abs(ln * vn), friction=np.linalg.norm(lt * slip[:, None] + mu * ln[:, None] * vt, axis=1))


def _assert_coulomb(lam, v, mu, w, scale, tol=TOL_LAW):
    m = _coulomb_misfits(lam, v, mu, w)
    for name in ("cone", "pull", "penetration"):
        assert m[name].max() <= tol * scale, (name, m[name], scale)
    for name in ("complement", "friction"):
        assert m[name].max() <= tol * scale * scale, (name, m[name], scale)
    # the two branches of the law, stated separately where they are clear: the product misfit is at most
    # tol·scale², so a slack or a slip above √tol·scale leaves the other factor below √tol·scale
    lb = np.asarray(w)[:, None] * np.asarray(lam).reshape(-1, 3)
    vt = np.asarray(v).reshape(-1, 3)[:, 1:]
    slack = mu * lb[:, 0] - np.linalg.norm(lb[:, 1:], axis=1)
    for k in range(len(lb)):
        if slack[k] > np.sqrt(tol) * scale:  # strictly inside the cone: sticking, v_t⁺ = 0
            assert np.linalg.norm(vt[k]) <= np.sqrt(tol) * scale, (k, vt[k], slack[k])
        if np.linalg.norm(vt[k]) > np.sqrt(tol) * scale:  # sliding: full strength, against the slip
            expected = -mu * lb[k, 0] * vt[k] / np.linalg.norm(vt[k])
            assert np.linalg.norm(lb[k, 1:] - expected) <= np.sqrt(tol) * scale, (k, lb[k], vt[k])


# --------------------------------------------------------------------------------------------------
# Local strategies
# --------------------------------------------------------------------------------------------------

mus = st.one_of(st.sampled_from([0.0, 0.5, 1.0]), st.floats(0.0, 3.0, **finite))


@st.composite
def liftable_problems(draw):
    """One or two moving bodies above a static ground and 1–4 contacts (body on ground, or the upper body on
    the lower), each normal (from b up to a) within TILT_MAX of +z; points on a 1 mm grid.

    Why this class: the discrete Coulomb problem need not have a solution for large μ (Painlevé). It has one
    when some velocity moves every contact strictly inside the dual cone, u_n > μ|u_t| (Acary, Cadoux,
    Lemaréchal & Malick, ZAMM 91, 2011). Here lifting each body straight up at a speed growing with its height
    does, since u_n/|u_t| = 1/tan(tilt) > μ for tilt ≤ 30° and μ ≤ 1.5. Random normals between three bodies
    (``contact_problems``) can wedge a body, where a failed solve would test the problem, not the solver.
    -> (model, state, contacts)
    """
    n_dyn = draw(st.integers(1, 2))
    masses = [draw(st.floats(0.2, 5.0, **finite)) for _ in range(n_dyn)]
    inertias = [draw(spd_inertias()) for _ in range(n_dyn)]
    model = Model.from_bodies([f"b{i}" for i in range(n_dyn)] + ["ground"], masses + [1.0],
                              inertias + [None], static=[False] * n_dyn + [True])
    x = [draw(vectors(1.0)) for _ in range(n_dyn)] + [np.zeros(3)]
    R = [draw(rotations()) for _ in range(n_dyn)] + [np.eye(3)]
    v = [draw(vectors(2.0)) for _ in range(n_dyn)] + [np.zeros(3)]
    w = [draw(vectors(2.0)) for _ in range(n_dyn)] + [np.zeros(3)]
    s = _state(model, x, R, v, w)
    pairs = [(0, 1)] if n_dyn == 1 else [(0, 2), (1, 2), (1, 0)]  # (upper, lower)
    contacts = []
    for _ in range(draw(st.integers(1, 4))):
        a, b = draw(st.sampled_from(pairs))
        tilt = draw(st.one_of(st.just(0.0), st.floats(0.0, TILT_MAX - 2e-3, **finite)))
        azimuth = draw(st.floats(0.0, 2 * np.pi, **finite))
        n = np.round([np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), np.cos(tilt)], 3)
        contacts.append(ContactPoint(a, b, np.round(draw(vectors(1.0)), 3), n / np.linalg.norm(n)))
    return model, s, contacts


def _seeded_liftable_problem(seed):
    """The problem class of ``liftable_problems`` drawn by numpy's generator from ``seed``: generic values
    (anisotropic inertias, tilted normals, off-centre points) where hypothesis favours simple ones."""
    gen = np.random.default_rng(seed)
    n_dyn = int(gen.integers(1, 3))
    inertias = []
    for _ in range(n_dyn):
        a, b, c = gen.uniform(0.05, 2.0, 3)
        Q = np.linalg.qr(gen.normal(size=(3, 3)))[0]
        inertias.append(Q @ np.diag(gen.uniform(0.1, 10.0) / 12 * np.array([b*b + c*c, a*a + c*c, a*a + b*b])) @ Q.T)
    model = Model.from_bodies([f"b{i}" for i in range(n_dyn)] + ["ground"], list(gen.uniform(0.2, 5.0, n_dyn)) + [1.0],
                              inertias + [None], static=[False] * n_dyn + [True])
    R = [np.linalg.qr(gen.normal(size=(3, 3)))[0] for _ in range(n_dyn)]
    R = [Q * np.sign(np.linalg.det(Q)) for Q in R] + [np.eye(3)]
    zero = np.zeros((1, 3))
    x = np.concatenate([gen.uniform(-1, 1, (n_dyn, 3)), zero])
    v = np.concatenate([gen.uniform(-2, 2, (n_dyn, 3)), zero])
    w = np.concatenate([gen.uniform(-2, 2, (n_dyn, 3)), zero])
    s = _state(model, x, R, v, w)
    pairs = [(0, 1)] if n_dyn == 1 else [(0, 2), (1, 2), (1, 0)]
    contacts = []
    for _ in range(int(gen.integers(1, 5))):
        a, b = pairs[gen.integers(len(pairs))]
        tilt, azimuth = gen.uniform(0.0, TILT_MAX - 2e-3), gen.uniform(0.0, 2 * np.pi)
        n = np.round([np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), np.cos(tilt)], 3)
        contacts.append(ContactPoint(a, b, np.round(gen.uniform(-1, 1, 3), 3), n / np.linalg.norm(n)))
    return model, s, contacts


solvable_problems = st.one_of(liftable_problems(), st.integers(0, 2**32 - 1).map(_seeded_liftable_problem))


@st.composite
def single_contact_delassus(draw):
    """W (3, 3) of one contact, built from the point mobilities of one body against a static one or of two
    bodies, in a frame with a random normal and a random tangent pair."""
    ma, mb = draw(st.floats(0.2, 5.0, **finite)), draw(st.floats(0.2, 5.0, **finite))
    Ja, Jb = draw(spd_inertias()), draw(spd_inertias())
    two = draw(st.booleans())
    model = Model.from_bodies(["a", "b"], [ma, mb], [Ja, Jb if two else None], static=[False, not two])
    s = _state(model, [draw(vectors(1.0)), draw(vectors(1.0))], [draw(rotations()), draw(rotations())],
               np.zeros((2, 3)), np.zeros((2, 3)))
    c = ContactPoint(0, 1, draw(vectors(1.0)), draw(unit_vectors()))
    frame = _own_frame(c.normal, draw(st.floats(0.0, 2 * np.pi, **finite)))
    W = _delassus(model, s, [c], frame[None])
    return 0.5 * (W + W.T)


# --------------------------------------------------------------------------------------------------
# project_cone: the nearest point of K_μ = {|λ_t| ≤ μ λ_n}
# --------------------------------------------------------------------------------------------------


def _in_cone(x, mu, tol):
    return np.linalg.norm(x[1:]) <= mu * x[0] + tol and x[0] >= -tol


def _project_circular_cone(x, axis, half_angle):
    """Projection onto the circular cone of unit axis a and half-angle β, written from angles: with θ the
    angle between x and a, x itself if θ ≤ β, 0 if θ ≥ β + π/2 (the polar cone), else (x·d) d with d the
    generator of the cone in the plane of a and x."""
    x = np.asarray(x, float)
    xa = x @ axis
    xp = x - xa * axis
    rho = np.linalg.norm(xp)
    theta = np.arctan2(rho, xa)
    if theta <= half_angle:
        return x.copy()
    if theta >= half_angle + np.pi / 2:
        return np.zeros(3)
    d = np.cos(half_angle) * axis + np.sin(half_angle) * xp / rho
    return (x @ d) * d


@given(vectors(1e3), st.sampled_from([0.0, 0.3, 1.0, 2.5]) | st.floats(0.0, 5.0, **finite))
def test_gauss_seidels_projection_of_one_impulse_is_project_cone_bit_for_bit(lam, mu):
    # the float version Gauss-Seidel's inner loop uses must be the same operations as the array version
    from reference.collision.friction import _project_one

    np.testing.assert_array_equal(_project_one(*np.asarray(lam, dtype=float).tolist(), mu), project_cone(lam, mu))


def test_project_cone_closed_forms():
    # inside: unchanged; in the polar cone: 0; on the side: the generator's multiple
    np.testing.assert_array_equal(project_cone([2.0, 0.3, -0.4], 0.5), [2.0, 0.3, -0.4])
    np.testing.assert_array_equal(project_cone([-1.0, 0.1, 0.0], 0.5), [0.0, 0.0, 0.0])
    # λ = (0, 1, 0), μ = 1: onto the generator (1, 1, 0)/√2: (λ·d)d = (½, ½, 0)
    np.testing.assert_allclose(project_cone([0.0, 1.0, 0.0], 1.0), [0.5, 0.5, 0.0], atol=TOL_ROUNDOFF)
    # μ = 0: the cone is the ray of n: (max(λ_n, 0), 0, 0)
    np.testing.assert_allclose(project_cone([0.7, 3.0, -2.0], 0.0), [0.7, 0.0, 0.0], atol=TOL_ROUNDOFF)
    np.testing.assert_allclose(project_cone([-0.7, 3.0, -2.0], 0.0), [0.0, 0.0, 0.0], atol=TOL_ROUNDOFF)
    # broadcasting over contacts: each row on its own
    rows = np.array([[0.0, 1.0, 0.0], [2.0, 0.3, -0.4]])
    np.testing.assert_allclose(project_cone(rows, 1.0), [[0.5, 0.5, 0.0], [2.0, 0.3, -0.4]], atol=TOL_ROUNDOFF)


@given(vectors(10.0), mus)
def test_projection_lies_in_the_cone_and_is_idempotent(lam, mu):
    p = project_cone(lam, mu)
    scale = 1.0 + np.abs(lam).max()
    assert _in_cone(p, mu, TOL_ROUNDOFF * scale)
    np.testing.assert_allclose(project_cone(p, mu), p, atol=TOL_ROUNDOFF * scale)
    if _in_cone(lam, mu, 0.0):
        np.testing.assert_array_equal(p, lam)


@given(vectors(10.0), mus, st.integers(0, 2**32 - 1))
@example(lam=np.array([1e-4, 0.0, 0.0]), mu=0.5, seed=0)  # a tiny λ inside the cone (found by a full run)
def test_projection_is_the_nearest_point_of_the_cone(lam, mu, seed):
    p = project_cone(lam, mu)
    scale = 1.0 + np.linalg.norm(lam)

    # (1) against a numerical minimisation of |k − λ|² over k = ρ(1, μ r cos φ, μ r sin φ), ρ ≥ 0, 0 ≤ r ≤ 1,
    # from several starting angles (the cone in these coordinates is a box; φ is periodic)
    def point(z):
        rho, r, phi = z
        return rho * np.array([1.0, mu * r * np.cos(phi), mu * r * np.sin(phi)])

    # The projection is positively homogeneous, P(cλ) = c P(λ), so the minimiser works on λ/|λ| and its
    # answer is scaled back: L-BFGS-B's stopping tests are relative to |f| and its gradient, and at |λ| = 1e-4
    # it stopped after two iterations 2e-5 away (found by a full run).
    size = np.linalg.norm(lam)
    unit = lam / size if size > 0 else lam
    phi0 = np.arctan2(unit[2], unit[1])
    best = None
    for dphi in (0.0, np.pi / 2, np.pi, -np.pi / 2):
        res = minimize(lambda z: np.sum((point(z) - unit) ** 2), [np.linalg.norm(unit), 0.5, phi0 + dphi],
                       method="L-BFGS-B", bounds=[(0.0, None), (0.0, 1.0), (None, None)],
                       options=dict(ftol=1e-15, gtol=1e-15, maxiter=10000))
        if best is None or res.fun < best.fun:
            best = res
    k_star = size * point(best.x)
    assert np.linalg.norm(p - lam) <= np.linalg.norm(k_star - lam) + TOL_ROUNDOFF * scale
    np.testing.assert_allclose(p, k_star, atol=TOL_MINIMISER * scale)

    # (2) the variational inequality of a projection onto a convex set, (λ − P)·(k − P) ≤ 0 for every k in
    # K, over a dense sample of the cone (rays in all directions, at all distances)
    gen = np.random.default_rng(seed)
    rho = gen.uniform(0.0, 2.0 * scale, 2000)
    r = np.sqrt(gen.uniform(0.0, 1.0, 2000))
    phi = gen.uniform(0.0, 2 * np.pi, 2000)
    k = rho[:, None] * np.stack([np.ones(2000), mu * r * np.cos(phi), mu * r * np.sin(phi)], axis=1)
    assert np.max((k - p) @ (lam - p)) <= TOL_ROUNDOFF * scale * scale


@given(vectors(10.0), mus)
def test_projections_onto_the_cone_and_its_polar_split_the_vector_orthogonally(lam, mu):
    # Moreau: λ = P_K(λ) + P_K°(λ), P_K(λ) ⊥ P_K°(λ), with K° = {μ|x_t| ≤ −x_n}: the cone of axis −n and
    # half-angle π/2 − atan μ (for μ = 0 the half-space x_n ≤ 0)
    p = project_cone(lam, mu)
    q = _project_circular_cone(lam, np.array([-1.0, 0.0, 0.0]), np.pi / 2 - np.arctan(mu))
    scale = 1.0 + np.linalg.norm(lam)
    np.testing.assert_allclose(p + q, lam, atol=TOL_ROUNDOFF * scale)
    assert abs(p @ q) <= TOL_ROUNDOFF * scale * scale
    # and the independent projection onto K itself is the same point
    np.testing.assert_allclose(p, _project_circular_cone(lam, np.array([1.0, 0.0, 0.0]), np.arctan(mu)),
                               atol=TOL_ROUNDOFF * scale)


# --------------------------------------------------------------------------------------------------
# coulomb_residual: zero exactly on solutions of the law
# --------------------------------------------------------------------------------------------------


@st.composite
def constructed_solutions(draw):
    """(W, λ, v, μ) satisfying Coulomb's law by construction, contact by contact: apart (λ = 0, v_n > 0),
    sticking (λ inside the cone, v = 0) or sliding (λ = λ_n (1, −μ ê), v = (0, α ê), α > 0)."""
    K = draw(st.integers(1, 4))
    mu = draw(st.floats(0.05, 2.0, **finite))
    A = np.array(draw(st.lists(st.floats(-1.0, 1.0, **finite), min_size=9 * K * K, max_size=9 * K * K)))
    W = A.reshape(3 * K, 3 * K) @ A.reshape(3 * K, 3 * K).T + 0.1 * np.eye(3 * K)
    lam, v = np.zeros((K, 3)), np.zeros((K, 3))
    for k in range(K):
        mode = draw(st.sampled_from([APART, STICK, SLIDE]))
        phi = draw(st.floats(0.0, 2 * np.pi, **finite))
        e = np.array([np.cos(phi), np.sin(phi)])
        ln = draw(st.floats(0.1, 3.0, **finite))
        if mode == APART:
            v[k] = [draw(st.floats(0.1, 3.0, **finite)), *draw(vectors(2.0))[:2]]
        elif mode == STICK:
            lam[k] = [ln, *(draw(st.floats(0.0, 0.9, **finite)) * mu * ln * e)]
        else:
            lam[k] = [ln, *(-mu * ln * e)]
            v[k, 1:] = draw(st.floats(0.1, 3.0, **finite)) * e
    return W, lam, v, mu


@given(constructed_solutions(), st.integers(0, 3), st.sampled_from(["cone", "pull", "penetration", "apart gap",
                                                                  "stick slips", "friction along slip"]))
def test_residual_vanishes_on_solutions_of_the_law_and_not_off_them(solution, which, violation):
    W, lam, v, mu = solution
    scale = 1.0 + np.abs(np.diag(W)[0::3, None] * lam).max() + np.abs(v).max()
    assert coulomb_residual(W, lam, v, mu) <= TOL_ROUNDOFF * scale
    # one contact broken by an O(1) amount: the residual must see it
    k = which % len(lam)
    lam, v = lam.copy(), v.copy()
    if violation == "cone":  # λ outside the cone, nothing moving
        lam[k], v[k] = [1.0, 1.5 * mu, 0.0], 0.0
    elif violation == "pull":
        lam[k], v[k] = [-0.5, 0.0, 0.0], 0.0
    elif violation == "penetration":
        lam[k], v[k] = 0.0, [-0.5, 0.0, 0.0]
    elif violation == "apart gap":  # a push where the contact opens
        lam[k], v[k] = [0.5, 0.0, 0.0], [0.5, 0.0, 0.0]
    elif violation == "stick slips":  # strictly inside the cone, yet slipping
        lam[k], v[k] = [1.0, 0.0, 0.0], [0.0, 0.5, 0.0]
    else:  # on the cone's surface, but friction pushes along the slip
        lam[k], v[k] = [1.0, mu, 0.0], [0.0, 0.5, 0.0]
    residual = coulomb_residual(W, lam, v, mu)
    assert residual > TOL_VIOLATION_SEEN * scale
    # and it is a speed (m/s): impulses in other units (λ → λ/c, so W → c W for the same velocities) leave it
    for c in (1e-3, 7.0):
        assert coulomb_residual(c * W, lam / c, v, mu) == pytest.approx(residual, rel=TOL_ROUNDOFF)


# --------------------------------------------------------------------------------------------------
# The contact frames, G and W
# --------------------------------------------------------------------------------------------------


@given(st.lists(unit_vectors(), min_size=1, max_size=5))
def test_tangent_basis_completes_each_normal_to_a_right_handed_orthonormal_frame(normals):
    n = np.array(normals)
    t1, t2 = tangent_basis(n)
    for k in range(len(n)):
        F = np.array([n[k], t1[k], t2[k]])
        np.testing.assert_allclose(F @ F.T, np.eye(3), atol=TOL_ROUNDOFF)
        assert np.linalg.det(F) == pytest.approx(1.0, abs=TOL_ROUNDOFF)


@given(contact_problems(), mus)
def test_contact_problem_is_the_point_mobility_of_the_contacts(problem, mu):
    model, s, contacts, _ = problem
    prob = ContactProblem.of(model, s, contacts, mu)
    assert prob.W.shape == (3 * len(contacts), 3 * len(contacts)) and prob.mu == mu
    np.testing.assert_allclose(prob.frames[:, 0], [c.normal for c in contacts], atol=TOL_ROUNDOFF)
    u = _velocities(model, s)
    scale = 1.0 + np.abs(u).max()
    np.testing.assert_allclose(prob.velocities(u), _contact_velocities(model, s, contacts, prob.frames),
                               atol=TOL_VELOCITY * scale)
    W = _delassus(model, s, contacts, prob.frames)
    np.testing.assert_allclose(prob.W, W, atol=TOL_ROUNDOFF * (1.0 + np.abs(W).max()))
    assert np.linalg.eigvalsh(0.5 * (prob.W + prob.W.T)).min() >= -TOL_ROUNDOFF * (1.0 + np.abs(W).max())
    # and impulses λ change the contact velocities by W λ
    lam = np.random.default_rng(len(contacts)).normal(size=(len(contacts), 3))
    after = _apply(model, s, contacts, prob.impulses(lam))
    dv = _contact_velocities(model, after, contacts, prob.frames) - _contact_velocities(model, s, contacts, prob.frames)
    np.testing.assert_allclose(dv.ravel(), W @ lam.ravel(), atol=TOL_VELOCITY * (1.0 + np.abs(W).max()) * scale)


# --------------------------------------------------------------------------------------------------
# solve_coulomb: the law, contact by contact
# --------------------------------------------------------------------------------------------------


# Two generic problems (seed 111: one contact; seed 19: two) where the active set must reject a slide whose
# direction has turned: without its check |v_t − (v_t·ŝ)ŝ| > tol it returns friction off the slip (residual
# 0.34 and 0.28 m/s).
@example(problem=_seeded_liftable_problem(111), mu=0.9786071257151672)
@example(problem=_seeded_liftable_problem(19), mu=1.3981056783153425)
@given(solvable_problems, st.floats(0.0, MU_MAX_LIFTABLE, **finite))
@settings(max_examples=60)
def test_coulomb_solution_obeys_the_law_at_every_contact(problem, mu):
    model, s, contacts = problem
    prob = ContactProblem.of(model, s, contacts, mu)
    u = _velocities(model, s)
    v_free = _contact_velocities(model, s, contacts, prob.frames)
    sol = prob.solve(u)
    lam, v = sol.impulse, sol.velocity
    w = np.diag(prob.W)[0::3]
    scale = max(np.abs(v_free).max(), np.abs(v).max(), np.abs(w[:, None] * lam).max(), 1e-300)
    # v⁺ = v_free + W λ, and it is what the bodies do after the impulses (independent velocity field)
    np.testing.assert_allclose(v.ravel(), v_free.ravel() + prob.W @ lam.ravel(), atol=TOL_VELOCITY * scale)
    after = _apply(model, s, contacts, _world_impulses(lam, prob.frames))
    np.testing.assert_allclose(_contact_velocities(model, after, contacts, prob.frames), v, atol=TOL_VELOCITY * scale)
    # the law, from λ and v alone
    _assert_coulomb(lam, v, mu, w, scale)
    # the modes it reports are the ones λ and v show
    for k, mode in enumerate(sol.modes):
        if mode == STICK:
            assert np.linalg.norm(v[k]) <= TOL_LAW * scale
        elif mode == SLIDE:
            assert abs(v[k, 0]) <= TOL_LAW * scale
            assert np.linalg.norm(w[k] * lam[k, 1:]) == pytest.approx(mu * w[k] * lam[k, 0], abs=TOL_LAW * scale)
        else:
            assert mode == APART and np.linalg.norm(w[k] * lam[k]) <= TOL_LAW * scale
    assert sol.residual <= TOL_LAW * scale


def _single_contact_solutions(W, v, mu):
    """Every solution λ of Coulomb's law at one contact with W (3, 3) positive definite, found without the
    code under test: apart (λ = 0 if v_n ≥ 0), sticking (λ = −W⁻¹v if in the cone) and every sliding
    direction ŝ = (cos θ, sin θ): λ = λ_n (1, −μ ŝ) with λ_n = −v_n / (W_n·(1, −μ ŝ)) > 0, where v_t⁺ is a
    positive multiple of ŝ (roots of ŝ × v_t⁺(θ), scanned on a fine grid and refined by brentq)."""
    cone_roundoff = 1e-12  # relative: a sticking λ on the cone's surface, up to round-off
    root_misfit = 1e-9  # m/s, relative: a bracketed sign change of ŝ × v_t⁺ that is a root, not a pole
    found = []
    if v[0] >= 0.0:
        found.append(np.zeros(3))
    stick = -np.linalg.solve(W, v)
    if stick[0] >= 0.0 and np.linalg.norm(stick[1:]) <= mu * stick[0] * (1 + cone_roundoff):
        found.append(stick)
    if mu == 0.0:
        if v[0] < 0.0:
            found.append(np.array([-v[0] / W[0, 0], 0.0, 0.0]))
        return found

    def slide(theta):  # theta scalar or array
        sh = np.array([np.cos(theta), np.sin(theta)])
        d = np.array([np.ones_like(theta), -mu * sh[0], -mu * sh[1]])
        ln = -v[0] / np.einsum("i,i...->...", W[0], d)
        vp = v.reshape((3,) + (1,) * np.ndim(theta)) + ln * np.einsum("ij,j...->i...", W, d)
        return ln, ln * d, vp, sh

    def misfit(theta):
        _, _, vp, sh = slide(theta)
        return sh[0] * vp[2] - sh[1] * vp[1]

    # the circle cut into N arcs, the last one taken as [−Δ, 0] so that no arc straddles the cut at 0 = 2π
    N = 20000
    starts = np.linspace(0.0, 2 * np.pi, N, endpoint=False)
    starts[-1] -= 2 * np.pi
    ends = starts + 2 * np.pi / N
    fa, fb = misfit(starts), misfit(ends)
    for i in np.flatnonzero(np.sign(fa) != np.sign(fb)):
        theta = brentq(misfit, starts[i], ends[i], xtol=1e-14)
        ln, lam, vp, sh = slide(theta)
        if ln > 0.0 and vp[1:] @ sh > 0.0 and abs(misfit(theta)) <= root_misfit * (1 + np.abs(vp).max()):
            found.append(lam)
    return found


# The first version of friction.py iterated the slip direction ŝ ← v_t⁺/|v_t⁺|, which oscillates here
# (strongly anisotropic W_tt) between two directions; after 50 rounds it compared v_t⁺ with the direction
# it had just set from v_t⁺ itself, accepted the mode, and returned friction 60° off the slip with residual 0.38.
@example(W=np.array([[23.252987617820438, 8.035959190712154, -4.97373350933477],
                     [8.035959190712154, 34.843845594993, -2.751538223510322],
                     [-4.97373350933477, -2.751538223510322, 5.182812849591011]]),
         v_free=np.array([-3.614762265100742, -0.7022638083790604, 2.3399025710110384]), mu=0.3147329970837052)
@given(W=single_contact_delassus(), v_free=vectors(2.0), mu=st.floats(0.0, 2.0, **finite))
@settings(max_examples=30)
def test_single_contact_solution_is_one_the_independent_enumeration_finds(W, v_free, mu):
    sol = solve_coulomb(W, v_free, mu)
    candidates = _single_contact_solutions(W, v_free, mu)
    assert candidates, "one contact with W positive definite always has a solution"
    w = W[0, 0]
    scale = max(np.abs(v_free).max(), max(np.abs(w * c).max() for c in candidates), 1e-300)
    distance = min(np.abs(w * (sol.impulse[0] - c)).max() for c in candidates)
    assert distance <= TOL_ENUMERATION * scale, (sol, candidates)
    _assert_coulomb(sol.impulse, sol.velocity, mu, [w], scale)


# --------------------------------------------------------------------------------------------------
# One contact in closed form: a solid sphere hitting a static plane
# --------------------------------------------------------------------------------------------------


def _sphere_on_plane(m, r, n, point, approach, slip, omega):
    """A solid sphere (I = 2/5 m r²) touching the static plane through ``point`` with normal n, its contact
    point moving at −approach n + slip (slip ⟂ n) while spinning at ω: COM velocity v = −a n + s + r ω × n
    (the contact point is at −r n from the centre, moving at v + ω × (−r n))."""
    model = Model.from_bodies(["ball", "plane"], [m, 1.0], [sphere_inertia(m, r), None], static=[False, True])
    v = -approach * n + slip + r * np.cross(omega, n)
    s = _state(model, [point + r * n, point], [np.eye(3), np.eye(3)], [v, np.zeros(3)], [omega, np.zeros(3)])
    return model, s, [ContactPoint(0, 1, np.asarray(point, float), np.asarray(n, float))]


def _sphere_after(m, r, n, s, Lam):
    """Closed form of the sphere after the impulse Λ at its contact point r_c = −r n: v' = v + Λ/m,
    ω' = ω + (5/(2 m r²)) r_c × Λ."""
    v, w = s.p[0] / m, s.L[0] / (0.4 * m * r * r)
    return v + Lam / m, w + 2.5 / (m * r * r) * np.cross(-r * n, Lam)


sphere_cases = dict(m=st.floats(0.1, 5.0, **finite), r=st.floats(0.05, 1.0, **finite), n=unit_vectors(),
                    point=vectors(1.0), approach=st.floats(0.1, 5.0, **finite),
                    slip_speed=st.floats(0.01, 5.0, **finite), slip_angle=st.floats(0.0, 2 * np.pi, **finite),
                    omega=vectors(5.0), eps=st.sampled_from([0.0, 1.0]) | st.floats(0.0, 1.0, **finite))


@given(**sphere_cases, fraction=st.sampled_from([0.0]) | st.floats(0.0, 0.99, **finite))
@settings(max_examples=30)
# a subnormal friction disc in the restitution phase: |c|/radius overflows, and the rim's bracket with it (review)
@example(m=1.0, r=1.0, n=np.array([0.0, 0.0, 1.0]), point=np.zeros(3), approach=1.0, slip_speed=1.0, slip_angle=0.0,
         omega=np.zeros(3), eps=1.0, fraction=2.225073858507e-311)
def test_sliding_sphere_impact_is_newtons_impulse_with_full_coulomb_friction(m, r, n, point, approach, slip_speed,
                                                                           slip_angle, omega, eps, fraction):
    # The tangential effective mass of the contact is 1/(1/m + r²/I) = 2m/7 (I = 2/5 m r²), the normal one
    # m, and W does not couple them. With λ_n = (1 + ε) m a the friction μ λ_n changes the slip by
    # (7/(2m)) μ (1 + ε) m a = 3.5 μ (1 + ε) a; below |s| the contact slides throughout the impact (μ is
    # chosen so), and the impulse is (1 + ε) m a (n − μ ŝ).
    F = _own_frame(n, slip_angle)
    s_hat = F[1]
    mu = fraction * slip_speed / (3.5 * (1.0 + eps) * approach)
    model, s, contacts = _sphere_on_plane(m, r, n, point, approach, slip_speed * s_hat, omega)
    expected = (1.0 + eps) * m * approach * (n - mu * s_hat)
    lam, vectors_, _ = impact_impulse(model, s, contacts, mu, eps)
    scale = (1.0 + eps) * m * approach
    np.testing.assert_allclose(vectors_[0], expected, atol=TOL_CLOSED_FORM * scale)
    assert lam[0, 0] == pytest.approx((1.0 + eps) * m * approach, rel=TOL_CLOSED_FORM)
    assert np.linalg.norm(lam[0, 1:]) == pytest.approx(mu * (1.0 + eps) * m * approach, abs=TOL_CLOSED_FORM * scale)
    # after: the contact leaves at ε a along n, still sliding the same way at |s| − 3.5 μ (1 + ε) a; the spin
    # about the normal is untouched (no torsional friction)
    v_after, w_after = _sphere_after(m, r, n, s, expected)
    for state in (_apply(model, s, contacts, vectors_), impact_rounds(model, s, contacts, eps, 0.0, friction=mu).state):
        u = _velocities(model, state)[0]
        np.testing.assert_allclose(u[:3], v_after, atol=TOL_CLOSED_FORM * (1.0 + np.abs(v_after).max()))
        np.testing.assert_allclose(u[3:], w_after, atol=TOL_CLOSED_FORM * (1.0 + np.abs(w_after).max()))
        vc = _point_velocity(model, state, 0, contacts[0].point)
        speed = slip_speed - 3.5 * mu * (1.0 + eps) * approach
        np.testing.assert_allclose(vc, eps * approach * n + speed * s_hat,
                                   atol=TOL_CLOSED_FORM * (approach + slip_speed))
        assert u[3:] @ n == pytest.approx(omega @ n, abs=TOL_CLOSED_FORM * (1.0 + np.abs(omega).max()))


@given(**sphere_cases, margin=st.floats(1.0, 10.0, **finite))
@settings(max_examples=30)
def test_sticking_sphere_impact_stops_the_slip_and_returns_eps_of_the_approach(m, r, n, point, approach, slip_speed,
                                                                                slip_angle, omega, eps, margin):
    # Sticking in compression needs |λ_t| = (2m/7)|s| ≤ μ m a, i.e. μ ≥ 2|s|/(7a); then λ_c = (m a, −(2m/7) s)
    # zeroes the contact velocity. Restitution adds ε m a along n; for a sphere W = diag(1/m, 7/(2m), 7/(2m))
    # does not couple n and t, so that normal impulse leaves the (zero) slip alone and maximal dissipation
    # takes no friction: λ = ((1 + ε) m a, −(2m/7) s), and the contact leaves at ε a along n without slip.
    # Energy lost: ½ λ_cᵀWλ_c − ½ ε² m a² = ½ m ((1 − ε²) a² + (2/7)|s|²).
    F = _own_frame(n, slip_angle)
    slip = slip_speed * F[1]
    mu = margin * 2.0 * slip_speed / (7.0 * approach)
    model, s, contacts = _sphere_on_plane(m, r, n, point, approach, slip, omega)
    total = (1.0 + eps) * m * approach * n - 2.0 * m / 7.0 * slip
    lam, vectors_, _ = impact_impulse(model, s, contacts, mu, eps)
    np.testing.assert_allclose(vectors_[0], total, atol=TOL_CLOSED_FORM * (1.0 + eps) * m * (approach + slip_speed))
    v_before = _point_velocity(model, s, 0, contacts[0].point)
    np.testing.assert_allclose(v_before, -approach * n + slip, atol=TOL_CLOSED_FORM * (1 + approach + slip_speed))
    T0 = _energy(model, s)
    loss = 0.5 * m * ((1.0 - eps**2) * approach**2 + 2.0 / 7.0 * slip_speed**2)
    v_after, w_after = _sphere_after(m, r, n, s, total)
    for state in (_apply(model, s, contacts, vectors_), impact_rounds(model, s, contacts, eps, 0.0, friction=mu).state):
        u = _velocities(model, state)[0]
        np.testing.assert_allclose(u[:3], v_after, atol=TOL_CLOSED_FORM * (1.0 + np.abs(v_after).max()))
        np.testing.assert_allclose(u[3:], w_after, atol=TOL_CLOSED_FORM * (1.0 + np.abs(w_after).max()))
        np.testing.assert_allclose(_point_velocity(model, state, 0, contacts[0].point), eps * approach * n,
                                   atol=TOL_CLOSED_FORM * (approach + slip_speed))
        assert _energy(model, state) == pytest.approx(T0 - loss, abs=TOL_CLOSED_FORM * T0)


def test_a_slip_that_stops_during_restitution_stays_stopped():
    # Routh's sphere: m = r = 1, v = (0.5, 0, −1), no spin, μ = 0.1, ε = 1 on the floor z = 0. Compression
    # (normal impulse 1) slides: friction 0.1 lowers the slip 0.5 by 3.5·0.1 to 0.15. Restitution (normal 1
    # more) would lower it by 0.35 at full friction, past zero: it sticks once the friction reaches 0.15/3.5,
    # so the whole tangential impulse is 0.1 + 0.15/3.5 = 1/7 and the ball leaves without slip (the scaled
    # law (1 + ε) λ_c would have reversed it to −0.2).
    model, s, contacts = _sphere_on_plane(1.0, 1.0, np.array([0.0, 0.0, 1.0]), np.zeros(3), 1.0,
                                          np.array([0.5, 0.0, 0.0]), np.zeros(3))
    _, vectors_, _ = impact_impulse(model, s, contacts, 0.1, 1.0)
    np.testing.assert_allclose(vectors_[0], [-1.0 / 7.0, 0.0, 2.0], atol=1e-13)
    after = _apply(model, s, contacts, vectors_)
    np.testing.assert_allclose(_point_velocity(model, after, 0, contacts[0].point), [0.0, 0.0, 1.0], atol=1e-13)


# --------------------------------------------------------------------------------------------------
# Energy and momentum over random impacts
# --------------------------------------------------------------------------------------------------


def _rod_on_its_end(tilt_deg=45.0):
    """A 1 m × 0.1 m × 0.1 m rod of 1 kg tilted by ``tilt`` about y, its lowest end on a static floor (z = 0):
    the contact point r has horizontal and vertical parts, so W couples the normal and the tangent."""
    th = np.radians(tilt_deg)
    Ry = np.array([[np.cos(th), 0.0, np.sin(th)], [0.0, 1.0, 0.0], [-np.sin(th), 0.0, np.cos(th)]])
    r = Ry @ np.array([0.5, 0.0, 0.0])  # the end below the centre
    model = Model.from_bodies(["rod", "floor"], [1.0, 1.0], [box_inertia(1.0, [1.0, 0.1, 0.1]), None],
                              static=[False, True])
    x = np.array([-r, np.zeros(3)])  # the end at the origin
    return model, x, Ry, np.zeros(3)


@pytest.mark.parametrize("eps", [1.0, 0.9])
def test_naive_sticking_newton_law_gains_energy_where_the_poisson_law_does_not(eps):
    # The naive law: v_n⁺ = −ε v_n⁻ and v_t⁺ = 0 (sticking), Λ = A (v⁺ − v⁻) with A = K⁻¹ the contact's
    # effective mass, K = 1/m − [r]× J⁻¹ [r]× its point mobility. Its energy change is
    #     ΔT = ½ (v⁺ᵀ A v⁺ − v⁻ᵀ A v⁻),
    # and for v⁻ = (α, 0, −1) (x tangential, z normal) that is −½(1 − ε²) A_zz + A_xz α − ½ A_xx α², largest at
    # α = A_xz/A_xx: ΔT = A_xz²/(2 A_xx) − ½(1 − ε²) A_zz. For the tilted rod A_xz²/(A_xx A_zz) = 0.357, so
    # the naive law gains energy for every ε > √(1 − 0.357) = 0.80 (16 % of T at ε = 1). Coulomb's law in
    # compression, then (1 + ε) times that impulse, never gains: ΔT = −(1 + ε) D − ½(1 − ε²) λ_cᵀWλ_c ≤ 0.
    model, x, Ry, _ = _rod_on_its_end()
    r = -x[0]
    Jinv = Ry @ model.J0_inv[0] @ Ry.T
    A = np.linalg.inv(np.eye(3) / model.m[0] - _skew(r) @ Jinv @ _skew(r))
    alpha = A[0, 2] / A[0, 0]
    v_minus = np.array([alpha, 0.0, -1.0])
    s = _state(model, x, [Ry, np.eye(3)], [v_minus, np.zeros(3)], np.zeros((2, 3)))  # ω = 0: the end moves at v
    contacts = [ContactPoint(0, 1, np.zeros(3), np.array([0.0, 0.0, 1.0]))]
    T0 = _energy(model, s)
    naive = A @ (np.array([0.0, 0.0, eps]) - v_minus)
    mu = 2.0 * np.linalg.norm(naive[:2]) / naive[2]  # friction enough for the naive impulse to stick
    naive_state = _apply(model, s, contacts, [naive])
    np.testing.assert_allclose(_point_velocity(model, naive_state, 0, np.zeros(3)), [0.0, 0.0, eps], atol=TOL_ROUNDOFF)
    gain = A[0, 2] ** 2 / (2 * A[0, 0]) - 0.5 * (1 - eps**2) * A[2, 2]
    assert _energy(model, naive_state) - T0 == pytest.approx(gain, abs=TOL_ROUNDOFF * T0)
    assert gain > 0.01 * T0
    _, vectors_, _ = impact_impulse(model, s, contacts, mu, eps)
    assert _energy(model, _apply(model, s, contacts, vectors_)) <= T0 * (1 + TOL_ROUNDOFF)
    assert _energy(model, impact_rounds(model, s, contacts, eps, 0.0, friction=mu).state) <= T0 * (1 + TOL_ROUNDOFF)


def _assert_conserved_and_dissipated(model, s, after):
    scale_p = 1.0 + np.abs(s.p).max() + np.abs(after.p).max()
    np.testing.assert_allclose(after.p.sum(0), s.p.sum(0), atol=TOL_ROUNDOFF * scale_p)
    L0 = _angular_momentum(s)
    scale_L = 1.0 + np.abs(L0).max() + np.abs(np.cross(after.x, after.p)).max() + np.abs(after.L).max()
    np.testing.assert_allclose(_angular_momentum(after), L0, atol=TOL_ROUNDOFF * scale_L)
    if not np.any(~model.dynamic):  # free bodies only: their own momenta balance
        dyn = model.dynamic
        np.testing.assert_allclose(after.p[dyn].sum(0), s.p[dyn].sum(0), atol=TOL_ROUNDOFF * scale_p)
    T0 = _energy(model, s)
    assert _energy(model, after) <= T0 + TOL_ROUNDOFF * (1.0 + T0)


@given(contact_problems(), st.sampled_from([0.0, 2.0]) | st.floats(0.0, 2.0, **finite))
def test_frictional_impact_never_gains_energy_and_keeps_momentum(problem, mu):
    model, s, contacts, eps = problem
    lam, vectors_, _ = impact_impulse(model, s, contacts, mu, eps)
    # the impulse lies in the cone (the cone is closed under the scaling by 1 + ε)
    prob = ContactProblem.of(model, s, contacts, mu)
    w = np.diag(prob.W)[0::3]
    scale = 1.0 + np.abs(prob.velocities(_velocities(model, s))).max()
    assert np.all(np.linalg.norm(w[:, None] * lam[:, 1:], axis=1) <= mu * w * lam[:, 0] + TOL_LAW * scale)
    _assert_conserved_and_dissipated(model, s, _apply(model, s, contacts, vectors_))


@given(contact_problems(), st.sampled_from([0.0, 2.0]) | st.floats(0.0, 2.0, **finite))
def test_frictional_impact_rounds_never_gain_energy_and_keep_momentum(problem, mu):
    # at most three contacts: with five, friction can make two groups of contacts trade ever smaller
    # impulses for 100 rounds (tens of seconds, then ResponseError; see the report of this file)
    model, s, contacts, eps = problem
    result = impact_rounds(model, s, contacts[:3], eps, 0.0, friction=mu)
    _assert_conserved_and_dissipated(model, s, result.state)
    # it ends when no touching contact approaches
    v_after = _contact_velocities(model, result.state, contacts[:3], contact_frames(contacts[:3]))
    assert np.all(v_after[:, 0] >= -TOL_ROUNDS_END * (1.0 + np.abs(_velocities(model, s)).max()))


# --------------------------------------------------------------------------------------------------
# Isotropy: nothing depends on the tangent basis or on a turn about the normal
# --------------------------------------------------------------------------------------------------


def _turn(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


@given(solvable_problems, st.floats(0.0, MU_MAX_LIFTABLE, **finite),
       st.lists(st.floats(0.0, 2 * np.pi, **finite), min_size=4, max_size=4))
def test_turning_the_tangent_basis_turns_the_tangential_impulse_and_nothing_else(problem, mu, angles):
    # Tangents turned by −θ_k about each normal: coordinates change by Q = diag over contacts of (1, R(θ_k)),
    # W' = Q W Qᵀ, v' = Q v — the same problem in other coordinates. Its answer must be Q λ: λ_n and |λ_t|
    # unchanged, λ_t turned by θ_k.
    model, s, contacts = problem
    prob = ContactProblem.of(model, s, contacts, mu)
    v_free = prob.velocities(_velocities(model, s))
    K = len(contacts)
    Q = np.zeros((3 * K, 3 * K))
    for k in range(K):
        Q[3 * k, 3 * k] = 1.0
        Q[3 * k + 1:3 * k + 3, 3 * k + 1:3 * k + 3] = _turn(angles[k])
    W2 = Q @ prob.W @ Q.T
    v2 = (Q @ v_free.ravel()).reshape(K, 3)
    sol = solve_coulomb(prob.W, v_free, mu, v_free[:, 1:])
    sol2 = solve_coulomb(W2, v2, mu, v2[:, 1:])
    lam, lam2 = sol.impulse, sol2.impulse
    scale = 1e-300 + np.abs(lam).max()
    np.testing.assert_allclose(lam2[:, 0], lam[:, 0], atol=TOL_ISOTROPY * scale)
    np.testing.assert_allclose(np.linalg.norm(lam2[:, 1:], axis=1), np.linalg.norm(lam[:, 1:], axis=1),
                               atol=TOL_ISOTROPY * scale)
    np.testing.assert_allclose(lam2.ravel(), Q @ lam.ravel(), atol=TOL_ISOTROPY * scale)
    np.testing.assert_allclose(sol2.velocity.ravel(), Q @ sol.velocity.ravel(),
                               atol=TOL_ISOTROPY * (1e-300 + np.abs(v_free).max()))


@given(solvable_problems, st.floats(0.0, MU_MAX_LIFTABLE, **finite),
       st.lists(st.floats(0.0, 2 * np.pi, **finite), min_size=4, max_size=4))
@settings(max_examples=25)  # two solves of up to four contacts each; a cycling one costs seconds
def test_contact_problem_in_any_tangent_basis_gives_the_same_world_impulses(problem, mu, angles):
    model, s, contacts = problem
    u = _velocities(model, s)
    prob = ContactProblem.of(model, s, contacts, mu)
    frames = np.array([_own_frame(c.normal, angles[k]) for k, c in enumerate(contacts)])
    G2 = frame_jacobian(s, contacts, model.n, frames)
    other = ContactProblem(tuple(contacts), frames, G2, delassus(model, s, G2), mu)
    a = prob.impulses(prob.solve(u).impulse)
    b = other.impulses(other.solve(u).impulse)
    np.testing.assert_allclose(b, a, atol=TOL_ISOTROPY * (1e-300 + np.abs(a).max()))


@given(st.floats(0.2, 5.0, **finite), spd_inertias(), rotations(), vectors(2.0), vectors(2.0),
       st.lists(vectors(0.5), min_size=1, max_size=4), st.floats(0.0, 2 * np.pi, **finite),
       st.floats(0.0, 2.0, **finite), st.floats(0.0, 1.0, **finite))
# ε the smallest normal double: the restitution's friction disc ~1e-309 wide, whose rim multiplier overflowed to
# inf and gave brentq a NaN (found by the fuzzing profile)
@example(m=2.0, J0=np.eye(3) / 6.0, R=np.eye(3), v=np.zeros(3), w=np.array([0.0, 1.0, 0.0]),
         offsets=[np.array([0.125, 0.0, 0.0])], phi=0.0, mu=1.0, eps=2.2250738585072014e-308)
def test_turning_the_scene_about_the_normal_turns_the_impulses(m, J0, R, v, w, offsets, phi, mu, eps):
    # One body touching the floor z = 0 at 1–4 points (normal +z) and the same scene turned by φ about the
    # z axis: the normals are unchanged, so the contact frames are too, and the world impulses turn with the
    # scene; λ_n and |λ_t| are unchanged. (Liftable for every μ: all normals are +z.)
    Rz = np.array([[np.cos(phi), -np.sin(phi), 0.0], [np.sin(phi), np.cos(phi), 0.0], [0.0, 0.0, 1.0]])
    model = Model.from_bodies(["body", "floor"], [m, 1.0], [J0, None], static=[False, True])
    x = np.array([0.0, 0.0, 0.7])
    points = [np.array([o[0], o[1], 0.0]) for o in np.round(offsets, 3)]

    def scene(T):
        s = _state(model, [T @ x, np.zeros(3)], [T @ R, np.eye(3)], [T @ v, np.zeros(3)], [T @ w, np.zeros(3)])
        return s, [ContactPoint(0, 1, T @ p, np.array([0.0, 0.0, 1.0])) for p in points]

    s1, c1 = scene(np.eye(3))
    s2, c2 = scene(Rz)
    lam1, vec1, _ = impact_impulse(model, s1, c1, mu, eps)
    lam2, vec2, _ = impact_impulse(model, s2, c2, mu, eps)
    # The momentum scale of the problem, m (|v| + |ω| · 1 m + 1 m/s): a body that barely approaches gets
    # impulses of round-off size (1e-17 N s), which the scale of the impulses alone would make look large.
    scale = np.abs(lam1).max() + m * (np.linalg.norm(v) + np.linalg.norm(w) + 1.0)
    np.testing.assert_allclose(vec2, vec1 @ Rz.T, atol=TOL_ISOTROPY * scale)
    np.testing.assert_allclose(lam2[:, 0], lam1[:, 0], atol=TOL_ISOTROPY * scale)
    np.testing.assert_allclose(np.linalg.norm(lam2[:, 1:], axis=1), np.linalg.norm(lam1[:, 1:], axis=1),
                               atol=TOL_ISOTROPY * scale)


# --------------------------------------------------------------------------------------------------
# μ = 0: the law reduces to the frictionless one
# --------------------------------------------------------------------------------------------------


@given(contact_problems())
def test_frictionless_impact_law_is_the_simultaneous_newton_lcp(problem):
    # with μ = 0 the cone is the ray of n: λ_t = 0, and (1 + ε) λ_c is the LCP's λ (that LCP's solution is
    # (1 + ε) times its ε = 0 solution), so the body velocities after are the LCP's u⁺, which is unique
    model, s, contacts, eps = problem
    lam, vectors_, _ = impact_impulse(model, s, contacts, 0.0, eps)
    assert np.all(lam[:, 1:] == 0.0)
    u = _velocities(model, s)
    _, u_plus, _ = solve_normal_lcp(model, s, contacts, u, eps)
    after = _velocities(model, _apply(model, s, contacts, vectors_))
    dyn = model.dynamic
    np.testing.assert_allclose(after[dyn], u_plus[dyn], atol=TOL_EXACT * (1.0 + np.abs(u).max()))


# A frictionless contact the first version of the active set sent round the modes slide → stick (its slip
# direction is 0, so any tangential velocity looked like a slip reversal) → apart (the sticking solve pulls) →
# slide … until the projected Gauss–Seidel fallback, which leaves v_n⁺ = −7.5e-13 m/s.
@example(W=np.array([[74.23474174481281, 5.827476188206271, 35.01791011255055],
                     [5.827476188206267, 41.787104081467874, -17.505075273767464],
                     [35.01791011255056, -17.50507527376746, 43.36635223866594]]),
         v_free=np.array([-2.0998890582082055, 1.4596464341458883, -2.8567432085629747]))
@given(W=single_contact_delassus(), v_free=vectors(2.0))
def test_single_frictionless_contact_gets_the_slides_impulse_exactly(W, v_free):
    # μ = 0: λ = (max(0, −v_n/W_nn), 0, 0), the slide's −v_rel⁻/(wa + wb) for ε = 0, and v_n⁺ = 0 where it pushes
    sol = solve_coulomb(W, v_free, 0.0)
    scale = np.abs(v_free).max()
    assert np.all(sol.impulse[0, 1:] == 0.0)
    assert W[0, 0] * sol.impulse[0, 0] == pytest.approx(max(0.0, -v_free[0]), abs=TOL_ACTIVE_SET * scale)
    assert sol.velocity[0, 0] == pytest.approx(max(0.0, v_free[0]), abs=TOL_ACTIVE_SET * scale)


@given(contact_problems())
def test_frictionless_contacts_are_solved_exactly(problem):
    # with μ = 0 Coulomb's law is the frictionless LCP, which an active set solves exactly: the law holds to
    # round-off, not to the tolerance of the iterative fallback
    model, s, contacts, _ = problem
    prob = ContactProblem.of(model, s, contacts, 0.0)
    sol = prob.solve(_velocities(model, s))
    w = np.diag(prob.W)[0::3]
    scale = max(np.abs(prob.velocities(_velocities(model, s))).max(), np.abs(w[:, None] * sol.impulse).max())
    _assert_coulomb(sol.impulse, sol.velocity, 0.0, w, scale, tol=TOL_ACTIVE_SET)


@given(contact_problems())
def test_frictional_rounds_with_mu_zero_are_the_frictionless_rounds(problem):
    # impact_rounds(friction=0) takes Newton's normal-only law (BVLS); Poisson's and Coulomb's law at μ = 0
    # (reached through the rounds with that law: impact_rounds sends μ = 0 to the other) must give the same impact
    model, s, contacts, eps = problem
    plain = impact_rounds(model, s, contacts, eps, 0.0)
    frictional = response.rounds(model, s, contacts, response.PoissonCoulombLaw(eps, 0.0), 0.0)
    scale = 1.0 + np.abs(s.p).max() + np.abs(s.L).max() + np.abs(plain.impulse).max()
    np.testing.assert_allclose(frictional.state.p, plain.state.p, atol=TOL_EXACT * scale)
    np.testing.assert_allclose(frictional.state.L, plain.state.L, atol=TOL_EXACT * scale)
    np.testing.assert_allclose(frictional.impulse, plain.impulse, atol=TOL_EXACT * scale)
    np.testing.assert_allclose(frictional.v_after, plain.v_after, atol=TOL_EXACT * scale)
    assert frictional.classes == plain.classes


@given(contact_problems())
@settings(max_examples=20)
def test_impact_rounds_tend_to_the_frictionless_ones_as_mu_tends_to_zero(problem):
    # the public path with a friction of SMALL_MU = 1e-9: tangential impulses at most μ λ_n, so the impact moves by
    # O(μ) from the frictionless one
    model, s, contacts, eps = problem
    contacts = contacts[:3]
    mu = SMALL_MU
    plain = impact_rounds(model, s, contacts, eps, 0.0)
    frictional = impact_rounds(model, s, contacts, eps, 0.0, friction=mu)
    scale = 1.0 + np.abs(s.p).max() + np.abs(s.L).max() + np.abs(plain.impulse).max()
    np.testing.assert_allclose(frictional.state.p, plain.state.p, atol=SMALL_MU_BOUND * mu * scale)
    np.testing.assert_allclose(frictional.state.L, plain.state.L, atol=SMALL_MU_BOUND * mu * scale)


# --------------------------------------------------------------------------------------------------
# A box on the floor: order independence, symmetry, and its closed form
# --------------------------------------------------------------------------------------------------


def _box_on_floor(size, m, yaw, v_free):
    """A box (full edges a, b, c, mass m) lying flat on a static floor, turned by yaw about z, its four bottom
    corners the contacts (normal +z), moving at v_free (no spin)."""
    a, b, c = size
    Rz = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
    model = Model.from_bodies(["box", "floor"], [m, 1.0], [box_inertia(m, size), None], static=[False, True])
    x = np.array([0.3, -0.2, c / 2])
    s = _state(model, [x, np.zeros(3)], [Rz, np.eye(3)], [v_free, np.zeros(3)], np.zeros((2, 3)))
    corners = [x + Rz @ np.array([sx * a / 2, sy * b / 2, -c / 2]) for sx in (-1, 1) for sy in (-1, 1)]
    return model, s, [ContactPoint(0, 1, p, np.array([0.0, 0.0, 1.0])) for p in corners]


@given(st.lists(st.floats(0.1, 1.0, **finite), min_size=3, max_size=3), st.floats(0.1, 5.0, **finite),
       st.floats(0.0, 2 * np.pi, **finite), st.sampled_from([0.0]) | st.floats(0.0, 1.0, **finite),
       st.floats(0.0, 0.9, **finite), st.floats(1e-3, 1e-2, **finite), st.permutations(range(4)))
@settings(max_examples=30)
def test_box_on_four_corners_moves_as_the_closed_form_in_any_contact_order(size, m, yaw, speed_factor, mu_factor,
                                                                         h, order):
    # Over a step h under gravity the box would reach v_free = (v_h, −g h). The floor stops the fall
    # (Δv_z = g h, normal impulse N = m g h) and friction takes min(|v_h|, μ g h) of the horizontal speed
    # against it. All four corners stay on the floor, so Δω = 0: the normal impulses redistribute to balance
    # the friction's moment, which they can without a corner pulling when μ c (1/a + 1/b) < 1 (μ chosen so).
    # The normal impulses are not unique (four coplanar corners), the motion is.
    a, b, c = size
    mu = mu_factor / (c * (1.0 / a + 1.0 / b))
    direction = np.array([np.cos(3 * yaw), np.sin(3 * yaw), 0.0])
    v_h = speed_factor * 2.0 * mu * G * h * direction  # from at rest to twice the friction's reach
    model, s, contacts = _box_on_floor(size, m, yaw, v_h - np.array([0.0, 0.0, G * h]))
    expected_dv = np.array([0.0, 0.0, G * h]) - min(np.linalg.norm(v_h), mu * G * h) * direction
    u0 = _velocities(model, s)

    def velocity_change(cs):
        prob = ContactProblem.of(model, s, cs, mu)
        sol = prob.solve(u0)
        return _velocities(model, _apply(model, s, cs, prob.impulses(sol.impulse)))[0] - u0[0], sol

    du, sol = velocity_change(contacts)
    du_perm, _ = velocity_change([contacts[k] for k in order])
    scale = G * h
    np.testing.assert_allclose(du[:3], expected_dv, atol=TOL_BOX * scale)
    np.testing.assert_allclose(du[3:], 0.0, atol=TOL_BOX * scale / min(size))
    np.testing.assert_allclose(du_perm, du, atol=TOL_BOX * scale / min(size))
    assert sol.impulse[:, 0].sum() == pytest.approx(m * G * h, rel=TOL_BOX)


@given(st.lists(st.floats(0.1, 1.0, **finite), min_size=3, max_size=3), st.floats(0.1, 5.0, **finite),
       st.floats(0.0, 2 * np.pi, **finite), st.floats(0.0, 1.0, **finite), st.floats(0.5, 1.5, **finite),
       st.floats(1e-3, 1e-2, **finite))
@settings(max_examples=30)
@example(size=[0.5, 0.453125, 1.0], m=1.5, yaw=4.22154377503006, tilt_factor=0.0625, mu_factor=0.69140625,
         h=0.0078125)  # found by a full run: a slender box barely sliding, the spin bound's worst case so far
def test_box_on_an_incline_sticks_below_tan_theta_and_slides_above(size, m, yaw, tilt_factor, mu_factor, h):
    # A box flat on a plane tilted by θ about y (downhill d = (cos θ, 0, −sin θ)), turned by ψ about the
    # plane's normal, from rest over a step h: v_free = −g h e_z, i.e. g h cos θ into the plane and g h sin θ
    # downhill. The plane stops the normal part; friction keeps the box if μ ≥ tan θ, else it leaves at
    # g h (sin θ − μ cos θ) along d, and it does not turn. The impulses' share among the corners must carry the
    # friction's moment without a corner pulling: c · min(μ, tan θ) (|d_x|/a + |d_y|/b) < 1 in the box's axes,
    # so tan θ is drawn below 0.9 of that bound (and below 0.7).
    a, b, c = size
    lever = c * (abs(np.cos(yaw)) / a + abs(np.sin(yaw)) / b)
    theta = np.arctan(tilt_factor * min(0.9 / lever, 0.7))
    mu = mu_factor * np.tan(theta)
    Ry = np.array([[np.cos(theta), 0.0, np.sin(theta)], [0.0, 1.0, 0.0], [-np.sin(theta), 0.0, np.cos(theta)]])
    Rz = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
    R, n, downhill = Ry @ Rz, Ry[:, 2], Ry[:, 0]
    x = R @ np.array([0.0, 0.0, c / 2])
    model = Model.from_bodies(["box", "incline"], [m, 1.0], [box_inertia(m, size), None], static=[False, True])
    s = _state(model, [x, np.zeros(3)], [R, np.eye(3)], [[0.0, 0.0, -G * h], np.zeros(3)], np.zeros((2, 3)))
    contacts = [ContactPoint(0, 1, x + R @ np.array([sx * a / 2, sy * b / 2, -c / 2]), n)
                for sx in (-1, 1) for sy in (-1, 1)]
    prob = ContactProblem.of(model, s, contacts, mu)
    sol = prob.solve(_velocities(model, s))
    after = _velocities(model, _apply(model, s, contacts, prob.impulses(sol.impulse)))[0]
    slide = max(0.0, G * h * (np.sin(theta) - mu * np.cos(theta)))
    np.testing.assert_allclose(after[:3], slide * downhill, atol=TOL_BOX * G * h)
    # A force error δF = TOL_BOX m g h at a corner turns the box by δω ≤ |r| δF / I_min: the half-diagonal over
    # the smallest radius of gyration squared (a slender box turns most; measured 3.3e-11 rad/s on a
    # 0.5 × 0.45 × 1 m box, within this bound 1.2e-10 and above the old, dimensionally too tight g h/min(size))
    lever = 0.5 * float(np.linalg.norm(size))
    gyration2 = float(np.linalg.eigvalsh(box_inertia(m, size))[0]) / m
    np.testing.assert_allclose(after[3:], 0.0, atol=TOL_BOX * G * h * lever / gyration2)


def _box_flat_on_incline(size, m, yaw, theta, v):
    """A box flat on a static plane tilted by θ about y, turned by ψ about the plane's normal, moving at v (no
    spin); its four bottom corners the contacts. -> (model, state, contacts, n, downhill)"""
    a, b, c = size
    Ry = np.array([[np.cos(theta), 0.0, np.sin(theta)], [0.0, 1.0, 0.0], [-np.sin(theta), 0.0, np.cos(theta)]])
    Rz = np.array([[np.cos(yaw), -np.sin(yaw), 0.0], [np.sin(yaw), np.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
    R, n, downhill = Ry @ Rz, Ry[:, 2], Ry[:, 0]
    x = R @ np.array([0.0, 0.0, c / 2])
    model = Model.from_bodies(["box", "incline"], [m, 1.0], [box_inertia(m, size), None], static=[False, True])
    s = _state(model, [x, np.zeros(3)], [R, np.eye(3)], [v, np.zeros(3)], np.zeros((2, 3)))
    contacts = [ContactPoint(0, 1, x + R @ np.array([sx * a / 2, sy * b / 2, -c / 2]), n)
                for sx in (-1, 1) for sy in (-1, 1)]
    return model, s, contacts, n, downhill


@pytest.mark.parametrize("yaw", [0.0, 0.7, 2.0])
# tan θ / μ. Nearer the limit (1.2 and below) the sticking share's normal impulses, unequal under the friction's
# moment, leave some corners inside their cones: those stick a round longer, and for a yawed box the modes of
# the partly sliding box can cycle into the fallback (measured at 1.05 and 1.2 with ψ = 0.7) — not asserted here
@pytest.mark.parametrize("ratio", [1.5, 4.0])
def test_a_box_at_rest_that_starts_to_slide_is_solved_by_the_active_set_with_the_slip_downhill(yaw, ratio):
    # The box rests on the incline (at rest: every corner's mode is guessed sticking, as at the start of a
    # step), and over the step h gravity would give it v_free = −g h e_z. With tan θ > μ no sticking impulse
    # lies in the cones: each corner must start to slide, downhill (d), the way v_t⁺ goes, with friction
    # −μ λ_n d against it, and the box leaves at g h (sin θ − μ cos θ) d without turning. The active set finds
    # this in two rounds (the guess, one correction stick → slide); a slip direction taken the wrong way
    # (along the sticking friction instead of against it) would make the modes cycle slide ↔ stick into the
    # Gauss–Seidel fallback, which may still find the impulse, so the method is asserted, not only the answer.
    size, m, h, mu = (0.4, 0.3, 0.1), 2.0, 1e-2, 0.5
    theta = np.arctan(ratio * mu)
    model, s, contacts, n, downhill = _box_flat_on_incline(size, m, yaw, theta, [0.0, 0.0, -G * h])  # s: v_free
    u_free = _velocities(model, s)
    prob = ContactProblem.of(model, s, contacts, mu)
    sol = prob.solve(u_free, u_before=np.zeros_like(u_free))  # at rest before the step
    assert sol.method == "active set" and sol.rounds == 2
    assert sol.modes == (SLIDE,) * 4
    impulses = prob.impulses(sol.impulse)  # world vectors at each corner
    normal = impulses @ n
    tangential = impulses - normal[:, None] * n
    assert np.all(normal > 0.0)
    np.testing.assert_allclose(tangential, -mu * normal[:, None] * downhill, atol=TOL_BOX * m * G * h)
    assert normal.sum() == pytest.approx(m * G * h * np.cos(theta), rel=TOL_BOX)
    after = _velocities(model, _apply(model, s, contacts, impulses))[0]
    np.testing.assert_allclose(after[:3], G * h * (np.sin(theta) - mu * np.cos(theta)) * downhill, atol=TOL_BOX * G * h)
    np.testing.assert_allclose(after[3:], 0.0, atol=TOL_BOX * G * h / min(size))


@pytest.mark.parametrize("ratio", [1.05, 2.0])
def test_a_point_at_rest_that_starts_to_slide_gets_the_closed_form_from_the_active_set(ratio):
    # One contact at the centre of mass of a body of mass m (W = I/m in the contact frame), at rest, pulled
    # over the step by g h (−cos θ, sin θ cos φ, sin θ sin φ): with tan θ > μ it slides along the pull's
    # tangential direction ŝ = (cos φ, sin φ), λ = m g h cos θ (1, −μ ŝ), v⁺ = (0, g h (sin θ − μ cos θ) ŝ).
    m, h, mu, phi = 2.0, 1e-2, 0.5, 0.9
    theta = np.arctan(ratio * mu)
    s_hat = np.array([np.cos(phi), np.sin(phi)])
    v_free = G * h * np.array([-np.cos(theta), *(np.sin(theta) * s_hat)])
    sol = solve_coulomb(np.eye(3) / m, v_free, mu, slip_before=np.zeros((1, 2)))
    assert sol.method == "active set" and sol.rounds == 2 and sol.modes == (SLIDE,)
    lam_n = m * G * h * np.cos(theta)
    np.testing.assert_allclose(sol.impulse[0], lam_n * np.array([1.0, *(-mu * s_hat)]), atol=TOL_CLOSED_FORM * lam_n)
    np.testing.assert_allclose(sol.velocity[0], [0.0, *(G * h * (np.sin(theta) - mu * np.cos(theta)) * s_hat)],
                               atol=TOL_CLOSED_FORM * G * h)


@given(st.lists(st.floats(0.1, 1.0, **finite), min_size=3, max_size=3), st.floats(0.1, 5.0, **finite),
       st.floats(0.0, 2 * np.pi, **finite), st.floats(0.0, 2.0, **finite), st.floats(1e-3, 1e-2, **finite))
@settings(max_examples=20)
def test_box_pushed_straight_down_gets_equal_normal_impulses_at_its_corners(size, m, yaw, mu, h):
    # symmetric: every corner carries m g h / 4 and no friction acts (nothing slips)
    model, s, contacts = _box_on_floor(size, m, yaw, np.array([0.0, 0.0, -G * h]))
    sol = ContactProblem.of(model, s, contacts, mu).solve(_velocities(model, s))
    np.testing.assert_allclose(sol.impulse[:, 0], m * G * h / 4, rtol=TOL_BOX)
    np.testing.assert_allclose(sol.impulse[:, 1:], 0.0, atol=TOL_BOX * m * G * h)
    np.testing.assert_allclose(sol.velocity, 0.0, atol=TOL_BOX * G * h)


def test_boxes_on_one_floor_are_solved_island_by_island_as_each_alone(monkeypatch):
    # Two boxes on a static floor share no moving body, so W is block diagonal and the law splits: each
    # box's impulses, velocities and modes are those of the box alone (one at 0.96 of what friction stops in
    # a step: all four corners stick; one at 1.5 of it: all four slide), and the solve says so per island.
    from reference.collision.friction import ContactProblem

    size, m, mu, h = (0.85, 0.35, 0.3), 3.0, 0.74, 2.4e-3
    yaws, factors, places = (5.06, 0.4), (0.96, 1.5), ([0.3, -0.2, 0.15], [3.0, 1.0, 0.15])
    model = Model.from_bodies(["a", "b", "floor"], [m, m, 1.0], [box_inertia(m, size), box_inertia(m, size), None],
                              static=[False, False, True])
    Rz = [np.array([[np.cos(y), -np.sin(y), 0.0], [np.sin(y), np.cos(y), 0.0], [0.0, 0.0, 1.0]]) for y in yaws]
    v = [f * mu * G * h * np.array([np.cos(3 * y), np.sin(3 * y), 0.0]) - [0.0, 0.0, G * h]
         for f, y in zip(factors, yaws)]
    s = _state(model, [*places, np.zeros(3)], [*Rz, np.eye(3)], [*v, np.zeros(3)], np.zeros((3, 3)))
    a, b, c = size
    corners = [ContactPoint(i, 2, np.array(places[i]) + Rz[i] @ np.array([sx * a / 2, sy * b / 2, -c / 2]),
                            np.array([0.0, 0.0, 1.0])) for i in (0, 1) for sx in (-1, 1) for sy in (-1, 1)]
    both = ContactProblem.of(model, s, corners, mu)
    assert sorted(set(both.island.tolist())) == [0, 1]
    from reference.collision import friction

    sizes, solve = [], friction.solve_coulomb
    monkeypatch.setattr(friction, "solve_coulomb", lambda W, *args, **kw: sizes.append(len(W)) or solve(W, *args, **kw))
    together = both.solve(_velocities(model, s))
    assert sizes == [12, 12]  # two problems of four contacts, not one of eight
    monkeypatch.undo()
    for i, mode in ((0, STICK), (1, SLIDE)):
        k = slice(4 * i, 4 * i + 4)
        sub = model.subset([i, 2])
        alone = ContactProblem.of(sub, s.subset([i, 2]), [ContactPoint(0, 1, q.point, q.normal) for q in corners[k]],
                                  mu).solve(_velocities(sub, s.subset([i, 2])))
        np.testing.assert_allclose(together.impulse[k], alone.impulse, rtol=0, atol=1e-14)
        np.testing.assert_allclose(together.velocity[k], alone.velocity, rtol=0, atol=1e-14)
        assert together.modes[k] == alone.modes == (mode,) * 4
