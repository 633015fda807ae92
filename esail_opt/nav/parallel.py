"""Chunks of independent work on the local cores or a Dask cluster, with a progress bar on stderr.

Used by the ensembles (:mod:`esail_opt.nav.montecarlo`) and the sweeps (:mod:`esail_opt.sweep`):
:func:`run_chunks` calls ``fn(*args)`` for every argument tuple, in this process (one worker or one
chunk), on a process pool (``workers`` > 1), or on a Dask cluster (``scheduler`` = an address, or
"dask-local" for a local cluster of ``workers`` processes), and hands each result to ``done`` as it
finishes. A scheduler that does not answer within :data:`SCHEDULER_TIMEOUT_S` is an EsailError.

Local worker processes end with the run, however it ends: when a chunk fails, on Ctrl-C or SIGTERM
(the command turns SIGTERM into an exit), the pool is terminated; and each worker watches its parent
(:data:`PARENT_POLL_S`), so that after a ``kill -9`` of the parent the workers exit on their own
instead of computing on for nobody.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import time
from typing import Callable, Iterable

from esail_opt.errors import EsailError

SCHEDULER_TIMEOUT_S = 5.0  # seconds to reach a Dask scheduler before giving up
PLAIN_PROGRESS_INTERVAL_S = 5.0  # where stderr is not a terminal: one progress line at most this often
PARENT_POLL_S = 1.0  # how often a local worker checks that the process that started it is alive


def _watch_parent(parent_pid: int) -> None:
    """Pool initializer: exit this worker as soon as its parent is gone (re-parented to another process)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle: it terminates the pool
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # the pool's terminate() ends a worker at once

    def watch():
        while True:
            if os.getppid() != parent_pid:
                os._exit(1)
            time.sleep(PARENT_POLL_S)

    threading.Thread(target=watch, name="esail_opt-parent-watch", daemon=True).start()


def _call(task):
    i, fn, args = task
    return i, fn(*args)


def run_chunks(
    fn: Callable,
    tasks: Iterable[tuple],
    done: Callable[[int, object], None],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    progress: bool = False,
    desc: str = "chunks",
    prepare: Callable | None = None,
    sizes: dict[int, int] | None = None,
    unit: str = "chunk",
) -> None:
    """Run ``fn(*args)`` for each ``(i, args)`` of ``tasks``; ``done(i, result)`` as each finishes.

    ``prepare(client, args) -> args`` may move large arguments to the cluster first (Dask only).
    ``sizes`` (task -> how many ``unit`` it holds, such as a sweep chain's points) makes the progress
    bar count those units instead of tasks.
    """
    tasks = list(tasks)
    weight = (lambda i: sizes[i]) if sizes else (lambda i: 1)
    bar = _Weighted(progress_bar(sum(weight(i) for i, _ in tasks), progress, desc, unit), weight)
    try:
        if scheduler:
            with dask_client(scheduler, workers) as client:
                from dask.distributed import as_completed as dask_completed

                futures = {client.submit(fn, *(prepare(client, a) if prepare else a), pure=False): i for i, a in tasks}
                for fut in dask_completed(futures):
                    done(futures[fut], fut.result())
                    bar.update(futures[fut])
        elif len(tasks) > 1 and workers > 1:
            pool = multiprocessing.get_context("fork").Pool(
                min(workers, len(tasks)), initializer=_watch_parent, initargs=(os.getpid(),)
            )
            try:
                for i, result in pool.imap_unordered(_call, [(i, fn, a) for i, a in tasks]):
                    done(i, result)
                    bar.update(i)
                pool.close()
            finally:
                pool.terminate()  # a failed chunk, Ctrl-C or SIGTERM: no worker computes on
                pool.join()
        else:
            for i, a in tasks:
                done(i, fn(*a))
                bar.update(i)
    finally:
        bar.close()


class dask_client:
    """A Dask client of ``scheduler`` (an address, or "dask-local": a local cluster), closed on exit."""

    def __init__(self, scheduler: str, workers: int):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as exc:
            raise EsailError(
                f"scheduler = {scheduler!r}: Dask distributed is not installed ({exc}); install "
                "dask[distributed], or run without a scheduler (local processes)"
            ) from None
        self.cluster = (
            LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
            if scheduler == "dask-local"
            else None
        )
        self.client = cluster_client(Client, self.cluster if self.cluster else scheduler)

    def __enter__(self):
        return self.client

    def __exit__(self, *exc):
        self.client.close()
        if self.cluster:
            self.cluster.close()


def cluster_client(client_class, address, timeout_s: float = SCHEDULER_TIMEOUT_S):
    """A Dask client of ``address`` (or of a LocalCluster), or an EsailError when it does not answer in time."""
    if not isinstance(address, str):
        return client_class(address)
    try:
        return client_class(address, timeout=f"{timeout_s}s")
    except Exception as exc:  # noqa: BLE001 -- OSError, TimeoutError, ValueError (bad address) and Dask's own
        raise EsailError(
            f"scheduler = {address!r}: no Dask scheduler answered within {timeout_s:g} s "
            f"({type(exc).__name__}: {exc}); start one there (dask scheduler), check the address "
            "(tcp://host:8786), or use 'dask-local' or no scheduler"
        ) from None


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


class PlainProgress:
    """Progress as plain lines on ``stream`` (a log, a CI job): at most one every ``interval_s``, and the last.

    A run that ends before the first interval prints nothing, so short commands stay quiet.
    """

    def __init__(self, total: int, desc: str, unit: str, stream=None, interval_s: float | None = None):
        self.total, self.desc, self.unit, self.done = total, desc, unit, 0
        self.stream = stream if stream is not None else sys.stderr
        self.interval_s = PLAIN_PROGRESS_INTERVAL_S if interval_s is None else interval_s
        self.t0 = time.monotonic()
        self.last, self.printed = self.t0, False

    def update(self, n: int) -> None:
        self.done += n
        now = time.monotonic()
        if now - self.last >= self.interval_s:
            self._line(now)

    def _line(self, now: float) -> None:
        share = 100.0 * self.done / self.total if self.total else 100.0
        print(
            f"esail-opt: {self.desc} {self.done}/{self.total} {self.unit} ({share:.0f} %), {now - self.t0:.0f} s",
            file=self.stream,
            flush=True,
        )
        self.last, self.printed = now, True

    def close(self) -> None:
        if self.printed:
            self._line(time.monotonic())


class _Weighted:
    """A bar advanced by a finished task's weight."""

    def __init__(self, bar, weight: Callable[[int], int]):
        self.bar, self.weight = bar, weight

    def update(self, task: int) -> None:
        self.bar.update(self.weight(task))

    def close(self) -> None:
        self.bar.close()


def progress_bar(total: int, enabled: bool, desc: str = "chunks", unit: str = "chunk"):
    """Progress on stderr when enabled: a tqdm bar on a terminal (where tqdm is installed), plain lines
    every few seconds elsewhere (:class:`PlainProgress`); when not enabled, nothing."""
    if not enabled:
        return _NoBar()
    if not sys.stderr.isatty():
        return PlainProgress(total, desc, unit)
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar()
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr)
