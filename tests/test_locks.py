"""The writer's lock: every writer takes it (``simulate --force`` included), a planted
symbolic link, hard link, FIFO or foreign file at ``<out>.lock`` is refused and left
untouched, and an output that cannot be written is refused before anything is simulated."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from bearing_cli.cli import app
from bearing_cli.dataset import LockedError, OutputLock, holds, publish

runner = CliRunner()

SCENARIO = """\
bearing: "6003"
operating: {shaft_speed_hz: 100, radial_load_n: 100, gravity: {enabled: false}}
sensor: {sample_rate_hz: 20000, channels: [outer_ring.accel_x]}
simulation: {duration_s: 0.005, warmup_s: 0.002}
seed: 1
"""
SWEEP = SCENARIO + "sweep:\n  grid:\n    operating.shaft_speed_hz: [80, 120]\n"


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    d = tmp_path_factory.mktemp("locks")
    (d / "one.yaml").write_text(SCENARIO)
    result = invoke("simulate", d / "one.yaml", "-o", d / "data.h5")
    assert result.exit_code == 0, result.output
    return d / "data.h5"


def _writers(tmp_path: Path, dataset: Path) -> dict[str, list]:
    (tmp_path / "one.yaml").write_text(SCENARIO)
    (tmp_path / "sweep.yaml").write_text(SWEEP)
    out = tmp_path / "d.h5"
    out.write_bytes(dataset.read_bytes())
    return {
        "sweep": ["sweep", tmp_path / "sweep.yaml", "-o", out],
        "simulate --force": ["simulate", tmp_path / "one.yaml", "-o", out, "--force"],
        "features": ["features", out, "-o", tmp_path / "f.parquet"],
    }


def _plant(kind: str, lock: Path, victim: Path) -> None:
    victim.write_text("someone's precious file\n")
    if kind == "symlink":
        lock.symlink_to(victim.name)
    elif kind == "hard link":
        os.link(victim, lock)
    elif kind == "fifo":
        os.mkfifo(lock)
    elif kind == "directory":
        lock.mkdir()
    else:  # a regular file of someone else's
        lock.write_text("my notes, not a lock\n")


@pytest.mark.parametrize("kind", ["symlink", "hard link", "fifo", "directory", "foreign file"])
def test_a_planted_lock_path_is_refused_and_left_alone(tmp_path, dataset, kind):
    """``ln -s victim.txt d.h5.lock`` replaced the victim's contents with ``pid N``."""
    commands = _writers(tmp_path, dataset)
    lock, victim = tmp_path / "d.h5.lock", tmp_path / "victim.txt"
    _plant(kind, lock, victim)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()}
    for name, command in commands.items():
        result = invoke(*command)
        assert result.exit_code == 2, (name, result.output)
        assert "the lock file" in result.stderr and "refusing" in result.stderr, result.stderr
    after = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()}
    assert after == before
    assert lock.is_symlink() == (kind == "symlink")


def test_simulate_force_takes_the_lock(tmp_path, dataset):
    """``simulate --force`` on the output of a running sweep exited 0 and the sweep then
    crashed; now it stops at once with exit 2 and the dataset is unchanged."""
    commands = _writers(tmp_path, dataset)
    out = tmp_path / "d.h5"
    before = out.read_bytes()
    fd = os.open(tmp_path / "d.h5.lock", os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)  # another writer (another open file description)
    os.pwrite(fd, b"pid 12345 since 2026-01-01T00:00:00+00:00\n", 0)
    try:
        for name, command in commands.items():
            result = invoke(*command)
            assert result.exit_code == 2, (name, result.output)
            assert "another bearing process is writing this dataset (pid 12345" in result.stderr
        with pytest.raises(LockedError):
            publish(tmp_path / "new.h5", out)  # any replacement of the file
    finally:
        os.close(fd)
    assert out.read_bytes() == before
    result = invoke(*commands["simulate --force"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "d.h5.lock").read_text().startswith(f"pid {os.getpid()} since ")


def test_publish_uses_the_lock_its_caller_holds(tmp_path):
    out, new = tmp_path / "d.h5", tmp_path / "new.h5"
    new.write_bytes(b"new")
    with OutputLock(out):
        assert holds(out)
        publish(new, out)  # inside a sweep: the sweep's lock
    assert not holds(out) and out.read_bytes() == b"new"


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux /proc")
def test_an_unwritable_output_is_refused_before_simulating(tmp_path):
    """``-o /proc/x.h5`` ran the whole simulation, then failed with a traceback."""
    (tmp_path / "one.yaml").write_text(SCENARIO)
    for command in (["simulate", tmp_path / "one.yaml"], ["sweep", tmp_path / "one.yaml"]):
        result = invoke(*command, "-o", "/proc/x.h5")
        assert result.exit_code == 2
        assert result.stderr.startswith("error: /proc/x.h5: cannot write in /proc")
        assert "simulating" not in result.output
