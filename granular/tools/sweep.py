"""Parameter sweeps on Dask: one function mapped over many jobs, in parallel processes.

``run_sweep(fn, jobs)`` starts a ``dask.distributed.LocalCluster`` (one single-threaded
worker process per core), or connects to a running scheduler (``scheduler="tcp://host:8786"``)
to spread a sweep over a real cluster; ``scheduler="serial"`` runs the jobs here, one after
another (the reference a parallel sweep must reproduce exactly: every job is deterministic
and independent, so the results do not depend on where or in which order they ran).

Workers started here inherit this process's environment, so they share its numba cache
(``NUMBA_CACHE_DIR``, or granular's default under ``~/.cache/granular``): kernels compile
once, not once per worker. On a cluster, point ``NUMBA_CACHE_DIR`` of every worker at a
shared or per-node directory.

Dask is an optional dependency: ``pip install 'granular-dem[calibrate]'``.
"""
import os

from ..errors import InputError
from ._extras import require


def run_sweep(fn, jobs, scheduler=None, workers=None, progress=False):
    """``[fn(job) for job in jobs]``, computed in parallel; results in the order of ``jobs``.

    Parameters
    ----------
    fn : callable
        A module-level function (workers import it by name).
    jobs : sequence
        Picklable arguments, one per call.
    scheduler : None, "serial" or str
        None: a LocalCluster on this machine; "serial": in this process; otherwise the
        address of a running ``dask scheduler``.
    workers : int, optional
        Worker processes of the LocalCluster (default: one per core, at most one per job).
    progress : bool
        Show Dask's progress bar.

    Raises
    ------
    granular.errors.MissingExtraError
        Dask is needed (any ``scheduler`` but ``"serial"``) and not installed: the
        ``calibrate`` extra installs it.
    """
    jobs = list(jobs)
    if not jobs:
        return []
    if scheduler == "serial":
        return [fn(job) for job in jobs]
    if workers is not None and int(workers) < 1:
        raise InputError(f"run_sweep: workers={workers} must be at least 1 (or None: one "
                         "per core).")
    distributed = require("dask.distributed", "A sweep on Dask (run_sweep)",
                          instead="scheduler='serial' (--scheduler serial) runs the jobs "
                          "here without it, one after another.")
    Client, LocalCluster = distributed.Client, distributed.LocalCluster
    if scheduler is None:
        n = int(workers) if workers is not None else min(os.cpu_count() or 1, len(jobs))
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        cluster = None
        client = Client(scheduler)
    try:
        futures = client.map(fn, jobs, pure=False)
        if progress:
            distributed.progress(futures)
        return client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


__all__ = ["run_sweep"]
