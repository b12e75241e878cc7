"""A peer side by side (scripts/bench_peers.py): the same bearing in EXUDYN and in bearing.

Builds the CWRU rig (configs/cwru_6205_1797rpm.yaml, the healthy 12 kHz run of its sweep:
6205-2RS at 29.95 Hz and 300 N, gravity, the outer ring on its housing spring-damper) once
with ``bearing`` and once with EXUDYN (Gerstmayr, *Multibody Syst. Dyn.* 2023; PyPI
``exudyn``), from the same ``Model`` (masses, Hertz constants, supports, loads, initial
state from bearing's quasi-static start), integrates both over the same simulated span in
the same process, one after the other, and prints simulated seconds per wall second for
each, what each model contains, and a statistic of the outer ring's acceleration in the
band a 12 kHz sensor records (the model is chaotic: compare statistics, not waveforms).

EXUDYN side, planar like bearing's model: every ring, the cage and every ball a
``RigidBody2D`` (x, y, rotation); ball-race contacts ``ObjectContactSphereTorus`` (the
groove as a torus, Hertz ``K delta^1.5`` with bearing's constants, Hunt-Crossley damping,
regularised Coulomb friction); ball-pocket contacts ``ObjectContactSphereSphere`` with a
hollow sphere of radius ``ball + pocket clearance`` on the cage at the pocket centre; the
outer ring's and the cage's supports ``ObjectConnectorCoordinateSpringDamper`` to ground;
the load a ``LoadForceVector``, gravity ``LoadMassProportional``. Integrated with EXUDYN's
explicit DOPRI5 with automatic step size, its C++ "fast" build. ``--implicit`` also tries
its generalized-alpha solver at the fixed step of the integrator output rate (the step an
implicit method would want to take), stopped after ``--implicit-wall`` seconds of wall
time.

Install the peer with ``pip install -e ".[peers]"`` (or ``pip install exudyn``); it is not a
dependency of bearing. Usage: ``python scripts/bench_peers.py [--duration 0.1]
[--repeat 1] [--implicit]``. The last line is

    RESULT bearing_rtf=<x> exudyn_rtf=<y> ratio=<x/y> bearing_rtf_rtol_1e-06=<z>

(simulated seconds per wall second, warm-up included in both; the last for bearing at
``--reference-rtol``, its converged answer on this rig, against which EXUDYN's band RMS
is the fair comparison: at the default rtol 1e-4 bearing's outer-ring acceleration on
the CWRU rig is not converged in band, docs/integrators.md).
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time
import warnings
from dataclasses import dataclass

import numpy as np
from bench import CWRU_CASES, cwru_scenario

from bearing_cli.layout import CAGE, FIRST_BALL_BODY, INNER_RING, OUTER_RING
from bearing_cli.scenario import Scenario
from bearing_cli.simulation import Model, build_model, simulate

# Hunt-Crossley in EXUDYN: damping lambda = 1.5 K (e - 1) / v_impact with v_impact =
# max(minimumImpactVelocity, impact speed). With a floor above the impact speeds of a
# running bearing (mm/s to cm/s) it is bearing's constant chi = 1.5 (1 - e) / v_floor.
IMPACT_SPEED_FLOOR_M_S = 0.1
# EXUDYN's friction is Coulomb, linear up to a slip speed; bearing's traction rises as
# s / sqrt(s^2 + s0^2) in the slip ratio s. Matching the slope at zero slip, at the
# entrainment speed of the kinematic orbit, gives the linear zone s0 x that speed.
PRESCRIBED_INERTIA_KG_M2 = 1e6  # the shaft's prescribed speed: a ring too heavy to slow
RHS_CALLS = 2000  # EXUDYN right-hand-side evaluations timed after the run
BAND_HZ = (0.0, 5000.0)  # the band compared: what a 12 kHz sensor keeps (0.84 Nyquist)


@dataclass(frozen=True)
class Peer:
    """What a run of one engine gives: the span, wall time, steps and the outer ring's
    acceleration (time, accel_x, accel_y) at the recorded instants."""

    engine: str
    simulated_s: float
    wall_s: float
    steps: int
    rejected: int
    t: np.ndarray
    accel: np.ndarray  # (n, 2)
    inner_y_um: float  # mean inner-ring y over the record
    cage_hz: float  # mean cage speed over the record
    notes: str = ""

    @property
    def rtf(self) -> float:
        return self.simulated_s / self.wall_s


def _kernel_values(model: Model) -> dict:
    """The model's parameters the EXUDYN model needs, by name (one place to follow the
    kernel's parameter layout)."""
    p = model.params
    return {
        "n_balls": p.bodies.n_balls,
        "ball_radius_m": p.races.ball_radius_m,
        "pitch_radius_m": p.pockets.pitch_radius_m,
        "inner_race_radius_m": p.races.inner_race_radius_m,
        "outer_race_radius_m": p.races.outer_race_radius_m,
        "inner_hertz": p.races.inner_hertz_n_m15,
        "outer_hertz": p.races.outer_hertz_n_m15,
        "chi": p.races.hunt_crossley_s_m,
        "mu": p.races.traction_coefficient,
        "s0": p.races.traction_slip_ratio,
        "pocket_clearance_m": p.pockets.clearance_m,
        "pocket_hertz": p.pockets.hertz_n_m15,
        "pocket_chi": p.pockets.hunt_crossley_s_m,
        "pocket_cos": p.pockets.cos,
        "pocket_sin": p.pockets.sin,
        "mass": p.bodies.mass,
        "support_stiffness": p.bodies.support_stiffness,
        "support_damping": p.bodies.support_damping,
        "gravity": (p.loads.gravity_x_m_s2, p.loads.gravity_y_m_s2),
        "load": (p.loads.load_x_n, p.loads.load_y_n),
        "unbalance_n": p.loads.unbalance_n,
        "housing": p.bodies.housing,
    }


def _restitution(chi: float) -> float:
    """EXUDYN's restitution coefficient giving Hunt-Crossley damping ``chi`` (s/m)."""
    e = 1.0 - chi * IMPACT_SPEED_FLOOR_M_S / 1.5
    if not 0.0 < e <= 1.0:
        raise ValueError(f"damping {chi:g} s/m has no EXUDYN restitution at this floor")
    return e


def exudyn_system(model: Model, output_rate_hz: float):
    """The EXUDYN system of ``model``: ``(SystemContainer, mbs, sensors)``, the sensors
    (by name) recording the outer ring's acceleration, the inner ring's displacement
    from bearing's quasi-static start and the cage's velocities."""
    import exudyn as exu
    from exudyn import itemInterface as ei

    v = _kernel_values(model)
    if v["housing"] or v["unbalance_n"] or model.scenario.faults:
        raise SystemExit(
            "bench_peers: only the healthy rig without housing or unbalance maps onto"
            " EXUDYN's built-in items (a defect or a rotating force needs Python user"
            " functions, evaluated per call)"
        )
    lay, y0, z = model.layout, model.y0, v["n_balls"]
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddNode(ei.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    ground_coordinate = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    nodes, bodies, rigid = {}, {}, {}
    for body in range(3 + z):
        pos = [float(y0[lay.pos(body, k)]) for k in range(3)]
        vel = [float(y0[lay.vel(body, k)]) for k in range(3)]
        mass, inertia = v["mass"][lay.pos(body, 0)], v["mass"][lay.pos(body, 2)]
        if body == INNER_RING:
            inertia = PRESCRIBED_INERTIA_KG_M2
        node = mbs.AddNode(ei.NodeRigidBody2D(referenceCoordinates=pos, initialVelocities=vel))
        obj = mbs.AddObject(ei.ObjectRigidBody2D(nodeNumber=node, mass=mass, inertia=inertia))
        nodes[body], bodies[body] = node, obj
        rigid[body] = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=obj, localPosition=[0, 0, 0]))
        gx, gy = v["gravity"]
        if gx or gy:
            mass_marker = mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=obj))
            mbs.AddLoad(ei.LoadMassProportional(markerNumber=mass_marker, loadVector=[gx, gy, 0]))
        for k in range(3):  # supports to ground; bearing's springs act on the absolute x, y, phi
            stiffness = v["support_stiffness"][lay.pos(body, k)]
            damping = v["support_damping"][lay.pos(body, k)]
            if stiffness or damping:
                coordinate = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=node, coordinate=k))
                mbs.AddObject(
                    ei.ObjectConnectorCoordinateSpringDamper(
                        markerNumbers=[ground_coordinate, coordinate],
                        stiffness=stiffness,
                        damping=damping,
                        offset=-pos[k],
                    )
                )
    inner_position = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=bodies[INNER_RING]))
    mbs.AddLoad(ei.LoadForceVector(markerNumber=inner_position, loadVector=[*v["load"], 0.0]))

    rb, g = v["ball_radius_m"], model.geometry
    inner_groove, outer_groove = 2 * rb * g.inner_groove_ratio, 2 * rb * g.outer_groove_ratio
    entrainment = 2 * math.pi * model.kinematic_cage_speed_hz * v["outer_race_radius_m"]
    races = (  # (ring, K, groove radius, radius of the groove's centre circle)
        (INNER_RING, v["inner_hertz"], inner_groove, v["inner_race_radius_m"] + inner_groove),
        (OUTER_RING, v["outer_hertz"], outer_groove, v["outer_race_radius_m"] - outer_groove),
    )
    for j in range(z):
        ball = rigid[FIRST_BALL_BODY + j]
        for ring, k_hertz, groove, centre_radius in races:
            data = mbs.AddNode(
                ei.NodeGenericData(initialCoordinates=[0.0] * 4, numberOfDataCoordinates=4)
            )
            mbs.AddObject(
                ei.ObjectContactSphereTorus(
                    markerNumbers=[ball, rigid[ring]],
                    nodeNumber=data,
                    sphereRadius=rb,
                    torusMajorRadius=centre_radius,
                    torusMinorRadius=groove,
                    torusAxis=[0, 0, 1],
                    contactStiffness=k_hertz,
                    contactStiffnessExponent=1.5,
                    impactModel=1,
                    restitutionCoefficient=_restitution(v["chi"]),
                    minimumImpactVelocity=IMPACT_SPEED_FLOOR_M_S,
                    dynamicFriction=v["mu"],
                    frictionProportionalZone=v["s0"] * entrainment,
                )
            )
        pocket_centre = [
            v["pitch_radius_m"] * v["pocket_cos"][j],
            v["pitch_radius_m"] * v["pocket_sin"][j],
            0.0,
        ]  # in the cage's frame, which starts at bearing's cage angle
        pocket = mbs.AddMarker(
            ei.MarkerBodyRigid(bodyNumber=bodies[CAGE], localPosition=pocket_centre)
        )
        data = mbs.AddNode(
            ei.NodeGenericData(initialCoordinates=[0.0] * 4, numberOfDataCoordinates=4)
        )
        mbs.AddObject(
            ei.ObjectContactSphereSphere(
                markerNumbers=[ball, pocket],
                nodeNumber=data,
                spheresRadii=[rb, rb + v["pocket_clearance_m"]],
                isHollowSphere1=True,
                contactStiffness=v["pocket_hertz"],
                contactStiffnessExponent=1.5,
                impactModel=1,
                restitutionCoefficient=_restitution(v["pocket_chi"]),
                minimumImpactVelocity=IMPACT_SPEED_FLOOR_M_S,
            )
        )
    sensors = {
        name: mbs.AddSensor(
            ei.SensorNode(
                nodeNumber=nodes[body],
                outputVariableType=getattr(exu.OutputVariableType, output),
                storeInternal=True,
                writeToFile=False,
            )
        )
        for name, body, output in (
            ("accel", OUTER_RING, "Acceleration"),
            ("inner", INNER_RING, "Displacement"),  # from the reference: bearing's y0
            ("cage", CAGE, "Coordinates_t"),
        )
    }
    mbs.Assemble()
    return sc, mbs, sensors


def _settings(t_end: float, output_rate_hz: float, rtol: float, max_step: float, implicit: bool):
    import exudyn as exu

    # solutionSettings is spelled solution.sensors... in the newest releases; the old
    # spelling still works there with a DeprecationWarning
    warnings.filterwarnings("ignore", category=DeprecationWarning, message="SimulationSettings")
    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.endTime = t_end
    s.solutionSettings.writeSolutionToFile = False
    s.solutionSettings.sensorsWritePeriod = 1.0 / output_rate_hz
    s.parallel.numberOfThreads = 1
    ti.verboseMode = 0
    if implicit:
        ti.automaticStepSize = False
        ti.numberOfSteps = int(round(t_end * output_rate_hz))
        ti.generalizedAlpha.spectralRadius = 0.8
        ti.newton.relativeTolerance = 1e-6
        ti.newton.absoluteTolerance = 1e-6
        s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    else:
        ti.numberOfSteps = int(math.ceil(t_end / max_step))  # largest step, as bearing's
        ti.automaticStepSize = True
        ti.minimumStepSize = (
            1e-13  # bearing's smallest step (EXUDYN's default 1e-8 stops at impacts)
        )
        ti.relativeTolerance = rtol
        ti.absoluteTolerance = rtol * 1e-5  # bearing's length scale (ATOL_LENGTH_M per rtol)
        ti.explicit.computeMassMatrixInversePerBody = True
    return s


def run_exudyn(model: Model, implicit: bool = False, wall_limit_s: float = np.inf) -> Peer:
    """Integrate ``model`` with EXUDYN over bearing's span (warm-up and record)."""
    import exudyn as exu

    sim = model.scenario.simulation
    t_end = sim.warmup_s + sim.duration_s
    rate = model.scenario.sensor.sample_rate_hz * sim.oversampling
    t0 = time.perf_counter()
    sc, mbs, sensors = exudyn_system(model, rate)
    build_s = time.perf_counter() - t0
    settings = _settings(t_end, rate, model.scenario.integration_rtol, sim.max_step_s, implicit)
    settings.timeIntegration.solverType = (
        exu.DynamicSolverType.GeneralizedAlpha if implicit else exu.DynamicSolverType.DOPRI5
    )
    started = time.perf_counter()

    def stop_after_wall_limit(mbs, t):
        return time.perf_counter() - started < wall_limit_s

    if np.isfinite(wall_limit_s):
        mbs.SetPreStepUserFunction(stop_after_wall_limit)
    try:
        finished = mbs.SolveDynamic(settings, storeSolver=True)
        failed = "" if finished else "; the solver stopped early"
    except Exception as exc:  # EXUDYN raises when its step collapses or Newton fails
        failed = f"; stopped: {str(exc).splitlines()[0]}"
    wall = time.perf_counter() - started
    solver = mbs.sys["dynamicSolver"]
    reached = float(solver.it.currentTime)
    data = mbs.GetSensorStoredData(sensors["accel"])
    inner = mbs.GetSensorStoredData(sensors["inner"])
    cage = mbs.GetSensorStoredData(sensors["cage"])
    recorded = inner[:, 0] >= sim.warmup_s
    start_y = model.y0[model.layout.pos(INNER_RING, 1)]
    # EXUDYN's C++ timers are off in its fast build: time its right-hand side (ODE2
    # residual) from Python instead, at the final state; an empty call costs ~0.2 us
    t0 = time.perf_counter()
    for _ in range(RHS_CALLS):
        solver.ComputeODE2RHS(mbs)
    rhs_us = (time.perf_counter() - t0) / RHS_CALLS * 1e6
    return Peer(
        engine=f"EXUDYN {exu.__version__} {'generalized-alpha' if implicit else 'DOPRI5'}",
        simulated_s=reached,
        wall_s=wall,
        steps=int(solver.it.currentStepIndex),
        rejected=int(solver.it.rejectedAutomaticStepSizeSteps),
        t=data[:, 0],
        accel=data[:, 1:3],
        inner_y_um=float(np.mean(start_y + inner[recorded, 2]) * 1e6) if recorded.any() else np.nan,
        cage_hz=float(np.mean(cage[recorded, 3]) / (2 * np.pi)) if recorded.any() else np.nan,
        notes=f"system built in {build_s:.2f} s; one RHS evaluation {rhs_us:.1f} us{failed}"
        + ("" if reached >= t_end * (1 - 1e-9) else f"; reached t = {reached:.3g} s"),
    )


def run_bearing(scenario, repeat: int) -> Peer:
    """``simulate`` the scenario (fastest of ``repeat``), its outer-ring acceleration at
    the sample rate."""
    simulate(scenario)  # compile or load the kernel: not timed
    best, result = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = simulate(scenario)
        best = min(best, time.perf_counter() - t0)
    d = result.diagnostics
    sim = scenario.simulation
    accel = np.column_stack(
        [result.signals["outer_ring.accel_x"], result.signals["outer_ring.accel_y"]]
    )
    return Peer(
        engine=f"bearing (numba {scenario.integrator_method}, rtol {scenario.integration_rtol:g})",
        simulated_s=sim.warmup_s + sim.duration_s,
        wall_s=best,
        steps=d.accepted_steps,
        rejected=d.rejected_steps,
        t=sim.warmup_s + result.time_s,
        accel=accel,
        inner_y_um=float(np.mean(result.signals["inner_ring.disp_y"]) * 1e6),
        cage_hz=d.mean_cage_speed_hz,
        notes=f"{d.rhs_evaluations} RHS; wall includes model build, FIR and decimation",
    )


def band_rms(t: np.ndarray, x: np.ndarray, t_from: float, band=BAND_HZ) -> float:
    """RMS of ``x(t)`` in ``band`` over ``t >= t_from``: resampled to a uniform grid (EXUDYN
    writes at the first step end after each output period), FFT-masked."""
    keep = t >= t_from
    t, x = t[keep], x[keep]
    n = t.size
    if n < 64:  # the run stopped before the record
        return float("nan")
    grid = np.linspace(t[0], t[-1], n)
    y = np.interp(grid, t, x)
    y = y - y.mean()
    spectrum = np.fft.rfft(y)
    f = np.fft.rfftfreq(n, grid[1] - grid[0])
    spectrum[(f < band[0]) | (f > band[1])] = 0.0
    return float(np.sqrt(np.mean(np.fft.irfft(spectrum, n) ** 2)))


def model_table(model: Model) -> str:
    """What each engine's model contains, as a Markdown table."""
    v = _kernel_values(model)
    sim = model.scenario.simulation
    z, dof = v["n_balls"], 3 * (v["n_balls"] + 3)
    slip_zone = v["s0"] * 2 * math.pi * model.kinematic_cage_speed_hz * v["outer_race_radius_m"]
    rate = model.scenario.sensor.sample_rate_hz * sim.oversampling / 1e3
    rows = [
        ("bodies, DoF", f"2 rings, cage, {z} balls, planar: {dof} DoF", "the same (RigidBody2D)"),
        (
            "ball-race normal",
            "Hertz K d^1.5, K from the curvatures",
            "the same K (sphere in torus)",
        ),
        (
            "normal damping",
            f"Hunt-Crossley, chi {v['chi']:g} s/m",
            f"Hunt-Crossley e = {_restitution(v['chi']):.4f}, {IMPACT_SPEED_FLOOR_M_S:g} m/s floor",
        ),
        (
            "traction",
            f"mu_max s / sqrt(s^2 + s0^2), s0 {v['s0']:g}",
            f"Coulomb mu_max, linear below {slip_zone:.3g} m/s slip",
        ),
        (
            "cage pockets",
            f"{v['pocket_clearance_m'] * 1e3:g} mm play, Hertz + HC {v['pocket_chi']:g} s/m",
            f"hollow sphere, same play, HC e = {_restitution(v['pocket_chi']):.3f}",
        ),
        ("shaft", "speed prescribed", f"inertia {PRESCRIBED_INERTIA_KG_M2:g} kg m^2"),
        ("supports, loads", "outer ring spring-damper, load, gravity", "the same"),
        (
            "integrator",
            f"{model.scenario.integrator_method}, rtol {model.scenario.integration_rtol:g},"
            " atol per component",
            f"DOPRI5, one atol {model.scenario.integration_rtol * 1e-5:g}",
        ),
        (
            "output",
            f"dense output at {rate:g} kHz, FIR, decimated",
            f"first step end each 1/{rate:g} kHz",
        ),
    ]
    lines = ["| | bearing | EXUDYN |", "|---|---|---|"]
    return "\n".join(lines + [f"| {a} | {b} | {c} |" for a, b, c in rows])


def peer_scenario(duration: float, rtol: float | None = None) -> Scenario:
    """bench.py's healthy CWRU case, also recording the inner ring's displacement (and
    at ``rtol`` if given)."""
    data = cwru_scenario(CWRU_CASES["cwru 12 kHz healthy"], duration).model_dump(mode="json")
    data["sensor"]["channels"].append("inner_ring.disp_y")
    if rtol is not None:
        data["simulation"]["rtol"] = rtol
    return Scenario.model_validate(data)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=0.1, help="recorded seconds")
    parser.add_argument("--repeat", type=int, default=1, help="bearing runs (best kept)")
    parser.add_argument("--implicit", action="store_true", help="also EXUDYN generalized-alpha")
    parser.add_argument(
        "--reference-rtol",
        type=float,
        default=1e-6,
        help="also bearing at this rtol (its converged answer; 0: leave out)",
    )
    parser.add_argument("--implicit-wall", type=float, default=60.0, help="its wall limit, s")
    args = parser.parse_args()
    try:
        sys.exudynFast = True  # EXUDYN's build without range checks
        import exudyn  # noqa: F401
    except ImportError:
        raise SystemExit(
            'bench_peers: EXUDYN is not installed: pip install -e ".[peers]"'
        ) from None
    scenario = peer_scenario(args.duration)
    model = build_model(scenario)
    sim = scenario.simulation
    print(
        f"machine: {platform.machine()}, python {platform.python_version()}, one core;"
        f" CWRU 6205-2RS at 29.95 Hz, 300 N: {sim.warmup_s:g} s warm-up + {sim.duration_s:g} s"
    )
    print(model_table(model))
    print(
        f"quasi-static start: inner ring y {model.static.inner_xy_m[1] * 1e6:.2f} um;"
        f" kinematic cage speed {model.kinematic_cage_speed_hz:.3f} Hz"
    )
    runs = [run_bearing(scenario, args.repeat), run_exudyn(model)]
    if args.reference_rtol:
        # bearing's converged answer: on this rig the default rtol 1e-4 is off in band
        # (docs/integrators.md); the steps are stability-bound, so about as many
        runs.insert(1, run_bearing(peer_scenario(args.duration, args.reference_rtol), args.repeat))
    if args.implicit:
        runs.append(run_exudyn(model, implicit=True, wall_limit_s=args.implicit_wall))
    for run in runs:
        rms = [band_rms(run.t, run.accel[:, k], sim.warmup_s) for k in range(2)]
        print(
            f"{run.engine}: {run.simulated_s:.4g} s simulated in {run.wall_s:.2f} s wall ->"
            f" {run.rtf:.4g} simulated s per wall s; {run.steps} steps"
            f" (mean {run.simulated_s / max(run.steps, 1) * 1e6:.2f} us), {run.rejected} rejected;"
            f" outer ring accel RMS 0-5 kHz x {rms[0]:.1f}, y {rms[1]:.1f} m/s^2, inner ring"
            f" y {run.inner_y_um:.2f} um, cage {run.cage_hz:.3f} Hz; {run.notes}"
        )
    ours, peer = runs[0], next(r for r in runs if r.engine.startswith("EXUDYN"))
    converged = (
        f" bearing_rtf_rtol_{args.reference_rtol:g}={runs[1].rtf:.3g}"
        if args.reference_rtol
        else ""
    )
    print(
        f"RESULT bearing_rtf={ours.rtf:.3g} exudyn_rtf={peer.rtf:.3g}"
        f" ratio={ours.rtf / peer.rtf:.0f}{converged}"
    )


if __name__ == "__main__":
    main()
