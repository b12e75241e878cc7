"""Reading a dataset: ``load(path)`` -> ``Dataset`` (tables, provenance, config) whose
``signals`` (``Signals``) read samples lazily, from one file or from the shards of a
sharded dataset (``ShardedSignals``).

``load`` first checks that the file is a complete dataset (``integrity.check_file``) and
that every finished run has its samples: ``StoreError`` / ``DamagedError`` with one line
that says what is wrong otherwise.
"""

from __future__ import annotations

import json
import os
from collections import OrderedDict
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pandas as pd

from .integrity import DamagedError, check_file, missing_runs
from .records import META, channel_names
from .shards import Index, is_index, read_index
from .status import DONE
from .tables import read_table

MAX_OPEN_SHARDS = 16  # shard files a reader keeps open at a time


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
        names = channel_names(group)
        return {name: group[name][()] for name in names}

    def channels(self, run_id: str) -> list[str]:
        return channel_names(self._group(run_id))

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
        meta = {name: read(g["meta"][text].asstr()[()]) for name, (text, _, read) in META.items()}
        return {**meta, "label": json.loads(g.attrs["label"])}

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


class ShardedSignals(Signals):
    """``Signals`` of a sharded dataset: each run read from its shard file (at most
    ``MAX_OPEN_SHARDS`` open at a time, opened again in each process)."""

    def __init__(self, path: Path, table, run_ids: list[str], index: Index):
        super().__init__(path, table, run_ids)
        self._index = index
        self._open: OrderedDict[int, h5py.File] = OrderedDict()

    def location(self, run_id: str) -> tuple[Path, str]:
        return self.path.parent / self._index.files[self._index.shard_of[run_id]], (
            f"runs/{run_id}"
        )

    def _group(self, run_id: str) -> h5py.Group:
        if self._pid != os.getpid():  # a fresh process: the handles are not ours
            self._open, self._pid = OrderedDict(), os.getpid()
        k = self._index.shard_of[run_id]
        f = self._open.pop(k, None)
        if f is None:
            if len(self._open) >= MAX_OPEN_SHARDS:
                self._open.popitem(last=False)[1].close()
            f = h5py.File(self.path.parent / self._index.files[k], "r")
        self._open[k] = f  # most recently used last
        return f["runs"][run_id]

    def missing(self, run_ids: list[str]) -> list[str]:
        """Runs of ``run_ids`` whose shard, group or a channel of theirs is missing."""
        by_shard: dict[int, list[str]] = {}
        lost = [rid for rid in run_ids if rid not in self._index.shard_of]
        for rid in run_ids:
            if rid in self._index.shard_of:
                by_shard.setdefault(self._index.shard_of[rid], []).append(rid)
        for k, rids in by_shard.items():
            path = self.path.parent / self._index.files[k]
            try:
                lost += missing_runs(path, rids)
            except (OSError, KeyError):  # the shard is gone or unreadable
                lost += rids
        return lost

    def close(self) -> None:
        if self._pid == os.getpid():
            for f in self._open.values():
                f.close()
        self._open = OrderedDict()

    def __getstate__(self):
        return {**super().__getstate__(), "_open": OrderedDict()}


def signals_of(path: Path, table, run_ids: list[str]) -> Signals:
    """The lazy samples of a dataset, one file or sharded."""
    if is_index(path):
        return ShardedSignals(path, table, run_ids, read_index(path))
    return Signals(path, table, run_ids)


def open_dataset(path: str | Path) -> Dataset:
    """Open a dataset written by bearing: ``StoreError`` (``integrity.DamagedError`` for a
    damaged one) with one line that says what is wrong, if it is not a complete one."""
    path = Path(path)
    check_file(path)
    try:
        runs = read_table(path, "tables/runs")
        table = read_table(path, "tables/signals")
        with h5py.File(path, "r") as f:
            provenance = json.loads(f["provenance.json"].asstr()[()])
            config = f["config.yaml"].asstr()[()]
        done = runs.loc[runs["status"] == DONE, "recording_id"].tolist()
    except Exception as exc:  # noqa: BLE001 - PyTables and pandas raise many types
        raise DamagedError(f"{path}: is damaged: cannot read its tables ({exc})") from None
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
        if ga.attrs["channels"] != gb.attrs["channels"]:
            return False
        return all(np.array_equal(ga[name][()], gb[name][()]) for name in channel_names(ga))
