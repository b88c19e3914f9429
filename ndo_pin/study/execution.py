"""Where a study's tasks run: in-process, a process pool, or Dask distributed.

``scheduler`` is one of

``"serial"``      in this process, in order;
``"processes"``   a ``concurrent.futures.ProcessPoolExecutor`` of ``workers`` processes;
``"local"``       a Dask ``LocalCluster`` started here: ``workers`` worker processes with one
                  thread each, no dashboard; closed when the tasks are done or fail;
an address        an existing Dask scheduler, e.g. ``"tcp://10.0.0.5:8786"`` (its workers
                  need ndo_pin installed, the same version);
an ``Executor``   any ``concurrent.futures.Executor`` (e.g. one a caller already holds).

Results come back as they finish (``run_tasks`` yields them in completion order, each with
its task's index), so the caller can write each one at once. Dask is an optional extra:
``pip install "ndo_pin[dask]"``.

A Dask address is probed with a plain TCP connection (2 s) before anything starts, so an
unreachable scheduler is one message, not Dask's 30 s timeout. The workers of
``"processes"`` die with the process that started them: on Linux each asks the kernel for
SIGTERM when its parent goes (``PR_SET_PDEATHSIG``), and an exception or interrupt in the
caller (the CLI turns SIGTERM into one) terminates them before it propagates.
"""

from __future__ import annotations

import ctypes
import logging
import os
import signal
import socket
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from typing import Any

from ndo_pin.errors import InvalidInputError, MissingDependencyError

__all__ = ["DASK_HINT", "SCHEDULERS", "check_scheduler", "run_tasks"]

SCHEDULERS = ("serial", "processes", "local")
"""The named schedulers ``run_study`` takes; it also takes a Dask address (tcp://host:8786)
or an Executor."""
PROBE_TIMEOUT = 2.0
"""Seconds to wait for a TCP connection to a Dask scheduler's address before refusing it."""
DASK_HINT = (
    "the Dask schedulers need dask.distributed: pip install 'ndo_pin[dask]' (or pip install"
    " 'dask[distributed]')"
)


def check_scheduler(scheduler: str | Executor) -> None:
    """Refuse an unknown scheduler name, or a Dask one where Dask is not installed.

    Raises:
        InvalidInputError: neither a name of ``SCHEDULERS``, an address nor an Executor.
        MissingDependencyError: ``"local"`` or an address without ``dask.distributed``.
    """
    if isinstance(scheduler, Executor) or scheduler in ("serial", "processes"):
        return
    if not isinstance(scheduler, str) or (scheduler != "local" and "://" not in scheduler):
        raise InvalidInputError(
            f"expected a scheduler in {SCHEDULERS} or a Dask address like tcp://host:8786, got"
            f" {scheduler!r}"
        )
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise MissingDependencyError(DASK_HINT) from None
    if scheduler != "local":
        _probe(scheduler)


def _probe(address: str) -> None:
    """Refuse a ``tcp://`` or ``tls://`` address nothing listens on, within PROBE_TIMEOUT."""
    protocol, _, location = address.partition("://")
    if protocol not in ("tcp", "tls"):
        return  # other transports (ucx, inproc) are Dask's to check
    host, _, port = location.rpartition(":")
    host = host.strip("[]")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InvalidInputError(
            f"expected a Dask address like tcp://host:8786, got {address!r} (no host or port)"
        )
    try:
        with socket.create_connection((host, int(port)), timeout=PROBE_TIMEOUT):
            pass
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise InvalidInputError(
            f"expected a Dask scheduler listening at {address}, but it cannot be reached"
            f" ({reason}, {PROBE_TIMEOUT:g} s)"
        ) from None


def _dask(
    function: Callable, tasks: Sequence[tuple], scheduler: str, workers: int
) -> Iterator[tuple[int, Any]]:
    from distributed import Client, LocalCluster
    from distributed import as_completed as dask_completed

    if scheduler == "local":
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
    else:
        cluster = None
    try:
        with Client(cluster if cluster is not None else scheduler) as client:
            futures = {
                client.submit(function, *args, pure=False): i for i, args in enumerate(tasks)
            }
            for future in dask_completed(futures):
                yield futures[future], future.result()
    finally:
        if cluster is not None:
            cluster.close()


def _executor(
    function: Callable, tasks: Sequence[tuple], executor: Executor
) -> Iterator[tuple[int, Any]]:
    futures = {executor.submit(function, *args): i for i, args in enumerate(tasks)}
    try:
        for future in as_completed(futures):
            yield futures[future], future.result()
    finally:
        for future in futures:
            future.cancel()


def _processes(
    function: Callable, tasks: Sequence[tuple], workers: int
) -> Iterator[tuple[int, Any]]:
    pool = ProcessPoolExecutor(
        max_workers=workers, initializer=_die_with_parent, initargs=(os.getpid(),)
    )
    futures = {pool.submit(function, *args): i for i, args in enumerate(tasks)}
    try:
        for future in as_completed(futures):
            yield futures[future], future.result()
    except BaseException:  # an error, Ctrl-C, SIGTERM or the caller closing us early
        # Kill first, cancel nothing: the pool marks the pending futures broken itself
        # (cancelling them first makes Python 3.11's pool thread raise InvalidStateError).
        _terminate(pool)
        pool.shutdown(wait=True)
        raise
    pool.shutdown(wait=True)


def _die_with_parent(parent: int) -> None:  # pragma: no cover - runs in the worker
    """A pool worker's initializer: SIGTERM from the kernel when the parent exits (Linux)."""
    # A forked worker inherits the parent's handlers: SIGTERM must kill it, not raise in it.
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
        if os.getppid() != parent:  # the parent was gone before prctl: do not linger
            os._exit(1)


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop a pool's workers now rather than after their running tasks."""
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        if process.is_alive():
            process.terminate()
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.join(timeout=5.0)


def run_tasks(
    function: Callable,
    tasks: Sequence[tuple],
    scheduler: str | Executor = "serial",
    workers: int = 2,
) -> Iterator[tuple[int, Any]]:
    """``function(*args)`` for every args of ``tasks``, yielded as (index, result) when done.

    Args:
        function: a module-level function (it is pickled for processes and clusters).
        tasks: the argument tuples.
        scheduler: see the module docstring.
        workers: processes for ``"processes"`` and ``"local"``, ≥ 1.

    Raises:
        InvalidInputError, MissingDependencyError: see ``check_scheduler``.
    """
    check_scheduler(scheduler)
    if not (isinstance(workers, int) and workers >= 1):
        raise InvalidInputError(f"expected workers as an integer >= 1, got {workers!r}")
    if scheduler == "serial":
        for i, args in enumerate(tasks):
            yield i, function(*args)
    elif isinstance(scheduler, Executor):
        yield from _executor(function, tasks, scheduler)
    elif scheduler == "processes":
        yield from _processes(function, tasks, workers)
    else:
        yield from _dask(function, tasks, scheduler, workers)
