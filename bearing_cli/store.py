"""HDF5 datasets: layout, crash-safe writing, locking and the reader.

Layout (one file per dataset; ``bearing sweep`` and ``bearing simulate`` write the same)::

    /                               attrs: bearing_format = "bearing-dataset",
                                    bearing_format_version, dataset, created_utc, command,
                                    bearing_version, config_sha256, n_runs, n_done, n_failed
    /tables/runs                    one row per run (pandas/PyTables "table" format)
    /tables/signals                 one row per signal = one channel of one run, in the
                                    columns of bearing-datasets (schema 2)
    /runs/<recording_id>/           a run; attrs: status, error, seed, repetition,
                                    wall_time_s, fs, n_samples, label (JSON), channels
                                    (JSON), computed_utc, bearing_version
    /runs/<recording_id>/<channel>  float64 samples, one chunked dataset per channel
                                    (gzip + shuffle + fletcher32; chunks never span runs);
                                    attrs quantity, unit, axis, fs
    /runs/<recording_id>/meta/      scenario.yaml (the fully resolved run), parameters.json
                                    (every resolved input in SI units), diagnostics.json
    /config.yaml                    the config file as given
    /provenance.json                versions of the package and libraries, time, command

``pd.read_hdf(path, "tables/runs")`` reads a table in one call; with h5py the same table
is the compound dataset ``/tables/runs/table`` (one field per column). The run id
``recording_id`` is named as bearing-datasets names one acquisition (all channels
recorded at once). Failed runs have a row (status, error) and no samples.

Crash safety (SIGKILL at any instant leaves either the previous complete dataset or the
new complete one, never a half-written file):

1. every finished run is written to its own file ``<out>.parts/<id>.h5`` through a
   temporary name, ``fsync`` and ``os.replace`` (atomic on POSIX): a part exists whole or
   not at all; temporaries are ignored and deleted by the next invocation;
2. when every run is done the dataset is assembled into ``<out>.tmp-<pid>`` in the
   same directory (runs copied chunk for chunk from the previous output or the parts),
   ``fsync``-ed and ``os.replace``-d over ``<out>``, then the directory is ``fsync``-ed
   and the parts deleted.

The output is only ever touched by that rename. A killed invocation leaves parts that
the next one reuses (it resumes); a kill during assembly leaves the old output intact.

Locking (``lock``): ``<out>.lock`` beside the output is held with a non-blocking
``fcntl.flock`` by every writer (``publish`` takes it for any replacement of the file);
a second invocation on the same output fails at once (``LockedError``). The lock file is
never followed through a symbolic link nor truncated unless it is a lock of ours.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import platform
import shutil
import tempfile
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pandas as pd

# the lock lives in ``lock``; its names stay importable from here
from .integrity import DamagedError as DamagedError
from .integrity import check_file, missing_runs
from .lock import LockedError as LockedError
from .lock import OutputLock as OutputLock
from .lock import StoreError as StoreError
from .lock import check_lock_path as check_lock_path
from .lock import holds as holds
from .lock import lock_path as lock_path

FORMAT = "bearing-dataset"
FORMAT_VERSION = 1
CHUNK_SAMPLES = 1 << 20
COPY_BATCH = 20  # runs copied per opening of the file being assembled
COMPRESSION = {"compression": "gzip", "compression_opts": 4, "shuffle": True, "fletcher32": True}

DONE, FAILED, ERROR = "done", "failed", "error"
# failed: the simulation diverged (deterministic: kept, not recomputed);
# error: an unexpected exception or a dead worker (recomputed by the next invocation).
STATUSES = (DONE, FAILED, ERROR)

# Sensor position of each body's channels in the bearing-datasets vocabulary.
SENSOR_MOUNTING = {
    "outer_ring": "outer_ring",
    "inner_ring": "shaft",
    "housing": "housing",
    "sensor": "housing",  # the accelerometer on the housing (bearing_cli.sensor_path)
}

# Notes for the columns that bearing-datasets does not define (``schema.describe``).
COLUMN_NOTES = {
    "status": "done, failed (diverged; kept, not recomputed) or error (recomputed next time)",
    "error": "why the run failed; empty when done",
    "wall_time_s": "wall time of the run's simulation, s",
    "seed": "seed of the run, derived from the run itself",
    "fault_detail": "fault as the simulator names it",
    "duration_s": "length of the record, s",
    "n_channels": "number of channels of the run",
    "channels": "comma-joined channel names of the run",
    "signal_file": "HDF5 path of the samples inside this file (row group and row 0)",
    "native_label": "fault_detail of the run",
    "fault_depth_um": "depth of the deepest local defect, um (-1: bottom never touched)",
    "fault_amplitude_um": "largest waviness amplitude or roughness deviation, um",
    "fault_orders": "orders of the waviness / roughness profiles, comma-joined",
    "faults_json": "every active fault entry of the run, JSON",
}


# Columns of bearing-datasets schema 2 (REQUIRED and OPTIONAL): described there.
STANDARD_COLUMNS = frozenset(
    """
    dataset signal_id recording_id native_label channel sensor_location fs n_samples
    fault_type fault_location sensor_at_fault signal_file signal_row_group signal_row
    quantity unit sensitivity axis sensor_mounting speed_rpm speed_profile load load_unit
    operating_condition fault_origin fault_size_mm fault_severity fault_severity_level
    bearing_id bearing_model bpfo bpfi bsf ftf repetition run_id time_s rul_s
    """.split()
)


def column_notes(df: pd.DataFrame, swept: dict[str, str] | None = None) -> dict[str, str]:
    """Notes for every column bearing-datasets does not describe (``schema.describe``)."""
    notes = dict(COLUMN_NOTES)  # standard ones add to the standard description
    for col in df.columns:
        if swept and col in swept:
            notes[col] = f"swept scenario parameter {swept[col]}"
        elif col not in notes and col not in STANDARD_COLUMNS:
            notes[col] = "label field of the simulator (bearing_cli.faults.scenario_label)"
    return notes


# --- paths -----------------------------------------------------------------------------
def parts_dir(output: Path) -> Path:
    return output.with_name(output.name + ".parts")


def utc_now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def is_ours(path: Path) -> bool:
    try:
        if not h5py.is_hdf5(path):
            return False
        with h5py.File(path, "r") as f:
            return f.attrs.get("bearing_format") == FORMAT
    except OSError:
        return False


def check_writable(output: Path, overwrite: bool = False, update: bool = False) -> None:
    """Raise ``StoreError`` unless ``output`` can be written; creates nothing.

    An existing file must be a dataset of ours: ``update`` (sweeps) updates it in place,
    ``overwrite`` (``simulate --force``) replaces it; otherwise it is an error.
    """
    output = Path(output)
    parent = output.parent if str(output.parent) else Path(".")
    if output.is_dir():
        raise StoreError(f"{output}: is a directory; give a file name such as data.h5")
    if not parent.exists():
        raise StoreError(f"{output}: cannot write: the directory {parent} does not exist")
    if not parent.is_dir():
        raise StoreError(f"{output}: cannot write: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise StoreError(f"{output}: cannot write: no permission to create files in {parent}")
    parts = parts_dir(output)
    if parts.is_symlink() or (parts.exists() and not parts.is_dir()):
        raise StoreError(f"{output}: cannot write: {parts} is in the way; remove it")
    check_lock_path(output)
    _probe_directory(output, parent)
    if output.exists():
        if not output.is_file():
            raise StoreError(f"{output}: exists and is not a regular file")
        try:
            check_file(output)
        except StoreError as exc:
            raise StoreError(
                f"{exc}; refusing to touch it (remove it or choose another output)"
            ) from None
        if not (overwrite or update):
            raise StoreError(f"{output}: exists; use --force to replace it")


def _probe_directory(output: Path, parent: Path) -> None:
    """Create and remove a file beside ``output``: the only test that a directory takes
    new files (``os.access`` says yes for root on /proc or a read-only mount)."""
    try:
        fd, name = tempfile.mkstemp(dir=parent, prefix=f".{output.name}.probe-")
    except OSError as exc:
        raise StoreError(f"{output}: cannot write in {parent}: {exc.strerror}") from None
    os.close(fd)
    os.unlink(name)


# --- provenance ------------------------------------------------------------------------
def versions() -> dict[str, str]:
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


def fsync_path(path: Path) -> None:
    """Flush a file's or a directory's data (a rename is durable once its directory is)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _atomic_publish(tmp: Path, final: Path) -> None:
    fsync_path(tmp)
    os.replace(tmp, final)
    fsync_path(final.parent if str(final.parent) else Path("."))


def publish(tmp: Path, output: Path) -> None:
    """Replace the dataset ``output`` by the finished file ``tmp`` (fsync, atomic rename),
    holding the output's lock (taken here unless the caller holds it), so that no writer
    ever replaces a dataset another one is writing (``LockedError``)."""
    if holds(output):
        _atomic_publish(tmp, output)
        return
    with OutputLock(output):
        _atomic_publish(tmp, output)


def _tmp_name(final: Path) -> Path:
    return final.with_name(f"{final.name}.tmp-{os.getpid()}")


def clean_temporaries(output: Path) -> None:
    """Remove temporaries of killed invocations (call with the lock held)."""
    for p in output.parent.glob(f"{output.name}.tmp-*"):
        with contextlib.suppress(OSError):
            p.unlink()
    parts = parts_dir(output)
    if parts.is_dir():
        for p in parts.glob("*.tmp-*"):
            with contextlib.suppress(OSError):
                p.unlink()


# --- runs: what is stored for each -----------------------------------------------------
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
    channels: list[list[str]]  # [name, quantity, unit, axis, body]
    scenario_yaml: str
    parameters: dict
    diagnostics: dict
    computed_utc: str
    bearing_version: str

    def attrs(self) -> dict[str, Any]:
        return {
            "recording_id": self.recording_id,
            "status": self.status,
            "error": self.error,
            "seed": np.int64(self.seed),
            "repetition": np.int64(self.repetition),
            "wall_time_s": float(self.wall_time_s),
            "fs": float(self.fs),
            "n_samples": np.int64(self.n_samples),
            "label": json.dumps(self.label),
            "channels": json.dumps(self.channels),
            "computed_utc": self.computed_utc,
            "bearing_version": self.bearing_version,
        }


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
            [c.name, c.quantity, c.unit, c.axis, c.body]
            for c in (result.channels[n] for n in result.signals)
        ],
        scenario_yaml=run.scenario_yaml(),
        parameters=result.parameters,
        diagnostics=result.diagnostics.to_dict(),
        computed_utc=utc_now(),
        bearing_version=versions()["bearing"],
    )


def record_from_failure(run, status: str, error: str, wall_time_s: float, label: dict) -> RunRecord:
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


def _text(group: h5py.Group, name: str, text: str) -> None:
    group.create_dataset(name, data=text, dtype=h5py.string_dtype())


def _write_run(group: h5py.Group, record: RunRecord, signals: dict[str, np.ndarray]) -> None:
    group.attrs.update(record.attrs())
    meta = group.create_group("meta")
    _text(meta, "scenario.yaml", record.scenario_yaml)
    _text(meta, "parameters.json", json.dumps(record.parameters, sort_keys=True))
    _text(meta, "diagnostics.json", json.dumps(record.diagnostics, sort_keys=True))
    for name, quantity, unit, axis, _body in record.channels:
        data = np.asarray(signals[name])
        opts = dict(COMPRESSION, chunks=(min(data.shape[0], CHUNK_SAMPLES),)) if data.size else {}
        ds = group.create_dataset(name, data=data, **opts)
        ds.attrs.update({"quantity": quantity, "unit": unit, "axis": axis, "fs": record.fs})


def _read_record(group: h5py.Group) -> RunRecord:
    a = group.attrs
    meta = group["meta"]
    return RunRecord(
        recording_id=str(a["recording_id"]),
        status=str(a["status"]),
        error=str(a["error"]),
        seed=int(a["seed"]),
        repetition=int(a["repetition"]),
        wall_time_s=float(a["wall_time_s"]),
        fs=float(a["fs"]),
        n_samples=int(a["n_samples"]),
        label=json.loads(a["label"]),
        channels=json.loads(a["channels"]),
        scenario_yaml=meta["scenario.yaml"].asstr()[()],
        parameters=json.loads(meta["parameters.json"].asstr()[()]),
        diagnostics=json.loads(meta["diagnostics.json"].asstr()[()]),
        computed_utc=str(a["computed_utc"]),
        bearing_version=str(a["bearing_version"]),
    )


def write_part(output: Path, record: RunRecord, signals: dict[str, np.ndarray]) -> Path:
    """Write one finished run to ``<out>.parts/<id>.h5`` atomically."""
    directory = parts_dir(output)
    directory.mkdir(exist_ok=True)
    final = directory / f"{record.recording_id}.h5"
    tmp = _tmp_name(final)
    with h5py.File(tmp, "w") as f:
        f.attrs["bearing_part"] = FORMAT_VERSION
        _write_run(f.create_group("run"), record, signals)
    _atomic_publish(tmp, final)
    return final


@dataclass
class Source:
    """Where a finished run is stored: an HDF5 file and the group inside it."""

    path: Path
    group: str
    record: RunRecord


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
                record = _read_record(f["run"])
        except (OSError, KeyError, ValueError):
            continue
        found[record.recording_id] = Source(p, "run", record)
    return found


def read_existing(output: Path) -> dict[str, Source]:
    """Runs of an existing dataset of ours (empty if there is none)."""
    if not output.exists():
        return {}
    found = {}
    with h5py.File(output, "r") as f:
        for rid, group in f.get("runs", {}).items():
            found[rid] = Source(output, f"runs/{rid}", _read_record(group))
    return found


# --- tables ----------------------------------------------------------------------------
LABEL_COLUMNS = ("fault_type", "fault_location", "fault_detail", "fault_size_mm")


def _orders(resolved: dict) -> tuple[str, dict[str, float]]:
    from .geometry import kinematic_frequencies
    from .scenario import BearingSpec

    g = BearingSpec.model_validate(resolved["bearing"]).resolve()
    return g.name, kinematic_frequencies(g, 1.0).orders


def _scalar_columns(values: list[Any]) -> list[Any]:
    """A column of swept values: numbers and booleans stay, anything else is JSON text."""

    def simple(v):
        return isinstance(v, (bool, int, float)) and v is not None

    if all(isinstance(v, bool) for v in values):
        return values
    if all(simple(v) and not isinstance(v, bool) for v in values):
        return values
    return [v if isinstance(v, str) else json.dumps(v, sort_keys=True) for v in values]


def _sensor_at_fault(sensor_location: str, fault_location: str) -> bool:
    """bearing-datasets' rule: the sensor is at (or contains, or is in) a fault location."""

    def contains(a, b):
        return a == b or (b.startswith(a + "_") and not b.endswith("_supply"))

    parts = [p for p in fault_location.split("+") if p not in ("none", "unknown")]
    return sensor_location != "unknown" and any(
        contains(sensor_location, p) or contains(p, sensor_location) for p in parts
    )


def build_tables(plan, records: dict[str, RunRecord]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The runs table (one row per run) and the signals table (one row per channel)."""
    run_rows, signal_rows = [], []
    orders_cache: dict[str, tuple[str, dict]] = {}
    swept = {
        column_name(p): _scalar_columns([get_swept(r, p) for r in plan.runs]) for p in plan.paths
    }
    extra_label = sorted({k for rec in records.values() for k in rec.label} - set(LABEL_COLUMNS))
    for i, run in enumerate(plan.runs):
        rec = records[run.run_id]
        res = run.resolved
        key = json.dumps(res["bearing"], sort_keys=True)
        if key not in orders_cache:
            orders_cache[key] = _orders(res)
        model, orders = orders_cache[key]
        op = res["operating"]
        end = op.get("shaft_speed_end_hz")
        profile = (
            "constant"
            if end is None or end == op["shaft_speed_hz"]
            else "increasing"
            if end > op["shaft_speed_hz"]
            else "decreasing"
        )
        label = {
            "fault_type": "unknown",
            "fault_location": "unknown",
            "fault_detail": "unknown",
            "fault_size_mm": 0.0,
            **rec.label,
        }
        row = {
            "recording_id": run.run_id,
            "dataset": plan.name,
            "status": rec.status,
            "error": rec.error,
            "wall_time_s": rec.wall_time_s,
            "seed": np.int64(run.seed),
            "repetition": np.int64(run.repeat),
            **{k: label[k] for k in LABEL_COLUMNS},
            **{k: _plain(label.get(k, "none")) for k in extra_label},
            "bearing_model": model,
            "speed_rpm": 60.0 * op["shaft_speed_hz"],
            "speed_profile": profile,
            "load": float(op["radial_load_n"]),
            "load_unit": "N",
            **{k: float(orders[k]) for k in ("bpfo", "bpfi", "bsf", "ftf")},
            "fs": float(res["sensor"]["sample_rate_hz"]),
            "n_samples": np.int64(rec.n_samples),
            "duration_s": float(res["simulation"]["duration_s"]),
            "n_channels": np.int64(len(res["sensor"]["channels"])),
            "channels": ",".join(res["sensor"]["channels"]),
            **{c: values[i] for c, values in swept.items()},
        }
        run_rows.append(row)
        for name, quantity, unit, axis, body in rec.channels:
            sensor_location = "test_bearing"
            signal_rows.append(
                {
                    "dataset": plan.name,
                    "signal_id": f"{run.run_id}/{name}",
                    "recording_id": run.run_id,
                    "native_label": label["fault_detail"],
                    "channel": name,
                    "sensor_location": sensor_location,
                    "fs": rec.fs,
                    "n_samples": np.int64(rec.n_samples),
                    "fault_type": label["fault_type"],
                    "fault_location": label["fault_location"],
                    "sensor_at_fault": _sensor_at_fault(sensor_location, label["fault_location"]),
                    "signal_file": f"runs/{run.run_id}/{name}",
                    "signal_row_group": np.int64(0),
                    "signal_row": np.int64(0),
                    "quantity": quantity,
                    "unit": unit,
                    "sensitivity": "none",
                    "axis": axis,
                    "sensor_mounting": SENSOR_MOUNTING.get(body, "none"),
                    **{k: row[k] for k in _RUN_COLUMNS_PER_SIGNAL},
                    **{k: row[k] for k in extra_label},
                    **{c: row[c] for c in swept},
                }
            )
    runs = pd.DataFrame(run_rows)
    signals = pd.DataFrame(signal_rows, columns=_signal_columns(plan, extra_label))
    return runs, signals


# Columns of the runs table repeated on each of its signals' rows.
_RUN_COLUMNS_PER_SIGNAL = (
    "speed_rpm",
    "speed_profile",
    "load",
    "load_unit",
    "fault_size_mm",
    "bearing_model",
    "bpfo",
    "bpfi",
    "bsf",
    "ftf",
    "repetition",
    "fault_detail",
    "seed",
    "duration_s",
)


def _signal_columns(plan, extra_label) -> list[str]:
    return [
        "dataset",
        "signal_id",
        "recording_id",
        "native_label",
        "channel",
        "sensor_location",
        "fs",
        "n_samples",
        "fault_type",
        "fault_location",
        "sensor_at_fault",
        "signal_file",
        "signal_row_group",
        "signal_row",
        "quantity",
        "unit",
        "sensitivity",
        "axis",
        "sensor_mounting",
        *_RUN_COLUMNS_PER_SIGNAL,
        *extra_label,
        *map(column_name, plan.paths),
    ]


RUN_COLUMNS = frozenset(
    """
    recording_id dataset status error wall_time_s seed repetition bearing_model speed_rpm
    speed_profile load load_unit bpfo bpfi bsf ftf fs n_samples duration_s n_channels
    channels
    """.split()
) | set(LABEL_COLUMNS)


def column_name(path: str) -> str:
    """Table column of a swept scenario path: ``operating.shaft_speed_hz`` ->
    ``operating__shaft_speed_hz`` (PyTables column names must be identifiers); a path that
    is also a column of the table (``seed``) gets a ``sweep__`` prefix."""
    name = path.replace(".", "__")
    return f"sweep__{name}" if name in RUN_COLUMNS or name.startswith("fault_") else name


def _plain(value: Any) -> Any:
    if isinstance(value, (str, bool, int, float)):
        return value
    return json.dumps(value, sort_keys=True)


def get_swept(run, path: str) -> Any:
    """The resolved value at a swept path (the seed as swept: the run's is derived)."""
    from .sweep import get_path

    return run.point[path] if path == "seed" else get_path(run.resolved, path)


def _write_table(path: Path, key: str, df: pd.DataFrame) -> None:
    df = df.copy()
    for col in df.columns:
        if df[col].dtype == object or pd.api.types.is_string_dtype(df[col]):
            df[col] = df[col].astype(str)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # NaturalNameWarning for dotted column names
        if df.empty:
            # PyTables' "table" format cannot hold no rows; "fixed" gives every string
            # column a 1 MB block even when empty (38 MB for a dataset of failed runs):
            # no rows, so float columns lose nothing
            df.astype(float).to_hdf(path, key=key, mode="a", format="fixed")
        else:
            df.to_hdf(
                path,
                key=key,
                mode="a",
                format="table",
                data_columns=True,
                index=False,
                encoding="utf-8",
                complevel=4,
                complib="zlib",
            )


# --- assembly --------------------------------------------------------------------------
def assemble(
    output: Path,
    plan,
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
    tmp = _tmp_name(output)
    try:
        write_header(tmp, plan, records, command)
        with h5py.File(tmp, "a") as f:
            group = f.create_group("runs")
            for rid, (rec, samples) in fresh.items():
                _write_run(group.create_group(rid), rec, samples)
        copy_runs(tmp, sources)
        publish(tmp, output)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_header(path: Path, plan, records: dict[str, RunRecord], command: str) -> dict:
    """Create ``path`` with everything of a dataset but the runs: the tables, the root
    attributes, the config and the provenance (returned)."""
    runs, signals = build_tables(plan, records)
    with h5py.File(path, "w"):
        pass
    _write_table(path, "tables/runs", runs)
    _write_table(path, "tables/signals", signals)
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
        _text(f, "config.yaml", plan.text)
        _text(f, "provenance.json", json.dumps(provenance, indent=1, sort_keys=True))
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


def write_simulation(output: Path, result, command: str = "", source: str = "") -> None:
    """Write one simulated run as a one-run dataset (the layout of a sweep), atomically."""
    from .scenario import Scenario
    from .sweep import plan_from_scenario

    output = Path(output)
    scenario = Scenario.model_validate(result.parameters["scenario"])
    plan = plan_from_scenario(scenario, result.scenario_yaml, source=source or output.stem)
    run = plan.runs[0]
    record = record_from_result(run, result, result.diagnostics.wall_time_s)
    assemble(output, plan, {}, command, fresh={run.run_id: (record, result.signals)})


# --- reading ---------------------------------------------------------------------------
class Signals:
    """Lazy access to the samples of a dataset; nothing is read before it is asked for.

    ``signals[run_id]`` -> {channel: array}; ``signals[run_id, channel]`` -> array;
    ``signals.table`` the per-signal table; ``signals.stack(channel, run_ids)`` a 2-D array
    (runs x samples) for learning. The file is opened on first use (again in each
    process, so a ``Signals`` can go to PyTorch DataLoader workers); ``close()`` or a
    ``with`` block closes it.
    """

    def __init__(self, path: Path, table: pd.DataFrame, run_ids: list[str]):
        self.path = Path(path)
        self.table = table
        self._run_ids = run_ids
        self._file: h5py.File | None = None
        self._pid = None

    def _h5(self) -> h5py.File:
        if self._file is None or self._pid != os.getpid():
            self._file = h5py.File(self.path, "r")
            self._pid = os.getpid()
        return self._file

    def location(self, run_id: str) -> tuple[Path, str]:
        """The file holding a run and the run's group in it."""
        return self.path, f"runs/{run_id}"

    def _group(self, run_id: str) -> h5py.Group:
        return self._h5()["runs"][run_id]

    def missing(self, run_ids: list[str]) -> list[str]:
        """Runs of ``run_ids`` whose group or a channel of theirs is missing."""
        return missing_runs(self.path, run_ids)

    def attrs(self, run_id: str, channel: str | None = None) -> dict[str, Any]:
        """Attributes of a run's group (or of one of its channels)."""
        group = self._group(run_id)
        return dict((group if channel is None else group[channel]).attrs)

    def __getitem__(self, key):
        if isinstance(key, tuple):
            run_id, channel = key
            return self._group(run_id)[channel][()]
        group = self._group(key)
        names = [c[0] for c in json.loads(group.attrs["channels"])]
        return {name: group[name][()] for name in names}

    def channels(self, run_id: str) -> list[str]:
        return [c[0] for c in json.loads(self._group(run_id).attrs["channels"])]

    def keys(self) -> list[str]:
        """Ids of the runs that have samples."""
        return list(self._run_ids)

    def __iter__(self) -> Iterator[str]:
        return iter(self._run_ids)

    def __len__(self) -> int:
        return len(self._run_ids)

    def __contains__(self, run_id) -> bool:
        return run_id in self._run_ids

    def stack(self, channel: str, run_ids=None) -> np.ndarray:
        """Samples of ``channel`` for ``run_ids`` (default: every run with samples)."""
        ids = list(self._run_ids if run_ids is None else run_ids)
        arrays = [self[rid, channel] for rid in ids]
        lengths = {a.shape[0] for a in arrays}
        if len(lengths) > 1:
            raise ValueError(f"runs have different lengths {sorted(lengths)}; crop them")
        return np.stack(arrays) if arrays else np.zeros((0, 0))

    def meta(self, run_id: str) -> dict[str, Any]:
        """Stored metadata of a run: parameters, diagnostics, scenario_yaml, label."""
        g = self._group(run_id)
        return {
            "parameters": json.loads(g["meta/parameters.json"].asstr()[()]),
            "diagnostics": json.loads(g["meta/diagnostics.json"].asstr()[()]),
            "scenario_yaml": g["meta/scenario.yaml"].asstr()[()],
            "label": json.loads(g.attrs["label"]),
        }

    def close(self) -> None:
        if self._file is not None and self._pid == os.getpid():
            self._file.close()
        self._file = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __getstate__(self):
        return {**self.__dict__, "_file": None, "_pid": None}


@dataclass
class Dataset:
    """A dataset on disk: ``runs`` (DataFrame), ``signals`` (lazy), provenance, config.

    Unpacks as ``runs, signals = bearing_cli.load(path)``.
    """

    runs: pd.DataFrame
    signals: Signals
    provenance: dict
    config: str

    def __iter__(self):
        return iter((self.runs, self.signals))

    def close(self) -> None:
        self.signals.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _read_table(path: Path, key: str) -> pd.DataFrame:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return pd.read_hdf(path, key)


def open_dataset(path: str | Path) -> Dataset:
    """Open a dataset written by bearing: ``StoreError`` (``integrity.DamagedError`` for a
    damaged one) with one line that says what is wrong, if it is not a complete one."""
    path = Path(path)
    check_file(path)
    try:
        runs = _read_table(path, "tables/runs")
        table = _read_table(path, "tables/signals")
        with h5py.File(path, "r") as f:
            provenance = json.loads(f["provenance.json"].asstr()[()])
            config = f["config.yaml"].asstr()[()]
        done = runs.loc[runs["status"] == DONE, "recording_id"].tolist()
    except Exception as exc:  # noqa: BLE001 - PyTables and pandas raise many types
        raise DamagedError(f"{path}: is damaged: cannot read its tables ({exc})") from None
    from .shards import signals_of  # a sharded dataset's samples are in its shard files

    signals = signals_of(path, table, done)
    lost = signals.missing(done)
    if lost:
        raise DamagedError(
            f"{path}: is damaged: {len(lost)} of its {len(done)} finished run(s) have no"
            f" samples in /runs (first: {lost[0]})"
        )
    return Dataset(runs=runs, signals=signals, provenance=provenance, config=config)


load = open_dataset


def signals_equal(a: Path, b: Path, run_id: str) -> bool:
    """Whether a run has the same samples in two datasets (for tests and checks)."""
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        ga, gb = fa["runs"][run_id], fb["runs"][run_id]
        names = json.loads(ga.attrs["channels"])
        if names != json.loads(gb.attrs["channels"]):
            return False
        return all(np.array_equal(ga[n[0]][()], gb[n[0]][()]) for n in names)
