"""The translation between the reference and an engine that both adapters share, in one place (the rules
are in the docstring of ``validation.engines``): principal frames, the initial engine frames and the way
back to our State, the explanation's body and effect lines, and opening an engine's module.

The adapters import this module, never the package's ``__init__`` (which imports the adapters).
"""

from __future__ import annotations

import importlib

import numpy as np

from ..errors import EngineError

__all__ = ["principal_frames", "engine_initial_frames", "state_from_engine", "effect_lines", "body_lines",
           "open_engine", "check_options"]


def principal_frames(model):
    """The principal frame of every body's J0: moments I (N, 3), kg m², and axes V (N, 3, 3) with det V = +1.

    J0 = V diag(I) Vᵀ; the columns of V are the principal axes in body coordinates. Static bodies get
    I = 0 and V = identity.
    """
    n = model.n
    I = np.zeros((n, 3))
    V = np.repeat(np.eye(3)[None], n, axis=0)
    for i in np.flatnonzero(model.dynamic):
        J0 = 0.5 * (model.J0[i] + model.J0[i].T)
        moments, axes = np.linalg.eigh(J0)
        if np.linalg.det(axes) < 0:
            axes[:, 2] = -axes[:, 2]  # a rotation, not a reflection
        I[i], V[i] = moments, axes
    return I, V


def engine_initial_frames(model, state0):
    """What an engine body starts with: Q = R V (principal frame → world), v, ω (world) per body.

    Returns (I (N, 3), V (N, 3, 3), Q (N, 3, 3), v (N, 3), omega (N, 3)).
    """
    I, V = principal_frames(model)
    Q = state0.R @ V  # principal frame → world
    return I, V, Q, state0.v(model), state0.omega(model)


def state_from_engine(model, state0, I, V, x, Q, v, omega):
    """Our State from an engine's principal-frame pose and velocities (dynamic bodies; statics from state0).

    x, v, omega : (N, 3) world;  Q : (N, 3, 3) principal frame → world.
        R = Q Vᵀ,   p = m v,   L = Q diag(I) Qᵀ ω
    """
    dyn = model.dynamic
    m = np.where(dyn, model.m, 0.0)
    Lbody = I * np.einsum("nji,nj->ni", Q, omega)  # diag(I) Qᵀ ω: L in the principal frame
    return state0.replace(
        x=np.where(dyn[:, None], x, state0.x),
        R=np.where(dyn[:, None, None], Q @ np.swapaxes(V, -1, -2), state0.R),
        p=np.where(dyn[:, None], m[:, None] * v, 0.0),
        L=np.where(dyn[:, None], np.einsum("nij,nj->ni", Q, Lbody), 0.0),
    )


def effect_lines(scene, gravity_line, damping_line):
    """The effects part of an explanation, shared by the adapters."""
    lines = []
    if "gravity" in scene.effects:
        lines.append(f"  gravity: {gravity_line} = {np.asarray(scene.gravity).tolist()} m/s²")
    else:
        lines.append(f"  gravity: not declared -> {gravity_line} = [0, 0, 0]")
    if "damping" in scene.effects:
        d = scene.damping
        lines.append(f"  damping (f = -{d.linear:g} p, tau = -{d.angular:g} L): {damping_line}")
    else:
        lines.append("  damping: not declared -> the engine's own damping is set to 0")
    return lines


def body_lines(scene, model, geoms):
    """The bodies part of an explanation: mass, principal moments and frame, shape as the engine's geom.

    geoms : the engine's geom for each shape, e.g. {"box": "type=box", "plane": "type=plane", ...}
    """
    I, V = principal_frames(model)
    contact = "contact" in scene.effects
    lines = []
    for i, b in enumerate(scene.bodies):
        dim = (f"half extents {np.round(np.asarray(b.size) / 2, 6).tolist()} m" if b.shape == "box"
               else f"radius {b.radius:g} m" if b.shape == "sphere"
               else f"normal {np.round(b.normal, 6).tolist()}" if b.shape == "plane"
               else f"{len(b.vertices)} hull vertices (about the COM)")
        geom = f"{b.shape} {dim} as {geoms[b.shape]}"
        if b.static:
            lines.append(f"  body {b.name!r}: static {geom} of fixed geometry, recorded at its fixed pose" if contact
                         else f"  body {b.name!r}: static {b.shape} -> not created (free flight: nothing touches "
                              "it); recorded at its fixed pose")
            continue
        diagonal = np.allclose(V[i], np.eye(3))
        frame = "principal axes = body axes" if diagonal else \
            f"principal axes (columns of V) = {np.round(V[i], 6).tolist()}"
        lines.append(f"  body {b.name!r}: mass {model.m[i]:g} kg, principal moments {np.round(I[i], 9).tolist()} kg m², "
                     f"{frame}; {geom}, " + ("collides" if contact else "collisions off"))
    return lines


def open_engine(engine, options, allowed):
    """Check the adapter's options, then import the engine's Python module (EngineError if it is missing)."""
    check_options(engine, options, allowed)
    try:
        return importlib.import_module(engine)
    except ImportError as err:
        raise EngineError(f"{engine} is not installed ({err})") from None


def check_options(engine, options, allowed):
    """EngineError for an option the engine does not take."""
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise EngineError(f"{engine}: unknown option(s) {unknown}; allowed: {', '.join(allowed) or 'none'}")
