"""Dynamic behaviour of the healthy bearing model (ORACLES.md O2, O5, O7, O8)."""

import math

import numpy as np
import pytest
from conftest import line_amplitude, make_scenario, noise_floor

from bearing_cli.simulation import build_model, simulate

FS = 100_000.0


def test_cage_speed_comes_from_traction():
    """The cage is not driven; its speed comes out of ball-race traction. At a moderate
    load (500 N) it must sit within 2 % of the kinematic FTF (O2's tolerance for traction
    slip), lagging it slightly (the cage drag and the unloaded balls brake it)."""
    r = simulate(make_scenario(operating={"radial_load_n": 500.0}))
    d = r.diagnostics
    print(
        f"cage {d.mean_cage_speed_hz:.3f} Hz, FTF {d.kinematic_cage_speed_hz:.3f} Hz,"
        f" slip {100 * d.cage_slip:.3f} %"
    )
    assert abs(d.cage_slip) < 0.02
    assert d.cage_slip > 0


@pytest.fixture(scope="module")
def compliance_runs():
    """Perfect bearing, fixed radial load, no unbalance: 0.1 s (53 revolutions)."""
    out = {}
    for load in (100.0, 500.0):
        sc = make_scenario(operating={"radial_load_n": load}, simulation={"duration_s": 0.1})
        out[load] = simulate(sc)
    return out


def test_varying_compliance_line_at_ball_pass(compliance_runs):
    """O5: a perfect bearing under a fixed load vibrates at Z x cage speed. The line must
    sit within one FFT bin (10 Hz) of 10 x the *simulated* cage speed and stand at least
    20 dB above the local floor (O5's test); its level must move with the load (O5: the
    amplitude depends strongly on load and clearance) by more than 30 %."""
    levels = {}
    for load, r in compliance_runs.items():
        x = r.signals["outer_ring.accel_x"]
        bpfo = 10 * r.diagnostics.mean_cage_speed_hz
        amp, freq = line_amplitude(x, FS, bpfo, search_hz=30)
        floor = noise_floor(x, FS, bpfo, 400)
        print(
            f"{load:.0f} N: line {amp:.3g} m/s^2 at {freq:.1f} Hz (Z f_c = {bpfo:.1f}),"
            f" floor {floor:.3g}"
        )
        assert abs(freq - bpfo) <= 10.0
        assert 20 * math.log10(amp / floor) > 20
        levels[load] = amp
    ratio = levels[500.0] / levels[100.0]
    assert ratio > 1.3 or ratio < 1 / 1.3


def test_unloaded_balls_carry_their_centrifugal_force():
    """O7: balls outside the load zone press on the outer race with F_c = m_b r omega_c^2
    (10.7 N at 530 Hz), evaluated at the simulated cage speed and orbit radius: 1 %
    (O7's tolerance). Samples are taken where the ball has had no inner contact for 0.3 ms
    so the anti-alias filter's ringing at the load-zone edges is excluded."""
    channels = [f"ball{j}.{q}" for j in range(10) for q in ("inner_force_n", "outer_force_n")]
    sc = make_scenario(operating={"radial_load_n": 200.0}, sensor={"channels": channels})
    r = simulate(sc)
    model = build_model(sc)
    g = model.geometry
    r_orbit = 0.5 * (g.inner_race_radius_m + g.outer_race_radius_m)
    fc = model.masses.ball.mass_kg * r_orbit * (2 * np.pi * r.diagnostics.mean_cage_speed_hz) ** 2
    values = []
    for j in range(10):
        free = r.signals[f"ball{j}.inner_force_n"] < 1e-3
        quiet = np.convolve(free, np.ones(61), mode="same") >= 61  # 0.6 ms of no contact
        values.append(r.signals[f"ball{j}.outer_force_n"][quiet])
    outer = np.concatenate(values)
    assert outer.size > 500
    print(f"unloaded balls: outer contact {outer.mean():.3f} N, F_c {fc:.3f} N")
    assert outer.mean() == pytest.approx(fc, rel=0.01)


def _linear_two_dof_accel(model, direction, force, omega):
    """Outer-ring acceleration amplitude of the linearised 2-DOF model (O8): inner ring on
    the bearing's linearised radial stiffness (finite difference of the quasi-static
    solution), outer ring on its housing spring and damper; both masses from the model."""
    from dataclasses import replace

    from bearing_cli.quasistatic import solve_static

    problem = _problem(model)
    k = direction
    step_n = 1.0
    # stiffness of the bearing between the rings along `direction` at the static point
    base = solve_static(problem)
    pushed = solve_static(replace(problem, inner_force_n=problem.inner_force_n + step_n * k))
    rel0 = base.inner_xy_m - base.outer_xy_m
    rel1 = pushed.inner_xy_m - pushed.outer_xy_m
    k_b = step_n / float(np.dot(rel1 - rel0, k))
    p = model.params
    axis = 0 if abs(k[0]) > 0.5 else 1
    m_i, m_o = p.mass[axis], p.mass[3 + axis]
    k_s, k_h = p.support_stiffness[axis], p.support_stiffness[3 + axis]
    c_h = p.support_damping[3 + axis]
    a = np.array(
        [[k_s + k_b - m_i * omega**2, -k_b], [-k_b, k_b + k_h + 1j * omega * c_h - m_o * omega**2]],
        dtype=complex,
    )
    x = np.linalg.solve(a, np.array([force, 0.0], dtype=complex))
    return omega**2 * abs(x[1]), k_b


def _problem(model):
    """Rebuild the static problem of a model (without unbalance, for linearisation)."""
    from bearing_cli.quasistatic import StaticProblem

    p = model.params
    g = model.geometry
    z = g.n_balls
    load = np.array([p.load_x_n, p.load_y_n])
    psi0 = math.atan2(load[1], load[0])
    r_orbit = 0.5 * (g.inner_race_radius_m + g.outer_race_radius_m)
    cage_w = model.shaft_speed_rad_s * g.inner_race_radius_m / (2 * r_orbit)
    return StaticProblem(
        ball_angles_rad=psi0 + 2 * np.pi * np.arange(z) / z,
        ball_radius_m=g.ball_radius_m,
        inner_race_radius_m=g.inner_race_radius_m,
        outer_race_radius_m=g.outer_race_radius_m,
        inner_hertz_n_m15=model.inner_hertz_n_m15,
        outer_hertz_n_m15=model.outer_hertz_n_m15,
        centrifugal_n=model.masses.ball.mass_kg * r_orbit * cage_w**2,
        ball_weight_n=np.zeros(2),
        inner_force_n=load,
        outer_force_n=np.zeros(2),
        inner_support_n_per_m=p.support_stiffness[0:2],
        outer_support_n_per_m=p.support_stiffness[3:5],
    )


def test_unbalance_line_matches_linear_model_and_scales():
    """O8: a rotating unbalance gives the 1x line with the amplitude of the linearised
    2-DOF model (the model's own masses and linearised stiffnesses) within 5 %, at small
    force under a dominating static load (500 N), and it scales linearly with the force
    within 2 % over 10-50 N. 0.1 s = 53 whole revolutions, so the 530 Hz line sits on a
    bin."""
    omega = 2 * np.pi * 530.0
    amps = {}
    for force in (10.0, 50.0):
        sc = make_scenario(
            operating={"radial_load_n": 500.0, "unbalance_n": force}, simulation={"duration_s": 0.1}
        )
        r = simulate(sc)
        model = build_model(sc)
        for axis, vec in (("x", np.array([1.0, 0.0])), ("y", np.array([0.0, 1.0]))):
            amp, _ = line_amplitude(r.signals[f"outer_ring.accel_{axis}"], FS, 530.0)
            predicted, k_b = _linear_two_dof_accel(model, vec, force, omega)
            print(
                f"F {force:.0f} N, {axis}: 1x {amp:.4g} m/s^2, 2-DOF {predicted:.4g}"
                f" (k_b {k_b:.3g} N/m)"
            )
            assert amp == pytest.approx(predicted, rel=0.05)
            amps[(force, axis)] = amp
    for axis in ("x", "y"):
        assert amps[(50.0, axis)] / amps[(10.0, axis)] == pytest.approx(5.0, rel=0.02)


def test_same_seed_same_signals():
    """Reproducibility: the same scenario and seed give bit-identical signals, sensor noise
    included; another seed changes the noise."""
    sc = make_scenario(sensor={"noise": {"accel_rms_m_s2": 0.5}}, seed=7)
    a, b = simulate(sc), simulate(sc)
    for name in a.signals:
        assert np.array_equal(a.signals[name], b.signals[name])
    c = simulate(make_scenario(sensor={"noise": {"accel_rms_m_s2": 0.5}}, seed=8))
    assert not np.array_equal(a.signals["outer_ring.accel_x"], c.signals["outer_ring.accel_x"])


def test_decimation_is_anti_aliased():
    """The record comes from the dense output at oversampling x the rate, low-passed by a
    linear-phase FIR and decimated: doubling the oversampling (4 -> 8) must leave the
    in-band record unchanged to within 1 % of its RMS: the trajectory is the same (the
    recording does not touch the step sequence); only the interpolation and the filter
    differ. Anything above the output Nyquist folding back would differ between the two."""
    r4 = simulate(make_scenario(simulation={"oversampling": 4}))
    r8 = simulate(make_scenario(simulation={"oversampling": 8}))
    x4 = r4.signals["outer_ring.accel_x"]
    x8 = r8.signals["outer_ring.accel_x"]
    rms = x8.std()
    print(f"RMS difference {np.sqrt(np.mean((x4 - x8) ** 2)) / rms:.2e} of the RMS")
    assert np.sqrt(np.mean((x4 - x8) ** 2)) < 0.01 * rms
