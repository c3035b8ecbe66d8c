"""The derivations: every identity holds, every cross-check against reference/ passes, the errata's slide
versions fail on their counterexamples, and a deliberately wrong impulse is caught by its cross-check."""

import json

import numpy as np
import pytest
import sympy as sp

import derivations
from derivations import _common as c
from derivations import effective_inverse_mass, impulse_magnitude
from reference.algebra import exp_so3, skew
from reference.bodies import Model, box_inertia, sphere_inertia
from reference.collision import impulse as im
from reference.integrators import euler_step
from reference.state import State

# The lead's brief asked for run_all to take well under a minute (it takes ~7 s here); a budget of a minute
# catches a derivation that falls back to a slow symbolic simplification.
BUDGET_SECONDS = 60.0
# Issue 3, "done when": at least 18 identities and at least two errata.
MIN_IDENTITIES, MIN_ERRATA = 18, 2


@pytest.fixture(scope="module")
def results():
    """run_all once for the whole module (each derivation then is looked up by name)."""
    calls = []
    out = derivations.run_all(progress=calls.append)
    assert calls == list(derivations.REGISTRY)  # progress is called before each, in lecture order
    return {r.name: r for r in out}


# --------------------------------------------------------------------------------------------------
# every derivation
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", derivations.REGISTRY)
def test_identity_holds_and_agrees_with_reference(results, name):
    r = results[name]
    assert r.name == name
    assert r.holds, f"{name}: the symbolic identity does not reduce to zero"
    assert r.numeric_check is not False, f"{name}: reference/ disagrees with the lambdified formula"
    assert r.statement and r.proof and r.topic


def test_every_derivation_with_a_reference_counterpart_is_cross_checked(results):
    # All 23 have one today (edge_edge_normal checks the impulse functions' handling of the normal).
    assert all(r.numeric_check is True for r in results.values())


def test_to_json_has_the_documented_shape(results):
    doc = derivations.to_json(list(results.values()))
    json.dumps(doc)  # serialisable as it stands
    entries = doc["derivations"]
    assert len(entries) >= MIN_IDENTITIES
    for e in entries:
        assert set(e) == {"name", "topic", "statement", "holds", "erratum", "numeric_check"}
        assert e["holds"] is True
        assert e["erratum"] is None or isinstance(e["erratum"], str)
    errata = {e["name"] for e in entries if e["erratum"]}
    assert len(errata) >= MIN_ERRATA
    assert {"impulse_magnitude", "angular_speed_unit"} <= errata


def test_markdown_page_lists_every_identity_and_erratum(results):
    page = derivations.markdown(list(results.values()))
    for k, name in enumerate(derivations.REGISTRY, 1):
        assert f"\n## {k}. {name}\n" in page
    assert page.count("> **Erratum.**") == sum(1 for r in results.values() if r.erratum)
    assert "$$" in page


def test_run_all_is_fast(results):
    assert sum(r.seconds for r in results.values()) < BUDGET_SECONDS


def test_is_zero_rejects_a_false_identity():
    # The proofs are only as good as is_zero: it must say "no" to a nonzero rational function, quickly.
    V, E, Wa, Wb = sp.symbols("v epsilon W_a W_b")
    slide = impulse_magnitude.slide_formula(V, E, Wa, Wb)
    assert not c.is_zero(V + slide * (Wa + Wb) + E * V)
    assert c.is_zero(V + impulse_magnitude.impulse_formula(V, E, Wa, Wb) * (Wa + Wb) + E * V)


# --------------------------------------------------------------------------------------------------
# errata: the slide's version fails on the counterexample
# --------------------------------------------------------------------------------------------------


def test_slide_impulse_divides_by_zero_for_equal_bodies():
    w = 1.7  # two equal bodies, symmetric contact: wa = wb
    with pytest.raises(ZeroDivisionError):
        impulse_magnitude.slide_formula(-1.0, 0.5, w, w)
    assert im.impulse_magnitude(-1.0, 0.5, w, w) == pytest.approx(1.5 / (2 * w))


def test_slide_impulse_breaks_the_restitution_law():
    # wa = 1, wb = 3, ε = 1/2, v_rel⁻ = −1: applied as in step 6, v_rel⁺ = v_rel⁻ + Δp (wa + wb).
    wa, wb, eps, v = 1.0, 3.0, 0.5, -1.0
    p_slide = impulse_magnitude.slide_formula(v, eps, wa, wb)
    assert p_slide == pytest.approx(-0.75)  # negative: it pulls the bodies together
    assert v + p_slide * (wa + wb) == pytest.approx(-4.0)  # should be −ε v = 0.5
    assert v + im.impulse_magnitude(v, eps, wa, wb) * (wa + wb) == pytest.approx(-eps * v)


def test_slide_impulse_fails_the_pipeline_cross_check():
    assert impulse_magnitude.cross_check() is True
    assert impulse_magnitude.cross_check(impulse_magnitude=impulse_magnitude.slide_formula) is False


def test_angular_speed_is_in_radians_per_second():
    omega = np.array([0.0, 0.0, 1.0])  # "one revolution per second" on the slide's reading
    assert not np.allclose(exp_so3(omega * 1.0), np.eye(3), atol=1e-3)  # after 1 s: a turn by 1 rad
    assert np.trace(exp_so3(omega * 1.0)) == pytest.approx(1 + 2 * np.cos(1.0))
    np.testing.assert_allclose(exp_so3(omega * 2 * np.pi), np.eye(3), atol=1e-12)  # one turn: 2π s


def test_euler_step_leaves_so3_and_breaks_the_inverse_inertia():
    model = Model.from_bodies(["ball"], [1.0], [np.eye(3)])
    state = State(x=np.zeros((1, 3)), R=np.eye(3)[None], p=np.zeros((1, 3)), L=np.array([[0.0, 0.0, 1.0]]))
    R1 = euler_step(model, state, np.zeros((1, 3)), np.zeros((1, 3)), 0.5).R[0]
    np.testing.assert_allclose(np.linalg.svd(R1, compute_uv=False), [np.sqrt(1.25), np.sqrt(1.25), 1.0])
    # J⁻¹ = R J0⁻¹ Rᵀ is no longer the inverse of J = R J0 Rᵀ
    np.testing.assert_allclose(R1 @ R1.T, np.diag([1.25, 1.25, 1.0]), atol=1e-15)
    np.testing.assert_allclose(np.linalg.inv(R1 @ R1.T), np.diag([0.8, 0.8, 1.0]), atol=1e-15)


def test_angular_momentum_is_not_parallel_to_omega():
    J = box_inertia(1.0, [0.1, 0.4, 0.8])
    omega = np.array([1.0, 1.0, 0.0])
    assert np.linalg.norm(np.cross(J @ omega, omega)) > 0.01
    S = sphere_inertia(1.0, 0.3)  # only an isotropic J has L ∥ ω for every ω
    np.testing.assert_allclose(np.cross(S @ omega, omega), 0.0, atol=1e-15)


def test_unoriented_edge_edge_normal_misclassifies_a_collision():
    falling = (np.array([0.0, 0.0, -1.0]),) + (np.zeros(3),) * 5  # A falls onto B at 1 m/s
    n_slide = np.cross([0.0, 1.0, 0.0], [1.0, 0.0, 0.0])  # ea × eb = −e_z: from A to B
    assert im.classify(im.relative_velocity(n_slide, *falling), 1e-6) == "separating"
    assert im.classify(im.relative_velocity(-n_slide, *falling), 1e-6) == "colliding"


def test_unnormalised_edge_edge_normal_gives_the_wrong_impulse():
    # two unit point masses, ε = 1, n = 2 e_z: v_rel⁺ = 7 instead of 1, energy 1/2 J → 25/2 J
    va, zero, n = np.array([0.0, 0.0, -1.0]), np.zeros(3), np.array([0.0, 0.0, 2.0])
    w = im.effective_inverse_mass(1.0, np.zeros((3, 3)), zero, n)
    dp = im.impulse_magnitude(im.relative_velocity(n, va, zero, zero, zero, zero, zero), 1.0, w, w)
    pa, _, pb, _ = im.apply_impulse(va, zero, zero, zero, zero, zero, n, dp)
    assert (pa - pb)[2] == pytest.approx(7.0)
    assert (pa @ pa + pb @ pb) / 2 == pytest.approx(12.5)


def test_skew_matrix_as_extracted_is_not_the_cross_product():
    # The artefact "a2" for a_z, read literally as a_y: wrong already for a = e_z.
    a = np.array([0.0, 0.0, 1.0])
    literal = np.array([[0, -a[1], a[1]], [a[1], 0, -a[0]], [-a[1], a[0], 0]])
    b = np.array([1.0, 0.0, 0.0])
    assert not np.allclose(literal @ b, np.cross(a, b))
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b))


def test_cross_product_is_not_associative_but_skew_products_are():
    a, b, cc = np.eye(3)[0], np.eye(3)[0], np.eye(3)[1]
    np.testing.assert_allclose(np.cross(a, np.cross(b, cc)), [0, -1, 0])
    np.testing.assert_allclose(np.cross(np.cross(a, b), cc), 0.0)
    np.testing.assert_allclose(skew(a) @ skew(b) @ cc, np.cross(a, np.cross(b, cc)))
    assert not np.allclose(skew(a) @ skew(b), skew(np.cross(a, b)))  # (a× b×) is not (a × b)×


# --------------------------------------------------------------------------------------------------
# a deliberately wrong impulse: J⁻¹ in the wrong place in the denominator
# --------------------------------------------------------------------------------------------------


def misplaced_inverse_inertia(inv_m, J_inv, r, n):
    """WRONG: w = 1/m + (r × J⁻¹n)·(r × n) — J⁻¹ applied to n instead of to r × n."""
    return inv_m + np.cross(r, J_inv @ n) @ np.cross(r, n)


def inertia_instead_of_inverse(inv_m, J_inv, r, n):
    """WRONG: w = 1/m + (r × n)ᵀ J (r × n) — J where J⁻¹ belongs."""
    rn = np.cross(r, n)
    return inv_m + rn @ np.linalg.pinv(J_inv) @ rn


SPHERE = sphere_inertia(2.0, 0.3)  # isotropic: J⁻¹ = I / (0.072 kg m²)


RACKET = box_inertia(2.0, (0.1, 0.4, 0.8))  # anisotropic: principal moments 0.133, 0.108, 0.028 kg m²
OFF_CENTRE = [0.3, -0.2, 0.5]  # m, a contact point off every principal axis


@pytest.mark.parametrize("wrong", [misplaced_inverse_inertia, inertia_instead_of_inverse])
def test_cross_checks_reject_a_wrong_denominator(wrong):
    # anisotropic random bodies, off-centre contact points (the defaults of the cross-checks)
    assert effective_inverse_mass.cross_check(wrong) is False
    assert impulse_magnitude.cross_check(effective_inverse_mass=wrong) is False
    # and the same for one explicit anisotropic body and off-centre contact, where the reference passes
    assert effective_inverse_mass.cross_check(wrong, inertia=RACKET, contact=OFF_CENTRE) is False
    assert impulse_magnitude.cross_check(effective_inverse_mass=wrong, inertia_a=RACKET, inertia_b=RACKET,
                                         contact=OFF_CENTRE) is False
    assert impulse_magnitude.cross_check(inertia_a=RACKET, inertia_b=RACKET, contact=OFF_CENTRE) is True


def test_the_reference_denominator_passes():
    assert effective_inverse_mass.cross_check() is True
    assert impulse_magnitude.cross_check() is True


def test_a_sphere_cannot_reveal_a_misplaced_inverse_inertia():
    # For J⁻¹ = I/j, (r × J⁻¹n)·(r × n) = |r × n|²/j = (r × n)ᵀ J⁻¹ (r × n): the wrong code is right for
    # every sphere. Hence the cross-checks draw anisotropic inertias.
    assert effective_inverse_mass.cross_check(misplaced_inverse_inertia, inertia=SPHERE) is True
    assert impulse_magnitude.cross_check(effective_inverse_mass=misplaced_inverse_inertia,
                                         inertia_a=SPHERE, inertia_b=SPHERE) is True


def test_a_centred_contact_cannot_reveal_a_wrong_inverse_inertia():
    # r = 0 (and r ∥ n, as at every contact of a sphere) makes r × n = 0: the J term vanishes, right or
    # wrong. Hence the cross-checks draw off-centre contact points.
    for wrong in (misplaced_inverse_inertia, inertia_instead_of_inverse):
        assert effective_inverse_mass.cross_check(wrong, contact=np.zeros(3)) is True
        assert impulse_magnitude.cross_check(effective_inverse_mass=wrong, contact=np.zeros(3)) is True
