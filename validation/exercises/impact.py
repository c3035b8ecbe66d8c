"""Exercises of the second half of the collision slides: when the bodies meet, what kind of contact it is,
and the friction at it.

    time_of_impact    "1. Schritt: exakten Kollisionszeitpunkt t0 berechnen"   the slide's Intervallhalbierung
    classify          "4. Schritt: Kollisionsart bestimmen"                     v_rel⁻ > 0, < 0, ≈ 0
    friction_impulse  "5. Schritt: bestimme Δp" with Coulomb friction           stick or slide, inside the cone

Every expected answer is a closed form written out here — the contact time of a falling ball by the
quadratic formula and of a tipping box's corner by the arcsine, the three classes by the slide's
inequalities, Coulomb's law by what it says the slip does — never the reference's code. The reference is
handed the same properties (tests/test_exercises.py): ``time_of_impact`` below is its own bisection
(``reference.collision.time_of_impact``, the scene option ``toi = "bisection"``), ``friction_impulse`` its
Coulomb solver (``reference.collision.friction.solve_coulomb``) on one contact, and ``classify`` is
``reference.collision.impulse.classify`` itself.

The signed distance d a student's ``time_of_impact`` is handed is a record of numbers (``Fall``, ``Tip``) that
can be called, d(τ): data, so that it crosses to the checker's child process (``wire``) and prints as a call
to paste.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from hypothesis import strategies as st

from .core import BadOutput, Exercise, Mistake, Property, as_array
from .inertia import TOL_ROUNDOFF
from .inputs import finite, unit_vectors

E = np.eye(3)


# --- time_of_impact --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Fall:
    """A ball falling onto the ground: the height of its lowest point, m, at time τ (s),

        d(τ) = d0 + v0 (τ − t_ref) − ½ g (τ − t_ref)²

    d0 > 0 the gap at t_ref (m), v0 its rate then (m/s, < 0 when falling), g ≥ 0 the gravity (m/s²).
    It touches once, at τ* = t_ref + 2 d0 / (−v0 + √(v0² + 2 g d0)) (the quadratic formula, in the form
    that has no cancellation and holds for g = 0 too).
    """

    t_ref: float
    d0: float
    v0: float
    g: float

    def __call__(self, tau):
        s = tau - self.t_ref
        return self.d0 + self.v0 * s - 0.5 * self.g * s * s

    def contact(self):
        return self.t_ref + 2.0 * self.d0 / (-self.v0 + math.sqrt(self.v0 ** 2 + 2.0 * self.g * self.d0))


@dataclass(frozen=True)
class Tip:
    """The lowest corner of a box that tips over an edge: its height above the floor, m, at time τ (s),

        d(τ) = h − ρ sin(θ0 + ω (τ − t_ref))

    the corner at distance ρ (m) from an axis at height h < ρ (m), at angle θ0 (rad) at t_ref, turning at
    ω > 0 (rad/s). It touches when the sine reaches h/ρ: τ* = t_ref + (arcsin(h/ρ) − θ0)/ω.
    """

    t_ref: float
    h: float
    rho: float
    theta0: float
    omega: float

    def __call__(self, tau):
        return self.h - self.rho * np.sin(self.theta0 + self.omega * (tau - self.t_ref))

    def contact(self):
        return self.t_ref + (math.asin(self.h / self.rho) - self.theta0) / self.omega


def time_of_impact(d, t0, t1, tol):
    """The time of impact in [t0, t1] by the slide's Intervallhalbierung: with d(t0) > 0 ≥ d(t1), halve
    the bracket [a, b] = [t0, t1] on the question "do the bodies touch at the middle?" —

        m = (a + b)/2;   d(m) ≤ 0 ⇒ b ← m,   else a ← m

    — until it is shorter than tol, and return a: the last time found at which they do not yet touch, at
    most tol before the contact.

    The reference's own bisection (``reference.collision.time_of_impact``, used with the scene option
    ``toi = "bisection"`` on the bracket its conservative advancement finds) on the bracket [t0, t1]; it
    halves down to ``TOL_BISECTION_TIME`` (1e-12 s), below any tol the exercise asks for.
    """
    from reference.collision.time_of_impact import _refine

    return _refine(d, t0, t1, "bisection")[0]


# Round-off of a contact time, s: the closed forms and d(τ) near the contact are good to ~1e-16 of d's
# terms (≤ 20 m), and d changes there at ≥ 1e-2 m/s, so the contact time is known to ~1e-13 s; 1e-12 s leaves
# room, and every known mistake is off by more than a thousand times that on most inputs.
TOL_CONTACT_TIME = 1e-12
# The widest bracket the inputs ask for, as a fraction of the step: a tol from 1e-9 of the step to a tenth.
TOL_FRACTIONS = (-9.0, -1.0)


@st.composite
def _falls(draw):
    t_ref = draw(st.one_of(st.just(0.0), st.floats(0.0, 5.0, **finite)))
    d0 = draw(st.floats(0.01, 2.0, **finite))
    g = draw(st.one_of(st.just(9.81), st.just(0.0), st.floats(1.0, 20.0, **finite)))
    v0 = draw(st.floats(-10.0, 2.0, **finite))
    if g == 0.0:
        v0 = min(v0, -0.1)  # no gravity: it must be moving down to meet the ground
    return Fall(t_ref, d0, v0, g)


@st.composite
def _tips(draw):
    rho = draw(st.floats(0.05, 1.0, **finite))
    h = rho * draw(st.floats(0.1, 0.95, **finite))
    theta_contact = math.asin(h / rho)
    theta0 = theta_contact - draw(st.floats(0.01, 1.5, **finite))
    return Tip(draw(st.floats(0.0, 5.0, **finite)), h, rho, theta0, draw(st.floats(0.5, 20.0, **finite)))


@st.composite
def _steps(draw):
    """(d, t0, t1, tol): a step [t0, t1] at whose start the bodies are apart, at whose end they touch or
    overlap, with one contact in between; tol from 1e-9 of the step to a tenth of it (and ≥ 1e-10 s)."""
    d = draw(st.one_of(_falls(), _tips()))
    contact = d.contact()
    start = d.t_ref + (contact - d.t_ref) * draw(st.floats(0.0, 0.99, **finite))
    if isinstance(d, Fall):
        end = contact + (contact - start) * draw(st.floats(0.01, 3.0, **finite))
    else:  # no farther than where the corner is lowest (θ = π/2), so that it touches once
        lowest = d.t_ref + (0.5 * math.pi - d.theta0) / d.omega
        end = contact + (lowest - contact) * draw(st.floats(0.05, 1.0, **finite))
    tol = max((end - start) * 10.0 ** draw(st.floats(*TOL_FRACTIONS, **finite)), 1e-10)
    return d, start, end, tol


def _read_time(out):
    return as_array(out, (), "τ")


def _contact_within_tol(ctx, d, t0, t1, tol):
    tau = ctx.run(d, t0, t1, tol)
    ctx.close(f"τ should be within tol = {tol!r} s of the contact time τ* (known in closed form)", tau, d.contact(),
              atol=tol + TOL_CONTACT_TIME, quantity="contact time τ*", received_as="your τ")
    ctx.that("the time should lie in the step [t0, t1]", t0 <= tau <= t1, f"in [{t0!r}, {t1!r}]", repr(float(tau)),
             quantity="τ")


def _apart_at_tau(ctx, d, t0, t1, tol):
    tau = float(ctx.run(d, t0, t1, tol))
    gap = d(tau) if t0 <= tau <= t1 else -math.inf
    ctx.that("at the time returned the bodies should not yet touch: d(τ) > 0 (the impulse then acts on bodies "
             "that do not overlap)", gap > 0.0, "> 0 m", repr(float(gap)), quantity="d(τ)",
             received_as="your τ gives")


def _wrong_half(d, t0, t1, tol):
    a, b = t0, t1
    while b - a > tol:
        m = 0.5 * (a + b)
        if d(m) <= 0.0:
            a = m  # keeps the half in which they touch at both ends
        else:
            b = m
    return a


def _upper_end(d, t0, t1, tol):
    a, b = t0, t1
    while b - a > tol:
        m = 0.5 * (a + b)
        if d(m) <= 0.0:
            b = m
        else:
            a = m
    return b


def _fixed_halvings(d, t0, t1, tol, halvings=20):
    a, b = t0, t1
    for _ in range(halvings):
        m = 0.5 * (a + b)
        if d(m) <= 0.0:
            b = m
        else:
            a = m
    return a


DROPPED = (Fall(0.0, 1.0, 0.0, 9.81), 0.45, 0.46, 1e-6)  # dropped from 1 m: it lands at √(2/g) = 0.4515 s
TIPPED = (Tip(2.0, 0.1, 0.2, 0.0, 3.0), 2.0, 2.25, 1e-9)  # a corner 0.2 m out, axis 0.1 m up: lands at 2 + (π/6)/3 s

TIME_OF_IMPACT = Exercise(
    name="time_of_impact",
    reference="validation.exercises.impact:time_of_impact",
    solution="reference.collision.time_of_impact:first_contact",
    slide="1. Schritt: exakten Kollisionszeitpunkt t0 berechnen",
    gloss="the time of impact within a step, by bisection (Intervallhalbierung)",
    task="d is a callable: d(τ) is the signed distance of the two bodies at time τ (m; ≤ 0 when they touch or "
         "overlap). d(t0) > 0 ≥ d(t1), with one contact in between. Halve [t0, t1] on d(middle) ≤ 0 until the "
         "bracket is shorter than tol and return its lower end: a time at most tol before the contact, with "
         "d(τ) > 0.",
    inputs=(("d", "callable", "d(τ) is the signed distance of the two bodies at the time τ (s), in m: > 0 apart, "
             "≤ 0 touching or overlapping"),
            ("t0", "float", "the start of the step, s: the bodies are apart, d(t0) > 0"),
            ("t1", "float", "the end of the step, s: they touch or overlap, d(t1) ≤ 0; they meet once in between"),
            ("tol", "float", "how close to the contact time the answer must be, s")),
    returns=(("tau", "float", "a time in [t0, t1] at which the bodies do not yet touch (d(τ) > 0), at most tol "
              "before they do, s"),),
    read=_read_time,
    properties=(
        Property("within-tol", "τ is within tol of the contact time τ* (known in closed form)",
                 check=_contact_within_tol, inputs=_steps, examples=(DROPPED, TIPPED),
                 hint="keep the half of [a, b] in which d changes sign, and stop when b − a < tol"),
        Property("apart", "the bodies do not yet touch at τ: d(τ) > 0", check=_apart_at_tau, inputs=_steps,
                 examples=(DROPPED, TIPPED),
                 hint="the bracket's lower end is where the bodies are still apart; return it"),
    ),
    mistakes=(
        Mistake("wrong-half", _wrong_half,
                "when d(middle) ≤ 0 the bodies already touch at the middle: the contact is in the first half, so "
                "the upper end moves there (b ← m), not the lower"),
        Mistake("upper-end", _upper_end,
                "the bracket's upper end is a time at which the bodies overlap: return the lower end, where d > 0, "
                "so that the impulse acts on bodies that just touch"),
        Mistake("fixed-halvings", _fixed_halvings,
                "halve until the bracket is shorter than tol, not a fixed number of times: each halving gains one "
                "binary digit of the time"),
        Mistake("end-of-step", lambda d, t0, t1, tol: t1,
                "at t1 the bodies already overlap: the contact happened during the step, find it by halving [t0, t1]"),
    ),
)


# --- classify -------------------------------------------------------------------------------------------

CLASSES = ("separating", "colliding", "resting")  # reference.collision.impulse: SEPARATING, COLLIDING, RESTING


def _read_class(out):
    if isinstance(out, str) and str(out) in CLASSES:
        return str(out)
    raise BadOutput(f"the class should be one of the strings {', '.join(map(repr, CLASSES))}, got "
                    + (repr(out) if isinstance(out, str) else type(out).__name__))


@st.composite
def _speeds(draw, where):
    """(v_rel, tol) with |v_rel| > tol ("outside") or ≤ tol ("inside"), the band's edges among them."""
    tol = draw(st.one_of(st.floats(1e-6, 1.0, **finite), st.just(1e-3), st.just(0.0)))
    if where == "outside":
        speed = tol + draw(st.floats(1e-6, 10.0, **finite))
    else:  # mostly inside the band, where a sign-only test goes wrong; its edges and 0 now and then
        speed = draw(st.one_of(st.floats(0.01, 0.99, **finite).map(lambda f: f * tol), st.just(tol), st.just(0.0)))
    return draw(st.sampled_from((-1.0, 1.0))) * speed, tol


def _class_outside(ctx, v_rel, tol):
    expected = "colliding" if v_rel < 0 else "separating"  # the slide: v_rel < 0 colliding, > 0 "löst sich auf"
    ctx.equal(f"with v_rel⁻ = {v_rel!r} m/s {'<' if v_rel < 0 else '>'} {'−' if v_rel < 0 else ''}tol the contact "
              f"is {expected}", ctx.run(v_rel, tol), expected, quantity="class")


def _class_inside(ctx, v_rel, tol):
    ctx.equal(f"with |v_rel⁻| = {abs(v_rel)!r} m/s ≤ tol = {tol!r} m/s the contact is resting (v_rel ≈ 0)",
              ctx.run(v_rel, tol), "resting", quantity="class")


CLASSIFY = Exercise(
    name="classify",
    reference="reference.collision.impulse:classify",
    slide="4. Schritt: Kollisionsart bestimmen",
    gloss="the kind of contact from the sign of v_rel: separating, colliding or resting",
    task="v_rel the relative normal velocity (m/s), tol ≥ 0 the resting speed (m/s). Return 'separating' if "
         "v_rel > tol, 'colliding' if v_rel < −tol, else 'resting'.",
    inputs=(("v_rel", "float", "the relative normal velocity v_rel⁻ = (ẋa − ẋb)·n just before the contact, n "
             "from B to A, m/s"),
            ("tol", "float", "the resting speed ≥ 0: how near 0 counts as v_rel ≈ 0 (edges included), m/s")),
    returns=(("kind", "str", "'separating', 'colliding' or 'resting' (the slide's three cases), no unit"),),
    read=_read_class,
    properties=(
        Property("approach-or-part", "|v_rel⁻| > tol: v_rel⁻ < 0 is colliding, v_rel⁻ > 0 separating",
                 check=_class_outside, inputs=lambda: _speeds("outside"),
                 examples=((-2.0, 1e-3), (0.5, 1e-3), (-1e-3, 0.0)),
                 checks="a contact whose points approach or part faster than tol gets the slide's class",
                 hint="v_rel⁻ < 0: the contact points approach each other (colliding); v_rel⁻ > 0: they part"),
        Property("resting-band", "|v_rel⁻| ≤ tol, the edges included: resting", check=_class_inside,
                 inputs=lambda: _speeds("inside"),
                 examples=((1e-3, 1e-3), (-1e-3, 1e-3), (0.0, 0.0), (4e-4, 1e-3), (-4e-4, 1e-3)),
                 checks="a contact whose points move along n no faster than tol (v_rel ≈ 0) gets the slide's class",
                 hint="v_rel⁻ ≈ 0 means −tol ≤ v_rel⁻ ≤ tol: a computed v_rel is never exactly 0"),
    ),
    mistakes=(
        Mistake("signs-swapped", lambda v, tol: "colliding" if v > tol else "separating" if v < -tol else "resting",
                "v_rel = (ẋa − ẋb)·n with n from B to A: v_rel < 0 means the points approach each other (colliding), "
                "v_rel > 0 that they part (Kontakt löst sich auf)"),
        Mistake("no-tolerance", lambda v, tol: "separating" if v > 0 else "colliding" if v < 0 else "resting",
                "the slide's v_rel ≈ 0 is a band: −tol ≤ v_rel ≤ tol is resting, not only v_rel = 0 exactly "
                "(a computed v_rel is never exactly 0)"),
        Mistake("one-sided-band", lambda v, tol: "separating" if v > tol else "colliding" if v < 0 else "resting",
                "the resting band is symmetric about 0: −tol ≤ v_rel ≤ tol, slow approach included"),
        Mistake("open-band", lambda v, tol: "separating" if v >= tol and v != 0 else "colliding" if v <= -tol and v != 0
                else "resting",
                "|v_rel| = tol is still resting: the band includes its edges (colliding only for v_rel < −tol)"),
    ),
)


# --- friction_impulse ------------------------------------------------------------------------------------

def friction_impulse(n, v, w_t, dp, mu):
    """The friction impulse at one contact, by Coulomb's law with the circular cone |λ_t| ≤ μ Δp:

        v_t = v − (v·n) n                         the slip (tangential relative velocity)
        λ_t = −v_t / w_t           if |v_t| ≤ μ Δp w_t    sticking: the slip stops
        λ_t = −μ Δp v_t / |v_t|    otherwise              sliding: full strength, against the slip

    for a contact whose slip changes by w_t λ_t under a tangential impulse λ_t (isotropic, not coupled to the
    normal). The reference's Coulomb solver (``reference.collision.friction.solve_coulomb``) on this one
    contact, with the Delassus matrix diag(w_t, w_t, w_t) and a normal approach that the plastic normal impulse
    Δp stops; its answer mapped back from the contact frame (n, t1, t2) to the world.
    """
    from reference.collision.contact_space import tangent_basis
    from reference.collision.friction import solve_coulomb

    n = np.asarray(n, dtype=float)
    t1, t2 = (t[0] for t in tangent_basis(n))
    v = np.asarray(v, dtype=float)
    lam = solve_coulomb(w_t * np.eye(3), np.array([-dp * w_t, v @ t1, v @ t2]), mu).impulse[0]
    return lam[1] * t1 + lam[2] * t2


@st.composite
def _frictions(draw, mode):
    """(n, v, w_t, dp, mu) at which the contact sticks ("stick": the slip can be stopped within the cone, by
    up to 0.99 of its bound), slides ("slide": it cannot, by at least 1.01) or either ("any")."""
    n = draw(unit_vectors())
    t = draw(unit_vectors())
    t = t - (t @ n) * n
    if np.linalg.norm(t) < 1e-3:
        t = np.cross(n, E[np.argmin(np.abs(n))])
    t /= np.linalg.norm(t)
    w_t = draw(st.floats(0.1, 10.0, **finite))
    dp = draw(st.floats(0.01, 10.0, **finite))
    mu = draw(st.floats(0.05, 1.5, **finite))
    ratio = {"stick": st.floats(0.0, 0.99, **finite), "slide": st.floats(1.01, 100.0, **finite),
             "any": st.floats(0.0, 10.0, **finite)}[mode]
    slip = draw(ratio) * mu * dp * w_t  # |v_t| over the most the cone can stop, μ Δp w_t
    return n, slip * t + draw(st.floats(-5.0, 5.0, **finite)) * n, w_t, dp, mu


def _read_impulse(out):
    return as_array(out, (3,), "the friction impulse")


def _slip(n, v):
    return v - (v @ n) * n


def _friction_tolerance(n, v, w_t, dp, mu):
    return TOL_ROUNDOFF * (1.0 + mu * dp + np.linalg.norm(v) / w_t)


def _friction_cone(ctx, n, v, w_t, dp, mu):
    lam = ctx.run(n, v, w_t, dp, mu)
    tol = _friction_tolerance(n, v, w_t, dp, mu)
    ctx.close("friction acts in the tangent plane: λ·n = 0", lam @ n, 0.0, atol=tol, quantity="λ·n",
              received_as="your λ gives")
    bound = float(mu * dp)
    ctx.that(f"friction is at most μ Δp = {bound!r} N s (Coulomb's cone)", np.linalg.norm(lam) <= bound + tol,
             f"≤ {bound!r} N s", repr(float(np.linalg.norm(lam))), quantity="|λ|")
    ctx.that("friction opposes the slip: λ·v_t ≤ 0", lam @ _slip(n, v) <= tol * np.linalg.norm(_slip(n, v)),
             "≤ 0", repr(float(lam @ _slip(n, v))), quantity="λ·v_t", received_as="your λ gives")


def _friction_sticks(ctx, n, v, w_t, dp, mu):
    lam = ctx.run(n, v, w_t, dp, mu)
    after = _slip(n, v) + w_t * _slip(n, lam)  # the slip after the impulse (its tangential part acts on it)
    ctx.close(f"the slip |v_t| = {float(np.linalg.norm(_slip(n, v)))!r} m/s can be stopped within the cone "
              f"(|v_t|/w_t ≤ μ Δp): the contact sticks, the slip after the impulse is 0", after, np.zeros(3),
              atol=TOL_ROUNDOFF * (1.0 + np.linalg.norm(v)), quantity="slip v_t⁺ after the impulse",
              received_as="your λ gives")


def _friction_slides(ctx, n, v, w_t, dp, mu):
    lam = ctx.run(n, v, w_t, dp, mu)
    slip = _slip(n, v)
    ctx.close(f"the slip |v_t| = {float(np.linalg.norm(slip))!r} m/s cannot be stopped within the cone "
              "(|v_t|/w_t > μ Δp): the contact slides, and friction is μ Δp against the slip", lam,
              -mu * dp * slip / np.linalg.norm(slip), atol=_friction_tolerance(n, v, w_t, dp, mu),
              quantity="λ (μ Δp against the slip)", received_as="your λ")


def _always_stick(n, v, w_t, dp, mu):
    return -_slip(n, v) / w_t


def _always_slide(n, v, w_t, dp, mu):
    slip = _slip(n, v)
    return -mu * dp * slip / np.linalg.norm(slip)


def _with_normal_part(n, v, w_t, dp, mu):
    stop = -v / w_t
    return stop if np.linalg.norm(stop) <= mu * dp else -mu * dp * v / np.linalg.norm(v)


def _square_cone(n, v, w_t, dp, mu):
    return np.clip(-_slip(n, v) / w_t, -mu * dp, mu * dp)


def _along_slip(n, v, w_t, dp, mu):
    stop = _slip(n, v) / w_t
    return stop if np.linalg.norm(stop) <= mu * dp else mu * dp * stop / np.linalg.norm(stop)


SLIDING_BOX = (E[2], np.array([2.0, 0.0, -1.0]), 1.0, 1.0, 0.3)  # a unit point mass: λ = (−0.3, 0, 0)
STICKING_BOX = (E[2], np.array([0.1, 0.0, -1.0]), 1.0, 1.0, 0.3)  # λ = (−0.1, 0, 0): the slip stops
BALL = (E[2], np.array([0.5, -0.5, -2.0]), 3.5, 2.0, 0.5)  # a 1 kg solid ball, w_t = 1/m + ρ²/I = 7/2: sticks
NO_SLIP = (E[2], np.array([0.0, 0.0, -1.0]), 1.0, 1.0, 0.5)  # straight down: no friction at all
ON_THE_EDGE = (E[0], np.array([-1.0, 0.0, 1.0]), 1.0, 2.0, 0.5)  # |v_t|/w_t = μ Δp exactly: λ = (0, 0, −1)

FRICTION_IMPULSE = Exercise(
    name="friction_impulse",
    reference="validation.exercises.impact:friction_impulse",
    solution="reference.collision.friction:solve_coulomb",
    slide="5. Schritt: bestimme Δp",
    gloss="the friction impulse at a contact: Coulomb's law, sticking or sliding inside the cone",
    task="n the unit normal, v the relative velocity ẋa − ẋb at the contact before the impulse, w_t the change of "
         "the slip per unit tangential impulse, dp the normal impulse Δp, mu Coulomb's μ. Return the friction "
         "impulse on A (3,): −v_t/w_t if its length is at most μ Δp (sticking), else −μ Δp v_t/|v_t| (sliding), "
         "with v_t = v − (v·n) n.",
    inputs=(("n", "ndarray (3,)", "the unit contact normal, from B to A, no unit"),
            ("v", "ndarray (3,)", "the relative velocity ẋa − ẋb of the contact points just before the impulse, "
             "world frame, m/s"),
            ("w_t", "float", "the tangential effective inverse mass > 0: a tangential impulse λ changes the "
             "tangential relative velocity by w_t λ (the same in every tangential direction, and no change along "
             "n), 1/kg"),
            ("dp", "float", "the normal impulse Δp ≥ 0 of the same contact, N s"),
            ("mu", "float", "Coulomb's friction coefficient μ ≥ 0, no unit")),
    returns=(("lam", "ndarray (3,)", "the friction impulse on A (B gets the opposite), world frame, N s"),),
    note="The slides name friction only in their example of resting contact (\"Würfel, der auf einer schiefen "
         "Ebene rutscht\"). The law to use is Coulomb's: the friction impulse lies in the tangent plane, opposes "
         "the slip, and is at most μ times the normal impulse Δp.",
    read=_read_impulse,
    properties=(
        Property("in-the-cone", "λ·n = 0, |λ| ≤ μ Δp and λ·v_t ≤ 0: tangential, inside the cone, against the slip",
                 check=_friction_cone, inputs=lambda: _frictions("any"),
                 examples=(SLIDING_BOX, STICKING_BOX, ON_THE_EDGE),
                 hint="Coulomb's law: friction lies in the tangent plane, is at most μ Δp long and points against the "
                      "slip v_t = v − (v·n) n"),
        Property("stick", "if the slip can be stopped within the cone, it is: v_t⁺ = v_t + w_t λ = 0",
                 check=_friction_sticks, inputs=lambda: _frictions("stick"),
                 examples=(STICKING_BOX, BALL, NO_SLIP, ON_THE_EDGE),
                 checks="a contact whose slip can be stopped within the cone sticks: no slip after the impulse",
                 hint="the impulse that stops the slip is −v_t/w_t; when it is inside the cone, it is the answer"),
        Property("slide", "if it cannot, the contact slides: λ = −μ Δp v_t/|v_t|", check=_friction_slides,
                 inputs=lambda: _frictions("slide"), examples=(SLIDING_BOX,),
                 checks="a contact whose slip cannot be stopped within the cone slides, with the friction Coulomb's "
                        "law gives",
                 hint="a sliding contact gets friction at full strength, μ Δp, against the direction of the slip"),
    ),
    mistakes=(
        Mistake("always-stick", _always_stick,
                "friction is bounded by μ Δp: when the impulse that would stop the slip is longer, the contact "
                "slides and gets μ Δp against the slip"),
        Mistake("always-slide", _always_slide,
                "when the impulse that stops the slip, −v_t/w_t, lies inside the cone the contact sticks: friction "
                "then stops the slip and no more (at full strength it would reverse it, or divide by |v_t| = 0)"),
        Mistake("with-normal-part", _with_normal_part,
                "friction acts in the tangent plane: take the slip v_t = v − (v·n) n, not the whole relative velocity"),
        Mistake("square-cone", _square_cone,
                "Coulomb's cone is round: bound the length |λ| ≤ μ Δp, not each component (a box of ±μ Δp lets "
                "friction grow by up to √3 along a diagonal and depends on the axes)"),
        Mistake("along-slip", _along_slip,
                "friction opposes the slip: the impulse on A points against v_t = (ẋa − ẋb) tangential"),
    ),
)

EXERCISES = (TIME_OF_IMPACT, CLASSIFY, FRICTION_IMPULSE)
