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
    attrs: dict  # the group's attributes as stored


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
                attrs=dict(g.attrs),
            )
    except (OSError, KeyError, ValueError):
        return None


def write_feature_rows(
    f: h5py.File, values: pd.DataFrame, fingerprints: Mapping[str, str], attrs: Mapping
) -> None:
    """Replace the ``/features`` group of the open file ``f``: the rows of ``values``
    (index: run ids), their fingerprints, and the group's attributes ``attrs`` (with
    ``n_runs`` and ``n_columns`` set from ``values``)."""
    str_dt = h5py.string_dtype()
    if GROUP in f:
        del f[GROUP]
    g = f.create_group(GROUP)
    ids = [str(i) for i in values.index]
    g.create_dataset("recording_id", data=np.array(ids, dtype=object), dtype=str_dt)
    g.create_dataset(
        "fingerprint", data=np.array([fingerprints[i] for i in ids], dtype=object), dtype=str_dt
    )
    g.create_dataset("columns", data=np.array(list(values.columns), dtype=object), dtype=str_dt)
    data = values.to_numpy(dtype=float)
    opts = {"compression": "gzip", "shuffle": True} if data.size else {}
    g.create_dataset("values", data=data, **opts)
    g.attrs.update({**attrs, "n_runs": len(ids), "n_columns": len(values.columns)})


def carry_current_rows(previous: Path, f: h5py.File, run_attrs: Mapping[str, Mapping]) -> int:
    """Copy into the open file ``f`` the rows of ``previous``'s ``/features`` group that
    are current for the runs ``run_attrs`` (run id -> its group's attributes) of the file
    being written; returns how many. Nothing is written when ``previous`` has no readable
    group or none of its rows is current."""
    stored = read_feature_group(previous) if Path(previous).is_file() else None
    if stored is None:
        return 0
    keep = [
        rid
        for rid in stored.values.index
        if rid in run_attrs and stored.fingerprints[rid] == fingerprint(run_attrs[rid])
    ]
    if keep:
        write_feature_rows(f, stored.values.loc[keep], stored.fingerprints, stored.attrs)
    return len(keep)
