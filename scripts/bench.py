"""Speed of the engine on the paper's 6003 case and the CWRU rig (scripts/bench.py).

Runs, for ``--duration`` recorded seconds each (default 1 s, after each config's warm-up):

- the paper's pump bearing (6003, 530 Hz, 100 N unbalance, 20 N radial preload, the full
  model; configs/paper_6003_healthy.yaml) at 100 kHz, healthy, with the paper's 1.3 um
  outer-race roughness and with its 1 mm outer-race defect;
- the CWRU rig (6205-2RS, 29.95 Hz, 300 N; configs/cwru_6205_1797rpm.yaml, 0.05 s warm-up)
  at 12 kHz, healthy and with the 0.007 in (0.1778 mm) outer-race defect at 6 o'clock in
  the load zone: the two 12 kHz runs of that config's sweep, taken from the expanded plan.

and prints wall time, real-time factor (recorded seconds per wall second on one core; the
wall time includes building the model, the warm-up and the decimation), RHS evaluations
and nanoseconds per evaluation. The speed ratio against scipy's ``solve_ivp`` (RK45: the
same Dormand-Prince pair, same tolerances) integrating the same right-hand side
un-compiled (``kernel.uncompiled_rhs``: the kernel source run as plain Python) is measured
side by side on a short span and scaled per simulated second. The cases run ``--repeat``
times (default 5) in turn and each one's fastest run is kept. The last line is

    RESULT rtf=<x> speedup_vs_solve_ivp=<y> ns_per_rhs=<z> rtf_12k=<a> rtf_12k_defect=<b>

(the first three for the healthy paper case, the last two for the CWRU rig at 12 kHz).
``--method NAME`` sets ``simulation.method`` in every case, once the scenario has that
field; ``--acceleration sampled|averaged`` sets ``simulation.acceleration`` likewise (the
CWRU cases take their config's, ``averaged``; the paper configs name none and take
``auto``'s, averaged since session 15, sampled before). Usage:
``python scripts/bench.py [--duration 1.0] [--repeat 5] [--method dopri5] [--acceleration
averaged]``.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from bearing_cli.scenario import Scenario, SimulationSpec, load_scenario
from bearing_cli.simulation import build_model, rhs_python, simulate, tolerances
from bearing_cli.sweep import load_plan

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
PAPER_CASES = {
    "healthy": "paper_6003_healthy.yaml",
    "roughness (50 components, 1.3 um, outer race)": "paper_unbalance_roughness.yaml",
    "local defect (1 mm, outer race, 576 Hz)": "paper_local_defect.yaml",
}
CWRU_CONFIG = "cwru_6205_1797rpm.yaml"
# the runs of the CWRU config's sweep, by their `name` in the sweep's zip
CWRU_CASES = {
    "cwru 12 kHz healthy": "healthy",
    "cwru 12 kHz outer race 0.007 in @ 6:00": "outer race 0.007 in @ 6:00",
}
CWRU_RATE_HZ = 12_000


def _with(
    scenario: Scenario, duration: float, method: str | None, acceleration: str | None = None
) -> Scenario:
    """``scenario`` recording ``duration`` s, with ``simulation.method`` and
    ``simulation.acceleration`` if given (validated again, so a value the scenario does not
    know is refused)."""
    data = scenario.model_dump(mode="json")
    data["simulation"]["duration_s"] = duration
    if method is not None:
        data["simulation"]["method"] = method
    if acceleration is not None:
        data["simulation"]["acceleration"] = acceleration
    return Scenario.model_validate(data)


def paper_scenario(
    config: str, duration: float, method: str | None = None, acceleration: str | None = None
) -> Scenario:
    """A paper config with its record shortened or lengthened to ``duration`` s."""
    return _with(load_scenario(CONFIGS / config), duration, method, acceleration)


def cwru_scenario(
    name: str, duration: float, method: str | None = None, acceleration: str | None = None
) -> Scenario:
    """The 12 kHz run called ``name`` of the CWRU config's sweep (``healthy``, ``outer race
    0.007 in @ 6:00`` ...), its derived seed kept, recording ``duration`` s."""
    plan = load_plan(CONFIGS / CWRU_CONFIG)
    (run,) = [
        r
        for r in plan.runs
        if r.point["name"] == name and r.point["sensor.sample_rate_hz"] == CWRU_RATE_HZ
    ]
    return _with(run.scenario(), duration, method, acceleration)


def all_scenarios(
    duration: float, method: str | None = None, acceleration: str | None = None
) -> dict[str, Scenario]:
    """Every bench case, paper cases first, by label."""
    cases = {
        label: paper_scenario(c, duration, method, acceleration) for label, c in PAPER_CASES.items()
    }
    cases |= {
        label: cwru_scenario(n, duration, method, acceleration) for label, n in CWRU_CASES.items()
    }
    return cases


def run_cases(scenarios: dict[str, Scenario], repeat: int) -> dict:
    """Simulate every case ``repeat`` times, round-robin, and keep each case's fastest run.

    The machine is noisy: interleaving the cases exposes them to the same disturbances, so
    their ratios (the cost of a fault model over the healthy run) are fair; the work is
    identical each time, so the minimum is the least disturbed run."""
    wall = dict.fromkeys(scenarios, np.inf)
    results = {}
    for _ in range(repeat):
        for label, scenario in scenarios.items():
            t0 = time.perf_counter()
            results[label] = simulate(scenario)
            wall[label] = min(wall[label], time.perf_counter() - t0)
    out = {}
    for label, scenario in scenarios.items():
        d = results[label].diagnostics
        duration = scenario.simulation.duration_s
        span = duration + scenario.simulation.warmup_s
        out[label] = {
            "wall": wall[label],
            "rtf": duration / wall[label],
            "ns_per_rhs": wall[label] / d.rhs_evaluations * 1e9,
        }
        print(
            f"{label}: {duration:g} s recorded at {scenario.sensor.sample_rate_hz / 1e3:g} kHz"
            f" ({span:g} s simulated) in {wall[label]:.3f} s wall, rtf {out[label]['rtf']:.2f},"
            f" {d.rhs_evaluations} RHS ({out[label]['ns_per_rhs']:.0f} ns each incl."
            f" integrator), {d.accepted_steps} steps (mean {span / d.accepted_steps * 1e6:.2f}"
            f" us), {d.rejected_steps} rejected, accel_y RMS"
            f" {np.std(results[label].signals['outer_ring.accel_y']):.1f} m/s^2"
        )
    return out


def solve_ivp_ratio(span: float = 2e-3) -> tuple[float, float, float]:
    """Wall time per simulated second of solve_ivp (un-compiled RHS) and of the compiled
    integrator on the same span, same method and tolerances; returns (ratio, both walls)."""
    scenario = paper_scenario(PAPER_CASES["healthy"], span)
    model = build_model(scenario)
    atol, _ = tolerances(model.layout, scenario.integration_rtol)
    f = rhs_python(model)
    t0 = time.perf_counter()
    sol = solve_ivp(
        f, (0.0, span), model.y0, method="RK45", rtol=scenario.integration_rtol, atol=atol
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


def result_line(cases: dict, speedup: float) -> str:
    """The last line: the paper case's keys first, then the CWRU rig's."""
    healthy = cases["healthy"]
    rtf_12k, rtf_12k_defect = (cases[label]["rtf"] for label in CWRU_CASES)
    return (
        f"RESULT rtf={healthy['rtf']:.2f} speedup_vs_solve_ivp={speedup:.0f}"
        f" ns_per_rhs={healthy['ns_per_rhs']:.0f} rtf_12k={rtf_12k:.2f}"
        f" rtf_12k_defect={rtf_12k_defect:.2f}"
    )


def _method(requested: str | None) -> str:
    """The integrator every case runs: ``requested`` if the scenario has a
    ``simulation.method`` field, else the only one there is (exit 2 if one was asked)."""
    field = SimulationSpec.model_fields.get("method")
    if field is None:
        if requested is not None:
            raise SystemExit(
                f"--method {requested}: this version's scenario has no simulation.method"
                " field (only the built-in DOPRI5 integrator)"
            )
        return "dopri5 (built in; the scenario has no simulation.method)"
    if requested is not None:
        return requested
    default = field.default if field.default != "auto" else "auto, dopri5 at 100 kHz"
    return f"each config's (the paper's: {default}, the default; the CWRU rig's: its own)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="recorded seconds")
    parser.add_argument("--repeat", type=int, default=5, help="runs per case (best kept)")
    parser.add_argument("--method", default=None, help="simulation.method of every case")
    parser.add_argument(
        "--acceleration",
        default=None,
        help="simulation.acceleration of every case (sampled or averaged; default: the configs')",
    )
    parser.add_argument(
        "--skip-solve-ivp",
        action="store_true",
        help="leave out the solve_ivp reference (speedup_vs_solve_ivp=nan)",
    )
    args = parser.parse_args()
    print(
        f"machine: {platform.machine()}, {platform.processor() or 'cpu'},"
        f" python {platform.python_version()}; one core (numba is single-threaded)"
    )
    print(f"method: {_method(args.method)}")
    if args.acceleration is not None:
        print(f"acceleration: {args.acceleration}")
    t0 = time.perf_counter()
    for scenario in all_scenarios(0.01, args.method, args.acceleration).values():
        simulate(scenario)
    print(f"warm-up (compile or cache load, 10 ms of each case): {time.perf_counter() - t0:.1f} s")
    cases = run_cases(all_scenarios(args.duration, args.method, args.acceleration), args.repeat)
    cwru_healthy, cwru_defect = CWRU_CASES
    pairs = [(label, "healthy") for label in list(PAPER_CASES)[1:]] + [(cwru_defect, cwru_healthy)]
    for label, base in pairs:
        res, ref = cases[label], cases[base]
        print(
            f"{label}: cost over {base} {100 * (res['wall'] / ref['wall'] - 1):+.1f} % wall,"
            f" {100 * (res['ns_per_rhs'] / ref['ns_per_rhs'] - 1):+.1f} % per RHS"
        )
    speedup = np.nan if args.skip_solve_ivp else solve_ivp_ratio()[0]
    print(result_line(cases, speedup))


if __name__ == "__main__":
    main()
