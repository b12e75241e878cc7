"""Recordings of a dataset built by bearing-datasets, read with ``bearing_datasets.open``.

A built dataset is a folder ``<root>/<name>`` holding ``manifest.json``,
``metadata.parquet`` (one row per signal, in the columns ``bearing`` also writes) and the
signals. ``is_built_dataset`` recognises one; ``iter_recordings`` yields its recordings as
``Recording`` objects, one channel each (acceleration read in m/s^2 where the unit is
known), so that ``bearing evaluate`` works on any of its datasets without new code.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd

from .recording import Recording

LABEL_KEYS = ("fault_type", "fault_location", "fault_size_mm")
ORDER_KEYS = ("bpfo", "bpfi", "bsf", "ftf")


def is_built_dataset(path: str | Path) -> bool:
    return Path(path).is_dir() and (Path(path) / "manifest.json").is_file()


def open_built(path: str | Path):
    """``bearing_datasets.open`` of the folder ``path`` (``<root>/<name>``)."""
    import bearing_datasets

    path = Path(path).resolve()
    return bearing_datasets.open(path.name, root=path.parent)


def default_channel(meta: pd.DataFrame) -> str:
    """The channel most often at the fault, else the first acceleration channel."""
    acc = meta[meta.get("quantity", pd.Series("acceleration", index=meta.index)) == "acceleration"]
    acc = acc if len(acc) else meta
    if "sensor_at_fault" in acc and acc["sensor_at_fault"].astype(bool).any():
        counts = acc[acc["sensor_at_fault"].astype(bool)]["channel"].value_counts()
        return str(counts.index[0])
    return str(acc["channel"].iloc[0])


def _float(row: pd.Series, key: str) -> float:
    try:
        return float(row[key])
    except (KeyError, TypeError, ValueError):
        return float("nan")


def iter_recordings(path: str | Path, channel: str | None = None) -> Iterator[Recording]:
    """Each recording of the built dataset ``path`` that has ``channel`` (default: see
    ``default_channel``), with its label, measured speed and fault orders."""
    ds = open_built(path)
    meta = ds.metadata()
    channel = channel or default_channel(meta)
    rows = meta[meta["channel"] == channel]
    for _, row in rows.iterrows():
        unit = str(row.get("unit", "unknown"))
        try:
            x = ds.signal(row["signal_id"], unit="m/s^2" if unit not in ("unknown",) else None)
            unit = "m/s^2" if unit != "unknown" else unit
        except ValueError:
            x, unit = ds.signal(row["signal_id"]), unit
        label = {k: row[k] for k in LABEL_KEYS if k in row}
        yield Recording(
            recording_id=str(row["recording_id"]),
            fs=float(row["fs"]),
            speed_rpm=_float(row, "speed_rpm"),
            orders={k: _float(row, k) for k in ORDER_KEYS},
            label=label,
            signals={channel: np.asarray(x, dtype=float)},
            units={channel: unit},
            load=_float(row, "load"),
            load_unit=str(row.get("load_unit", "none")),
            bearing_model=str(row.get("bearing_model", "unknown")),
            extra={"source": f"bearing-datasets:{ds.name}"},
        )
