"""``bearing import cwru``: CWRU files identified by content and labelled from
bearing-datasets' tables; a built bearing-datasets dataset read directly."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import scipy.io as sio
from typer.testing import CliRunner

from bearing_cli.cli import app
from bearing_cli.dataset import open_dataset
from bearing_cli.realdata import CwruError, read_cwru
from bearing_cli.realdata.cwru import G, pinned_files

DATA = Path(__file__).parent / "data"
PINS = DATA / "cwru_excerpts.json"
EXCERPTS = sorted(DATA.glob("cwru_*_de_excerpt.mat"))


def pins() -> dict:
    return json.loads(PINS.read_text())


def test_bearing_datasets_pins_every_official_file_it_labels():
    files = {f.file: f for f in pinned_files().values()}
    assert files["105.mat"].native_label == "IR007_0" and files["105.mat"].fs == 12000
    assert files["97.mat"].fault_end == "" and files["97.mat"].fs == 48000
    assert files["130.mat"].or_position == "6:00"


def test_excerpt_read_with_the_labels_of_its_official_file():
    rec = read_cwru(DATA / "cwru_105_de_excerpt.mat", pins())
    assert rec.recording_id == "cwru_105" and rec.fs == 12000.0
    assert rec.label["fault_type"] == "inner" and rec.label["fault_size_mm"] == 0.1778
    assert rec.orders["bpfi"] == pytest.approx(5.4152) and rec.orders["bsf"] == 4.7135 / 2
    assert rec.speed_rpm == 1797.0 and rec.load == 0
    raw = sio.loadmat(DATA / "cwru_105_de_excerpt.mat")["X105_DE_time"].ravel()
    assert np.allclose(rec.signals["drive_end.accel"], raw * G)  # g -> m/s^2
    healthy = read_cwru(DATA / "cwru_097_de_excerpt.mat", pins())
    assert healthy.label["fault_type"] == "normal" and healthy.fs == 48000.0


def test_identified_by_content_whatever_the_name(tmp_path):
    official = tmp_path / "118.mat"
    mirror = tmp_path / "12k_Drive_End_B007_0_118.mat"
    shutil.copy(DATA / "cwru_118_de_excerpt.mat", official)
    shutil.copy(DATA / "cwru_118_de_excerpt.mat", mirror)
    a, b = read_cwru(official, pins()), read_cwru(mirror, pins())
    assert a.recording_id == b.recording_id == "cwru_118"
    assert a.label == b.label and a.label["fault_type"] == "rolling_element"
    renamed = tmp_path / "130.mat"  # a ball file under an outer-race file's number
    shutil.copy(DATA / "cwru_118_de_excerpt.mat", renamed)
    assert read_cwru(renamed, pins()).label["fault_type"] == "rolling_element"


def test_import_then_features_and_info(tmp_path):
    out = tmp_path / "real.h5"
    args = ["import", "cwru", *map(str, EXCERPTS), "--pins", str(PINS), "-o", str(out)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    with open_dataset(out) as ds:
        runs = ds.runs.set_index("recording_id")
        assert set(runs.index) == {"cwru_097", "cwru_105", "cwru_118", "cwru_130"}
        assert (runs["data_origin"] == "real").all()
        assert runs.loc["cwru_097", "fs"] == 48000 and runs.loc["cwru_130", "fault_type"] == "outer"
        assert runs.loc["cwru_130", "source_file"] == "130.mat"
    info = CliRunner().invoke(app, ["info", str(out)])
    assert info.exit_code == 0 and "rolling_element" in info.output
    table = tmp_path / "real.parquet"
    feats = CliRunner().invoke(app, ["features", str(out), "-o", str(table), "-j", "1"])
    assert feats.exit_code == 0, feats.output
    t = pd.read_parquet(table)
    assert len(t) == 4 and (t["data_origin"] == "real").all()
    assert np.isfinite(t["drive_end.accel:kurtosis"]).all()


def test_files_that_are_not_cwru_exit_2_with_one_line(tmp_path):
    edited = tmp_path / "105.mat"
    sio.savemat(edited, {"X105_DE_time": np.zeros((100, 1)), "X105RPM": np.array([[1797]])})
    text = tmp_path / "notes.mat"
    text.write_text("not a MATLAB file")
    for bad in (edited, text, tmp_path / "missing.mat"):
        out = tmp_path / "real.h5"
        result = CliRunner().invoke(app, ["import", "cwru", str(bad), "-o", str(out)])
        assert result.exit_code == 2
        lines = [line for line in result.output.splitlines() if line.strip()]
        assert len(lines) == 1 and str(bad) in lines[0], result.output
        assert not out.exists()
    with pytest.raises(CwruError, match="not a CWRU file"):
        read_cwru(DATA / "cwru_105_de_excerpt.mat")  # an excerpt, without its pins


@pytest.mark.parametrize("command", ["import", "calibrate"])
def test_a_bad_pin_table_exits_2_naming_it(tmp_path, command):
    """``--pins`` is read the same way by ``import cwru`` and ``calibrate``: a file that is
    not JSON, or JSON that is no table, is named in one line, exit 2, nothing written."""
    out = tmp_path / ("real.h5" if command == "import" else "rig.yaml")
    excerpt = DATA / "cwru_097_de_excerpt.mat"
    args = ["import", "cwru"] if command == "import" else ["calibrate"]
    for content in ("{not json", "[1, 2]"):
        bad = tmp_path / "pins.json"
        bad.write_text(content)
        result = CliRunner().invoke(app, [*args, str(excerpt), "-o", str(out), "--pins", str(bad)])
        assert result.exit_code == 2, result.output
        lines = [line for line in result.output.splitlines() if line.strip()]
        assert len(lines) == 1 and "pin table" in lines[0] and str(bad) in lines[0], lines
        assert not out.exists()


def _built_cwru(root: Path) -> Path:
    """A folder in the layout `bearing-datasets build cwru` writes (metadata.parquet,
    signals/, manifest.json), written offline from the excerpts with the package's own
    signal writer (its cwru builder reads every official file, so it cannot build these)."""
    from bearing_datasets.build import SignalWriter
    from bearing_datasets.schema import SCHEMA_VERSION

    out = root / "cwru"
    out.mkdir(parents=True)
    writer, rows = SignalWriter(out / "signals"), []
    for path in EXCERPTS:
        rec = read_cwru(path, pins())
        sid = f"{rec.recording_id}/DE"
        writer.add(sid, rec.signals["drive_end.accel"] / G)
        rows.append(
            {
                "dataset": "cwru",
                "signal_id": sid,
                "recording_id": rec.recording_id,
                "channel": "DE",
                "quantity": "acceleration",
                "unit": "g",
                "sensitivity": "none",
                "fs": rec.fs,
                "speed_rpm": rec.speed_rpm,
                "sensor_at_fault": rec.fault_type != "normal",
                **rec.label,
                **rec.orders,
            }
        )
    writer.close()
    loc = pd.DataFrame.from_dict(
        writer.locations, orient="index", columns=["signal_file", "signal_row_group", "signal_row"]
    )
    meta = pd.DataFrame(rows).join(loc, on="signal_id")
    meta.to_parquet(out / "metadata.parquet", index=False)
    manifest = {"dataset": "cwru", "schema_version": SCHEMA_VERSION, "citation": "CWRU"}
    manifest |= {"n_recordings": len(rows), "n_signals": len(rows)}
    (out / "manifest.json").write_text(json.dumps(manifest))
    return out


def test_a_built_bearing_datasets_dataset_is_read_through_its_own_reader(tmp_path):
    from bearing_cli.learn.windows import iter_sources

    folder = _built_cwru(tmp_path / "bd")
    sources = {s.recording_id: s for s in iter_sources(folder)}
    assert set(sources) == {"cwru_097", "cwru_105", "cwru_118", "cwru_130"}
    s = sources["cwru_105"]
    assert s.fault_type == "inner" and s.fs == 12000 and s.channel == "DE"
    direct = read_cwru(DATA / "cwru_105_de_excerpt.mat", pins()).signals["drive_end.accel"]
    assert np.allclose(s.x, direct)  # read in m/s^2 through bearing_datasets' units


def test_the_file_s_own_speed_is_taken_over_the_table_s(tmp_path):
    """A CWRU file's ``X<nnn>RPM`` is the speed measured during that recording, and it
    labels the recording; the table's nominal speed (1797 rpm for 105.mat) only stands in
    when the file carries none. Two files pinned as excerpts of 105.mat, one with 1772
    rpm, one without."""
    signal = np.linspace(-1.0, 1.0, 240).reshape(-1, 1)
    with_rpm, without = tmp_path / "a.mat", tmp_path / "b.mat"
    sio.savemat(with_rpm, {"X105_DE_time": signal, "X105RPM": np.array([[1772]])})
    sio.savemat(without, {"X105_DE_time": signal})
    from bearing_cli.realdata.cwru import sha256_of

    table = {sha256_of(p): {"file": "105.mat"} for p in (with_rpm, without)}
    assert read_cwru(with_rpm, table).speed_rpm == 1772.0
    assert read_cwru(without, table).speed_rpm == 1797.0
