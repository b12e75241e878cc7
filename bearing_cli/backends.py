"""Where the runs of a sweep are simulated: a backend turns runs into outcomes.

A backend has one job: given the runs still to simulate and the function that simulates
one run in a worker (``task(run_id, resolved) -> Outcome``, by default
``runner.simulate_run``), yield each run's outcome as soon as it is known, in any order.
The parent (``runner.run_sweep``) is the only writer: it stores every outcome as it
arrives, so a backend never touches the dataset.

Two backends:

* ``LocalBackend`` (the default): joblib's loky processes on this machine, or the
  parent process itself for ``-j 1``;
* ``DaskBackend`` (``bearing_cli.dask_backend``): the workers of a Dask cluster, an
  existing one (``--scheduler tcp://HOST:8786``) or a local one started for the sweep.

``open_backend`` makes the one the command line asks for and checks it before any run is
scheduled (``BackendError``: an unreachable scheduler, workers without ``bearing``).
Both give the same numbers: a run's seed and id depend on the run alone
(``bearing_cli.sweep``), never on the worker or the order.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from .runner import Outcome
    from .sweep import Run

Task = Callable[[str, dict], "Outcome"]

BACKENDS = ("local", "dask")


class BackendError(Exception):
    """The backend cannot be used; the message is one line meant for the user's screen."""


class Backend(Protocol):
    def outcomes(self, runs: Sequence[Run], task: Task) -> Iterator[Outcome]:
        """The outcome of every run of ``runs``, as each finishes (any order)."""

    def describe(self, n_runs: int) -> str:
        """Where ``n_runs`` runs will be simulated, e.g. ``2 worker(s)``."""

    def close(self) -> None:
        """Release the workers (a local cluster is shut down)."""


def _watch_parent(parent_pid: int) -> None:
    """Initializer of the loky workers: exit when the parent ``parent_pid`` dies (after a
    SIGKILL of the parent, loky workers would otherwise linger for minutes)."""
    import threading
    import time

    if os.getppid() != parent_pid:
        os._exit(1)  # the parent died while this worker was starting

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="bearing-parent-watchdog", daemon=True).start()


class LocalBackend:
    """joblib's loky workers on this machine (``n_jobs == 1``: this process)."""

    def __init__(self, n_jobs: int = -1):
        self.n_jobs = n_jobs if n_jobs else 1  # as asked: -1 all cores, -2 all but one

    def describe(self, n_runs: int) -> str:
        return f"{self._workers(n_runs)} worker(s)"

    def _workers(self, n_runs: int) -> int:
        from .limits import worker_count

        return worker_count(self.n_jobs, max(1, n_runs))

    def outcomes(self, runs: Sequence[Run], task: Task) -> Iterator[Outcome]:
        from joblib import Parallel, delayed, parallel_config

        n_jobs = self._workers(len(runs))
        if n_jobs == 1:
            for run in runs:  # in process: no worker start-up, same numbers
                yield task(run.run_id, run.resolved)
            return
        tasks = (delayed(task)(r.run_id, r.resolved) for r in runs)
        # every worker watches the parent from its start (see ``_watch_parent``)
        with parallel_config(backend="loky", initializer=_watch_parent, initargs=(os.getpid(),)):
            yield from Parallel(
                n_jobs=n_jobs, return_as="generator_unordered", pre_dispatch="2*n_jobs"
            )(tasks)

    def close(self) -> None:
        pass


def open_backend(
    name: str = "local",
    scheduler: str | None = None,
    n_jobs: int = -1,
    n_runs: int | None = None,
) -> Backend:
    """The backend of the command line, checked (``BackendError`` when it cannot be used).

    ``scheduler`` alone means the Dask backend on that cluster (the ``--scheduler``
    shorthand); ``dask`` without a scheduler starts a local cluster of ``n_jobs`` worker
    processes (at most ``n_runs``).
    """
    if scheduler is not None and name == "local":
        name = "dask"
    if name not in BACKENDS:
        raise BackendError(f"--backend {name!r}: unknown backend; use one of {', '.join(BACKENDS)}")
    if name == "local":
        return LocalBackend(n_jobs)
    try:
        from . import dask_backend
    except ImportError:
        raise BackendError(
            "--backend dask needs dask.distributed: pip install 'bearing[cluster]'"
        ) from None
    if scheduler is not None:
        return dask_backend.DaskBackend.connect(scheduler)
    from .limits import worker_count

    return dask_backend.DaskBackend.start_local(worker_count(n_jobs or 1, max(1, n_runs or 1)))
