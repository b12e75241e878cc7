"""Cron-safe regeneration: re-runs, config changes, SIGKILL at any moment, concurrent
invocations and failed runs."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from bearing_cli.cli import app
from bearing_cli.dataset import FORMAT_VERSION, load, lock_path, parts_dir, stored_state
from bearing_cli.runner import run_sweep
from bearing_cli.sweep import expand

BASE = """\
name: cron test
bearing: "6003"
operating: {shaft_speed_hz: 100, radial_load_n: 100}
sensor: {sample_rate_hz: 20000}
simulation: {duration_s: DURATION, warmup_s: 0.002}
seed: 5
sweep:
  grid:
    operating.shaft_speed_hz: SPEEDS
"""


def config(speeds, duration=0.01, extra=""):
    return BASE.replace("SPEEDS", str(list(speeds))).replace("DURATION", str(duration)) + extra


def sweep_in_process(cfg: Path, out: Path, *args):
    result = CliRunner().invoke(
        app, ["sweep", str(cfg), "-o", str(out), "-j", "1", "--no-progress", *args]
    )
    return result


def bearing(*args) -> list[str]:
    return [sys.executable, "-c", "from bearing_cli.cli import main; main()", *map(str, args)]


def file_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def read_signals(path: Path) -> dict[str, dict[str, np.ndarray]]:
    runs, signals = load(path)
    with signals:
        return {rid: signals[rid] for rid in signals}


def assert_same_dataset(a: Path, b: Path):
    ra, rb = pd.read_hdf(a, "tables/runs"), pd.read_hdf(b, "tables/runs")
    cols = [c for c in ra.columns if c != "wall_time_s"]
    pd.testing.assert_frame_equal(ra[cols], rb[cols])
    sa, sb = read_signals(a), read_signals(b)
    assert sa.keys() == sb.keys() and len(sa) == len(ra)
    for rid in sa:
        assert sa[rid].keys() == sb[rid].keys()
        for name in sa[rid]:
            assert np.array_equal(sa[rid][name], sb[rid][name]), (rid, name)


def test_rerun_recomputes_nothing_and_keeps_every_signal(tmp_path):
    cfg, out = tmp_path / "cfg.yaml", tmp_path / "out.h5"
    cfg.write_text(config([80, 120]))
    assert sweep_in_process(cfg, out).exit_code == 0
    digest, mtime = file_hash(out), out.stat().st_mtime_ns
    result = sweep_in_process(cfg, out)
    assert result.exit_code == 0 and "up to date" in result.output
    assert "simulated" not in result.output
    assert file_hash(out) == digest and out.stat().st_mtime_ns == mtime
    # a comment changes the stored config, not a single run
    before = read_signals(out)
    cfg.write_text("# regenerated nightly\n" + config([80, 120]))
    result = sweep_in_process(cfg, out)
    assert result.exit_code == 0 and "0 simulated, 2 kept" in result.output
    after = read_signals(out)
    assert before.keys() == after.keys()
    for rid in before:
        for name in before[rid]:
            assert np.array_equal(before[rid][name], after[rid][name])
    assert load(out).config.startswith("# regenerated nightly")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cfg.yaml", "out.h5", "out.h5.lock"]


def test_changed_config_recomputes_only_new_runs_and_drops_old_ones(tmp_path):
    cfg, out = tmp_path / "cfg.yaml", tmp_path / "out.h5"
    cfg.write_text(config([80, 120]))
    assert sweep_in_process(cfg, out).exit_code == 0
    old = load(out).runs.set_index("operating__shaft_speed_hz")["recording_id"]
    with h5py.File(out, "r") as f:
        kept_stamp = f["runs"][old[80.0]].attrs["computed_utc"]
    kept_samples = read_signals(out)[old[80.0]]
    cfg.write_text(config([80, 160]))
    result = sweep_in_process(cfg, out)
    assert result.exit_code == 0
    assert "1 simulated, 1 kept, 1 removed" in result.output, result.output
    new = load(out).runs.set_index("operating__shaft_speed_hz")["recording_id"]
    assert sorted(new.index) == [80.0, 160.0]
    assert new[80.0] == old[80.0] and old[120.0] not in set(new)
    with h5py.File(out, "r") as f:
        assert f["runs"][old[80.0]].attrs["computed_utc"] == kept_stamp
        assert old[120.0] not in f["runs"]
    for name, samples in read_signals(out)[old[80.0]].items():
        assert np.array_equal(samples, kept_samples[name])


def _wait(predicate, proc, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.002)
    raise AssertionError("timed out")


def _check_after_kill(out: Path, reference_or_none: Path | None):
    """The output is absent (never completed) or a complete dataset; parts are whole."""
    if reference_or_none is None:
        assert not out.exists()
    else:
        assert_same_dataset(out, reference_or_none)
    for part in parts_dir(out).glob("*.h5"):
        with h5py.File(part, "r") as f:
            assert f.attrs["bearing_part"] == FORMAT_VERSION


def test_sigkill_at_any_moment_then_resume(tmp_path):
    speeds = [60, 70, 80, 90, 100, 110]
    text = config(speeds, duration=0.04)
    clean_dir, work = tmp_path / "clean", tmp_path / "work"
    clean_dir.mkdir()
    work.mkdir()
    plan = expand(yaml.safe_load(text), text, "cfg.yaml")
    clean = clean_dir / "out.h5"
    run_sweep(plan, clean, n_jobs=1, echo=lambda m: None)

    # a first, smaller dataset: kills during the update must leave it as it is
    cfg, out = work / "cfg.yaml", work / "out.h5"
    first_text = config(speeds[:2], duration=0.04)
    cfg.write_text(first_text)
    assert sweep_in_process(cfg, out).exit_code == 0
    first = work / "first.h5"
    first.write_bytes(out.read_bytes())
    cfg.write_text(text)
    parts = parts_dir(out)

    def n_parts():
        return len(list(parts.glob("*.h5"))) if parts.is_dir() else 0

    moments = [
        ("during start-up", lambda: True),
        ("after the first part", lambda: n_parts() >= 1),
        ("after three parts", lambda: n_parts() >= 3),
        ("during assembly", lambda: any(work.glob("out.h5.tmp-*"))),
    ]
    killed = 0
    for what, predicate in moments:
        proc = subprocess.Popen(
            bearing("sweep", cfg, "-o", out, "-j", "2"),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        if what == "during start-up":
            time.sleep(0.3)
            reached = proc.poll() is None
        else:
            reached = _wait(predicate, proc)
        if reached:
            proc.send_signal(signal.SIGKILL)
            killed += 1
        rc = proc.wait(timeout=120)
        if rc == 0:  # finished before the kill: the new dataset is complete
            _check_after_kill(out, clean)
            break
        assert rc == -signal.SIGKILL, proc.stderr.read()
        # old dataset intact, or already the new one if the kill came after the rename
        if stored_state(out)["run_ids"] == sorted(plan.run_ids):
            _check_after_kill(out, clean)
        else:
            _check_after_kill(out, first)
    assert killed >= 2
    result = subprocess.run(
        bearing("sweep", cfg, "-o", out, "-j", "2"), capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr
    assert_same_dataset(out, clean)
    assert not parts.exists() and not list(work.glob("out.h5.tmp-*"))


def test_second_invocation_fails_at_once(tmp_path):
    cfg, out = tmp_path / "cfg.yaml", tmp_path / "out.h5"
    cfg.write_text(config([60, 70, 80, 90, 100, 110, 120, 130], duration=0.1))
    first = subprocess.Popen(
        bearing("sweep", cfg, "-o", out, "-j", "1"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    lock = lock_path(out)
    _wait(lambda: lock.exists() and "pid" in lock.read_text(), first)
    started = time.monotonic()
    second = subprocess.run(
        bearing("sweep", cfg, "-o", out, "-j", "1"), capture_output=True, text=True, timeout=60
    )
    assert second.returncode == 2
    assert "another bearing process is writing this dataset" in second.stderr
    assert f"pid {first.pid}" in second.stderr
    assert time.monotonic() - started < 20  # start-up only: it does not wait
    assert first.wait(timeout=300) == 0, first.stderr.read()
    runs = load(out).runs
    assert len(runs) == 8 and set(runs["status"]) == {"done"}


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_failed_run_is_recorded_and_the_sweep_goes_on(tmp_path, jobs):
    cfg, out = tmp_path / "cfg.yaml", tmp_path / "out.h5"
    # a 1 mg outer ring on a 1e11 N/m support (a 50 MHz mode) makes the integration
    # stiff: it hits the step limit
    cfg.write_text(
        config(
            [100],
            duration=0.002,
            extra=(
                "  zip:\n    - {structure.outer_ring.mass_kg: [0.02, 1.0e-6],"
                " structure.outer_ring.support.stiffness_x_n_per_m: [5.7e+7, 1.0e+11]}\n"
            ),
        )
    )
    result = CliRunner().invoke(
        app, ["sweep", str(cfg), "-o", str(out), "-j", jobs, "--no-progress"]
    )
    assert result.exit_code == 1, result.output
    assert "1 of 2 run(s) failed" in result.output and "diverged" in result.output
    runs = load(out).runs.set_index("structure__outer_ring__mass_kg")
    assert runs.loc[0.02, "status"] == "done" and runs.loc[0.02, "error"] == ""
    assert runs.loc[1e-6, "status"] == "failed" and "diverged" in runs.loc[1e-6, "error"]
    assert runs.loc[1e-6, "n_samples"] == 0 and runs.loc[1e-6, "wall_time_s"] > 0
    runs_, signals = load(out)
    assert list(signals) == [runs.loc[0.02, "recording_id"]]
    # the failure is deterministic: kept, not recomputed, still reported
    digest = file_hash(out)
    again = sweep_in_process(cfg, out)
    assert again.exit_code == 1 and "up to date" in again.output
    assert file_hash(out) == digest
    if jobs == "1":
        retry = sweep_in_process(cfg, out, "--retry-failed")
        assert retry.exit_code == 1 and "1 simulated, 1 kept" in retry.output


def test_crontab_line_exit_codes(tmp_path):
    """The README's crontab lines: the sweep exits 0 when done, 2 for a bad config; the
    features after it, 0, with plain lines for the log."""
    cfg, out = tmp_path / "cfg.yaml", tmp_path / "out.h5"
    cfg.write_text(config([80]))
    ok = subprocess.run(
        bearing("sweep", cfg, "-o", out),
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "TERM": "dumb"},
    )
    assert ok.returncode == 0, ok.stderr
    assert "[1/1] run" in ok.stdout  # plain log lines, not a progress bar
    table = subprocess.run(  # the README's second line: the training table after the sweep
        bearing("features", out, "-o", tmp_path / "table.parquet"),
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "TERM": "dumb"},
    )
    assert table.returncode == 0, table.stderr
    assert "features: 1/1 run(s)" in table.stderr and "1 computed" in table.stdout
    cfg.write_text(config([80]).replace("seed: 5", "seed: -1"))
    bad = subprocess.run(
        bearing("sweep", cfg, "-o", out), capture_output=True, text=True, timeout=300
    )
    assert bad.returncode == 2 and "seed" in bad.stderr
