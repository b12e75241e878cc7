"""The kernel's work lanes and the step's arithmetic, by instructions (scripts/bench_lanes.py).

``rhs`` evaluates the balls in the columns of its ``work`` array, padded to
``layout.work_lanes`` (the padding lanes hold a ball far outside the bearing, so they
carry no force). This runs each case with each lane count of ``--lanes`` in one process
(the compiled code is the same: the loops run to ``work.shape[1]``), checks that the
records are bit-identical to the first count's, and times them round-robin ``--repeat``
times, keeping each variant's fastest wall and CPU time:

- ``12k``, ``12k_defect``: scripts/bench.py's CWRU cases (the 12 kHz healthy and 0.007 in
  outer-race runs of configs/cwru_6205_1797rpm.yaml's sweep: ark436l2sa, rtol 1e-4,
  averaged accelerations);
- ``paper``: scripts/bench.py's paper case (configs/paper_6003_healthy.yaml: 100 kHz,
  dopri5, averaged accelerations since session 15, sampled before);
- ``paper_defect``: its 1 mm outer-race local defect (configs/paper_local_defect.yaml).

The last line is ``RESULT wall_<case>_l<lanes>=<s> ...``. On a shared machine wall time is
noise; ``--callgrind 0.01,0.05`` instead runs every case and lane count once for each of
those record lengths after a warm-up (compilation and caches), with valgrind's
instrumentation switched on only around each run and a profile dumped after it
(``callgrind_control``, on its own pid; valgrind's start-up takes minutes, so all in one
process):

    valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file=cg.out \\
        python scripts/bench_lanes.py --callgrind 0.01,0.05 --lanes 16,12

and then ``python scripts/bench_lanes.py --summarise cg.out`` prints, per case and lane
count, the instructions per simulated second: the difference of the two record lengths'
counts over their difference in simulated time, so the fixed costs (``build_model``,
decimation) cancel. Run under another version of the package (``PYTHONPATH``), the same
counts compare two versions of the integrator. ``--symbols`` prints the entry addresses
of the compiled functions, to name the ``0x...`` functions of ``callgrind_annotate``
(numba's code has no symbols valgrind can read); the callgrind run prints them too, and
with ``--disassemble DIR`` writes their machine code for ``scripts/bench_annotate.py``,
which splits the dumps of ``--dump-instr=yes`` by function and instruction.

    nice python scripts/bench_lanes.py [--duration 1.0] [--repeat 3] [--lanes 16,12,10]
        [--cases 12k,12k_defect,paper]
"""

from __future__ import annotations

import argparse
import contextlib
import glob
import importlib
import os
import platform
import re
import sys
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_annotate  # noqa: E402
from bench import CWRU_CASES, PAPER_CASES, cwru_scenario, paper_scenario  # noqa: E402
from variants import (  # noqa: E402
    callgrind_dumps,
    same_records,
    shortened,
    time_variants,
    warm_up,
)

from bearing_cli.simulation import simulate  # noqa: E402

# the module, not the function ``bearing_cli.kernel.rhs`` the package exports
rhs_module = importlib.import_module("bearing_cli.kernel.rhs")

CWRU_NAMES = dict(zip(("12k", "12k_defect"), CWRU_CASES.values(), strict=True))


def case_scenario(key: str, duration: float):
    """Case ``key`` recording ``duration`` s with its config's method."""
    if key in CWRU_NAMES:
        return cwru_scenario(CWRU_NAMES[key], duration)
    if key == "paper":
        return paper_scenario(PAPER_CASES["healthy"], duration)
    if key == "paper_defect":
        return paper_scenario(PAPER_CASES["local defect (1 mm, outer race, 576 Hz)"], duration)
    raise SystemExit(f"--cases: unknown case {key!r} (12k, 12k_defect, paper, paper_defect)")


@contextlib.contextmanager
def lanes(n: int):
    """``rhs``'s work arrays with ``n`` columns (at least the balls) while inside."""
    original = rhs_module.work_lanes

    def work_lanes(n_balls: int) -> int:
        if n < n_balls:
            raise ValueError(f"{n} lanes for {n_balls} balls")
        return n

    rhs_module.work_lanes = work_lanes
    try:
        yield
    finally:
        rhs_module.work_lanes = original


def run(sc, n_lanes: int):
    with lanes(n_lanes):
        return simulate(sc)


def bench(keys, lane_counts, duration: float, repeat: int) -> None:
    scenarios = {k: case_scenario(k, duration) for k in keys}
    results, wall, cpu = time_variants(scenarios, lane_counts, run, repeat)
    out = []
    first = lane_counts[0]
    print(
        f"{'case':11s} {'lanes':>5s} {'steps':>7s} {'rejected':>8s} {'rhs':>8s}"
        f" {'wall s':>7s} {'cpu s':>7s} {'wall/' + str(first):>7s} {'cpu/' + str(first):>7s}"
        "  record"
    )
    for key in keys:
        for n in lane_counts:
            v, ref = (key, n), (key, first)
            d = results[v].diagnostics
            same = same_records(results[v], results[ref])
            print(
                f"{key:11s} {n:5d} {d.accepted_steps:7d} {d.rejected_steps:8d}"
                f" {d.rhs_evaluations:8d} {wall[v]:7.3f} {cpu[v]:7.3f}"
                f" {wall[v] / wall[ref]:7.3f} {cpu[v] / cpu[ref]:7.3f}"
                f"  {'identical' if same else 'DIFFERS'} to {first} lanes",
                flush=True,
            )
            out.append(f"wall_{key}_l{n}={wall[v]:.3f}")
    print("RESULT " + " ".join(out))


def compiled_entry_points() -> dict[str, int]:
    """Entry address of every compiled overload of the package's dispatchers loaded so far
    (what callgrind names ``0x...``)."""
    from numba.core.registry import CPUDispatcher

    found = {}
    for name, module in list(sys.modules.items()):
        if not name.startswith("bearing_cli") or module is None:
            continue
        for attr, obj in vars(module).items():
            if not isinstance(obj, CPUDispatcher) or obj.__module__ != name:
                continue
            for i, cres in enumerate(obj.overloads.values()):
                address = cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name)
                if address:
                    found[f"{name}.{attr}[{i}]"] = address
    return found


def print_symbols() -> None:
    for name, address in sorted(compiled_entry_points().items(), key=lambda kv: kv[1]):
        print(f"symbol 0x{address:016x} {name}")


def callgrind(keys, lane_counts, durations, disassemble_to=None) -> None:
    """Each case of ``keys`` with each lane count and each record length of
    ``durations``, instrumented alone and dumped to its own profile (numbered in the
    order printed); with ``disassemble_to``, the machine code of the compiled functions
    at their addresses in this process goes there (``scripts/bench_annotate.py``)."""
    if disassemble_to is not None:
        bench_annotate.keep_object_code()
    scenarios = {k: case_scenario(k, 0.01) for k in keys}
    warm_up(scenarios, run, lane_counts[0])
    print_symbols()
    if disassemble_to is not None:
        bench_annotate.disassemble(disassemble_to)
    # the integrators' entries go into each dump's name: summarise counts what they run
    entries = ",".join(
        f"0x{a:x}" for name, a in compiled_entry_points().items() if ".integrate[" in name
    )
    callgrind_dumps(
        scenarios,
        lane_counts,
        durations,
        run,
        label=lambda n: f"lanes={n}",
        dump_name=lambda key, n, _, span: (
            f"{key} lanes={n} simulated={span:g} integrators={entries}"
        ),
    )


# kcachegrind's cycle estimate: a branch miss or L1 miss ~10 cycles, a last-level miss ~100
CYCLE_WEIGHTS = {"Bcm": 10, "Bim": 10, "I1mr": 10, "D1mr": 10, "D1mw": 10}
CYCLE_WEIGHTS |= {"ILmr": 100, "DLmr": 100, "DLmw": 100}


def _with_estimate(counts: dict[str, int]) -> dict[str, int]:
    """``Ir`` and, with ``--cache-sim=yes --branch-sim=yes``, the cycle estimate ``CEst``."""
    costs = {"Ir": counts["Ir"]}
    if CYCLE_WEIGHTS.keys() <= counts.keys():
        costs["CEst"] = counts["Ir"] + sum(w * counts[e] for e, w in CYCLE_WEIGHTS.items())
    return costs


def _inclusive(text: str, events: list[str], entries: set[int]) -> dict[str, int]:
    """The events of the functions at ``entries`` and of everything they call: their own
    cost lines plus their call lines (which carry the callee's inclusive cost)."""
    n_positions = len(re.search(r"^positions: (.+)$", text, re.M).group(1).split())
    names: dict[str, str] = {}
    inside = False
    total = [0] * len(events)
    for line in text.splitlines():
        m = re.match(r"^(c?fn)=\((\d+)\)(?: (.*))?$", line)
        if m:
            if m.group(3):
                names[m.group(2)] = m.group(3)
            if m.group(1) == "fn":
                name = names.get(m.group(2), "").split("'")[0]
                inside = name.startswith("0x") and int(name, 16) in entries
            continue
        if inside and line[:1] and (line[0].isdigit() or line[0] in "+-*"):
            for i, v in enumerate(line.split()[n_positions:]):
                total[i] += int(v)
    return dict(zip(events, total, strict=False))


def _dump_costs(text: str) -> dict[str, dict[str, int]] | None:
    """Per dump: ``all`` (the whole run, with the model build and the recording's
    Python) and ``integrate`` (the compiled integrators and what they call, the same
    from one process to the next)."""
    events = re.search(r"^events: (.+)$", text, re.M)
    totals = re.search(r"^totals: (.+)$", text, re.M)
    entries = re.search(r"^desc: Trigger: dump .* integrators=(\S+)", text, re.M)
    if not (events and totals and entries):
        return None
    names = events.group(1).split()
    counts = dict(zip(names, map(int, totals.group(1).split()), strict=False))
    compiled = _inclusive(text, names, {int(a, 16) for a in entries.group(1).split(",")})
    return {"integrate": _with_estimate(compiled), "all": _with_estimate(counts)}


def summarise(prefixes: list[str]) -> None:
    """Instructions (and the cycle estimate) per simulated second of each case and lane
    count from the dumps ``<prefix>.<n>`` of ``callgrind``: the difference of its longest
    and shortest record over their difference in simulated time; with several prefixes
    (runs of two versions of the package), each against the first one's."""
    runs: dict[tuple[str, int, str], dict[float, dict]] = {}
    for prefix in prefixes:
        for path in glob.glob(f"{glob.escape(prefix)}.*"):
            text = Path(path).read_text(errors="replace")
            desc = re.search(r"^desc: Trigger: dump (\S+) lanes=(\d+) simulated=(\S+)", text, re.M)
            costs = _dump_costs(text)
            if desc and costs:
                key = (desc.group(1), int(desc.group(2)), prefix)
                runs.setdefault(key, {})[float(desc.group(3))] = costs
    base: dict[tuple, float] = {}
    order = {p: i for i, p in enumerate(prefixes)}
    for (key, n_lanes, prefix), by_span in sorted(
        runs.items(), key=lambda kv: (kv[0][0], order[kv[0][2]], -kv[0][1])
    ):
        if len(by_span) < 2:
            continue
        lo, hi = min(by_span), max(by_span)
        line = f"{key:11s} lanes {n_lanes:3d} {prefix}:"
        for part, costs in by_span[hi].items():
            for event, value in costs.items():
                per_s = (value - by_span[lo][part][event]) / (hi - lo)
                ref = base.setdefault((key, part, event), per_s)
                line += f" {part} {event} {per_s / 1e9:.4f} G/s ({100 * (per_s / ref - 1):+.2f} %)"
        print(line)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0, help="record length, s")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--lanes", default="16,12,10", help="comma-separated lane counts")
    ap.add_argument("--cases", default="12k,12k_defect,paper")
    ap.add_argument(
        "--callgrind",
        default=None,
        help="comma-separated record lengths (s): instrumented runs under valgrind instead",
    )
    ap.add_argument(
        "--summarise", nargs="+", default=None, help="callgrind output prefixes to summarise"
    )
    ap.add_argument("--symbols", action="store_true", help="print compiled entry addresses")
    ap.add_argument(
        "--disassemble",
        default=None,
        help="with --callgrind: write the compiled code's disassembly to this directory",
    )
    args = ap.parse_args()
    if args.summarise is not None:
        summarise(args.summarise)
        return
    keys = [k for k in args.cases.split(",") if k]
    lane_counts = [int(n) for n in args.lanes.split(",") if n]
    if args.symbols:
        for k in keys:
            run(shortened(case_scenario(k, 0.01)), lane_counts[0])
        print_symbols()
        return
    if args.callgrind is not None:
        durations = [float(d) for d in args.callgrind.split(",")]
        callgrind(keys, lane_counts, durations, args.disassemble)
        return
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cpus;")
    print(f"record {args.duration:g} s, fastest of {args.repeat}, round-robin")
    bench(keys, lane_counts, args.duration, args.repeat)


if __name__ == "__main__":
    main()
