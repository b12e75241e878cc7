"""Benchmark of ``bearing sweep``: the parent's peak RSS and the 1 vs 2 worker throughput.

    python scripts/bench_sweep.py                       # the issue's figures (long)
    python scripts/bench_sweep.py --runs 20 --duration 0.2 --throughput-runs 6

1. Peak RSS of the parent process for a sweep of ``--runs`` runs of ``--duration`` s at
   ``--fs`` Hz (default 200 x 1 s at 100 kHz) on ``--jobs`` workers: the sweep runs in a
   child process that reports its own ``ru_maxrss`` (RUSAGE_SELF: the parent only, not
   its workers). Target: < 300 MB.
2. Throughput with 1 and with 2 workers, measured one after the other in this run on
   the same ``--throughput-runs`` runs (fresh outputs): runs per second of the whole
   sweep (``ratio``: worker start-up, about 2 s per worker to import and load the
   compiled kernel, and the assembly included) and between the first and the last result
   (``steady_state_ratio``). Target: ratio >= 1.8.

The scenario is the paper's 6003 at 530 Hz with sensor noise, one run per repeat (each
with its own seed). The last line is ``RESULT ...``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# the paper's 6003 at 530 Hz with unbalance and sensor noise, one run per repeat (each with
# its own seed); scripts/bench_dask.py sweeps the same scenario
CONFIG = """\
name: {name}
bearing: "6003"
operating:
  shaft_speed_hz: 530
  radial_load_n: 100
  unbalance_n: 100
  gravity: {{enabled: false}}
sensor:
  sample_rate_hz: {fs}
  channels: [outer_ring.accel_x, outer_ring.accel_y]
  noise: {{accel_rms_m_s2: 0.1}}
simulation:
  duration_s: {duration}
  warmup_s: 0.01
seed: {seed}
sweep:
  repeats: {runs}
"""

CHILD = """
import json, resource, sys, time
from pathlib import Path
from bearing_cli.runner import run_sweep
from bearing_cli.sweep import load_plan
cfg, out, jobs = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3])
plan = load_plan(cfg)
arrivals = []
def echo(line):
    if line.startswith("["):
        arrivals.append(time.perf_counter())
t0 = time.perf_counter()
summary = run_sweep(plan, out, n_jobs=jobs, command="bench", echo=echo)
wall = time.perf_counter() - t0
rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
steady = (len(arrivals) - 1) / (arrivals[-1] - arrivals[0]) if len(arrivals) > 2 else 0.0
print(json.dumps({"wall_s": wall, "rss_mb": rss_mb, "runs": summary.n_runs,
                  "failed": len(summary.failed), "bytes": out.stat().st_size,
                  "steady_runs_per_s": steady}))
"""


def sweep(tmp: Path, name: str, runs: int, duration: float, fs: float, jobs: int) -> dict:
    cfg = tmp / f"{name}.yaml"
    cfg.write_text(CONFIG.format(name="bench", runs=runs, duration=duration, fs=fs, seed=1))
    out = tmp / f"{name}.h5"
    proc = subprocess.run(
        [sys.executable, "-c", CHILD, str(cfg), str(out), str(jobs)],
        capture_output=True,
        text=True,
        check=True,
    )
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    out.unlink()
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=200, help="runs of the RSS sweep")
    ap.add_argument("--duration", type=float, default=1.0, help="seconds per run")
    ap.add_argument("--fs", type=float, default=100_000.0, help="sample rate, Hz")
    ap.add_argument("--jobs", type=int, default=2, help="workers of the RSS sweep")
    ap.add_argument(
        "--throughput-runs", type=int, default=60, help="runs of each throughput sweep (0: skip)"
    )
    ap.add_argument("--skip-rss", action="store_true", help="only the throughput part")
    ap.add_argument("--tmp", default=None, help="directory for the outputs")
    args = ap.parse_args()

    machine = (
        f"{platform.machine()} {os.cpu_count()} cpu(s) {platform.processor() or ''}"
        f" python {platform.python_version()}"
    ).strip()
    print(f"machine: {machine}", flush=True)
    with tempfile.TemporaryDirectory(dir=args.tmp) as d:
        tmp = Path(d)
        # warm the numba cache so that neither measurement pays the compilation
        sweep(tmp, "warm", 1, 0.01, args.fs, 1)
        parts = []
        if not args.skip_rss:
            t0 = time.perf_counter()
            r = sweep(tmp, "rss", args.runs, args.duration, args.fs, args.jobs)
            print(
                f"rss sweep: {r['runs']} runs x {args.duration:g} s at {args.fs:g} Hz on"
                f" {args.jobs} workers: {time.perf_counter() - t0:.1f} s,"
                f" {r['bytes'] / 1e6:.0f} MB file, parent peak RSS {r['rss_mb']:.0f} MB",
                flush=True,
            )
            parts.append(
                f"peak_rss_mb={r['rss_mb']:.0f} (runs={args.runs},"
                f" duration_s={args.duration:g}, fs={args.fs:g}, jobs={args.jobs},"
                f" target<300)"
            )
        if args.throughput_runs:
            n = args.throughput_runs
            one = sweep(tmp, "j1", n, args.duration, args.fs, 1)
            print(f"1 worker: {n} runs in {one['wall_s']:.1f} s", flush=True)
            two = sweep(tmp, "j2", n, args.duration, args.fs, 2)
            print(f"2 workers: {n} runs in {two['wall_s']:.1f} s", flush=True)
            ratio = one["wall_s"] / two["wall_s"]
            steady = two["steady_runs_per_s"] / max(one["steady_runs_per_s"], 1e-12)
            parts.append(
                f"throughput_1w={n / one['wall_s']:.3f} runs/s"
                f" throughput_2w={n / two['wall_s']:.3f} runs/s ratio={ratio:.2f}"
                f" steady_state_ratio={steady:.2f} (runs={n}, target>=1.8)"
            )
    print("RESULT " + " ".join(parts) + f" machine='{machine}'")


if __name__ == "__main__":
    main()
