"""Instruction profiles of the compiled kernel on its machine code (scripts/bench_annotate.py).

numba's compiled functions carry no symbols valgrind can read, so callgrind names them
``0x...``. This script, imported in the valgrind process of ``scripts/bench_lanes.py
--callgrind ... --disassemble DIR``, keeps the object code numba loads from its cache
(``keep_object_code``, before the kernel is loaded) and writes the disassembly of every
compiled library at the addresses it runs at (``disassemble``); run afterwards, it reads
the dumps of ``valgrind --tool=callgrind --dump-instr=yes`` and prints

- per function (named from the disassembly), the instructions per simulated second: the
  difference between the longest and the shortest record of a case over their difference
  in simulated time, so the fixed costs cancel, as ``bench_lanes.py --summarise`` does;
- with ``--function NAME``, that function's machine code with each instruction's count
  per ``--per`` events (e.g. the evaluations per simulated second), into ``--out``.

    valgrind --tool=callgrind --instr-atstart=no --dump-instr=yes \\
        --callgrind-out-file=cg.out python scripts/bench_lanes.py \\
        --callgrind 0.01,0.05 --lanes 12 --cases 12k --disassemble asm
    python scripts/bench_annotate.py cg.out asm --case 12k
    python scripts/bench_annotate.py cg.out asm --case 12k --function rhs_ref \\
        --per 508375 --out rhs_ref.txt

Needs ``nm`` and ``objdump`` (binutils). Cached functions only: a function compiled in the
profiled process is not disassembled (warm the cache natively first).
"""

from __future__ import annotations

import argparse
import collections
import glob
import re
import subprocess
import sys
from pathlib import Path

_OBJECTS: list[bytes] = []


def keep_object_code() -> None:
    """Keep a copy of every object code numba loads from its cache from now on (numba
    hands it to LLVM and drops it). Call before the functions to profile are loaded."""
    from numba.core.registry import cpu_target

    engine = cpu_target.target_context.codegen()._engine._ee  # llvmlite's ExecutionEngine
    original = engine._object_cache_getbuffer
    if getattr(original, "_keeps_objects", False):
        return

    def getbuffer(ll_module):
        buffer = original(ll_module)
        if buffer:
            _OBJECTS.append(bytes(buffer))
        return buffer

    getbuffer._keeps_objects = True
    engine._object_cache_getbuffer = getbuffer


def _compiled_overloads():
    from numba.core.registry import CPUDispatcher

    for name, module in list(sys.modules.items()):
        if not name.startswith("bearing_cli") or module is None:
            continue
        for attr, obj in vars(module).items():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == name:
                for i, cres in enumerate(obj.overloads.values()):
                    yield f"{name}.{attr}[{i}]", cres


def disassemble(out_dir: str | Path) -> None:
    """``out_dir/<function>.s``: the disassembly of the library of each compiled function
    called from Python, at its run-time addresses (the library's object code is placed as
    one block, so one offset moves all its functions)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tables = []
    for k, buffer in enumerate(_OBJECTS):
        path = out / f"object{k}.o"
        path.write_bytes(buffer)
        symbols = subprocess.run(["nm", path], capture_output=True, text=True, check=True)
        tables.append((path, symbols.stdout))
    for name, cres in _compiled_overloads():
        symbol = cres.fndesc.llvm_func_name
        entry = cres.library.get_pointer_to_function(symbol)
        for path, symbols in tables:
            found = [ln.split() for ln in symbols.splitlines() if ln.endswith(" " + symbol)]
            if found and found[0][1] in "TtWw":
                base = entry - int(found[0][0], 16)
                asm = subprocess.run(
                    ["objdump", "-d", "--no-show-raw-insn", f"--adjust-vma={base:#x}", path],
                    capture_output=True,
                    text=True,
                    check=True,
                )
                (out / f"{name}.s").write_text(asm.stdout)
                print(f"disassembled {name} at 0x{entry:x}", flush=True)
                break


def parse_dump(path: str) -> dict[str, dict[int, int]]:
    """Self cost (``Ir``) per function and instruction address of a ``--dump-instr=yes``
    dump (call lines, which carry the callee's inclusive cost, are left out)."""
    names: dict[str, str] = {}
    costs: dict[str, dict[int, int]] = collections.defaultdict(lambda: collections.defaultdict(int))
    fn, positions, last, after_call = "", ["line"], [0], False
    with open(path, errors="replace") as f:
        for line in f:
            head = line[:1]
            if head.isdigit() or head in "+-*":
                parts = line.split()
                for k, p in enumerate(parts[: len(positions)]):
                    if p != "*":
                        last[k] = last[k] + int(p, 0) if p[0] in "+-" else int(p, 0)
                if after_call:
                    after_call = False
                elif len(parts) > len(positions):
                    costs[fn][last[0]] += int(parts[len(positions)])
            elif line.startswith("positions:"):
                positions = line.split()[1:]
                last = [0] * len(positions)
            elif line.startswith(("fn=", "cfn=")):
                # a name is given once, with its number, in whichever line comes first
                key, _, value = line.rstrip("\n").partition("=")
                m = re.match(r"\((\d+)\)(?: (.*))?", value)
                if m and m.group(2):
                    names[m.group(1)] = m.group(2)
                if key == "fn":
                    fn = names.get(m.group(1), value) if m else value.strip()
            elif line.startswith("calls="):
                after_call = True
    return costs


def function_names(asm_dir: str) -> dict[int, str]:
    """Entry address -> readable name of every function in the disassembly."""
    found = {}
    for path in glob.glob(f"{asm_dir}/*.s"):
        for line in open(path):
            m = re.match(r"^([0-9a-f]+) <(.+)>:$", line)
            if m:
                found[int(m.group(1), 16)] = _readable(m.group(2))
    return found


def _readable(symbol: str) -> str:
    """``bearing_cli.kernel.rhs.rhs_ref`` from numba's mangled name (``cpython.`` in front
    for a wrapper)."""
    rest = symbol.removeprefix("cfunc.")
    if not rest.startswith("_ZN"):
        return symbol[:60]
    rest, parts = rest[3:], []
    while rest[:1].isdigit():
        digits = re.match(r"\d+", rest).group(0)
        n = int(digits)
        parts.append(rest[len(digits) : len(digits) + n])
        rest = rest[len(digits) + n :]
    return ".".join(parts)


def _dumps(prefix: str, case: str, lanes: int | None) -> dict[float, str]:
    """The dumps of ``case`` (with ``lanes`` lanes, needed when there are several), by
    simulated time."""
    found: dict[int, dict[float, str]] = collections.defaultdict(dict)
    for path in glob.glob(f"{glob.escape(prefix)}.*"):
        head = Path(path).read_text(errors="replace")[:4000]
        m = re.search(r"^desc: Trigger: dump (\S+) lanes=(\d+) simulated=(\S+)", head, re.M)
        if m and m.group(1) == case:
            found[int(m.group(2))][float(m.group(3))] = path
    if lanes is None and len(found) > 1:
        raise SystemExit(f"{prefix}: case {case!r} has lanes {sorted(found)}: give --lanes")
    runs = found.get(lanes, {}) if lanes is not None else next(iter(found.values()), {})
    if len(runs) < 2:
        raise SystemExit(f"{prefix}: fewer than two dumps of case {case!r}")
    return runs


def per_simulated_second(prefix: str, case: str, lanes: int | None = None) -> dict[int, float]:
    """Instructions per simulated second at each address (all functions)."""
    dumps = _dumps(prefix, case, lanes)
    lo, hi = min(dumps), max(dumps)
    by_span = []
    for span in (lo, hi):
        merged: dict[int, int] = collections.defaultdict(int)
        for addresses in parse_dump(dumps[span]).values():
            for address, n in addresses.items():
                merged[address] += n
        by_span.append(merged)
    return {a: (by_span[1][a] - by_span[0].get(a, 0)) / (hi - lo) for a in by_span[1]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("prefix", help="callgrind output prefix (the dumps are <prefix>.<n>)")
    ap.add_argument("asm_dir", help="the --disassemble directory of the same process")
    ap.add_argument("--case", required=True)
    ap.add_argument("--lanes", type=int, default=None, help="when the dumps have several")
    ap.add_argument("--function", help="annotate this function (a part of its name)")
    ap.add_argument("--per", type=float, default=1.0, help="events per simulated second")
    ap.add_argument("--out", default="annotated.txt")
    args = ap.parse_args()
    counts = per_simulated_second(args.prefix, args.case, args.lanes)
    names = function_names(args.asm_dir)
    entries = sorted(names)
    listings = {}
    for path in glob.glob(f"{args.asm_dir}/*.s"):
        current = None
        for line in open(path):
            m = re.match(r"^([0-9a-f]+) <.+>:$", line)
            if m:
                current = int(m.group(1), 16)
                listings.setdefault(current, [])
            elif current is not None and re.match(r"^\s*[0-9a-f]+:", line):
                listings[current].append(line.rstrip())
    totals: dict[str, float] = collections.defaultdict(float)
    owner = {}
    for entry in entries:
        for line in listings.get(entry, []):
            owner[int(line.split(":")[0], 16)] = entry
    for address, n in counts.items():
        entry = owner.get(address)
        totals[names[entry] if entry is not None else "(not disassembled)"] += n
    total = sum(totals.values())
    print(f"{args.case}: {total / 1e9:.4f} G instructions per simulated second")
    for name, n in sorted(totals.items(), key=lambda kv: -kv[1])[:20]:
        print(f"  {n / 1e6:10.2f} M  {100 * n / total:5.1f} %  {name}")
    if args.function:
        candidates = [e for e in entries if args.function in names[e]]
        if not candidates:
            raise SystemExit(f"no function named like {args.function!r}")
        busiest = max(
            candidates,
            key=lambda e: sum(counts.get(int(ln.split(":")[0], 16), 0) for ln in listings[e]),
        )
        with open(args.out, "w") as f:
            for line in listings[busiest]:
                n = counts.get(int(line.split(":")[0], 16), 0.0) / args.per
                f.write(f"{n:9.2f} {line}\n")
        print(f"annotated {names[busiest]} at 0x{busiest:x} into {args.out}")


if __name__ == "__main__":
    main()
