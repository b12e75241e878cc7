"""ark436l2sa with the balls' damping blocks refreshed every K steps (scripts/bench_refresh.py).

``bearing_cli/imex.py`` assembles each ball's damping block ``G = M^-1 C`` at the start,
after a rejected step and every ``K`` accepted steps (``Workspace.refresh_every``; the
split ``f_E + f_I = f`` is exact for any ``G``, only its stability margin changes). This
runs the cases where ``ark436l2sa`` is the CWRU config's method, with each ``K`` of
``--every`` in one process, round-robin ``--repeat`` times, and keeps each variant's
fastest wall and CPU time (``time.process_time``):

- ``12k``, ``12k_defect``: scripts/bench.py's CWRU cases (``cwru_scenario``: the 12 kHz
  healthy and 0.007 in outer-race runs of configs/cwru_6205_1797rpm.yaml's sweep);
- ``12k_rig``: scripts/bench_methods.py's calibrated rig with its housing, noise off.

It prints per case and ``K`` the accepted and rejected steps and kernel evaluations
(deterministic), the times and their ratios to the first ``K``, and whether the record
equals the first ``K``'s bit for bit. The last line is

    RESULT wall_<case>_k<K>=<s> ... (one key per case and K)

``--callgrind 0.01,0.05`` instead runs every case and ``K`` once for each of those record
lengths after a short warm-up (compilation and caches), switching valgrind's
instrumentation on only around each run and dumping its profile (``callgrind_control -i
on|off``, ``--dump`` on its own pid; valgrind's start-up takes minutes here, so all in one
process):

    valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file=cg.out \\
        python scripts/bench_refresh.py --callgrind 0.01,0.05 --cases 12k --every 1,8

``cg.out.<n>``'s ``totals:`` is run ``n``'s instructions; the difference of two lengths
over their difference in simulated time is the instructions per simulated second with
the fixed costs (``build_model``, decimation) cancelled.

    nice python scripts/bench_refresh.py [--duration 1.0] [--repeat 3] [--every 1,2,4,8,16]
        [--cases 12k,12k_defect,12k_rig] [--save records.npz]
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import sys
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import numpy as np  # noqa: E402
from bench import CWRU_CASES, cwru_scenario  # noqa: E402
from bench_methods import scenario as bench_methods_scenario  # noqa: E402
from variants import (  # noqa: E402
    callgrind_dumps,
    same_records,
    time_variants,
    warm_up,
)

from bearing_cli import imex  # noqa: E402
from bearing_cli.simulation import simulate  # noqa: E402

CWRU_NAMES = dict(zip(("12k", "12k_defect"), CWRU_CASES.values(), strict=True))


def case_scenario(key: str, duration: float):
    """Case ``key`` recording ``duration`` s with ark436l2sa."""
    if key in CWRU_NAMES:
        return cwru_scenario(CWRU_NAMES[key], duration, imex.NAME)
    return bench_methods_scenario(key, imex.NAME, duration)


def run(sc, every: int):
    """``simulate(sc)`` with ``G`` refreshed every ``every`` accepted steps."""
    original = imex.new_workspace
    imex.new_workspace = functools.partial(original, refresh_every=every)
    try:
        return simulate(sc)
    finally:
        imex.new_workspace = original


def bench(keys, everies, duration: float, repeat: int, save: str | None) -> None:
    scenarios = {k: case_scenario(k, duration) for k in keys}
    results, wall, cpu = time_variants(scenarios, everies, run, repeat)
    out = []
    print(
        f"{'case':11s} {'K':>3s} {'steps':>7s} {'rejected':>8s} {'rhs':>8s}"
        f" {'wall s':>7s} {'cpu s':>7s} {'wall/K1':>7s} {'cpu/K1':>7s}  record"
    )
    for key in keys:
        first = (key, everies[0])
        for every in everies:
            v = (key, every)
            d = results[v].diagnostics
            same = same_records(results[v], results[first])
            print(
                f"{key:11s} {every:3d} {d.accepted_steps:7d} {d.rejected_steps:8d}"
                f" {d.rhs_evaluations:8d} {wall[v]:7.3f} {cpu[v]:7.3f}"
                f" {wall[v] / wall[first]:7.3f} {cpu[v] / cpu[first]:7.3f}"
                f"  {'identical' if same else 'differs'} to K={everies[0]}",
                flush=True,
            )
            out.append(f"wall_{key}_k{every}={wall[v]:.3f}")
    if save:
        np.savez(
            save,
            **{
                f"{key}_k{every}_{ch}": x
                for (key, every), r in results.items()
                for ch, x in r.signals.items()
            },
        )
    print("RESULT " + " ".join(out))


def callgrind(keys, everies, durations) -> None:
    """Each case of ``keys`` with each ``K`` of ``everies`` and each record length of
    ``durations``, instrumented alone and dumped to its own profile (numbered in the
    order printed)."""
    scenarios = {k: case_scenario(k, 0.01) for k in keys}
    warm_up(scenarios, run, everies[0])
    callgrind_dumps(
        scenarios,
        everies,
        durations,
        run,
        label=lambda every: f"K={every}",
        dump_name=lambda key, every, duration, _: f"{key}_k{every}_d{duration:g}",
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0, help="record length, s")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--every", default="1,2,4,8,16", help="comma-separated K")
    ap.add_argument("--cases", default="12k,12k_defect,12k_rig")
    ap.add_argument("--save", default=None, help="npz of every record")
    ap.add_argument(
        "--callgrind",
        default=None,
        help="comma-separated record lengths (s): instrumented runs under valgrind instead",
    )
    args = ap.parse_args()
    keys = [k for k in args.cases.split(",") if k]
    everies = [int(e) for e in args.every.split(",") if e]
    if args.callgrind is not None:
        callgrind(keys, everies, [float(d) for d in args.callgrind.split(",")])
        return
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cpus;")
    print(f"record {args.duration:g} s, fastest of {args.repeat}, round-robin")
    bench(keys, everies, args.duration, args.repeat, args.save)


if __name__ == "__main__":
    main()
