"""The gallery page (docs/gallery.md): every built-in scene, a picture of what matters in it and an animation.

A page of its own rather than a section of the report: ``rigid report --only gallery`` makes it (into docs/
by default); the whole report leaves it out, to stay within its time budget. The settings of every scene are
in ``validation.gallery.ENTRIES``, which also writes the Sphinx gallery's example scripts.
"""

from __future__ import annotations

from .. import gallery
from .common import Runner, Section, heading_anchor, md_table

KEY = "gallery"
PAGE = "gallery.md"


def _count(n, one, many=None):
    return f"{n} {one if n == 1 else (many or one + 's')}"


def _contents_row(r):
    return [f"[{r['scene']}](#{heading_anchor(r['scene'])})", r["summary"]]


def section(progress, runner=None):
    runner = runner or Runner(jobs=1)
    entries = list(gallery.ENTRIES)
    progress(f"gallery: {len(entries)} scenes, simulated and drawn")
    rendered = runner.map(gallery.render, entries,
                          progress=lambda k, n, e: progress(f"gallery: {e.scene} ({k}/{n})"))
    assets, data, parts = {}, {}, []
    for e, r in zip(entries, rendered):
        png, gif = gallery.asset_names(e)
        assets[png], assets[gif] = r.pop("png"), r.pop("gif")
        data[e.scene] = dict(r, show=list(e.show), png=f"figures/{png}", gif=f"figures/{gif}")
        whole = e.duration is None
        run = (f"{r['duration']:g} s, the scene's whole run" if whole else
               f"the first {r['duration']:g} s of the scene's {r['scene_duration']:g} s ({e.why_short})")
        example = gallery.example_name(e)
        events = _count(r["events"], "contact event")
        parts += [
            f"## {e.scene}",
            "",
            r["summary"],
            "",
            f"![{e.scene}: {', '.join(e.show)}](figures/{png})",
            f"![{e.scene}, animated](figures/{gif})",
            "",
            f"*{r['legend']}; {run}; {_count(r['moving_bodies'], 'moving body', 'moving bodies')}, {events}. "
            f"The animation: {r['frames']} frames at {gallery.FPS} fps, {r['speed']:.3g} s of motion per second of "
            "video; ω red, L blue (unit arrows), the centre of mass's trail.* Yourself"
            + ("" if whole else f" (the scene's whole {r['scene_duration']:g} s)") + f": `rigid plot {e.scene} --show "
            f"{' '.join(e.show)}`, `rigid animate {e.scene} --fps {gallery.FPS} --speed {r['speed']:.3g}`; the "
            f"example script [examples/{example}](examples/{example}) (load, simulate, plot, the poses).",
            "",
        ]
    intro = [
        f"Every built-in scene ({len(entries)}), run by the reference with the scene's own integrator and step: a "
        "picture of what matters in it, over time, and an animation of the bodies with their true shapes. "
        f"Each animation is {gallery.CLIP_SECONDS:g} s of video whatever the scene's length. Made by "
        "`rigid report --only gallery` (its time per scene is in gallery.json); the settings of every "
        "scene are in `validation/gallery.py`, which also writes the Sphinx gallery's example scripts "
        "(docs/examples/).",
        "",
        *md_table(["scene", "what happens"], [_contents_row(r) for r in data.values()]),
        "",
    ]
    return Section(KEY, "Gallery: every built-in scene", "\n".join(intro + parts), data={"scenes": data},
                   assets=assets, page=PAGE)
