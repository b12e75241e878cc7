"""The integrators side by side (scripts/bench_methods.py): speed and in-band agreement.

Runs each case with every ``simulation.method`` in one process, in turn (round-robin,
``--repeat`` times, the fastest run kept, so both see the same disturbances of a shared
machine), and prints per case and method the real-time factor (record seconds per wall
second, one core, ``build_model`` included as in scripts/bench.py), steps, RHS
evaluations and the in-band RMS of each channel (below the anti-alias FIR's pass edge,
0.84 x Nyquist), with its deviation from a reference run: ``dopri5`` at ``--ref-rtol``
(default 1e-6; the default rtol 1e-4 is not converged on the CWRU rig, docs/integrators.md).

Cases (``CASES``; ``--cases`` defaults to the first five of this list): the runs of
configs/cwru_6205_1797rpm.yaml's sweep (6205-2RS at 29.95 Hz, 300 N): at 12 kHz healthy
(``12k``) and with its 0.007 in (0.1778 mm) defects, outer race at 6:00 (``12k_defect``),
inner race (``12k_inner``) and ball (``12k_ball``), and the same four at 48 kHz (``48k``,
``48k_defect``, ``48k_inner``, ``48k_ball``); the calibrated rig with its housing and
sensor path (configs/sim2real/cwru_rig.yaml, healthy, noise floor off; ``12k_rig``); the
paper's 6003 at 100 kHz, healthy (configs/paper_6003_healthy.yaml; ``100k``) and with the
1 mm outer-race defect (configs/paper_local_defect.yaml; ``100k_defect``). The last line is

    RESULT rtf_12k_dopri5=<a> rtf_12k_ros34pw2=<b> ... (one key per case and method)

    nice python scripts/bench_methods.py [--duration 1.0] [--repeat 3] [--cases 12k,100k]
        [--methods dopri5,ark436l2sa] [--rtol 1e-5] [--starts 4]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path
from typing import NamedTuple

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import yaml  # noqa: E402
from scipy import signal  # noqa: E402

from bearing_cli.scenario import scenario_from_dict  # noqa: E402
from bearing_cli.simulation import PASSBAND, build_model, simulate, simulate_model  # noqa: E402

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
CWRU_CONFIG = "cwru_6205_1797rpm.yaml"


class Case(NamedTuple):
    """A bench case: ``config`` as it is, or, with ``sweep_run`` = (name, sample rate in
    Hz), the run of that config's sweep of that ``name`` (its faults) at that rate."""

    config: str
    label: str
    sweep_run: tuple[str, int] | None = None


def _cwru(name: str, rate_hz: int, label: str) -> Case:
    return Case(CWRU_CONFIG, label, (name, rate_hz))


CASES = {
    "12k": _cwru("healthy", 12_000, "CWRU 6205 12 kHz healthy"),
    "12k_defect": _cwru("outer race 0.007 in @ 6:00", 12_000, "CWRU 6205 12 kHz 0.18 mm outer"),
    "12k_inner": _cwru("inner race 0.007 in", 12_000, "CWRU 6205 12 kHz 0.18 mm inner"),
    "12k_ball": _cwru("ball 0.007 in", 12_000, "CWRU 6205 12 kHz 0.18 mm ball"),
    "48k": _cwru("healthy", 48_000, "CWRU 6205 48 kHz healthy"),
    "48k_defect": _cwru("outer race 0.007 in @ 6:00", 48_000, "CWRU 6205 48 kHz 0.18 mm outer"),
    "48k_inner": _cwru("inner race 0.007 in", 48_000, "CWRU 6205 48 kHz 0.18 mm inner"),
    "48k_ball": _cwru("ball 0.007 in", 48_000, "CWRU 6205 48 kHz 0.18 mm ball"),
    "12k_rig": Case("sim2real/cwru_rig.yaml", "CWRU rig calibrated (housing) 12 kHz healthy"),
    "100k": Case("paper_6003_healthy.yaml", "paper 6003 100 kHz healthy"),
    "100k_defect": Case("paper_local_defect.yaml", "paper 6003 100 kHz 1 mm outer"),
}
DEFAULT_CASES = "12k,12k_defect,12k_rig,100k,100k_defect"
METHODS = ("dopri5", "ros34pw2", "ark436l2sa")


def _sweep_faults(sweep: dict, name: str) -> list:
    """The ``faults`` of the zip entry called ``name`` in a config's ``sweep``."""
    (zipped,) = [z for z in sweep["zip"] if "name" in z]
    return zipped["faults"][zipped["name"].index(name)]


def _sweep_rtol(sweep: dict, rate_hz: int) -> float | None:
    """The ``simulation.rtol`` a config's ``sweep`` gives its runs at ``rate_hz`` (zipped
    with the sample rate), None where it leaves the base scenario's."""
    for zipped in sweep.get("zip", []):
        if "sensor.sample_rate_hz" in zipped and "simulation.rtol" in zipped:
            rates = zipped["sensor.sample_rate_hz"]
            return zipped["simulation.rtol"][rates.index(rate_hz)] if rate_hz in rates else None
    return None


def case_faults(key: str) -> list:
    """The faults of case ``key`` (as the config or its sweep run gives them)."""
    case = CASES[key]
    data = yaml.safe_load((CONFIGS / case.config).read_text())
    if case.sweep_run is None:
        return data.get("faults", [])
    return _sweep_faults(data["sweep"], case.sweep_run[0])


def scenario(
    key: str,
    method: str,
    duration: float,
    rtol: float | None = None,
    max_step: float | None = None,
):
    """Case ``key`` recording ``duration`` s with ``method`` (and ``rtol``, ``max_step`` (s)
    if given, else the config's), the sensor's noise (and noise floor) off."""
    case = CASES[key]
    data = yaml.safe_load((CONFIGS / case.config).read_text())
    sweep = data.pop("sweep", None)
    if case.sweep_run is not None:
        name, rate_hz = case.sweep_run
        data["faults"] = _sweep_faults(sweep, name)
        data["sensor"]["sample_rate_hz"] = rate_hz
        run_rtol = _sweep_rtol(sweep, rate_hz)
        if run_rtol is not None:
            data["simulation"]["rtol"] = run_rtol
    data["simulation"].update(duration_s=duration, method=method)
    if rtol is not None:
        data["simulation"]["rtol"] = rtol
    if max_step is not None:
        data["simulation"]["max_step_s"] = max_step
    data["sensor"]["noise"] = {"accel_rms_m_s2": 0.0}  # compare the dynamics, not the noise
    data["sensor"].pop("noise_floor", None)
    return scenario_from_dict(data, f"bench_methods {key} {method}")


def in_band_rms(x: np.ndarray, fs: float) -> float:
    """RMS below the FIR's pass edge (Welch PSD, 1024-sample Hann segments)."""
    f, p = signal.welch(x, fs, nperseg=min(1024, len(x)))
    band = f <= PASSBAND * fs / 2
    return float(np.sqrt(p[band].sum() * (f[1] - f[0])))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0, help="record length, s")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ref-rtol", type=float, default=1e-6)
    ap.add_argument("--rtol", type=float, default=None, help="every method's rtol (config's)")
    ap.add_argument("--max-step", type=float, default=None, help="every method's, s (config's)")
    ap.add_argument("--cases", default=DEFAULT_CASES, help="comma-separated keys of CASES")
    ap.add_argument("--methods", default=",".join(METHODS), help="comma-separated")
    ap.add_argument(
        "--starts",
        type=int,
        default=1,
        help="independent starts (the cage turned by 1e-4 rad steps) for the in-band RMS;"
        " more than 1 prints each method's mean and standard error over them",
    )
    args = ap.parse_args()
    keys = [k for k in args.cases.split(",") if k]
    methods = [m for m in args.methods.split(",") if m]
    print(f"machine: {platform.machine()} {platform.processor() or ''} {os.cpu_count()} cpus;")
    print(f"record {args.duration:g} s, fastest of {args.repeat},", end=" ")
    print(f"reference dopri5 rtol {args.ref_rtol:g}")
    scenarios = {
        (k, m): scenario(k, m, args.duration, args.rtol, args.max_step)
        for k in keys
        for m in methods
    }
    for sc in scenarios.values():  # compile and warm the caches outside the timing
        sc_short = sc.model_copy(deep=True)
        sc_short.simulation.duration_s = 0.002
        simulate(sc_short)
    wall = dict.fromkeys(scenarios, np.inf)
    results = {}
    for _ in range(args.repeat):
        for key, sc in scenarios.items():
            t0 = time.perf_counter()
            results[key] = simulate(sc)
            wall[key] = min(wall[key], time.perf_counter() - t0)
    result_keys = []
    for k in keys:
        ref = simulate(scenario(k, "dopri5", args.duration, args.ref_rtol))
        fs = ref.sample_rate_hz
        ref_rms = {ch: in_band_rms(x, fs) for ch, x in ref.signals.items()}
        print(
            f"{CASES[k].label}: reference in-band RMS "
            + ", ".join(f"{ch} {v:.3f}" for ch, v in ref_rms.items())
        )
        for m in methods:
            r = results[(k, m)]
            d = r.diagnostics
            span = scenarios[(k, m)].simulation.duration_s + scenarios[(k, m)].simulation.warmup_s
            rtf = args.duration / wall[(k, m)]
            rms = {ch: in_band_rms(x, fs) for ch, x in r.signals.items()}
            dev = ", ".join(
                f"{ch} {v:.3f} ({100 * (v / ref_rms[ch] - 1):+.1f} %)" for ch, v in rms.items()
            )
            print(
                f"  {m:9s} rtf {rtf:6.2f}  wall {wall[(k, m)]:.3f} s  steps {d.accepted_steps}"
                f" (mean {span / d.accepted_steps * 1e6:.2f} us, {d.rejected_steps} rejected)"
                f"  rhs {d.rhs_evaluations}  in-band {dev}",
                flush=True,
            )
            result_keys.append(f"rtf_{k}_{m}={rtf:.2f}")
        if args.starts > 1:
            _over_starts(k, methods, args.duration, args.ref_rtol, args.rtol, args.starts)
    print("RESULT " + " ".join(result_keys))


def _in_band_over_starts(sc, starts: int) -> np.ndarray:
    """In-band RMS of each channel (rows: starts) from the cage turned by 1e-4 rad steps."""
    out = []
    for k in range(starts):
        model = build_model(sc)
        model.y0[model.layout.pos(2, 2)] += 1e-4 * k  # the cage angle
        r = simulate_model(model)
        out.append([in_band_rms(x, r.sample_rate_hz) for x in r.signals.values()])
    return np.array(out)


def _over_starts(key: str, methods, duration: float, ref_rtol: float, rtol, starts: int) -> None:
    """Mean +- standard error over ``starts`` of the reference and of every method."""
    runs = [("dopri5", ref_rtol), *((m, rtol) for m in methods)]
    ref = None
    for m, rtol in runs:
        v = _in_band_over_starts(scenario(key, m, duration, rtol), starts)
        mean, sem = v.mean(0), v.std(0, ddof=1) / np.sqrt(starts)
        ref = mean if ref is None else ref
        label = f"{m} rtol {rtol:g}" if rtol is not None else m
        label += " (reference)" if ref is mean else ""
        cells = ", ".join(
            f"{mu:.3f} +- {se:.3f} ({100 * (mu / r0 - 1):+.1f} %)"
            for mu, se, r0 in zip(mean, sem, ref, strict=True)
        )
        print(f"  {starts} starts, {label:20s} in-band x / y: {cells}", flush=True)


if __name__ == "__main__":
    main()
