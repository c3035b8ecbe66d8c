"""The fallback of Coulomb's law where the active set's modes cycle (``friction._fallback``): Gauss–Seidel's
first sweeps, then Newton's method on De Saxcé's equation, then the fixed point on the slip term.

Every expected value is independent of the code under test: the derivative against central differences of
the equation itself; the solutions constructed contact by contact (``test_friction_law.constructed_solutions``:
apart, sticking strictly inside the cone, sliding with a slip), so Newton started near one must return to it;
the law checked from λ and v alone (``test_friction_law._assert_coulomb``, never through the module's
residual).
"""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from reference.collision import friction
from reference.collision.friction import ContactProblem

from .test_friction_law import G, TOL_LAW, _assert_coulomb, _coulomb_misfits, _box_flat_on_incline, _velocities, constructed_solutions

# Central differences of step ε on a piecewise smooth map of O(1) data: truncation ε² · |F'''| and round-off
# eps/ε, both ~1e-10 at ε = 1e-5; a wrong term of the derivative is O(μ · |W|) ≥ 0.05. Points within ε of a
# kink of the projection are skipped (the derivative is one-sided there).
FD_STEP = 1e-5
TOL_DERIVATIVE = 1e-6
# Newton from a constructed, strictly complementary solution perturbed by PERTURBATION (relative): it must
# come back to that solution, not to another (quadratic convergence near it: the residual then is round-off).
PERTURBATION = 1e-4
TOL_RETURN = 1e-9


def _kinks_near(W, v_free, mu, lam, w, eps):
    """Whether λ is within eps of a kink: the projection's case changing, or a slip through 0."""
    def cases(x):
        v = (v_free + W @ x).reshape(-1, 3)
        out = []
        for k in range(len(w)):
            u = v[k].copy()
            u[0] += mu * np.hypot(v[k, 1], v[k, 2])
            y = x[3 * k:3 * k + 3] - u / w[k]
            s = np.hypot(y[1], y[2])
            out.append((s <= mu * y[0], mu * s <= -y[0], np.hypot(v[k, 1], v[k, 2]) < 10 * eps))
        return out
    base = cases(lam)
    rng = np.random.default_rng(0)
    return any(cases(lam + eps * 10 * rng.normal(size=lam.shape)) != base for _ in range(8)) or any(c[2] for c in base)


@settings(max_examples=60, deadline=None)
@given(constructed_solutions(), st.integers(0, 2 ** 31 - 1))
def test_the_derivative_of_de_saxces_equation_is_its_central_difference(solution, seed):
    W, lam, v, mu = solution
    v_free = (v - (W @ lam.reshape(-1)).reshape(-1, 3)).reshape(-1)
    w = np.diag(W)[0::3]
    x = lam.reshape(-1) + np.random.default_rng(seed).normal(scale=0.3, size=lam.size)  # off the solution
    if _kinks_near(W, v_free, mu, x, w, FD_STEP):
        return
    F, J = friction._natural_map(W, v_free, mu, x, w, True)
    numeric = np.empty_like(J)
    for i in range(len(x)):
        e = np.zeros_like(x)
        e[i] = FD_STEP
        numeric[:, i] = (friction._natural_map(W, v_free, mu, x + e, w, False)[0]
                         - friction._natural_map(W, v_free, mu, x - e, w, False)[0]) / (2 * FD_STEP)
    assert np.max(np.abs(J - numeric)) <= TOL_DERIVATIVE * max(1.0, np.max(np.abs(J)))


@settings(max_examples=60, deadline=None)
@given(constructed_solutions(), st.integers(0, 2 ** 31 - 1))
def test_newton_on_de_saxces_equation_returns_to_a_nearby_solution(solution, seed):
    W, lam, v, mu = solution
    v_free = (v - (W @ lam.reshape(-1)).reshape(-1, 3)).reshape(-1)
    scale = 1.0 + np.abs(np.diag(W)[0::3, None] * lam).max() + np.abs(v).max()
    start = lam * (1.0 + PERTURBATION * np.random.default_rng(seed).normal(size=lam.shape))
    found = friction._natural_map_newton(W, v_free, mu, start, 1e-13 * scale)
    assert found is not None
    got, v_got = found
    assert np.max(np.abs(got - lam)) <= TOL_RETURN * scale
    _assert_coulomb(got, v_got, mu, np.diag(W)[0::3], scale)


@settings(max_examples=40, deadline=None)
@given(constructed_solutions())
def test_the_fallback_answers_constructed_problems_by_the_law(solution):
    # from λ = 0: whichever stage finds it, the answer obeys the law (not necessarily the constructed λ: the law
    # may have several solutions), or it is Gauss–Seidel's after all its sweeps, with the residual it reached
    W, lam, v, mu = solution
    v_free = (v - (W @ lam.reshape(-1)).reshape(-1, 3)).reshape(-1)
    scale = max(float(np.max(np.abs(v_free))), 1e-300)
    got, v_got, stage = friction._fallback(W, v_free, mu, friction.TOL_PGS * scale)
    assert stage in ("Gauss-Seidel", "Newton", "fixed point")
    assert np.allclose(v_got.reshape(-1), v_free + W @ got.reshape(-1), rtol=0, atol=1e-12 * (1 + scale))
    w = np.diag(W)[0::3]
    if stage != "Gauss-Seidel":
        _assert_coulomb(got, v_got, mu, w, max(scale, np.abs(w[:, None] * got).max()))
    else:  # Gauss–Seidel's answer may not have converged, but every sweep ends in the cones: λ_n ≥ 0, |λ_t| ≤ μ λ_n
        misfit = _coulomb_misfits(got, v_got, mu, w)
        size = max(scale, np.abs(w[:, None] * got).max())
        assert misfit["cone"].max() <= TOL_LAW * size and misfit["pull"].max() <= TOL_LAW * size, misfit


def test_the_yawed_box_near_its_limit_is_solved_by_the_fallback_to_the_law():
    # the cycling case of tests/test_switches.py: the active set's modes cycle; the fallback finds a solution
    # that obeys the law to its tolerance, and says which of its stages did
    size, m, h, mu = (0.4, 0.3, 0.1), 2.0, 1e-2, 0.5
    theta = np.arctan(1.05 * mu)
    model, s, contacts, _, _ = _box_flat_on_incline(size, m, 0.7, theta, [0.0, 0.0, -G * h])
    u_free = _velocities(model, s)
    problem = ContactProblem.of(model, s, contacts, mu)
    sol = problem.solve(u_free, u_before=np.zeros_like(u_free))
    assert sol.method == "projected Gauss-Seidel" and sol.fallback in ("Gauss-Seidel", "Newton", "fixed point")
    scale = float(np.max(np.abs(problem.velocities(u_free))))
    _assert_coulomb(sol.impulse, sol.velocity, mu, np.diag(problem.W)[0::3], scale, TOL_LAW)


def test_an_active_set_that_settles_has_no_fallback_stage():
    # one sphere-like contact pushed well inside the cone: the guessed modes hold at once
    W = np.diag([2.0, 7.0, 7.0])
    sol = friction.solve_coulomb(W, np.array([-1.0, 0.1, 0.0]), 0.5)
    assert (sol.method, sol.fallback, sol.modes) == ("active set", "", ("stick",))


def test_a_fixed_point_whose_cone_program_fails_gives_no_start_and_the_fallback_goes_on(monkeypatch):
    # a round Clarabel does not solve yields None (not NaN handed to Newton); the fallback then ends in
    # Gauss–Seidel's sweeps, with a finite answer
    import clarabel

    class Failed:
        status = clarabel.SolverStatus.NumericalError
        x = [float("nan")] * 3

    class Solver:
        def __init__(self, *args):
            pass

        def solve(self):
            return Failed()

    monkeypatch.setattr(clarabel, "DefaultSolver", Solver)
    W = np.diag([2.0, 7.0, 7.0])
    v_free = np.array([-1.0, 0.3, 0.0])
    assert friction._slip_term_fixed_point(W, v_free, 0.5) is None
    monkeypatch.setattr(friction, "_natural_map_newton", lambda *a: None)  # Newton fails: the fixed point is tried
    lam, v, stage = friction._fallback(W, v_free, 0.5, 1e-30)
    assert stage == "Gauss-Seidel" and np.all(np.isfinite(lam)) and np.all(np.isfinite(v))


def test_a_levenberg_marquardt_step_on_a_singular_matrix_is_skipped_not_raised(monkeypatch):
    """The 18-box pile (``validation.piles.pile(18)``, symplectic Euler) landing at t = 0.1 s: Newton's method
    from the fallback's start, W (21 × 21) of 7 contacts sharing a load (W singular), the Levenberg–Marquardt
    tries met JᵀJ + νI singular to the factorisation and raised LinAlgError, which ended the run. The problem
    as it came (tests/data/pile18-landing-coulomb.npz, saved from that run): now a singular ν is no step, a
    larger one is tried, and Newton ends on the law, checked from λ and v alone."""
    import pathlib

    case = np.load(pathlib.Path(__file__).parent / "data" / "pile18-landing-coulomb.npz")
    W, v_free, mu, start, tol = case["W"], case["v_free"], float(case["mu"]), case["lam"], float(case["tol"])
    assert np.min(np.linalg.eigvalsh(0.5 * (W + W.T))) < 1e-12 * np.max(np.abs(W))  # the load is shared
    steps = []
    original = friction._levenberg_marquardt

    def counted(JtJ, JtF, nu):
        steps.append(original(JtJ, JtF, nu))
        return steps[-1]

    monkeypatch.setattr(friction, "_levenberg_marquardt", counted)
    found = friction._natural_map_newton(W, v_free, mu, start, tol)
    assert found is not None
    lam, v = found
    w = np.diag(W)[0::3]
    _assert_coulomb(lam, v, mu, w, max(np.abs(v_free).max(), np.abs(w[:, None] * lam).max()), TOL_LAW)
    assert any(step is None for step in steps)  # the singular ν was met here, and skipped


def test_a_singular_levenberg_marquardt_matrix_gives_no_step():
    assert friction._levenberg_marquardt(np.zeros((3, 3)), np.ones(3), 0.0) is None
    step = friction._levenberg_marquardt(np.eye(3), np.ones(3), 1.0)
    assert np.array_equal(step, -0.5 * np.ones(3))
