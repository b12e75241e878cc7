"""Recordings cut into windows, at the model's sample rate, and the features of each.

A recording at another rate than the model's is resampled with ``scipy.signal.
resample_poly`` (a polyphase FIR, Kaiser window beta 8: about 80 dB of stop-band
attenuation, so that content above the new Nyquist frequency does not alias into the
band), e.g. CWRU's 48 kHz files for a 12 kHz model. The windows do not overlap; a last
window shorter than ``window_s`` is dropped. Each window's features are
``features.channel_features`` at the recording's own shaft speed, the code that
``bearing features`` runs on simulated runs.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np
import pandas as pd

from ..features.extract import FeatureConfig, channel_features, fault_frequencies_hz

ORDER_KEYS = ("bpfo", "bpfi", "bsf", "ftf")


@dataclass
class Source:
    """One channel of one recording, with what its features need."""

    recording_id: str
    fault_type: str
    fs: float
    speed_rpm: float
    orders: dict[str, float]
    x: np.ndarray
    channel: str


def resample(x: np.ndarray, fs: float, target_fs: float) -> np.ndarray:
    """``x`` (sampled at ``fs``) at ``target_fs``, anti-alias filtered (module docstring)."""
    if fs == target_fs:
        return np.asarray(x, dtype=float)
    from scipy.signal import resample_poly

    ratio = Fraction(target_fs / fs).limit_denominator(1000)
    if abs(float(ratio) - target_fs / fs) > 1e-9 * target_fs / fs:
        raise ValueError(f"cannot resample {fs:g} Hz to {target_fs:g} Hz by a rational ratio")
    return resample_poly(np.asarray(x, dtype=float), ratio.numerator, ratio.denominator,
                         window=("kaiser", 8.0))  # fmt: skip


def windows(x: np.ndarray, n: int) -> list[np.ndarray]:
    """Consecutive, non-overlapping windows of ``n`` samples (a shorter tail is dropped)."""
    return [x[i * n : (i + 1) * n] for i in range(len(x) // n)]


def source_features(
    source: Source, config: FeatureConfig, fs: float, window_s: float
) -> pd.DataFrame:
    """One row of features per window of ``source`` at the rate ``fs``."""
    x = resample(source.x, source.fs, fs)
    n = int(round(window_s * fs))
    shaft_hz = source.speed_rpm / 60.0
    fault_hz = fault_frequencies_hz(shaft_hz, source.orders)
    rows = [channel_features(w, fs, shaft_hz, fault_hz, config) for w in windows(x, n)]
    table = pd.DataFrame(rows)
    table.insert(0, "window", np.arange(len(rows)))
    table.insert(0, "fault_type", source.fault_type)
    table.insert(0, "recording_id", source.recording_id)
    return table


def _h5_sources(path: Path, channel: str | None, preferred: str) -> Iterator[Source]:
    from .. import dataset

    ds = dataset.open_dataset(path)
    with ds:
        runs = ds.runs[ds.runs["status"] == dataset.DONE]
        for _, row in runs.iterrows():
            rid = row["recording_id"]
            names = ds.signals.channels(rid)
            name = channel or next(
                (c for c in (preferred, "drive_end.accel") if c in names), names[0]
            )
            if name not in names:
                raise ValueError(f"run {rid} has no channel {name!r} (it has {', '.join(names)})")
            yield Source(
                recording_id=str(rid),
                fault_type=str(row["fault_type"]),
                fs=float(row["fs"]),
                speed_rpm=float(row["speed_rpm"]),
                orders={k: float(row[k]) for k in ORDER_KEYS},
                x=np.asarray(ds.signals[rid][name], dtype=float),
                channel=name,
            )


def _built_sources(path: Path, channel: str | None) -> Iterator[Source]:
    from ..realdata.bdsets import iter_recordings

    for rec in iter_recordings(path, channel):
        name, x = next(iter(rec.signals.items()))
        yield Source(rec.recording_id, rec.fault_type, rec.fs, rec.speed_rpm, rec.orders, x, name)


def iter_sources(
    path: str | Path, channel: str | None = None, preferred: str = ""
) -> Iterator[Source]:
    """Recordings of a ``bearing`` dataset (simulated or imported) or of a dataset built by
    bearing-datasets (a folder with ``manifest.json``). ``channel`` (default: ``preferred``
    if the recording has it, else ``drive_end.accel``, else its first channel)."""
    from ..realdata.bdsets import is_built_dataset

    path = Path(path)
    if is_built_dataset(path):
        yield from _built_sources(path, channel)
    else:
        yield from _h5_sources(path, channel, preferred)
