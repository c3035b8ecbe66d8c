"""The bodies drawn in 3-D with their true shapes and orientations: still frames and animations.

    world_faces(shape, x, R)            the faces of a body at pose (x, R), world frame: [(k, 3) polygon, …]
    frame_times(t, fps, speed)          the times of the frames: every speed/fps seconds of simulated time
    pose_at(traj, i, time)              x and R of body i at ``time`` (x linear, R by slerp between samples)
    run_of(traj, scene=None)            the (trajectory, shapes, label) a picture draws
    snapshot_figure(runs, times)        a strip of poses over time (a row per run): a matplotlib Figure
    snapshot(runs, times, path)         the same, written to PNG/SVG/PDF
    animate(runs, path, fps, speed, …)  a GIF (Pillow) or an MP4 (ffmpeg), runs side by side

A run is (trajectory, shapes, label): shapes as ``Model.shapes`` (dicts with "shape" and its size). Boxes and
convex bodies are drawn face by face from their polytope (``reference.collision.shapes``), spheres as a
surface with three great circles fixed in the body (so that the spin shows), planes as a square patch.
Optional: the ω (red) and L (blue) arrows, and a trail of the centre of mass.
"""

from __future__ import annotations

import numpy as np

from .plots import plt

__all__ = ["world_faces", "frame_times", "pose_at", "snapshot", "snapshot_figure", "animate", "default_speed",
           "AnimationError", "shapes_of", "run_of"]


# A body whose rim moves slower than this (|ω| times its reach) is at rest: its ω and L arrows, whose directions
# are then round-off (1e-15 rad/s in a resting stack), are not drawn.
ARROW_REST_SPEED = 1e-9  # m/s
# The 3-D box fills this fraction of its panel (matplotlib's own: 0.9 is not stored, 1 fills it): matplotlib
# sets the axis labels outside the box, and at 0.8 the z label of a square panel already reaches 4 px past the
# panel's edge, under the next panel or off the figure (measured on the tennis racket, 1 and 4 panels and the
# animation's frame); at 0.75 every label is inside its own panel (tests/test_animation.py checks it).
ZOOM = 0.75
PANEL_INCHES = 4.2  # the side of one panel of an animation at the default size
DEFAULT_DPI = 80  # pixels per inch of an animation: a panel of 336 px
SNAPSHOT_DPI = 120  # pixels per inch of a snapshot strip (a panel is 2.8 × 3.0 in)


class AnimationError(ValueError):
    """A request the animation cannot answer (an unknown format, no ffmpeg for MP4, a shape it cannot draw)."""


def _polytope(shape):
    from reference.collision.shapes import box, polytope_from_points

    if shape["shape"] == "box":
        return box(np.asarray(shape["size"], dtype=float))
    return polytope_from_points(np.asarray(shape["vertices"], dtype=float))


def world_faces(shape, x, R):
    """The faces of a box or convex body at pose (x, R): world vertices x + R r̄ of each face, in order."""
    poly = _polytope(shape)
    world = np.asarray(x) + poly.vertices @ np.asarray(R).T
    return [world[list(face)] for face in poly.faces]


def _sphere_circles(radius, x, R, n=48):
    """Three great circles fixed in the body frame (in its xy, yz and zx planes), world frame."""
    s = np.linspace(0.0, 2 * np.pi, n)
    c, d, z = np.cos(s), np.sin(s), np.zeros(n)
    circles = [np.stack(p, axis=1) for p in ((c, d, z), (z, c, d), (d, z, c))]
    return [np.asarray(x) + radius * circle @ np.asarray(R).T for circle in circles]


def frame_times(t, fps, speed):
    """Times of the frames from t[0] to t[-1]: one every speed/fps s of simulated time."""
    if not (fps > 0 and speed > 0):
        raise AnimationError(f"fps and speed must be > 0, got fps = {fps:g}, speed = {speed:g}")
    step = speed / fps
    count = int(np.floor((t[-1] - t[0]) / step * (1 + 1e-12))) + 1
    return t[0] + step * np.arange(count)


def pose_at(traj, i, time):
    """x (linear) and R (spherical linear, between the samples around ``time``) of body i."""
    from scipy.spatial.transform import Rotation, Slerp

    k = int(np.clip(np.searchsorted(traj.t, time, side="right") - 1, 0, len(traj.t) - 1))
    if k == len(traj.t) - 1 or traj.t[k] == time:
        return traj.x[k, i], traj.R[k, i]
    t0, t1 = traj.t[k], traj.t[k + 1]
    f = (time - t0) / (t1 - t0)
    from reference.algebra import orthonormalize

    ends = Rotation.from_matrix(orthonormalize(traj.R[k : k + 2, i]))
    return (1 - f) * traj.x[k, i] + f * traj.x[k + 1, i], Slerp([t0, t1], ends)([time]).as_matrix()[0]


def shapes_of(traj, scene=None):
    """The shapes of a trajectory's bodies: from the scene, or from the scene its meta names."""
    from .builtin import scene_of

    if scene is None:
        try:
            scene = scene_of(traj)
        except Exception:  # noqa: BLE001
            raise AnimationError(f"the trajectory's scene ({traj.meta.get('source') or 'not recorded'}) cannot be "
                                 "found, so its bodies' shapes are unknown: draw the scene itself") from None
    return list(scene.model().shapes)


def run_of(traj, scene=None, label=None):
    """(trajectory, shapes, label): one run as ``snapshot`` and ``animate`` take it; the shapes from ``scene``
    (default: the scene the trajectory's meta names), the label from its meta (engine, integrator, dt)."""
    from .pictures import legend_label

    return traj, shapes_of(traj, scene), label if label is not None else legend_label(traj)


class _Drawing:
    """One 3-D axes showing the bodies of one run; ``draw(time)`` puts them at their poses then."""

    def __init__(self, ax, traj, shapes, label, arrows=True, trail=True):
        self.ax, self.traj, self.shapes, self.label = ax, traj, shapes, label
        self.arrows, self.trail = arrows, trail
        moving = [i for i, s in enumerate(shapes) if s["shape"] != "plane"]
        points = traj.x[:, moving].reshape(-1, 3)
        self.reach = [_reach(s) for s in shapes]  # bounding radius, m (a polytope is built to find it)
        reach = max((self.reach[i] for i in moving), default=1.0)
        lo, hi = points.min(axis=0) - reach, points.max(axis=0) + reach
        centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
        self.limits = [(c - half, c + half) for c in centre]
        self.half = half
        self.omega = traj.omega() if traj.J0 is not None else None

    def draw(self, time):
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        ax = self.ax
        ax.cla()
        self.drawn = {}  # body index -> the world polygons (faces, or a sphere's circles) drawn at ``time``
        for i, shape in enumerate(self.shapes):
            x, R = pose_at(self.traj, i, time)
            kind = shape["shape"]
            if kind in ("box", "convex"):
                self.drawn[i] = world_faces(shape, x, R)
                ax.add_collection3d(Poly3DCollection(self.drawn[i], facecolor=f"C{i % 10}", alpha=0.55,
                                                     edgecolor="k", linewidth=0.6))
            elif kind == "sphere":
                self.drawn[i] = _sphere_circles(shape["radius"], x, R)
                for k, circle in enumerate(self.drawn[i]):
                    ax.plot(*circle.T, color=("C3", "C2", "C0")[k], lw=1.0)
            elif kind == "plane":
                ax.add_collection3d(Poly3DCollection([self._plane_patch(x, shape["normal"])], facecolor="0.8",
                                                     alpha=0.35, edgecolor="0.5"))
            if kind == "plane":
                continue
            if self.trail:
                seen = self.traj.t <= time
                ax.plot(*self.traj.x[seen, i].T, color=f"C{i % 10}", lw=0.8, alpha=0.7)
            if self.arrows and self.omega is not None:  # unit arrows out of the body: ω red, L blue
                k = int(np.clip(np.searchsorted(self.traj.t, time), 0, len(self.traj.t) - 1))
                length = 1.6 * self.reach[i]
                if np.linalg.norm(self.omega[k, i]) * self.reach[i] < ARROW_REST_SPEED:
                    continue  # at rest: the directions of ω and L are round-off
                for vector, colour in ((self.omega[k, i], "r"), (self.traj.L[k, i], "b")):
                    size = np.linalg.norm(vector)
                    if size > 0:
                        ax.quiver(*x, *(length * vector / size), color=colour, lw=2.0, arrow_length_ratio=0.15)
        for setter, (a, b) in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), self.limits):
            setter(a, b)
        ax.set_box_aspect((1, 1, 1), zoom=ZOOM)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(f"{self.label}\nt = {time:.2f} s", fontsize=9)

    def _plane_patch(self, point, normal):
        n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
        u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        centre = np.array([np.mean(lim) for lim in self.limits])
        centre = centre - n * ((centre - point) @ n)  # onto the plane
        h = self.half
        return np.array([centre + h * (a * u + b * v) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))])


def _reach(shape):
    if shape["shape"] == "sphere":
        return float(shape["radius"])
    if shape["shape"] in ("box", "convex"):
        return float(_polytope(shape).bounding_radius)
    return 0.0


def snapshot_figure(runs, times, arrows=True):
    """A strip of poses: one panel per time, a row per run (a matplotlib Figure)."""
    times = list(times)
    for traj, _, _ in runs:
        for time in times:
            if not traj.t[0] <= time <= traj.t[-1]:
                raise AnimationError(f"--at {time:g} s is outside the run ({traj.t[0]:g} … {traj.t[-1]:g} s)")
    fig = plt.figure(figsize=(2.8 * len(times), 3.0 * len(runs) + 0.4), constrained_layout=True)
    for r, (traj, shapes, label) in enumerate(runs):
        for c, time in enumerate(times):
            ax = fig.add_subplot(len(runs), len(times), r * len(times) + c + 1, projection="3d")
            _Drawing(ax, traj, shapes, label, arrows=arrows, trail=False).draw(time)
    return fig


def snapshot(runs, times, path, arrows=True):
    """``snapshot_figure`` written whole to ``path`` (the format from its extension)."""
    from .files import save_figure

    save_figure(snapshot_figure(runs, times, arrows=arrows), str(path), dpi=SNAPSHOT_DPI)


def inches_for(pixels, dpi):
    """The length in inches that is ``pixels`` at ``dpi``: the smallest that makes the canvas exactly that
    many pixels (matplotlib truncates inches × dpi to whole pixels, so pixels / dpi can come out one short)."""
    inches = pixels / dpi
    while int(inches * dpi) < pixels:
        inches = float(np.nextafter(inches, np.inf))
    return inches


def animate(runs, path, fps=20, speed=1.0, arrows=True, trail=True, progress=None, dpi=DEFAULT_DPI, size=None):
    """Render the runs side by side at ``fps`` frames per second of video, ``speed`` seconds of simulated
    time per second of video; GIF through Pillow, MP4 through ffmpeg. Returns the number of frames.

    dpi  : pixels per inch; with the default size a panel is PANEL_INCHES × dpi pixels square, and a larger
           dpi scales the whole picture (text and lines with it)
    size : the side of each panel in pixels (None: PANEL_INCHES × dpi); the text keeps its size in pixels
           at a given dpi, so a larger panel has more room around the same labels
    """
    import os
    import tempfile

    from matplotlib import animation

    path = str(path)
    suffix = os.path.splitext(path)[1].lower()
    if suffix == ".gif":
        writer = animation.PillowWriter(fps=fps)
    elif suffix == ".mp4":
        if not animation.FFMpegWriter.isAvailable():
            raise AnimationError("MP4 needs ffmpeg, which is not installed here: write a .gif instead "
                                 "(or install ffmpeg)")
        writer = animation.FFMpegWriter(fps=fps)
    else:
        raise AnimationError(f"{path}: the format is the extension, .gif or .mp4")
    times = frame_times(runs[0][0].t, fps, speed)
    if size is None:
        fig = plt.figure(figsize=(PANEL_INCHES * len(runs), PANEL_INCHES))
    else:  # runs side by side, each panel size × size pixels
        fig = plt.figure(figsize=(inches_for(size * len(runs), dpi), inches_for(size, dpi)))
    drawings = [_Drawing(fig.add_subplot(1, len(runs), k + 1, projection="3d"), traj, shapes, label, arrows, trail)
                for k, (traj, shapes, label) in enumerate(runs)]
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp" + suffix)
    os.close(fd)
    try:
        with writer.saving(fig, tmp, dpi=dpi):
            for k, time in enumerate(times):
                for drawing in drawings:
                    drawing.draw(min(time, drawing.traj.t[-1]))
                writer.grab_frame()
                if progress is not None:
                    progress(k + 1, len(times))
        os.chmod(tmp, 0o644)  # mkstemp makes it private
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
        plt.close(fig)
    return len(times)


def default_speed(duration, seconds=10.0):
    """Simulated seconds per second of video so that the clip lasts about ``seconds`` (never slower than 1)."""
    return max(1.0, duration / seconds)
