"""`bearing sweep / validate / schema / info`: bad input gives one clear screen, exit 2 and
no file created or modified."""

from __future__ import annotations

import hashlib
import json
import os

import h5py
import pytest
from typer.testing import CliRunner

from bearing_cli.cli import app

GOOD = """\
name: cli test
bearing: "6003"
operating: {shaft_speed_hz: 100, radial_load_n: 100}
sensor: {sample_rate_hz: 20000}
simulation: {duration_s: 0.01, warmup_s: 0.002}
seed: 1
sweep:
  grid:
    operating.shaft_speed_hz: [80, 120]
"""

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def snapshot(directory):
    """Names, sizes and hashes of every file below ``directory``."""
    out = {}
    for root, dirs, files in os.walk(directory):
        for name in files + dirs:
            p = os.path.join(root, name)
            out[p] = (
                hashlib.sha256(open(p, "rb").read()).hexdigest() if os.path.isfile(p) else "dir"
            )
    return out


BAD_CONFIGS = {
    "malformed": (GOOD.replace("seed: 1", "seed: [1"), ["cfg.yaml:", "malformed YAML"]),
    "unknown key": (GOOD.replace("seed: 1", "seed: 1\nsede: 2"), ["sede", "unknown key"]),
    "wrong type": (
        GOOD.replace("radial_load_n: 100", "radial_load_n: heavy"),
        ["operating.radial_load_n", "valid number"],
    ),
    "out of range": (
        GOOD.replace("[80, 120]", "[80, 4000]"),
        ["sweep.grid.operating.shaft_speed_hz = 4000", "3000 Hz"],
    ),
    "range field": (
        GOOD.replace("duration_s: 0.01", "duration_s: 200"),
        ["simulation.duration_s", "less than or equal to 100"],
    ),
    "missing path": (
        GOOD.replace("operating.shaft_speed_hz:", "operating.speed_hz:"),
        ["operating.speed_hz", "does not exist", "shaft_speed_hz"],
    ),
    "empty grid": (GOOD.replace("[80, 120]", "[]"), ["empty", "no runs"]),
    "bad sweep key": (GOOD.replace("  grid:", "  grids:"), ["sweep.grids", "unknown key"]),
}


@pytest.mark.parametrize("case", sorted(BAD_CONFIGS))
def test_bad_config_exits_2_and_creates_nothing(tmp_path, case):
    text, expected = BAD_CONFIGS[case]
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(text)
    before = snapshot(tmp_path)
    for command in (
        ["sweep", cfg, "-o", tmp_path / "out.h5"],
        ["validate", cfg],
        ["sweep", cfg, "--dry-run"],
    ):
        result = invoke(*command)
        assert result.exit_code == 2, (command, result.output)
        assert "Traceback" not in result.output
        assert result.output.startswith("error: ")
        for part in expected:
            assert part in result.output, result.output
    assert snapshot(tmp_path) == before


def test_malformed_yaml_gives_line_and_column(tmp_path):
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(GOOD.replace("name: cli test", "name: cli: test"))
    result = invoke("validate", cfg)
    assert result.output.startswith(f"error: {cfg}:1:10: malformed YAML"), result.output


def output_cases(tmp_path):
    (tmp_path / "a_file").write_text("not a directory")
    (tmp_path / "text.h5").write_text("some text, not HDF5")
    with h5py.File(tmp_path / "foreign.h5", "w") as f:
        f["data"] = [1, 2, 3]
    (tmp_path / "adir.h5").mkdir()
    return {
        "missing dir": (tmp_path / "nodir" / "out.h5", "does not exist"),
        "parent is a file": (tmp_path / "a_file" / "out.h5", "not a directory"),
        "not hdf5": (tmp_path / "text.h5", "not an HDF5 file"),
        "foreign hdf5": (tmp_path / "foreign.h5", "did not write"),
        "directory": (tmp_path / "adir.h5", "is a directory"),
    }


@pytest.mark.parametrize(
    "case", ["missing dir", "parent is a file", "not hdf5", "foreign hdf5", "directory"]
)
def test_bad_output_exits_2_and_touches_nothing(tmp_path, case):
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(GOOD)
    output, expected = output_cases(tmp_path)[case]
    before = snapshot(tmp_path)
    result = invoke("sweep", cfg, "-o", output)
    assert result.exit_code == 2, result.output
    assert expected in result.output and "Traceback" not in result.output
    assert snapshot(tmp_path) == before


def test_simulate_refuses_a_foreign_file_and_a_sweep_file(tmp_path):
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(GOOD)
    result = invoke("simulate", cfg, "-o", tmp_path / "x.h5")
    assert result.exit_code == 2 and "bearing sweep" in result.output
    scenario = tmp_path / "one.yaml"
    scenario.write_text(GOOD.split("sweep:")[0])
    output, _ = output_cases(tmp_path)["foreign hdf5"]
    before = snapshot(tmp_path)
    result = invoke("simulate", scenario, "-o", output, "--force")
    assert result.exit_code == 2 and "did not write" in result.output
    assert snapshot(tmp_path) == before


def test_validate_and_dry_run(tmp_path):
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(GOOD)
    result = invoke("validate", cfg)
    assert result.exit_code == 0 and "valid sweep: 2 runs" in result.output
    result = invoke("sweep", cfg, "-o", tmp_path / "out.h5", "--dry-run", "-j", "2")
    assert result.exit_code == 0, result.output
    assert "operating.shaft_speed_hz" in result.output and "2 runs" in result.output
    assert "estimated" in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cfg.yaml"]


def test_schema_is_json_schema_with_sweep():
    result = invoke("schema")
    assert result.exit_code == 0
    schema = json.loads(result.output)
    assert {"bearing", "operating", "simulation", "sweep"} <= set(schema["properties"])
    assert schema["additionalProperties"] is False
    assert "SweepSpec" in schema["$defs"]


def test_sweep_then_info(tmp_path):
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(GOOD)
    out = tmp_path / "out.h5"
    result = invoke("sweep", cfg, "-o", out, "-j", "1", "--no-progress")
    assert result.exit_code == 0, result.output
    assert "[2/2] run" in result.output and "wrote" in result.output
    result = invoke("info", out)
    assert result.exit_code == 0, result.output
    for part in (
        "cli test",
        "2 done",
        "normal @ none: 2",
        "operating.shaft_speed_hz",
        "outer_ring.accel_x",
        "numpy",
    ):
        assert part in result.output, result.output
    result = invoke("info", tmp_path / "cfg.yaml")
    assert result.exit_code == 2 and "is not an HDF5 file" in result.output


# GOOD's scenario swept over three fault sets instead of two speeds
FAULT_SETS = GOOD.replace(
    "    operating.shaft_speed_hz: [80, 120]\n",
    """\
    faults:
      - []
      - [{kind: local_defect, surface: outer_race, position_deg: 270, width_mm: 0.2},
         {kind: local_defect, surface: inner_race, position_deg: 0, width_mm: 0.2}]
      - [{kind: local_defect, surface: outer_race, position_deg: 270, width_mm: 0.2},
         {kind: local_defect, surface: inner_race, position_deg: 0, width_mm: 0.3}]
""",
)


def test_info_counts_and_names_swept_fault_sets(tmp_path):
    """Three fault sets are three values, each read as its faults' kinds, surfaces and
    sizes. The two sets with defects differ only in the second defect's width, beyond the
    characters a cell shows: they read alike but count as two (cut to a cell's length
    first, as JSON, they were counted as one)."""
    cfg = tmp_path / "cfg.yaml"
    assert FAULT_SETS != GOOD
    cfg.write_text(FAULT_SETS)
    out = tmp_path / "out.h5"
    result = invoke("sweep", cfg, "-o", out, "-j", "1", "--no-progress")
    assert result.exit_code == 0, result.output
    result = invoke("info", out)
    assert result.exit_code == 0, result.output
    text = " ".join(result.output.split())  # rich folds long lines
    assert "faults: 3 value(s): [], local_defect outer_race edge_radius_mm=" in text, text
    assert "position_deg=270 width_mm=0.2; local_defect inner_race" in text, text


def test_value_text_of_structures():
    """Swept structures read in a few words, unset fields left out; scalars as before."""
    from bearing_cli.cli.common import CELL_CHARS, value_text

    fault = {"kind": "waviness", "surface": "inner_race", "amplitude_um": 0.5, "ball_index": None}
    assert value_text([fault]) == "waviness inner_race amplitude_um=0.5"
    assert value_text(json.dumps([fault], sort_keys=True)) == value_text([fault])
    assert value_text({"b": [1.25, 2], "a": 1}) == "a=1 b=1.25; 2"
    pit = {"kind": "local_defect", "surface": "inner_race", "shape": "pit", "width_mm": 0.5334}
    assert value_text([fault, pit]).endswith("; local_defect inner_race shape=pit width_mm=0.5334")
    assert value_text([]) == "[]" and value_text(0.1 + 0.2) == "0.3"
    assert value_text("[not json") == "[not json"
    assert len(value_text("x" * 100)) == CELL_CHARS


def test_durations_read_as_people_write_them():
    from bearing_cli.runner import format_duration

    assert format_duration(0.0) == "0 s" and format_duration(0.3) == "< 1 s"
    assert format_duration(0.6) == "1 s" and format_duration(42.4) == "42 s"
    assert format_duration(185) == "3 min 05 s" and format_duration(7620) == "2 h 07 min"
