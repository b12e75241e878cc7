"""One simulated run: scenario -> model -> quasi-static start -> integration -> signals.

``build_model`` (``model.py``) turns a validated ``Scenario`` into a ``Model`` (geometry,
masses, the kernel's grouped ``KernelParams`` and the initial state); ``simulate`` integrates
it with the compiled Dormand-Prince integrator, records the observables at
``oversampling x sample_rate``, low-passes them with a linear-phase FIR and decimates
(``scipy.signal.resample_poly``), drops the warm-up and returns a ``SimulationResult``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import signal

from . import detmath, imex, integrator, jit_cache, rosenbrock
from .channels import CONTACT_MAX, DERIVATIVE, SENSOR, STATE, observable, parse_channel
from .faults import scenario_label
from .geometry import kinematic_frequencies
from .housing import housing_masses
from .kernel import new_workspace, uncompiled_rhs
from .layout import (
    CAGE,
    CAGE_X,
    CONTACT_INNER,
    CONTACT_OUTER,
    INNER_RING,
    INNER_X,
    OUTER_RING,
    OUTER_X,
    PHI,
    StateLayout,
    X,
    Y,
)
from .model import Model, build_model
from .result import Diagnostics, SimulationError, SimulationResult
from .scenario import Scenario
from .sensor_path import sensor_signal, standard_normal

# Anti-alias FIR: flat to PASSBAND x Nyquist of the output, STOPBAND_DB down at Nyquist.
PASSBAND = 0.84
STOPBAND_DB = 90.0
# Absolute tolerances per unit of rtol (the error test is atol + rtol |y|, with the
# relative part on velocities only: positions and angles grow or sit far from zero).
ATOL_LENGTH_M = 1e-5  # rtol 1e-5 -> 0.1 nm, against contact deflections of um
ATOL_VELOCITY_M_S = 1.0
ATOL_ANGLE_RAD = 1.0
ATOL_ANGULAR_RATE_RAD_S = 1e3
STENCIL_HALF_WIDTH = 2  # instants each side of an averaged acceleration (averaged_acceleration)
# The rings' (and housing's) centre velocities are what the sensor records: their
# vibration is 1e-4-1e-2 m/s (a few m/s^2 at 5 kHz to ~100 m/s^2 at 1 kHz). With the
# 1 m/s scale of the other velocities, rtol 1e-4 let errors of the recorded quantity's own
# size pass the test: on the CWRU rig (no housing) the in-band RMS of outer_ring.accel_x
# came out 12x the converged value at the same step count (docs/integrators.md).
RING_VELOCITY_M_S = 1e-2
# The integrator runs in pieces of this many simulated seconds (progress reports).
CHUNK_S = 0.05


def tolerances(
    layout: StateLayout, rtol: float, ring_velocity_m_s: float = RING_VELOCITY_M_S
) -> tuple[np.ndarray, np.ndarray]:
    """Per-component absolute and relative tolerances of the error test;
    ``ring_velocity_m_s`` is the velocity scale of the rings' (and the housing's) centres,
    whose vibration is what the sensor records."""
    n = layout.n_dof
    atol = np.empty(layout.n_state)
    rel = np.zeros(layout.n_state)
    rings = {INNER_RING, OUTER_RING, layout.housing_body if layout.housing else INNER_RING}
    for b in range(layout.n_bodies):
        velocity = ring_velocity_m_s if b in rings else ATOL_VELOCITY_M_S
        for k in (X, Y, PHI):
            atol[layout.pos(b, k)] = rtol * (ATOL_ANGLE_RAD if k == PHI else ATOL_LENGTH_M)
            atol[layout.vel(b, k)] = rtol * (ATOL_ANGULAR_RATE_RAD_S if k == PHI else velocity)
    rel[n:] = rtol
    return atol, rel


def antialias_filter(oversampling: int) -> np.ndarray:
    """Linear-phase Kaiser FIR (at the integrator rate) for decimation by ``oversampling``:
    flat below ``PASSBAND`` x the output Nyquist, ``STOPBAND_DB`` down from the output
    Nyquist on, so nothing above it folds back into the record."""
    nyq_out = 1.0 / oversampling  # output Nyquist, in units of the integrator Nyquist
    width = (1.0 - PASSBAND) * nyq_out
    numtaps, beta = signal.kaiserord(STOPBAND_DB, width)  # basic operations only
    numtaps |= 1  # odd: a whole-sample delay
    cutoff = 0.5 * (1.0 + PASSBAND) * nyq_out
    return kaiser_lowpass(numtaps, cutoff, beta)


def _bessel_i0(x: np.ndarray) -> np.ndarray:
    """The modified Bessel function ``I_0`` by its power series ``sum_k ((x/2)^k / k!)^2``
    (Abramowitz & Stegun 9.6.12; all terms positive, to full precision for the Kaiser
    window's ``x <= 20`` within 50 terms)."""
    x = np.asarray(x, dtype=float)
    q = 0.25 * x * x
    term, total = np.ones_like(q), np.ones_like(q)
    for k in range(1, 80):
        term = term * q / (k * k)
        total = total + term
        if np.all(term <= 1e-17 * total):
            break
    return total


def kaiser_lowpass(numtaps: int, cutoff: float, beta: float) -> np.ndarray:
    """The windowed-sinc low-pass of ``scipy.signal.firwin(numtaps, cutoff, window=("kaiser",
    beta))`` (``cutoff`` in units of the Nyquist frequency, unit gain at 0 Hz), from
    ``detmath``'s sine and a power-series ``I_0``: the same taps on every machine (``firwin``
    takes numpy's ``sin`` and cephes' ``i0``, which end in CPU-specific code); they agree
    with ``firwin``'s to ~1e-16."""
    alpha = 0.5 * (numtaps - 1)
    m = np.arange(numtaps) - alpha
    x = cutoff * m
    safe = np.where(x == 0.0, 1.0, x)
    sinc = np.where(x == 0.0, 1.0, detmath.sin_array(np.pi * safe) / (np.pi * safe))
    ratio = m / alpha
    window = _bessel_i0(beta * np.sqrt(1.0 - ratio * ratio)) / _bessel_i0(np.array(beta))
    h = cutoff * sinc * window
    return h / np.sum(h)


def recording_pad(oversampling: int) -> int:
    """Integrator-rate samples recorded beyond each end of the record: the FIR's length
    rounded up to a whole number of output samples, so the record starts on an output
    instant and the filter has settled there."""
    n_taps = antialias_filter(oversampling).shape[0]
    return oversampling * math.ceil(n_taps / oversampling)


def decimate_record(x: np.ndarray, oversampling: int, n_out: int) -> np.ndarray:
    """The recording path: ``n_out`` output samples from integrator-rate samples ``x``
    (``n_out * oversampling`` of them plus ``recording_pad`` at each end), low-passed by
    ``antialias_filter`` and decimated by ``oversampling`` without delay (the linear-phase
    FIR's delay is compensated). Output sample ``k`` is at the time of ``x[pad + k q]``."""
    q = oversampling
    pad = recording_pad(q)
    y = signal.resample_poly(x, 1, q, window=antialias_filter(q))
    start = pad // q
    return y[start : start + n_out].copy()


@dataclass
class RawRecord:
    """Observables at the integrator rate, before decimation."""

    t0: float
    dt: float
    values: np.ndarray  # (n, n_observables)
    stats: integrator.IntegrationStats
    y_final: np.ndarray
    peaks: np.ndarray  # largest value of each peak observable at the step ends from t0 on

    @property
    def status(self) -> int:
        return self.stats.status


def _outer_only(model: Model, obs_kind: np.ndarray, obs_index: np.ndarray) -> bool:
    """Whether the observables need only the forces on the outer ring (states and the
    outer ring's, or the housing's, accelerations): the recording then evaluates just
    those."""
    lay = model.layout
    outer_accel = {lay.vel(OUTER_RING, X), lay.vel(OUTER_RING, Y)}
    if lay.housing:  # the housing's forces are its supports': exact in outer_only mode
        outer_accel |= {lay.vel(lay.housing_body, X), lay.vel(lay.housing_body, Y)}
    return all(
        kind == STATE or (kind == DERIVATIVE and int(index) in outer_accel)
        for kind, index in zip(obs_kind, obs_index, strict=True)
    )


def _method(model: Model):
    """The compiled integrator ``simulation.method`` names (``auto`` resolved by the sensor
    rate), its workspace and the velocity scale of its error test on the rings
    (``tolerances``)."""
    method = model.scenario.integrator_method
    if method == rosenbrock.NAME:
        workspace = rosenbrock.new_workspace(model.layout)
        return rosenbrock.integrate, workspace, rosenbrock.RING_VELOCITY_M_S
    if method == imex.NAME:
        return imex.integrate, imex.new_workspace(model.layout), RING_VELOCITY_M_S
    workspace = integrator.new_workspace(model.layout.n_state, model.layout.n_balls)
    return integrator.integrate, workspace, RING_VELOCITY_M_S


def integrate_model(
    model: Model,
    t_end: float,
    record_t0: float,
    record_dt: float,
    n_record: int,
    obs_kind: np.ndarray,
    obs_index: np.ndarray,
    t0: float = 0.0,
    progress: Callable[[float], None] | None = None,
    peaks: tuple[np.ndarray, np.ndarray] | None = None,
) -> RawRecord:
    """Run the compiled integrator on ``model`` from ``t0`` to ``t_end``, recording the
    observables ``(obs_kind, obs_index)`` at ``record_t0 + k record_dt`` and, for the
    observables ``peaks = (kinds, indices)``, their largest values at the step ends.

    The span is integrated in pieces of ``CHUNK_S`` simulated seconds (always the same
    pieces, so results do not depend on who watches), and ``progress(fraction)`` is called
    after each."""
    sim = model.scenario.simulation
    integrate, workspace, ring_velocity_m_s = _method(model)
    atol, rel = tolerances(model.layout, model.scenario.integration_rtol, ring_velocity_m_s)
    peak_kind, peak_index = peaks if peaks is not None else (np.zeros(0), np.zeros(0))
    out = np.zeros((n_record, len(obs_kind)))
    recording = integrator.Recording(
        t0=record_t0,
        dt=record_dt,
        kind=np.asarray(obs_kind).astype(np.int64),
        index=np.asarray(obs_index).astype(np.int64),
        out=out,
        # only outer-ring accelerations need the right-hand side: evaluate just its forces
        outer_only=_outer_only(model, obs_kind, obs_index),
        peak_kind=np.asarray(peak_kind).astype(np.int64),
        peak_index=np.asarray(peak_index).astype(np.int64),
        peak=np.full(len(peak_kind), -np.inf),
    )
    options = integrator.Options(
        atol=atol, rtol=rel, first_step=1e-7, max_step=sim.max_step_s, min_step=1e-13, max_steps=0
    )
    y = model.y0.copy()
    stats = integrator.IntegrationStats()
    per_chunk = max(1, int(round(CHUNK_S / record_dt)))
    t, done = t0, 0
    jit_cache.announce_compile(integrate)  # so that the first run does not look hung
    while t < t_end and stats.status == integrator.OK:
        upto = min(n_record, done + per_chunk)
        stop = t_end if upto == n_record else record_t0 + (upto - 1) * record_dt
        piece = recording._replace(t0=record_t0 + done * record_dt, out=out[done:upto])
        options = options._replace(max_steps=int((stop - t) / 2e-8) + 10_000)
        stats.add(integrate(y, t, stop, model.params, options, piece, workspace))
        options = options._replace(first_step=stats.h_last)
        t, done = stop, upto
        if progress is not None:
            progress(min(1.0, (t - t0) / (t_end - t0)))
    return RawRecord(record_t0, record_dt, out, stats, y.copy(), recording.peak)


def averaged_acceleration(x: np.ndarray, dt: float) -> np.ndarray:
    """The acceleration of displacement samples ``x`` (spacing ``dt``) by the fourth-order
    central second difference, at ``x[2:-2]``'s instants:

        a_k = (-x[k-2] + 16 x[k-1] - 30 x[k] + 16 x[k+1] - x[k+2]) / (12 dt^2).

    Since ``x'' = a`` exactly, this is the true acceleration averaged over +-2 dt with the
    weights ``(4 T_1 - T_2) / 3`` (``T_m``: the unit triangle of half-width ``m dt``), so an
    impulse anywhere in the window is counted with its whole area, and the sum of ``a_k
    dt`` over the record is its velocity change. As a filter on a tone of angular frequency
    ``w`` its gain is ``(30 - 32 cos(w dt) + 2 cos(2 w dt)) / (12 (w dt)^2) = 1 - (w
    dt)^4 / 90 + ...`` (-0.02 dB at the record's band edge for oversampling 4), falling
    like ``(w dt)^-2`` above the sampling rate, where a point sample's stays 1
    (Abramowitz & Stegun 25.3.24 for the stencil)."""
    x = np.asarray(x, dtype=float)
    return (-x[:-4] + 16.0 * x[1:-3] - 30.0 * x[2:-2] + 16.0 * x[3:-1] - x[4:]) / (12.0 * dt * dt)


def _with_averaged_accelerations(
    raw: RawRecord, averaged: list[bool], margin: int, dt: float
) -> RawRecord:
    """``raw`` with its recorded displacements of averaged channels turned into
    accelerations (``averaged_acceleration``) and every observable cut to the record
    without the stencil's ``margin`` instants at each end."""
    core = slice(margin, raw.values.shape[0] - margin)
    values = raw.values[core].copy()
    for m, average in enumerate(averaged):
        if average:
            values[:, m] = averaged_acceleration(raw.values[:, m], dt)
    return dataclasses.replace(raw, t0=raw.t0 + margin * dt, values=values)


def _label(scenario: Scenario) -> dict:
    return scenario_label(scenario.faults, scenario.operating.unbalance_n)


def resolved_parameters(model: Model) -> dict:
    """Every input in SI units, as a JSON-serialisable dict."""
    g = model.geometry
    sc = model.scenario
    kin = kinematic_frequencies(g, sc.operating.shaft_speed_hz)
    mass = model.params.bodies.mass
    return {
        "scenario": sc.model_dump(mode="json"),
        # the scenario dump may leave simulation.method out or say ``auto`` (stable run
        # ids): name what the run took here
        "integrator": sc.integrator_method,
        "integrator_rtol": sc.integration_rtol,
        "acceleration_recording": sc.acceleration_recording,
        "geometry": g.to_dict(),
        "masses_kg": {
            "ball": model.masses.ball.mass_kg,
            "inner_ring": float(mass[INNER_X]),
            "outer_ring": float(mass[OUTER_X]),
            "cage": float(mass[CAGE_X]),
            **housing_masses(model.layout, mass),
        },
        "hertz_n_m15": {"inner": model.inner_hertz_n_m15, "outer": model.outer_hertz_n_m15},
        "shaft_speed_hz": sc.operating.shaft_speed_hz,
        "kinematic_hz": {"ftf": kin.ftf, "bpfo": kin.bpfo, "bpfi": kin.bpfi, "bsf": kin.bsf},
        "kinematic_orders": kin.orders,
        "static": {
            "inner_xy_m": model.static.inner_xy_m.tolist(),
            "outer_xy_m": model.static.outer_xy_m.tolist(),
            "max_ball_load_n": float(model.static.outer_contact_n.max()),
        },
    }


def simulate(
    scenario: Scenario,
    scenario_yaml: str = "",
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate ``scenario``; raises ``SimulationError`` if the integration diverges and
    ``ScenarioError`` if the scenario is outside what the model covers.
    ``progress(fraction)`` is called as the integration advances."""
    started = time.perf_counter()
    return simulate_model(build_model(scenario), scenario_yaml, started, progress)


def _channel_signals(
    scenario: Scenario, raw: RawRecord, names: list[str], scales: list[float], n_out: int
) -> dict[str, np.ndarray]:
    """The channels at the sample rate from the integrator-rate record: scaled, through the
    sensor path (``sensor.*``), decimated, with the sensor's white noise."""
    q = scenario.simulation.oversampling
    fs_int = scenario.sensor.sample_rate_hz * q
    signals = {}
    rng = np.random.default_rng([scenario.seed, 0x5E45])
    noise = scenario.sensor.noise
    for m, name in enumerate(names):
        x = raw.values[:, m] * scales[m]
        if name.partition(".")[0] == SENSOR:  # the housing's acceleration, via the path
            x = sensor_signal(
                x,
                fs_int,
                scenario.sensor.path,
                scenario.sensor.noise_floor,
                np.random.default_rng([scenario.seed, 0x5E45, m + 1]),
            )
        y = decimate_record(x, q, n_out)
        channel = parse_channel(name)
        level = (
            noise.accel_rms_m_s2
            if channel.quantity == "acceleration"
            else (noise.disp_rms_m if channel.quantity == "displacement" else 0.0)
        )
        if level > 0:
            y += level * standard_normal(rng, n_out)
        if not np.isfinite(y).all():  # never store NaN samples as a finished run
            raise SimulationError(f"channel {name}: the recorded signal is not finite")
        signals[name] = y
    return signals


def simulate_model(
    model: Model,
    scenario_yaml: str = "",
    started: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Integrate a built ``Model`` and return its record (see ``simulate``)."""
    started = time.perf_counter() if started is None else started
    scenario = model.scenario
    sim = scenario.simulation
    fs = scenario.sensor.sample_rate_hz
    q = sim.oversampling
    fs_int = fs * q
    pad = recording_pad(q)

    names = list(scenario.sensor.channels)
    kinds, indices, scales, averaged = [], [], [], []
    for name in names:
        kind, index, scale = observable(name, model.layout)
        # an acceleration is the derivative of a velocity: record its displacement instead
        average = scenario.acceleration_recording == "averaged" and kind == DERIVATIVE
        if average:
            kind, index = STATE, index - model.layout.n_dof
        kinds.append(kind)
        indices.append(index)
        scales.append(scale)
        averaged.append(average)
    # diagnostics: the cage speed, and the largest contact forces at the step ends
    kinds.append(STATE)
    indices.append(model.layout.vel(CAGE, PHI))
    peaks = np.array([CONTACT_MAX, CONTACT_MAX]), np.array([CONTACT_INNER, CONTACT_OUTER])

    n_out = int(round(sim.duration_s * fs))
    n_int = n_out * q
    # the averaged accelerations' stencil reaches this many instants beyond the record's
    margin = STENCIL_HALF_WIDTH if any(averaged) else 0
    record_t0 = sim.warmup_s - (pad + margin) / fs_int
    t0 = min(0.0, record_t0)
    t_end = record_t0 + (n_int + 2 * (pad + margin) - 1) / fs_int
    raw = integrate_model(
        model,
        t_end,
        record_t0,
        1.0 / fs_int,
        n_int + 2 * (pad + margin),
        np.array(kinds),
        np.array(indices),
        t0=t0,
        progress=progress,
        peaks=peaks,
    )
    if margin:
        raw = _with_averaged_accelerations(raw, averaged, margin, 1.0 / fs_int)
    stats = raw.stats
    if stats.status != integrator.OK:
        raise SimulationError(
            f"the simulation diverged at t = {stats.t_fail:.6g} s: {stats.message}"
            f" (last step {stats.h_last:.3g} s after {stats.n_accepted} steps); check loads,"
            " supports and faults, or tighten simulation.rtol",
            time_s=stats.t_fail,
        )

    signals = _channel_signals(scenario, raw, names, scales, n_out)
    core = slice(pad, pad + n_int)
    n_obs = len(names)
    cage_hz = raw.values[core, n_obs] / (2 * math.pi)
    mean_cage = float(cage_hz.mean())
    wall = time.perf_counter() - started
    diagnostics = Diagnostics(
        mean_cage_speed_hz=mean_cage,
        kinematic_cage_speed_hz=model.kinematic_cage_speed_hz,
        cage_slip=1.0 - mean_cage / model.kinematic_cage_speed_hz,
        max_inner_contact_n=float(raw.peaks[0]),
        max_outer_contact_n=float(raw.peaks[1]),
        rhs_evaluations=stats.n_rhs,
        accepted_steps=stats.n_accepted,
        rejected_steps=stats.n_rejected,
        min_step_s=stats.min_step,
        wall_time_s=wall,
    )
    return SimulationResult(
        sample_rate_hz=fs,
        time_s=np.arange(n_out) / fs,
        signals=signals,
        channels={name: parse_channel(name) for name in names},
        diagnostics=diagnostics,
        label=_label(scenario),
        parameters=resolved_parameters(model),
        scenario_yaml=scenario_yaml,
        extras={"cage_speed_hz": cage_hz[::q].copy()},
    )


def rhs_python(model: Model):
    """The same right-hand side, un-compiled, as ``f(t, y) -> dydt`` for ``solve_ivp``."""
    dydt = np.zeros(model.layout.n_state)
    work = new_workspace(model.layout.n_balls)
    py_rhs = uncompiled_rhs()

    def f(t, y):
        py_rhs(t, y, model.params, dydt, work)
        return dydt.copy()

    return f
