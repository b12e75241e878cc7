"""Sharded datasets: the runs spread over shard files, with a small index file over them.

``bearing sweep cfg.yaml -o data.h5 --shard-size 1000`` writes::

    data.h5          the index: what a one-file dataset has (root attributes,
                     /tables/runs, /tables/signals, /config.yaml, /provenance.json) but
                     no /runs; plus /shards/files (shard file names, beside the index),
                     /shards/recording_id and /shards/shard (each run's position in
                     files) and the root attribute bearing_shard_size
    data-00000.h5    a shard: /runs/<recording_id>/ groups exactly as in a one-file
    data-00001.h5    dataset; root attributes bearing_shard (format version) and
    ...              bearing_index (the index's file name)

``bearing_cli.load``, ``info`` and ``features`` read an index as they read a one-file
dataset: the tables come from the index, a run's samples from its shard
(``reader.ShardedSignals``; ``Signals.location(run_id)`` says which file).

Crash safety (the rules of ``safety``, applied to one file at a time):

1. every finished run is written to ``<index>.parts/<id>.h5`` as it finishes;
2. every ``shard_size`` finished runs are *sealed*: copied into a new shard through a
   temporary name, fsync-ed and renamed, then their parts are deleted. A shard is never
   modified after its rename;
3. when every run is done the index is written to a temporary and renamed over
   ``<index>``: that rename is the commit. Shards the new index does not reference are
   deleted after it.

A kill before 3 leaves the previous index and its shards untouched, plus *orphan*
shards (sealed, not yet referenced) and parts: the next invocation reuses the runs of
both. Shards are not rewritten: an update keeps the runs of the old shards where they
are and seals the new runs into new shards; a shard is deleted once the index references
none of its runs (a partly superseded shard keeps its dead runs until then; a
``--recompute`` writes fresh shards). A reader that opened the index before an update
may find a deleted shard: read a dataset while no sweep updates it.
"""

from __future__ import annotations

import contextlib
import glob
import re
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from . import safety
from .assembly import DatasetPlan, copy_runs, remove_parts, write_header
from .assembly import stored_state as _one_file_state
from .integrity import FORMAT
from .records import RunRecord, Source, read_parts, read_sources, write_part
from .status import DONE

SHARD_VERSION = 1


def shard_path(index: Path, number: int) -> Path:
    """``data.h5`` -> ``data-00003.h5`` (beside the index)."""
    return index.with_name(f"{index.stem}-{number:05d}{index.suffix}")


def is_index(path: Path) -> bool:
    """Whether ``path`` is the index of a sharded dataset."""
    try:
        if not Path(path).is_file() or not h5py.is_hdf5(path):
            return False
        with h5py.File(path, "r") as f:
            return f.attrs.get("bearing_format") == FORMAT and "shards" in f
    except OSError:
        return False


@dataclass
class Index:
    files: list[str]  # shard file names, in the index's directory
    shard_of: dict[str, int]  # run id -> position in ``files``
    shard_size: int


def read_index(path: Path) -> Index:
    with h5py.File(path, "r") as f:
        g = f["shards"]
        files = g["files"].asstr()[()].tolist()
        ids = g["recording_id"].asstr()[()].tolist()
        positions = g["shard"][()].tolist()
        size = int(f.attrs.get("bearing_shard_size", 0))
    return Index(files, dict(zip(ids, positions, strict=True)), size)


def our_shards(index: Path) -> dict[int, Path]:
    """Shard files of ``index`` on disk, referenced or not: number -> path."""
    index = Path(index)
    pattern = re.compile(re.escape(index.stem) + r"-(\d{5,})" + re.escape(index.suffix))
    found = {}
    for p in index.parent.glob(f"{glob.escape(index.stem)}-*{glob.escape(index.suffix)}"):
        match = pattern.fullmatch(p.name)
        if match is None or not p.is_file():
            continue
        try:
            with h5py.File(p, "r") as f:
                if f.attrs.get("bearing_index") != index.name:
                    continue  # somebody else's file with a name like ours: left alone
        except OSError:
            continue
        found[int(match.group(1))] = p
    return found


# --- what is on disk (either layout) -----------------------------------------------------
def read_existing(output: Path) -> dict[str, Source]:
    """Runs of the existing dataset, one file or sharded (empty if there is none)."""
    output = Path(output)
    if not is_index(output):
        return read_sources(output) if output.exists() else {}
    index = read_index(output)
    by_file: dict[int, set[str]] = {}
    for rid, k in index.shard_of.items():
        by_file.setdefault(k, set()).add(rid)
    found: dict[str, Source] = {}
    for k, rids in by_file.items():
        found.update(read_sources(output.parent / index.files[k], rids))
    missing = set(index.shard_of) - set(found)
    if missing:
        raise KeyError(f"{len(missing)} run(s) of the index are missing from their shards")
    return found


def read_leftovers(output: Path) -> dict[str, Source]:
    """Runs a killed invocation left: parts and orphan shards (unreadable ones ignored)."""
    output = Path(output)
    found = read_parts(output)
    referenced = set(read_index(output).files) if is_index(output) else set()
    for path in our_shards(output).values():
        if path.name in referenced:
            continue
        try:
            for rid, src in read_sources(path).items():
                if rid not in found or found[rid].record.status != DONE:
                    found[rid] = src
        except (OSError, KeyError, ValueError):
            continue
    return found


def stored_state(output: Path) -> dict | None:
    """Config hash, run ids and shard size (0: one file) of the existing dataset."""
    output = Path(output)
    if not is_index(output):
        state = _one_file_state(output)
        return None if state is None else {**state, "shard_size": 0}
    with h5py.File(output, "r") as f:
        sha = str(f.attrs.get("config_sha256", ""))
    index = read_index(output)
    return {"config_sha256": sha, "run_ids": sorted(index.shard_of), "shard_size": index.shard_size}


def clean_temporaries(output: Path) -> None:
    """Temporaries of killed invocations: the index's, the parts' and the shards' (call
    with the lock held)."""
    safety.clean_temporaries(output)
    stem, suffix = glob.escape(output.stem), glob.escape(output.suffix)
    for p in output.parent.glob(f"{stem}-*{suffix}.tmp-*"):
        with contextlib.suppress(OSError):
            p.unlink()


def remove_unreferenced(output: Path, keep: set[str]) -> None:
    """Delete the shards of ``output`` whose names are not in ``keep``."""
    for path in our_shards(output).values():
        if path.name not in keep:
            with contextlib.suppress(OSError):
                path.unlink()


# --- writing -------------------------------------------------------------------------
class ShardedOutput:
    """Writes a sweep's runs into shards of ``shard_size`` runs and the index over them
    (see the module docstring). Used by ``runner.run_sweep`` with the lock held."""

    def __init__(self, output: Path, shard_size: int):
        if shard_size < 1:
            raise ValueError(f"shard_size must be >= 1, got {shard_size}")
        self.output = Path(output)
        self.shard_size = shard_size
        self._unsealed: dict[str, Source] = {}  # parts of this invocation
        self._sealed: dict[str, Source] = {}  # runs moved into new shards
        self._next_number: int | None = None

    def clean_temporaries(self) -> None:
        clean_temporaries(self.output)

    def existing(self) -> dict[str, Source]:
        return read_existing(self.output)

    def leftovers(self) -> dict[str, Source]:
        return read_leftovers(self.output)

    def state(self) -> dict | None:
        return stored_state(self.output)

    def matches(self, state: dict) -> bool:
        return state["shard_size"] > 0  # shards are not re-balanced to a new size

    def add(self, record: RunRecord, samples: dict) -> Source:
        """Store a finished run as a part; every ``shard_size`` parts become a shard."""
        src = Source(write_part(self.output, record, samples), "run", record)
        self._unsealed[record.recording_id] = src
        if len(self._unsealed) >= self.shard_size:
            self._seal(self._unsealed)
            self._unsealed = {}
        return src

    def _seal(self, sources: dict[str, Source]) -> Path:
        if self._next_number is None:
            self._next_number = max(our_shards(self.output), default=-1) + 1
        path = shard_path(self.output, self._next_number)
        self._next_number += 1
        # renamed under the index's lock, held by the caller
        with safety.staged(path, safety.atomic_publish) as tmp:
            with h5py.File(tmp, "w") as f:
                f.attrs.update({"bearing_shard": SHARD_VERSION, "bearing_index": self.output.name})
                f.create_group("runs")
            copy_runs(tmp, sources)
        parts = safety.parts_dir(self.output).resolve()
        for rid, src in sources.items():
            self._sealed[rid] = Source(path, f"runs/{rid}", src.record)
            if src.path.parent.resolve() == parts:
                with contextlib.suppress(OSError):
                    src.path.unlink()
        return path

    def publish(self, plan: DatasetPlan, sources: dict[str, Source], command: str) -> None:
        """Seal every run not in a shard yet, then commit the index (atomically)."""
        sources = {rid: self._sealed.get(rid, src) for rid, src in sources.items()}
        shard_files = {p.resolve() for p in our_shards(self.output).values()}
        loose = [(rid, s) for rid, s in sources.items() if s.path.resolve() not in shard_files]
        for k in range(0, len(loose), self.shard_size):
            self._seal(dict(loose[k : k + self.shard_size]))
        sources = {rid: self._sealed.get(rid, src) for rid, src in sources.items()}
        files = sorted({s.path.name for s in sources.values()})
        position = {name: i for i, name in enumerate(files)}
        run_ids = [r.run_id for r in plan.runs]
        text = h5py.string_dtype()
        with safety.staged(self.output, safety.publish) as tmp:
            records = {rid: s.record for rid, s in sources.items()}
            write_header(tmp, plan, records, command, previous=self.output)
            with h5py.File(tmp, "a") as f:
                f.attrs["bearing_shard_size"] = np.int64(self.shard_size)
                runs = f.create_group("runs")  # every dataset has one; here it stays empty
                runs.attrs["note"] = "the runs are in the shard files listed in /shards/files"
                g = f.create_group("shards")
                g.create_dataset("files", data=np.array(files, dtype=object), dtype=text)
                g.create_dataset("recording_id", data=np.array(run_ids, dtype=object), dtype=text)
                g.create_dataset(
                    "shard",
                    data=np.array([position[sources[r].path.name] for r in run_ids], np.int32),
                )
        remove_parts(self.output)
        remove_unreferenced(self.output, set(files))
