"""The built-in scenes: TOML files shipped in ``validation/scenes/``, loaded by name.

Each is an ordinary scene file (format v1), so a user can copy one and change it. The first line of each
description is a one-line summary (what ``rigid scenes`` prints); the rest explains the physics and what to
look for in a run.

    scene = resolve("tennis-racket")     # a built-in name
    scene = resolve("my/scene.toml")     # or a path
"""

from __future__ import annotations

import pathlib

from reference.scene import Scene, SceneError, load_scene

__all__ = ["SCENES_DIR", "scene_names", "scene_path", "load", "describe", "resolve", "scene_of"]

SCENES_DIR = pathlib.Path(__file__).resolve().parent / "scenes"


def scene_names():
    """The names of the built-in scenes, sorted."""
    return sorted(p.stem for p in SCENES_DIR.glob("*.toml"))


def scene_path(name):
    """The TOML file of the built-in scene ``name``; SceneError (listing the names) if there is none."""
    if name not in scene_names():
        raise SceneError(f"<builtin:{name}>", f"no such built-in scene; built-in scenes: {', '.join(scene_names())}")
    return SCENES_DIR / f"{name}.toml"


def load(name):
    """The built-in scene ``name``, with ``source`` "<builtin:NAME>"."""
    return load_scene(scene_path(name), name_for_errors=f"<builtin:{name}>")


def describe():
    """(name, description) of every built-in scene, sorted by name."""
    return [(name, load(name).description) for name in scene_names()]


def resolve(scene_or_path):
    """A Scene from what a user typed: a Scene passes through, an existing file is loaded, else a built-in name.

    Raises SceneError when it is none of these, listing the built-in names.
    """
    if isinstance(scene_or_path, Scene):
        return scene_or_path
    if not isinstance(scene_or_path, (str, pathlib.PurePath)):
        raise SceneError(
            repr(scene_or_path),
            "expected a Scene, a path to a TOML scene file or a built-in scene name, "
            f"got {type(scene_or_path).__name__}",
        )
    path = pathlib.Path(scene_or_path)
    if path.is_file():
        return load_scene(path, name_for_errors=str(scene_or_path))
    if isinstance(scene_or_path, str) and scene_or_path in scene_names():
        return load(scene_or_path)
    raise SceneError(
        str(scene_or_path),
        f"no such file, and not a built-in scene; built-in scenes: {', '.join(scene_names())}",
    )


def scene_of(traj):
    """The Scene a trajectory was made from, by its meta's ``source`` (a built-in name or a file that is still
    there); SceneError when it cannot be found."""
    source = str(traj.meta.get("source", ""))
    name = source[len("<builtin:"):-1] if source.startswith("<builtin:") else source
    return resolve(name)
