"""``rigid animate`` and ``rigid snapshot``: the bodies in 3-D with their true shapes, moving or as a strip.

    rigid animate SCENE|FILE.npz [--compare SCENE|FILE.npz …] [--integrator NAME …] [--engine NAME]
                  [--out FILE.gif|.mp4] [--fps N] [--speed X] [--size PIXELS] [--dpi N] [--no-arrows] [--no-trail]
    rigid snapshot SCENE|FILE.npz --at T … [--integrator NAME …] --out FILE.png|.svg|.pdf

A scene is simulated first (with its own settings, or once per ``--integrator`` given, side by side: the
exact racket beside the lecture's Euler is ``--integrator exact euler``); a FILE.npz is drawn with the shapes of
the scene its meta names. ω (red) and L (blue) arrows and a trail of the centre of mass are drawn by default;
the time is on screen. Frames are sampled every X/N s of simulated time (default: a clip of about 10 s).
Each run is a square panel of 336 px (4.2 in at 80 dpi): ``--size`` sets its side in pixels (the text keeps
its size, so a larger panel has more room), ``--dpi`` scales the whole picture, text included.
"""

from __future__ import annotations

import os
import sys

from ..errors import UserError


# The side of a panel, px: below 64 the labels cover the bodies; above 4096 one frame of one panel is 67 MB of
# RGBA, and a GIF holds all its frames in memory until it is written. (An MP4's odd side is made even by
# matplotlib's writer, as H.264 needs.)
MIN_PANEL, MAX_PANEL = 64, 4096


def register(sub):
    a = sub.add_parser("animate", help="a 3-D animation of a scene or trajectory (GIF, or MP4 with ffmpeg)")
    a.add_argument("input", metavar="SCENE|FILE.npz")
    a.add_argument("--compare", nargs="+", default=[], metavar="SCENE|FILE.npz", help="more runs, side by side")
    _common(a)
    a.add_argument("--out", metavar="FILE", default=None, help="FILE.gif or FILE.mp4 (default: SCENE.gif here)")
    a.add_argument("--fps", type=float, default=15.0, help="frames per second of video (default 15)")
    a.add_argument("--speed", type=float, default=None,
                   help="simulated seconds per second of video (default: a clip of about 10 s, at least 1)")
    a.add_argument("--size", type=int, default=None, metavar="PIXELS",
                   help="the side of each run's square panel in pixels (default: 4.2 in at --dpi, 336 px)")
    a.add_argument("--dpi", type=float, default=None,
                   help="pixels per inch: scales the picture, text and lines included (default 80)")
    a.add_argument("--no-trail", action="store_true", help="without the trail of the centre of mass")
    a.set_defaults(func=cmd_animate)

    s = sub.add_parser("snapshot", help="still frames: a strip of poses over time")
    s.add_argument("input", metavar="SCENE|FILE.npz")
    s.add_argument("--at", nargs="+", type=float, required=True, metavar="T", help="the times, s")
    _common(s)
    s.add_argument("--out", metavar="FILE", required=True, help="FILE.png, .svg or .pdf")
    s.set_defaults(func=cmd_snapshot)


def _common(parser):
    parser.add_argument("--integrator", nargs="+", default=None, metavar="NAME",
                        help="simulate the scene with each (side by side; default: the scene's own)")
    parser.add_argument("--engine", default="reference", help="reference (default), mujoco or pybullet")
    parser.add_argument("--dt", type=float, default=None, help="step, s (default: the scene's)")
    parser.add_argument("--no-arrows", action="store_true", help="without the ω and L arrows")


def _runs(items, args):
    """(trajectory, shapes, label) for each item: scenes simulated (per --integrator), files loaded."""
    import reference as rb

    from ..animation import run_of
    from ..builtin import resolve
    from ..engines import run

    runs = []
    for item in items:
        if item.endswith(".npz"):
            if not os.path.isfile(item):
                raise UserError(f"{item}: no such trajectory file")
            traj = rb.Trajectory.load(item)
            runs.append(run_of(traj))
            continue
        scene = resolve(item)
        for integrator in args.integrator or [None]:
            options = {"integrator": integrator} if integrator else {}
            print(f"  simulating {scene.name} ({args.engine}{' ' + integrator if integrator else ''})",
                  file=sys.stderr, flush=True)
            traj = run(scene, args.engine, dt=args.dt, **options)
            runs.append(run_of(traj, scene))
    return runs


def _writable(out, formats):
    from .common import check_writable

    if os.path.splitext(out)[1].lower() not in formats:
        raise UserError(f"--out {out}: the format is the extension, one of {', '.join(formats)}")
    check_writable(out)


def cmd_animate(args):
    from tqdm import tqdm

    from ..animation import DEFAULT_DPI, PANEL_INCHES, AnimationError, animate, default_speed

    out = args.out or f"{os.path.splitext(os.path.basename(args.input))[0]}.gif"
    _writable(out, (".gif", ".mp4"))
    if out.lower().endswith(".mp4"):
        from matplotlib import animation

        if not animation.FFMpegWriter.isAvailable():
            raise UserError("MP4 needs ffmpeg, which is not installed here: write a .gif instead (or install ffmpeg)")
    if not args.fps > 0 or (args.speed is not None and not args.speed > 0):
        raise UserError("--fps and --speed must be > 0")
    dpi = DEFAULT_DPI if args.dpi is None else args.dpi
    if not 0 < dpi < float("inf"):
        raise UserError(f"--dpi must be a number > 0, got {args.dpi}")
    panel = args.size if args.size is not None else int(PANEL_INCHES * dpi)
    if not MIN_PANEL <= panel <= MAX_PANEL:
        given = f"--size {args.size}" if args.size is not None else f"--dpi {args.dpi:g} (a panel of {panel} px)"
        raise UserError(f"{given}: a panel is {MIN_PANEL} to {MAX_PANEL} pixels wide")
    runs = _runs([args.input, *args.compare], args)
    speed = args.speed or default_speed(runs[0][0].t[-1] - runs[0][0].t[0])
    bar = tqdm(total=None, desc="rendering", unit="frame", file=sys.stderr, leave=False)

    def progress(done, total):
        bar.total = total
        bar.update(done - bar.n)

    try:
        frames = animate(runs, out, fps=args.fps, speed=speed, arrows=not args.no_arrows, trail=not args.no_trail,
                         progress=progress, dpi=dpi, size=args.size)
    except AnimationError as err:
        raise UserError(str(err)) from None
    finally:
        bar.close()
    print(f"wrote {out}: {frames} frames at {args.fps:g} fps, {speed:g} s of motion per second", file=sys.stderr)
    return 0


def cmd_snapshot(args):
    from ..animation import AnimationError, snapshot

    _writable(args.out, (".png", ".svg", ".pdf"))
    runs = _runs([args.input], args)
    try:
        snapshot(runs, args.at, args.out, arrows=not args.no_arrows)
    except AnimationError as err:
        raise UserError(str(err)) from None
    print(f"wrote {args.out}", file=sys.stderr)
    return 0
