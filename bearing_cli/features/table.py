"""Features of a whole dataset: parallel, streamed extraction, storage and ranking.

``extract_dataset(path)`` computes ``extract.channel_features`` for every channel of every
finished run of a dataset written by ``bearing_cli.dataset``; joblib workers open the file
read-only and read one run at a time, so memory stays at one run per worker. The result
is the runs table (labels, operating point, swept parameters) joined with one column per
``<channel>:<feature>``, one row per run.

Stored in the dataset as the group ``/features`` (its layout: ``dataset.feature_rows``).
A re-run computes only the runs whose row is missing, whose fingerprint changed, or all
of them if the feature set's version or parameters (``config_digest``) changed. Writing
follows ``dataset.safety``'s rule that a dataset is only ever replaced whole: the file is
copied to ``<data>.tmp-<pid>``, the group written there, fsync-ed and renamed over it,
with the dataset's lock (``<data>.lock``) held for the whole invocation.

Ranking the columns (``rank_features``) lives in ``ranking``; its names are importable
from here too.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from ..dataset.feature_rows import (
    StoredFeatures,
    fingerprint,
    read_feature_group,
    write_feature_rows,
)
from ..dataset.reader import Dataset, open_dataset
from ..dataset.records import channel_names, utc_now, versions
from ..dataset.safety import LockedError, OutputLock, StoreError, clean_temporaries, staged
from ..dataset.status import DONE
from ..limits import worker_count
from .errors import DamagedRunError as DamagedRunError
from .errors import FeatureError
from .extract import FEATURE_SET_VERSION, FeatureConfig, channel_features, fault_frequencies_hz
from .ranking import (  # noqa: F401  (re-exported: the table's users rank it)
    RANK_ORDERS,
    SEPARATOR,
    check_rank_options,
    feature_columns,
    fisher_score,
    mutual_information,
    rank_features,
)

TABLE_SUFFIXES = (".parquet", ".csv")


# --- inputs ----------------------------------------------------------------------------
def open_checked(path: str | Path) -> Dataset:
    """``open_dataset`` with its message as a ``FeatureError`` (missing, not HDF5,
    not ours, truncated, groups missing: see ``dataset.integrity``)."""
    try:
        return open_dataset(path)
    except StoreError as exc:
        raise FeatureError(str(exc)) from None


def check_output(path: str | Path, suffixes: Sequence[str] = TABLE_SUFFIXES) -> Path:
    """Raise ``FeatureError`` unless a file can be written at ``path`` with a known suffix."""
    path = Path(path)
    if path.is_dir():
        raise FeatureError(f"{path}: is a directory; give a file name")
    if path.suffix.lower() not in suffixes:
        raise FeatureError(
            f"{path}: unknown output format {path.suffix or '(none)'!r};"
            f" use one of {', '.join(suffixes)}"
        )
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise FeatureError(f"{path}: cannot write: the directory {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise FeatureError(f"{path}: cannot write: permission denied")
    return path


def run_shaft_hz(runs_row: pd.Series, parameters: dict | None = None) -> float:
    """Mean shaft speed of a run, Hz: ``speed_rpm / 60``, or the mean of a linear ramp."""
    start = float(runs_row["speed_rpm"]) / 60.0
    if parameters:
        op = parameters.get("scenario", {}).get("operating", {})
        end = op.get("shaft_speed_end_hz")
        if end:
            return 0.5 * (float(op.get("shaft_speed_hz", start)) + float(end))
    return start


# --- one run (in a worker) -------------------------------------------------------------
_MALLOC_TUNED = False


def tune_malloc() -> bool:
    """Keep freed memory in this process's heap instead of returning it to the system.

    The features allocate many temporaries of ~1 MB; glibc serves those with ``mmap`` and
    unmaps them on ``free``, so every call page-faults them in again: about a quarter of
    the time goes to the kernel. Raising ``M_MMAP_THRESHOLD`` to 32 MB and
    ``M_TRIM_THRESHOLD`` to 256 MB (``mallopt(3)``) removes that; the process keeps up to
    256 MB of freed memory. Used in the worker processes and by the command; a no-op
    (False) where the C library has no ``mallopt``.
    """
    global _MALLOC_TUNED
    if _MALLOC_TUNED:
        return True
    try:
        import ctypes
        import ctypes.util

        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        m_trim_threshold, m_mmap_threshold = -1, -3
        ok = libc.mallopt(m_mmap_threshold, 32 << 20) == 1
        ok = ok and libc.mallopt(m_trim_threshold, 256 << 20) == 1
    except (OSError, AttributeError):
        return False
    _MALLOC_TUNED = ok
    return ok


def run_features(
    path: str | Path,
    recording_id: str,
    speed_rpm: float,
    orders: dict[str, float],
    config: FeatureConfig,
    tune: bool = False,
    group_path: str | None = None,
) -> tuple[str, str, dict, str]:
    """Features of every channel of one run, read from ``path`` opened read-only.

    Returns ``(recording_id, fingerprint, {"<channel>:<feature>": value}, problem)``.
    Channels that are not 1-D or not in ``config.channels`` (when given) are skipped.
    ``problem`` is empty for a sound run; a channel with samples that are not finite (NaN,
    inf) or that cannot be read (a damaged chunk) has no features and is named there.
    ``tune``: call ``tune_malloc`` first (done in worker processes). ``group_path``: the
    run's group in ``path`` (default ``runs/<recording_id>``; ``Signals.location``
    gives both for a sharded dataset).
    """
    if tune:
        tune_malloc()
    out: dict[str, float] = {}
    problems: list[str] = []
    with h5py.File(path, "r") as f:
        group = f[group_path or f"runs/{recording_id}"]
        fp = fingerprint(group.attrs)
        fs = float(group.attrs["fs"])
        parameters = None
        if "meta/parameters.json" in group:
            parameters = json.loads(group["meta/parameters.json"].asstr()[()])
        shaft_hz = run_shaft_hz(pd.Series({"speed_rpm": speed_rpm}), parameters)
        fault_hz = fault_frequencies_hz(shaft_hz, orders)
        names = channel_names(group)
        for name in names:
            if config.channels is not None and name not in config.channels:
                continue
            ds = group[name]
            if ds.ndim != 1 or ds.shape[0] < 64:
                continue
            try:
                x = ds[()]
            except OSError as exc:  # e.g. a fletcher32 checksum mismatch
                problems.append(f"{name}: cannot be read ({str(exc).splitlines()[0]})")
                continue
            bad = int(x.shape[0] - np.count_nonzero(np.isfinite(x)))
            if bad:
                problems.append(f"{name}: {bad} of {x.shape[0]} samples are not finite")
                continue
            feats = channel_features(x, fs, shaft_hz, fault_hz, config)
            out.update({f"{name}{SEPARATOR}{k}": v for k, v in feats.items()})
    return recording_id, fp, out, "; ".join(problems)


# --- the features group ----------------------------------------------------------------
def write_feature_group(
    path: str | Path, values: pd.DataFrame, fingerprints: dict[str, str], config: FeatureConfig
) -> None:
    """Replace the ``/features`` group of the dataset ``path`` (copy, write, rename).

    Call with the dataset's lock held (``OutputLock``).
    """
    path = Path(path)
    with staged(path) as tmp:  # fsync-ed and renamed over the dataset, or deleted
        shutil.copyfile(path, tmp)
        with h5py.File(tmp, "a") as f:
            write_feature_rows(
                f,
                values,
                fingerprints,
                {
                    "feature_set_version": FEATURE_SET_VERSION,
                    "config_digest": config.digest,
                    "config": json.dumps(config.to_dict(), sort_keys=True),
                    "computed_utc": utc_now(),
                    "bearing_version": versions()["bearing"],
                },
            )


# --- the whole dataset -----------------------------------------------------------------
@dataclass
class FeatureResult:
    table: pd.DataFrame  # runs table joined with the feature columns, one row per run
    n_computed: int
    n_reused: int
    n_channels: int
    stored: bool
    wall_time_s: float
    damaged: dict[str, str] = field(default_factory=dict)  # run id -> what is wrong
    written: Path | None = None  # the table file (``write_dataset_table``)

    @property
    def feature_columns(self) -> list[str]:
        return feature_columns(self.table)


def _orders(row: pd.Series) -> dict[str, float]:
    return {k: float(row[k]) for k in ("ftf", "bpfo", "bpfi", "bsf")}


def extract_dataset(
    path: str | Path,
    config: FeatureConfig | None = None,
    n_jobs: int = 1,
    save: bool = True,
    recompute: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> FeatureResult:
    """Features of every finished run of the dataset ``path`` (see the module docstring).

    ``save`` stores them in ``/features`` (reusing current rows unless ``recompute``);
    ``progress(done, total)`` is called as runs finish. Raises ``FeatureError`` for bad
    input and ``LockedError`` if another process writes the dataset.
    """
    from joblib import Parallel, delayed

    started = time.perf_counter()
    config = config or FeatureConfig()
    path = Path(path)
    dataset = open_checked(path)
    runs = dataset.runs
    check_channels(config, dataset.signals.table)
    signals = dataset.signals  # where each run is (its shard, for a sharded dataset)
    done_fs = runs.loc[runs["status"] == DONE, "fs"].astype(float)
    if config.band_hz is not None and len(done_fs) and config.band_hz[0] >= done_fs.min() / 2:
        raise FeatureError(
            f"demodulation band {config.band_hz[0]:g}-{config.band_hz[1]:g} Hz"
            f" starts above the Nyquist frequency {done_fs.min() / 2:g} Hz"
        )
    with contextlib.ExitStack() as stack:
        if save:
            _lock(stack, path)
        done = runs[runs["status"] == DONE]
        current_fp = {rid: fingerprint(signals.attrs(rid)) for rid in done["recording_id"]}
        signals.close()
        stored = None if recompute else read_feature_group(path)
        reuse: list[str] = []
        if (
            stored is not None
            and stored.digest == config.digest
            and stored.version == FEATURE_SET_VERSION
        ):
            reuse = [
                rid
                for rid in done["recording_id"]
                if stored.fingerprints.get(rid) == current_fp[rid]
            ]
        reuse_set = set(reuse)
        todo = done[~done["recording_id"].isin(reuse_set)]
        n_workers = worker_count(n_jobs, len(todo))
        workers = n_workers != 1  # joblib runs n_jobs=1 in this process: leave it alone
        tasks = [
            delayed(run_features)(
                str(signals.location(row["recording_id"])[0]),
                row["recording_id"],
                float(row["speed_rpm"]),
                _orders(row),
                config,
                workers,
                signals.location(row["recording_id"])[1],
            )
            for _, row in todo.iterrows()
        ]
        results: dict[str, tuple[str, dict]] = {}
        damaged: dict[str, str] = {}
        total = len(tasks)
        if tasks:
            parallel = Parallel(n_jobs=n_workers, return_as="generator_unordered")
            for i, (rid, fp, feats, problem) in enumerate(parallel(tasks), start=1):
                results[rid] = (fp, feats)
                if problem:
                    damaged[rid] = problem
                if progress is not None:
                    progress(i, total)
        values, fps = _merge_values(list(done["recording_id"]), stored, reuse_set, results)
        columns = list(values.columns)
        # damaged runs are not stored: the next invocation reads (and reports) them again
        keep = values.drop(index=list(damaged))
        if save and (tasks or stored is None or set(stored.values.index) != set(keep.index)):
            write_feature_group(path, keep, fps, config)
    table = done.reset_index(drop=True).merge(values.reset_index(), on="recording_id", how="left")
    n_channels = len({c.split(SEPARATOR, 1)[0] for c in columns})
    return FeatureResult(
        table=table,
        n_computed=len(tasks),
        n_reused=len(reuse),
        n_channels=n_channels,
        stored=save,
        wall_time_s=time.perf_counter() - started,
        damaged=damaged,
    )


def write_dataset_table(
    path: str | Path,
    output: str | Path | None = None,
    config: FeatureConfig | None = None,
    rank: tuple[str, str] | None = None,
    **extract,
) -> FeatureResult:
    """``extract_dataset(path, config, **extract)`` written as a table at ``output``
    (default ``<data>.features.parquet``; ``result.written``). ``rank``: ``(label, by)``
    of a ranking to come, checked on the finished runs before anything is computed.
    Raises ``FeatureError`` for bad input or a dataset without a finished run."""
    path, config = Path(path), config or FeatureConfig()
    output = check_output(output or path.with_name(path.stem + ".features.parquet"))
    dataset = open_checked(path)
    dataset.close()
    finished = dataset.runs[dataset.runs["status"] == DONE]
    if not len(finished):  # before extract_dataset, which would store an empty table
        raise FeatureError(f"{path}: no finished run to compute features of")
    if rank is not None:
        check_rank_options(finished, *rank)
    result = extract_dataset(path, config, **extract)
    if not len(result.table):
        raise FeatureError(f"{path}: no finished run to compute features of")
    write_table(result.table, output, config)
    result.written = output
    return result


def _merge_values(
    ids: list[str],
    stored: StoredFeatures | None,
    reused: set[str],
    results: dict[str, tuple[str, dict]],
) -> tuple[pd.DataFrame, dict[str, str]]:
    """One row per run in ``ids``: stored rows for ``reused`` ones, fresh ``results``
    (fingerprint, features) for the others; columns in first-seen order."""
    columns = list(stored.values.columns) if reused else []
    seen = set(columns)
    for rid in ids:
        for c in results.get(rid, ("", {}))[1]:
            if c not in seen:
                seen.add(c)
                columns.append(c)
    rows, fps = {}, {}
    for rid in ids:
        if rid in reused:
            rows[rid], fps[rid] = stored.values.loc[rid], stored.fingerprints[rid]
        else:
            rows[rid], fps[rid] = pd.Series(results[rid][1], dtype=float), results[rid][0]
    values = pd.DataFrame(
        [rows[rid].reindex(columns) for rid in ids],
        index=pd.Index(ids, name="recording_id"),
        columns=columns,
        dtype=float,
    )
    return values, fps


def check_channels(config: FeatureConfig, signals: pd.DataFrame) -> None:
    """``FeatureError`` if ``config.channels`` names a channel the dataset does not have."""
    have = list(dict.fromkeys(signals["channel"])) if len(signals) else []
    unknown = [c for c in config.channels or () if c not in have]
    if unknown:
        raise FeatureError(
            f"no channel {', '.join(map(repr, unknown))} in the dataset; its channels: "
            + (", ".join(have) or "none")
        )


def _lock(stack: contextlib.ExitStack, path: Path) -> None:
    """Hold the dataset's lock in ``stack``; ``FeatureError`` if it cannot be taken."""
    parent = path.parent if str(path.parent) else Path(".")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise FeatureError(
            f"{path}: cannot store features: the directory {parent} is not"
            " writable (use --no-store)"
        )
    try:
        stack.enter_context(OutputLock(path))
    except LockedError:
        raise
    except (StoreError, OSError) as exc:
        raise FeatureError(
            f"{path}: cannot lock the dataset to store features: {exc} (use --no-store)"
        ) from None
    clean_temporaries(path)  # of killed invocations, ours or a sweep's


CONFIG_KEY = b"bearing_feature_config"  # Parquet schema metadata: the FeatureConfig (JSON)


def write_table(table: pd.DataFrame, path: str | Path, config: FeatureConfig | None = None) -> Path:
    """Write a feature table as Parquet or CSV (by suffix); Parquet keeps ``config``."""
    path = check_output(path)
    if path.suffix.lower() == ".parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        arrow = pa.Table.from_pandas(table, preserve_index=False)
        if config is not None:
            meta = dict(arrow.schema.metadata or {})
            meta[CONFIG_KEY] = json.dumps(config.to_dict(), sort_keys=True).encode()
            arrow = arrow.replace_schema_metadata(meta)
        pq.write_table(arrow, path)
    else:
        table.to_csv(path, index=False)
    return path


def read_table_config(path: str | Path) -> dict | None:
    """The ``FeatureConfig`` (as a dict) stored with a Parquet feature table, if any."""
    path = Path(path)
    if path.suffix.lower() != ".parquet":
        return None
    import pyarrow.parquet as pq

    meta = pq.read_schema(path).metadata or {}
    return json.loads(meta[CONFIG_KEY]) if CONFIG_KEY in meta else None


def read_table(path: str | Path) -> pd.DataFrame:
    """Read a feature table written by ``write_table`` (Parquet or CSV)."""
    path = Path(path)
    if not path.is_file():
        raise FeatureError(f"{path}: no such file")
    try:
        if path.suffix.lower() == ".parquet":
            return pd.read_parquet(path)
        return pd.read_csv(path)
    except Exception as exc:  # pyarrow and the csv parser raise many types
        raise FeatureError(f"{path}: cannot read the table: {exc}") from None
