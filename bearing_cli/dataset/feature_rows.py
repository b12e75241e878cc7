"""The ``/features`` group of a dataset file: its layout, and which of its rows are current.

``bearing features`` (``features.table``) computes the rows; this module only stores them::

    /features                 attrs: feature_set_version, config_digest, config (JSON),
                              computed_utc, bearing_version, n_runs, n_columns
    /features/recording_id    (n_runs,) run ids
    /features/fingerprint     (n_runs,) what identifies the run's samples (computed_utc
                              and n_samples of /runs/<id>): a recomputed run is stale
    /features/columns         (n_columns,) column names
    /features/values          (n_runs, n_columns) float64, NaN where undefined

A row is current while its run's samples are those it was computed from: same run id,
same fingerprint. When a sweep writes a dataset anew (``assembly.write_header``), the
current rows of the previous file are carried into the new one
(``carry_current_rows``), so the next ``bearing features`` computes only the runs that
were added or recomputed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

GROUP = "features"
COPY_ROWS = 4096  # rows of values read at a time when a sweep carries them over


def fingerprint(attrs: Mapping) -> str:
    """Identity of a run's samples: when it was computed and how many samples it has
    (``attrs``: the run group's attributes, ``records.RunRecord.attrs()``)."""
    return f"{attrs.get('computed_utc', '')}|{int(attrs.get('n_samples', 0))}"


@dataclass
class StoredFeatures:
    values: pd.DataFrame  # index recording_id, one column per feature
    fingerprints: dict[str, str]
    version: str
    digest: str


def read_feature_group(path: str | Path) -> StoredFeatures | None:
    """The ``/features`` group of a dataset (None if there is none or it is unreadable)."""
    try:
        with h5py.File(path, "r") as f:
            if GROUP not in f:
                return None
            g = f[GROUP]
            ids = g["recording_id"].asstr()[()].tolist()
            fps = g["fingerprint"].asstr()[()].tolist()
            columns = g["columns"].asstr()[()].tolist()
            values = (
                g["values"][()] if len(ids) and len(columns) else np.zeros((len(ids), len(columns)))
            )
            return StoredFeatures(
                values=pd.DataFrame(
                    values, index=pd.Index(ids, name="recording_id"), columns=columns
                ),
                fingerprints=dict(zip(ids, fps, strict=True)),
                version=str(g.attrs.get("feature_set_version", "")),
                digest=str(g.attrs.get("config_digest", "")),
            )
    except (OSError, KeyError, ValueError):
        return None


def write_feature_rows(
    f: h5py.File, values: pd.DataFrame, fingerprints: Mapping[str, str], attrs: Mapping
) -> None:
    """Replace the ``/features`` group of the open file ``f``: the rows of ``values``
    (index: run ids), their fingerprints, and the group's attributes ``attrs`` (with
    ``n_runs`` and ``n_columns`` set from ``values``)."""
    ids = [str(i) for i in values.index]
    g = _create_group(f, ids, [fingerprints[i] for i in ids], list(values.columns), attrs)
    data = values.to_numpy(dtype=float)
    g.create_dataset("values", data=data, **_compression(data.size))


def _create_group(f: h5py.File, ids, fingerprints, columns, attrs: Mapping) -> h5py.Group:
    """A new ``/features`` group in ``f`` (replacing one) with everything but the values."""
    str_dt = h5py.string_dtype()
    if GROUP in f:
        del f[GROUP]
    g = f.create_group(GROUP)
    for name, strings in (
        ("recording_id", ids),
        ("fingerprint", fingerprints),
        ("columns", columns),
    ):
        g.create_dataset(name, data=np.array(list(strings), dtype=object), dtype=str_dt)
    g.attrs.update({**attrs, "n_runs": len(ids), "n_columns": len(columns)})
    return g


def _compression(size: int) -> dict:
    return {"compression": "gzip", "shuffle": True} if size else {}


def carry_current_rows(previous: Path, f: h5py.File, run_attrs: Mapping[str, Mapping]) -> int:
    """Copy into the open file ``f`` the rows of ``previous``'s ``/features`` group that
    are current for the runs ``run_attrs`` (run id -> its group's attributes) of the file
    being written; returns how many. The values are copied ``COPY_ROWS`` rows at a time,
    so a sweep's memory does not grow with the stored table. Nothing is written when
    ``previous`` has no readable group or none of its rows is current."""
    if not Path(previous).is_file():
        return 0
    try:
        with h5py.File(previous, "r") as old:
            if GROUP not in old:
                return 0
            g = old[GROUP]
            ids = g["recording_id"].asstr()[()]
            fps = g["fingerprint"].asstr()[()]
            keep = np.array(
                [
                    rid in run_attrs and fp == fingerprint(run_attrs[rid])
                    for rid, fp in zip(ids, fps, strict=True)
                ],
                dtype=bool,
            )
            if not keep.any():
                return 0
            columns = g["columns"].asstr()[()]
            values = g["values"]
            new = _create_group(f, ids[keep], fps[keep], columns, dict(g.attrs))
            n_kept = int(keep.sum())
            out = new.create_dataset(
                "values",
                shape=(n_kept, columns.size),
                dtype=float,
                **_compression(n_kept * columns.size),
            )
            written = 0
            for start in range(0, keep.size, COPY_ROWS):
                chosen = keep[start : start + COPY_ROWS]
                block = values[start : start + chosen.size][chosen]
                out[written : written + block.shape[0]] = block
                written += block.shape[0]
            return n_kept
    except (OSError, KeyError, ValueError):  # an unreadable group: the next run recomputes
        if GROUP in f:
            del f[GROUP]
        return 0
