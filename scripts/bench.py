"""Speed of the engine on the paper's 6003 case (scripts/bench.py).

Runs the paper's pump bearing (6003, 530 Hz, 100 N unbalance, 20 N radial preload, the
full model; configs/paper_6003_healthy.yaml) for 1 s at 100 kHz, healthy, with the
paper's 1.3 um outer-race roughness and with its 1 mm outer-race defect, and
prints wall time, real-time factor (simulated seconds per wall second, one core), RHS
evaluations and nanoseconds per evaluation. The speed ratio against scipy's
``solve_ivp`` (RK45: the same Dormand-Prince pair, same tolerances) integrating the same
right-hand side un-compiled (``kernel.uncompiled_rhs``: the kernel source run as plain
Python) is measured side by side on a short span
and scaled per simulated second. The cases run ``--repeat`` times (default 5) in turn and
each one's fastest run is kept. The last line is

    RESULT rtf=<x> speedup_vs_solve_ivp=<y> ns_per_rhs=<z>

for the healthy paper case. Usage: ``python scripts/bench.py [--duration 1.0]``.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from bearing_cli.scenario import load_scenario
from bearing_cli.simulation import build_model, rhs_python, simulate, tolerances

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
CASES = {
    "healthy": "paper_6003_healthy.yaml",
    "roughness (50 components, 1.3 um, outer race)": "paper_unbalance_roughness.yaml",
    "local defect (1 mm, outer race, 576 Hz)": "paper_local_defect.yaml",
}


def _scenario(duration: float, config: str = CASES["healthy"]):
    scenario = load_scenario(CONFIGS / config)
    scenario.simulation.duration_s = duration
    return scenario


def run_cases(duration: float, repeat: int) -> dict:
    """Simulate every case ``repeat`` times, round-robin, and keep each case's fastest run.

    The machine is noisy: interleaving the cases exposes them to the same disturbances, so
    their ratios (the cost of a fault model over the healthy run) are fair; the work is
    identical each time, so the minimum is the least disturbed run."""
    scenarios = {label: _scenario(duration, config) for label, config in CASES.items()}
    wall = dict.fromkeys(CASES, np.inf)
    results = {}
    for _ in range(repeat):
        for label, scenario in scenarios.items():
            t0 = time.perf_counter()
            results[label] = simulate(scenario)
            wall[label] = min(wall[label], time.perf_counter() - t0)
    out = {}
    for label, scenario in scenarios.items():
        d = results[label].diagnostics
        span = scenario.simulation.duration_s + scenario.simulation.warmup_s
        out[label] = {
            "wall": wall[label],
            "rtf": duration / wall[label],
            "ns_per_rhs": wall[label] / d.rhs_evaluations * 1e9,
        }
        print(
            f"{label}: {duration:g} s simulated in {wall[label]:.3f} s wall,"
            f" rtf {out[label]['rtf']:.2f}, {d.rhs_evaluations} RHS"
            f" ({out[label]['ns_per_rhs']:.0f} ns each incl. integrator), {d.accepted_steps}"
            f" steps (mean {span / d.accepted_steps * 1e6:.2f} us), {d.rejected_steps} rejected,"
            f" accel_y RMS {np.std(results[label].signals['outer_ring.accel_y']):.1f} m/s^2"
        )
    return out


def solve_ivp_ratio(span: float = 2e-3) -> tuple[float, float, float]:
    """Wall time per simulated second of solve_ivp (un-compiled RHS) and of the compiled
    integrator on the same span, same method and tolerances; returns (ratio, both walls)."""
    scenario = _scenario(span)
    model = build_model(scenario)
    atol, _ = tolerances(model.layout, scenario.simulation.rtol)
    f = rhs_python(model)
    t0 = time.perf_counter()
    sol = solve_ivp(
        f, (0.0, span), model.y0, method="RK45", rtol=scenario.simulation.rtol, atol=atol
    )
    wall_ref = time.perf_counter() - t0
    assert sol.success, sol.message
    from bearing_cli.channels import STATE
    from bearing_cli.simulation import integrate_model

    idx = np.array([model.layout.pos(1, 1)])
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        integrate_model(model, span, 0.0, span, 1, np.full(1, STATE), idx)
        best = min(best, time.perf_counter() - t0)
    print(
        f"solve_ivp RK45 on the un-compiled kernel: {span * 1e3:g} ms in {wall_ref:.2f} s"
        f" ({sol.nfev} RHS); compiled: {best * 1e3:.2f} ms -> ratio {wall_ref / best:.0f}"
    )
    return wall_ref / best, wall_ref, best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="simulated seconds")
    parser.add_argument("--repeat", type=int, default=5, help="runs per case (best kept)")
    args = parser.parse_args()
    print(
        f"machine: {platform.machine()}, {platform.processor() or 'cpu'},"
        f" python {platform.python_version()}; one core (numba is single-threaded)"
    )
    t0 = time.perf_counter()
    for config in CASES.values():
        simulate(_scenario(0.01, config))
    print(f"warm-up (compile or cache load, 10 ms of each case): {time.perf_counter() - t0:.1f} s")
    cases = run_cases(args.duration, args.repeat)
    healthy = cases["healthy"]
    for label in list(CASES)[1:]:
        res = cases[label]
        print(
            f"{label}: cost over healthy {100 * (res['wall'] / healthy['wall'] - 1):+.1f} % wall,"
            f" {100 * (res['ns_per_rhs'] / healthy['ns_per_rhs'] - 1):+.1f} % per RHS"
        )
    ratio, _, _ = solve_ivp_ratio()
    print(
        f"RESULT rtf={healthy['rtf']:.2f} speedup_vs_solve_ivp={ratio:.0f}"
        f" ns_per_rhs={healthy['ns_per_rhs']:.0f}"
    )


if __name__ == "__main__":
    main()
