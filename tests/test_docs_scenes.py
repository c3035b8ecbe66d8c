"""docs/scenes.md documents every key the loader accepts, so that the page cannot drift from the code."""

import re
from pathlib import Path

import pytest

from reference.integrators import INTEGRATORS
from reference.scene import (
    BODY_KEYS,
    CONTACT_KEYS,
    DAMPING_KEYS,
    EFFECTS,
    SCENE_KEYS,
    SHAPES,
    TOI_METHODS,
    SceneError,
    load_scene,
)

PAGE = Path(__file__).resolve().parent.parent / "docs" / "scenes.md"
TEXT = PAGE.read_text(encoding="utf-8")

ACCEPTED = {
    "top level": SCENE_KEYS,
    "[contact]": CONTACT_KEYS,
    "[damping]": DAMPING_KEYS,
    "[[bodies]]": BODY_KEYS,
    "shape": SHAPES,
    "effect": EFFECTS,
    "toi": TOI_METHODS,
    "integrator": tuple(INTEGRATORS),
}


@pytest.mark.parametrize("where, word", [(w, k) for w, keys in ACCEPTED.items() for k in keys])
def test_every_accepted_key_is_on_the_page(where, word):
    assert f"`{word}`" in TEXT, f"docs/scenes.md does not mention the {where} key `{word}`"


def table_keys(heading):
    """The keys in the first column of the table under ``heading`` (a line starting with '## ')."""
    section = TEXT.split(heading + "\n", 1)[1].split("\n## ", 1)[0]
    return [m.group(1) for m in re.finditer(r"^\| `([a-z_]+)` \|", section, flags=re.MULTILINE)]


@pytest.mark.parametrize("heading, keys", [
    ("## Top level", SCENE_KEYS),
    ("## `[contact]`", CONTACT_KEYS),
    ("## `[damping]`", DAMPING_KEYS),
    ("## `[[bodies]]`", BODY_KEYS),
])
def test_each_table_lists_exactly_the_keys_of_its_level(heading, keys):
    """Each key has a row (unit, default, allowed, error) in its level's table, and no row is a key the
    loader does not accept."""
    assert sorted(table_keys(heading)) == sorted(keys)


def test_the_page_cites_the_lecture_and_no_path_outside_the_repository():
    assert 'G. Zachmann, *Virtuelle Realität*, "Rigid Body Simulation"' in " ".join(TEXT.split())
    assert "../" not in TEXT and "shared/" not in TEXT


def test_the_resting_speed_default_is_stated():
    assert ("resting_speed: |v_rel| at or below it is resting contact; default |g|·dt for fixed-step integrators "
            "(the speed gravity gives in one step)") in " ".join(TEXT.split())


@pytest.mark.parametrize("body_line, contact_line", [
    ("mass = -1.0", ""),
    ("mass = 1.0", 'toi = "bisect"'),
])
def test_the_example_errors_are_what_the_loader_says(tmp_path, body_line, contact_line):
    """The two messages shown under "Errors" are the loader's own, word for word."""
    path = tmp_path / "racket.toml"
    path.write_text(
        'name = "r"\nduration = 1.0\ndt = 0.01\n'
        f"[contact]\nrestitution = 0.5\n{contact_line}\n"
        f'[[bodies]]\nname = "racket"\nshape = "box"\nsize = [0.1, 0.4, 0.8]\n{body_line}\n',
        encoding="utf-8",
    )
    with pytest.raises(SceneError) as info:
        load_scene(path, name_for_errors="racket.toml")
    assert str(info.value) in TEXT.splitlines()


def test_the_start_overlap_example_is_what_the_loader_says(tmp_path):
    """The example under "Bodies may touch at t = 0, not overlap": three 0.2 m cubes, the top one at z = 0.15."""
    cubes = "".join(f'[[bodies]]\nname = "b{k}"\nshape = "box"\nsize = [0.2, 0.2, 0.2]\nmass = 1.0\n'
                    f"position = [0.0, 0.0, {z}]\n" for k, z in ((1, 0.1), (2, 0.3), (3, 0.15)))
    path = tmp_path / "stack.toml"
    path.write_text('name = "stack"\nduration = 1.0\ndt = 1e-3\neffects = ["gravity", "contact"]\n'
                    "[contact]\nrestitution = 0.5\n"
                    '[[bodies]]\nname = "ground"\nshape = "plane"\nnormal = [0.0, 0.0, 1.0]\n' + cubes, encoding="utf-8")
    with pytest.raises(SceneError) as info:
        load_scene(path, name_for_errors="stack.toml")
    assert str(info.value) in TEXT.splitlines()


def _warning_of_a_dropped_ball(tmp_path, name, z):
    """What a run of docs/scenes.md's ball (r = 0.1 m, centre at z, dt = 0.5 s) warns, one line."""
    from reference.scene import RestingSpeedWarning
    from reference.simulate import build_pipeline

    path = tmp_path / name
    path.write_text('name = "ball"\nduration = 3.0\ndt = 0.5\neffects = ["gravity", "contact"]\n'
                    "[contact]\nrestitution = 0.8\n"
                    '[[bodies]]\nname = "ball"\nshape = "sphere"\nradius = 0.1\nmass = 1.0\n'
                    f'position = [0.0, 0.0, {z!r}]\n'
                    '[[bodies]]\nname = "ground"\nshape = "plane"\nnormal = [0.0, 0.0, 1.0]\n', encoding="utf-8")
    with pytest.warns(RestingSpeedWarning) as record:
        build_pipeline(load_scene(path, name_for_errors=name))
    return str(record[0].message)


def test_the_resting_speed_warning_example_is_what_a_run_says(tmp_path):
    """The example under `[contact]`: a ball dropped from 1 m at dt = 0.5 s."""
    assert _warning_of_a_dropped_ball(tmp_path, "ball.toml", 1.0) in TEXT.splitlines()


def test_the_landing_warning_example_is_what_a_run_says(tmp_path):
    """The second example under `[contact]`: the ball's bottom 1.1 m up at dt = 0.5 s lands at 4.65 m/s."""
    assert _warning_of_a_dropped_ball(tmp_path, "ball-high.toml", 1.2) in TEXT.splitlines()
