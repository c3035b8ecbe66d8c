"""rigid animate and rigid snapshot: files of the requested size and frame count, poses as the trajectory
says, bad requests in one line."""

import numpy as np
import pytest
from PIL import Image

import reference as rb
from validation.animation import _Drawing, frame_times, pose_at, shapes_of, world_faces
from validation.builtin import resolve, scene_names
from validation.cli import main
from validation.plots import plt


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def racket():
    scene = resolve("tennis-racket")
    return scene, rb.simulate(scene.replace(duration=3.0), integrator="exact")


def test_the_drawn_box_is_at_the_trajectorys_pose(racket):
    """At a sample time the drawn faces are x + R r̄ of the box's corners r̄ = (±a, ±b, ±c)/2, face by face."""
    scene, traj = racket
    shapes = shapes_of(traj, scene)
    fig = plt.figure()
    drawing = _Drawing(fig.add_subplot(projection="3d"), traj, shapes, "exact")
    k = 150  # t = 1.5 s, during the flip
    drawing.draw(traj.t[k])
    corners = np.unique(np.concatenate(drawing.drawn[0]).round(12), axis=0)
    a, b, c = np.asarray(shapes[0]["size"]) / 2
    expected = traj.x[k, 0] + np.array([[i * a, j * b, m * c] for i in (-1, 1) for j in (-1, 1)
                                         for m in (-1, 1)]) @ traj.R[k, 0].T
    np.testing.assert_allclose(np.sort(corners, axis=0), np.sort(expected.round(12), axis=0), atol=1e-12)
    assert len(drawing.drawn[0]) == 6 and all(len(f) == 4 for f in drawing.drawn[0])
    plt.close(fig)


def test_between_samples_the_pose_is_interpolated(racket):
    _, traj = racket
    x, R = pose_at(traj, 0, 0.5 * (traj.t[10] + traj.t[11]))
    np.testing.assert_allclose(x, 0.5 * (traj.x[10, 0] + traj.x[11, 0]))
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-12)
    from reference.algebra import rotation_angle_between

    half = rotation_angle_between(R, traj.R[10, 0])
    assert half == pytest.approx(0.5 * rotation_angle_between(traj.R[11, 0], traj.R[10, 0]), rel=1e-6)


def test_frames_every_speed_over_fps_seconds():
    t = np.linspace(0.0, 20.0, 2001)
    np.testing.assert_allclose(frame_times(t, fps=10, speed=2.0), np.arange(101) * 0.2, atol=1e-12)


def test_animate_writes_the_frames_asked_for(capsys, tmp_path):
    out = tmp_path / "racket.gif"
    code, _, err = run(capsys, "animate", "tennis-racket", "--out", str(out), "--fps", "5", "--speed", "4")
    assert code == 0 and "26 frames" in err  # 20 s every 0.8 s: 25 intervals
    gif = Image.open(out)
    assert gif.format == "GIF" and gif.n_frames == 26 and gif.size == (336, 336)


def test_animate_takes_the_panel_size_in_pixels_or_a_dpi(capsys, tmp_path):
    """--size is the side of each run's square panel in pixels (two runs side by side: twice as wide, even
    where size / dpi is not exact in binary, as 113 px at 100 dpi); --dpi scales the default 4.2 in panel."""
    cases = [(("--size", "200"), (200, 200)), (("--size", "113", "--dpi", "100"), (113, 113)),
             (("--dpi", "40"), (int(4.2 * 40), int(4.2 * 40))),
             (("--size", "150", "--integrator", "exact", "euler"), (300, 150))]
    for k, (options, size) in enumerate(cases):
        out = tmp_path / f"clip{k}.gif"
        code, _, err = run(capsys, "animate", "spinning-projectile", "--out", str(out), "--fps", "1", "--speed", "2",
                           *options)
        assert code == 0, err
        assert Image.open(out).size == size, options


def test_compare_puts_runs_side_by_side(capsys, tmp_path):
    out = tmp_path / "two.gif"
    code, _, _ = run(capsys, "animate", "spinning-projectile", "--integrator", "exact", "euler", "--out", str(out),
                     "--fps", "2", "--speed", "1")
    gif = Image.open(out)
    assert code == 0 and gif.size == (672, 336) and gif.n_frames == 5


def test_snapshot_is_a_strip_of_the_times_asked_for(capsys, tmp_path):
    out = tmp_path / "strip.png"
    code, _, _ = run(capsys, "snapshot", "tennis-racket", "--at", "0", "1.5", "2", "2.5", "--out", str(out))
    image = Image.open(out)
    assert code == 0 and image.format == "PNG" and image.size == (int(2.8 * 4 * 120), int(3.4 * 120))


@pytest.mark.parametrize("argv, message", [
    (("animate", "tennis-racket", "--out", "r.avi"), "one of .gif, .mp4"),
    (("snapshot", "tennis-racket", "--at", "99", "--out", "s.png"), "outside the run"),
    (("animate", "absent.npz"), "no such trajectory file"),
    (("animate", "tennis-racket", "--fps", "0"), "must be > 0"),
    (("animate", "tennis-racket", "--size", "10"), "--size 10: a panel is"),
    (("animate", "tennis-racket", "--dpi", "0"), "--dpi must be a number > 0"),
])
def test_a_bad_request_is_one_line(capsys, tmp_path, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, *argv)
    assert code == 2 and message in err.splitlines()[-1]
    assert not [p for p in tmp_path.iterdir() if p.suffix in (".gif", ".png", ".avi")]


def test_mp4_without_ffmpeg_says_so(capsys, tmp_path, monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.FFMpegWriter, "isAvailable", classmethod(lambda cls: False))
    code, _, err = run(capsys, "animate", "tennis-racket", "--out", str(tmp_path / "r.mp4"))
    assert code == 2 and "needs ffmpeg" in err


@pytest.mark.slow
@pytest.mark.timeout(1800)
@pytest.mark.parametrize("name", scene_names())
def test_every_builtin_scene_animates_and_snapshots(capsys, tmp_path, name):
    gif, png = tmp_path / f"{name}.gif", tmp_path / f"{name}.png"
    duration = resolve(name).duration
    code, _, err = run(capsys, "animate", name, "--out", str(gif), "--fps", "2", "--speed", str(duration))  # 0, T/2, T
    assert code == 0 and Image.open(gif).n_frames == 3
    code, _, _ = run(capsys, "snapshot", name, "--at", "0", str(duration), "--out", str(png))
    assert code == 0 and Image.open(png).size == (int(2.8 * 2 * 120), int(3.4 * 120))


def test_arrows_for_a_spinning_body_and_none_for_bodies_at_rest():
    """ω and L as unit arrows show where they mean something: a resting stack's ω is round-off (1e-15 rad/s),
    whose direction is noise, so its boxes get no arrows (ARROW_REST_SPEED)."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    from validation.animation import ARROW_REST_SPEED, _Drawing, shapes_of

    counts = {}
    for name in ("tennis-racket", "box-stack"):
        scene = resolve(name)
        traj = rb.simulate(scene, duration=0.1)
        fig = plt.figure()
        ax = fig.add_subplot(projection="3d")
        _Drawing(ax, traj, shapes_of(traj, scene), name).draw(0.1)
        counts[name] = sum(isinstance(c, Line3DCollection) for c in ax.collections)
        plt.close(fig)
        if name == "box-stack":  # round-off, not an exact zero: the threshold is what hides the arrows
            rim = np.linalg.norm(traj.omega()[-1, :3], axis=-1) * 0.3
            assert np.all(rim > 0) and np.all(rim < ARROW_REST_SPEED)
    assert counts == {"tennis-racket": 2, "box-stack": 0}


def _label_overflow(fig):
    """The largest distance, px, by which an axis label (x, y or z) of a 3-D panel reaches outside that panel
    (under its neighbour, or off the figure), as drawn."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    worst = 0.0
    for ax in fig.axes:
        box = ax.bbox
        for label in (ax.xaxis.label, ax.yaxis.label, ax.zaxis.label):
            e = label.get_window_extent(renderer)
            worst = max(worst, box.x0 - e.x0, e.x1 - box.x1, box.y0 - e.y0, e.y1 - box.y1)
    return worst


def test_snapshot_and_animation_labels_are_inside_their_panels(racket):
    """Every axis label lies inside its own panel (constrained layout keeps the panels apart and inside the
    figure, but not the labels that matplotlib puts outside a 3-D box), and the saved strip has nothing on its
    outermost pixels: no label is cut at the edge. Checked on one panel, a strip of four, and an animation's
    frame (matplotlib's default 3-D box puts the rightmost z label 20 px past its panel)."""
    import io

    from validation.animation import PANEL_INCHES, SNAPSHOT_DPI, run_of, snapshot_figure

    scene, traj = racket
    for times in ([0.0], [0.0, 1.5, 2.0, 2.5]):
        fig = snapshot_figure([run_of(traj, scene)], times)
        assert _label_overflow(fig) <= 0.0, times
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=SNAPSHOT_DPI)
        plt.close(fig)
        pixels = np.asarray(Image.open(buffer).convert("L"))
        border = np.concatenate([pixels[:2].ravel(), pixels[-2:].ravel(), pixels[:, :2].ravel(),
                                 pixels[:, -2:].ravel()])
        assert border.min() == 255, times  # white: nothing drawn reaches the picture's edge
    fig = plt.figure(figsize=(PANEL_INCHES, PANEL_INCHES))
    _Drawing(fig.add_subplot(projection="3d"), traj, shapes_of(traj, scene), "exact").draw(1.5)
    assert _label_overflow(fig) <= 0.0
    plt.close(fig)
