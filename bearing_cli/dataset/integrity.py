"""Is this file a complete dataset written by bearing? One clear line when it is not.

``check_file(path)`` runs before anything reads a dataset (``reader.open_dataset``, hence
``bearing info``, ``features`` and ``plot``): a missing path, a directory, a FIFO, an empty
file, a file that is not HDF5, a truncated or corrupt HDF5 file, an HDF5 file of someone
else's, and a dataset of ours with a group missing each give a ``StoreError`` that says
which. It opens the file read-only and never writes. ``missing_runs`` then finds finished
runs whose samples are gone. Samples that are NaN are found where they are read
(``features.table.run_features``, ``plots``): a bad run inside a good file.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

import h5py

from .safety import StoreError

FORMAT = "bearing-dataset"  # root attribute bearing_format of every dataset
FORMAT_VERSION = 1
# What every dataset holds (``assembly.assemble``); a dataset of only failed runs too.
REQUIRED = ("tables/runs", "tables/signals", "runs", "config.yaml", "provenance.json")


class DamagedError(StoreError):
    """A dataset of ours that cannot be read whole (truncated, groups missing)."""


def check_file(path: str | Path) -> None:
    """``StoreError`` unless ``path`` is a readable dataset written by bearing with every
    group a dataset has (see the module docstring)."""
    path = Path(path)
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise StoreError(f"{path}: no such file") from None
    except OSError as exc:
        raise StoreError(f"{path}: cannot read: {exc.strerror}") from None
    if stat.S_ISDIR(info.st_mode):
        raise StoreError(f"{path}: is a directory, not a dataset file (give the .h5 file)")
    if not stat.S_ISREG(info.st_mode):
        raise StoreError(f"{path}: is not a regular file (give the .h5 file of a dataset)")
    if info.st_size == 0:
        raise StoreError(f"{path}: is empty (0 bytes), not a dataset")
    if not os.access(path, os.R_OK):
        raise StoreError(f"{path}: cannot read: permission denied")
    if not h5py.is_hdf5(path):
        raise StoreError(f"{path}: is not an HDF5 file (expected a dataset written by bearing)")
    try:
        handle = h5py.File(path, "r")
    except OSError as exc:
        raise DamagedError(
            f"{path}: is damaged: HDF5 cannot open it ({_short(exc)}); it is probably truncated"
            " (an interrupted copy or a full disk)"
        ) from None
    with handle:
        try:
            if handle.attrs.get("bearing_format") != FORMAT:
                raise StoreError(
                    f"{path}: is an HDF5 file that bearing did not write (no bearing_format"
                    " attribute)"
                )
            missing = [name for name in REQUIRED if name not in handle]
        except (OSError, KeyError, RuntimeError) as exc:
            raise DamagedError(f"{path}: is damaged: {_short(exc)}") from None
    if missing:
        raise DamagedError(
            f"{path}: is damaged: {', '.join('/' + m for m in missing)} missing (a dataset has"
            f" {', '.join('/' + r for r in REQUIRED)})"
        )


def missing_runs(path: str | Path, done: list[str]) -> list[str]:
    """Finished runs (``done`` ids) without their group or a channel of theirs."""
    from .records import channel_names

    lost = []
    with h5py.File(path, "r") as f:
        runs = f["runs"]
        for rid in done:
            group = runs.get(rid)
            try:
                channels = channel_names(group) if group else None
            except (KeyError, ValueError, OSError):
                channels = None
            if channels is None or any(name not in group for name in channels):
                lost.append(rid)
    return lost


def _short(exc: Exception) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return text if len(text) <= 160 else text[:157] + "..."
