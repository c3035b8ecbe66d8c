"""``validation.plots``' comparison figure: the window it shows when a whole run's bounces would fill a panel
solid, and the lone samples it draws as dots (with what they are, for the caption)."""

from types import SimpleNamespace

import numpy as np
import pytest

from validation import builtin, compare, plots
from validation.report import engine_contact


def _result(times, t_end):
    events = [SimpleNamespace(time=t, classification="colliding") for t in times]
    traj = SimpleNamespace(events=events, t=np.array([0.0, t_end]))
    return {"rows": [{"traj": traj}]}


def test_the_window_opens_only_when_visible_flights_would_fill_the_panel():
    """200 flights of 0.86 s over 171 s: a window over the last WINDOW_IMPACTS impacts, to the end. A drop whose
    bounces accumulate (flights shrinking geometrically) and four corners landing at once (many impacts, few
    flights) keep the whole run."""
    elastic = _result(0.43 * (2 * np.arange(200) + 1), 171.5)
    t0, t1, shown, impacts = plots.window(elastic, None)
    assert (shown, impacts, t1) == (plots.WINDOW_IMPACTS, 200, 171.5)
    last = 0.43 * (2 * np.arange(200) + 1)[-plots.WINDOW_IMPACTS:]
    assert last[0] - 0.86 < t0 < last[0]  # from the flight before the first impact shown
    accumulating = _result(np.cumsum(0.8 * 0.8 ** np.arange(80)), 5.0)
    assert plots.window(accumulating, None) is None
    corners = _result(np.repeat(np.cumsum(0.3 * 0.6 ** np.arange(25)), 4), 2.0)
    assert plots.window(corners, None) is None


def test_lone_samples_of_an_engine_lie_inside_its_soft_contact_as_the_caption_says():
    """The dots on ball-drop's energy lines: MuJoCo's are samples with the ball's bottom below the plane (inside
    its soft contact, whose spring energy T + V leaves out), and the caption explains them."""
    pytest.importorskip("mujoco")
    scene = builtin.resolve("ball-drop")
    result = compare.compare(scene, engines=("mujoco",))
    lone = plots.lone_samples(result, scene)
    engines = [label for label in lone if label.startswith("mujoco")]
    assert engines, lone
    radius = scene.bodies[0].radius
    for row in result["rows"]:
        if row["label"] not in engines:
            continue
        tr = row["traj"]
        E = compare.mechanical_energy(scene, tr)
        t, y = plots.break_at(tr.t, E - E[0], plots._cuts(result, scene, row))
        for k in plots.isolated(y):
            j = int(np.argmin(np.abs(tr.t - t[k])))
            assert tr.x[j, 0, 2] < radius, (row["label"], t[k])  # the ball's bottom is below the plane
    text = engine_contact.caption(scene, result)
    assert "lone samples" in text and "while the engine's soft contact lasts" in text and "The whole run" in text


def test_the_elastic_balls_caption_says_where_its_first_panel_stops():
    scene = builtin.resolve("elastic-ball")
    result = compare.compare(scene, engines=())
    span = plots.window(result, scene)
    assert span is not None and span[3] == 200
    text = engine_contact.caption(scene, result)
    assert f"the last {plots.WINDOW_IMPACTS} of the reference's 200 impacts" in text and "only" in text
