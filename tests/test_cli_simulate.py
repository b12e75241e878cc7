"""`bearing simulate` and `bearing frequencies` end to end, and their bad-input screens."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from bearing_cli.cli import app

ROOT = Path(__file__).resolve().parents[1]
runner = CliRunner()

SHORT = {
    "bearing": "6003",
    "operating": {
        "shaft_speed_hz": 530,
        "radial_load_n": 100,
        "unbalance_n": 20,
        "gravity": {"enabled": False},
    },
    "simulation": {"duration_s": 0.01, "warmup_s": 0.005},
    "seed": 3,
}


def _write(tmp_path, data, name="scenario.yaml"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path


def test_simulate_shipped_config_end_to_end(tmp_path):
    """The installed console script on the shipped config writes a one-run dataset whose
    signals, label and metadata read back through ``bearing_cli.load``."""
    from bearing_cli import load

    out = tmp_path / "out.h5"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "bearing_cli",
            "simulate",
            str(ROOT / "configs" / "paper_6003_healthy.yaml"),
            "-o",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert "wrote" in proc.stdout
    runs, signals = load(out)
    assert len(runs) == 1
    run_id = runs["recording_id"].iloc[0]
    x = signals[run_id, "outer_ring.accel_y"]
    assert x.shape == (10_000,) and np.all(np.isfinite(x))
    meta = signals.meta(run_id)
    assert meta["label"]["fault_type"] == "unbalance"
    assert "shaft_speed_hz: 530" in meta["scenario_yaml"]


def test_simulate_is_reproducible(tmp_path):
    """The same config and seed give identical stored signals (two separate runs)."""
    from bearing_cli import load

    cfg = _write(tmp_path, SHORT)
    outs = []
    for name in ("a.h5", "b.h5"):
        result = runner.invoke(app, ["simulate", str(cfg), "-o", str(tmp_path / name)])
        assert result.exit_code == 0, result.output
        runs, signals = load(tmp_path / name)
        outs.append(signals[runs["recording_id"].iloc[0], "outer_ring.accel_x"])
    assert np.array_equal(outs[0], outs[1])


@pytest.mark.parametrize(
    "text, expected",
    [
        ({**SHORT, "bearing": "6310"}, ["bearing.catalog", "6310", "6003", "6205-2RS"]),
        (
            {**SHORT, "bearing": {"catalog": "6003", "ball_diameter_mm": 12}},
            ["ball_diameter_mm", "do not fit"],
        ),
        ({**SHORT, "bearing": {"catalog": "6003", "width_mm": -3}}, ["width_mm", "[0.1, 5000] mm"]),
        (
            {**SHORT, "bearing": {"catalog": "6003", "clearance_um": -150}},
            ["clearance_um", "-150", ">= -100 um", "preload"],
        ),
        (
            {**SHORT, "operating": {**SHORT["operating"], "shaft_speed_hz": -5}},
            ["operating.shaft_speed_hz", "greater than 0"],
        ),
        ({**SHORT, "operatin": {}}, ["operatin", "unknown key"]),
        (
            {**SHORT, "sensor": {"channels": ["outer_ring.accel_z"]}},
            ["sensor.channels", "outer_ring.accel_z", "allowed"],
        ),
        (
            "bearing: 6003\noperating: {shaft_speed_hz: 530\nsimulation: {}\n",
            ["scenario.yaml:3:", "malformed YAML"],
        ),
        (
            {**SHORT, "operating": {**SHORT["operating"], "radial_load_n": 5e4}},
            ["operating", "radial 50000 N", "elastic range"],
        ),
    ],
    ids=[
        "unknown-bearing",
        "balls-do-not-fit",
        "negative-size",
        "interference",
        "negative-speed",
        "unknown-key",
        "unknown-channel",
        "malformed-yaml",
        "overload",
    ],
)
def test_bad_input_exit_2_nothing_written(tmp_path, text, expected):
    """Bad input: one clear message naming the field, the value and what is allowed; exit
    code 2; no output file."""
    cfg = _write(tmp_path, text)
    out = tmp_path / "out.h5"
    result = runner.invoke(app, ["simulate", str(cfg), "-o", str(out)])
    assert result.exit_code == 2, result.output
    message = result.stderr if hasattr(result, "stderr") else result.output
    for word in expected:
        assert word in message, message
    assert len(message.splitlines()) < 25
    assert not out.exists()


def test_frequencies_command():
    """`bearing frequencies 6003 --speed 530` prints the kinematic frequencies
    (Harris & Kotzalas; docs/model.md §2)."""
    result = runner.invoke(app, ["frequencies", "6003", "--speed", "530"])
    assert result.exit_code == 0
    for value in ("216.4591", "2164.5913", "3135.4087", "1398.1783"):
        assert value in result.output
    bad = runner.invoke(app, ["frequencies", "6999", "--speed", "530"])
    assert bad.exit_code == 2
    assert "6205-2RS" in bad.stderr
