"""Running a sweep: a backend simulates, this process writes results as they arrive.

``run_sweep`` takes the output's lock, reuses every run already stored (in the output, in
``<out>.parts/`` or in orphan shards left by a killed invocation), sends the others to a
backend (``backends``: joblib's local workers by default, or a Dask cluster) that
streams their outcomes back, writes each one to its part file as soon as it arrives (the
parent never holds more than a few runs), then publishes the dataset atomically: one
file (``dataset.assembly``) or shards and an index (``dataset.shards``). Runs that no
longer belong to the config are dropped.

A run whose simulation diverges (``SimulationError``) or that the model refuses
(``ScenarioError`` from the quasi-static start) is stored with status ``failed``
and its error, and is not recomputed (the same inputs diverge again; ``retry_failed``
forces it). Any other exception, or a worker that dies, gives status ``error``: stored,
and recomputed by the next invocation. Progress goes to a ``SweepProgress``: one plain
line per run by default (``LogLines``, cron logs); the CLI gives a bar on a terminal.
``estimate_sweep`` says what an invocation would simulate (``_find_work``, the decision
``run_sweep`` takes) and what it would cost (``bearing sweep --dry-run``).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

# ``dataset`` imports its modules when first used: the workers, which import this module
# for ``simulate_run``, load neither h5py nor pandas
from . import dataset
from .dataset.status import DONE, ERROR, FAILED
from .sweep import Run, SweepPlan, plan_from_scenario

if TYPE_CHECKING:
    from .backends import Backend, Task


@dataclass
class Outcome:
    run_id: str
    status: str
    error: str
    wall_time_s: float
    result: object | None = None  # SimulationResult when done
    label: dict = field(default_factory=dict)

    def brief(self) -> str:
        """``<run id> <status> in <wall time> s`` (progress lines)."""
        return f"{self.run_id} {self.status} in {self.wall_time_s:.2f} s"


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


class SweepProgress(Protocol):
    """What ``run_sweep`` tells as it simulates: ``LogLines`` (the default) or a bar."""

    def start(self, total: int, simulated_s: float) -> None: ...
    def update(self, run: Run, outcome: Outcome) -> None: ...
    def close(self) -> None: ...


class LogLines:
    """One plain line per finished run through ``echo``, with an ETA from the simulated
    seconds still to do (cron logs): ``[3/8] run <id> done in 1.20 s, ETA 6 s``."""

    def __init__(self, echo: Callable[[str], None]):
        self.echo = echo

    def start(self, total: int, simulated_s: float) -> None:
        self.total = total
        self.done = 0
        self.simulated_total = simulated_s
        self.simulated_done = 0.0
        self.started = time.perf_counter()

    def eta_s(self) -> float | None:
        if not self.simulated_done:
            return None
        elapsed = time.perf_counter() - self.started
        return elapsed / self.simulated_done * (self.simulated_total - self.simulated_done)

    def update(self, run: Run, outcome: Outcome) -> None:
        self.done += 1
        self.simulated_done += run.simulated_s
        eta = self.eta_s()
        eta_text = "" if eta is None else f", ETA {format_duration(eta)}"
        line = f"[{self.done}/{self.total}] run {outcome.brief()}{eta_text}"
        if outcome.status != DONE:
            line += f": {outcome.error}"
        self.echo(line)

    def close(self) -> None:
        pass


def format_duration(seconds: float) -> str:
    """``42 s``, ``3 min 05 s``, ``2 h 07 min``; ``< 1 s`` for what rounds to 0 s but
    is not nothing."""
    if 0 < seconds < 0.5:
        return "< 1 s"
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


def _log(msg: str) -> None:
    print(msg, flush=True)


class Layout(Protocol):
    """How the runs of a dataset are stored: ``SingleFile`` or ``dataset.shards.ShardedOutput``."""

    output: Path

    def clean_temporaries(self) -> None: ...
    def existing(self) -> dict[str, dataset.Source]: ...
    def leftovers(self) -> dict[str, dataset.Source]: ...
    def state(self) -> dict | None: ...
    def matches(self, state: dict) -> bool: ...
    def add(self, record: dataset.RunRecord, samples: dict) -> dataset.Source: ...
    def publish(self, plan: SweepPlan, sources: dict[str, dataset.Source], command: str): ...


class SingleFile:
    """The whole dataset in one file (``dataset.assembly``): a part per run, one assembly
    at the end. Reads either layout, so that a sharded dataset can be turned into one file."""

    def __init__(self, output: Path):
        self.output = output

    def clean_temporaries(self) -> None:
        dataset.shards.clean_temporaries(self.output)

    def existing(self) -> dict[str, dataset.Source]:
        return dataset.shards.read_existing(self.output)

    def leftovers(self) -> dict[str, dataset.Source]:
        return dataset.shards.read_leftovers(self.output)

    def state(self) -> dict | None:
        return dataset.shards.stored_state(self.output)

    def matches(self, state: dict) -> bool:
        return state["shard_size"] == 0

    def add(self, record: dataset.RunRecord, samples: dict) -> dataset.Source:
        return dataset.Source(dataset.write_part(self.output, record, samples), "run", record)

    def publish(self, plan: SweepPlan, sources: dict[str, dataset.Source], command: str) -> None:
        dataset.assemble(self.output, plan, sources, command)
        dataset.remove_parts(self.output)
        dataset.shards.remove_unreferenced(self.output, keep=set())


def output_layout(output: Path, shard_size: int | None) -> Layout:
    """``shard_size``: runs per shard (0: one file; None: the layout already on disk)."""
    shards = dataset.shards
    if shard_size is None:
        shard_size = shards.read_index(output).shard_size if shards.is_index(output) else 0
    return shards.ShardedOutput(output, shard_size) if shard_size else SingleFile(output)


@dataclass
class _Stored:
    """What is on disk for an output: its runs, the runs a killed invocation left (parts,
    orphan shards), its state (config hash, run ids, shard size; None if no dataset) and
    whether it is stored in the layout asked for."""

    existing: dict[str, dataset.Source]
    leftovers: dict[str, dataset.Source]
    state: dict | None
    same_layout: bool


def _read_stored(layout: Layout, runs: bool = True) -> _Stored:
    """Read what ``layout`` holds (reads only). ``runs=False`` (``--recompute``) skips the
    runs: a dataset whose runs cannot be read can still be rebuilt."""
    try:
        existing = layout.existing() if runs else {}
    except (OSError, KeyError, ValueError) as exc:
        raise dataset.StoreError(
            f"{layout.output}: cannot read the runs of the existing dataset ({exc}); move it"
            " away, or rebuild it with --recompute"
        ) from None
    state = layout.state()
    leftovers = layout.leftovers() if runs else {}
    return _Stored(existing, leftovers, state, state is not None and layout.matches(state))


@dataclass
class _Work:
    """What an invocation finds: the runs it keeps and the runs it simulates."""

    sources: dict[str, dataset.Source]  # run id -> where its stored result is
    todo: list[Run]
    failed_before: list[tuple[str, str, str]]
    removed: int
    up_to_date: bool


def _find_work(plan: SweepPlan, stored: _Stored, recompute: bool, retry_failed: bool) -> _Work:
    """Which runs of ``plan`` are stored (in the output or left by a killed invocation)
    and may be kept, and which must be simulated: the one decision of ``run_sweep`` and of
    its dry run (``estimate_sweep``). ``recompute`` keeps nothing; a run stored as failed
    is kept unless ``retry_failed``; one stored as error is always simulated again."""
    existing = {} if recompute else stored.existing
    leftovers = {} if recompute else stored.leftovers
    state = stored.state

    def reusable(src: dataset.Source | None) -> bool:
        if src is None:
            return False
        status = src.record.status
        return status == DONE or (status == FAILED and not retry_failed)

    sources: dict[str, dataset.Source] = {}
    todo: list[Run] = []
    for run in plan.runs:
        src = existing.get(run.run_id)
        src = src if reusable(src) else leftovers.get(run.run_id)
        if reusable(src):
            sources[run.run_id] = src
        else:
            todo.append(run)
    wanted = set(plan.run_ids)
    up_to_date = (
        not todo
        and state is not None
        and not leftovers
        and not recompute
        and state["config_sha256"] == plan.config_sha256
        and state["run_ids"] == sorted(wanted)
        and stored.same_layout
    )
    return _Work(
        sources=sources,
        todo=todo,
        failed_before=[
            (rid, s.record.status, s.record.error)
            for rid, s in sources.items()
            if s.record.status != DONE
        ],
        removed=len(set(state["run_ids"]) - wanted) if state else 0,
        up_to_date=up_to_date,
    )


def run_sweep(
    plan: SweepPlan,
    output: Path,
    n_jobs: int = -1,
    command: str = "",
    recompute: bool = False,
    retry_failed: bool = False,
    scheduler: str | None = None,
    echo: Callable[[str], None] = _log,
    progress: SweepProgress | None = None,
    backend: Backend | None = None,
    task: Task | None = None,
    shard_size: int | None = None,
) -> SweepSummary:
    """Bring ``output`` up to date with ``plan`` (see the module docstring).

    ``backend`` simulates the runs (default: ``backends.open_backend`` of ``n_jobs`` and
    ``scheduler``, closed at the end); ``task`` simulates one run in a worker (default
    ``simulate_run``); ``shard_size`` spreads the runs over shard files (``dataset.shards``);
    ``progress`` is told of every finished run (default ``LogLines(echo)``).
    Raises ``dataset.LockedError`` if another invocation holds the output.
    """
    from .backends import open_backend

    output = Path(output)
    started = time.perf_counter()
    own_backend = backend is None
    if own_backend:
        backend = open_backend("local", scheduler, n_jobs, len(plan.runs))
    try:
        with dataset.OutputLock(output):
            layout = output_layout(output, shard_size)
            layout.clean_temporaries()
            stored = _read_stored(layout, runs=not recompute)
            work = _find_work(plan, stored, recompute, retry_failed)
            summary = SweepSummary(
                output,
                len(plan.runs),
                len(plan.runs) - len(work.todo),
                len(work.todo),
                list(work.failed_before),
                work.removed,
                work.up_to_date,
                0.0,
            )
            if not work.up_to_date:
                removed = f", {work.removed} no longer in the config (removed)"
                echo(
                    f"{plan.source}: {len(plan.runs)} run(s): {len(work.sources)} stored,"
                    f" {len(work.todo)} to simulate on {backend.describe(len(work.todo))}"
                    + (removed if work.removed else "")
                )
                summary.failed += _simulate(
                    work,
                    backend,
                    task or simulate_run,
                    layout,
                    progress or LogLines(echo),
                )
                layout.publish(plan, work.sources, command)
    finally:
        if own_backend:
            backend.close()
    summary.wall_time_s = time.perf_counter() - started
    return summary


def _simulate(
    work: _Work, backend: Backend, task: Task, layout: Layout, progress: SweepProgress
) -> list[tuple[str, str, str]]:
    """Simulate ``work.todo`` on ``backend``, storing each outcome as it arrives; returns
    the runs that did not finish (id, status, error)."""
    failed = []
    by_id = {r.run_id: r for r in work.todo}
    progress.start(len(work.todo), sum(r.simulated_s for r in work.todo))
    stored_runs = 0
    try:
        for outcome in _outcomes(work.todo, backend, task):
            run = by_id.pop(outcome.run_id, None)
            if run is None:  # a duplicate (a retried run that had finished): stored already
                continue
            record, samples = _record(run, outcome)
            stored = layout.add(record, samples)
            # the tables need the run's status, label and sizes; its scenario, parameters
            # and diagnostics are in the part: not kept, so memory does not grow with them
            work.sources[run.run_id] = dataclasses.replace(
                stored,
                record=dataclasses.replace(record, scenario_yaml="", parameters={}, diagnostics={}),
            )
            if outcome.status != DONE:
                failed.append((run.run_id, outcome.status, outcome.error))
            progress.update(run, outcome)
            del outcome, record, samples
            stored_runs += 1
            if stored_runs % 8 == 0:
                _trim_heap()
    finally:
        progress.close()
    _trim_heap()
    return failed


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


def _outcomes(todo: list[Run], backend: Backend, task: Task) -> Iterable[Outcome]:
    """Outcomes of ``todo``; a backend that breaks turns every unfinished run into an error."""
    pending = {r.run_id: r for r in todo}
    try:
        for outcome in backend.outcomes(todo, task):
            pending.pop(outcome.run_id, None)
            yield outcome
    except Exception as exc:  # noqa: BLE001 - e.g. joblib's TerminatedWorkerError
        message = f"worker failure: {type(exc).__name__}: {exc}"
        for rid in list(pending):
            yield Outcome(rid, ERROR, message, 0.0)


def _record(run: Run, outcome: Outcome) -> tuple[dataset.RunRecord, dict]:
    if outcome.status == DONE:
        result = outcome.result
        return dataset.record_from_result(run, result, outcome.wall_time_s), result.signals
    return dataset.record_from_failure(
        run, outcome.status, outcome.error, outcome.wall_time_s, outcome.label
    ), {}


# Wall seconds per simulated second (100 kHz, 6003 or 6205, one core of the development
# machine); the estimate uses the runs already stored in the output when there are some.
DEFAULT_WALL_PER_SIMULATED_S = 1.5


@dataclass(frozen=True)
class SweepEstimate:
    """The size of a plan and the cost of bringing an output up to date with it."""

    n_runs: int
    simulated_s: float  # every run, warm-up included
    n_samples: int  # of every channel of every run
    stored: dict[str, str]  # run id -> status of the runs already in the output
    n_todo: int  # runs the same invocation of run_sweep simulates (``_find_work``)
    todo_simulated_s: float
    wall_per_simulated_s: float
    measured_on: int  # stored runs the rate was measured on (0: the default rate)
    workers: int

    @property
    def float64_mb(self) -> float:
        """The samples' size before compression, MB."""
        return self.n_samples * 8 / 1e6

    @property
    def cpu_s(self) -> float:
        return self.wall_per_simulated_s * self.todo_simulated_s

    @property
    def wall_s(self) -> float:
        return self.cpu_s / self.workers


def estimate_sweep(
    plan: SweepPlan,
    output: Path | None = None,
    n_jobs: int = -1,
    recompute: bool = False,
    retry_failed: bool = False,
) -> SweepEstimate:
    """What ``run_sweep(plan, output, n_jobs, recompute=..., retry_failed=...)`` would
    simulate (the runs ``_find_work`` leaves to do) and about how long it would take on
    ``n_jobs`` workers (-1: all cores), from the rate of the runs already stored in
    ``output`` when there are some, even those ``recompute`` replaces (reads the output,
    writes nothing)."""
    from .limits import worker_count

    stored = _Stored({}, {}, None, True)
    if output is not None:
        layout = output_layout(Path(output), None)
        try:
            stored = _read_stored(layout)
        except dataset.StoreError:
            if not recompute:
                raise
            stored = _read_stored(layout, runs=False)  # rebuilt without reading its runs
    todo = _find_work(plan, stored, recompute, retry_failed).todo
    n_samples = sum(
        round(r.resolved["simulation"]["duration_s"] * r.resolved["sensor"]["sample_rate_hz"])
        * len(r.resolved["sensor"]["channels"])
        for r in plan.runs
    )
    done = [s.record for s in stored.existing.values() if s.record.status == DONE]
    rate, measured_on = DEFAULT_WALL_PER_SIMULATED_S, 0
    if done:
        by_id = {r.run_id: r for r in plan.runs}
        sim = sum(by_id[d.recording_id].simulated_s for d in done if d.recording_id in by_id)
        if sim > 0:
            rate = sum(d.wall_time_s for d in done if d.recording_id in by_id) / sim
            measured_on = len(done)
    return SweepEstimate(
        n_runs=len(plan.runs),
        simulated_s=sum(r.simulated_s for r in plan.runs),
        n_samples=n_samples,
        stored={rid: src.record.status for rid, src in stored.existing.items()},
        n_todo=len(todo),
        todo_simulated_s=sum(r.simulated_s for r in todo),
        wall_per_simulated_s=rate,
        measured_on=measured_on,
        workers=worker_count(n_jobs, max(1, len(todo))),  # as the local backend starts
    )


def write_simulation(output: Path, result, command: str = "", source: str = "") -> None:
    """Write one simulated run (``bearing simulate``) as a one-run dataset, the layout of
    a sweep, atomically."""
    from .scenario import Scenario

    output = Path(output)
    scenario = Scenario.model_validate(result.parameters["scenario"])
    plan = plan_from_scenario(scenario, result.scenario_yaml, source=source or output.stem)
    run = plan.runs[0]
    record = dataset.record_from_result(run, result, result.diagnostics.wall_time_s)
    dataset.assemble(output, plan, {}, command, fresh={run.run_id: (record, result.signals)})
