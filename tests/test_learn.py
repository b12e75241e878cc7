"""``bearing train`` / ``bearing evaluate``: the guard against real recordings, model files
that are not ours, resampling, and the whole sim-to-real chain on the shipped excerpts."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import joblib
import numpy as np
import pandas as pd
import pytest
from conftest import feature_row
from typer.testing import CliRunner

from bearing_cli.cli import app
from bearing_cli.features import FeatureConfig
from bearing_cli.learn import ModelError, load_model, save_model, train
from bearing_cli.learn.evaluate import Evaluation
from bearing_cli.learn.windows import resample, windows

REPO = Path(__file__).resolve().parent.parent
DATA = REPO / "tests" / "data"
CLASSES = ("normal", "inner", "outer", "rolling_element")


def feature_table(n_per_class: int = 6, origin: str | None = None) -> pd.DataFrame:
    """A small table in the columns of `bearing features`, classes apart on two features."""
    rng = np.random.default_rng(0)
    rows = []
    for k, label in enumerate(CLASSES):
        for i in range(n_per_class):
            features = {
                "ch:kurtosis": 3 + k + 0.1 * rng.standard_normal(),
                "ch:mb_bpfo_snr_db": 5 * k + rng.standard_normal(),
                "ch:rms": 1.0,  # not scale-free: never used
            }
            rows.append(feature_row(label, i, 1700 + 10 * i, 100.0 + 50 * i, **features))
    table = pd.DataFrame(rows)
    if origin is not None:
        table["data_origin"] = origin
    return table


def one_line(result) -> str:
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert result.exit_code == 2 and len(lines) == 1, result.output
    return lines[0]


def test_train_keeps_the_feature_config_labels_and_digest(tmp_path):
    model = train(feature_table(), FeatureConfig(), "d1g35t")
    assert model.features == ["kurtosis", "mb_bpfo_snr_db"] and model.channel == "ch"
    assert model.classes == sorted(CLASSES) and model.train_digest == "d1g35t"
    assert model.fs == 12000.0 and model.window_s == 1.0
    path = save_model(model, tmp_path / "m.joblib")
    again = load_model(path)
    assert again.config() == FeatureConfig()
    table = feature_table(2)
    assert list(again.predict(table.rename(columns=lambda c: c.split(":")[-1]))) == list(
        table["fault_type"]
    )


def test_train_reads_only_the_features_its_patterns_name():
    """``patterns`` chooses the columns: a level feature only when asked for, and a pattern
    matching nothing of the channel is refused rather than fitted on nothing."""
    assert train(feature_table(), FeatureConfig(), "d", patterns=("kurtosis",)).features == [
        "kurtosis"
    ]
    wide = train(feature_table(), FeatureConfig(), "d", patterns=("kurtosis", "rms"))
    assert wide.features == ["kurtosis", "rms"]
    with pytest.raises(ModelError, match="none of the model's features"):
        train(feature_table(), FeatureConfig(), "d", patterns=("no_such_feature",))


def test_the_training_digest_names_the_runs_not_their_wall_times():
    """Reproducibility: the same simulated runs give the same ``train_digest`` however long
    each took (``wall_time_s``) and in whatever order the tables were read; any change of a
    feature value, a label or a run's seed changes it."""
    from bearing_cli.learn.model import table_digest

    table = feature_table()
    table["wall_time_s"] = 1.0
    table["seed"] = np.arange(len(table))
    slower = table.assign(wall_time_s=np.linspace(2.0, 9.0, len(table)))
    shuffled = slower.sample(frac=1.0, random_state=1).reset_index(drop=True)
    assert table_digest(table) == table_digest(slower) == table_digest(shuffled)
    changed_feature = table.copy()
    changed_feature.loc[3, "ch:kurtosis"] += 1e-12
    changed_label = table.copy()
    changed_label.loc[0, "fault_type"] = "outer"
    changed_seed = table.assign(seed=table["seed"] + 1)
    digests = {table_digest(t) for t in (table, changed_feature, changed_label, changed_seed)}
    assert len(digests) == 4


def test_training_on_real_recordings_is_refused(tmp_path):
    with pytest.raises(ModelError, match="real recordings are test data only"):
        train(feature_table(origin="real"), FeatureConfig(), "x")
    mixed = pd.concat([feature_table(), feature_table(1, origin="real")], ignore_index=True)
    mixed["data_origin"] = mixed["data_origin"].fillna("simulated")
    with pytest.raises(ModelError, match="4 real recording"):
        train(mixed, FeatureConfig(), "x")
    sim, real = tmp_path / "sim.parquet", tmp_path / "real.parquet"
    feature_table().to_parquet(sim)
    feature_table(origin="real").to_parquet(real)
    out = tmp_path / "m.joblib"
    line = one_line(CliRunner().invoke(app, ["train", str(sim), str(real), "-o", str(out)]))
    assert "real recording" in line and not out.exists()
    assert CliRunner().invoke(app, ["train", str(sim), "-o", str(out)]).exit_code == 0


def test_a_model_file_that_is_not_ours_exits_2(tmp_path):
    junk, other = tmp_path / "junk.joblib", tmp_path / "other.joblib"
    junk.write_bytes(b"\x00not a pickle at all" * 10)
    joblib.dump({"weights": [1, 2, 3]}, other)
    for path in (junk, other, tmp_path / "missing.joblib"):
        line = one_line(CliRunner().invoke(app, ["evaluate", str(path), str(DATA)]))
        assert str(path) in line


def test_resampling_filters_what_would_alias():
    """48 kHz -> 12 kHz: a 2 kHz tone keeps its amplitude (0.1 %); a 9 kHz tone, which
    would fold to 3 kHz, is at least 60 dB down (the Kaiser beta-8 FIR gives ~80)."""
    fs = 48000.0
    t = np.arange(48000) / fs
    kept = resample(np.sin(2 * np.pi * 2000 * t), fs, 12000.0)
    folded = resample(np.sin(2 * np.pi * 9000 * t), fs, 12000.0)
    inner = slice(1000, -1000)
    assert kept.shape == (12000,)
    assert np.std(kept[inner]) * np.sqrt(2) == pytest.approx(1.0, rel=1e-3)
    assert np.std(folded[inner]) * np.sqrt(2) < 1e-3
    assert [len(w) for w in windows(np.arange(25), 10)] == [10, 10]  # the tail is dropped


def test_evaluation_figures():
    w = pd.DataFrame(
        {
            "recording_id": ["a"] * 4 + ["b"] * 2,
            "fault_type": ["inner"] * 4 + ["normal"] * 2,
            "window": [0, 1, 2, 3, 0, 1],
            "predicted": ["inner", "inner", "inner", "outer", "normal", "inner"],
        }
    )
    ev = Evaluation(w)
    assert ev.accuracy == pytest.approx(4 / 6)
    assert ev.balanced_accuracy == pytest.approx((3 / 4 + 1 / 2) / 2)
    assert ev.confusion(["inner", "normal", "outer"]).loc["inner", "outer"] == 1
    assert ev.result_line() == "RESULT accuracy=0.6667 balanced_accuracy=0.6250 windows=6"


def test_the_chain_end_to_end_on_the_excerpts(tmp_path):
    """scripts/sim2real.py: calibrate, a tiny randomised sweep (2 runs of 0.5 s per class),
    features, train, import of the four excerpts and evaluation. The figure is not asserted
    (two runs per class); the chain, its outputs and the report's form are."""
    out = tmp_path / "s2r"
    cmd = [
        sys.executable,
        str(REPO / "scripts" / "sim2real.py"),
        "--out",
        str(out),
        "--data",
        str(DATA),
        "--pins",
        str(DATA / "cwru_excerpts.json"),
        "--runs-per-class",
        "2",
        "--duration-s",
        "0.5",
        "--calibration-check-s",
        "0.1",
        "-j",
        "1",
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert (out / "model.joblib").is_file()
    model = load_model(out / "model.joblib")
    assert model.classes == sorted(CLASSES) and model.window_s == 0.5
    text = done.stdout
    result = [line for line in text.splitlines() if line.startswith("RESULT ")]
    # 2 s excerpts in 0.5 s windows: 4 each; the 48 kHz healthy one resampled to 12 kHz
    assert len(result) == 1 and result[0].endswith("windows=16"), text[-2000:]
    assert "cwru_097           normal" in text
    for name in ("calibrate", "sweep", "features", "train", "evaluate", "total"):
        assert f"  {name}" in text


def test_evaluate_reads_a_built_bearing_datasets_folder(tmp_path):
    """A user holding a bearing-datasets build evaluates it without new code."""
    from test_realdata import _built_cwru

    folder = _built_cwru(tmp_path / "bd")
    model = save_model(train(feature_table(), FeatureConfig(), "d"), tmp_path / "m.joblib")
    result = CliRunner().invoke(app, ["evaluate", str(model), str(folder)])
    assert result.exit_code == 0, result.output
    # 2 s excerpts in 1 s windows, the 48 kHz one resampled: 2 windows each
    assert result.output.splitlines()[-1].endswith("windows=8")
    assert "cwru_097" in result.output


def test_a_window_longer_than_every_recording_exits_2_naming_the_data_once(tmp_path):
    from test_realdata import _built_cwru

    folder = _built_cwru(tmp_path / "bd")
    model = save_model(train(feature_table(), FeatureConfig(), "d"), tmp_path / "m.joblib")
    line = one_line(
        CliRunner().invoke(app, ["evaluate", str(model), str(folder), "--window-s", "10"])
    )
    assert line == f"error: {folder}: no recording holds a whole window of 10 s"
