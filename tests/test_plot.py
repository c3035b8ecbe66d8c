"""rigid plot: the figure of any trajectory, from any engine, with labels from the trajectory's meta."""

import numpy as np
import pytest

import reference as rb
from validation.builtin import resolve
from validation.cli import main
from validation.pictures import QUANTITIES, legend_label, plot_trajectories


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _png_size(path):
    data = open(path, "rb").read(32)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


@pytest.fixture(scope="module")
def ball():
    scene = resolve("bouncing-ball-05")
    return scene, rb.simulate(scene, integrator="exact")


def test_every_quantity_is_a_labelled_panel_with_the_trajectorys_values(ball):
    scene, traj = ball
    fig = plot_trajectories([(traj, list(scene.gravity))], list(QUANTITIES))
    axes = fig.axes
    assert len(axes) == len(QUANTITIES)
    for ax, q in zip(axes, QUANTITIES.values()):
        assert ax.get_ylabel().startswith(q.label) and (not q.unit or f"[{q.unit}]" in ax.get_ylabel())
    i = traj.names.index("ball")
    height = [ln for ln in axes[list(QUANTITIES).index("height")].get_lines() if ln.get_marker() != "|"][0]
    np.testing.assert_array_equal(height.get_ydata(), traj.x[:, i, 2])  # gravity along −z: height is z
    energy = axes[list(QUANTITIES).index("energy")].get_lines()
    T = traj.kinetic_energy()[:, i]
    np.testing.assert_allclose(energy[0].get_ydata(), T)
    np.testing.assert_allclose(energy[2].get_ydata(), T + traj.m[i] * 9.81 * traj.x[:, i, 2])


def test_contact_events_are_marks_on_the_time_axis(ball):
    scene, traj = ball
    fig = plot_trajectories([(traj, list(scene.gravity))], ["height"])
    marks = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() == "|"]
    assert len(marks) == 1 and sorted(marks[0].get_xdata()) == sorted({e.time for e in traj.events})


def test_one_command_overlays_mujoco_pybullet_and_the_reference(capsys, tmp_path):
    out = tmp_path / "racket.png"
    code, _, err = run(capsys, "plot", "spinning-projectile", "--engine", "reference", "mujoco", "pybullet",
                       "--show", "omega", "energy-error", "--out", str(out))
    assert code == 0 and f"wrote {out}" in err
    width, height = _png_size(out)
    assert width > 1000 and height > 800  # 9 in wide at 150 dpi: readable at slide size


def test_the_legend_says_which_engine_and_its_settings():
    scene = resolve("spinning-projectile")
    from validation.engines import run as run_engine

    runs = [(run_engine(scene, e), list(scene.gravity)) for e in ("reference", "mujoco", "pybullet")]
    fig = plot_trajectories(runs, ["speed"])
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert texts == [legend_label(t) for t, _ in runs]
    assert texts[0].startswith("reference ") and texts[1].startswith("mujoco ") and texts[2].startswith("pybullet ")
    assert all(f"dt = {scene.dt:g} s" in t for t in texts)


@pytest.mark.parametrize("suffix, magic", [(".svg", b"<?xml"), (".pdf", b"%PDF")])
def test_vector_formats_from_the_extension(capsys, tmp_path, suffix, magic):
    path = tmp_path / f"ball{suffix}"
    code, _, _ = run(capsys, "plot", "bouncing-ball-05", "--show", "height", "--out", str(path))
    assert code == 0 and path.read_bytes()[: len(magic)] == magic


def test_a_trajectory_file_is_plotted_with_its_scenes_gravity(capsys, tmp_path):
    npz, png = tmp_path / "ball.npz", tmp_path / "ball.png"
    assert run(capsys, "simulate", "bouncing-ball-05", "--integrator", "exact", "--out", str(npz))[0] == 0
    code, _, err = run(capsys, "plot", str(npz), "--show", "energy", "--out", str(png))
    assert code == 0 and png.exists()


@pytest.mark.parametrize("argv, message", [
    (("bouncing-ball-05", "--show", "spin"), "unknown quantity spin"),
    (("absent.npz",), "no such trajectory file"),
    (("bouncing-ball-05", "--out", "ball.gif"), "one of .png, .svg, .pdf"),
    (("bouncing-ball-05", "--out", "/proc/nope/ball.png"), "cannot write"),
    (("bouncing-ball-05", "--body", "nobody", "--show", "height"), "no body 'nobody'"),
])
def test_a_bad_request_is_one_line(capsys, tmp_path, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "plot", *argv)
    assert code == 2 and message in err and len(err.strip().splitlines()) <= 2  # (a progress line, then the error)
    assert not list(tmp_path.glob("*.png"))


@pytest.mark.parametrize("quantity", [q for q, spec in QUANTITIES.items() if spec.needs == "inertia"])
def test_a_trajectory_without_the_quantity_is_one_line(capsys, tmp_path, quantity):
    """A contract .npz need only hold t, x, R, p, L, names and meta (DESIGN.md): without m and J0 there is no ω,
    energy or speed, and the plot says so instead of drawing something else."""
    full, bare, png = tmp_path / "ball.npz", tmp_path / "bare.npz", tmp_path / "bare.png"
    assert run(capsys, "simulate", "bouncing-ball-05", "--integrator", "exact", "--out", str(full))[0] == 0
    with np.load(full) as data:
        np.savez(bare, **{k: data[k] for k in ("t", "x", "R", "p", "L", "names", "meta")})
    code, _, err = run(capsys, "plot", str(bare), "--show", "height", quantity, "--out", str(png))
    assert code == 2 and f"{quantity} needs the masses and inertias" in err and len(err.strip().splitlines()) == 1
    assert not png.exists()
    assert run(capsys, "plot", str(bare), "--show", "height", "--out", str(png))[0] == 0  # what it does hold
