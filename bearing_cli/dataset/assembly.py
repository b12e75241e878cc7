"""Assembling a dataset file from its finished runs, atomically.

When every run of a plan is done, the dataset is written into ``<out>.tmp-<pid>`` in the
same directory (``write_header``: tables, root attributes, config, provenance; then the
runs copied chunk for chunk from the previous output or the parts, or written from
memory), ``fsync``-ed and renamed over ``<out>`` (``safety.staged`` and
``safety.publish``), after which the parts are deleted. A kill during assembly leaves
the old output intact and the parts for the next invocation. The stored features of the
runs kept unchanged come along (``feature_rows.carry_current_rows``).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any, Protocol

import h5py

from .feature_rows import carry_current_rows
from .integrity import FORMAT, FORMAT_VERSION
from .records import RunRecord, Source, utc_now, versions, write_run, write_text
from .safety import StoreError, parts_dir, publish, staged
from .status import DONE
from .tables import TablePlan, build_tables, column_name, write_table

COPY_BATCH = 20  # runs copied per opening of the file being assembled


class DatasetPlan(TablePlan, Protocol):
    """What assembly needs of the plan besides the tables' part (``sweep.SweepPlan``)."""

    source: str  # the config file's name
    text: str  # the config file as given
    config_sha256: str


def assemble(
    output: Path,
    plan: DatasetPlan,
    sources: dict[str, Source],
    command: str,
    fresh: dict[str, tuple[RunRecord, dict]] | None = None,
) -> None:
    """Write the dataset of ``plan`` to ``output`` atomically.

    Every run of the plan comes from ``sources`` (copied chunk for chunk from a part or
    the previous output) or from ``fresh`` (record and samples in memory).
    """
    output = Path(output)
    fresh = fresh or {}
    records = {rid: s.record for rid, s in sources.items()}
    records.update({rid: rec for rid, (rec, _) in fresh.items()})
    missing = [r.run_id for r in plan.runs if r.run_id not in records]
    if missing:
        raise StoreError(f"internal error: runs without results: {missing[:5]}")
    with staged(output, publish) as tmp:
        write_header(tmp, plan, records, command, previous=output)
        with h5py.File(tmp, "a") as f:
            group = f.create_group("runs")
            for rid, (rec, samples) in fresh.items():
                write_run(group.create_group(rid), rec, samples)
        copy_runs(tmp, sources)


def write_header(
    path: Path,
    plan: DatasetPlan,
    records: dict[str, RunRecord],
    command: str,
    previous: Path | None = None,
) -> dict:
    """Create ``path`` with everything of a dataset but the runs: the tables, the root
    attributes, the config and the provenance (returned), and the rows of the ``previous``
    file's stored features that are still current for ``records`` (``feature_rows``)."""
    runs, signals = build_tables(plan, records)
    with h5py.File(path, "w"):
        pass
    write_table(path, "tables/runs", runs)
    write_table(path, "tables/signals", signals)
    n_failed = int((runs["status"] != DONE).sum())
    provenance = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "dataset": plan.name,
        "created_utc": utc_now(),
        "command": command,
        "source": plan.source,
        "config_sha256": plan.config_sha256,
        "versions": versions(),
        "n_runs": len(plan.runs),
        "n_failed": n_failed,
        "swept": {column_name(p): p for p in plan.paths},
    }
    with h5py.File(path, "a") as f:
        f.attrs.update(
            {
                "bearing_format": FORMAT,
                "bearing_format_version": FORMAT_VERSION,
                "dataset": plan.name,
                "created_utc": provenance["created_utc"],
                "command": command,
                "bearing_version": provenance["versions"]["bearing"],
                "config_sha256": plan.config_sha256,
                "n_runs": len(plan.runs),
                "n_done": len(plan.runs) - n_failed,
                "n_failed": n_failed,
                "swept_paths": json.dumps(list(plan.paths)),
            }
        )
        write_text(f, "config.yaml", plan.text)
        write_text(f, "provenance.json", json.dumps(provenance, indent=1, sort_keys=True))
        if previous is not None:
            carry_current_rows(previous, f, {rid: rec.attrs() for rid, rec in records.items()})
    return provenance


def copy_runs(path: Path, sources: dict[str, Source]) -> None:
    """Copy the runs of ``sources`` chunk for chunk into the ``runs`` group of ``path``."""
    by_file: dict[Path, list[str]] = {}
    for rid, src in sources.items():
        by_file.setdefault(src.path, []).append(rid)
    # copies in batches, reopening the new file: HDF5's metadata cache of a file open
    # for writing grows with every object copied into it (0.1 MB per run)
    pending: list[tuple[Path, list[str]]] = []
    for src_path, rids in by_file.items():
        for k in range(0, len(rids), COPY_BATCH):
            pending.append((src_path, rids[k : k + COPY_BATCH]))
    pending.reverse()
    while pending:
        count = 0
        with h5py.File(path, "a") as f:
            group = f.require_group("runs")
            while pending and count < COPY_BATCH:
                src_path, rids = pending.pop()
                with h5py.File(src_path, "r") as src_file:
                    for rid in rids:
                        src_file.copy(src_file[sources[rid].group], group, name=rid)
                count += len(rids)


def remove_parts(output: Path) -> None:
    shutil.rmtree(parts_dir(output), ignore_errors=True)


def stored_state(output: Path) -> dict[str, Any] | None:
    """Config hash and run ids of an existing dataset (None if there is none)."""
    if not output.exists():
        return None
    with h5py.File(output, "r") as f:
        return {
            "config_sha256": str(f.attrs.get("config_sha256", "")),
            "run_ids": sorted(f.get("runs", {}).keys()),
        }
