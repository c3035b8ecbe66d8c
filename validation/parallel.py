"""Many independent runs on many cores, or on a Dask cluster: ``run_tasks``.

    results = run_tasks(compare_scene, names, jobs=4)                       # a process pool of 4
    results = run_tasks(compare_scene, names, scheduler="tcp://host:8786")  # a Dask cluster (extra "cluster")

The tasks are pure: the same item gives the same result wherever it runs. Workers are spawned, not forked,
so each starts from a clean interpreter (no engine connection, random state or cache inherited from the
caller), and results come back in the order of ``items`` — the same, digit for digit, however they ran.

Wall times measured inside a task share the machine with the other workers: a timing point that must run
alone (``rigid sweep``, ``rigid bench``) is never handed to ``run_tasks``.

**One BLAS thread per worker.** The contact step's many small dense solves go through OpenBLAS, which
starts a thread per core in every process; when several runs share the cores those threads fight (issue 22:
a tower that took 2.5 s alone took 7.4–7.8 s each with two running at once, 2.6 s each on one BLAS thread).
So every worker of the pool and every Dask task runs its linear algebra on one thread
(``threadpoolctl.threadpool_limits(1)``), and ``python -m validation.cli`` does the same at start-up
(``pin_blas_threads_for_cli``) unless RIGID_BLAS_THREADS says otherwise. A task on ``jobs=1`` runs in the
caller's process, with the caller's threads. Results on the pool still match a run here digit for digit
(tests/test_parallel.py).
"""

from __future__ import annotations

import functools
import os

__all__ = ["run_tasks", "default_jobs", "pin_blas_threads", "pin_blas_threads_for_cli", "blas_info", "BLAS_ENV"]

# The command line's opt-out: RIGID_BLAS_THREADS=all leaves BLAS as the libraries start it (a thread per core),
# RIGID_BLAS_THREADS=N gives it N threads; unset (or empty), the command line runs BLAS on one thread.
BLAS_ENV = "RIGID_BLAS_THREADS"


def default_jobs():
    """The number of cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def run_tasks(fn, items, jobs=None, scheduler=None, progress=None):
    """``[fn(item) for item in items]``, in that order.

    fn        : a module-level function (it is pickled to the workers)
    jobs      : worker processes (default: the number of cores); 1 runs here, one after another
    scheduler : a Dask scheduler address ("tcp://host:8786"): the tasks go to that cluster instead
    progress  : callable(done, total, item) after each task finishes (in the order they finish)
    """
    items = list(items)
    if scheduler is not None:
        return _on_dask(fn, items, scheduler, progress)
    jobs = default_jobs() if jobs is None else jobs
    if jobs < 1:
        raise ValueError(f"jobs must be a whole number >= 1, got {jobs}")
    if jobs == 1 or len(items) <= 1:
        results = []
        for k, item in enumerate(items, 1):
            results.append(fn(item))
            if progress:
                progress(k, len(items), item)
        return results
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    results = [None] * len(items)
    with ProcessPoolExecutor(max_workers=min(jobs, len(items)), mp_context=multiprocessing.get_context("spawn"),
                             initializer=pin_blas_threads) as pool:  # one BLAS thread per worker
        futures = {pool.submit(fn, item): k for k, item in enumerate(items)}
        for done, future in enumerate(as_completed(futures), 1):
            k = futures[future]
            results[k] = future.result()
            if progress:
                progress(done, len(items), items[k])
    return results


def _on_dask(fn, items, address, progress):
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise ValueError("--scheduler needs dask.distributed: pip install -e \".[cluster]\"") from None
    with Client(address) as client:
        futures = client.map(functools.partial(_on_one_blas_thread, fn), items, pure=False)
        index = {f.key: k for k, f in enumerate(futures)}
        for done, future in enumerate(as_completed(futures), 1):
            if progress:
                progress(done, len(items), items[index[future.key]])
        return client.gather(futures)


def _on_one_blas_thread(fn, item):
    """fn(item) with BLAS on one thread (a Dask task: the worker is not ours to initialise), as it was before."""
    with pin_blas_threads():
        return fn(item)


def pin_blas_threads(limit=1):
    """Limit the BLAS (and OpenMP) thread pools of this process to ``limit`` threads; returns threadpoolctl's
    ``threadpool_limits`` (``with pin_blas_threads(): ...`` restores the earlier limits at the end).

    numpy and scipy.linalg are imported first: each carries its own OpenBLAS, and a limit reaches only the
    libraries loaded when it is set.
    """
    import numpy  # noqa: F401  (loads numpy's OpenBLAS)
    import scipy.linalg  # noqa: F401  (loads scipy's)
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=limit)


def pin_blas_threads_for_cli(environ=None):
    """What the command line does at start-up: BLAS on one thread, unless ``RIGID_BLAS_THREADS`` (BLAS_ENV) is
    "all" (leave it as the libraries start it) or a whole number N ≥ 1 (N threads). -> the limit set, or None.

    Raises ValueError (one line) for any other value.
    """
    value = (os.environ if environ is None else environ).get(BLAS_ENV, "").strip()
    if value.lower() == "all":
        return None
    if value and not (value.isdigit() and int(value) >= 1):
        raise ValueError(f"{BLAS_ENV}={value!r}: use 'all' (BLAS as the libraries start it, a thread per core) "
                         "or a whole number >= 1 of BLAS threads (unset: 1)")
    limit = int(value) if value else 1
    pin_blas_threads(limit)
    return limit


def blas_info():
    """The BLAS libraries loaded in this process, as threadpoolctl sees them: [{prefix, version, num_threads,
    architecture (the kernel OpenBLAS chose, e.g. "SkylakeX"), file}] (numpy's and scipy.linalg's loaded first)."""
    import numpy  # noqa: F401
    import scipy.linalg  # noqa: F401
    from threadpoolctl import threadpool_info

    return [{"prefix": lib.get("prefix"), "version": lib.get("version"), "num_threads": lib.get("num_threads"),
             "architecture": lib.get("architecture"), "file": os.path.basename(lib.get("filepath", ""))}
            for lib in threadpool_info() if lib.get("user_api") == "blas"]
