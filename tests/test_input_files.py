"""Odd config files: every command that reads one refuses it with one line that names the
file, exit 2, and nothing written (binary, non-UTF-8, empty, directory, FIFO, device,
oversized, too deep, alias bombs anywhere, recursive aliases, duplicate keys)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from bearing_cli import limits, yamlio
from bearing_cli.cli import app

ROOT = Path(__file__).resolve().parents[1]
BASE = (ROOT / "configs" / "paper_6003_healthy.yaml").read_text()
runner = CliRunner()


def _bomb(keys: list[str], indent: str) -> str:
    """An alias bomb under ``keys``: each a list of 9 aliases to the previous one, the
    first of 9 numbers (9**len(keys) values in a few hundred bytes of text)."""
    lines = [f"{indent}{keys[0]}: &n0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for i, key in enumerate(keys[1:], start=1):
        lines.append(f"{indent}{key}: &n{i} [{', '.join([f'*n{i - 1}'] * 9)}]")
    return "\n".join(lines) + "\n"


LEVELS = [f"k{i}" for i in range(9)]
GRID_BOMB = (
    BASE
    + "sweep:\n  grid:\n"
    + _bomb(["operating.shaft_speed_hz", "operating.radial_load_n", *LEVELS[2:]], "    ")
)
ZIP_BOMB = BASE + "sweep:\n  zip:\n    - name: [a]\n" + _bomb(["faults", *LEVELS[1:]], "      ")


CASES = {
    "binary": (os.urandom(64).replace(b"\x00", b"\x01") + b"\xff\xfe", ["not UTF-8 text"]),
    "latin-1": ("name: Müller\n".encode("latin-1") + BASE.encode(), ["not UTF-8", "0xfc"]),
    "nul byte": (BASE.encode() + b"\x00\n", ["NUL byte"]),
    "empty": (b"", ["is empty"]),
    "only comments": (b"# nothing here\n\n", ["is empty"]),
    "too big": (
        b"# " + b"x" * limits.MAX_CONFIG_BYTES + b"\n",
        ["bytes", f"{limits.MAX_CONFIG_BYTES:,}"],
    ),
    "too deep": (b"a: " + b"[" * 100 + b"]" * 100 + b"\n", ["nested more than 32"]),
    "far too deep": (b"a: " + b"[" * 5000 + b"]" * 5000 + b"\n", ["nest"]),
    "alias bomb": (_bomb(LEVELS, "").encode(), ["alias bomb"]),
    "alias bomb in sweep grid": (GRID_BOMB.encode(), ["alias bomb"]),
    "alias bomb in zip": (ZIP_BOMB.encode(), ["alias bomb"]),
    "deep through aliases": (
        ("a0: &a0 [1]\n" + "".join(f"a{i}: &a{i} [*a{i - 1}]\n" for i in range(1, 60))).encode(),
        ["nested more than", "aliases are expanded"],
    ),
    "recursive alias": (b"a: &a [1, *a]\n", ["recursive"]),
    "duplicate key": (BASE.encode() + b"seed: 4\n", ["duplicate key 'seed'", "first given"]),
    "duplicate nested key": (
        BASE.replace("operating:", "operating:\n  shaft_speed_hz: 100", 1).encode(),
        ["duplicate key 'shaft_speed_hz'"],
    ),
    "huge integer": (BASE.encode() + b"x: " + b"9" * 5000 + b"\n", ["4300 digits"]),
}

COMMANDS = {
    "simulate": lambda cfg, out: ["simulate", cfg, "-o", out],
    "validate": lambda cfg, out: ["validate", cfg],
    "sweep": lambda cfg, out: ["sweep", cfg, "-o", out],
    "dry-run": lambda cfg, out: ["sweep", cfg, "--dry-run"],
}


def _refused(tmp_path: Path, cfg: Path, expected: list[str]) -> None:
    before = sorted(p.name for p in tmp_path.iterdir())
    for name, command in COMMANDS.items():
        result = runner.invoke(app, [str(a) for a in command(cfg, tmp_path / "out.h5")])
        assert result.exit_code == 2, (name, result.output)
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"error: {cfg}"), (name, lines)
        for word in expected:
            assert word in lines[0], (name, lines[0])
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


@pytest.mark.parametrize("case", list(CASES))
def test_odd_config_file_is_refused_in_one_line(tmp_path, case):
    content, expected = CASES[case]
    cfg = tmp_path / "cfg.yaml"
    cfg.write_bytes(content)
    _refused(tmp_path, cfg, expected)


def test_a_directory_or_a_device_is_refused(tmp_path):
    folder = tmp_path / "configs.yaml"
    folder.mkdir()
    _refused(tmp_path, folder, ["is a directory"])
    result = runner.invoke(app, ["validate", "/dev/zero"])
    assert result.exit_code == 2 and "character device" in result.stderr


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="POSIX only")
def test_a_fifo_never_blocks(tmp_path):
    """A FIFO with no writer is refused at once (a plain open would block forever)."""
    fifo = tmp_path / "cfg.yaml"
    os.mkfifo(fifo)
    proc = subprocess.run(
        [sys.executable, "-m", "bearing_cli", "validate", str(fifo)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: {fifo}: is a FIFO (named pipe), not a file;" + (
        " give a YAML config file"
    )


def test_the_loader_keeps_what_yaml_allows():
    """Anchors and merge keys within the bounds still work; a merge may override a key."""
    text = "base: &b {x: 1, y: 2}\nuse: {<<: *b, y: 3}\nlist: [*b, *b]\n"
    data = yamlio.parse(text, "t.yaml")
    assert data["use"] == {"x": 1, "y": 3} and data["list"] == [{"x": 1, "y": 2}] * 2
    assert yamlio.load(ROOT / "configs" / "demo_sweep.yaml")[0]["sweep"]["repeats"] == 3
