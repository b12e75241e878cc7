"""Benchmark of ``bearing sweep --backend dask``: a local Dask cluster of 2 workers against
the local joblib backend on the same machine, and the client's memory over a long sweep.

    python scripts/bench_dask.py                                  # the issue's figures
    python scripts/bench_dask.py --runs 8 --rounds 2 --memory-runs 100   # quicker

1. Throughput: the same sweep (``--runs`` runs of ``--duration`` s at ``--fs`` Hz, the
   paper's 6003 at 530 Hz with unbalance and sensor noise) through ``LocalBackend(2)``
   (joblib's loky processes) and ``DaskBackend.start_local(2)`` (a ``LocalCluster`` of 2
   single-threaded worker processes on 127.0.0.1), each into a fresh output. Both backends
   are started and warmed up first (every worker has loaded the compiled kernel), so the
   figures are the sweep itself: simulation, transfer of the results, parts and
   assembly. The cases alternate (local, dask, dask, local, ...) over ``--rounds`` rounds
   because the machine is shared: the ratio is the median of the per-round ratios.
   Target: dask >= 0.9 x local.
2. Memory: ``--memory-runs`` short runs (5 ms at 20 kHz) through the Dask backend; the
   client's resident size (psutil) is printed every tenth of the sweep. Flat means the
   client holds a bounded number of results (``dask_backend.IN_FLIGHT_PER_THREAD`` per
   worker thread), not the sweep.

3. Writer: the one writer's cost per run, for the 10^6-run estimate of docs/cluster.md:
   one run of ``--writer-duration`` s at ``--fs`` Hz is simulated once, then written
   ``--writer-runs`` times as a part (gzip, fsync, rename) and sealed into shards of 10
   (copied chunk for chunk), as ``bearing sweep --shard-size`` does.

The last line is ``RESULT ...`` (JSON).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml
from bench_sweep import CONFIG  # the same scenario as the joblib sweep's benchmark

from bearing_cli.backends import LocalBackend
from bearing_cli.dask_backend import DaskBackend
from bearing_cli.runner import run_sweep
from bearing_cli.sweep import expand


def plan_of(runs: int, duration: float, fs: float, seed: int):
    text = CONFIG.format(name="bench dask", runs=runs, duration=duration, fs=fs, seed=seed)
    return expand(yaml.safe_load(text), text, f"bench-{seed}.yaml")


def timed_sweep(plan, out: Path, backend) -> dict:
    """Wall time of one sweep, and between its first and its last result."""
    arrivals: list[float] = []

    def echo(_line: str) -> None:
        arrivals.append(time.perf_counter())

    started = time.perf_counter()
    summary = run_sweep(plan, out, backend=backend, echo=echo)
    wall = time.perf_counter() - started
    assert summary.exit_code == 0 and summary.computed == len(plan.runs), summary.failed
    steady = arrivals[-1] - arrivals[2] if len(arrivals) > 3 else float("nan")
    return {"wall_s": wall, "runs_per_s": len(plan.runs) / wall, "steady_s": steady}


def throughput(args, tmp: Path) -> dict:
    backends = {"local": LocalBackend(2), "dask": DaskBackend.start_local(2)}
    try:
        for name, backend in backends.items():  # warm-up: workers started, kernel loaded
            warm = plan_of(4, args.duration, args.fs, seed=99)
            timed_sweep(warm, tmp / f"warm-{name}.h5", backend)
        results: dict[str, list[dict]] = {"local": [], "dask": []}
        for k in range(args.rounds):
            order = ["local", "dask"] if k % 2 == 0 else ["dask", "local"]
            for name in order:
                plan = plan_of(args.runs, args.duration, args.fs, seed=k + 1)
                r = timed_sweep(plan, tmp / f"{name}-{k}.h5", backends[name])
                results[name].append(r)
                print(
                    f"round {k + 1} {name:5s}: {args.runs} runs in {r['wall_s']:.2f} s ="
                    f" {r['runs_per_s']:.3f} runs/s",
                    flush=True,
                )
    finally:
        for backend in backends.values():
            backend.close()
    ratios = [
        d["runs_per_s"] / lo["runs_per_s"]
        for d, lo in zip(results["dask"], results["local"], strict=True)
    ]
    simulated = args.runs * (args.duration + 0.01)
    local = statistics.median(r["runs_per_s"] for r in results["local"])
    dask = statistics.median(r["runs_per_s"] for r in results["dask"])
    return {
        "local_runs_per_s": local,
        "dask_runs_per_s": dask,
        "ratio_median": statistics.median(ratios),
        "ratios": ratios,
        "wall_per_simulated_s_per_core": 2
        * statistics.median(r["wall_s"] for r in results["dask"])
        / simulated,
    }


def memory(args, tmp: Path) -> dict:
    import psutil

    process = psutil.Process()
    plan = plan_of(args.memory_runs, 0.005, 20_000.0, seed=7)
    every = max(1, args.memory_runs // 10)
    samples: list[tuple[int, float]] = []

    def echo(line: str) -> None:
        if line.startswith("["):
            done = int(line[1:].split("/")[0])
            if done % every == 0:
                samples.append((done, process.memory_info().rss / 2**20))

    backend = DaskBackend.start_local(2)
    try:
        started = time.perf_counter()
        summary = run_sweep(plan, tmp / "memory.h5", backend=backend, echo=echo)
        wall = time.perf_counter() - started
    finally:
        backend.close()
    assert summary.exit_code == 0 and summary.computed == args.memory_runs
    after = process.memory_info().rss / 2**20
    for done, rss in samples:
        print(f"memory: client RSS after {done:4d} runs: {rss:7.1f} MB", flush=True)
    print(f"memory: client RSS after the assembly: {after:7.1f} MB ({wall:.1f} s)", flush=True)
    first = samples[0][1]
    return {
        "memory_runs": args.memory_runs,
        "rss_mb": {str(d): round(r, 1) for d, r in samples},
        "rss_after_assembly_mb": round(after, 1),
        "growth_first_to_last_mb": round(samples[-1][1] - first, 1),
    }


def writer(args, tmp: Path) -> dict:
    from bearing_cli.dataset import record_from_result
    from bearing_cli.dataset.shards import ShardedOutput
    from bearing_cli.runner import simulate_run

    plan = plan_of(args.writer_runs, args.writer_duration, args.fs, seed=5)
    run = plan.runs[0]
    outcome = simulate_run(run.run_id, run.resolved)
    assert outcome.status == "done", outcome.error
    record = record_from_result(run, outcome.result, outcome.wall_time_s)
    samples = outcome.result.signals
    output = ShardedOutput(tmp / "writer.h5", shard_size=10)
    started = time.perf_counter()
    for k in range(args.writer_runs):
        output.add(dataclasses.replace(record, recording_id=f"{k:016x}"), samples)
    wall = time.perf_counter() - started
    part_bytes = sum(p.stat().st_size for p in tmp.glob("writer-*.h5")) / args.writer_runs
    raw = sum(np.asarray(x).nbytes for x in samples.values())
    per_run = wall / args.writer_runs
    print(
        f"writer: {args.writer_runs} runs of {args.writer_duration:g} s at {args.fs:g} Hz"
        f" ({len(samples)} channels, {raw / 1e6:.2f} MB float64, {part_bytes / 1e6:.2f} MB"
        f" stored): {per_run * 1e3:.0f} ms per run (part + shard) = {1 / per_run:.1f} runs/s;"
        f" simulating it took {outcome.wall_time_s:.2f} s on one core",
        flush=True,
    )
    return {
        "writer_s_per_run": per_run,
        "stored_mb_per_run": part_bytes / 1e6,
        "raw_mb_per_run": raw / 1e6,
        "simulate_s_per_run": outcome.wall_time_s,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=16)
    parser.add_argument("--duration", type=float, default=0.1)
    parser.add_argument("--fs", type=float, default=100_000.0)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--memory-runs", type=int, default=500)
    parser.add_argument("--writer-runs", type=int, default=20)
    parser.add_argument("--writer-duration", type=float, default=1.0)
    args = parser.parse_args()
    print(
        f"machine: {platform.node()} ({os.cpu_count()} CPUs, {platform.platform()}),"
        f" python {platform.python_version()}; shared with other users: timings are noisy",
        flush=True,
    )
    with tempfile.TemporaryDirectory(prefix="bench-dask-") as tmp:
        result = throughput(args, Path(tmp))
        print(
            f"throughput: local joblib {result['local_runs_per_s']:.3f} runs/s, dask"
            f" LocalCluster {result['dask_runs_per_s']:.3f} runs/s; dask/local"
            f" {result['ratio_median']:.2f} (median of "
            + ", ".join(f"{r:.2f}" for r in result["ratios"])
            + f"; target >= 0.9); {result['wall_per_simulated_s_per_core']:.2f} s of wall per"
            " simulated second per worker core",
            flush=True,
        )
        result.update(memory(args, Path(tmp)))
        result.update(writer(args, Path(tmp)))
    result.update({"runs": args.runs, "duration_s": args.duration, "fs_hz": args.fs})
    print("RESULT " + json.dumps(result, sort_keys=True))


if __name__ == "__main__":
    sys.exit(main())
