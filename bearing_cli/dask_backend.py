"""Sweeps on a Dask cluster: workers simulate, the parent (the one writer) stores.

``DaskBackend.outcomes`` submits one future per run (the function by reference, the
run's id and resolved scenario as arguments: a few kB, never compiled code or arrays)
and collects them as they complete (``distributed.wait(..., "FIRST_COMPLETED")``):

* **streaming**: each outcome is handed to the writer as soon as its run finishes; the
  future is released at once, so a result never stays on a worker or in the client;
* **back-pressure**: at most ``IN_FLIGHT_PER_THREAD`` futures per worker thread are
  submitted at a time, the next run only when one finishes: the client's memory does
  not grow with the size of the sweep (``scripts/bench_dask.py`` measures it);
* **lost workers**: a worker that dies (SIGKILL, a segfault, memory blown) takes the
  runs it held with it: the one running and the one queued beside it. The scheduler
  gives them up (``KilledWorker``: a started local cluster is told to at the first
  death, ``allowed_failures=0``; an existing cluster after its
  ``distributed.scheduler.allowed-failures`` + 1 deaths). Once every other run is done,
  each such run is tried again *alone* (one future in the cluster), up to
  ``max_tries`` tries in all: a bystander finishes, the run
  that kills its workers by itself is stored as ``error`` (recomputed by the next
  invocation) instead of looping forever. A cluster left without any worker for
  ``WORKER_WAIT_S`` ends the sweep: the runs not done are stored as ``error``.

Workers import ``bearing_cli`` themselves and keep the compiled kernel for the whole
sweep (numba's cache beside the installed package; a worker compiles or loads it on its
first run). The result goes back to the client pickled (samples as numpy buffers).

Before anything is scheduled, ``connect`` and ``start_local`` check the cluster: a
scheduler that does not answer within the connect timeout (Dask's
``distributed.comm.timeouts.connect``, e.g. ``DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT=5s``),
a scheduler without workers, or workers that cannot import ``bearing_cli`` (or run
another version of it) raise ``BackendError`` with one line.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING

import dask
from distributed import Client, Future, KilledWorker, LocalCluster, wait

from .backends import BackendError, Task

if TYPE_CHECKING:
    from .runner import Outcome
    from .sweep import Run

MAX_TRIES = 3  # workers a run may take down with it before it is stored as error
IN_FLIGHT_PER_THREAD = 2  # futures submitted per worker thread (one running, one queued)
WORKER_WAIT_S = 30.0  # a cluster without workers: how long to wait for one
# Dask's statistical profiler samples the worker threads every 10 ms; a numba kernel
# holds the GIL, and the sampling slowed the runs by 15-30 % (scripts/bench_dask.py)
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}
POLL_S = 2.0  # how often a waiting client checks that the cluster still has workers


def worker_probe() -> dict[str, str]:
    """Run on every worker before the sweep: import the simulation (numba, the kernel's
    module) and say which version of bearing it is."""
    import bearing_cli
    from bearing_cli import simulation  # noqa: F401 - the import is the check

    return {"bearing": bearing_cli.__version__}


def _connect_timeout_s() -> float:
    from dask.utils import parse_timedelta

    return float(parse_timedelta(dask.config.get("distributed.comm.timeouts.connect")))


class DaskBackend:
    """Runs simulated on the workers of ``client``'s cluster (see the module docstring).

    ``cluster``: a cluster this backend started and shuts down in ``close``.
    """

    def __init__(
        self, client: Client, cluster: LocalCluster | None = None, max_tries: int = MAX_TRIES
    ):
        self.client = client
        self.cluster = cluster
        self.max_tries = max_tries
        self._no_workers_since: float | None = None
        # the most futures this backend held at once (back-pressure, for diagnostics)
        self.peak_in_flight = 0

    @classmethod
    def connect(cls, address: str, timeout_s: float | None = None) -> DaskBackend:
        """Connect to the scheduler at ``address`` and check its workers."""
        timeout_s = _connect_timeout_s() if timeout_s is None else timeout_s
        try:
            client = Client(address, timeout=timeout_s, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise BackendError(
                f"--scheduler {address}: cannot reach the Dask scheduler within"
                f" {timeout_s:g} s ({why}); nothing was run"
            ) from None
        backend = cls(client)
        backend._checked(f"the Dask cluster at {address}")
        return backend

    @classmethod
    def start_local(cls, n_workers: int, max_tries: int = MAX_TRIES) -> DaskBackend:
        """A cluster of ``n_workers`` single-threaded worker processes on loopback."""
        with dask.config.set(WORKER_CONFIG):  # the nannies pass it to their workers
            cluster = LocalCluster(
                n_workers=n_workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=logging.ERROR,
                # a worker's death fails its runs at once; the backend retries them
                scheduler_kwargs={"allowed_failures": 0},
            )
        backend = cls(Client(cluster, set_as_default=False), cluster, max_tries)
        backend._checked("the local Dask cluster")
        return backend

    def _checked(self, where: str) -> None:
        try:
            self.check_workers(where)
        except BaseException:
            self.close()
            raise

    def check_workers(self, where: str = "the Dask cluster", wait_s: float = WORKER_WAIT_S):
        """``BackendError`` unless every worker imports this version of ``bearing_cli``."""
        import bearing_cli

        try:
            self.client.wait_for_workers(1, timeout=wait_s)
        except (TimeoutError, OSError):
            raise BackendError(f"{where} has no workers (waited {wait_s:g} s)") from None
        answers = self.client.run(worker_probe, on_error="return")
        broken = {a: v for a, v in answers.items() if isinstance(v, BaseException)}
        if broken:
            address, exc = next(iter(broken.items()))
            raise BackendError(
                f"{len(broken)} of {len(answers)} worker(s) of {where} cannot import bearing"
                f" ({address}: {_one_line(exc)}); install bearing on every worker"
            )
        others = {a: v["bearing"] for a, v in answers.items()}
        wrong = {a: v for a, v in others.items() if v != bearing_cli.__version__}
        if wrong:
            address, version = next(iter(wrong.items()))
            raise BackendError(
                f"{len(wrong)} of {len(answers)} worker(s) of {where} run bearing {version}"
                f" ({address}), this process {bearing_cli.__version__}: the numbers could"
                " differ; install the same version everywhere"
            )

    def threads(self) -> int:
        return max(1, sum(self.client.nthreads().values()))

    def describe(self, n_runs: int) -> str:
        workers = len(self.client.nthreads())
        where = self.client.scheduler.address
        return f"{workers} Dask worker(s), {self.threads()} thread(s) at {where}"

    def outcomes(self, runs: Sequence[Run], task: Task) -> Iterator[Outcome]:
        from .runner import ERROR, Outcome

        suspects: list[Run] = []
        yield from self._stream(runs, task, IN_FLIGHT_PER_THREAD * self.threads(), suspects, "")
        # A worker that dies takes every run it holds with it, the culprit and the runs
        # queued beside it alike: each suspect runs again alone (one future in the
        # cluster), so that only a run that kills its workers by itself is given up.
        for run in suspects:
            for attempt in range(2, self.max_tries + 1):
                self._await_workers()
                again: list[Run] = []
                yield from self._stream([run], task, 1, again, f"-try{attempt}")
                if not again:
                    break
            else:
                yield Outcome(
                    run.run_id,
                    ERROR,
                    f"the run killed its worker {self.max_tries} times (KilledWorker), also"
                    " when run alone; given up, recomputed by the next invocation",
                    0.0,
                )

    def _stream(
        self, runs: Sequence[Run], task: Task, in_flight: int, killed: list[Run], suffix: str
    ) -> Iterator[Outcome]:
        """Outcomes of ``runs``, at most ``in_flight`` futures at a time; the runs whose
        worker died (``KilledWorker``) are appended to ``killed`` instead."""
        from .runner import ERROR, Outcome

        queue = iter(runs)
        pending: dict[Future, Run] = {}

        def refill() -> None:
            while len(pending) < in_flight:
                run = next(queue, None)
                if run is None:
                    return
                key = f"bearing-run-{run.run_id}{suffix}"
                pending[self.client.submit(task, run.run_id, run.resolved, key=key)] = run
                self.peak_in_flight = max(self.peak_in_flight, len(pending))

        refill()
        while pending:
            try:
                with self.client.as_current():  # ``wait`` asks for the current client
                    done, _ = wait(list(pending), timeout=POLL_S, return_when="FIRST_COMPLETED")
            except TimeoutError:
                self._check_alive()
                continue
            for future in done:
                run = pending.pop(future)
                outcome = None
                try:
                    outcome = future.result()
                except KilledWorker:
                    killed.append(run)
                except Exception as exc:  # noqa: BLE001 - recorded; the sweep goes on
                    outcome = Outcome(run.run_id, ERROR, f"dask: {_one_line(exc)}", 0.0)
                future.release()
                del future
                refill()
                if outcome is not None:
                    yield outcome
            del done

    def _check_alive(self) -> None:
        """``BackendError`` when the cluster has had no worker for ``WORKER_WAIT_S``."""
        if self.client.nthreads():
            self._no_workers_since = None
            return
        now = time.monotonic()
        self._no_workers_since = self._no_workers_since or now
        if now - self._no_workers_since > WORKER_WAIT_S:
            raise BackendError(f"the Dask cluster has had no workers for {WORKER_WAIT_S:g} s")

    def _await_workers(self) -> None:
        """Wait up to ``WORKER_WAIT_S`` for a worker (the last one may have just died)."""
        try:
            self.client.wait_for_workers(1, timeout=WORKER_WAIT_S)
        except (TimeoutError, OSError):
            raise BackendError(
                f"the Dask cluster has had no workers for {WORKER_WAIT_S:g} s"
            ) from None

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__
