"""The tables of a dataset, in the vocabulary of bearing-datasets (schema 2).

``/tables/runs`` has one row per run (status, label, operating point, kinematic orders,
swept parameters); ``/tables/signals`` one row per channel of a run with samples, in the
columns bearing-datasets defines (``STANDARD_COLUMNS``) plus the run's. Both are
pandas/PyTables "table" datasets: ``pd.read_hdf(path, "tables/runs")``.

What the store cannot derive from a run's record comes from its caller's plan
(``TablePlan``: a ``sweep.SweepPlan``): the bearing's kinematic orders and the swept
values of each run.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import pandas as pd

from .records import RunRecord


class TablePlan(Protocol):
    """What the tables need of the runs' plan (``sweep.SweepPlan`` provides it)."""

    name: str
    runs: list  # of ``sweep.Run``: run_id, seed, repeat, resolved
    paths: list[str]  # swept scenario paths, in order

    def kinematic_orders(self) -> dict[str, tuple[str, dict[str, float]]]:
        """Run id -> (bearing model, {bpfo, bpfi, bsf, ftf} per shaft revolution)."""
        ...

    def swept_table(self) -> dict[str, list[Any]]:
        """Swept path -> its value in each run, in the order of ``runs``."""
        ...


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


LABEL_COLUMNS = ("fault_type", "fault_location", "fault_detail", "fault_size_mm")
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
_SIGNAL_COLUMNS = (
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
)
RUN_COLUMNS = frozenset(
    """
    recording_id dataset status error wall_time_s seed repetition bearing_model speed_rpm
    speed_profile load load_unit bpfo bpfi bsf ftf fs n_samples duration_s n_channels
    channels
    """.split()
) | set(LABEL_COLUMNS)


def column_notes(df: pd.DataFrame, swept: dict[str, str] | None = None) -> dict[str, str]:
    """Notes for every column bearing-datasets does not describe (``schema.describe``)."""
    notes = dict(COLUMN_NOTES)  # standard ones add to the standard description
    for col in df.columns:
        if swept and col in swept:
            notes[col] = f"swept scenario parameter {swept[col]}"
        elif col not in notes and col not in STANDARD_COLUMNS:
            notes[col] = "label field of the simulator (bearing_cli.faults.scenario_label)"
    return notes


def column_name(path: str) -> str:
    """Table column of a swept scenario path: ``operating.shaft_speed_hz`` ->
    ``operating__shaft_speed_hz`` (PyTables column names must be identifiers); a path that
    is also a column of the table (``seed``) gets a ``sweep__`` prefix."""
    name = path.replace(".", "__")
    return f"sweep__{name}" if name in RUN_COLUMNS or name.startswith("fault_") else name


def _scalar_columns(values: list[Any]) -> list[Any]:
    """A column of swept values: numbers and booleans stay, anything else is JSON text."""

    def simple(v):
        return isinstance(v, (bool, int, float)) and v is not None

    if all(isinstance(v, bool) for v in values):
        return values
    if all(simple(v) and not isinstance(v, bool) for v in values):
        return values
    return [v if isinstance(v, str) else json.dumps(v, sort_keys=True) for v in values]


def _plain(value: Any) -> Any:
    if isinstance(value, (str, bool, int, float)):
        return value
    return json.dumps(value, sort_keys=True)


def _sensor_at_fault(sensor_location: str, fault_location: str) -> bool:
    """bearing-datasets' rule: the sensor is at (or contains, or is in) a fault location."""

    def contains(a, b):
        return a == b or (b.startswith(a + "_") and not b.endswith("_supply"))

    parts = [p for p in fault_location.split("+") if p not in ("none", "unknown")]
    return sensor_location != "unknown" and any(
        contains(sensor_location, p) or contains(p, sensor_location) for p in parts
    )


def _speed_profile(operating: dict) -> str:
    end = operating.get("shaft_speed_end_hz")
    if end is None or end == operating["shaft_speed_hz"]:
        return "constant"
    return "increasing" if end > operating["shaft_speed_hz"] else "decreasing"


def _run_row(plan: TablePlan, run, rec: RunRecord, kinematics, extra_label, swept_row) -> dict:
    """The runs table's row of ``run``; ``kinematics``: (bearing model, orders)."""
    res = run.resolved
    model, orders = kinematics
    op = res["operating"]
    label = _label(rec)
    return {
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
        "speed_profile": _speed_profile(op),
        "load": float(op["radial_load_n"]),
        "load_unit": "N",
        **{k: float(orders[k]) for k in ("bpfo", "bpfi", "bsf", "ftf")},
        "fs": float(res["sensor"]["sample_rate_hz"]),
        "n_samples": np.int64(rec.n_samples),
        "duration_s": float(res["simulation"]["duration_s"]),
        "n_channels": np.int64(len(res["sensor"]["channels"])),
        "channels": ",".join(res["sensor"]["channels"]),
        **swept_row,
    }


def _label(rec: RunRecord) -> dict:
    return {
        "fault_type": "unknown",
        "fault_location": "unknown",
        "fault_detail": "unknown",
        "fault_size_mm": 0.0,
        **rec.label,
    }


def _signal_rows(plan: TablePlan, rec: RunRecord, row: dict, extra_label, swept) -> list[dict]:
    """The signals table's rows of a run (one per channel), given its runs-table ``row``."""
    rid, label = row["recording_id"], _label(rec)
    sensor_location = "test_bearing"
    return [
        {
            "dataset": plan.name,
            "signal_id": f"{rid}/{channel.name}",
            "recording_id": rid,
            "native_label": label["fault_detail"],
            "channel": channel.name,
            "sensor_location": sensor_location,
            "fs": rec.fs,
            "n_samples": np.int64(rec.n_samples),
            "fault_type": label["fault_type"],
            "fault_location": label["fault_location"],
            "sensor_at_fault": _sensor_at_fault(sensor_location, label["fault_location"]),
            "signal_file": f"runs/{rid}/{channel.name}",
            "signal_row_group": np.int64(0),
            "signal_row": np.int64(0),
            "quantity": channel.quantity,
            "unit": channel.unit,
            "sensitivity": "none",
            "axis": channel.axis,
            "sensor_mounting": SENSOR_MOUNTING.get(channel.body, "none"),
            **{k: row[k] for k in _RUN_COLUMNS_PER_SIGNAL},
            **{k: row[k] for k in extra_label},
            **{c: row[c] for c in swept},
        }
        for channel in rec.channels
    ]


def build_tables(
    plan: TablePlan, records: dict[str, RunRecord]
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The runs table (one row per run) and the signals table (one row per channel)."""
    orders = plan.kinematic_orders()
    swept = {column_name(p): _scalar_columns(v) for p, v in plan.swept_table().items()}
    extra_label = sorted({k for rec in records.values() for k in rec.label} - set(LABEL_COLUMNS))
    run_rows, signal_rows = [], []
    for i, run in enumerate(plan.runs):
        rec = records[run.run_id]
        swept_row = {c: values[i] for c, values in swept.items()}
        row = _run_row(plan, run, rec, orders[run.run_id], extra_label, swept_row)
        run_rows.append(row)
        signal_rows += _signal_rows(plan, rec, row, extra_label, swept)
    columns = [*_SIGNAL_COLUMNS, *extra_label, *swept]
    return pd.DataFrame(run_rows), pd.DataFrame(signal_rows, columns=columns)


def write_table(path: Path, key: str, df: pd.DataFrame) -> None:
    """Add ``df`` to the HDF5 file ``path`` as the pandas table ``key``."""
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


def read_table(path: Path, key: str) -> pd.DataFrame:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return pd.read_hdf(path, key)
