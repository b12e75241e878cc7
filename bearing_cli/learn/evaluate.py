"""``bearing evaluate``: a trained model on every window of every recording of a dataset.

The report holds the confusion matrix (rows: true class, columns: predicted), the accuracy
of each true class (recall), the balanced accuracy (their mean over the classes present)
and the overall window accuracy, plus the windows of each recording.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .model import TrainedModel
from .windows import iter_sources, source_features


@dataclass
class Evaluation:
    """Predictions of a model on windows; the figures as properties."""

    windows: pd.DataFrame  # recording_id, fault_type, window, channel (the one read), predicted

    @property
    def n_windows(self) -> int:
        return len(self.windows)

    @property
    def accuracy(self) -> float:
        w = self.windows
        return float((w["fault_type"] == w["predicted"]).mean()) if len(w) else float("nan")

    def per_class(self) -> pd.Series:
        w = self.windows
        return (w["fault_type"] == w["predicted"]).groupby(w["fault_type"]).mean()

    @property
    def balanced_accuracy(self) -> float:
        per = self.per_class()
        return float(per.mean()) if len(per) else float("nan")

    def confusion(self, classes: list[str]) -> pd.DataFrame:
        w = self.windows
        labels = list(dict.fromkeys([*classes, *sorted(set(w["fault_type"]))]))
        matrix = pd.crosstab(w["fault_type"], w["predicted"])
        return matrix.reindex(index=sorted(set(w["fault_type"])), columns=labels, fill_value=0)

    def per_recording(self) -> pd.DataFrame:
        w = self.windows.assign(correct=self.windows["fault_type"] == self.windows["predicted"])
        g = w.groupby("recording_id", sort=True)
        return pd.DataFrame(
            {
                "fault_type": g["fault_type"].first(),
                "windows": g.size(),
                "correct": g["correct"].sum(),
                "channel": g["channel"].first(),
                "predicted": g["predicted"].agg(lambda p: ", ".join(
                    f"{k} {v}" for k, v in p.value_counts().items())),
            }
        )  # fmt: skip

    def result_line(self) -> str:
        return (
            f"RESULT accuracy={self.accuracy:.4f} balanced_accuracy={self.balanced_accuracy:.4f}"
            f" windows={self.n_windows}"
        )


def evaluate_model(
    model: TrainedModel,
    data: str | Path,
    window_s: float = 1.0,
    channel: str | None = None,
) -> Evaluation:
    """Predict every ``window_s`` window of every recording of ``data`` (see
    ``windows.iter_sources``) with the features ``model`` was trained on."""
    config = model.config()
    tables = []
    for source in iter_sources(data, channel, preferred=model.channel):
        feats = source_features(source, config, model.fs, window_s)
        if len(feats) == 0:
            continue
        missing = [f for f in model.features if f not in feats.columns]
        for f in missing:
            feats[f] = np.nan
        feats["predicted"] = model.predict(feats)
        feats["channel"] = source.channel
        tables.append(feats[["recording_id", "fault_type", "window", "channel", "predicted"]])
    if not tables:
        raise ValueError(f"no recording holds a whole window of {window_s:g} s")
    return Evaluation(pd.concat(tables, ignore_index=True))


def format_report(ev: Evaluation, model: TrainedModel) -> list[str]:
    """The lines ``bearing evaluate`` prints; the last one is ``Evaluation.result_line``."""
    read = ", ".join(sorted(set(ev.windows["channel"])))
    lines = [
        f"model: {model.channel} at {model.fs:g} Hz; channel read: {read}",
        "confusion matrix (rows: true class, columns: predicted; windows)",
    ]
    matrix = ev.confusion(model.classes)
    lines += ["  " + line for line in matrix.to_string().splitlines()]
    lines.append("accuracy per class:")
    counts = ev.windows["fault_type"].value_counts()
    for cls, acc in ev.per_class().items():
        lines.append(f"  {cls:16s} {100 * acc:6.1f} %  ({counts[cls]} windows)")
    lines.append("per recording:")
    for rid, row in ev.per_recording().iterrows():
        lines.append(
            f"  {rid:18s} {row['fault_type']:16s} {int(row['correct'])}/{int(row['windows'])}"
            f"  ({row['predicted']}) on {row['channel']}"
        )
    lines.append(f"balanced accuracy {100 * ev.balanced_accuracy:.1f} %")
    lines.append(f"overall accuracy {100 * ev.accuracy:.1f} % of {ev.n_windows} windows")
    lines.append(ev.result_line())
    return lines
