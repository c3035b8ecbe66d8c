"""Many independent runs on many cores, or on a Dask cluster: ``run_tasks``.

    results = run_tasks(compare_scene, names, jobs=4)                       # a process pool of 4
    results = run_tasks(compare_scene, names, scheduler="tcp://host:8786")  # a Dask cluster (extra "cluster")

The tasks are pure: the same item gives the same result wherever it runs. Workers are spawned, not forked,
so each starts from a clean interpreter (no engine connection, random state or cache inherited from the
caller), and results come back in the order of ``items`` — the same, digit for digit, however they ran.

Wall times measured inside a task share the machine with the other workers: a timing point that must run
alone (``rigid sweep``, ``rigid bench``) is never handed to ``run_tasks``.
"""

from __future__ import annotations

import os

__all__ = ["run_tasks", "default_jobs"]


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
    with ProcessPoolExecutor(max_workers=min(jobs, len(items)),
                             mp_context=multiprocessing.get_context("spawn")) as pool:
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
        futures = client.map(fn, items, pure=False)
        index = {f.key: k for k, f in enumerate(futures)}
        for done, future in enumerate(as_completed(futures), 1):
            if progress:
                progress(done, len(items), items[index[future.key]])
        return client.gather(futures)
