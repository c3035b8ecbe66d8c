"""The contact step is the column ``--explain`` prints: ``collision.world.COLUMN`` lists the stages of
``advance`` in the order its body calls them, and the pipeline's stages are built from those very objects.

What would go wrong without these: a stage added to ``advance`` (or two swapped) while ``--explain`` kept
the old prose, which is how the explanation's order came to differ from the slide's before.
"""

from __future__ import annotations

import ast
import inspect
import textwrap
from dataclasses import replace

import pytest

import reference as rb
from reference import integrators
from reference.collision import world
from validation import builtin


def _dotted(node):
    """"a.b.c" of a Name/Attribute chain, or None."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        return ".".join([node.id] + parts[::-1])
    return None


def column_calls(source, function="advance", known=None):
    """The calls among ``known`` (dotted names) that the straight line of ``function``'s step loop makes, in
    order: the statements directly in the body of its ``for`` loop, not those inside an ``if`` (the early
    returns), read in source order."""
    tree = ast.parse(textwrap.dedent(source))
    (fn,) = [n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef) and n.name == function]
    (loop,) = [n for n in fn.body if isinstance(n, ast.For)]
    calls = []
    for statement in loop.body:
        if isinstance(statement, (ast.If, ast.For, ast.While, ast.Try)):
            continue
        found = sorted((n for n in ast.walk(statement) if isinstance(n, ast.Call)),
                       key=lambda n: (n.lineno, n.col_offset))
        calls += [name for name in (_dotted(n.func) for n in found) if name in known]
    return calls


def test_advance_calls_the_stages_of_the_column_in_its_order():
    known = {stage.call for stage in world.COLUMN}
    assert column_calls(inspect.getsource(world.advance), known=known) == [stage.call for stage in world.COLUMN]


def test_the_check_of_the_order_can_fail():
    # the same reading of a body whose stages are swapped, or one that skips a stage, is not the column
    source = inspect.getsource(world.advance)
    swapped = source.replace("_respond(", "_RESPOND(").replace("_resting_forces(", "_respond(").replace(
        "_RESPOND(", "_resting_forces(")
    known = {stage.call for stage in world.COLUMN}
    assert column_calls(swapped, known=known) != [stage.call for stage in world.COLUMN]
    skipped = source.replace("_respond(step", "_skip(step")
    assert column_calls(skipped, known=known) != [stage.call for stage in world.COLUMN]


def test_explain_is_built_from_the_column_objects():
    pipeline = rb.build_pipeline(builtin.resolve("ball-drop"), "rk4")
    stages = [s for s in pipeline.stages if s.name not in ("accumulate forces", "record")]
    assert [s.name for s in stages] == [stage.name for stage in world.COLUMN]
    for built, stage in zip(stages, world.COLUMN):
        expected = integrators.get("rk4").step if stage.run is None else stage.run
        assert built.run is expected  # the very function advance calls (or the integrator's step it is given)
    text = pipeline.explain()
    assert "[collision.broad_phase.candidates]" in text and "[collision.world._first_event]" in text
    assert "[integrators.rk4_step]" in text


def test_exact_with_contact_names_the_closed_form_as_its_motion():
    pipeline = rb.build_pipeline(builtin.resolve("ball-drop"), "exact")
    (integrate,) = [s for s in pipeline.stages if s.name == "integrate"]
    assert integrate.run is world.exact_motion


def test_changing_a_stage_changes_the_explanation(monkeypatch):
    scene = builtin.resolve("ball-drop")
    before = rb.build_pipeline(scene, "rk4").explain()
    renamed = replace(world.COLUMN[2], name="classify by hand", explain=lambda settings: "as the slide says")
    monkeypatch.setattr(world, "COLUMN", world.COLUMN[:2] + (renamed,) + world.COLUMN[3:])
    after = rb.build_pipeline(scene, "rk4").explain()
    assert after != before
    assert "4. classify by hand [collision.world._respond]: as the slide says" in after
    monkeypatch.setattr(world, "COLUMN", tuple(reversed(world.COLUMN)))
    reordered = rb.build_pipeline(scene, "rk4").explain()
    assert reordered.index("time of impact (step 1) [") < reordered.index("integrate [") < reordered.index("broad phase [")


@pytest.mark.parametrize("name", ["tennis-racket", "damped-spin"])
def test_free_flight_explains_no_collision_stage(name):
    text = rb.build_pipeline(builtin.resolve(name), "rk4").explain()
    assert not any(stage.name in text for stage in world.COLUMN if stage.run is not None)


def test_each_stage_names_the_function_it_runs():
    # ColumnStage.call, as written in advance's body, resolves in world.py's namespace to ColumnStage.run, so
    # a label cannot name one function while --explain prints another's place
    for stage in world.COLUMN:
        if stage.run is None:
            assert stage.call == "world.motion"  # the integrator's step, given to advance in the ContactWorld
            continue
        target = world
        for part in stage.call.split("."):
            target = getattr(target, part)
        assert target is stage.run, stage.name


def test_the_straight_line_of_the_step_calls_nothing_but_its_stages():
    # the column is the stages and nothing else: besides them, the loop's straight line builds only the
    # system with the contact forces (``System``)
    tree = ast.parse(textwrap.dedent(inspect.getsource(world.advance)))
    (loop,) = [n for n in ast.walk(tree) if isinstance(n, ast.For)]
    calls = []
    for statement in loop.body:
        if not isinstance(statement, (ast.If, ast.For, ast.While, ast.Try)):
            calls += [_dotted(n.func) for n in ast.walk(statement) if isinstance(n, ast.Call)]
    assert set(calls) - {stage.call for stage in world.COLUMN} == {"System"}
