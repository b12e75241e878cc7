"""``bearing features`` and ``bearing plot`` end to end on a small simulated dataset."""

import h5py
import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from bearing_cli.cli import app
from bearing_cli.dataset import OutputLock, feature_rows, load
from bearing_cli.features import FEATURE_SET_VERSION, FeatureConfig
from bearing_cli.features.table import extract_dataset, read_feature_group
from bearing_cli.runner import run_sweep
from bearing_cli.sweep import load_plan

runner = CliRunner()

SWEEP = """\
name: features test
bearing: "6003"
operating: {shaft_speed_hz: 200, radial_load_n: 100, gravity: {enabled: false}}
sensor: {sample_rate_hz: 100000, channels: [outer_ring.accel_x, outer_ring.accel_y]}
simulation: {duration_s: 0.02, warmup_s: 0.005}
seed: 3
sweep:
  grid:
    operating.shaft_speed_hz: [200, 300]
  zip:
    - faults: [[], [{kind: local_defect, surface: outer_race, position_deg: 270,
                     width_mm: 1.0, edge_radius_mm: 0.05, n_edge_elements: 1}]]
      name: [healthy, outer]
"""


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    """4 runs (healthy / 1 mm outer-race defect x 200 / 300 Hz), 20 ms at 100 kHz,
    2 channels, simulated with the real model."""
    d = tmp_path_factory.mktemp("features")
    config = d / "sweep.yaml"
    config.write_text(SWEEP)
    out = d / "data.h5"
    summary = run_sweep(load_plan(config), out, n_jobs=1, echo=lambda _m: None)
    assert not summary.failed
    return out


def fresh_copy(dataset, tmp_path):
    path = tmp_path / "data.h5"
    path.write_bytes(dataset.read_bytes())
    return path


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_features_end_to_end(dataset, tmp_path):
    """The table has one row per run with labels, swept parameters and the features of
    both channels; the dataset gets a /features group tagged with the version; a re-run
    computes nothing, --recompute everything."""
    data = fresh_copy(dataset, tmp_path)
    out = tmp_path / "features.parquet"
    r = invoke("features", data, "-o", out, "-j", "2")
    assert r.exit_code == 0, r.output
    assert "4 computed, 0 current" in r.stdout
    table = pd.read_parquet(out)
    assert len(table) == 4
    runs, _ = load(data)
    assert set(runs.columns) <= set(table.columns)  # labels, operating point, swept values
    for col in (
        "recording_id",
        "fault_type",
        "speed_rpm",
        "name",
        "outer_ring.accel_x:kurtosis",
        "outer_ring.accel_y:env_bpfo_h1",
        "outer_ring.accel_x:norm_p0.5_a1",
    ):
        assert col in table.columns, col
    assert sorted(table["fault_type"]) == ["normal", "normal", "outer", "outer"]
    n_features = len([c for c in table.columns if c.startswith("outer_ring.accel_x:")])
    assert n_features > 60
    with h5py.File(data, "r") as f:
        g = f["features"]
        assert g.attrs["feature_set_version"] == FEATURE_SET_VERSION
        assert g.attrs["config_digest"] == FeatureConfig().digest
        assert g["values"].shape == (4, 2 * n_features)
    r2 = invoke("features", data, "-o", tmp_path / "again.csv", "-j", "1")
    assert r2.exit_code == 0, r2.output
    assert "0 computed, 4 current" in r2.stdout
    again = pd.read_csv(tmp_path / "again.csv")
    np.testing.assert_allclose(again["outer_ring.accel_x:rms"], table["outer_ring.accel_x:rms"])
    r3 = invoke("features", data, "-o", tmp_path / "serial.parquet", "--recompute", "-j", "1")
    assert "4 computed" in r3.stdout
    serial = pd.read_parquet(tmp_path / "serial.parquet")
    cols = [c for c in table.columns if ":" in c]
    np.testing.assert_array_equal(serial[cols].to_numpy(), table[cols].to_numpy())  # -j 2
    # changed parameters make the stored features stale
    r4 = invoke("features", data, "-o", out, "--orders", "1,2", "-j", "1")
    assert "4 computed" in r4.stdout
    assert "outer_ring.accel_x:norm_p0.5_a0" not in pd.read_parquet(out).columns


def test_a_sweep_that_rewrites_the_dataset_keeps_the_current_feature_rows(
    dataset, tmp_path, monkeypatch
):
    """Cron keeps a dataset current with ``bearing sweep`` then ``bearing features``. A
    sweep that adds runs writes the dataset anew; the feature rows of the runs it kept come
    along unchanged, so the next ``features`` computes only the new runs. Rows of runs the
    config drops do not, nor those of runs simulated again (``--recompute``), whether the
    dataset stays one file or is spread over shards. (The rows are copied 3 at a time
    here, so that the copy crosses its blocks.)"""
    monkeypatch.setattr(feature_rows, "COPY_ROWS", 3)
    data = fresh_copy(dataset, tmp_path)
    assert "4 computed, 0 current" in invoke("features", data, "-o", tmp_path / "a.csv").stdout
    before = read_feature_group(data)
    config = tmp_path / "sweep.yaml"
    config.write_text(SWEEP.replace("[200, 300]", "[200, 300, 400]"))
    summary = run_sweep(load_plan(config), data, n_jobs=1, echo=lambda _m: None)
    assert (summary.computed, summary.reused) == (2, 4)
    carried = read_feature_group(data)
    assert carried.fingerprints == before.fingerprints
    pd.testing.assert_frame_equal(carried.values, before.values)
    assert carried.digest == before.digest and carried.version == before.version
    r = invoke("features", data, "-o", tmp_path / "b.csv", "-j", "1")
    assert r.exit_code == 0, r.output
    assert "2 computed, 4 current" in r.stdout
    six = read_feature_group(data)
    config.write_text(SWEEP.replace("[200, 300]", "[300]"))
    run_sweep(load_plan(config), data, n_jobs=1, echo=lambda _m: None, shard_size=1)
    kept = read_feature_group(data)  # now the shards' index
    runs, _ = load(data)
    assert sorted(kept.values.index) == sorted(runs["recording_id"]) and len(runs) == 2
    pd.testing.assert_frame_equal(kept.values, six.values.loc[kept.values.index])
    # recomputed runs keep their ids but not their samples: their rows are stale
    run_sweep(load_plan(config), data, n_jobs=1, echo=lambda _m: None, recompute=True)
    assert read_feature_group(data) is None


def test_stored_features_of_a_known_signal_are_its_closed_forms(dataset, tmp_path):
    """The stored samples of one run replaced by ``A sin(2 pi f_s t)`` (A = 3 m/s^2 at the
    run's shaft speed: 4 or 6 whole periods in 20 ms, on a bin): the stored features of that
    channel are the sine's closed forms to 1e-9, one per family: RMS A / sqrt 2, peak A,
    crest sqrt 2, kurtosis 1.5 (time); generalised norms M_2 of the 0th and 1st derivative,
    A / sqrt 2 and A omega / sqrt 2 (Lahdelma & Juuso 2011); the 1x spectral line A and the
    band energy A^2 / 2 in 0-1 kHz, all of it (spectral); in the same table row as the
    other channel's untouched values."""
    data = fresh_copy(dataset, tmp_path)
    runs, signals = load(data)
    row = runs.iloc[1]
    rid, shaft, fs = row["recording_id"], row["speed_rpm"] / 60, row["fs"]
    n = signals[rid, "outer_ring.accel_y"].shape[0]
    signals.close()
    a = 3.0
    sine = a * np.sin(2 * np.pi * shaft * np.arange(n) / fs)
    with h5py.File(data, "a") as f:
        f[f"runs/{rid}/outer_ring.accel_y"][...] = sine
    result = extract_dataset(data, n_jobs=1)
    stored = read_feature_group(data)
    got = stored.values.loc[rid]
    table_row = result.table.set_index("recording_id").loc[rid]
    w = 2 * np.pi * shaft
    expected = {
        "rms": a / np.sqrt(2),
        "peak": a,
        "crest_factor": np.sqrt(2),
        "kurtosis": 1.5,
        "norm_p2_a0": a / np.sqrt(2),
        "norm_p2_a1": a * w / np.sqrt(2),
        "spec_1x": a,
        "band_0_1000": a * a / 2,
        "band_rel_0_1000": 1.0,
    }
    for key, value in expected.items():
        col = f"outer_ring.accel_y:{key}"
        np.testing.assert_allclose(got[col], value, rtol=1e-9, err_msg=col)
        np.testing.assert_allclose(table_row[col], value, rtol=1e-9, err_msg=col)
    assert got["outer_ring.accel_x:rms"] != pytest.approx(a / np.sqrt(2), rel=0.1)


def test_rank_on_dataset_and_injected_table(dataset, tmp_path):
    """--rank on the dataset prints the ranking; on a table where a feature was injected
    that separates a label (and every real feature is noise to it), that feature is first."""
    data = fresh_copy(dataset, tmp_path)
    r = invoke("features", data, "-o", tmp_path / "f.parquet", "--rank", "--top", "5", "--no-store")
    assert r.exit_code == 0, r.output
    assert "Fisher" in r.stdout and "mutual_info_bits" in r.stdout
    with h5py.File(data, "r") as f:
        assert "features" not in f  # --no-store
    table = pd.read_parquet(tmp_path / "f.parquet")
    rng = np.random.default_rng(0)
    big = pd.concat([table] * 10, ignore_index=True)
    big["group"] = np.array(["a", "b"])[rng.integers(0, 2, len(big))]
    big["outer_ring.accel_x:injected"] = (big["group"] == "b") + 0.05 * rng.standard_normal(
        len(big)
    )
    big.to_parquet(tmp_path / "injected.parquet")
    for by in ("fisher", "mi"):
        r = invoke(
            "features",
            tmp_path / "injected.parquet",
            "--rank",
            "--label",
            "group",
            "--by",
            by,
            "--top",
            "3",
        )
        assert r.exit_code == 0, r.output
        first = r.stdout.splitlines()[2].split()
        assert first[:2] == ["1", "outer_ring.accel_x:injected"], r.stdout


def test_plot_run(dataset, tmp_path):
    """Whole figure and single panels (the other panels: test_plots.py), by unique id
    prefix; another channel and a given band as SVG."""
    runs, _ = load(dataset)
    rid = runs.loc[runs["fault_type"] == "outer", "recording_id"].iloc[0]
    for kind in ("all", "envelope"):
        out = tmp_path / f"{kind}.png"
        r = invoke("plot", dataset, "--run", rid[:8], "-o", out, "--kind", kind)
        assert r.exit_code == 0, r.output
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    r = invoke(
        "plot",
        dataset,
        "--run",
        rid,
        "-o",
        tmp_path / "y.svg",
        "--channel",
        "outer_ring.accel_y",
        "--band",
        "10000:20000",
    )
    assert r.exit_code == 0, r.output
    assert (tmp_path / "y.svg").stat().st_size > 10_000


@pytest.fixture
def foreign(tmp_path):
    text = tmp_path / "notes.h5"
    text.write_text("not hdf5\n")
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = np.arange(3)
    return text, other


@pytest.mark.parametrize("command", ["features", "plot"])
def test_bad_dataset_files_exit_2(command, foreign, tmp_path):
    text, other = foreign
    extra = (
        ["--run", "abcd", "-o", tmp_path / "f.png"]
        if command == "plot"
        else ["-o", tmp_path / "f.parquet"]
    )
    for path, message in (
        (text, "not an HDF5 file"),
        (other, "did not write"),
        (tmp_path / "missing.h5", "no such file"),
    ):
        r = invoke(command, path, *extra)
        assert r.exit_code == 2, r.output
        assert message in r.stderr and r.stderr.startswith("error: ")
        assert "Traceback" not in r.output


def test_bad_arguments_exit_2(dataset, tmp_path):
    data = fresh_copy(dataset, tmp_path)
    cases = [
        (["plot", data, "--run", "ffffffffffffffff", "-o", tmp_path / "f.png"], "no run"),
        (["plot", data, "--run", "ffff", "-o", tmp_path / "nodir" / "f.png"], "does not exist"),
        (["plot", data, "--run", "ffff", "-o", tmp_path / "f.jpg"], "unknown output format"),
        (
            ["plot", data, "--run", "ffff", "-o", tmp_path / "f.png", "--kind", "bogus"],
            "unknown --kind",
        ),
        (["features", data, "-o", tmp_path / "nodir" / "f.parquet"], "does not exist"),
        (["features", data, "-o", tmp_path], "is a directory"),
        (["features", data, "-o", tmp_path / "f.txt"], "unknown output format"),
        (["features", data, "--orders", "1,x"], "comma-separated"),
        (["features", data, "--band", "9000"], "LOW:HIGH"),
        (["features", data, "--band", "60000:70000", "--no-store"], "Nyquist"),
        (
            [
                "features",
                data,
                "--rank",
                "--label",
                "nope",
                "--no-store",
                "-o",
                tmp_path / "f.parquet",
            ],
            "no label column",
        ),
        (["features", tmp_path / "t.parquet"], "only read with --rank"),
    ]
    for args, message in cases:
        r = invoke(*args)
        assert r.exit_code == 2, (args, r.output)
        assert message in r.stderr, (args, r.stderr)
    runs, _ = load(data)
    rid = runs["recording_id"].iloc[0]
    r = invoke("plot", data, "--run", rid, "-o", tmp_path / "f.png", "--channel", "cage.x")
    assert r.exit_code == 2 and "no channel" in r.stderr
    with OutputLock(data):  # another process writing the dataset
        r = invoke("features", data, "-o", tmp_path / "f.parquet", "-j", "1")
    assert r.exit_code == 2 and "another bearing process" in r.stderr
    # nothing was stored by the failed invocations
    with h5py.File(data, "r") as f:
        assert "features" not in f
