"""Variants of the same runs side by side in one process: the part the A/B benchmarks
share (``scripts/bench_refresh.py``: the damping blocks' refresh interval;
``scripts/bench_lanes.py``: the kernel's work lanes).

A benchmark gives ``run(scenario, option)`` (one run with one variant in force) and its
cases' scenarios; ``time_variants`` times every case with every option, interleaved,
fastest of ``repeat`` (wall and CPU), and ``callgrind_dumps`` runs each once per record
length with valgrind's instrumentation on around that run alone (``callgrind_control``
on the process's own pid), one profile per run.
"""

from __future__ import annotations

import os
import subprocess
import time

import numpy as np


def shortened(sc, duration: float = 0.002):
    """``sc`` recording ``duration`` s (a warm-up run: compilation and caches)."""
    sc = sc.model_copy(deep=True)
    sc.simulation.duration_s = duration
    return sc


def same_records(a, b) -> bool:
    """Whether two results hold the same channels, bit for bit."""
    return a.signals.keys() == b.signals.keys() and all(
        np.array_equal(x, b.signals[ch]) for ch, x in a.signals.items()
    )


def warm_up(scenarios: dict, run, option) -> None:
    """Compile and warm the caches outside the measurement: each case, briefly."""
    for sc in scenarios.values():
        run(shortened(sc), option)


def time_variants(scenarios: dict, options: list, run, repeat: int):
    """Every case (``scenarios``' keys) with every option, interleaved ``repeat`` times
    after a warm-up with the first option: ``(results, wall, cpu)``, each keyed by
    ``(case, option)``, the times the fastest (s)."""
    variants = [(k, o) for k in scenarios for o in options]
    warm_up(scenarios, run, options[0])
    wall = dict.fromkeys(variants, np.inf)
    cpu = dict.fromkeys(variants, np.inf)
    results = {}
    for _ in range(repeat):
        for key, option in variants:
            t0, c0 = time.perf_counter(), time.process_time()
            results[(key, option)] = run(scenarios[key], option)
            wall[(key, option)] = min(wall[(key, option)], time.perf_counter() - t0)
            cpu[(key, option)] = min(cpu[(key, option)], time.process_time() - c0)
    return results, wall, cpu


def callgrind_control(*args: str) -> None:
    subprocess.run(["callgrind_control", *args, str(os.getpid())], check=True, capture_output=True)


def callgrind_dumps(scenarios: dict, options: list, durations, run, label, dump_name) -> None:
    """Each case with each option and each record length of ``durations``, instrumented
    alone and dumped to its own profile (numbered in the order printed; the scenarios are
    assumed warm). ``label(option)`` names the option in the printed line,
    ``dump_name(case, option, recorded_s, simulated_s)`` the profile."""
    n = 0
    for option in options:
        for key, scenario in scenarios.items():
            for duration in durations:
                sc = shortened(scenario, duration)
                callgrind_control("-i", "on")
                r = run(sc, option)
                callgrind_control("-i", "off")
                span = duration + sc.simulation.warmup_s
                callgrind_control(f"--dump={dump_name(key, option, duration, span)}")
                n += 1
                d = r.diagnostics
                print(
                    f"dump {n}: {key} {label(option)}: {span:g} s simulated,"
                    f" {d.accepted_steps} steps, {d.rejected_steps} rejected,"
                    f" {d.rhs_evaluations} rhs",
                    flush=True,
                )
