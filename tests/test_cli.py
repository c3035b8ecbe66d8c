"""The command line: bad input gives one line on stderr and a non-zero exit, never a traceback."""

import json
import subprocess
import sys

import numpy as np
import pytest

import reference as rb
from validation.cli import EXIT_BAD_INPUT, main

GOOD = """
name = "cli"
duration = 0.2
dt = 1e-2
effects = ["gravity"]
[[bodies]]
name = "box"
shape = "box"
size = [0.1, 0.2, 0.3]
mass = 1.0
angular_velocity = [0.0, 1.0, 2.0]
"""


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


BAD_SCENES = {
    "mass": GOOD.replace("mass = 1.0", "mass = -1.0"),
    "inertia": GOOD.replace("mass = 1.0", "mass = 1.0\ninertia = [1.0, 1.0, 3.0]"),
    "orientation": GOOD.replace("mass = 1.0", "mass = 1.0\norientation = [0.0, 0.0, 0.0, 0.0]"),
    "dt": GOOD.replace("dt = 1e-2", "dt = 0.0"),
    "velocity": GOOD.replace("mass = 1.0", "mass = 1.0\nvelocity = [nan, 0.0, 0.0]"),
    "masss": GOOD.replace("mass = 1.0", "mass = 1.0\nmasss = 2.0"),
    "effects": GOOD.replace('["gravity"]', '["gravity", "magnetism"]'),
}


@pytest.mark.parametrize("field", sorted(BAD_SCENES))
def test_bad_scene_exits_with_one_line_naming_the_field(tmp_path, capsys, field):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_SCENES[field])
    code, out, err = run(capsys, "simulate", str(path))
    assert code == EXIT_BAD_INPUT
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "bad.toml" in lines[0] and field in lines[0]
    assert "Traceback" not in err


def test_toml_syntax_error_is_one_line(tmp_path, capsys):
    path = tmp_path / "broken.toml"
    path.write_text("name = \n")
    code, _, err = run(capsys, "simulate", str(path))
    assert code == EXIT_BAD_INPUT and len(err.strip().splitlines()) == 1 and "broken.toml" in err


def test_bad_dt_on_the_command_line(tmp_path, capsys):
    path = tmp_path / "good.toml"
    path.write_text(GOOD)
    code, _, err = run(capsys, "simulate", str(path), "--dt", "0")
    assert code == EXIT_BAD_INPUT and "dt" in err and len(err.strip().splitlines()) == 1


def test_unknown_scene_name(capsys):
    code, _, err = run(capsys, "simulate", "no-such-scene")
    assert code == EXIT_BAD_INPUT and "tennis-racket" in err


def test_simulate_writes_a_trajectory(tmp_path, capsys):
    scene = tmp_path / "good.toml"
    scene.write_text(GOOD)
    out = tmp_path / "traj.npz"
    code, stdout, _ = run(capsys, "simulate", str(scene), "--integrator", "exact", "--out", str(out))
    assert code == 0
    traj = rb.Trajectory.load(out)
    assert traj.meta["integrator"] == "exact" and traj.x.shape == (21, 1, 3)
    np.testing.assert_allclose(traj.x[-1, 0, 2], -0.5 * 9.81 * 0.2**2, rtol=1e-12)


def test_explain_prints_the_pipeline(capsys):
    code, out, _ = run(capsys, "simulate", "tennis-racket", "--explain")
    assert code == 0
    assert "stages per step" in out and "collision code is never entered" in out
    assert "gravity: not declared" in out


def test_scenes_lists_the_builtins(capsys):
    code, out, _ = run(capsys, "scenes")
    assert code == 0
    for name in ("tennis-racket", "major-axis-spin", "symmetric-top", "spinning-projectile"):
        assert name in out


def test_installed_console_script_reports_errors_without_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD_SCENES["mass"])
    proc = subprocess.run([sys.executable, "-m", "validation.cli", "simulate", str(path)],
                          capture_output=True, text=True)
    assert proc.returncode == EXIT_BAD_INPUT
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
