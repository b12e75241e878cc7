"""What every command shares: the ``app``, exit codes, bad-input errors, the console and
progress.

- ``app``: the root ``typer.Typer``; a command module adds its commands with
  ``@app.command("name")`` on a top-level function.
- Exit codes: ``EXIT_OK`` 0, ``EXIT_FAILED_RUNS`` 1 (some runs failed or the simulation
  diverged: bad runs inside good input), ``EXIT_BAD_INPUT`` 2 (nothing written or
  damaged), ``EXIT_INTERRUPTED`` 130.
- Bad input: ``fail(message)`` prints ``error: <message>`` on stderr, one line naming the
  field, the value and what is allowed, and exits 2; ``refused(ErrorType, ...)`` does it
  for the library's own errors, whose messages already say all that. ``jobs_option()``
  and ``check_jobs(jobs)``: the ``-j/--jobs`` option of every command that starts
  workers, and its one refusal (0).
- ``console()``: rich output, 160 columns when not a terminal (logs keep whole rows).
- ``Progress``: long work shows a rich bar on a terminal and plain lines on stderr
  otherwise (cron logs).
"""

from __future__ import annotations

import contextlib
import json
import shlex
import sys
import time
from collections.abc import Callable, Iterator
from typing import NoReturn

import typer

EXIT_OK = 0
EXIT_FAILED_RUNS = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Synthetic vibration datasets of ball bearings with and without faults.",
)


def _print_version(value: bool) -> None:
    if value:
        from importlib.metadata import PackageNotFoundError, version

        try:
            typer.echo(f"bearing {version('bearing')}")
        except PackageNotFoundError:  # run from a source tree that is not installed
            from .. import __version__

            typer.echo(f"bearing {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: bool = typer.Option(
        False, "--version", callback=_print_version, is_eager=True, help="print the version"
    ),
) -> None:
    """Synthetic vibration datasets of ball bearings with and without faults."""


# --- errors ----------------------------------------------------------------------------
def fail(message: str, code: int = EXIT_BAD_INPUT) -> NoReturn:
    """Print ``error: <message>`` on stderr and leave with ``code`` (2: bad input)."""
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def refused(*errors: type[Exception], prefix: str = "", code: int = EXIT_BAD_INPUT):
    """Turn the library's ``errors`` raised inside the block into ``fail(prefix + str(exc),
    code)``: their messages name the field, the value and what is allowed."""
    try:
        yield
    except errors as exc:
        fail(f"{prefix}{exc}", code)


# --- options shared by several commands ------------------------------------------------
JOBS_HELP = "worker processes (-1: all cores, -2: all but one)"


def jobs_option():
    """``-j/--jobs`` (default -1: all cores), as joblib counts workers."""
    return typer.Option(-1, "-j", "--jobs", help=JOBS_HELP)


def check_jobs(jobs: int) -> None:
    """Refuse ``-j 0`` (exit 2); any other count means something (``limits.worker_count``)."""
    if jobs == 0:
        fail(
            "-j/--jobs must be a number of workers >= 1, or a negative number counted from"
            " all cores (-1: all cores, -2: all but one), not 0"
        )


# --- output ----------------------------------------------------------------------------
def command_line(quote: bool = True) -> str:
    """The invocation, stored in a dataset's provenance: as a shell would repeat it, or
    (``quote=False``, as ``simulate`` and ``import`` have always stored it) joined by spaces."""
    words = ["bearing", *sys.argv[1:]]
    return " ".join(shlex.quote(w) for w in words) if quote else " ".join(words)


def console(stderr: bool = False):
    """A rich console: the terminal's width, or 160 columns in a log."""
    from rich.console import Console

    tty = (sys.stderr if stderr else sys.stdout).isatty()
    return Console(stderr=stderr, width=None if tty else 160, highlight=False)


CELL_CHARS = 40  # a scalar's cell
STRUCTURED_CELL_CHARS = 120  # a list or mapping's (a swept fault set): the table folds it


def value_text(value) -> str:
    """A table cell: floats to 6 digits; a list or mapping (or the JSON text of one, as the
    runs table stores a swept fault set) in ``structured_text``'s short form; anything else
    as JSON. At most ``CELL_CHARS`` characters, ``STRUCTURED_CELL_CHARS`` for structures."""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, str) and value[:1] in ("[", "{"):
        try:
            value = json.loads(value)
        except ValueError:
            pass
    if isinstance(value, list | dict):
        return _cut(structured_text(value), STRUCTURED_CELL_CHARS)
    return _cut(value if isinstance(value, str) else json.dumps(value), CELL_CHARS)


def structured_text(value) -> str:
    """A list or mapping in a few words: a mapping with a ``kind`` (a fault) as its kind and
    surface followed by its other set fields, ``key=value`` in the order of their names
    (as the runs table stores them; unset ones, None, left out), so that two faults on
    different surfaces differ early in the text; list items joined by ``; ``."""
    if isinstance(value, list):
        return "; ".join(structured_text(v) for v in value) if value else "[]"
    if isinstance(value, float):
        return f"{value:.6g}"
    if not isinstance(value, dict):
        return value if isinstance(value, str) else json.dumps(value)
    head = [str(value[k]) for k in ("kind", "surface") if k in value and "kind" in value]
    rest = [
        f"{k}={structured_text(v)}"
        for k, v in sorted(value.items())
        if v is not None and not (k in ("kind", "surface") and "kind" in value)
    ]
    return " ".join(head + rest)


def _cut(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


# --- progress --------------------------------------------------------------------------
class Progress:
    """Long work: a rich bar on stderr when it is a terminal, else plain lines (cron).

    ``update(completed)`` reports the work done so far (of ``total``). In plain mode a line
    ``plain_line(completed, total, elapsed_s)`` goes to stderr at most every ``every_s``
    seconds, and for the first and the last update if ``ends``. ``counts``: the bar shows
    ``done/total`` (whole items) rather than a percentage. ``note(text)`` prints a line that
    stays (a failed run) above the bar. ``tty``: force (True) or refuse (False) the bar;
    without ``plain_line`` plain mode is silent.
    """

    def __init__(
        self,
        description: str,
        total: float,
        plain_line: Callable[[float, float, float], str] | None = None,
        *,
        tty: bool | None = None,
        every_s: float = 10.0,
        ends: bool = False,
        counts: bool = False,
        transient: bool = True,
    ):
        self.total = total
        self.plain_line = plain_line
        self.every_s = every_s
        self.ends = ends
        self.started = self.last = time.monotonic()
        self.updates = 0
        self._bar = None
        if (sys.stderr.isatty() if tty is None else tty) and total:
            self._bar = _rich_bar(counts, transient)
            self._bar.start()
            self._task = self._bar.add_task(description, total=total, last="")

    def update(self, completed: float, last: str = "") -> None:
        if self._bar is not None:
            self._bar.update(self._task, completed=completed, last=last)
            return
        if self.plain_line is None:
            return
        now = time.monotonic()
        self.updates += 1
        at_end = self.updates == 1 or completed >= self.total
        if now - self.last >= self.every_s or (self.ends and at_end):
            self.last = now
            typer.echo(self.plain_line(completed, self.total, now - self.started), err=True)

    def note(self, text: str) -> None:
        """A line that stays: above the bar on a terminal, on stderr otherwise."""
        if self._bar is not None:
            self._bar.console.print(text, markup=False, highlight=False)
        else:
            typer.echo(text, err=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _rich_bar(counts: bool, transient: bool):
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TaskProgressColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.progress import Progress as Bar

    return Bar(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn() if counts else TaskProgressColumn(),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        TextColumn("{task.fields[last]}"),
        console=Console(stderr=True),
        transient=transient,
    )


@contextlib.contextmanager
def fraction_progress(task: str) -> Iterator[Callable[[float], None]]:
    """A ``progress(fraction)`` callback for one long computation (``bearing simulate``):
    a bar on a terminal, ``<task>: N % after T s`` every 10 s otherwise."""

    def line(fraction: float, _total: float, elapsed_s: float) -> str:
        return f"{task}: {100 * fraction:.0f} % after {elapsed_s:.0f} s"

    with Progress(task, 1.0, line) as progress:
        yield progress.update
