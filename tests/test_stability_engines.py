"""The engines in the hard cases (``validation.stability``): each engine runs out of the box beside its tuned
configurations, with the settings it ran at, and the one unexplained engine figure — MuJoCo's tuned contact
moving box-stack's top box by millimetres where its defaults let it rest — is measured where it comes from."""

import math

import pytest

from validation import stability

ENGINE_CASES = [c for c in stability.CASES if c.engines]

# MuJoCo's own defaults as its documentation gives them (XML reference, <option> and <geom>): the pyramidal cone,
# solref (0.02, 1), solimp (0.9, 0.95, 0.001, 0.5, 2), solver tolerance 1e-8, the Euler integrator.
MUJOCO_OWN = {"cone": "pyramidal", "solref": [0.02, 1.0], "solimp": [0.9, 0.95, 0.001, 0.5, 2.0], "tolerance": 1e-8}
# pybullet's own defaults (PhysicsServerCommandProcessor; docs/engines.md): a restitution threshold of 0.2 m/s and
# a linear and angular damping of 0.04 on every body.
PYBULLET_OWN = {"restitutionVelocityThreshold": 0.2, "linearDamping": 0.04, "angularDamping": 0.04}


@pytest.mark.parametrize("case", ENGINE_CASES, ids=lambda c: c.name)
def test_every_engine_of_a_case_runs_out_of_the_box_beside_its_tuned_rows(case):
    """Each engine a case runs has one out-of-the-box row, first, and at least one tuned row after it."""
    engines = [engine for _, engine, _ in case.engines]
    for engine in dict.fromkeys(engines):
        rows = [label for label, e, _ in case.engines if e == engine]
        kinds = [stability.tuning(label) for label in rows]
        assert kinds[0] == "out of the box" and kinds.count("out of the box") == 1, (case.name, rows)
        assert "tuned" in kinds, (case.name, rows)
    assert len({label for label, _, _ in case.engines}) == len(case.engines)  # one label per run


def test_the_out_of_the_box_rows_run_at_the_engines_own_settings_and_record_them():
    """A contact case (the 1 g – 1 t impact: MuJoCo and pybullet's maximal bodies tuned) records for each
    out-of-the-box run the settings the adapter used, and those are the engines' own defaults, while the tuned
    rows differ from them."""
    r = stability.run_case(stability.get_case("mass-ratio-1e6"))
    assert r["engine_tuning"] == {"mujoco defaults": "out of the box", "mujoco rk4": "tuned",
                                  "pybullet defaults": "out of the box", "pybullet": "tuned",
                                  "pybullet maximal": "tuned"}
    mj, pb = r["engine_settings"]["mujoco defaults"], r["engine_settings"]["pybullet defaults"]
    assert mj["integrator"] == "mujoco Euler"
    for key, value in MUJOCO_OWN.items():
        assert mj[key] == (value if isinstance(value, str) else pytest.approx(value)), key
    for key, value in PYBULLET_OWN.items():
        assert pb[key] == pytest.approx(value), key
    assert r["engine_settings"]["mujoco rk4"]["cone"] == "elliptic"
    assert r["engine_settings"]["pybullet maximal"]["restitutionVelocityThreshold"] != pytest.approx(0.2)
    for label, value in r["engines"].items():  # every run has its verdict against the case's bound
        assert r["engine_verdicts"][label] == stability.verdict(value, r["bound"], r["engine_notes"].get(label, ""))


def test_no_engine_that_loses_the_fast_spin_passes_it():
    """On the 200 rad/s spin: "mujoco defaults" (in free flight MuJoCo's Euler) overflows and is reset by MuJoCo,
    so the figure is withheld, not the reset run's perfect 0; pybullet tuned blows up at t = 0.885 s (inside the
    first tenth, where the ratio of errors alone reads 1.03) and its defaults clamp the spin to 100 rad/s and damp
    it away (a ratio of 1.01): every one of them fails, none reads as a bounded energy error. The first two blew
    up; pybullet's defaults did not (their state stays finite, they lose half the energy): "failed", not "blew up"."""
    r = stability.run_case(stability.get_case("fast-spin-energy"))
    assert math.isnan(r["engines"]["mujoco defaults"]) and "blew up" in r["engine_notes"]["mujoco defaults"]
    for label in ("mujoco defaults", "pybullet"):
        assert r["engine_verdicts"][label] == "blew up", (label, r["engines"][label], r["engine_notes"].get(label))
    assert r["engine_verdicts"]["pybullet defaults"] == "failed", r["engine_notes"].get("pybullet defaults")
    assert "half its energy, the state finite" in r["engine_notes"]["pybullet defaults"]
    assert r["engine_verdicts"]["mujoco rk4"] in ("pass", "fail")


# A box that stays this close to its last height over the last second is at rest: MuJoCo's sag is ~1e-4 m, and
# a resting state repeats to round-off of positions (~1e-16 m).
AT_REST = 1e-9  # m
# The tuned contact's bounce on box-stack is of millimetres (measured 0.56–3.4 mm): a tenth of a millimetre
# still moving is no round-off.
STILL_MOVING = 1e-4  # m


def test_mujocos_tuned_contact_keeps_the_stack_bouncing_where_its_defaults_rest():
    """box-stack at dt = 1e-2 s: the tuned contact (τ = 10 dt, damped only as ε = 0.5 asks) is still moving in the
    last second of 10 s; MuJoCo's defaults and the same tuned contact at dt = 1e-3 s have come to rest; and the
    deepest dip grows with the contact time, the ε-damped one deeper than the critically damped one at each τ."""
    study = stability.stack_contact_time()
    (tuned, (t_lo, t_hi)), (_, (d_lo, d_hi)), (_, (f_lo, f_hi)) = study["settled"].items()
    assert tuned.startswith("tuned (")
    assert t_hi - t_lo > STILL_MOVING
    assert d_hi - d_lo < AT_REST and f_hi - f_lo < AT_REST
    eps, crit = study["drift"]["ε-damped"], study["drift"]["ζ = 1"]
    assert eps == sorted(eps) and crit == sorted(crit)
    assert all(e > c for e, c in zip(eps, crit))
    assert all(moving < AT_REST for moving in study["still_moving"]["ζ = 1"])
    assert study["still_moving"]["ε-damped"][study["taus"].index(0.1)] > STILL_MOVING
