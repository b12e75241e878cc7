"""Benchmark of ``bearing features``: runs x 1 s at 100 kHz, 2 channels, on N workers.

1. synthesises a dataset with the store's own writer (``write_part`` then
   ``assemble``, the layout ``bearing sweep`` writes): half the runs healthy
   (Gaussian noise), half with impulses at BPFO through a 12 kHz resonance, shaft speeds
   swept from 100 to 600 Hz; nothing is simulated (the simulator would take ~3 s per
   simulated second);
2. times ``channel_features`` on one 1 s channel (one core);
3. times ``extract_dataset`` on the whole file with ``--jobs`` workers, storing the
   ``/features`` group (copy, write, rename) as the command does, then a re-run (all
   current: nothing computed).

The machine may be shared: the RESULT line gives the 1-minute load average before and
after the timed extraction (other processes on the same cores slow it down).

    python scripts/bench_features.py --runs 1000 --jobs 2 --workdir /tmp/bench

The last line is ``RESULT ...`` with the measured figures; with ``--runs`` below 1000
the wall time for 1,000 runs is extrapolated from the measured rate (and says so).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bearing_cli.dataset import (  # noqa: E402
    DONE,
    ChannelInfo,
    RunRecord,
    assemble,
    load,
    read_parts,
    remove_parts,
    utc_now,
    versions,
    write_part,
)
from bearing_cli.features import FeatureConfig, channel_features  # noqa: E402
from bearing_cli.features.extract import fault_frequencies_hz  # noqa: E402
from bearing_cli.features.table import extract_dataset, run_features, tune_malloc  # noqa: E402,E501
from bearing_cli.sweep import expand  # noqa: E402

FS = 100_000.0
DURATION_S = 1.0
CHANNELS = ("outer_ring.accel_x", "outer_ring.accel_y")

SWEEP = """\
name: features benchmark
bearing: "6003"
operating: {{shaft_speed_hz: 200, radial_load_n: 100, gravity: {{enabled: false}}}}
sensor: {{sample_rate_hz: 100000, channels: [outer_ring.accel_x, outer_ring.accel_y]}}
simulation: {{duration_s: {duration}, warmup_s: 0.01}}
seed: 1
sweep:
  grid:
    operating.shaft_speed_hz: {{start: 100, stop: 600, num: {n_speeds}}}
  zip:
    - faults: [[], [{{kind: local_defect, surface: outer_race, position_deg: 270,
                     width_mm: 1.0}}]]
      name: [healthy, outer]
"""


def synth_signal(rng, n, bpfo_hz, faulty):
    """Gaussian noise (1 m/s^2 RMS), plus for a faulty run impulses at BPFO through a
    12 kHz resonance (damping ratio 0.05) at twice the noise RMS."""
    x = rng.standard_normal(n)
    if faulty:
        t = np.arange(2000) / FS
        w = 2 * np.pi * 12_000.0
        h = np.exp(-0.05 * w * t) * np.sin(w * t)
        pulses = np.zeros(n)
        pulses[(np.arange(0, n / FS, 1 / bpfo_hz) * FS).astype(int)] = 1.0
        y = np.fft.irfft(np.fft.rfft(pulses) * np.fft.rfft(h, n), n)
        x += 2.0 * y / y.std()
    return x


def make_dataset(path: Path, n_runs: int, duration_s: float) -> float:
    """Write the benchmark dataset; returns the wall time."""
    started = time.perf_counter()
    text = SWEEP.format(duration=duration_s, n_speeds=max(n_runs // 2, 1))
    import yaml

    plan = expand(yaml.safe_load(text), text, "bench_features.yaml")
    n = int(round(duration_s * FS))
    bearing_version = versions()["bearing"]
    for i, run in enumerate(plan.runs):
        faulty = bool(run.resolved["faults"])
        speed = run.resolved["operating"]["shaft_speed_hz"]
        rng = np.random.default_rng(i)
        bpfo = 4.084135 * speed  # 6003, rolling without slip
        signals = {c: synth_signal(rng, n, bpfo, faulty) for c in CHANNELS}
        label = (
            {
                "fault_type": "outer",
                "fault_location": "test_bearing",
                "fault_detail": "local",
                "fault_size_mm": 1.0,
            }
            if faulty
            else {
                "fault_type": "normal",
                "fault_location": "none",
                "fault_detail": "none",
                "fault_size_mm": 0.0,
            }
        )
        record = RunRecord(
            recording_id=run.run_id,
            status=DONE,
            error="",
            seed=run.seed,
            repetition=run.repeat,
            wall_time_s=0.0,
            fs=FS,
            n_samples=n,
            label=label,
            channels=[
                ChannelInfo(c, "acceleration", "m/s^2", c[-1], "outer_ring") for c in CHANNELS
            ],
            scenario_yaml=run.scenario_yaml(),
            parameters={"scenario": run.resolved},
            diagnostics={},
            computed_utc=utc_now(),
            bearing_version=bearing_version,
        )
        write_part(path, record, signals)
        if (i + 1) % 100 == 0:
            print(f"  synthesised {i + 1}/{len(plan.runs)} runs", flush=True)
    assemble(path, plan, read_parts(path), "scripts/bench_features.py")
    remove_parts(path)
    return time.perf_counter() - started


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--duration", type=float, default=DURATION_S, help="seconds per run")
    ap.add_argument(
        "--workdir",
        type=Path,
        default=None,
        help="directory for the dataset (default: a temporary one, removed)",
    )
    ap.add_argument("--keep", action="store_true", help="keep the dataset")
    ap.add_argument(
        "--reuse",
        action="store_true",
        help="reuse <workdir>/bench.h5 if it holds --runs runs (features are recomputed)",
    )
    args = ap.parse_args()

    work = args.workdir or Path(tempfile.mkdtemp(prefix="bench_features_"))
    work.mkdir(parents=True, exist_ok=True)
    path = work / "bench.h5"
    reuse = False
    if args.reuse and path.exists():
        runs, _ = load(path)
        reuse = len(runs) == args.runs
    if path.exists() and not reuse:
        path.unlink()
    print(
        f"machine: {os.cpu_count()} CPU(s) visible; numpy {np.__version__};"
        f" malloc tuned: {tune_malloc()} (as the command does)"
    )

    # 1) one channel, one core
    rng = np.random.default_rng(0)
    n = int(round(args.duration * FS))
    x = synth_signal(rng, n, 4.084135 * 300, True)
    faults = fault_frequencies_hz(300.0, {"ftf": 0.408, "bpfo": 4.084, "bpfi": 5.916, "bsf": 2.638})
    config = FeatureConfig()
    channel_features(x, FS, 300.0, faults, config)  # warm caches
    reps = 10
    t0 = time.perf_counter()
    for _ in range(reps):
        n_feats = len(channel_features(x, FS, 300.0, faults, config))
    per_channel = (time.perf_counter() - t0) / reps
    print(
        f"channel_features: {1e3 * per_channel:.1f} ms per {args.duration:g} s channel"
        f" ({n_feats} features), one core"
    )

    # 2) the dataset
    if not reuse:
        print(f"writing {args.runs} runs x {len(CHANNELS)} channels x {args.duration:g} s ...")
        t_make = make_dataset(path, args.runs, args.duration)
        print(f"dataset written in {t_make:.0f} s")
    size_gb = path.stat().st_size / 1e9
    print(f"dataset: {path} ({size_gb:.2f} GB)")

    # 3) the pipeline
    load_before = os.getloadavg()[0]
    t0 = time.perf_counter()
    result = extract_dataset(path, config, n_jobs=args.jobs, save=True, recompute=True)
    wall = time.perf_counter() - t0
    load_after = os.getloadavg()[0]
    n_runs = len(result.table)
    t0 = time.perf_counter()
    again = extract_dataset(path, config, n_jobs=args.jobs, save=True)
    rerun = time.perf_counter() - t0
    assert again.n_computed == 0, again.n_computed
    # CPU seconds per run in one process (HDF5 read + every channel), insensitive to
    # other processes sharing the cores: what 1,000 runs cost on dedicated cores
    runs_table = result.table
    sample = runs_table.head(min(50, n_runs))
    c0 = time.process_time()
    for _, row in sample.iterrows():
        run_features(
            path,
            row["recording_id"],
            float(row["speed_rpm"]),
            {k: float(row[k]) for k in ("ftf", "bpfo", "bpfi", "bsf")},
            config,
        )
    cpu_per_run = (time.process_time() - c0) / len(sample)
    dedicated_1000 = 1000 * cpu_per_run / args.jobs
    print(
        f"one process: {1e3 * cpu_per_run:.0f} ms CPU per run ({len(CHANNELS)} channels,"
        f" read included) -> {dedicated_1000:.0f} s for 1,000 runs on {args.jobs}"
        f" dedicated cores"
    )
    rate = n_runs / wall
    per_1000 = 1000 / rate
    note = "measured" if n_runs >= 1000 else f"extrapolated from {n_runs} runs"
    print(
        f"extract_dataset: {n_runs} runs in {wall:.1f} s on {args.jobs} worker(s)"
        f" ({rate:.1f} runs/s), {len(result.feature_columns)} columns; re-run (all"
        f" current) {rerun:.1f} s"
    )
    if not args.keep and args.workdir is None:
        path.unlink()
        work.rmdir()
    print(
        f"RESULT runs={n_runs} duration_s={args.duration:g} fs_hz={FS:g}"
        f" channels={len(CHANNELS)} workers={args.jobs} cpus={os.cpu_count()}"
        f" wall_s={wall:.1f} runs_per_s={rate:.2f} wall_1000_runs_s={per_1000:.1f} ({note})"
        f" target_s=120 pass={'yes' if per_1000 < 120 else 'no'}"
        f" channel_ms={1e3 * per_channel:.1f} rerun_s={rerun:.1f}"
        f" loadavg_1min={load_before:.1f}->{load_after:.1f}"
        f" cpu_per_run_ms={1e3 * cpu_per_run:.0f}"
        f" dedicated_cores_1000_runs_s={dedicated_1000:.0f}"
    )


if __name__ == "__main__":
    main()
