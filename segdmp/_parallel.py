"""Spreading independent tasks over worker processes with Dask, the one way the kit does it.

:class:`WorkPool` runs a pure function over a list of argument tuples and yields the results to
the caller (the *client*) as they finish, in whatever order. Three ways to run, same results:

- ``jobs=1`` and no scheduler: in this process, one task after the other (no cluster);
- ``jobs=N``: an embedded :class:`distributed.LocalCluster` of ``N`` worker processes with one
  thread each, listening on 127.0.0.1 only, without a dashboard;
- ``scheduler="tcp://host:8786"`` (or the standard ``DASK_SCHEDULER_ADDRESS``): the workers of
  an existing Dask cluster, e.g. a ``dask scheduler`` / ``dask worker`` pair or a dask-jobqueue
  cluster on Slurm.

The results travel back to the client, which is the only one to write files: workers need no
shared file system, and a worker that dies (a crash in the physics engine, a node lost) has
written nothing; the scheduler runs its task again on another worker (up to Dask's
``distributed.scheduler.allowed-failures`` times), so no result is lost or delivered twice.

Stopping: Ctrl-C, or SIGTERM to the client while the pool is open, cancels every task that has
not finished and closes the embedded cluster; its worker processes also end by themselves when
their parent process ends, whatever the signal (Dask's nanny watches its parent).
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import Any

__all__ = ["ClusterError", "WorkPool", "CONNECT_TIMEOUT_S", "scheduler_from_environment"]

CONNECT_TIMEOUT_S = 5.0
"""How long to wait for an existing scheduler to answer before giving up with a clear error."""

_SIGTERM_EXIT_STATUS = 128 + signal.SIGTERM


class ClusterError(RuntimeError):
    """The cluster cannot be started or reached; the message names the address and the cause."""


def scheduler_from_environment() -> str | None:
    """The address in ``DASK_SCHEDULER_ADDRESS`` (Dask's own variable), or None."""
    address = os.environ.get("DASK_SCHEDULER_ADDRESS", "").strip()
    return address or None


class WorkPool:
    """Run a pure function over many argument tuples, on this process or on Dask workers.

    Parameters
    ----------
    jobs : int
        Worker processes of the embedded local cluster (1 = no cluster: in this process).
        Ignored when ``scheduler`` is given.
    scheduler : str, optional
        Address of an existing Dask scheduler; default ``DASK_SCHEDULER_ADDRESS`` when set.

    Examples
    --------
    >>> with WorkPool(jobs=2) as pool:  # doctest: +SKIP
    ...     for position, result in pool.map_unordered(pow, [(2, 3), (3, 2)]):
    ...         print(position, result)
    """

    def __init__(self, jobs: int = 1, scheduler: str | None = None) -> None:
        if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
            raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
        self.jobs = jobs
        self.scheduler = scheduler if scheduler is not None else scheduler_from_environment()
        self._cluster: Any = None
        self._client: Any = None
        self._previous_sigterm: Any = None
        self._sigterm_installed = False

    @property
    def in_process(self) -> bool:
        """True when tasks run in this process (``jobs=1``, no scheduler)."""
        return self.jobs == 1 and self.scheduler is None

    def describe(self) -> str:
        """One line saying where the tasks run."""
        if self.scheduler is not None:
            return f"the Dask scheduler at {self.scheduler}"
        if self.in_process:
            return "this process"
        return f"a local Dask cluster of {self.jobs} worker processes"

    def __enter__(self) -> WorkPool:
        self._install_sigterm_handler()
        try:
            if self.scheduler is not None:
                self._client = _connect(self.scheduler)
            elif not self.in_process:
                self._cluster, self._client = _local_cluster(self.jobs)
        except BaseException:
            self._restore_sigterm_handler()
            raise
        return self

    def __exit__(self, *exc_info) -> None:
        try:
            self.close()
        finally:
            self._restore_sigterm_handler()

    def close(self) -> None:
        """Close the client and the embedded cluster (its worker processes end)."""
        client, cluster = self._client, self._cluster
        self._client = self._cluster = None
        with _quiet_dask():
            if client is not None:
                with contextlib.suppress(Exception):
                    client.close(timeout=10)
            if cluster is not None:
                with contextlib.suppress(Exception):
                    cluster.close(timeout=10)

    def map_unordered(
        self,
        function: Callable[..., Any],
        arguments: Sequence[tuple],
        *,
        progress: bool = False,
        desc: str | None = None,
        unit: str = "task",
    ) -> Iterator[tuple[int, Any]]:
        """Yield ``(position, function(*arguments[position]))`` as each task finishes.

        ``function`` must be a pure function of its arguments (it and they are pickled to the
        workers). An exception in a task is raised here, and every other task is cancelled.
        """
        arguments = list(arguments)
        if not arguments:
            return
        bar = None
        if progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=len(arguments), desc=desc, unit=unit)
        try:
            if self._client is None:
                if not self.in_process:
                    raise RuntimeError("WorkPool.map_unordered needs `with WorkPool(...) as pool`")
                for position, args in enumerate(arguments):
                    result = function(*args)
                    if bar is not None:
                        bar.update(1)
                    yield position, result
                return
            yield from self._map_on_cluster(function, arguments, bar)
        finally:
            if bar is not None:
                bar.close()

    def _map_on_cluster(self, function, arguments, bar) -> Iterator[tuple[int, Any]]:
        from distributed import KilledWorker, as_completed

        futures = [self._client.submit(function, *args, pure=False) for args in arguments]
        position_of = {future.key: k for k, future in enumerate(futures)}
        try:
            for future in as_completed(futures, loop=self._client.loop):
                try:
                    result = future.result()
                except KilledWorker as err:
                    raise ClusterError(
                        f"task {position_of[future.key]} of {len(futures)} killed every worker "
                        f"that ran it ({err}); it crashes its process each time (run it with "
                        "jobs=1 to see why)"
                    ) from err
                position = position_of[future.key]
                futures[position] = None  # the scheduler may forget it
                future.release()
                if bar is not None:
                    bar.update(1)
                yield position, result
        except BaseException:
            pending = [f for f in futures if f is not None]
            with _quiet_dask(), contextlib.suppress(Exception):
                self._client.cancel(pending, force=True)
            raise

    def _install_sigterm_handler(self) -> None:
        if threading.current_thread() is not threading.main_thread():
            return
        self._previous_sigterm = signal.getsignal(signal.SIGTERM)

        def _stop(signum, frame):
            # Unwind like Ctrl-C: cancel the tasks, close the cluster, leave only whole files.
            raise SystemExit(_SIGTERM_EXIT_STATUS)

        signal.signal(signal.SIGTERM, _stop)
        self._sigterm_installed = True

    def _restore_sigterm_handler(self) -> None:
        if self._sigterm_installed:
            previous = self._previous_sigterm
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)
            self._sigterm_installed = False
            self._previous_sigterm = None


@contextlib.contextmanager
def _quiet_dask() -> Iterator[None]:
    """Keep Dask's shutdown chatter (closed streams of cancelled tasks) off the user's screen."""
    loggers = [logging.getLogger(name) for name in ("distributed", "tornado")]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels, strict=True):
            logger.setLevel(level)


def _connect(address: str):
    from distributed import Client

    try:
        with _quiet_dask():
            return Client(address, timeout=f"{CONNECT_TIMEOUT_S}s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as err:
        raise ClusterError(
            f"no Dask scheduler answers at {address!r} within {CONNECT_TIMEOUT_S:g} s ({err}); "
            "start one with `dask scheduler`, or run without --scheduler (and unset "
            "DASK_SCHEDULER_ADDRESS) to use a local cluster"
        ) from err


def _local_cluster(jobs: int):
    from distributed import Client, LocalCluster

    try:
        with _quiet_dask():
            cluster = LocalCluster(
                n_workers=jobs,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                # The scheduler serves HTTP even without a dashboard, on all interfaces at
                # :8787 unless told otherwise.
                dashboard_address="127.0.0.1:0",
                scheduler_kwargs={"dashboard": False},
                silence_logs=logging.ERROR,
            )
            client = Client(cluster, set_as_default=False)
    except (OSError, TimeoutError) as err:
        raise ClusterError(f"cannot start a local Dask cluster of {jobs} workers ({err})") from err
    return cluster, client
