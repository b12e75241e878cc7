"""Ranking (Fisher score, mutual information) and the feature configuration."""

import math

import numpy as np
import pandas as pd
import pytest

from bearing_cli.features import FeatureConfig, channel_features, feature_names
from bearing_cli.features.extract import fault_frequencies_hz
from bearing_cli.features.table import (
    FeatureError,
    check_output,
    feature_columns,
    fisher_score,
    mutual_information,
    rank_features,
)


def test_fisher_score_closed_form():
    """Class a: -1, 1 (mean 0, variance 1); class b: 3, 5 (mean 4, variance 1); overall
    mean 2: between = 2 * 4 + 2 * 4 = 16, within = 2 * 1 + 2 * 1 = 4, F = 4."""
    v = np.array([-1.0, 1.0, 3.0, 5.0])
    y = np.array(["a", "a", "b", "b"])
    assert fisher_score(v, y) == pytest.approx(4.0, rel=1e-12)
    assert fisher_score(np.array([0, 0, 1, 1.0]), y) == math.inf
    assert fisher_score(np.ones(4), y) == 0.0
    assert math.isnan(fisher_score(v, np.array(["a"] * 4)))
    # NaN rows are dropped
    assert fisher_score(np.append(v, np.nan), np.append(y, "b")) == pytest.approx(4.0)


def test_mutual_information_closed_forms():
    """A feature equal to a balanced binary label carries H = 1 bit; four balanced classes
    told apart carry 2 bits; an independent feature ~0 (plug-in bias
    (B-1)(C-1)/(2 n ln 2) = 0.013 bit for 10 bins, 2 classes, n = 1000; bound 0.05)."""
    y = np.repeat(["h", "f"], 50)
    assert mutual_information(np.repeat([0.0, 1.0], 50), y) == pytest.approx(1.0, abs=1e-12)
    y4 = np.repeat(list("abcd"), 25)
    assert mutual_information(
        np.repeat([1.0, 2, 3, 4], 25) + np.linspace(0, 0.1, 100), y4, n_bins=4
    ) == pytest.approx(2.0, abs=1e-12)
    rng = np.random.default_rng(0)
    assert (
        mutual_information(rng.standard_normal(1000), rng.integers(0, 2, 1000).astype(str)) < 0.05
    )


def synthetic_table(n=90, seed=3):
    """Three classes, 20 noise features and one feature that separates the classes
    (class index + noise of std 0.1), named like extracted features."""
    rng = np.random.default_rng(seed)
    labels = np.array(["normal", "outer", "inner"])[np.arange(n) % 3]
    code = np.arange(n) % 3
    data = {"recording_id": [f"r{i}" for i in range(n)], "fault_type": labels}
    for j in range(20):
        data[f"outer_ring.accel_x:noise{j}"] = rng.standard_normal(n)
    data["outer_ring.accel_y:injected"] = code + 0.1 * rng.standard_normal(n)
    return pd.DataFrame(data)


@pytest.mark.parametrize("by", ["fisher", "mi"])
def test_rank_puts_the_separating_feature_first(by):
    """Injected feature: Fisher ~ (var of 0,1,2 = 2/3) / 0.01 = 67 against ~0.02 for
    noise features; MI ~ log2(3) = 1.58 bit against ~0.05."""
    ranked = rank_features(synthetic_table(), "fault_type", by=by)
    assert ranked.iloc[0]["feature"] == "outer_ring.accel_y:injected"
    assert list(ranked.columns) == ["rank", "feature", "fisher", "mutual_info_bits", "n"]
    assert ranked.iloc[0]["fisher"] > 30
    assert ranked.iloc[0]["mutual_info_bits"] > 1.2
    assert ranked.iloc[1]["fisher"] < 1
    assert list(ranked["rank"]) == list(range(1, 22))


def test_rank_bad_inputs():
    t = synthetic_table()
    with pytest.raises(FeatureError, match="no label column"):
        rank_features(t, "nope")
    with pytest.raises(FeatureError, match="single class"):
        rank_features(t.assign(fault_type="normal"), "fault_type")
    with pytest.raises(FeatureError, match="no feature columns"):
        rank_features(t[["recording_id", "fault_type"]], "fault_type")
    assert len(feature_columns(t)) == 21


def test_config_digest_and_validation():
    a, b = FeatureConfig(), FeatureConfig(orders=(1.0, 2.0))
    assert a.digest == FeatureConfig().digest != b.digest
    assert a.to_dict()["version"]
    for bad in (
        {"orders": (0.0,)},
        {"derivatives": (-1.0,)},
        {"bands_hz": ((5.0, 1.0),)},
        {"band_hz": (3.0, 1.0)},
        {"slip": 0.7},
        {"nlevel": 0},
    ):
        with pytest.raises(ValueError):
            FeatureConfig(**bad)


def test_channel_features_names_are_stable():
    """Same keys for any signal and length (NaN where undefined), as the table needs."""
    config = FeatureConfig()
    names = feature_names(config)
    rng = np.random.default_rng(0)
    faults = fault_frequencies_hz(100.0, {"ftf": 0.4, "bpfo": 3.6, "bpfi": 5.4, "bsf": 2.4})
    assert set(faults) == {"ftf", "bpfo", "bpfi", "2bsf"}
    assert faults["2bsf"] == pytest.approx(480.0)
    for n in (3000, 20_000):
        f = channel_features(rng.standard_normal(n), 100_000.0, 100.0, faults, config)
        assert list(f) == names
    assert {
        "rms",
        "kurtosis",
        "norm_p0.5_a1",
        "spec_1x",
        "spec_bpfo",
        "band_8000_10000",
        "env_bpfi_h3_snr_db",
        "env_band_sk",
    } <= set(names)


def test_check_output(tmp_path):
    assert check_output(tmp_path / "f.parquet") == tmp_path / "f.parquet"
    with pytest.raises(FeatureError, match="does not exist"):
        check_output(tmp_path / "missing" / "f.csv")
    with pytest.raises(FeatureError, match="unknown output format"):
        check_output(tmp_path / "f.xlsx")
    (tmp_path / "d.csv").mkdir()
    with pytest.raises(FeatureError, match="is a directory"):
        check_output(tmp_path / "d.csv")
