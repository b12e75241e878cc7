"""Dataset commands: ``bearing sweep``, ``validate``, ``schema`` and ``info``.

Exit codes: 0 all runs done, 1 some runs failed (recorded in the dataset), 2 bad input
(nothing created or modified), which includes an output another invocation is writing.
"""

from __future__ import annotations

import json
import shlex
import sys
from collections import Counter
from pathlib import Path

import typer

# Wall seconds per simulated second (100 kHz, 6003 or 6205, one core of the development
# machine); the dry run uses the runs already stored in the output when there are some.
DEFAULT_WALL_PER_SIMULATED_S = 1.5


def _fail(message: str, code: int = 2) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


def _command() -> str:
    return " ".join(shlex.quote(a) for a in ["bearing", *sys.argv[1:]])


def _console(stderr: bool = False):
    from rich.console import Console

    tty = (sys.stderr if stderr else sys.stdout).isatty()
    return Console(stderr=stderr, width=None if tty else 160, highlight=False)


def _load_plan(config: Path):
    from .scenario import ScenarioError
    from .sweep import load_plan

    try:
        return load_plan(config)
    except ScenarioError as exc:
        _fail(str(exc))


def _value(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    text = v if isinstance(v, str) else json.dumps(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _dry_run(plan, output: Path | None, n_jobs: int) -> None:
    from joblib import cpu_count
    from rich.table import Table

    from .dataset import shards
    from .dataset.status import DONE, ERROR

    stored: dict = {}
    if output is not None and output.exists():
        stored = shards.read_existing(output)
    console = _console()
    table = Table(title=f"{plan.source}: {len(plan.runs)} run(s)")
    for col in ["#", "run id", *plan.paths, "repeat", "seed", "stored"]:
        table.add_column(col, overflow="fold")
    shown = plan.runs if len(plan.runs) <= 200 else plan.runs[:100] + plan.runs[-100:]
    for i, run in enumerate(shown):
        if len(plan.runs) > 200 and i == 100:
            table.add_row("...", *[""] * (len(plan.paths) + 4))
        values = run.swept_values(plan.paths)
        src = stored.get(run.run_id)
        table.add_row(
            str(run.index),
            run.run_id,
            *[_value(values[p]) for p in plan.paths],
            str(run.repeat),
            str(run.seed),
            src.record.status if src else "",
        )
    console.print(table)
    simulated = sum(r.simulated_s for r in plan.runs)
    todo = [
        r for r in plan.runs if r.run_id not in stored or stored[r.run_id].record.status == ERROR
    ]
    todo_s = sum(r.simulated_s for r in todo)
    samples = sum(
        round(r.resolved["simulation"]["duration_s"] * r.resolved["sensor"]["sample_rate_hz"])
        * len(r.resolved["sensor"]["channels"])
        for r in plan.runs
    )
    done = [s.record for s in stored.values() if s.record.status == DONE]
    rate, basis = DEFAULT_WALL_PER_SIMULATED_S, "default rate"
    if done:
        by_id = {r.run_id: r for r in plan.runs}
        sim = sum(by_id[d.recording_id].simulated_s for d in done if d.recording_id in by_id)
        if sim > 0:
            rate = sum(d.wall_time_s for d in done if d.recording_id in by_id) / sim
            basis = f"measured on the {len(done)} stored run(s)"
    workers = cpu_count() if n_jobs <= 0 else n_jobs
    workers = max(1, min(workers, len(todo) or 1))
    cpu = rate * todo_s
    console.print(
        f"{len(plan.runs)} runs, {simulated:.3g} s simulated (warm-up included),"
        f" {samples:,} samples = {samples * 8 / 1e6:,.1f} MB of float64 before compression\n"
        f"to simulate: {len(todo)} run(s), {todo_s:.3g} s; estimated {_duration(cpu)} CPU,"
        f" about {_duration(cpu / workers)} on {workers} worker(s)"
        f" ({rate:.2f} s of wall time per simulated second, {basis})"
    )


def _duration(seconds: float) -> str:
    from .runner import _duration as fmt

    return fmt(seconds)


def register(app: typer.Typer) -> None:
    _register_sweep(app)
    _register_readers(app)


def _register_sweep(app: typer.Typer) -> None:
    @app.command()
    def sweep(
        config: Path = typer.Argument(..., help="config YAML: a scenario with a sweep: section"),
        output: Path = typer.Option(None, "-o", "--output", help="HDF5 dataset to write or update"),
        jobs: int = typer.Option(-1, "-j", "--jobs", help="worker processes (-1: all cores)"),
        dry_run: bool = typer.Option(
            False, "--dry-run", help="print the grid and the estimated cost; run nothing"
        ),
        recompute: bool = typer.Option(
            False, "--recompute", help="recompute every run, even those already stored"
        ),
        retry_failed: bool = typer.Option(
            False, "--retry-failed", help="recompute runs that failed (diverged) before"
        ),
        backend: str = typer.Option(
            "local",
            "--backend",
            help="local (joblib processes on this machine) or dask (a Dask cluster:"
            " --scheduler's, or a local one of -j workers); see docs/cluster.md",
        ),
        scheduler: str = typer.Option(
            None,
            "--scheduler",
            help="address of a Dask scheduler, e.g. tcp://HOST:8786 (implies --backend dask)",
        ),
        shard_size: int = typer.Option(
            None,
            "--shard-size",
            help="runs per shard file (data-00000.h5 ...) under a small index at -o;"
            " 0: one file (default: as the existing dataset, else one file)",
        ),
        progress: bool = typer.Option(
            None,
            "--progress/--no-progress",
            help="progress bar (default: when stderr is a terminal)",
        ),
    ):
        """Simulate every run of a sweep into one HDF5 dataset (resumes, updates in place).

        Runs already stored are kept, new or changed ones simulated, runs no longer in the
        config removed. Exit 0 all done, 1 some runs failed, 2 bad input.
        """
        from .dataset.safety import StoreError, check_writable, parts_dir
        from .runner import run_sweep

        plan = _load_plan(config)
        if output is None and not dry_run:
            _fail("give the dataset to write with -o/--output")
        if output is not None:
            try:
                check_writable(output, update=True)
            except StoreError as exc:
                _fail(str(exc))
        if jobs == 0:
            _fail("-j/--jobs must be a number of workers (or -1 for all cores), not 0")
        if dry_run:
            _dry_run(plan, output, jobs)
            return
        if shard_size is not None and shard_size < 0:
            _fail(f"--shard-size must be a number of runs >= 1 (or 0: one file), not {shard_size}")
        workers = _open_backend(backend, scheduler, jobs, len(plan.runs))
        try:
            summary = run_sweep(
                plan,
                output,
                command=_command(),
                recompute=recompute,
                retry_failed=retry_failed,
                tty=progress,
                backend=workers,
                shard_size=shard_size,
            )
        except StoreError as exc:
            _fail(str(exc))
        except KeyboardInterrupt:
            typer.echo(
                f"interrupted: the finished runs are kept in {parts_dir(output)};"
                " run the same command again to resume",
                err=True,
            )
            raise typer.Exit(130) from None
        finally:
            workers.close()
        _report(summary, plan, output)


def _open_backend(name: str, scheduler: str | None, jobs: int, n_runs: int):
    """The backend of ``sweep``, checked before any run is scheduled (exit 2 if not usable)."""
    from .backends import BackendError, open_backend

    try:
        return open_backend(name, scheduler, jobs, n_runs)
    except BackendError as exc:
        _fail(str(exc))


def _report(summary, plan, output: Path) -> None:
    """The closing lines of ``sweep``; exit 1 when some runs failed."""
    if summary.up_to_date:
        typer.echo(f"{output}: up to date ({summary.n_runs} runs); nothing recomputed")
    else:
        typer.echo(
            f"wrote {output}: {summary.n_runs} runs ({summary.computed} simulated,"
            f" {summary.reused} kept"
            + (f", {summary.removed} removed" if summary.removed else "")
            + f") in {_duration(summary.wall_time_s)}"
        )
    if summary.failed:
        by_id = {r.run_id: r for r in plan.runs}
        typer.echo(f"{len(summary.failed)} of {summary.n_runs} run(s) failed:", err=True)
        for rid, status, error in summary.failed:
            point = ", ".join(f"{k}={_value(v)}" for k, v in by_id[rid].point.items())
            typer.echo(f"  {rid} [{status}] {point}: {error}", err=True)
        raise typer.Exit(1)


def _register_readers(app: typer.Typer) -> None:
    @app.command()
    def validate(config: Path = typer.Argument(..., help="scenario or sweep YAML file")):
        """Check a scenario or sweep file without running it (exit 0 valid, 2 invalid)."""
        plan = _load_plan(config)
        if plan.spec is None:
            typer.echo(f"{config}: valid scenario (1 run)")
        else:
            swept = ", ".join(plan.paths) or "nothing"
            typer.echo(
                f"{config}: valid sweep: {len(plan.runs)} runs over {swept}"
                f" x {plan.spec.repeats} repeat(s)"
            )

    @app.command()
    def schema():
        """Print the JSON Schema of the scenario format (with sweep:) for editors."""
        typer.echo(json.dumps(json_schema(), indent=2))

    @app.command()
    def info(
        dataset: Path = typer.Argument(..., help="HDF5 dataset written by bearing"),
        all_rows: bool = typer.Option(False, "--all", help="list every run"),
    ):
        """Show the runs, labels, swept parameters and provenance of a dataset."""
        from rich.table import Table

        from .dataset.reader import open_dataset
        from .dataset.safety import StoreError
        from .dataset.status import DONE

        try:
            ds = open_dataset(dataset)
        except StoreError as exc:
            _fail(str(exc))
        except OSError as exc:
            _fail(f"{dataset}: cannot read: {exc}")
        runs, prov = ds.runs, ds.provenance
        console = _console()
        v = prov.get("versions", {})
        console.print(
            f"[bold]{dataset}[/bold]: dataset {prov.get('dataset')!r}, format"
            f" {prov.get('format')} v{prov.get('format_version')}"
        )
        console.print(f"  written {prov.get('created_utc')} by {prov.get('command')!r}")
        console.print(
            f"  bearing {v.get('bearing')}, python {v.get('python')}, numpy"
            f" {v.get('numpy')}, scipy {v.get('scipy')}, numba {v.get('numba')},"
            f" h5py {v.get('h5py')} (HDF5 {v.get('hdf5')}), pandas {v.get('pandas')}"
        )
        console.print(f"  config {prov.get('source')} (sha256 {prov.get('config_sha256')[:12]})")
        _print_shards(console, dataset)
        status = Counter(runs["status"])
        console.print(
            f"runs: {len(runs)} (" + ", ".join(f"{n} {s}" for s, n in sorted(status.items())) + ")"
        )
        labels = Counter(zip(runs["fault_type"], runs["fault_location"], strict=True))
        console.print(
            "labels: " + ", ".join(f"{t} @ {loc}: {n}" for (t, loc), n in sorted(labels.items()))
        )
        swept = prov.get("swept", {})
        for p in swept:
            values = sorted({_value(x) for x in runs[p]})
            shown = ", ".join(values[:12]) + (", ..." if len(values) > 12 else "")
            console.print(f"  {swept[p]}: {len(values)} value(s): {shown}")
        channels = Counter(ds.signals.table["channel"]) if len(ds.signals.table) else {}
        console.print(
            "channels: " + (", ".join(f"{c} ({n})" for c, n in channels.items()) or "none")
        )
        cols = [
            "recording_id",
            "status",
            "fault_type",
            "fault_location",
            "fault_size_mm",
            *swept,
            "repetition",
            "fs",
            "n_samples",
            "wall_time_s",
        ]
        table = Table()
        for c in cols:
            table.add_column(c, overflow="fold")
        rows = runs if all_rows or len(runs) <= 30 else runs.head(30)
        for _, r in rows.iterrows():
            table.add_row(*[_value(r[c].item() if hasattr(r[c], "item") else r[c]) for c in cols])
        console.print(table)
        if len(rows) < len(runs):
            console.print(f"... {len(runs) - len(rows)} more (--all lists them)")
        bad = runs[runs["status"] != DONE]
        for _, r in bad.iterrows():
            console.print(f"[red]{r['recording_id']} {r['status']}[/red]: {r['error']}")
        ds.close()


def _print_shards(console, dataset: Path) -> None:
    """The shard files of a sharded dataset (nothing for a one-file dataset)."""
    from .dataset import shards

    if shards.is_index(dataset):
        index = shards.read_index(dataset)
        console.print(
            f"  sharded: {len(index.files)} shard file(s) of up to {index.shard_size} runs"
            f" beside the index ({index.files[0] if index.files else '-'} ...)"
        )


def json_schema() -> dict:
    """JSON Schema of a scenario file, with the optional ``sweep:`` section."""
    from .scenario import Scenario
    from .sweep import SweepSpec

    schema = Scenario.model_json_schema()
    sweep = SweepSpec.model_json_schema()
    defs = schema.setdefault("$defs", {})
    defs.update(sweep.pop("$defs", {}))
    defs["SweepSpec"] = sweep
    schema.setdefault("properties", {})["sweep"] = {
        "$ref": "#/$defs/SweepSpec",
        "description": "optional: expand this scenario into a grid of runs (bearing sweep)",
    }
    # `bearing: 6003` (a catalogue name, a YAML string or number) is the short form of
    # `bearing: {catalog: 6003}` (``Scenario._bearing_name``)
    spec = schema["properties"]["bearing"]
    schema["properties"]["bearing"] = {
        "anyOf": [
            spec,
            {"type": ["string", "integer"], "description": "catalogue designation, e.g. 6003"},
        ]
    }
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    return schema
