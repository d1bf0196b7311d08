"""Design batches and a study's optimization spread over a ``dask.distributed`` cluster.

Each generation's designs are cut into chunks, each chunk is evaluated on a worker by the
study's own Rust evaluator, and the results are put back in order. An evaluation is a pure
function of the design, so the run is the in-process one bit for bit whatever the number of
workers, the chunking, or a worker that dies mid-run (Dask runs its tasks again elsewhere).
NSGA-II itself runs in the client, generation by generation (``Study.optimizer``: ask, tell;
or, for the whole study, the library's own pipeline through ``Study.run(evaluate=...)``), with
the study's seed and operators.

A laptop::

    from dask.distributed import Client, LocalCluster
    import rover_mdo
    from rover_mdo import distributed

    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        result = distributed.minimize(rover_mdo.Study("study.toml"), client)

A SLURM queue, with dask-jobqueue::

    from dask_jobqueue import SLURMCluster
    cluster = SLURMCluster(cores=8, processes=8, memory="16GB", walltime="02:00:00")
    cluster.scale(jobs=4)             # 32 workers
    client = Client(cluster)
    summary = distributed.run_study(rover_mdo.Study("study.toml"), client, out="results")

or from a shell: ``python -m rover_mdo study study.toml --scheduler tcp://HOST:8786``.
"""

from __future__ import annotations

import math
from typing import Callable, Optional

import numpy as np

from . import _core

__all__ = ["evaluate", "minimize", "run_study", "default_chunk_size"]


def _evaluate_chunk(study: _core.Study, x: np.ndarray, fidelity: Optional[str]):
    # One worker thread per chunk: the cluster's workers are the parallelism.
    return study.evaluate(x, fidelity=fidelity, threads=1)


def _worker_threads(client) -> int:
    info = client.scheduler_info(n_workers=-1) if _takes_n_workers(client) else client.scheduler_info()
    return max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))


def _takes_n_workers(client) -> bool:
    import inspect

    try:
        return "n_workers" in inspect.signature(client.scheduler_info).parameters
    except (TypeError, ValueError):
        return False


def default_chunk_size(n: int, client) -> int:
    """Designs per task: about two tasks per worker thread, so that a slow or lost worker
    holds back little of the generation."""
    return max(1, math.ceil(n / (2 * _worker_threads(client))))


def evaluate(study: _core.Study, x, client, *, chunk_size: Optional[int] = None, fidelity: Optional[str] = None):
    """Objectives F (n, n_obj) and constraints G (n, n_constr) of the designs ``x`` (n, 2),
    evaluated on the workers of ``client`` in chunks of ``chunk_size`` designs; equal bit for
    bit to ``study.evaluate(x)``."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x.reshape(1, -1)
    if x.ndim != 2 or x.shape[1] != study.n_var:
        raise ValueError(f"x has shape {x.shape}: expected (n, {study.n_var}), the columns radius_m and width_m")
    n = x.shape[0]
    if n == 0:
        return np.zeros((0, study.n_obj)), np.zeros((0, study.n_constr))
    size = default_chunk_size(n, client) if chunk_size is None else chunk_size
    if size < 1:
        raise ValueError(f"chunk_size = {size} is out of range: valid range is [1, inf)")
    chunks = [x[i : i + size] for i in range(0, n, size)]
    futures = [client.submit(_evaluate_chunk, study, c, fidelity, pure=False) for c in chunks]
    results = client.gather(futures)
    f = np.concatenate([r[0] for r in results], axis=0)
    g = np.concatenate([r[1] for r in results], axis=0)
    return f, g


def minimize(
    study: _core.Study,
    client,
    *,
    seed: Optional[int] = None,
    chunk_size: Optional[int] = None,
    callback: Optional[Callable[[_core.Optimizer], None]] = None,
    optimizer: Optional[_core.Optimizer] = None,
) -> _core.Optimizer:
    """Run the study's NSGA-II to its last generation with every generation evaluated on
    ``client``; returns the finished ``Optimizer`` (``.result()``, ``.state_json()``).

    ``callback(optimizer)`` is called after each generation (progress, checkpoints:
    ``optimizer.state_json()``); pass a resumed ``optimizer`` (``load_state``) to continue."""
    opt = optimizer if optimizer is not None else study.optimizer(seed)
    while not opt.done:
        x = opt.ask()
        f, g = evaluate(study, x, client, chunk_size=chunk_size)
        opt.tell(f, g)
        if callback is not None:
            callback(opt)
    return opt


def run_study(
    study: _core.Study,
    client,
    *,
    out: Optional[str] = None,
    chunk_size: Optional[int] = None,
    callback: Optional[Callable[[_core.Optimizer], None]] = None,
    threads: Optional[int] = None,
    resume: bool = False,
    compare: bool = True,
) -> dict:
    """The whole study, as ``rover-mdo study`` runs it (``Study.run``: every stage, the
    checkpoint, the outputs), with each generation of its optimization evaluated on
    ``client`` and the other stages in this process; writes the outputs into ``out``
    (``study.out_dir`` by default) and returns ``summary.json`` as a dict, equal to the
    in-process run's but for the run id and the timings.

    ``callback(optimizer)`` is called after each generation; ``resume=True`` continues
    ``out/checkpoint.json``; ``compare=False`` skips the other formulation."""

    def on_cluster(x):
        return evaluate(study, x, client, chunk_size=chunk_size)

    return study.run(out, threads=threads, resume=resume, compare=compare, evaluate=on_cluster, callback=callback)
