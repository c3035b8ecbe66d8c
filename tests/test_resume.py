"""A run continued from its file is the one straight run, bit for bit (``simulate(..., resume=traj)``,
``rigid simulate SCENE --resume FILE.npz``).

One contact step is a function of its inputs, (state, memory) → (state, memory, events): the trajectory file
holds the state at its last sample and what the last step carried to the next (``ContactMemory``), so the
continuation takes exactly the steps the straight run takes. Each case saves a run that stops in the middle
of something the memory matters for, loads it back from disk, continues it, and compares every array and
every event with ``np.array_equal`` — no tolerance: a continuation that is right only to round-off is not a
continuation of the same run.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import reference as rb
from reference.scene import scene_from_dict
from reference.simulate import SimulationError
from validation import builtin, persistent
from validation.beyond import pivoting_box as _pivoting_box
from validation.beyond import short_slide, switched_off


def _yaw(degrees):
    """The unit quaternion (w, x, y, z) of a turn about z."""
    half = np.radians(degrees) / 2.0
    return [float(np.cos(half)), 0.0, 0.0, float(np.sin(half))]


def _falling_pile():
    """Three 0.1 m boxes dropped in two layers, turned about z, onto the ground (μ = 0.5, ε = 0.2): by
    0.08 s the lower ones have landed and the top one is still falling onto them."""
    box = {"shape": "box", "size": [0.1, 0.1, 0.1], "mass": 1.0}
    return scene_from_dict({
        "name": "falling-pile", "duration": 0.16, "dt": 1e-3, "output_dt": 1e-2,
        "effects": ["gravity", "contact", "friction"], "gravity": [0.0, 0.0, -9.81],
        "contact": {"restitution": 0.2, "friction": 0.5},
        "bodies": [
            {"name": "b1", **box, "position": [-0.06, 0.0, 0.06], "orientation": _yaw(10)},
            {"name": "b2", **box, "position": [0.06, 0.01, 0.07], "orientation": _yaw(30)},
            {"name": "b3", **box, "position": [0.0, 0.0, 0.19], "orientation": _yaw(-15)},
            {"name": "ground", "shape": "plane", "position": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]},
        ]})


def _same_run(a, b):
    for key in ("t", "x", "R", "p", "L"):
        assert np.array_equal(getattr(a, key), getattr(b, key)), key
    assert [e.__dict__ for e in a.events] == [e.__dict__ for e in b.events]
    assert a.meta.get("contact") == b.meta.get("contact")


def _continued(scene, integrator, split, end, tmp_path):
    first = rb.simulate(scene, integrator=integrator, duration=split)
    path = tmp_path / "first.npz"
    first.save(path)
    saved = rb.Trajectory.load(path)
    return first, saved, rb.simulate(scene, integrator=integrator, duration=end, resume=saved)


CASES = [  # scene, integrator, split, end; the memory the split falls in
    pytest.param(_pivoting_box, "symplectic_euler", 0.05, 0.1, id="pivoting box, stopped mid-pivot"),  # edge held
    pytest.param(lambda: builtin.load("box-stack"), "rk4", 0.5, 1.0, id="resting three-box stack"),  # pairs held
    pytest.param(lambda: builtin.load("incline-slide"), "symplectic_euler", 0.2, 0.4,
                 id="box sliding down the incline"),  # a pair sliding
    # the step before the slide stops (at 25.484 ms): the pair's sliding memory decides that it is a stop
    pytest.param(short_slide, "symplectic_euler", 0.025, 0.04, id="box about to stop sliding"),
    # 74 impacts, 8 stops and 57 closed gaps in 0.16 s: every kind of memory; the straight run alone takes
    # ~4 min on 2 loaded cores and the test runs it twice over, so its guard is longer than the default 300 s
    # the acceleration level: its within-step memory (lift-offs, slips) is rebuilt each step, so a split at any
    # step goes on bit for bit; the pivot runs through its slip (0.4699 s), the ball is split on its edge
    pytest.param(lambda: persistent.box_scene("acceleration", 0.48), "rk4", 0.2, 0.48,
                 id="box pivoting at the acceleration level, through its slip"),
    pytest.param(lambda: persistent.ball_scene("acceleration"), "rk4", 0.1, 0.2,
                 id="ball round an edge at the acceleration level, through its lift-off"),
    pytest.param(_falling_pile, "symplectic_euler", 0.08, 0.16, id="falling pile of boxes",
                 marks=[pytest.mark.slow, pytest.mark.timeout(1800)]),
]


@pytest.mark.parametrize("make, integrator, split, end", CASES)
def test_resumed_run_is_the_straight_run_bit_for_bit(make, integrator, split, end, tmp_path):
    scene = make()
    straight = rb.simulate(scene, integrator=integrator, duration=end)
    first, saved, resumed = _continued(scene, integrator, split, end, tmp_path)
    assert resumed.meta["resumed_at"] == pytest.approx(split)
    _same_run(straight, resumed)
    # the file holds the memory of a step in contact: something is held at the split
    assert len(saved.carried["memory_held"]) > 0


def test_the_memory_is_what_makes_the_continuation_exact(tmp_path):
    """The same continuation from the same state with the memory forgotten (a fresh ContactMemory, as a
    resume from the state alone would be) is a different run: the file's memory is not decoration."""
    scene = _pivoting_box()
    straight = rb.simulate(scene, integrator="symplectic_euler", duration=0.1)
    _, saved, _ = _continued(scene, "symplectic_euler", 0.05, 0.1, tmp_path)
    forgotten = {k: v for k, v in saved.carried.items() if not k.startswith("memory_")}
    from reference.collision.world import ContactMemory

    forgotten.update({"memory_" + k: v for k, v in ContactMemory().to_arrays().items()})
    amnesiac = rb.simulate(scene, integrator="symplectic_euler", duration=0.1,
                           resume=rb.Trajectory(**{**saved.__dict__, "carried": forgotten}))
    assert not np.array_equal(amnesiac.x, straight.x)


def test_free_flight_with_a_fixed_step_resumes_bit_for_bit(tmp_path):
    scene = builtin.load("tennis-racket")
    straight = rb.simulate(scene, integrator="splitting", duration=1.0)
    _, _, resumed = _continued(scene, "splitting", 0.5, 1.0, tmp_path)
    _same_run(straight, resumed)


def test_memory_survives_the_file(tmp_path):
    """ContactMemory → arrays → .npz → arrays → ContactMemory is the identity."""
    from reference.collision.world import ContactMemory

    scene = _falling_pile()
    traj = rb.simulate(scene, integrator="symplectic_euler", duration=0.08)
    path = tmp_path / "t.npz"
    traj.save(path)
    back = rb.Trajectory.load(path).carried
    memory = ContactMemory.from_arrays({k[len("memory_"):]: v for k, v in back.items() if k.startswith("memory_")})
    again = memory.to_arrays()
    for key, value in again.items():
        assert np.array_equal(value, back["memory_" + key]), key


def test_the_memory_keeps_the_loaded_contacts_by_feature_and_an_older_file_is_refused(tmp_path):
    """The loaded contacts are carried as (a, b, kind, feature of a, feature of b) rows, not as places; a
    file written before (its memory had "loaded_points") is refused with one line, not resumed wrongly."""
    scene = _pivoting_box()
    _, saved, _ = _continued(scene, "symplectic_euler", 0.05, 0.1, tmp_path)
    loaded = saved.carried["memory_loaded"]
    assert loaded.shape[1] == 5 and len(loaded) and np.all(loaded[:, 2:] >= 0)  # the pivot's loaded corners
    older = {k: v for k, v in saved.carried.items() if k != "memory_loaded"}
    older.update(memory_loaded_pairs=loaded[:, :2], memory_loaded_points=np.zeros((len(loaded), 3)))
    with pytest.raises(SimulationError, match="written by an older version"):
        rb.simulate(scene, integrator="symplectic_euler", duration=0.1,
                    resume=rb.Trajectory(**{**saved.__dict__, "carried": older}))


@pytest.mark.parametrize("change, message", [
    ({"integrator": "rk4"}, "it was run with integrator 'symplectic_euler'"),
    ({"dt": 5e-4}, "it was run with dt 0.001"),
    ({"duration": 0.05}, "already reaches t = 0.05 s"),
])
def test_a_continuation_that_would_not_be_the_same_run_is_refused(change, message, tmp_path):
    scene = _pivoting_box()
    first = rb.simulate(scene, integrator="symplectic_euler", duration=0.05)
    args = {"integrator": "symplectic_euler", "duration": 0.1, **change}
    with pytest.raises(SimulationError, match=message):
        rb.simulate(scene, resume=first, **args)


@pytest.mark.parametrize("change, message", [
    (lambda scene: switched_off(scene, "hysteresis"), r"\[contact\] off \[\] \(now \['hysteresis'\]\)"),
    (lambda scene: scene.replace(contact=dataclasses.replace(scene.contact, friction=0.5)), r"\[contact\] friction 1.0"),
])
def test_a_continuation_with_other_contact_settings_is_refused(change, message):
    # the same scene name with another [contact] table would continue one run as another: refused
    first = rb.simulate(_pivoting_box(), integrator="symplectic_euler", duration=0.05)
    with pytest.raises(SimulationError, match=message):
        rb.simulate(change(_pivoting_box()), integrator="symplectic_euler", duration=0.1, resume=first)


def test_a_run_of_another_scene_is_refused():
    first = rb.simulate(_pivoting_box(), integrator="symplectic_euler", duration=0.02)
    with pytest.raises(SimulationError, match="it is a run of 'pivoting-box', not of 'box-stack'"):
        rb.simulate(builtin.load("box-stack"), integrator="symplectic_euler", resume=first)


def test_a_whole_trajectory_free_flight_is_refused():
    scene = builtin.load("tennis-racket")
    first = rb.simulate(scene, integrator="exact", duration=0.5)
    with pytest.raises(SimulationError, match="whole trajectory"):
        rb.simulate(scene, integrator="exact", duration=1.0, resume=first)


def test_cli_resume_writes_the_straight_run(tmp_path, capsys):
    from validation.cli import main

    first, second, straight = (tmp_path / n for n in ("first.npz", "second.npz", "straight.npz"))
    assert main(["simulate", "box-stack", "--duration", "0.3", "--out", str(first)]) == 0
    assert main(["simulate", "box-stack", "--duration", "0.6", "--resume", str(first), "--out", str(second)]) == 0
    assert main(["simulate", "box-stack", "--duration", "0.6", "--out", str(straight)]) == 0
    _same_run(rb.Trajectory.load(second), rb.Trajectory.load(straight))


def test_cli_resume_of_a_missing_file_is_one_line(tmp_path, capsys):
    from validation.cli import main

    assert main(["simulate", "box-stack", "--resume", str(tmp_path / "none.npz")]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].endswith("no such file")
