"""Independent runs on a process pool or a Dask cluster give the same results, digit for digit, in order."""

import json

import pytest

from validation import builtin, compare
from validation.cli import EXIT_BAD_INPUT, main
from validation.parallel import run_tasks


def square_minus(x):
    return x * x - 1


def strip_times(result):
    """A compare result as strict JSON, without what depends on the machine's load (wall times)."""
    doc = compare.serialisable(result)
    for row in doc["rows"]:
        row.pop("seconds", None)
    return json.dumps(doc, sort_keys=True)


def test_run_tasks_keeps_the_order_and_reports_progress():
    seen = []
    assert run_tasks(square_minus, [3, 1, 2], jobs=2, progress=lambda d, n, item: seen.append((d, n))) == [8, 0, 3]
    assert sorted(seen) == [(1, 3), (2, 3), (3, 3)]
    assert run_tasks(square_minus, [3, 1], jobs=1) == [8, 0]
    with pytest.raises(ValueError, match="jobs"):
        run_tasks(square_minus, [1, 2], jobs=0)


def test_compare_on_a_pool_matches_compare_here_digit_for_digit():
    scenes = [builtin.resolve("spinning-projectile"), builtin.resolve("ball-drop")]
    tasks = [(s, ("mujoco",), None) for s in scenes]
    here = run_tasks(compare.compare_task, tasks, jobs=1)
    pool = run_tasks(compare.compare_task, tasks, jobs=2)
    assert [r["scene"] for r in pool] == ["spinning-projectile", "ball-drop"]
    assert [strip_times(r) for r in pool] == [strip_times(r) for r in here]


def test_compare_on_a_dask_cluster_matches_compare_here():
    distributed = pytest.importorskip("dask.distributed")
    scene = builtin.resolve("spinning-projectile")
    task = (scene, ("mujoco",), None)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        (on_cluster,) = run_tasks(compare.compare_task, [task], scheduler=cluster.scheduler_address)
    assert strip_times(on_cluster) == strip_times(compare.compare_task(task))


def test_bad_jobs_is_one_line(capsys):
    assert main(["compare", "spinning-projectile", "--jobs", "0"]) == EXIT_BAD_INPUT
    assert "--jobs" in capsys.readouterr().err
