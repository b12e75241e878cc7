"""One real acquisition, and a ``bearing`` dataset of real acquisitions.

A ``Recording`` carries what ``bearing features`` and ``bearing evaluate`` need: the
label in the bearing-datasets vocabulary (``fault_type`` normal / inner / outer /
rolling_element, ``fault_location``, ``fault_size_mm``), the shaft speed measured in the
test, the bearing's fault orders (multiples of the shaft speed), the sample rate and the
channels in SI units. ``write_dataset`` stores recordings in the layout of
``bearing_cli.dataset`` (tables, ``/runs/<id>/<channel>``, provenance) with the column
``data_origin = real``: ``bearing train`` refuses any table holding such rows (real fault
recordings are test data only).
"""

from __future__ import annotations

import contextlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from ..dataset.integrity import FORMAT, FORMAT_VERSION
from ..dataset.records import CHUNK_SAMPLES, COMPRESSION, utc_now, versions
from ..dataset.safety import publish
from ..dataset.status import DONE
from ..dataset.tables import write_table

REAL = "real"
ORDER_KEYS = ("bpfo", "bpfi", "bsf", "ftf")


@dataclass
class Recording:
    """A real acquisition: ``signals[name]`` in ``units[name]`` (SI) at ``fs`` Hz."""

    recording_id: str
    fs: float
    speed_rpm: float
    orders: dict[str, float]  # bpfo, bpfi, bsf (ball spin), ftf: multiples of shaft speed
    label: dict  # fault_type, fault_location, fault_size_mm, ... (bearing-datasets names)
    signals: dict[str, np.ndarray]
    units: dict[str, str]
    load: float = float("nan")
    load_unit: str = "none"
    bearing_model: str = "unknown"
    extra: dict = field(default_factory=dict)  # provenance columns (source file, sha256...)

    @property
    def fault_type(self) -> str:
        return str(self.label.get("fault_type", "unknown"))


def _runs_row(rec: Recording, dataset: str) -> dict:
    n = max((len(x) for x in rec.signals.values()), default=0)
    return {
        "recording_id": rec.recording_id,
        "dataset": dataset,
        "status": DONE,
        "error": "",
        "wall_time_s": 0.0,
        "seed": np.int64(0),
        "repetition": np.int64(0),
        "fault_type": rec.fault_type,
        "fault_location": str(rec.label.get("fault_location", "unknown")),
        "fault_detail": str(rec.label.get("fault_detail", "local")),
        "fault_size_mm": float(rec.label.get("fault_size_mm", 0.0)),
        "bearing_model": rec.bearing_model,
        "speed_rpm": float(rec.speed_rpm),
        "speed_profile": "constant",
        "load": float(rec.load),
        "load_unit": rec.load_unit,
        **{k: float(rec.orders[k]) for k in ORDER_KEYS},
        "fs": float(rec.fs),
        "n_samples": np.int64(n),
        "duration_s": n / rec.fs,
        "n_channels": np.int64(len(rec.signals)),
        "channels": ",".join(rec.signals),
        "data_origin": REAL,
        **{k: str(v) for k, v in rec.extra.items()},
    }


def _signal_rows(rec: Recording, dataset: str) -> list[dict]:
    return [
        {
            "dataset": dataset,
            "signal_id": f"{rec.recording_id}/{name}",
            "recording_id": rec.recording_id,
            "channel": name,
            "fs": float(rec.fs),
            "n_samples": np.int64(len(x)),
            "fault_type": rec.fault_type,
            "signal_file": f"runs/{rec.recording_id}/{name}",
            "quantity": "acceleration",
            "unit": rec.units[name],
            "speed_rpm": float(rec.speed_rpm),
            "data_origin": REAL,
        }
        for name, x in rec.signals.items()
    ]


def _write_run(group: h5py.Group, rec: Recording) -> None:
    n = max((len(x) for x in rec.signals.values()), default=0)
    group.attrs.update(
        {
            "recording_id": rec.recording_id,
            "status": DONE,
            "error": "",
            "seed": np.int64(0),
            "repetition": np.int64(0),
            "wall_time_s": 0.0,
            "fs": float(rec.fs),
            "n_samples": np.int64(n),
            "label": json.dumps(rec.label),
            "channels": json.dumps(
                [[c, "acceleration", rec.units[c], "", "casing"] for c in rec.signals]
            ),
            "computed_utc": utc_now(),
            "bearing_version": versions()["bearing"],
            "data_origin": REAL,
        }
    )
    meta = group.create_group("meta")
    params = {"recording": {**rec.extra, "speed_rpm": rec.speed_rpm, "orders": rec.orders}}
    meta.create_dataset("parameters.json", data=json.dumps(params), dtype=h5py.string_dtype())
    meta.create_dataset("scenario.yaml", data="", dtype=h5py.string_dtype())
    meta.create_dataset("diagnostics.json", data="{}", dtype=h5py.string_dtype())
    for name, x in rec.signals.items():
        data = np.asarray(x, dtype=float)
        ds = group.create_dataset(
            name, data=data, chunks=(min(len(data), CHUNK_SAMPLES),), **COMPRESSION
        )
        ds.attrs.update({"quantity": "acceleration", "unit": rec.units[name], "fs": rec.fs})


def write_dataset(
    output: str | Path, recordings: list[Recording], name: str, command: str = ""
) -> Path:
    """Store ``recordings`` as a ``bearing`` dataset at ``output`` (atomic replace)."""
    output = Path(output)
    tmp = output.with_name(f"{output.name}.tmp-{os.getpid()}")
    runs = pd.DataFrame([_runs_row(r, name) for r in recordings])
    signals = pd.DataFrame([row for r in recordings for row in _signal_rows(r, name)])
    provenance = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "dataset": name,
        "created_utc": utc_now(),
        "command": command,
        "source": "real recordings",
        "config_sha256": "",
        "versions": versions(),
        "n_runs": len(recordings),
        "n_failed": 0,
        "swept": {},
        "data_origin": REAL,
    }
    try:
        with h5py.File(tmp, "w"):
            pass
        write_table(tmp, "tables/runs", runs)
        write_table(tmp, "tables/signals", signals)
        with h5py.File(tmp, "a") as f:
            f.attrs.update(
                {
                    "bearing_format": FORMAT,
                    "bearing_format_version": FORMAT_VERSION,
                    "dataset": name,
                    "created_utc": provenance["created_utc"],
                    "command": command,
                    "bearing_version": provenance["versions"]["bearing"],
                    "config_sha256": "",
                    "n_runs": len(recordings),
                    "n_done": len(recordings),
                    "n_failed": 0,
                    "swept_paths": "[]",
                    "data_origin": REAL,
                }
            )
            f.create_dataset("config.yaml", data="", dtype=h5py.string_dtype())
            f.create_dataset(
                "provenance.json", data=json.dumps(provenance, indent=1), dtype=h5py.string_dtype()
            )
            group = f.create_group("runs")
            for rec in recordings:
                _write_run(group.create_group(rec.recording_id), rec)
        publish(tmp, output)  # under the output's lock, like every writer
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    return output
