"""``rigid plot``: the quantities people look at, over time, for one or several trajectories from any engine.

    rigid plot SCENE|FILE.npz [SCENE|FILE.npz …] --show QUANTITY … [--engine NAME …] [--integrator NAME]
               [--dt DT] [--body NAME] [--out FILE.png|.svg|.pdf]

A scene (a built-in name or a TOML file) is simulated first, with its own settings, once per ``--engine``
(default: the reference); a FILE.npz is a trajectory written by ``rigid simulate --out``. Every run is one
line (or group of lines) per panel, the legend from the trajectory's own meta (engine, integrator, dt).
Quantities: omega, L, energy, energy-error, orthonormality, height, position, speed, and events (the contact
events as marks on the time axis, shown by default when a run has them).
"""

from __future__ import annotations

import os
import sys

from ..errors import UserError
from .common import check_writable

FORMATS = (".png", ".svg", ".pdf")
GRAVITY_UNKNOWN = object()  # a trajectory file's scene had gravity, and the scene cannot be found


def register(sub):
    from ..pictures import QUANTITIES

    p = sub.add_parser("plot", help="plot ω, L, energy, ‖RᵀR − I‖, height … of scenes or trajectory files, overlaid")
    p.add_argument("inputs", nargs="+", metavar="SCENE|FILE.npz")
    p.add_argument("--show", nargs="+", metavar="QUANTITY", default=["energy-error"],
                   help=f"one panel each: {', '.join(QUANTITIES)}, events (default: energy-error)")
    p.add_argument("--engine", nargs="+", default=["reference"], metavar="NAME",
                   help="simulate each scene in these (reference, mujoco, pybullet; default: reference)")
    p.add_argument("--integrator", default=None, help="the reference's integrator (default: the scene's)")
    p.add_argument("--dt", type=float, default=None, help="step, s (default: the scene's)")
    p.add_argument("--body", default=None, help="the body to show (default: the first that moves)")
    p.add_argument("--out", metavar="FILE", default=None,
                   help="the figure: .png, .svg or .pdf (default: SCENE-QUANTITIES.png here)")
    p.set_defaults(func=cmd_plot)


def _runs(args):
    """(trajectory, gravity) for every input: scenes simulated per engine, files loaded."""
    import reference as rb

    from ..builtin import resolve
    from ..engines import run
    from ..pictures import gravity_of

    runs = []
    for item in args.inputs:
        if item.endswith(".npz"):
            if not os.path.isfile(item):
                raise UserError(f"{item}: no such trajectory file")
            traj = rb.Trajectory.load(item)
            runs.append((traj, _gravity_from_meta(traj, item)))
            continue
        scene = resolve(item)
        for engine in args.engine:
            options = {}
            if engine == "reference" and args.integrator:
                options["integrator"] = args.integrator
            print(f"  simulating {scene.name} in {engine}", file=sys.stderr, flush=True)
            runs.append((run(scene, engine, dt=args.dt, **options), gravity_of(scene)))
    return runs


def _gravity_from_meta(traj, path):
    """The scene's gravity for a trajectory file: from the scene it names (built-in or a file that is still
    there), or None when the scene had no gravity; GRAVITY_UNKNOWN when it had gravity that cannot be found."""
    from ..builtin import scene_of
    from ..pictures import gravity_of

    if "gravity" not in traj.meta.get("effects", []):
        return None
    try:
        return gravity_of(scene_of(traj))
    except Exception:  # noqa: BLE001 — any failure to find it is the one error below
        return GRAVITY_UNKNOWN


def cmd_plot(args):
    from ..files import save_figure
    from ..pictures import QUANTITIES, PlotError, plot_trajectories

    unknown = [q for q in args.show if q not in QUANTITIES and q != "events"]
    if unknown:
        raise UserError(f"unknown quantity {', '.join(unknown)}; known: {', '.join(QUANTITIES)}, events")
    out = args.out or f"{os.path.splitext(os.path.basename(args.inputs[0]))[0]}-{'-'.join(args.show)}.png"
    if os.path.splitext(out)[1].lower() not in FORMATS:
        raise UserError(f"--out {out}: the format is the extension, one of {', '.join(FORMATS)}")
    check_writable(out)  # before minutes of simulation, not after
    runs = _runs(args)
    if any(g is GRAVITY_UNKNOWN for _, g in runs) and any(q in ("energy", "energy-error") for q in args.show):
        raise UserError("a trajectory file's scene had gravity, and its scene file is gone: its potential energy "
                        "cannot be computed (plot the scene itself, or leave out energy)")
    runs = [(t, None if g is GRAVITY_UNKNOWN else g) for t, g in runs]  # no potential energy then
    try:
        fig = plot_trajectories(runs, args.show, body=args.body)
    except PlotError as err:
        raise UserError(str(err)) from None
    save_figure(fig, out, dpi=150)
    print(f"wrote {out}", file=sys.stderr)
    return 0
