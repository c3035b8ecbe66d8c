"""BLAS on one thread where runs share the cores (issue 22, item 4): every worker of the process pool and
every Dask task, and the command line unless RIGID_BLAS_THREADS opts out. The environment's OPENBLAS_*
variables are never changed here."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from validation.parallel import BLAS_ENV, run_tasks

ROOT = Path(__file__).resolve().parents[1]  # the checkout, so that a child process imports this code
# Thread counts by environment variable, which a child would obey at start-up: dask's LocalCluster sets all
# three in its parent's os.environ and leaves them there, so a test after a Dask test would see them. The
# children here start without them, to see what threadpoolctl does, not what a variable did.
THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _child_env(**extra):
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES and k != BLAS_ENV}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + [p for p in [env.get("PYTHONPATH")] if p])
    return {**env, **extra}


def blas_threads_here(_item):
    """The thread count of every BLAS library loaded in this process (numpy's and scipy.linalg's)."""
    import numpy  # noqa: F401
    import scipy.linalg  # noqa: F401
    from threadpoolctl import threadpool_info

    return [lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"]


def test_every_pool_worker_runs_blas_on_one_thread():
    for threads in run_tasks(blas_threads_here, [0, 1, 2], jobs=2):
        assert threads and set(threads) == {1}


def test_every_dask_task_runs_blas_on_one_thread():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        (threads,) = run_tasks(blas_threads_here, [0], scheduler=cluster.scheduler_address)
    assert threads and set(threads) == {1}


def _cli_blas(env_value):
    """`python -m validation.cli bench --json` (the shortest section) with RIGID_BLAS_THREADS as given: its "blas"."""
    env = _child_env() if env_value is None else _child_env(**{BLAS_ENV: env_value})
    done = subprocess.run([sys.executable, "-m", "validation.cli", "bench", "--only", "steps", "--steps", "2",
                           "--repeats", "1", "--json"], env=env, capture_output=True, text=True, cwd=ROOT)
    return done


def _threads_unpinned():
    env = _child_env()
    code = "import json, tests.test_blas_threads as t; print(json.dumps(t.blas_threads_here(0)))"
    return json.loads(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                     cwd=ROOT, check=True).stdout)


def test_the_command_line_pins_blas_to_one_thread_unless_told_otherwise():
    pinned = _cli_blas(None)
    assert pinned.returncode == 0, pinned.stderr
    assert {lib["num_threads"] for lib in json.loads(pinned.stdout)["blas"]} == {1}
    default = _threads_unpinned()
    if set(default) == {1}:
        pytest.skip("BLAS starts with one thread on this machine: opting out cannot be told from pinning")
    opted_out = _cli_blas("all")
    assert opted_out.returncode == 0, opted_out.stderr
    assert [lib["num_threads"] for lib in json.loads(opted_out.stdout)["blas"]] == default


def test_a_bad_blas_threads_value_is_one_line():
    done = _cli_blas("many")
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and BLAS_ENV in done.stderr

