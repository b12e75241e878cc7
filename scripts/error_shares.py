"""What sets an explicit method's step on a bench case, and whether a higher order helps.

Two measurements with scipy's explicit pairs on the compiled right-hand side, with the
package's own tolerances (``simulation.tolerances``: ``atol`` per component, the
relative part on velocities only) and its error norm (the RMS of ``err / scale``):

1. **Shares of the error norm.** scipy's ``RK45`` (the Dormand-Prince 5(4) pair that
   ``bearing_cli.integrator`` compiles) is stepped over the record; after each step the
   embedded error estimate ``h K^T E`` is scaled as ``integrator.error_norm`` scales it,
   and its squares are summed per group of the state (each body's ``q``/``v`` in x, y and
   phi; ``ball`` is the nine balls together). A group's share is its part of the sum
   over all steps; ``largest`` is how often it held the largest scaled component of a
   step.
2. **A higher order.** ``RK45`` against ``DOP853`` (Hairer's 8(5,3) pair, 12 evaluations
   a step) on the same span: evaluations and steps. scipy's step-size controller is not
   the package's PI controller, so only the ratio of the two is meant.

Session 17 (docs/speed.md): on the paper case the rings' velocities hold 96 % of the
error norm, and DOP853 takes 6 % fewer evaluations than RK45 (twice as many with the
1 mm defect). Usage::

    python scripts/error_shares.py [--cases paper,paper_defect] [--span 0.01] [--top 8]
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.integrate import DOP853, RK45

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench import CWRU_CASES, PAPER_CASES, cwru_scenario, paper_scenario  # noqa: E402

from bearing_cli.kernel.rhs import new_workspace, rhs  # noqa: E402
from bearing_cli.layout import FIRST_BALL_BODY  # noqa: E402
from bearing_cli.simulation import build_model, tolerances  # noqa: E402

CASES = {
    "paper": lambda span: paper_scenario(PAPER_CASES["healthy"], span),
    "paper_defect": lambda span: paper_scenario(
        PAPER_CASES["local defect (1 mm, outer race, 576 Hz)"], span
    ),
    "12k": lambda span: cwru_scenario(CWRU_CASES["cwru 12 kHz healthy"], span),
}
BODY_NAMES = {0: "inner", 1: "outer", 2: "cage"}
TINY_RTOL = 1e-13  # scipy wants rtol > 0 everywhere; positions carry none in the package


def problem(case: str, span: float):
    """``(f, y0, atol, rtol, layout)`` of a bench case, ``f(t, y)`` the compiled kernel."""
    scenario = CASES[case](span)
    model = build_model(scenario)
    atol, rel = tolerances(model.layout, scenario.integration_rtol)
    dydt = np.zeros(model.layout.n_state)
    work = new_workspace(model.layout.n_balls)

    def f(t, y):
        rhs(t, y, model.params, dydt, work)
        return dydt.copy()

    return f, model.y0, atol, np.where(rel > 0, rel, TINY_RTOL), model.layout


def state_groups(layout) -> dict[str, list[int]]:
    """Indices of the state by body and coordinate, e.g. ``outer.vx``, ``ball.qy``."""
    groups: dict[str, list[int]] = {}
    for body in range(layout.n_bodies):
        if body >= FIRST_BALL_BODY:
            name = "housing" if layout.housing and body == layout.housing_body else "ball"
        else:
            name = BODY_NAMES[body]
        for k, coord in enumerate("xyp"):
            groups.setdefault(f"{name}.q{coord}", []).append(layout.pos(body, k))
            groups.setdefault(f"{name}.v{coord}", []).append(layout.vel(body, k))
    return groups


def scaled_squares(y_old, y_new, err, atol, rtol) -> np.ndarray:
    """``(err / scale)^2`` per component, ``scale = atol + rtol max(|y_old|, |y_new|)``: the
    terms whose mean is the square of ``integrator.error_norm``."""
    return (err / (atol + rtol * np.maximum(np.abs(y_old), np.abs(y_new)))) ** 2


def error_shares(case: str, span: float) -> tuple[dict[str, float], dict[str, float], int]:
    """Each group's share of the summed squared scaled error over ``span`` s of RK45 steps,
    the fraction of steps in which it held the largest component, and the step count."""
    f, y0, atol, rtol, layout = problem(case, span)
    groups = state_groups(layout)
    index = {g: np.asarray(i) for g, i in groups.items()}
    solver = RK45(f, 0.0, y0, span, rtol=rtol, atol=atol)
    total = dict.fromkeys(groups, 0.0)
    largest = dict.fromkeys(groups, 0)
    steps = 0
    while solver.status == "running":
        y_old = solver.y.copy()
        solver.step()
        if solver.status == "failed":
            raise RuntimeError(f"{case}: RK45 failed at t = {solver.t}")
        err = solver.h_previous * (solver.K.T @ RK45.E)
        scaled = scaled_squares(y_old, solver.y, err, atol, rtol)
        for g, i in index.items():
            total[g] += scaled[i].sum()
        largest[max(index, key=lambda g: scaled[index[g]].max())] += 1
        steps += 1
    norm = sum(total.values())
    return (
        {g: v / norm for g, v in total.items()},
        {g: n / steps for g, n in largest.items()},
        steps,
    )


def evaluations(case: str, span: float) -> dict[str, tuple[int, int, float]]:
    """``{method: (evaluations, steps, wall s)}`` of RK45 and DOP853 over ``span`` s."""
    f, y0, atol, rtol, _ = problem(case, span)
    out = {}
    for method in (RK45, DOP853):
        solver = method(f, 0.0, y0, span, rtol=rtol, atol=atol)
        t0 = time.perf_counter()
        steps = 0
        while solver.status == "running":
            solver.step()
            steps += 1
        if solver.status == "failed":
            raise RuntimeError(f"{case}: {method.__name__} failed at t = {solver.t}")
        out[method.__name__] = (solver.nfev, steps, time.perf_counter() - t0)
    return out


def main(argv: list[str] | None = None) -> str:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", default="paper,paper_defect", help=f"of {', '.join(CASES)}")
    ap.add_argument("--span", type=float, default=0.01, help="simulated seconds from the start")
    ap.add_argument("--top", type=int, default=8, help="groups listed per case")
    args = ap.parse_args(argv)
    cases = args.cases.split(",")
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        ap.error(f"unknown case(s) {', '.join(unknown)}; choose from {', '.join(CASES)}")
    result = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy on the tiny position rtol
        for case in cases:
            share, largest, steps = error_shares(case, args.span)
            print(
                f"{case}: {steps} RK45 steps over {args.span:g} s"
                f" (mean {args.span / steps * 1e6:.2f} us)"
            )
            for g in sorted(share, key=share.get, reverse=True)[: args.top]:
                print(
                    f"  {g:12s} share {share[g]:6.3f}   largest in {largest[g]:6.3f} of the steps"
                )
            rings = sum(
                share[g]
                for g in share
                if g.split(".")[0] in ("inner", "outer", "housing") and ".v" in g
            )
            evals = evaluations(case, args.span)
            for name, (nfev, n, wall) in evals.items():
                print(f"  {name:7s} {nfev:8d} evaluations, {n:7d} steps ({wall:.2f} s)")
            ratio = evals["DOP853"][0] / evals["RK45"][0]
            result.append(
                f"rings_velocity_share_{case}={rings:.3f} dop853_over_rk45_{case}={ratio:.2f}"
            )
    line = "RESULT " + " ".join(result)
    print(line)
    return line


if __name__ == "__main__":
    main()
