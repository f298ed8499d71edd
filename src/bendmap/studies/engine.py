"""The Dask layer of the studies: a client, the tasks, progress and the rows as they complete.

:func:`client_for` starts a ``dask.distributed.LocalCluster`` on this machine (the default) or
connects to a running scheduler (``tcp://HOST:8786``) within a timeout, so an unreachable
address is a one-line :class:`~bendmap.errors.DataError` after a few seconds, never a hang.
The LocalCluster's workers are spawned with :func:`worker_environ`: Dask's own settings plus
glibc's ``MALLOC_MMAP_THRESHOLD_`` (docs/history/studies.md, "sixth pass": Dask's
``MALLOC_TRIM_THRESHOLD_`` freezes the mmap threshold at 128 KiB, and every larger numpy
temporary then costs an mmap, fresh zeroed pages and an munmap: 9 % of a study's CPU), and
with Dask's monitors and profiler slowed or off (:data:`LOCAL_CLUSTER_CONFIG`).
:func:`map_rows` submits one task per index (or per chunk of indices) and hands every row to
``on_row`` as it completes.
Every task computes its row from the study seed and its index only
(:func:`bendmap.studies.scatter.robot_seeds`), so the results do not depend on the scheduler,
on the number of workers or on the completion order. Remote workers need bendmap installed.
"""

from __future__ import annotations

import logging
import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any, TextIO

from bendmap.errors import DataError, require

__all__ = ["CONNECT_TIMEOUT_S", "LOCAL_CLUSTER_CONFIG", "MAX_CHUNK", "WORKER_MMAP_THRESHOLD_B",
           "client_for", "map_rows", "chunks_of", "worker_environ", "ProgressBar"]

#: How long to wait for a scheduler before giving up [s].
CONNECT_TIMEOUT_S = 5.0

#: glibc's mmap threshold in the LocalCluster's workers [bytes]: allocations below it come
#: from the heap, where freed memory is reused. Without Dask's ``MALLOC_TRIM_THRESHOLD_``
#: glibc raises its threshold itself as large blocks are freed (up to 32 MiB); setting any
#: of glibc's malloc variables stops that, so the threshold is set here as well.
WORKER_MMAP_THRESHOLD_B = 4 * 2**20


#: Dask settings of the LocalCluster a study starts (it starts no dashboard, so nothing reads
#: the samples these take): no statistical profiler in the workers (Dask's samples the task
#: thread's stack every 10 ms), the memory monitors every second instead of every 100 ms, the
#: system monitor every 5 s instead of 0.5 s and the event-loop tick every second instead of
#: 20 ms. Together about a fifth of a study's CPU per robot in all its processes
#: (docs/history/studies.md, "seventh pass"); the rows do not depend on them. A remote cluster
#: (``--scheduler``) keeps its own configuration.
LOCAL_CLUSTER_CONFIG: dict[str, Any] = {
    "distributed.worker.profile.enabled": False,
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.admin.tick.interval": "1s",
}


def worker_environ(pre_spawn: Mapping[str, Any]) -> dict[str, Any]:
    """Dask's ``distributed.nanny.pre-spawn-environ`` ``pre_spawn`` with glibc's
    ``MALLOC_MMAP_THRESHOLD_`` added (:data:`WORKER_MMAP_THRESHOLD_B`) unless it sets one;
    a ``MALLOC_MMAP_THRESHOLD_`` in the environment still wins (Dask's rule)."""
    return {"MALLOC_MMAP_THRESHOLD_": WORKER_MMAP_THRESHOLD_B, **pre_spawn}


def _restore_environ(saved: Mapping[str, str | None]) -> None:
    """Put back the caller's values of the variables a Nanny sets: it copies its pre-spawn
    settings (``OPENBLAS_NUM_THREADS=1``, ...) into the process that starts it, and a BLAS
    loaded later in that process would start single-threaded and change a fit's last bits.
    Only those keys are touched (``saved``: name -> the caller's value, None if unset)."""
    for name, value in saved.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value


@contextmanager
def client_for(scheduler: str | None = None, *, workers: int | None = None,
               processes: bool = True, timeout_s: float = CONNECT_TIMEOUT_S
               ) -> Iterator[Any]:
    """A ``distributed.Client``: on a new LocalCluster (``scheduler=None``; ``workers``
    single-threaded workers, default one per core) or on the scheduler at ``scheduler``."""
    distributed = require("distributed", "dask")
    if scheduler is None:
        if workers is not None and not (isinstance(workers, int) and 1 <= workers <= 256):
            raise DataError(f"--workers must be an integer in 1..256, got {workers!r}")
        config, key = require("dask.config", "dask"), "distributed.nanny.pre-spawn-environ"
        spawn_env = worker_environ(config.get(key, {}))
        before = dict(os.environ)
        caller_env = {name: before.get(name) for name in spawn_env}
        try:
            with config.set({key: spawn_env, **LOCAL_CLUSTER_CONFIG}):
                cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                                   processes=processes, dashboard_address=None,
                                                   silence_logs=logging.ERROR)
            # what the start changed (its pre-spawn settings, PYTHONHASHSEED, ...) goes back
            changed = {k for k in set(os.environ) | set(before) if os.environ.get(k) != before.get(k)}
            caller_env.update({name: before.get(name) for name in changed})
            _restore_environ(caller_env)
            client = distributed.Client(cluster)
            try:
                yield client
            finally:
                client.close()
                cluster.close()
        finally:
            _restore_environ(caller_env)
        return
    if "://" not in scheduler:
        raise DataError(f"--scheduler must be an address like tcp://HOST:8786, got {scheduler!r}")
    try:
        client = distributed.Client(scheduler, timeout=f"{timeout_s}s")
    except (OSError, TimeoutError) as exc:
        raise DataError(f"cannot reach the Dask scheduler at {scheduler} within "
                        f"{timeout_s:g} s ({type(exc).__name__}); is it running?") from None
    try:
        yield client
    finally:
        client.close()


class ProgressBar:
    """A one-line progress bar on ``stream`` (stderr): done/total, rate and time left."""

    def __init__(self, total: int, what: str, stream: TextIO | None = None,
                 done: int = 0) -> None:
        self._total, self._what, self._done, self._start = total, what, done, done
        self._stream = sys.stderr if stream is None else stream
        self._t0 = time.monotonic()
        self._draw()

    def advance(self) -> None:
        """One more item done."""
        self._done += 1
        self._draw()

    def _draw(self) -> None:
        width = 30
        fill = int(width * self._done / max(self._total, 1))
        dt = time.monotonic() - self._t0
        rate = (self._done - self._start) / dt if dt > 0 else 0.0
        left = (self._total - self._done) / rate if rate > 0 else float("nan")
        eta = f"{left:.0f} s left" if rate > 0 else ""
        self._stream.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {self._done}/{self._total} "
                           f"{self._what} {eta}   ")
        if self._done >= self._total:
            self._stream.write("\n")
        self._stream.flush()


#: Most indices per task of a batched :func:`map_rows` (what an interruption can lose per
#: worker, and the width of the lock-stepped validation).
MAX_CHUNK = 8


def chunks_of(indices: Sequence[int], workers: int, most: int = MAX_CHUNK) -> list[list[int]]:
    """``indices`` cut into consecutive chunks: about two per worker, none over ``most``."""
    if not indices:
        return []
    size = max(1, min(most, math.ceil(len(indices) / (2 * max(workers, 1)))))
    return [list(indices[k:k + size]) for k in range(0, len(indices), size)]


def map_rows(client: Any, func: Callable[..., Any], indices: Sequence[int], *args: Any,
             on_row: Callable[[Any], None], progress: ProgressBar | None = None,
             batched: bool = False) -> None:
    """Run ``func(index, *args)`` for every index on ``client``; ``on_row(row)`` as each
    completes (in completion order). A task's exception is raised here.

    ``batched``: ``func(chunk, *args)`` takes a list of indices and returns their rows in that
    order; one task per chunk (:func:`chunks_of`, from the client's number of worker threads).
    """
    distributed = require("distributed", "dask")
    if not indices:
        return
    items: list[Any] = list(indices)
    if batched:
        items = chunks_of(indices, sum(client.nthreads().values()))
    futures = client.map(func, items, *[[a] * len(items) for a in args], pure=False)
    try:
        for fut in distributed.as_completed(futures):
            for row in fut.result() if batched else [fut.result()]:
                on_row(row)
                if progress is not None:
                    progress.advance()
    finally:
        client.cancel(futures)
