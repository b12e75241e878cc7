"""Running a sweep: joblib workers, results written as they arrive, resume and update.

``run_sweep`` takes the output's lock, reuses every run already stored (in the output or
in ``<out>.parts/`` left by a killed invocation), sends the others to joblib
(``return_as="generator_unordered"``: each result is written to its part file as soon as
it arrives, so the parent never holds more than a few runs), then assembles the dataset
atomically (see ``store``). Runs that no longer belong to the config are dropped.

A run whose simulation diverges (``SimulationError``) or that the model refuses
(``ScenarioError`` from the quasi-static start) is stored with status ``failed``
and its error, and is not recomputed (the same inputs diverge again; ``retry_failed``
forces it). Any other exception, or a worker that dies, gives status ``error``: stored,
and recomputed by the next invocation. Progress goes to a rich bar on a terminal and
to one plain line per run otherwise (cron logs).
"""

from __future__ import annotations

import os
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .sweep import Run, SweepPlan

if TYPE_CHECKING:
    from . import store

# Run statuses (the same strings as ``DONE`` ...). This module imports ``store`` (h5py,
# pandas) only in the parent: workers import it for ``simulate_run`` and need neither.
DONE, FAILED, ERROR = "done", "failed", "error"


@dataclass
class Outcome:
    run_id: str
    status: str
    error: str
    wall_time_s: float
    result: object | None = None  # SimulationResult when done
    label: dict = field(default_factory=dict)


def _watch_parent(parent_pid: int) -> None:
    """Initializer of the loky workers: exit when the parent ``parent_pid`` dies (after a
    SIGKILL of the parent, loky workers would otherwise linger for minutes)."""
    if os.getppid() != parent_pid:
        os._exit(1)  # the parent died while this worker was starting

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="bearing-parent-watchdog", daemon=True).start()


def simulate_run(run_id: str, resolved: dict) -> Outcome:
    """Simulate one run (in a worker); never raises."""
    from .faults import scenario_label
    from .result import SimulationError
    from .scenario import Scenario, ScenarioError
    from .simulation import simulate

    started = time.perf_counter()
    label: dict = {}
    try:
        scenario = Scenario.model_validate(resolved)
        label = scenario_label(scenario.faults, scenario.operating.unbalance_n)
        result = simulate(scenario)
        result.extras = {}  # not stored: keep the transfer to the parent small
        return Outcome(run_id, DONE, "", time.perf_counter() - started, result, label)
    except (SimulationError, ScenarioError) as exc:
        # deterministic: a diverging run, or one the model refuses (loads beyond the
        # elastic range, no static equilibrium), fails the same way every time
        return Outcome(run_id, FAILED, str(exc), time.perf_counter() - started, label=label)
    except Exception as exc:  # noqa: BLE001 - recorded, the sweep goes on
        return Outcome(
            run_id,
            ERROR,
            f"{type(exc).__name__}: {exc}",
            time.perf_counter() - started,
            label=label,
        )


@dataclass
class SweepSummary:
    output: Path
    n_runs: int
    reused: int
    computed: int
    failed: list[tuple[str, str, str]]  # (run_id, status, error)
    removed: int
    up_to_date: bool
    wall_time_s: float

    @property
    def exit_code(self) -> int:
        return 1 if self.failed else 0


def _execute(runs: list[Run], n_jobs: int, scheduler: str | None) -> Iterator[Outcome]:
    from joblib import Parallel, delayed, parallel_config

    if n_jobs == 1 and scheduler is None:
        for run in runs:  # in process: no worker start-up, same numbers
            yield simulate_run(run.run_id, run.resolved)
        return
    tasks = (delayed(simulate_run)(r.run_id, r.resolved) for r in runs)
    if scheduler is not None:
        from dask.distributed import Client

        with Client(scheduler), parallel_config(backend="dask"):
            yield from Parallel(return_as="generator_unordered")(tasks)
        return
    # every worker watches the parent from its start (see ``_watch_parent``)
    with parallel_config(backend="loky", initializer=_watch_parent, initargs=(os.getpid(),)):
        yield from Parallel(
            n_jobs=n_jobs, return_as="generator_unordered", pre_dispatch="2*n_jobs"
        )(tasks)


class Progress:
    """A rich progress bar on a terminal, plain log lines otherwise."""

    def __init__(
        self, total: int, simulated_s: float, tty: bool | None, echo: Callable[[str], None]
    ):
        self.total = total
        self.done = 0
        self.simulated_total = simulated_s
        self.simulated_done = 0.0
        self.started = time.perf_counter()
        self.echo = echo
        self.tty = sys.stderr.isatty() if tty is None else tty
        self._bar = None
        if self.tty and total:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(
                TextColumn("simulating"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                TextColumn("{task.fields[last]}"),
                console=Console(stderr=True),
                transient=False,
            )
            self._bar.start()
            self._task = self._bar.add_task("runs", total=total, last="")

    def eta_s(self) -> float | None:
        if not self.simulated_done:
            return None
        elapsed = time.perf_counter() - self.started
        return elapsed / self.simulated_done * (self.simulated_total - self.simulated_done)

    def update(self, run: Run, outcome: Outcome) -> None:
        self.done += 1
        self.simulated_done += run.simulated_s
        text = f"{outcome.run_id} {outcome.status} in {outcome.wall_time_s:.2f} s"
        if self._bar is not None:
            self._bar.update(self._task, advance=1, last=text)
            if outcome.status != DONE:
                self._bar.console.print(f"run {outcome.run_id} {outcome.status}: {outcome.error}")
            return
        eta = self.eta_s()
        eta_text = "" if eta is None else f", ETA {_duration(eta)}"
        line = f"[{self.done}/{self.total}] run {text}{eta_text}"
        if outcome.status != DONE:
            line += f": {outcome.error}"
        self.echo(line)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


def _log(msg: str) -> None:
    print(msg, flush=True)


def run_sweep(
    plan: SweepPlan,
    output: Path,
    n_jobs: int = -1,
    command: str = "",
    recompute: bool = False,
    retry_failed: bool = False,
    scheduler: str | None = None,
    tty: bool | None = None,
    echo: Callable[[str], None] = _log,
) -> SweepSummary:
    """Bring ``output`` up to date with ``plan`` (see the module docstring).

    Raises ``store.LockedError`` if another invocation holds the output.
    """
    from joblib import cpu_count

    from . import store

    output = Path(output)
    started = time.perf_counter()
    if n_jobs is None or n_jobs <= 0:
        n_jobs = max(1, cpu_count() + 1 + n_jobs) if n_jobs else 1
    with store.OutputLock(output):
        store.clean_temporaries(output)
        try:
            existing = {} if recompute else store.read_existing(output)
        except (OSError, KeyError, ValueError) as exc:
            raise store.StoreError(
                f"{output}: cannot read the runs of the existing dataset ({exc}); move it"
                " away, or rebuild it with --recompute"
            ) from None
        parts = {} if recompute else store.read_parts(output)
        state = store.stored_state(output)

        def reusable(src: store.Source | None) -> bool:
            if src is None:
                return False
            status = src.record.status
            return status == DONE or (status == FAILED and not retry_failed)

        sources: dict[str, store.Source] = {}
        todo: list[Run] = []
        for run in plan.runs:
            src = existing.get(run.run_id)
            src = src if reusable(src) else parts.get(run.run_id)
            if reusable(src):
                sources[run.run_id] = src
            else:
                todo.append(run)
        wanted = set(plan.run_ids)
        removed = len(set(state["run_ids"]) - wanted) if state else 0
        failed_before = [
            (rid, s.record.status, s.record.error)
            for rid, s in sources.items()
            if s.record.status != DONE
        ]
        up_to_date = (
            not todo
            and state is not None
            and not parts
            and not recompute
            and state["config_sha256"] == plan.config_sha256
            and state["run_ids"] == sorted(wanted)
        )
        if up_to_date:
            return SweepSummary(
                output,
                len(plan.runs),
                len(sources),
                0,
                failed_before,
                0,
                True,
                time.perf_counter() - started,
            )
        echo(
            f"{plan.source}: {len(plan.runs)} run(s): {len(sources)} stored,"
            f" {len(todo)} to simulate on {min(n_jobs, max(1, len(todo)))} worker(s)"
            + (f", {removed} no longer in the config (removed)" if removed else "")
        )
        failed = list(failed_before)
        by_id = {r.run_id: r for r in todo}
        progress = Progress(len(todo), sum(r.simulated_s for r in todo), tty, echo)
        try:
            for outcome in _outcomes(todo, n_jobs, scheduler):
                run = by_id.pop(outcome.run_id)
                record, samples = _record(run, outcome)
                path = store.write_part(output, record, samples)
                sources[run.run_id] = store.Source(path, "run", record)
                if outcome.status != DONE:
                    failed.append((run.run_id, outcome.status, outcome.error))
                progress.update(run, outcome)
                del outcome, record, samples
                if progress.done % 8 == 0:
                    _trim_heap()
        finally:
            progress.close()
        _trim_heap()
        store.assemble(output, plan, sources, command)
        store.remove_parts(output)
    return SweepSummary(
        output,
        len(plan.runs),
        len(plan.runs) - len(todo),
        len(todo),
        failed,
        removed,
        False,
        time.perf_counter() - started,
    )


def _trim_heap() -> None:
    """Give the heap freed by received results back to the system (glibc only): keeps the
    parent's resident size flat over long sweeps."""
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        libc.malloc_trim(0)
    except (OSError, AttributeError):
        pass


def _outcomes(todo: list[Run], n_jobs: int, scheduler: str | None) -> Iterable[Outcome]:
    """Outcomes of ``todo``; a dead worker turns every unfinished run into an error."""
    pending = {r.run_id: r for r in todo}
    try:
        for outcome in _execute(todo, min(n_jobs, max(1, len(todo))), scheduler):
            pending.pop(outcome.run_id, None)
            yield outcome
    except Exception as exc:  # noqa: BLE001 - e.g. joblib's TerminatedWorkerError
        message = f"worker failure: {type(exc).__name__}: {exc}"
        for rid in list(pending):
            yield Outcome(rid, ERROR, message, 0.0)


def _record(run: Run, outcome: Outcome) -> tuple[store.RunRecord, dict]:
    from . import store

    if outcome.status == DONE:
        result = outcome.result
        return store.record_from_result(run, result, outcome.wall_time_s), result.signals
    return store.record_from_failure(
        run, outcome.status, outcome.error, outcome.wall_time_s, outcome.label
    ), {}
