"""Shared pieces of the derivations: the result record, sympy building blocks, random test points.

Every derivation module follows the same recipe (STYLE.md, point 6):

1. the setup in prose, with the slide it comes from (the module docstring);
2. ``prove()``: the identity with general sympy symbols, ending in a symbolic zero;
3. ``cross_check()``: the same formula lambdified and compared with the ``reference`` function at random
   points drawn with a fixed seed (``None`` where ``reference`` has no counterpart);
4. ``derive()``: both, timed, as a ``DerivationResult``.

The sympy helpers here mirror ``reference.algebra`` in notation (``skew``, ``cross``), so that a line of a
proof and a line of the simulator can be read side by side.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

__all__ = [
    "DerivationResult",
    "timed",
    "vector",
    "symmetric",
    "matrix",
    "skew",
    "cross",
    "dot",
    "is_zero",
    "quaternion_rotation",
    "rodrigues",
    "is_zero_given_norm",
    "particles",
    "rng",
    "random_rotation",
    "random_particles",
    "anisotropic_inertia",
    "random_model",
    "random_state",
    "close",
    "TOL_RTOL",
    "TOL_ATOL",
    "TOL_FINITE_DIFFERENCE",
]

# Agreement of a lambdified sympy expression with a reference function evaluated in float64 on O(1)
# inputs: both do a few dozen flops, so they agree to ~1e-15 relative; 1e-10 leaves room for the
# ill-conditioning of an inverse inertia (condition numbers up to ~1e3 in our random bodies).
TOL_RTOL = 1e-10
TOL_ATOL = 1e-12
# A central difference with step h = 1e-6 has truncation error ~h² |f'''| ~ 1e-12 and round-off
# ~eps/h ~ 1e-10 for O(1) data: compare such derivatives to 1e-7.
TOL_FINITE_DIFFERENCE = 1e-7
FD_STEP = 1e-6


@dataclass
class DerivationResult:
    """One identity of the lecture: what it says, whether sympy proves it, whether the code agrees.

    name          : the module name, e.g. ``"impulse_magnitude"``
    topic         : the slide it comes from (the slide's German title)
    statement     : the true identity, LaTeX
    holds         : sympy reduced lhs − rhs to zero (for an erratum: the *true* statement holds)
    erratum       : None, or what the slide gets wrong, with a counterexample
    numeric_check : the lambdified formula agrees with ``reference`` at random points (None: no counterpart)
    seconds       : wall time of proof and cross-check
    proof         : a short outline, Markdown
    artefacts     : garbled text on that slide that is only an extraction artefact, not an error
    """

    name: str
    topic: str
    statement: str
    holds: bool
    erratum: str | None
    numeric_check: bool | None
    seconds: float
    proof: str
    artefacts: tuple[str, ...] = field(default=())


def timed(module_globals, prove, cross_check) -> DerivationResult:
    """Run ``prove()`` and ``cross_check()`` of a derivation module and package the result.

    ``module_globals`` supplies NAME, TOPIC, STATEMENT, PROOF, ERRATUM and (optionally) ARTEFACTS.
    """
    g = module_globals
    start = time.perf_counter()
    holds = bool(prove())
    check = cross_check() if cross_check is not None else None
    return DerivationResult(
        name=g["NAME"],
        topic=g["TOPIC"],
        statement=g["STATEMENT"].strip(),
        holds=holds,
        erratum=g.get("ERRATUM"),
        numeric_check=None if check is None else bool(check),
        seconds=time.perf_counter() - start,
        proof=g["PROOF"].strip(),
        artefacts=tuple(g.get("ARTEFACTS", ())),
    )


# --------------------------------------------------------------------------------------------------
# sympy building blocks
# --------------------------------------------------------------------------------------------------


def vector(name):
    """A general real 3-vector (name_1, name_2, name_3) as a 3×1 sympy Matrix."""
    return sp.Matrix(sp.symbols(f"{name}_1:4", real=True))


def matrix(name):
    """A general real 3×3 matrix with entries name_11 … name_33."""
    return sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"{name}_{i + 1}{j + 1}", real=True))


def symmetric(name):
    """A general real symmetric 3×3 matrix (6 independent entries name_11, name_12, …, name_33)."""
    return sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"{name}_{min(i, j) + 1}{max(i, j) + 1}", real=True))


def skew(a):
    """[a]× with [a]× b = a × b (as ``reference.algebra.skew``)."""
    return sp.Matrix([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def cross(a, b):
    """a × b, written out componentwise (independent of ``skew``, so skew can be checked against it)."""
    return sp.Matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def dot(a, b):
    """aᵀ b as a scalar."""
    return (a.T * b)[0, 0]


def is_zero(expr):
    """True if every entry of ``expr`` (a scalar or a Matrix) is identically zero.

    Polynomials are expanded; rational functions are brought over a common denominator and their
    numerator expanded. For rational functions of the symbols this decides the question (the expanded
    form of a polynomial is unique), so a False is a real "not identically zero". Relations between
    transcendental atoms (sin² + cos² = 1, s² = ω·ω for s = ‖ω‖) are not used: a proof that needs them
    states them explicitly (``is_zero_given_norm``, or sin and cos replaced by symbols). There is no
    ``simplify`` fallback, so a false identity fails fast instead of simplifying for minutes.
    """
    entries = list(expr) if isinstance(expr, sp.MatrixBase) else [expr]
    for e in entries:
        e = sp.sympify(e)
        if e == 0:
            continue
        if not _has_denominator(e):
            if sp.expand(e) == 0:  # a polynomial: expanding decides it
                continue
        else:
            numerator, _ = sp.fraction(sp.together(e))
            if sp.expand(numerator) == 0:
                continue
        return False
    return True


def _has_denominator(e):
    """True if e divides by something that is not a number (a negative power of a symbolic base)."""
    return any(p.exp.is_negative and not p.base.is_number for p in e.atoms(sp.Pow))


def quaternion_rotation(q=None):
    """Every rotation as a rational function of a quaternion q = (w, x, y, z) ≠ 0:

    ::

        R(q) = 1/|q|² [[w²+x²−y²−z², 2(xy−wz),     2(xz+wy)    ],
                       [2(xy+wz),     w²−x²+y²−z², 2(yz−wx)    ],
                       [2(xz−wy),     2(yz+wx),     w²−x²−y²+z²]]

    Dividing by |q|² makes RᵀR = I an identity of rational functions (no side condition |q| = 1),
    and every rotation is R(q) for some q, so an identity proven for R(q) holds for every rotation.
    Returns (R, (w, x, y, z)).
    """
    if q is None:
        q = sp.symbols("q_w q_x q_y q_z", real=True)
    w, x, y, z = q
    n2 = w**2 + x**2 + y**2 + z**2
    R = sp.Matrix(
        [
            [w**2 + x**2 - y**2 - z**2, 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), w**2 - x**2 + y**2 - z**2, 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), w**2 - x**2 - y**2 + z**2],
        ]
    ) / n2
    return R, tuple(q)


def rodrigues(omega, t, S=None, C=None, norm=None):
    """The rotation exp(t [ω]×) after time t at constant angular velocity ω (Rodrigues' formula):

    ::

        R(t) = I + sin(‖ω‖ t)/‖ω‖ · [ω]× + (1 − cos(‖ω‖ t))/‖ω‖² · [ω]×²

    ``norm``: a positive symbol s standing for ‖ω‖ (then prove with ``is_zero_given_norm``), instead of
    sqrt(ω·ω) — sympy differentiates and expands much faster that way.
    With S, C given, sin(‖ω‖t) and cos(‖ω‖t) are replaced by those symbols (after differentiating, the
    identity to prove is then a polynomial in ω, S, C and ‖ω‖, which ``expand`` settles).
    Returns (R(t), ‖ω‖).
    """
    s = sp.sqrt(dot(omega, omega)) if norm is None else norm
    K = skew(omega)
    sin, cos = (sp.sin(s * t), sp.cos(s * t)) if S is None else (S, C)
    return sp.eye(3) + sin / s * K + (1 - cos) / s**2 * K * K, s


def is_zero_given_norm(expr, s, omega):
    """True if ``expr`` vanishes identically once the symbol s is ‖ω‖, i.e. s² = ω·ω.

    The numerator, a polynomial in s, is divided by s² − ω·ω; the remainder a(ω) s + b(ω) must vanish
    identically, because √(ω·ω) is not a rational function of ω (so a·√(ω·ω) + b = 0 forces a = b = 0).
    """
    entries = list(expr) if isinstance(expr, sp.MatrixBase) else [expr]
    relation = s**2 - dot(omega, omega)
    for e in entries:
        numerator, _ = sp.fraction(sp.together(e))
        if sp.expand(sp.rem(sp.expand(numerator), relation, s)) != 0:
            return False
    return True


def particles(n, constrained=True):
    """n particles: masses m_i (positive) and body coordinates r̄_i (3-vectors).

    With ``constrained``, the body frame has its origin at the centre of mass: the last particle's
    position is eliminated through Σ mᵢ r̄ᵢ = 0, i.e. r̄ₙ = −(Σ_{i<n} mᵢ r̄ᵢ)/mₙ.
    Returns (masses, positions) as lists of sympy objects.
    """
    masses = list(sp.symbols(f"m_1:{n + 1}", positive=True))
    positions = [vector(f"rbar{i + 1}") for i in range(n)]
    if constrained:
        positions[-1] = -sum((masses[i] * positions[i] for i in range(n - 1)), sp.zeros(3, 1)) / masses[-1]
    return masses, positions


# --------------------------------------------------------------------------------------------------
# numeric side of the cross-checks
# --------------------------------------------------------------------------------------------------


def rng(seed):
    """The random generator of a cross-check: fixed seed, so every run checks the same points."""
    return np.random.default_rng(seed)


def random_rotation(gen, size=None):
    """Uniformly random rotation matrices (normalised Gaussian quaternions). (3, 3) or (size, 3, 3)"""
    from reference.algebra import quat_wxyz_to_matrix

    shape = (4,) if size is None else (size, 4)
    q = gen.normal(size=shape)
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return quat_wxyz_to_matrix(q)


def random_particles(gen, n=7):
    """A random particle body: masses in [0.5, 2) kg, positions in a 1 m box, stretched so it is anisotropic."""
    masses = gen.uniform(0.5, 2.0, size=n)
    points = gen.uniform(-0.5, 0.5, size=(n, 3)) * np.array([1.0, 0.6, 0.3])
    return masses, points


def anisotropic_inertia(gen):
    """A physically possible, clearly anisotropic body inertia J0 (3, 3), from a random particle body, kg m²."""
    from reference.bodies import particle_body

    _, _, J0 = particle_body(*random_particles(gen))
    return J0


def random_model(gen, n, static=None):
    """A ``reference.bodies.Model`` of n bodies with masses in [0.5, 2) kg and anisotropic inertias."""
    from reference.bodies import Model

    inertias = [anisotropic_inertia(gen) for _ in range(n)]
    return Model.from_bodies([f"b{i}" for i in range(n)], gen.uniform(0.5, 2.0, n), inertias, static=static)


def random_state(gen, n):
    """A ``reference.state.State`` of n bodies: normal x, p, L and uniformly random rotations."""
    from reference.state import State

    x, p, L = gen.normal(size=(3, n, 3))
    return State(x=x, R=random_rotation(gen, n), p=p, L=L)


def close(a, b, rtol=TOL_RTOL, atol=TOL_ATOL):
    """Numeric agreement of a cross-check (see TOL_RTOL, TOL_ATOL)."""
    return bool(np.allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=rtol, atol=atol))
