"""The adapters' settings that issue 24 made explicit: pybullet's own damping, velocity clamp and sleeping are
settings (its defaults one dict away), MuJoCo's contact time can be held in seconds whatever dt, and both
record what they used in the trajectory's meta."""

import pytest

from validation import builtin, engines
from validation.engines.mujoco_adapter import CONTACT_STEPS, MUJOCO_DEFAULTS
from validation.engines.pybullet_adapter import PYBULLET_DEFAULTS


def _short(name, duration):
    return builtin.resolve(name).replace(duration=duration)


def test_mujoco_contact_time_follows_dt_unless_held_in_seconds():
    pytest.importorskip("mujoco", reason="mujoco is not installed")
    scene = _short("ball-drop", 0.05)
    tied = [engines.run(scene, "mujoco", dt=dt).meta["engine_settings"] for dt in (1e-3, 5e-4)]
    assert [s["contact_time"] for s in tied] == pytest.approx([CONTACT_STEPS * 1e-3, CONTACT_STEPS * 5e-4])
    assert tied[0]["solref"] != tied[1]["solref"] and tied[0]["contact_time_from"] == f"{CONTACT_STEPS} dt"
    held = [engines.run(scene, "mujoco", dt=dt, settings={"contact_time": 0.01}).meta["engine_settings"]
            for dt in (1e-3, 5e-4)]
    assert held[0]["solref"] == held[1]["solref"] and held[0]["contact_time_from"] == "given (s)"


def test_mujoco_defaults_replace_the_restitution_mapping_and_say_so():
    pytest.importorskip("mujoco", reason="mujoco is not installed")
    traj = engines.run(_short("ball-drop", 0.05), "mujoco", integrator="euler", settings=MUJOCO_DEFAULTS)
    s = traj.meta["engine_settings"]
    assert s["solref"] == [0.02, 1.0] and s["cone"] == "pyramidal" and s["contact_time"] is None
    assert "not represented" in traj.meta["approximate"][0]


def test_pybullet_damping_clamp_and_sleeping_are_settings_recorded_in_meta():
    pytest.importorskip("pybullet", reason="pybullet is not installed")
    scene = _short("spinning-projectile", 0.2)
    tuned = engines.run(scene, "pybullet").meta["engine_settings"]
    assert (tuned["linearDamping"], tuned["angularDamping"], tuned["sleeping"]) == (0.0, 0.0, "disabled")
    plain = engines.run(scene, "pybullet", settings=PYBULLET_DEFAULTS)
    s = plain.meta["engine_settings"]
    assert (s["linearDamping"], s["angularDamping"], s["maxJointVelocity"]) == (0.04, 0.04, 100.0)
    assert s["sleeping"].startswith("allowed")
    # pybullet's own damping acts: the spin decays (the tuned run keeps |L| to first order)
    L0, L1 = (float((plain.L[k, 0] ** 2).sum()) ** 0.5 for k in (0, -1))
    assert L1 < L0 * (1 - 1e-3)


def test_pybullet_defaults_set_the_restitution_threshold_to_pybullets_own():
    pytest.importorskip("pybullet", reason="pybullet is not installed")
    traj = engines.run(_short("ball-drop", 0.05), "pybullet", settings=PYBULLET_DEFAULTS)
    assert traj.meta["engine_settings"]["restitutionVelocityThreshold"] == 0.2
    assert "no bounce below 0.2 m/s" in traj.meta["approximate"][0]
