"""Does this machine give the same numbers on every code path a worker may take?
(scripts/reproducibility.py)

The project promises that the same config and seed give the same numbers on any worker,
and Dask clusters are heterogeneous. The model is chaotic (an e-fold every ~0.3 ms), so a
single last bit that differs anywhere in the parameters, the start or the kernel gives
another realisation. What differs between machines is which code the shared libraries
pick at load time for the CPU they find. This script emulates the choices it can on one
machine, each in a subprocess:

* ``plain`` -- the reference, the environment as it is;
* ``glibc-nofma`` -- ``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA``: glibc's libm takes the
  variants of ``sin``, ``cos``, ``exp``, ``log``, ``pow``, ``atan2``, ``asin`` ... of a CPU
  without FMA (they differ in the last bit on ~0.1 % of inputs);
* ``openblas-prescott``, ``openblas-sandybridge`` -- ``OPENBLAS_CORETYPE``: OpenBLAS takes
  the kernels of an older CPU (another summation order in ``@``, ``np.dot``, LAPACK);
* ``numpy-baseline`` -- ``NPY_DISABLE_CPU_FEATURES=X86_V3``: numpy's SIMD loops of the
  baseline CPU (AVX-512 machines take yet other paths that cannot be emulated here);
* ``numba-generic`` (``--numba-generic``; slow: every compiled function is compiled
  again, into a cache of its own) -- ``NUMBA_CPU_NAME=generic``: LLVM code for a generic
  x86-64.

Without ``--fresh-cache`` the other variations load the compiled code that the first of
them cached; the integrators freeze module-level arrays (coefficients) into it, so arrays
that a variation would compute otherwise are not seen. ``--fresh-cache`` (slow) compiles
every variation into a cache of its own; it found ros34pw2's BLAS-made coefficients in
session 17 (docs/integrators.md).

Each subprocess runs the same short scenarios (``cases``: the shipped configs' first runs,
the calibrated CWRU rig with its housing and sensor path, every fault kind, a preload, a
speed ramp, noise, the implicit integrators and a sampled sweep plan) and hashes every
stage of each: ``plan`` (a sampled sweep's resolved runs), ``params.<group>`` (the
kernel's parameter groups), ``y0`` (the quasi-static start), ``integration`` (the kernel's
trajectory: the cage speed at the integrator's instants, the step counts and peak contact
forces), ``record`` (every recorded channel, after the anti-alias filter, the sensor path
and the noise) and ``features`` (the feature set of every channel). The report names, per case
and variation, the stages that differ from ``plain`` (and which fields of them),
and ends with ``RESULT identical=<n> different=<m>``: the cases whose simulation (every
stage but the features) is identical under every variation, and the others; exit status
1 when one differs. The line before, ``RESULT features ...``, counts the features alone:
they are computed from the record by numpy (FFTs, complex ``abs``, ``log10``, fractional
powers) and differ in the last bits under its other SIMD paths; there is no chaos in them,
so a last-bit difference stays one.

    python scripts/reproducibility.py                      # all cases, all variations
    python scripts/reproducibility.py -k paper --numba-generic -j 2
    python scripts/reproducibility.py --keep /tmp/repro    # keep each variation's hashes

A variation that does not take effect (an old numpy, another BLAS) is reported as such
from what the subprocess reads back (numpy's CPU features, OpenBLAS's core type). On a
cluster, hash the cases on each kind of worker (``worker OUT.json``, the plain environment
alone) and compare two of them (``compare A.json B.json``).
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import yaml
from same_records import EVERY_CHANNEL  # a sibling script: scripts/ is on sys.path

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
DURATION_S = 0.01  # ~30 e-folds of the chaos: any differing bit shows in the record
WARMUP_S = 0.005
# the stages of a case, in the order they are computed
STAGES = ["plan", "params", "y0", "integration", "record", "features"]


@dataclass(frozen=True)
class Variation:
    """An environment that makes a library take another CPU's code path."""

    name: str
    env: dict[str, str]
    what: str


VARIATIONS = [
    Variation("plain", {}, "the reference"),
    Variation("glibc-nofma", {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"}, "libm without FMA"),
    Variation("openblas-prescott", {"OPENBLAS_CORETYPE": "Prescott"}, "OpenBLAS SSE3 kernels"),
    Variation("openblas-sandybridge", {"OPENBLAS_CORETYPE": "Sandybridge"}, "OpenBLAS AVX kernels"),
    Variation("numpy-baseline", {"NPY_DISABLE_CPU_FEATURES": "X86_V3"}, "numpy without AVX2"),
]
NUMBA_GENERIC = Variation("numba-generic", {"NUMBA_CPU_NAME": "generic"}, "LLVM generic x86-64")

# --- the cases -----------------------------------------------------------------------
SAME_RECORDS_FAULTS = EVERY_CHANNEL["faults"]
BALL_DEFECT = {"kind": "local_defect", "surface": "ball", "ball_index": 0, "position_deg": 0}
EVERY_MECHANISM = {
    "name": "every fault mechanism, gravity, a speed ramp, noise",
    "bearing": "6205-2RS",
    "operating": EVERY_CHANNEL["operating"],  # a speed ramp, load, unbalance, gravity
    # same_records.py's mechanisms (every fault kind on one bearing), and a race waviness
    "faults": [
        *SAME_RECORDS_FAULTS[:1],
        {"kind": "waviness", "surface": "outer_race", "amplitude_um": 0.1, "order": 7},
        *SAME_RECORDS_FAULTS[1:],
    ],
    "sensor": {
        "sample_rate_hz": 20000,
        "channels": [
            "outer_ring.accel_x",
            "inner_ring.accel_y",
            "inner_ring.disp_x",
            "cage.speed_hz",
            "ball0.inner_force_n",
            "ball2.outer_force_n",
            "ball3.spin_hz",
        ],
        "noise": {"accel_rms_m_s2": 0.1, "disp_rms_m": 1e-8},
    },
    "simulation": {"duration_s": DURATION_S, "warmup_s": WARMUP_S},
    "seed": 7,
}
SINGLE_FAULTS = {
    "pit": {
        "kind": "local_defect",
        "surface": "outer_race",
        "position_deg": 270,
        "width_mm": 0.3,
        "shape": "pit",
    },  # fmt: skip
    "ball_spin_axis": {
        **BALL_DEFECT,
        "width_mm": 0.1778,
        "spin_axis": {"diffusion_rad2_per_rev": 0.1},
    },  # fmt: skip
    "roughness_outer": {
        "kind": "roughness",
        "surface": "outer_race",
        "max_deviation_um": 0.5,
        "n_components": 8,
        "order_min": 3,
        "order_max": 40,
    },  # fmt: skip
}
# a sampled sweep: loguniform, normal and uniform draws of a scrambled Sobol design
SAMPLED = {
    "n": 4,
    "method": "sobol",
    "seed": 11,
    "params": {
        "operating.radial_load_n": {"dist": "loguniform", "low": 150, "high": 2000},
        "operating.shaft_speed_hz": {"dist": "uniform", "low": 27.5, "high": 31.0},
        "structure.contact.damping_s_per_m": {
            "dist": "normal",
            "mean": 0.3,
            "std": 0.1,
            "low": 0.05,
            "high": 0.6,
        },  # fmt: skip
    },
}


def _short(config: dict, duration_s: float) -> dict:
    config = copy.deepcopy(config)
    config.pop("sweep", None)
    sim = config.setdefault("simulation", {})
    sim["duration_s"] = duration_s
    sim["warmup_s"] = min(sim.get("warmup_s", WARMUP_S), WARMUP_S)
    return config


def _runs(path: Path, per_condition: bool = False) -> dict[str, dict]:
    """The resolved scenario of the first run of a shipped config (a sweep or not), or
    with ``per_condition`` of the first run of each fault condition."""
    from bearing_cli.sweep import load_plan

    out, seen = {}, set()
    for run in load_plan(path).runs:
        condition = json.dumps(run.resolved["faults"], sort_keys=True)
        if condition in seen:
            continue
        seen.add(condition)
        out[path.stem if not out else f"{path.stem}[{run.index}]"] = run.resolved
        if not per_condition:
            break
    return out


def cases(duration_s: float = DURATION_S) -> dict[str, dict]:
    """``name -> config`` of every case; a config with ``sweep:`` is a sampled plan,
    hashed as a plan, and its first run simulated."""
    resolved = {}
    for path in sorted(CONFIGS.glob("paper_*.yaml")):
        resolved.update(_runs(path))
    resolved.update(_runs(CONFIGS / "cwru_6205_1797rpm.yaml", per_condition=True))
    resolved.update(_runs(CONFIGS / "demo_sweep.yaml"))
    for name in ("cwru_rig", "cwru_fe_rig"):
        resolved.update(_runs(CONFIGS / "sim2real" / f"{name}.yaml"))
    out = {name: _short(config, duration_s) for name, config in resolved.items()}
    every = _short(EVERY_MECHANISM, duration_s)
    out["every_mechanism"] = every
    for method in ("ros34pw2", "ark436l2sa"):
        implicit = copy.deepcopy(every)
        implicit["simulation"]["method"] = method
        out[f"every_mechanism_{method}"] = implicit
    base = out["cwru_6205_1797rpm"]
    for name, fault in SINGLE_FAULTS.items():
        out[name] = {**copy.deepcopy(base), "faults": [fault]}
    preload = copy.deepcopy(base)
    preload["bearing"]["clearance_um"] = -10.0
    preload["structure"]["contact"]["hertz_method"] = "brewe-hamrock"
    out["preload_brewe_hamrock"] = preload
    floor = copy.deepcopy(out["cwru_rig"])
    floor["sensor"]["noise_floor"]["pink_psd_at_1khz_m2_s4_per_hz"] = 1e-7
    floor["sensor"]["channels"] += ["housing.accel_x", "outer_ring.disp_y"]
    floor["sensor"]["noise"] = {"accel_rms_m_s2": 0.05, "disp_rms_m": 1e-8}
    out["cwru_rig_pink_noise"] = floor
    sampled = copy.deepcopy(out["cwru_rig"])
    sampled["sweep"] = {"sample": SAMPLED}
    out["sampled_plan"] = sampled
    return out


# --- one variation: hash every stage of every case (in the subprocess) ----------------
def _digest(*arrays) -> str:
    import numpy as np

    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode() + a.tobytes())
    return h.hexdigest()[:16]


def _leaves(obj, prefix: str, out: dict) -> None:
    """Every array and number of a nest of NamedTuples, by dotted field name."""
    import numpy as np

    if isinstance(obj, tuple) and hasattr(obj, "_fields"):
        for field in obj._fields:
            _leaves(getattr(obj, field), f"{prefix}.{field}", out)
    elif isinstance(obj, tuple | list):
        for i, value in enumerate(obj):
            _leaves(value, f"{prefix}[{i}]", out)
    elif isinstance(obj, np.ndarray | float | int | bool | np.number):
        out[prefix] = _digest(np.asarray(obj))


def _stages(config: dict, features: bool = True) -> dict[str, dict[str, str]]:
    """``stage -> {field: hash}`` of one case: ``plan`` (a sampled sweep), the kernel's
    parameter groups, the quasi-static start, the trajectory, the record and (with
    ``features``) its features."""
    from bearing_cli.model import build_model
    from bearing_cli.scenario import Scenario
    from bearing_cli.simulation import simulate_model
    from bearing_cli.sweep import expand

    stages = {}
    if "sweep" in config:
        plan = expand(config, yaml.safe_dump(config), "<reproducibility>")
        stages["plan"] = {
            run.run_id: hashlib.sha256(
                json.dumps(run.resolved, sort_keys=True).encode()
            ).hexdigest()[:16]
            for run in plan.runs
        }
        config = plan.runs[0].resolved
    model = build_model(Scenario.model_validate(config))
    for group in model.params._fields:
        leaves = {}
        _leaves(getattr(model.params, group), group, leaves)
        stages[f"params.{group}"] = leaves
    stages["y0"] = {"y0": _digest(model.y0)}
    result = simulate_model(model)
    # the kernel's trajectory at the integrator's instants (cage speed) and step statistics,
    # before the recording path (filters, sensor path, noise) made the record of it
    steps = {k: v for k, v in result.diagnostics.to_dict().items() if k != "wall_time_s"}
    stages["integration"] = {
        "cage_speed_hz": _digest(result.extras["cage_speed_hz"]),
        **{k: repr(v) for k, v in steps.items()},
    }
    stages["record"] = {name: _digest(x) for name, x in sorted(result.signals.items())}
    if features:
        stages["features"] = _feature_hashes(model, result)
    return stages


def _feature_hashes(model, result) -> dict[str, str]:
    """``<channel>:<feature> -> hash`` of every channel's feature set."""
    from bearing_cli.features.extract import channel_features, fault_frequencies_hz
    from bearing_cli.geometry import kinematic_frequencies

    shaft_hz = model.scenario.operating.shaft_speed_hz
    orders = kinematic_frequencies(model.geometry, shaft_hz).orders
    fault_hz = fault_frequencies_hz(shaft_hz, orders)
    features = {}
    for name, x in sorted(result.signals.items()):
        values = channel_features(x, result.sample_rate_hz, shaft_hz, fault_hz)
        features.update({f"{name}:{k}": _digest(v) for k, v in sorted(values.items())})
    return features


def _effective() -> dict:
    """What the libraries say they took: numpy's dispatched CPU features, OpenBLAS's
    core type (glibc's choice of libm variant cannot be read back)."""
    import numpy as np

    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # numpy < 2
        from numpy.core._multiarray_umath import __cpu_features__ as features
    out = {"numpy_x86_v3": bool(features.get("X86_V3", features.get("AVX2")))}
    try:
        from threadpoolctl import threadpool_info

        np.ones(2) @ np.ones(2)
        blas = [i for i in threadpool_info() if i.get("internal_api") == "openblas"]
        out["openblas_core"] = blas[0].get("architecture") if blas else None
    except ImportError:
        out["openblas_core"] = None
    return out


def run_worker(out: Path, only: list[str] | None, duration_s: float, features: bool = True) -> None:
    """Hash every case (those whose name contains one of ``only``) into ``out`` (JSON)."""
    result = {"effective": _effective(), "cases": {}, "errors": {}}
    for name, config in cases(duration_s).items():
        if only and not any(word in name for word in only):
            continue
        try:
            result["cases"][name] = _stages(config, features)
        except Exception as exc:  # reported, not fatal: the other cases still count
            result["errors"][name] = f"{type(exc).__name__}: {exc}"
    out.write_text(json.dumps(result, indent=1, sort_keys=True))


# --- the driver: every variation in its subprocess, then the report -------------------
def variation_env(
    variation: Variation, cache_dir: Path, fresh_cache: bool = False
) -> dict[str, str]:
    """The subprocess's environment: ours with the variation's settings, and a numba cache
    of its own where the variation compiles other code or ``fresh_cache`` asks for one. The
    compiled integrators freeze module-level arrays (coefficients) as constants, so only a
    variation that compiles afresh sees such arrays computed its own way."""
    env = {**os.environ, **variation.env}
    if fresh_cache or "NUMBA_CPU_NAME" in variation.env:
        env["NUMBA_CACHE_DIR"] = str(cache_dir / f"numba-{variation.name}")
    return env


def run_variations(
    variations: list[Variation],
    directory: Path,
    only: list[str] | None,
    duration_s: float,
    jobs: int,
    cache_dir: Path,
    features: bool = True,
    fresh_cache: bool = False,
) -> dict[str, dict]:
    """Run the worker once per variation (``jobs`` at a time); ``name -> its JSON``."""
    pending, running, results = list(variations), [], {}
    while pending or running:
        while pending and len(running) < jobs:
            v = pending.pop(0)
            args = [sys.executable, __file__, "worker", str(directory / f"{v.name}.json")]
            args += ["--duration", repr(duration_s)] + sum((["-k", w] for w in only or []), [])
            args += [] if features else ["--no-features"]
            print(f":: {v.name} ({v.what})", flush=True)
            env = variation_env(v, cache_dir, fresh_cache)
            running.append((v, subprocess.Popen(args, env=env)))
        v, process = running.pop(0)
        if process.wait() != 0:
            raise SystemExit(f"{v.name}: the worker failed (exit {process.returncode})")
        results[v.name] = json.loads((directory / f"{v.name}.json").read_text())
    return results


def _pipeline_order(stage: str) -> int:
    return STAGES.index(stage.partition(".")[0])


def differences(ref: dict, other: dict) -> list[str]:
    """The stages of one case that differ, each with the fields that do."""
    out = []
    for stage in sorted(ref, key=_pipeline_order):
        a, b = ref[stage], other.get(stage, {})
        fields = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
        if fields:
            shown = ", ".join(fields[:4]) + (f" +{len(fields) - 4}" if len(fields) > 4 else "")
            out.append(f"{stage} ({shown})")
    return out


def _ineffective(variation: Variation, effective: dict, plain: dict) -> str | None:
    """Why a variation changed nothing it was meant to, if it did not."""
    if "NPY_DISABLE_CPU_FEATURES" in variation.env and effective["numpy_x86_v3"]:
        return "numpy still dispatches X86_V3"
    if "OPENBLAS_CORETYPE" in variation.env and effective["openblas_core"] in (
        None,
        plain["openblas_core"],
    ):
        return f"OpenBLAS core type stays {effective['openblas_core']}"
    return None


def report(results: dict[str, dict], variations: list[Variation], ref: str = "plain") -> int:
    """Print, per case, the stages that differ from ``ref`` under each variation, then
    ``RESULT features ...`` and ``RESULT ...``; the number of cases whose simulation (every
    stage but the features) differs or failed anywhere."""
    plain = results[ref]
    for v in variations:
        if v.name != ref and (
            why := _ineffective(v, results[v.name]["effective"], plain["effective"])
        ):
            print(f"warning: {v.name} did not take effect here ({why})")
    names = list(plain["cases"]) + list(plain["errors"])
    simulation_differs = features_differ = 0
    for case in names:
        lines, simulation, features = [], False, False
        for v in variations:
            other = results[v.name]
            error = other["errors"].get(case)
            if error:
                lines.append(f"{v.name}: failed: {error}")
                simulation = True
            elif v.name != ref and case in plain["cases"]:
                diff = differences(plain["cases"][case], other["cases"].get(case, {}))
                lines += [f"{v.name}: " + "; ".join(diff)] if diff else []
                simulation |= any(not d.startswith("features") for d in diff)
                features |= any(d.startswith("features") for d in diff)
        simulation_differs += simulation
        features_differ += features
        verdict = "DIFFERS" if simulation else "identical"
        print(f"{case}: {verdict}" + (" (features differ)" if features else ""))
        for line in lines:
            print(f"    {line}")
    n = len(names)
    if any("features" in stages for stages in plain["cases"].values()):
        print(f"RESULT features identical={n - features_differ} different={features_differ}")
    print(f"RESULT identical={n - simulation_differs} different={simulation_differs}")
    return simulation_differs


def compare(a: Path, b: Path) -> int:
    """Compare two workers' hashes (``--keep`` files, e.g. each machine's plain.json)."""
    variations = [Variation(f"{side} ({p})", {}, str(p)) for side, p in (("A", a), ("B", b))]
    results = {v.name: json.loads(Path(v.what).read_text()) for v in variations}
    return report(results, variations, ref=variations[0].name)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command")
    parser.add_argument("-k", dest="only", action="append", help="cases whose name has this")
    parser.add_argument("-j", dest="jobs", type=int, default=1, help="variations at a time")
    parser.add_argument("--duration", type=float, default=DURATION_S, help="record length, s")
    parser.add_argument("--numba-generic", action="store_true", help=NUMBA_GENERIC.what)
    parser.add_argument("--keep", type=Path, help="keep each variation's hashes here")
    parser.add_argument(
        "--no-features", dest="features", action="store_false", help="stop at the record"
    )
    parser.add_argument(
        "--fresh-cache",
        action="store_true",
        help="every variation compiles into a numba cache of its own (slow)",
    )
    parser.add_argument("--list", action="store_true", help="list the cases and stop")
    worker = sub.add_parser("worker", help="hash every case in this environment into OUT")
    worker.add_argument("out", type=Path)
    worker.add_argument("-k", dest="only", action="append")
    worker.add_argument("--duration", type=float, default=DURATION_S)
    worker.add_argument("--no-features", dest="features", action="store_false")
    cmp = sub.add_parser("compare", help="compare two kept hash files (two machines)")
    cmp.add_argument("a", type=Path)
    cmp.add_argument("b", type=Path)
    args = parser.parse_args(argv)
    if args.command == "worker":
        run_worker(args.out, args.only, args.duration, args.features)
        return 0
    if args.command == "compare":
        return 1 if compare(args.a, args.b) else 0
    if args.list:
        print("\n".join(cases(args.duration)))
        return 0
    variations = VARIATIONS + ([NUMBA_GENERIC] if args.numba_generic else [])
    with tempfile.TemporaryDirectory(prefix="reproducibility-") as tmp:
        directory = args.keep or Path(tmp)
        directory.mkdir(parents=True, exist_ok=True)
        results = run_variations(
            variations,
            directory,
            args.only,
            args.duration,
            args.jobs,
            directory,
            args.features,
            args.fresh_cache,
        )
        return 1 if report(results, variations) else 0


if __name__ == "__main__":
    sys.exit(main())
