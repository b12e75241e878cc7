"""``bearing info``: prints ``dataset.summarize``'s summary of a dataset."""

from __future__ import annotations

from pathlib import Path

import typer

from .common import app, console, fail, refused, value_text

ROWS_SHOWN = 30  # runs listed without --all


@app.command("info")
def info(
    dataset: Path = typer.Argument(..., help="HDF5 dataset written by bearing"),
    all_rows: bool = typer.Option(False, "--all", help="list every run"),
):
    """Show the runs, labels, swept parameters and provenance of a dataset."""
    from rich.table import Table

    from ..dataset.safety import StoreError
    from ..dataset.summary import summarize

    try:
        with refused(StoreError):
            s = summarize(dataset, max_rows=None if all_rows else ROWS_SHOWN)
    except OSError as exc:
        fail(f"{dataset}: cannot read: {exc}")
    prov, out = s.provenance, console()
    v = prov.get("versions", {})
    out.print(
        f"[bold]{dataset}[/bold]: dataset {prov.get('dataset')!r}, format"
        f" {prov.get('format')} v{prov.get('format_version')}"
    )
    out.print(f"  written {prov.get('created_utc')} by {prov.get('command')!r}")
    out.print(
        f"  bearing {v.get('bearing')}, python {v.get('python')}, numpy"
        f" {v.get('numpy')}, scipy {v.get('scipy')}, numba {v.get('numba')},"
        f" h5py {v.get('h5py')} (HDF5 {v.get('hdf5')}), pandas {v.get('pandas')}"
    )
    out.print(f"  config {prov.get('source')} (sha256 {prov.get('config_sha256')[:12]})")
    if s.shards is not None:
        out.print(
            f"  sharded: {s.shards.n_files} shard file(s) of up to {s.shards.shard_size} runs"
            f" beside the index ({s.shards.first_file or '-'} ...)"
        )
    out.print(f"runs: {s.n_runs} (" + ", ".join(f"{n} {k}" for k, n in s.statuses.items()) + ")")
    out.print("labels: " + ", ".join(f"{t} @ {loc}: {n}" for (t, loc), n in s.labels.items()))
    for swept in s.swept:
        # counted before they are cut to a cell's length, where two can read alike
        values = [value_text(x) for x in swept.values]
        shown = ", ".join(values[:12]) + (", ..." if len(values) > 12 else "")
        out.print(f"  {swept.path}: {len(values)} value(s): {shown}")
    out.print("channels: " + (", ".join(f"{c} ({n})" for c, n in s.channels.items()) or "none"))
    table = Table()
    for c in s.columns:
        table.add_column(c, overflow="fold")
    for row in s.rows:
        table.add_row(*[value_text(x) for x in row])
    out.print(table)
    if len(s.rows) < s.n_runs:
        out.print(f"... {s.n_runs - len(s.rows)} more (--all lists them)")
    for run_id, status, error in s.problems:
        out.print(f"[red]{run_id} {status}[/red]: {error}")
