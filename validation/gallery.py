"""The gallery: every built-in scene as a picture of what matters in it and a short animation.

One table (``ENTRIES``) says, per scene, which quantities its picture shows, how long the gallery runs it
(a few scenes are shortened: their point shows in the first seconds) and when its poses are drawn. Two things
are made from it, so that they cannot drift apart:

    render(entry)               the picture (PNG) and the animation (GIF) as bytes: what
                                ``rigid report --only gallery`` puts into docs/gallery.md
    example_script(entry)       the example for the Sphinx gallery (docs/examples/plot_SCENE.py): load,
                                simulate, plot, draw the poses, with the same settings

    python -m validation.gallery docs/examples            # (re)write the example scripts
    python -m validation.gallery docs/examples --check    # exit 1 if one differs from what the table makes
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from dataclasses import dataclass

import numpy as np

from .files import write_whole

__all__ = ["Entry", "ENTRIES", "CLIP_SECONDS", "FPS", "render", "simulate", "pose_times", "example_script",
           "example_name", "write_examples", "asset_names"]

# The animations: CLIP_SECONDS of video at FPS frames per second, whatever the run's length (slow motion for
# the 0.05 s bullet, 5 s of motion per second for the 20 s racket), small enough that 26 stay a few MB in git.
CLIP_SECONDS = 4.0
FPS = 10
GIF_DPI = 60  # 4.2 in × 60 dpi = 252 px square per run
PNG_DPI = 90


@dataclass(frozen=True)
class Entry:
    """One scene in the gallery."""

    scene: str  # a built-in name
    show: tuple  # the quantities of its picture (validation.pictures.QUANTITIES, "events")
    duration: float | None = None  # the gallery's run, s; None: the scene's own
    why_short: str = ""  # when shortened: why the first seconds suffice
    at: tuple | None = None  # the times of the poses; None: four, evenly over the run


ENTRIES = (
    Entry("backspin-bounce", ("position", "omega")),
    Entry("ball-drop", ("height", "energy")),
    Entry("ball-incline-flat", ("speed", "energy")),
    Entry("ball-over-edge", ("position", "energy-error")),
    Entry("billiard-break", ("speed", "position")),
    Entry("bouncing-ball-05", ("height", "energy")),
    Entry("bouncing-ball-09", ("height",)),
    Entry("box-corner-drop", ("height", "omega")),
    Entry("box-flat-drop", ("height", "omega")),
    Entry("box-off-slab", ("height", "energy")),
    Entry("box-pivot", ("height", "energy")),
    Entry("box-resting", ("height", "speed"), duration=2.0,
          why_short="a box at rest looks the same at 2 s as at 10 s"),
    Entry("box-rocking", ("omega", "energy")),
    Entry("box-slide-stop", ("speed", "position")),
    Entry("box-stack", ("height", "speed"), duration=2.0,
          why_short="a stack at rest looks the same at 2 s as at 10 s"),
    Entry("box-tipping", ("height", "omega")),
    Entry("boxes-edge-on-edge", ("omega", "L")),
    Entry("bullet-wall", ("position",)),
    Entry("cradle-gaps", ("speed",)),
    Entry("cradle-touching", ("speed",)),
    Entry("damped-spin", ("speed", "omega")),
    Entry("elastic-ball", ("height", "energy-error"), duration=10.0,
          why_short="its first bounces show what all 200 do; rigid stability runs every one of them"),
    Entry("incline-slide", ("position", "speed")),
    Entry("incline-stick", ("position", "speed"), duration=0.5,
          why_short="a box that sticks looks the same at 0.5 s as at 2 s"),
    Entry("incline-yawed", ("position", "speed")),
    Entry("major-axis-spin", ("omega", "L")),
    Entry("sphere-roll", ("speed", "omega")),
    Entry("spinning-projectile", ("height", "omega")),
    Entry("symmetric-top", ("omega", "L")),
    Entry("tennis-racket", ("omega", "L"), at=(0.0, 1.0, 2.0, 3.0, 4.0)),
    Entry("tumbling-projectile", ("height", "omega", "energy-error")),
)


def entry(scene):
    """The gallery's entry for a built-in scene; KeyError naming the scenes if it has none."""
    for e in ENTRIES:
        if e.scene == scene:
            return e
    raise KeyError(f"no gallery entry for {scene!r}; entries: {', '.join(e.scene for e in ENTRIES)}")


def simulate(entry):
    """The gallery's run of ``entry``: the scene's own integrator and step, for its (shortened) duration."""
    import reference as rb

    from .builtin import load

    return rb.simulate(load(entry.scene), duration=entry.duration)


def pose_times(entry, duration):
    """When the poses are drawn: the entry's times, or four evenly over a run of ``duration`` s."""
    if entry.at is not None:
        return tuple(float(t) for t in entry.at)
    return tuple(float(t) for t in np.round(np.linspace(0.0, duration, 4), 6))


def asset_names(entry):
    """The file names of an entry's picture and animation (in the page's figures/ folder)."""
    return f"gallery-{entry.scene}.png", f"gallery-{entry.scene}.gif"


def render(entry):
    """Simulate ``entry`` and draw it: a dict with the PNG and GIF bytes and what they show.

    A module-level function of one picklable argument, so that the report can share the scenes out over
    processes (validation.parallel).
    """
    import time

    from . import animation, pictures
    from .builtin import load
    from .files import save_figure

    start = time.perf_counter()
    scene = load(entry.scene)
    traj = simulate(entry)
    simulated = time.perf_counter() - start
    duration = float(traj.t[-1] - traj.t[0])
    speed = duration / CLIP_SECONDS
    with tempfile.TemporaryDirectory(prefix="gallery-") as folder:
        png, gif = (os.path.join(folder, name) for name in asset_names(entry))
        save_figure(pictures.plot(traj, show=entry.show, scene=scene), png, dpi=PNG_DPI)
        frames = animation.animate([animation.run_of(traj, scene)], gif, fps=FPS, speed=speed, dpi=GIF_DPI)
        with open(png, "rb") as fh:
            png_bytes = fh.read()
        with open(gif, "rb") as fh:
            gif_bytes = fh.read()
    moving = int(np.sum(np.isfinite(traj.m))) if traj.m is not None else len(traj.names)
    return {
        "scene": entry.scene,
        "summary": scene.description.strip().splitlines()[0] if scene.description else "",
        "legend": pictures.legend_label(traj),
        "duration": duration,
        "scene_duration": float(scene.duration),
        "bodies": len(traj.names),
        "moving_bodies": moving,
        "events": len(traj.events),
        "frames": frames,
        "speed": speed,
        "simulate_seconds": simulated,
        "seconds": time.perf_counter() - start,
        "png": png_bytes,
        "gif": gif_bytes,
    }


def example_name(entry):
    """The example's file name: plot_SCENE.py with - as _ (sphinx-gallery runs files named plot_*)."""
    return f"plot_{entry.scene.replace('-', '_')}.py"


def _rst_safe(text):
    """A scene description as reStructuredText paragraphs: backslashes, asterisks, backquotes, bars and the _
    that ends a word (a link in RST) escaped."""
    import re

    text = text.replace("\\", "\\\\").replace("*", "\\*").replace("`", "\\`").replace("|", "\\|")
    return re.sub(r"(\w)_(?=\W|$)", r"\1\\_", text)


def example_script(entry):
    """The text of the entry's example for the Sphinx gallery (load, simulate, plot, the poses)."""
    from .builtin import load

    scene = load(entry.scene)
    lines = scene.description.strip().splitlines() if scene.description else [""]
    description = _rst_safe("\n\n".join(part for part in (lines[0], "\n".join(lines[1:]).strip()) if part))
    title = entry.scene
    duration = entry.duration if entry.duration is not None else float(scene.duration)
    if entry.duration is None:
        run = "traj = rb.simulate(scene)  # the scene's own integrator, step and duration"
    else:
        run = (f"# The first {entry.duration:g} s of the scene's {scene.duration:g} s: {entry.why_short}.\n"
               f"traj = rb.simulate(scene, duration={entry.duration!r})")
    show = ", ".join(json.dumps(q) for q in entry.show)
    times = ", ".join(repr(t) for t in pose_times(entry, duration))
    png, gif = asset_names(entry)
    return f'''r"""
{title}
{"=" * len(title)}

{description}

The picture and the animation of this scene in the gallery page are remade by ``rigid report --only gallery``;
``rigid animate {entry.scene} --out {entry.scene}.gif`` animates its whole run.
"""

import reference as rb
from validation import animation, builtin, pictures

scene = builtin.load({json.dumps(entry.scene)})
{run}

# %%
# What matters in it, over time (contact events, if any, are the marks on the time axis):
fig = pictures.plot(traj, show=[{show}], scene=scene)

# %%
# The poses (ω red, L blue, both as unit arrows out of the centre of mass):
fig = animation.snapshot_figure([animation.run_of(traj, scene)], [{times}])

# %%
# The motion, as a {CLIP_SECONDS:g}-second animation (made by ``rigid report --only gallery``):
#
# .. image:: /figures/{gif}
#    :alt: {entry.scene}, animated
'''


def write_examples(folder, check=False):
    """Write every entry's example into ``folder`` (or, with ``check``, list the ones that differ or are
    missing, writing nothing). Returns the list of differing file names."""
    differ = []
    for e in ENTRIES:
        path = os.path.join(folder, example_name(e))
        text = example_script(e)
        old = None
        if os.path.exists(path):
            with open(path, encoding="utf-8") as fh:
                old = fh.read()
        if old != text:
            differ.append(example_name(e))
            if not check:
                write_whole(path, text)
    return differ


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m validation.gallery",
                                     description="write the Sphinx gallery's example scripts, one per built-in scene")
    parser.add_argument("folder", help="the examples folder (docs/examples)")
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if a script differs")
    args = parser.parse_args(argv)
    if not os.path.isdir(args.folder):
        print(f"{args.folder}: no such folder", file=sys.stderr)
        return 2
    differ = write_examples(args.folder, check=args.check)
    verb = "differ from the table" if args.check else "written"
    print(f"{len(differ)} of {len(ENTRIES)} example scripts {verb}" + (f": {', '.join(differ)}" if differ else ""),
          file=sys.stderr)
    return 1 if (args.check and differ) else 0


if __name__ == "__main__":
    sys.exit(main())
