"""The ``bearing`` command line: a thin layer over the library API.

Exit codes: 0 done, 1 some runs failed (or the simulation diverged), 2 bad input.
Commands of other modules register themselves through ``register(app)`` functions listed
in ``_COMMAND_MODULES``.
"""

from __future__ import annotations

import contextlib
import importlib
import math
import sys
import time
from pathlib import Path

import typer

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Synthetic vibration datasets of ball bearings with and without faults.",
)

EXIT_FAILED_RUNS = 1
EXIT_BAD_INPUT = 2


def _print_version(value: bool) -> None:
    if value:
        from importlib.metadata import PackageNotFoundError, version

        try:
            typer.echo(f"bearing {version('bearing')}")
        except PackageNotFoundError:  # run from a source tree that is not installed
            from . import __version__

            typer.echo(f"bearing {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: bool = typer.Option(
        False, "--version", callback=_print_version, is_eager=True, help="print the version"
    ),
) -> None:
    """Synthetic vibration datasets of ball bearings with and without faults."""


def fail(message: str, code: int = EXIT_BAD_INPUT) -> None:
    """Print ``message`` on stderr and leave with ``code`` (2: bad input)."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def _progress(task: str):
    """A progress callback: a rich bar on a terminal, a plain line every 10 s otherwise."""
    if sys.stderr.isatty():
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        with Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            TimeRemainingColumn(),
            transient=True,
        ) as bar:
            handle = bar.add_task(task, total=1.0)
            yield lambda fraction: bar.update(handle, completed=fraction)
        return
    started = last = time.monotonic()

    def report(fraction: float) -> None:
        nonlocal last
        now = time.monotonic()
        if now - last >= 10.0:
            last = now
            typer.echo(f"{task}: {100 * fraction:.0f} % after {now - started:.0f} s", err=True)

    yield report


@app.command()
def simulate(
    config: Path = typer.Argument(..., help="scenario YAML file"),
    output: Path = typer.Option(..., "-o", "--output", help="HDF5 file to write"),
    force: bool = typer.Option(False, "--force", help="overwrite an existing output file"),
):
    """Simulate one scenario and write its signals, label and metadata to HDF5."""
    from . import dataset
    from .result import SimulationError
    from .runner import write_simulation
    from .scenario import ScenarioError, read_scenario
    from .simulation import simulate as run_simulation

    with contextlib.ExitStack() as stack:
        try:
            scenario, text = read_scenario(config)
            dataset.check_writable(output, overwrite=force)
            # held from before the simulation to the rename: a running sweep (or another
            # simulate) on the same output makes this one stop at once, not at the end
            stack.enter_context(dataset.OutputLock(output))
        except (ScenarioError, dataset.StoreError) as exc:
            fail(str(exc))
        try:
            with _progress(f"simulating {scenario.simulation.duration_s:g} s") as report:
                result = run_simulation(scenario, scenario_yaml=text, progress=report)
        except ScenarioError as exc:  # refused by the model (e.g. loads beyond its range)
            fail(f"{config}: {exc}")
        except SimulationError as exc:
            fail(f"{config}: {exc}", EXIT_FAILED_RUNS)
        try:
            write_simulation(output, result, command=" ".join(["bearing", *sys.argv[1:]]))
        except (dataset.StoreError, OSError) as exc:
            fail(f"{output}: cannot write the dataset: {exc}")
    d = result.diagnostics
    typer.echo(
        f"wrote {output}: {len(result.signals)} channel(s) x {result.n_samples} samples at"
        f" {result.sample_rate_hz:g} Hz; label {result.label['fault_type']};"
        f" cage {d.mean_cage_speed_hz:.2f} Hz (slip {100 * d.cage_slip:.2f} %),"
        f" {d.rhs_evaluations} RHS evaluations in {d.wall_time_s:.2f} s"
    )


@app.command()
def frequencies(
    bearing: str = typer.Argument(..., help="catalogue designation, e.g. 6003 or 6205-2RS"),
    speed: float = typer.Option(..., "--speed", help="shaft speed, Hz"),
):
    """Print the kinematic fault frequencies FTF, BPFO, BPFI and BSF (Hz and orders)."""
    from .geometry import kinematic_frequencies, lookup_bearing

    try:
        geometry = lookup_bearing(bearing)
    except KeyError as exc:
        fail(exc.args[0])
    if not (speed > 0 and math.isfinite(speed)):
        fail(f"--speed must be a finite shaft speed > 0 Hz, got {speed:g}")
    f = kinematic_frequencies(geometry, speed)
    typer.echo(f"{geometry.name} at {speed:g} Hz ({60 * speed:g} rpm), rolling without slip:")
    for key in ("ftf", "bpfo", "bpfi", "bsf"):
        typer.echo(f"  {key.upper():5s} {getattr(f, key):12.4f} Hz  {f.orders[key]:9.5f} x")
    typer.echo(f"  {'2xBSF':5s} {2 * f.bsf:12.4f} Hz  {2 * f.orders['bsf']:9.5f} x")


# Modules that add commands with a ``register(app)`` function.
_COMMAND_MODULES: list[str] = [
    "bearing_cli.cli_dataset",
    "bearing_cli.cli_features",
    "bearing_cli.cli_learn",
    "bearing_cli.cli_calibrate",
]

for _name in _COMMAND_MODULES:
    importlib.import_module(_name).register(app)


def main() -> None:
    app()
