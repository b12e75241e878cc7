"""Ranking features: how well each column of a feature table separates the labels.

``rank_features(table, label)`` scores each ``<channel>:<feature>`` column by the Fisher
score (between-class over within-class variance) and the mutual information with the
label (equal-frequency bins); ``check_rank_options`` refuses a label or an order that
cannot be used, before anything is computed.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from .errors import FeatureError

SEPARATOR = ":"  # column names are "<channel>:<feature>"


def feature_columns(table: pd.DataFrame) -> list[str]:
    """Columns named ``<channel>:<feature>``."""
    return [c for c in table.columns if isinstance(c, str) and SEPARATOR in c]


def fisher_score(values: np.ndarray, labels: np.ndarray) -> float:
    """Fisher score ``sum_c n_c (mu_c - mu)^2 / sum_c n_c var_c`` of one feature.

    Between-class over within-class scatter (Duda, Hart & Stork, *Pattern Classification*,
    2nd ed., sec. 3.8; Gu, Li & Han, UAI 2011). ``inf`` when the classes are separated
    and constant inside; 0 for a constant feature; NaN rows are dropped.
    """
    values = np.asarray(values, dtype=float)
    labels = np.asarray(labels)
    ok = np.isfinite(values)
    values, labels = values[ok], labels[ok]
    classes = np.unique(labels)
    if classes.shape[0] < 2:
        return float("nan")
    mu = values.mean()
    between = within = 0.0
    for c in classes:
        v = values[labels == c]
        between += v.shape[0] * (v.mean() - mu) ** 2
        within += v.shape[0] * v.var()
    scale = max(abs(mu), float(np.max(np.abs(values))), 1e-300)
    if within <= (1e-12 * scale) ** 2 * values.shape[0]:
        return float("inf") if between > (1e-12 * scale) ** 2 * values.shape[0] else 0.0
    return float(between / within)


def mutual_information(values: np.ndarray, labels: np.ndarray, n_bins: int | None = None) -> float:
    """Mutual information (bits) between a feature and the labels.

    The feature is cut into ``n_bins`` equal-frequency bins (default ``min(10, n/5)``, at
    least 2; a feature with fewer distinct values keeps them as bins), then
    ``I = sum p(b, c) log2(p(b, c) / (p(b) p(c)))`` (plug-in estimator, Cover & Thomas
    ch. 2). At most the label entropy; NaN rows are dropped.
    """
    values = np.asarray(values, dtype=float)
    labels = np.asarray(labels)
    ok = np.isfinite(values)
    values, labels = values[ok], labels[ok]
    n = values.shape[0]
    if n < 2:
        return float("nan")
    distinct = np.unique(values)
    if n_bins is None:
        n_bins = int(min(10, max(2, n // 5)))
    if distinct.shape[0] <= n_bins:
        bins = np.searchsorted(distinct, values)
    else:
        # equal-frequency bins by rank; equal values share the bin of their first rank
        first = np.searchsorted(np.sort(values), values, side="left")
        bins = (first * n_bins) // n
    _, label_idx = np.unique(labels, return_inverse=True)
    joint = np.zeros((int(bins.max()) + 1, int(label_idx.max()) + 1))
    np.add.at(joint, (bins, label_idx), 1.0)
    joint /= n
    pb = joint.sum(axis=1, keepdims=True)
    pc = joint.sum(axis=0, keepdims=True)
    nz = joint > 0
    return float(np.sum(joint[nz] * np.log2(joint[nz] / (pb @ pc)[nz])))


RANK_ORDERS = ("fisher", "mi")


def check_rank_options(table: pd.DataFrame, label: str, by: str) -> None:
    """``FeatureError`` unless ``label`` is a column of ``table`` (the runs table will do:
    the feature table has its columns) with two classes or more, and ``by`` an order."""
    if by not in RANK_ORDERS:
        raise FeatureError(f"--by must be fisher or mi, got {by!r}")
    if label not in table.columns:
        raise FeatureError(
            f"no label column {label!r}; columns: "
            + ", ".join(c for c in table.columns if SEPARATOR not in c)
        )
    labels = table[label].astype(str).to_numpy()
    if np.unique(labels).shape[0] < 2:
        raise FeatureError(
            f"label {label!r} has a single class"
            f" ({labels[0] if labels.size else 'no runs'}); nothing to separate"
        )


def rank_features(
    table: pd.DataFrame,
    label: str = "fault_type",
    columns: Sequence[str] | None = None,
    by: str = "fisher",
) -> pd.DataFrame:
    """How well each feature separates the classes of ``label``, best first.

    Columns of the result: ``feature``, ``fisher``, ``mutual_info_bits``, ``n``. ``by``:
    ``fisher`` (ties broken by mutual information) or ``mi``. Raises ``FeatureError`` if
    ``label`` is missing or has fewer than two classes.
    """
    check_rank_options(table, label, by)
    labels = table[label].astype(str).to_numpy()
    cols = list(columns) if columns is not None else feature_columns(table)
    if not cols:
        raise FeatureError("the table has no feature columns (named <channel>:<feature>)")
    rows = []
    for c in cols:
        v = pd.to_numeric(table[c], errors="coerce").to_numpy(dtype=float)
        rows.append(
            {
                "feature": c,
                "fisher": fisher_score(v, labels),
                "mutual_info_bits": mutual_information(v, labels),
                "n": int(np.isfinite(v).sum()),
            }
        )
    ranked = pd.DataFrame(rows)
    keys = ["fisher", "mutual_info_bits"] if by == "fisher" else ["mutual_info_bits", "fisher"]
    ranked = ranked.sort_values(keys, ascending=False, na_position="last", kind="stable")
    ranked.insert(0, "rank", np.arange(1, len(ranked) + 1))
    return ranked.reset_index(drop=True)
