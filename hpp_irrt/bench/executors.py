"""Where runs execute: local threads, or a Dask cluster (a ``LocalCluster`` by default).

Each run is a separate worker *process* (:mod:`.execute`), so the executor's slots only
wait on subprocesses: ``workers`` slots mean ``workers`` runs at a time. Results do not
depend on the executor: a run's outcome is decided by its spec (seed, limits) only, which is
what the Dask-vs-local test checks.

Dask
    ``DaskExecutor()`` starts a ``LocalCluster`` with one single-threaded worker process per
    slot; ``DaskExecutor("tcp://HOST:8786")`` submits to an existing cluster (``dask
    scheduler`` on one machine, ``dask worker tcp://HOST:8786 --nthreads 1 --nworkers N``
    on each machine, hpp-irrt installed everywhere, and the HPP venv at the same path or
    ``HPP_IRRT_HPP_PYTHON`` set on the workers).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor, as_completed

log = logging.getLogger(__name__)

Task = Callable[[dict, dict], dict]


class LocalExecutor:
    """Runs tasks in ``workers`` threads of this process (each thread waits on a worker)."""

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = int(workers or os.cpu_count() or 1)

    def map_unordered(self, task: Task, items: list[dict], options: dict) -> Iterator[dict]:
        with ThreadPoolExecutor(max_workers=self.workers) as pool:
            futures = [pool.submit(task, item, options) for item in items]
            try:
                for future in as_completed(futures):
                    yield future.result()
            finally:
                for future in futures:
                    future.cancel()

    def close(self) -> None:
        pass

    def describe(self) -> str:
        return f"local, {self.workers} worker threads"


class DaskExecutor:
    """Runs tasks on a Dask cluster: a new ``LocalCluster`` or the one at ``address``.

    Args:
        address: scheduler address (``tcp://HOST:8786``); ``None`` starts a LocalCluster.
        workers: worker processes of the LocalCluster (one run each at a time).
        processes: LocalCluster workers as processes (default) or threads of this process.
    """

    name = "dask"

    def __init__(
        self, address: str | None = None, workers: int | None = None, processes: bool = True
    ) -> None:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as exc:
            raise RuntimeError(
                f"Dask is not installed ({exc}): pip install 'hpp-irrt[bench]', or use "
                "--executor local"
            ) from exc
        self.address = address
        self.workers = int(workers or os.cpu_count() or 1)
        self.cluster = None
        if not log.isEnabledFor(logging.INFO):  # Dask logs its start-up at INFO: quiet it
            for name in ("distributed", "dask"):
                logging.getLogger(name).setLevel(logging.WARNING)
        if address is None:
            self.cluster = LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=processes,
                dashboard_address=":0",  # a free port: never clash with another cluster
                silence_logs=logging.WARNING,
            )
            self.client = Client(self.cluster)
        else:
            self.client = Client(address)

    def map_unordered(self, task: Task, items: list[dict], options: dict) -> Iterator[dict]:
        from dask.distributed import as_completed as dask_completed

        futures = [
            self.client.submit(task, item, options, pure=False, key=f"run-{i}-{id(self)}")
            for i, item in enumerate(items)
        ]
        try:
            for future in dask_completed(futures):
                yield future.result()
        finally:
            for future in futures:
                if not future.done():
                    future.cancel()

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def describe(self) -> str:
        if self.cluster is not None:
            return f"Dask LocalCluster, {self.workers} single-threaded workers"
        return f"Dask cluster at {self.address}"


def make_executor(
    kind: str = "dask",
    scheduler: str | None = None,
    workers: int | None = None,
    processes: bool = True,
):
    """``local`` or ``dask`` (a LocalCluster, or the cluster at ``scheduler``)."""
    if scheduler:
        return DaskExecutor(scheduler)
    if kind == "local":
        return LocalExecutor(workers)
    if kind == "dask":
        return DaskExecutor(None, workers, processes)
    raise ValueError(f"unknown executor {kind!r}; known: dask, local")
