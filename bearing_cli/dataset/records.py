"""What a dataset stores for one run: its ``RunRecord`` and its samples, by name.

A run is the HDF5 group ``/runs/<recording_id>/`` (in a dataset or a shard) or ``/run``
(in a part, ``<out>.parts/<id>.h5``)::

    attrs        the record's fields in ``ATTRIBUTES`` (label and channels as JSON)
    meta/        scenario.yaml, parameters.json, diagnostics.json (``META``)
    <channel>    float64 samples, chunked (gzip + shuffle + fletcher32; chunks never span
                 runs); attrs quantity, unit, axis, fs

``write_run`` and ``read_record`` go through those two tables, so a field is written and
read under one name. ``Source`` says where a finished run is stored (parts, the previous
output, a shard); assembly copies it from there chunk for chunk.
"""

from __future__ import annotations

import datetime as _dt
import json
import platform
from collections.abc import Callable
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, NamedTuple

import h5py
import numpy as np

from .integrity import FORMAT_VERSION
from .safety import atomic_publish, parts_dir, staged
from .status import DONE

CHUNK_SAMPLES = 1 << 20
COMPRESSION = {"compression": "gzip", "compression_opts": 4, "shuffle": True, "fletcher32": True}


def utc_now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def versions() -> dict[str, str]:
    """Versions of Python, HDF5, the package and its libraries (provenance)."""
    from importlib import metadata

    out = {
        "python": platform.python_version(),
        "platform": platform.platform(),
        "hdf5": h5py.version.hdf5_version,
    }
    for name in (
        "bearing",
        "numpy",
        "scipy",
        "numba",
        "h5py",
        "pandas",
        "tables",
        "joblib",
        "pydantic",
        "pyyaml",
    ):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


class ChannelInfo(NamedTuple):
    """One recorded channel of a run (stored as the JSON list of these fields)."""

    name: str
    quantity: str
    unit: str
    axis: str
    body: str


@dataclass
class RunRecord:
    """Everything stored for one run except its samples."""

    recording_id: str
    status: str
    error: str
    seed: int
    repetition: int
    wall_time_s: float
    fs: float
    n_samples: int
    label: dict
    channels: list[ChannelInfo]
    scenario_yaml: str
    parameters: dict
    diagnostics: dict
    computed_utc: str
    bearing_version: str

    def attrs(self) -> dict[str, Any]:
        """The group attributes of the run (``ATTRIBUTES``)."""
        return {name: to_file(getattr(self, name)) for name, (to_file, _) in ATTRIBUTES.items()}

    @property
    def channel_names(self) -> list[str]:
        return [c.name for c in self.channels]


def _channels(text: str) -> list[ChannelInfo]:
    return [ChannelInfo._make(c) for c in json.loads(text)]


def channel_names(group: h5py.Group) -> list[str]:
    """Names of the channels of the run stored in ``group`` (from its attributes)."""
    return [c.name for c in _channels(group.attrs["channels"])]


def _sorted_json(value: dict) -> str:
    return json.dumps(value, sort_keys=True)


def _same(value: str) -> str:
    return value


# field -> (value as written to the group's attributes, value as read back)
ATTRIBUTES: dict[str, tuple[Callable[[Any], Any], Callable[[Any], Any]]] = {
    "recording_id": (_same, str),
    "status": (_same, str),
    "error": (_same, str),
    "seed": (np.int64, int),
    "repetition": (np.int64, int),
    "wall_time_s": (float, float),
    "fs": (float, float),
    "n_samples": (np.int64, int),
    "label": (json.dumps, json.loads),
    "channels": (json.dumps, _channels),
    "computed_utc": (_same, str),
    "bearing_version": (_same, str),
}
# field -> (text dataset in meta/, value as written, value as read back)
META: dict[str, tuple[str, Callable[[Any], str], Callable[[str], Any]]] = {
    "scenario_yaml": ("scenario.yaml", _same, _same),
    "parameters": ("parameters.json", _sorted_json, json.loads),
    "diagnostics": ("diagnostics.json", _sorted_json, json.loads),
}
assert set(ATTRIBUTES) | set(META) == {f.name for f in fields(RunRecord)}


def record_from_result(run, result, wall_time_s: float) -> RunRecord:
    """``run``: a ``sweep.Run``; ``result``: its ``SimulationResult``."""
    return RunRecord(
        recording_id=run.run_id,
        status=DONE,
        error="",
        seed=run.seed,
        repetition=run.repeat,
        wall_time_s=wall_time_s,
        fs=float(result.sample_rate_hz),
        n_samples=result.n_samples,
        label=dict(result.label),
        channels=[
            ChannelInfo(c.name, c.quantity, c.unit, c.axis, c.body)
            for c in (result.channels[n] for n in result.signals)
        ],
        scenario_yaml=run.scenario_yaml(),
        parameters=result.parameters,
        diagnostics=result.diagnostics.to_dict(),
        computed_utc=utc_now(),
        bearing_version=versions()["bearing"],
    )


def record_from_failure(run, status: str, error: str, wall_time_s: float, label: dict) -> RunRecord:
    """The record of a run that has no samples (``status`` failed or error)."""
    sensor = run.resolved["sensor"]
    return RunRecord(
        recording_id=run.run_id,
        status=status,
        error=error,
        seed=run.seed,
        repetition=run.repeat,
        wall_time_s=wall_time_s,
        fs=float(sensor["sample_rate_hz"]),
        n_samples=0,
        label=dict(label),
        channels=[],
        scenario_yaml=run.scenario_yaml(),
        parameters={"scenario": run.resolved},
        diagnostics={},
        computed_utc=utc_now(),
        bearing_version=versions()["bearing"],
    )


def write_text(group: h5py.Group, name: str, text: str) -> None:
    group.create_dataset(name, data=text, dtype=h5py.string_dtype())


def write_run(group: h5py.Group, record: RunRecord, signals: dict[str, np.ndarray]) -> None:
    """Write a run (attributes, ``meta/``, one dataset per channel) into ``group``."""
    group.attrs.update(record.attrs())
    meta = group.create_group("meta")
    for name, (dataset, to_file, _) in META.items():
        write_text(meta, dataset, to_file(getattr(record, name)))
    for channel in record.channels:
        data = np.asarray(signals[channel.name])
        opts = dict(COMPRESSION, chunks=(min(data.shape[0], CHUNK_SAMPLES),)) if data.size else {}
        ds = group.create_dataset(channel.name, data=data, **opts)
        ds.attrs.update(
            {
                "quantity": channel.quantity,
                "unit": channel.unit,
                "axis": channel.axis,
                "fs": record.fs,
            }
        )


def read_record(group: h5py.Group) -> RunRecord:
    """The record of the run stored in ``group`` (``write_run``'s inverse, samples aside)."""
    attrs, meta = group.attrs, group["meta"]
    values = {name: read(attrs[name]) for name, (_, read) in ATTRIBUTES.items()}
    for name, (dataset, _, read) in META.items():
        values[name] = read(meta[dataset].asstr()[()])
    return RunRecord(**values)


# --- where finished runs are -------------------------------------------------------------
@dataclass
class Source:
    """Where a finished run is stored: an HDF5 file and the group inside it."""

    path: Path
    group: str
    record: RunRecord


def write_part(output: Path, record: RunRecord, signals: dict[str, np.ndarray]) -> Path:
    """Write one finished run to ``<out>.parts/<id>.h5`` atomically."""
    directory = parts_dir(output)
    directory.mkdir(exist_ok=True)
    final = directory / f"{record.recording_id}.h5"
    with staged(final, atomic_publish) as tmp, h5py.File(tmp, "w") as f:
        f.attrs["bearing_part"] = FORMAT_VERSION
        write_run(f.create_group("run"), record, signals)
    return final


def read_parts(output: Path) -> dict[str, Source]:
    """Finished runs in ``<out>.parts/``; unreadable parts are ignored (recomputed)."""
    found: dict[str, Source] = {}
    directory = parts_dir(output)
    if not directory.is_dir():
        return found
    for p in sorted(directory.glob("*.h5")):
        try:
            with h5py.File(p, "r") as f:
                if f.attrs.get("bearing_part") != FORMAT_VERSION:
                    continue
                record = read_record(f["run"])
        except (OSError, KeyError, ValueError):
            continue
        found[record.recording_id] = Source(p, "run", record)
    return found


def read_sources(path: Path, only: set[str] | None = None) -> dict[str, Source]:
    """The runs in the ``/runs`` group of ``path`` (a one-file dataset or a shard)."""
    found = {}
    with h5py.File(path, "r") as f:
        for rid, group in f.get("runs", {}).items():
            if only is None or rid in only:
                found[rid] = Source(path, f"runs/{rid}", read_record(group))
    return found
