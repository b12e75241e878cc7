"""The CWRU Bearing Data Center ``.mat`` files, read and labelled through bearing-datasets.

Every official file is identified by its content: bearing-datasets pins the sha256 and
size of each (``datasets/cwru/files.lock.json``), and its CWRU table (``files.csv``) gives
the file's label, fault size, motor load, outer-race position and sample rate. So
``105.mat`` and a mirror's ``12k_Drive_End_IR007_0_105.mat`` are the same file, and a
renamed or edited file is refused. Labels and fault orders come from the package's CWRU
builder (``bearing_datasets.datasets.cwru.builder``): nothing is copied by hand here.

Excerpts (a few seconds cut from an official file, e.g. for tests) are identified the
same way through an extra pin table ``{sha256: {"file": "97.mat", ...}}`` given by the
caller (``extra_pins``). Channels are stored in m/s^2 (the files hold g; CWRU and
bearing-datasets give g as the unit) under ``drive_end.accel``, ``fan_end.accel`` and
``base.accel``; the shaft speed is the one measured in the test (``X###RPM``). A
recording carries one set of fault orders: those of the tested bearing (the fault's end;
the drive end for a healthy record) when every channel is kept, those of the bearing the
channel reads when one ``channel`` is asked for (as bearing-datasets' builder gives each
channel its bearing: drive end 6205-2RS, fan end 6203-2RS, the base plate the tested one).
"""

from __future__ import annotations

import csv
import hashlib
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from .recording import Recording

G = 9.80665  # m/s^2 per g (standard gravity)
CHANNEL_NAMES = {"DE": "drive_end.accel", "FE": "fan_end.accel", "BA": "base.accel"}
CHANNEL_ENDS = {name: end for end, name in CHANNEL_NAMES.items()}
PACKAGE = "bearing_datasets.datasets.cwru"


class CwruError(ValueError):
    """A file that is not a (pinned) CWRU file, or cannot be read; one line for the user."""


@dataclass(frozen=True)
class CwruFile:
    """One row of bearing-datasets' CWRU table, with the pinned content hash."""

    file: str  # official name, e.g. "105.mat"
    native_label: str
    fs: float
    fault_end: str  # DE, FE or "" (normal)
    sub_element: str
    fault_size_in: str
    or_position: str
    load_hp: float
    rpm: float
    sha256: str


@lru_cache(maxsize=1)
def pinned_files() -> dict[str, CwruFile]:
    """sha256 -> ``CwruFile`` for every official CWRU file bearing-datasets knows."""
    root = resources.files(PACKAGE)
    lock = {d["name"]: d for d in json.loads((root / "files.lock.json").read_text("utf-8"))}
    out: dict[str, CwruFile] = {}
    with (root / "files.csv").open(encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            pin = lock.get(row["file"])
            if pin is None:
                continue
            out[pin["sha256"]] = CwruFile(
                file=row["file"],
                native_label=row["native_label"],
                fs=float(row["fs"]),
                fault_end=row["fault_end"],
                sub_element=row["sub_element"],
                fault_size_in=row["fault_size_in"],
                or_position=row["or_position"],
                load_hp=float(row["load_hp"]),
                rpm=float(row["rpm"]),
                sha256=pin["sha256"],
            )
    return out


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def read_pins(path: str | Path | None) -> dict[str, dict] | None:
    """Extra pins for excerpts (JSON: sha256 -> {"file": official name, ...}); ``None``
    for no file. A file that cannot be read or parsed raises ``CwruError``."""
    if path is None:
        return None
    try:
        pins = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise CwruError(f"{path}: cannot read the pin table: {exc}") from exc
    if not isinstance(pins, dict):
        raise CwruError(
            f"{path}: a pin table maps sha256 digests to files, got {type(pins).__name__}"
        )
    return pins


def identify_cwru(path: str | Path, extra_pins: Mapping[str, dict] | None = None) -> CwruFile:
    """The official CWRU file whose content ``path`` holds (``CwruError`` if none)."""
    path = Path(path)
    if not path.is_file():
        raise CwruError(f"{path}: no such file")
    digest = sha256_of(path)
    known = pinned_files()
    if digest in known:
        return known[digest]
    if extra_pins and digest in extra_pins:
        name = extra_pins[digest]["file"]
        by_name = {f.file: f for f in known.values()}
        if name not in by_name:
            raise CwruError(f"{path}: pinned as an excerpt of {name}, which is no CWRU file")
        return by_name[name]
    raise CwruError(
        f"{path}: not a CWRU file (its sha256 {digest[:12]}... matches none of the"
        f" {len(known)} files bearing-datasets pins)"
    )


def _arrays(mat: dict, number: str) -> tuple[str, dict[str, np.ndarray]]:
    """The file's own ``X<nnn>_<end>_time`` arrays (some files also hold another's)."""
    found: dict[str, dict[str, np.ndarray]] = {}
    for key, value in mat.items():
        if m := re.match(r"^X(\d+)_(DE|FE|BA)_time$", key):
            found.setdefault(m[1], {})[m[2]] = np.asarray(value, dtype=float).ravel()
    if not found:
        raise CwruError("no X###_DE_time array")
    var = f"{int(number):03d}" if f"{int(number):03d}" in found else next(iter(found))
    return var, found[var]


def check_channel(channel: str | None) -> None:
    """``CwruError`` unless ``channel`` is ``None`` or a CWRU channel name."""
    if channel is not None and channel not in CHANNEL_ENDS:
        raise CwruError(
            f"--channel {channel!r}: not a CWRU channel; one of {', '.join(CHANNEL_ENDS)}"
        )


def read_cwru(
    path: str | Path, extra_pins: Mapping[str, dict] | None = None, channel: str | None = None
) -> Recording:
    """A CWRU ``.mat`` file as a ``Recording`` labelled from bearing-datasets' tables:
    every channel (``channel`` None) or only ``channel`` (e.g. ``fan_end.accel``), with
    the fault orders of the bearing it reads (module docstring)."""
    from bearing_datasets.datasets.cwru import builder
    from scipy.io import loadmat

    check_channel(channel)
    path = Path(path)
    info = identify_cwru(path, extra_pins)
    try:
        mat = {k: v for k, v in loadmat(path).items() if not k.startswith("__")}
        var, raw = _arrays(mat, info.file.removesuffix(".mat"))
    except (CwruError, ValueError, OSError, NotImplementedError) as exc:
        raise CwruError(f"{path}: cannot read it as a CWRU file: {exc}") from None
    end = info.fault_end
    bearing = "FE" if end == "FE" else "DE"  # the channel of the tested bearing's model
    rpm_key = f"X{var}RPM"
    speed = float(np.asarray(mat[rpm_key]).squeeze()) if rpm_key in mat else info.rpm
    order = [e for e in ("DE", "FE", "BA") if e in raw]
    if channel is not None:
        wanted = CHANNEL_ENDS[channel]
        if wanted not in raw:
            have = ", ".join(CHANNEL_NAMES[e] for e in order)
            raise CwruError(
                f"{path}: has no {channel} channel (X{var}_{wanted}_time); it has {have}"
            )
        order = [wanted]
        bearing = wanted if wanted != "BA" else bearing  # the base plate: the tested bearing
    signals = {CHANNEL_NAMES[e]: raw[e] * G for e in order}
    size_mm = round(float(info.fault_size_in) * 25.4, 4) if end else 0.0
    label = {
        "fault_type": builder.FAULT_TYPE.get(info.sub_element, "normal"),
        "fault_location": builder.LOCATION[end] if end else "none",
        "fault_detail": "local" if end else "none",
        "fault_size_mm": size_mm,
    }
    number = int(info.file.removesuffix(".mat"))
    return Recording(
        recording_id=f"cwru_{number:03d}",
        fs=info.fs,
        speed_rpm=speed,
        orders=dict(builder.ORDERS[bearing]),
        label=label,
        signals=signals,
        units=dict.fromkeys(signals, "m/s^2"),
        load=info.load_hp,
        load_unit="hp",
        bearing_model=builder.MODEL[bearing],
        extra={
            "source_file": info.file,
            "source_name": path.name,
            "source_sha256": sha256_of(path),
            "native_label": info.native_label,
            "or_position": info.or_position or "none",
            "fault_end": end or "none",
        },
    )


def read_cwru_files(
    paths: Sequence[str | Path],
    extra_pins: Mapping[str, dict] | None = None,
    channel: str | None = None,
) -> list[Recording]:
    """``read_cwru`` of each file; ``CwruError`` when two of them are the same recording
    (by content, whatever their names)."""
    recordings, seen = [], {}
    for path in paths:
        rec = read_cwru(path, extra_pins, channel)
        if rec.recording_id in seen:
            raise CwruError(
                f"{path}: the same CWRU file as {seen[rec.recording_id]}"
                f" ({rec.extra['source_file']})"
            )
        seen[rec.recording_id] = path
        recordings.append(rec)
    return recordings
