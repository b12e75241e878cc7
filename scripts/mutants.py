"""Curated mutation testing: does the test suite fail when the model is wrong?

Each mutant is one small, meaningful change to the code (a force term with the wrong
sign or magnitude, a filter that no longer filters, an ``fsync`` that does nothing...),
written as (file, anchor text, replacement) with the tests that should catch it. The
script copies the working tree to a temporary folder per worker, applies one mutant at a
time there (numba's cache emptied, or restored from an unmutated warm copy when the
mutated file holds no compiled code other modules inline), runs the named tests with
``pytest -x`` and prints a kill table and ``RESULT killed=<k> of=<n>``.

Anchors are exact text and must occur exactly once (or ``count`` times) in their file:
when the code changes under a mutant the script stops before running anything and names
it, so the list is kept honest as the code moves (``--check`` does only that).

    python scripts/mutants.py                # every mutant, one worker
    nice python scripts/mutants.py -j 2      # two workers (each a copy of the tree)
    python scripts/mutants.py -k kernel.     # mutants whose name contains "kernel."
    python scripts/mutants.py --check        # anchors only
    python scripts/mutants.py --list

General mutation tools (mutmut, cosmic-ray) exist; with a compiled kernel whose cache
must be invalidated by hand and tests that simulate, a curated list is the practical way.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# files whose compiled functions other compiled functions inline (the integrator inlines
# the kernel): after mutating one of them no cached machine code may be reused
COMPILED_SHARED = {
    "bearing_cli/kernel/rhs.py",
    "bearing_cli/kernel/contacts.py",
    "bearing_cli/kernel/surface_terms.py",
    "bearing_cli/layout.py",
    "bearing_cli/integrator.py",
    "bearing_cli/arrow.py",
    "bearing_cli/contact_jacobian.py",
    "bearing_cli/detmath.py",  # its functions are inlined by the kernel and the controller
    "bearing_cli/step_control.py",
}
TIMEOUT_S = 1200


@dataclass(frozen=True)
class Mutant:
    name: str  # area.what
    file: str
    anchor: str
    replacement: str
    tests: tuple[str, ...]
    count: int = 1  # how many times the anchor occurs (all are replaced)
    equivalent: str = ""  # if it is known to behave the same: why


K = "bearing_cli/kernel/rhs.py"  # the passes: supports, loads, sums
KC = "bearing_cli/kernel/contacts.py"  # the force laws and the contact passes
KS = "bearing_cli/kernel/surface_terms.py"  # contact angles and the faults' surface terms
KREF = "tests/test_kernel_reference.py::test_rhs_gives_the_stored_values"
MODEL = "bearing_cli/model.py"
PARAMS = "bearing_cli/parameters.py"
INTEG = "bearing_cli/integrator.py"
SIM = "bearing_cli/simulation.py"
ROS = "bearing_cli/rosenbrock.py"
JAC = "bearing_cli/contact_jacobian.py"
ARROW = "bearing_cli/arrow.py"
TR = "tests/test_rosenbrock.py"
IMEX = "bearing_cli/imex.py"
TI = "tests/test_imex.py"
QS = "bearing_cli/quasistatic.py"
FAULTS = "bearing_cli/faults/local_defect.py"
SPIN = "bearing_cli/faults/spin_axis.py"
BSA = "tests/test_ball_spin_axis.py"
SAFETY = "bearing_cli/dataset/safety.py"
RUNNER = "bearing_cli/runner.py"
IDENT = "bearing_cli/identity.py"
FT = "tests/test_force_terms.py"
SC = "tests/test_sensor_chain.py"
CS = "tests/test_crash_safety.py"
CF = "tests/test_cli_features.py"

MUTANTS: tuple[Mutant, ...] = (
    # --- kernel: every force term -----------------------------------------------------
    Mutant(
        "kernel.hertz_exponent_1",
        KC,
        "return max(k_hertz * d * np.sqrt(d) * (1.0 + chi * delta_rate), 0.0)",
        "return max(k_hertz * d * (1.0 + chi * delta_rate), 0.0)",
        (f"{FT}::test_hertz_contact_force_and_reaction",),
    ),
    Mutant(
        "kernel.hertz_outer_constant_5pc",
        KC,
        "k_hertz = races.inner_hertz_n_m15 if inner else races.outer_hertz_n_m15",
        "k_hertz = races.inner_hertz_n_m15 if inner else 1.05 * races.outer_hertz_n_m15",
        (f"{FT}::test_hertz_contact_force_and_reaction",),
    ),
    Mutant(
        "kernel.race_reaction_missing",
        K,
        "    acc[OUTER_X] -= fx_outer\n",
        "    acc[OUTER_X] -= 0.0 * fx_outer\n",
        (f"{FT}::test_hertz_contact_force_and_reaction",),
    ),
    Mutant(
        "kernel.damping_sign",
        KC,
        "return max(k_hertz * d * np.sqrt(d) * (1.0 + chi * delta_rate), 0.0)",
        "return max(k_hertz * d * np.sqrt(d) * (1.0 - chi * delta_rate), 0.0)",
        (
            f"{FT}::test_hunt_crossley_damping_factor",
            f"{FT}::test_restitution_of_a_ball_dropped_on_the_outer_race",
        ),
    ),
    Mutant(
        "kernel.race_damping_halved",
        KC,
        "    chi = races.hunt_crossley_s_m\n    mu = races.traction_coefficient\n",
        "    chi = 0.5 * races.hunt_crossley_s_m\n    mu = races.traction_coefficient\n",
        (f"{FT}::test_restitution_of_a_ball_dropped_on_the_outer_race",),
    ),
    Mutant(
        "kernel.traction_sign",
        KC,
        "return -mu_max * normal * s / np.sqrt(s * s + s0 * s0), s",
        "return mu_max * normal * s / np.sqrt(s * s + s0 * s0), s",
        (f"{FT}::test_traction_law_value_and_direction",),
    ),
    Mutant(
        "kernel.traction_slip_ratio_doubled",
        KC,
        "return -mu_max * normal * s / np.sqrt(s * s + s0 * s0), s",
        "return -mu_max * normal * s / np.sqrt(s * s + 4.0 * s0 * s0), s",
        (f"{FT}::test_traction_law_value_and_direction",),
    ),
    Mutant(
        "kernel.traction_entrainment_speed",
        KC,
        "ue = max(0.5 * abs(u_sum), min_speed)",
        "ue = max(abs(u_sum), min_speed)",
        (f"{FT}::test_traction_law_value_and_direction",),
    ),
    Mutant(
        "kernel.pocket_play_halved",
        KC,
        "q = hertz_hunt_crossley(k_hertz, e - clearance, delta_rate, chi)",
        "q = hertz_hunt_crossley(k_hertz, e - 0.5 * clearance, delta_rate, chi)",
        (f"{FT}::test_pocket_contact_pushes_the_ball_back_to_its_pocket",),
    ),
    Mutant(
        "kernel.pocket_torque_sign",
        KC,
        "torque[j] = rm * (pc * q * ny - ps * q * nx)",
        "torque[j] = -rm * (pc * q * ny - ps * q * nx)",
        (f"{FT}::test_pocket_contact_pushes_the_ball_back_to_its_pocket",),
    ),
    Mutant(
        "kernel.support_damping_sign",
        K,
        "acc[k] = -bodies.support_stiffness[k] * y[k] - bodies.support_damping[k] * vel[k]",
        "acc[k] = -bodies.support_stiffness[k] * y[k] + bodies.support_damping[k] * vel[k]",
        (f"{FT}::test_supports_are_kelvin_voigt_springs_to_ground",),
    ),
    Mutant(
        "kernel.supports_of_the_inner_ring_only",
        K,
        "    for k in range(FIRST_BALL_DOF):\n        acc[k] = -bodies.support_stiffness[k]",
        "    for k in range(N_BODY_DOF):\n        acc[k] = -bodies.support_stiffness[k]",
        (f"{FT}::test_supports_are_kelvin_voigt_springs_to_ground",),
    ),
    Mutant(
        "kernel.gravity_off_in_the_kernel",
        K,
        "        acc[q + Y] += bodies.mass[q + Y] * loads.gravity_y_m_s2\n",
        "        acc[q + Y] += 0.0 * bodies.mass[q + Y] * loads.gravity_y_m_s2\n",
        (f"{FT}::test_gravity_accelerates_every_body_at_g",),
    ),
    Mutant(
        "kernel.gravity_off_on_the_balls",
        K,
        "weight_y = p.bodies.mass[FIRST_BALL_DOF] * p.loads.gravity_y_m_s2",
        "weight_y = 0.0 * p.bodies.mass[FIRST_BALL_DOF] * p.loads.gravity_y_m_s2",
        (f"{FT}::test_gravity_accelerates_every_body_at_g",),
    ),
    Mutant(
        "kernel.load_reversed",
        K,
        "    acc[INNER_Y] += loads.load_y_n\n",
        "    acc[INNER_Y] -= loads.load_y_n\n",
        (f"{FT}::test_load_and_unbalance_on_the_inner_ring",),
    ),
    Mutant(
        "kernel.unbalance_backward_whirl",
        K,
        "acc[INNER_Y] += loads.unbalance_n * sin_u",
        "acc[INNER_Y] -= loads.unbalance_n * sin_u",
        (f"{FT}::test_load_and_unbalance_on_the_inner_ring",),
    ),
    Mutant(
        "kernel.unbalance_phase_sign",
        K,
        "sin_cos(y[INNER_PHI] + loads.unbalance_phase_rad)",
        "sin_cos(y[INNER_PHI] - loads.unbalance_phase_rad)",
        (f"{FT}::test_load_and_unbalance_on_the_inner_ring",),
    ),
    Mutant(
        "kernel.surface_deviation_sign",
        KC,
        "return dx, dy, d, sign * (d - r_race) + rb + dev",
        "return dx, dy, d, sign * (d - r_race) + rb - dev",
        ("tests/test_faults.py::test_gap_floor_sits_at_the_configured_depth",),
    ),
    # --- kernel: the local defects' surface terms and edge elements ------------------
    Mutant(
        "kernel.race_gap_depth_left_out",
        KS,
        "dev[j] -= depth if over else 0.0",
        "dev[j] -= 0.0",
        ("tests/test_faults.py::test_gap_floor_sits_at_the_configured_depth",),
    ),
    Mutant(
        "kernel.ball_pits_not_searched",
        KC,
        "        elif body >= FIRST_BALL_BODY:\n",
        "        elif False:\n",
        ("tests/test_ball_defect_edges.py",),
    ),
    Mutant(
        "kernel.edge_pass_ring_cosines_left_out",
        KC,
        "sin_cos(phi) if elements_act else (0.0, 1.0)",
        "(0.0, 1.0)",
        (KREF,),
    ),
    Mutant(
        "kernel.ball_spin_torque_sign",
        K,
        "rb * (work[OUTER_ROWS + RACE_FT, j] - work[INNER_ROWS + RACE_FT, j])",
        "rb * (work[OUTER_ROWS + RACE_FT, j] + work[INNER_ROWS + RACE_FT, j])",
        ("tests/test_dynamics.py::test_cage_speed_comes_from_traction",),
    ),
    # --- centrifugal force and the orbit (inertial frame: they come from the start) -----
    Mutant(
        "start.centrifugal_force_left_out",
        MODEL,
        "centrifugal_n=ball_m * r_orbit * (cage_w * cage_w),",
        "centrifugal_n=0.0 * ball_m * r_orbit * (cage_w * cage_w),",
        (f"{FT}::test_static_start_balances_the_kernel_forces",),
    ),
    Mutant(
        "start.ball_orbit_reversed",
        MODEL,
        "        y0[layout.vel(b, X)] = -cage_w * y\n        y0[layout.vel(b, Y)] = cage_w * x\n",
        "        y0[layout.vel(b, X)] = cage_w * y\n        y0[layout.vel(b, Y)] = -cage_w * x\n",
        (f"{FT}::test_start_is_on_the_kinematic_orbit",),
    ),
    # --- the static start ----------------------------------------------------------------
    Mutant(
        "start.unbalance_left_out",
        MODEL,
        "inner_force_n=load + unbalance + mass[layout.pos(INNER_RING, X)] * gravity,",
        "inner_force_n=load + mass[layout.pos(INNER_RING, X)] * gravity,",
        (f"{FT}::test_static_start_balances_the_kernel_forces",),
    ),
    Mutant(
        "start.balls_seated_not_balanced",
        QS,
        "            radii = np.sqrt(xy[:, 0] * xy[:, 0] + xy[:, 1] * xy[:, 1])\n",
        "            radii = p.outer_race_radius_m - p.ball_radius_m + seat"
        " + _dot(e, rings[2:] * 1e-6)\n",
        ("tests/test_quasistatic.py::test_cwru_start_takes_the_joint_solve",),
    ),
    Mutant(
        "start.ball_weight_left_out",
        QS,
        "    push = p.centrifugal_n + _dot(e, p.ball_weight_n)\n",
        "    push = p.centrifugal_n + 0.0 * _dot(e, p.ball_weight_n)\n",
        (f"{FT}::test_static_start_balances_the_kernel_forces",),
    ),
    Mutant(
        "start.outer_ring_weight_left_out",
        MODEL,
        "outer_force_n=mass[layout.pos(OUTER_RING, X)] * gravity + outer_support.extra_force_n,",
        "outer_force_n=0.0 * gravity + outer_support.extra_force_n,",
        (f"{FT}::test_static_start_balances_the_kernel_forces",),
    ),
    # --- the integrator: step control and dense output -----------------------------------
    Mutant(
        "integrator.error_estimate_coefficient",
        INTEG,
        "E1, E3, E4, E5, E6, E7 = (-71 / 57600,",
        "E1, E3, E4, E5, E6, E7 = (-71 / 5760,",
        ("tests/test_integrator.py::test_agrees_with_solve_ivp",),
    ),
    Mutant(
        "integrator.accepts_large_errors",
        INTEG,
        "        if en <= 1.0:\n",
        "        if en <= 1e3:\n",
        (f"{FT}::test_the_integrator_resolves_an_impact",),
    ),
    Mutant(
        "integrator.controller_exponent",
        INTEG,
        "EXPONENT = step_control.pi_exponent(4)",
        "EXPONENT = step_control.pi_exponent(4) - 0.15",
        ("tests/test_integrator.py",),
    ),
    Mutant(
        "integrator.dense_output_last_stage_term",
        INTEG,
        "w7 = P[5, 1] * q2 + P[5, 2] * q3 + P[5, 3] * q4",
        "w7 = P[5, 1] * q2 + P[5, 2] * q3",
        ("tests/test_integrator.py::test_dense_output_follows_a_damped_oscillator_between_steps",),
    ),
    Mutant(
        "integrator.dense_output_time",
        INTEG,
        "theta = min(1.0, (t_rec - t) / h)",
        "theta = min(1.0, (t_rec - t) / h + 0.05)",
        ("tests/test_integrator.py::test_dense_output_follows_a_damped_oscillator_between_steps",),
    ),
    # --- the implicit integrator (simulation.method: ros34pw2) ----------------------------
    Mutant(
        "rosenbrock.tableau_b3",
        ROS,
        "-1.2232505839045147e00, 1.5452602553351020e00, GAMMA])",
        "-1.2232505839045147e00, 1.5352602553351020e00, GAMMA])",
        (f"{TR}::test_third_order_with_any_jacobian",),
    ),
    Mutant(
        "rosenbrock.error_estimate_100x_small",
        ROS,
        "en = error_norm(y, y_new, err, atol, rtol)",
        "en = 0.01 * error_norm(y, y_new, err, atol, rtol)",
        ("tests/test_method_agreement.py::test_band_limited_rms_agrees",),
    ),
    Mutant(
        "rosenbrock.hermite_end_slope_dropped",
        ROS,
        "w_f1 = h * (th3 - th2)",
        "w_f1 = 0.0 * h * (th3 - th2)",
        (f"{TR}::test_converges_to_the_reference_trajectory",),
    ),
    # --- the IMEX integrator (simulation.method: ark436l2sa) ------------------------------
    Mutant(
        "imex.explicit_a43",
        IMEX,
        "    9408046702089 / 11113171139209,",
        "    9408046702089 / 11113171139209 * 1.01,",
        (f"{TI}::test_fourth_order_with_a_coupled_implicit_block",),
    ),
    Mutant(
        "imex.implicit_diagonal_dropped",
        IMEX,
        "m00 = 1.0 + hg * g[0, 0, j]",
        "m00 = 1.0 + 0.0 * hg * g[0, 0, j]",
        (f"{TI}::test_stiff_transient_decays",),
    ),
    Mutant(
        "imex.embedded_equals_solution",
        IMEX,
        "E = B - B_HAT",
        "E = 0.0 * (B - B_HAT)",
        (f"{TI}::test_embedded_estimate_is_third_order",),
    ),
    Mutant(
        "contact_jacobian.normal_stiffness_low",
        JAC,
        "k_n = 1.5 * q / delta",
        "k_n = 1.0 * q / delta",
        (f"{TR}::test_jacobian_holds_the_stiff_part_of_the_forces",),
        count=2,
    ),
    Mutant(
        "arrow.schur_update_sign",
        ARROW,
        "s[r, col] -= e0 * gain[0, col] + e1 * gain[1, col] + e2 * gain[2, col]",
        "s[r, col] += e0 * gain[0, col] + e1 * gain[1, col] + e2 * gain[2, col]",
        (f"{TR}::test_arrow_solve_matches_a_dense_solve",),
    ),
    # --- fault geometry -------------------------------------------------------------------
    Mutant(
        "faults.width_halved",
        FAULTS,
        "            self.width_mm * 1e-3,\n            re,\n",
        "            self.width_mm * 0.5e-3,\n            re,\n",
        ("tests/test_faults.py::test_kernel_race_contact_vanishes_over_the_gap_window",),
    ),
    Mutant(
        "faults.depth_halved",
        FAULTS,
        "depth = THROUGH_DEPTH_M if self.depth_um is None else self.depth_um * 1e-6",
        "depth = THROUGH_DEPTH_M if self.depth_um is None else self.depth_um * 0.5e-6",
        ("tests/test_faults.py::test_gap_floor_sits_at_the_configured_depth",),
    ),
    Mutant(
        "faults.edge_radius_doubled",
        FAULTS,
        "        re = self.edge_radius_mm * 1e-3\n        centre",
        "        re = self.edge_radius_mm * 2e-3\n        centre",
        (
            "tests/test_faults.py::test_kernel_drop_converges_to_the_sharp_edge_drop_as_edges_sharpen",
        ),
    ),
    Mutant(
        "faults.position_offset",
        FAULTS,
        '        centre = math.radians(self.position_deg)\n        if self.shape == "pit":',
        '        centre = math.radians(self.position_deg + 1.0)\n        if self.shape == "pit":',
        ("tests/test_faults.py::test_gap_and_edge_arrays",),
    ),
    Mutant(
        "faults.ball_index_next_ball",
        FAULTS,
        "            row = Surface.BALL + self.ball_index\n"
        "            body = FIRST_BALL_BODY + self.ball_index\n",
        "            row = Surface.BALL + (self.ball_index + 1) % g.n_balls\n"
        "            body = FIRST_BALL_BODY + (self.ball_index + 1) % g.n_balls\n",
        ("tests/test_faults.py::test_gap_and_edge_arrays",),
    ),
    # --- the wandering spin axis of a ball defect, the rotor on the inner ring -----------
    Mutant(
        "faults.spin_axis_chord_square_root",
        SPIN,
        "return width_m * np.sqrt(np.sqrt(np.maximum(x, 0.0)))",
        "return width_m * np.sqrt(np.maximum(x, 0.0))",
        (f"{BSA}::test_chord_is_the_pit_on_the_centre_line_and_vanishes_at_the_track_edge",),
    ),
    Mutant(
        "faults.spin_axis_track_without_the_pit",
        SPIN,
        "return a[0] + 0.5 * width_m, a[1] + 0.5 * width_m",
        "return a[0], a[1]",
        (f"{BSA}::test_stationary_duty_cycle_is_the_track_share_of_the_sphere",),
    ),
    Mutant(
        "faults.spin_axis_step_half_as_wide",
        SPIN,
        "k = langevin_kappa(detmath.exp(-2.0 * diffusion_per_step))",
        "k = langevin_kappa(detmath.exp(-diffusion_per_step))",
        (f"{BSA}::test_axis_forgets_its_direction_as_brownian_motion_on_the_sphere",),
    ),
    Mutant(
        "start.rotor_mass_left_out",
        PARAMS,
        "m = m + structure.inner_ring.rotor_mass_kg",
        "m = m + 0.0",
        ("tests/test_rotor_mass.py::test_ring_with_rotor_rings_at_the_two_mass_chain_frequency",),
    ),
    # --- the sensor chain ----------------------------------------------------------------
    Mutant(
        "sensor.fir_cutoff_at_nyquist",
        SIM,
        "cutoff = 0.5 * (1.0 + PASSBAND) * nyq_out",
        "cutoff = 0.99 * nyq_out",
        (f"{SC}::test_tone_above_the_output_nyquist_comes_out_80_db_down",),
    ),
    Mutant(
        "sensor.no_antialias_filter",
        SIM,
        "    y = signal.resample_poly(x, 1, q, window=antialias_filter(q))\n",
        "    y = np.asarray(x)[::q]\n",
        (f"{SC}::test_tone_above_the_output_nyquist_comes_out_80_db_down",),
    ),
    Mutant(
        "sensor.record_shifted_one_sample",
        SIM,
        "    start = pad // q\n",
        "    start = pad // q + 1\n",
        (f"{SC}::test_in_band_tone_passes_within_0_1_db_and_on_time",),
    ),
    Mutant(
        "sensor.noise_level_halved",
        SIM,
        "y += level * standard_normal(rng, n_out)",
        "y += 0.5 * level * standard_normal(rng, n_out)",
        (f"{SC}::test_sensor_noise_is_white_at_the_configured_rms",),
    ),
    Mutant(
        "sensor.noise_held_between_samples",
        SIM,
        "y += level * standard_normal(rng, n_out)",
        "y += level * np.repeat(standard_normal(rng, n_out // 2 + 1), 2)[:n_out]",
        (f"{SC}::test_sensor_noise_is_white_at_the_configured_rms",),
    ),
    Mutant(
        "sensor.cage_speed_in_rad_s",
        "bearing_cli/channels.py",
        "return STATE, layout.vel(CAGE, 2), 1.0 / (2 * math.pi)",
        "return STATE, layout.vel(CAGE, 2), 1.0",
        (f"{SC}::test_speed_channels_are_in_hertz",),
    ),
    Mutant(
        "sensor.ball_spin_in_rad_s",
        "bearing_cli/channels.py",
        "return STATE, layout.vel(FIRST_BALL_BODY + j, 2), 1.0 / (2 * math.pi)",
        "return STATE, layout.vel(FIRST_BALL_BODY + j, 2), 1.0",
        (f"{SC}::test_speed_channels_are_in_hertz",),
    ),
    # --- features: each family -----------------------------------------------------------
    Mutant(
        "features.kurtosis_excess",
        "bearing_cli/features/time_domain.py",
        "return _ratio(float(np.mean(d2 * d2)), m2 * m2)",
        "return _ratio(float(np.mean(d2 * d2)), m2 * m2) - 3.0",
        ("tests/test_features_time.py",),
    ),
    Mutant(
        "features.clearance_factor_power",
        "bearing_cli/features/time_domain.py",
        "return _ratio(peak(x), float(np.mean(np.sqrt(np.abs(x)))) ** 2)",
        "return _ratio(peak(x), float(np.mean(np.sqrt(np.abs(x)))))",
        ("tests/test_features_time.py",),
    ),
    Mutant(
        "features.spectrum_scaling",
        "bearing_cli/features/spectral.py",
        "amp = np.abs(sp_fft.rfft(x * w)) * (2.0 / w.sum())",
        "amp = np.abs(sp_fft.rfft(x * w)) * (2.0 / np.sqrt(w.size * (w * w).sum()))",
        ("tests/test_features_spectral.py",),
    ),
    Mutant(
        "features.envelope_scaling",
        "bearing_cli/features/envelope.py",
        "Z[: seg.shape[0]] = 2.0 * seg",
        "Z[: seg.shape[0]] = seg",
        ("tests/test_features_envelope.py",),
    ),
    Mutant(
        "features.spectral_kurtosis_offset",
        "bearing_cli/features/kurtogram.py",
        "out[i] = (s4 / count) / (m2 * m2) - 2.0",
        "out[i] = (s4 / count) / (m2 * m2) - 1.0",
        ("tests/test_features_envelope.py",),
    ),
    Mutant(
        "features.generalised_norm_root",
        "bearing_cli/features/norms.py",
        "return float(_mean_power(a, float(p)) ** (1.0 / p))",
        "return float(_mean_power(a, float(p)) ** (1.0 / (p + 1.0)))",
        ("tests/test_features_time.py",),
    ),
    Mutant(
        "features.derivative_phase",
        "bearing_cli/features/norms.py",
        "gain = w**alpha * np.exp(0.5j * np.pi * alpha)",
        "gain = w**alpha * np.exp(-0.5j * np.pi * alpha)",
        ("tests/test_features_time.py",),
    ),
    # --- learning: the training guard, the feature choice, the figures ----------------
    Mutant(
        "learn.training_guard_off",
        "bearing_cli/learn/model.py",
        "        if real.any():",
        "        if False:",
        ("tests/test_learn.py",),
    ),
    Mutant(
        "learn.patterns_ignored",
        "bearing_cli/learn/model.py",
        "[c[len(prefix) :] for c in table.columns if c.startswith(prefix)], patterns",
        "[c[len(prefix) :] for c in table.columns if c.startswith(prefix)]",
        ("tests/test_learn.py",),
    ),
    Mutant(
        "learn.balanced_is_overall",
        "bearing_cli/learn/evaluate.py",
        'return float(per.mean()) if len(per) else float("nan")',
        "return self.accuracy",
        ("tests/test_learn.py",),
    ),
    # --- the dataset ------------------------------------------------------------------
    Mutant(
        "dataset.fsync_is_a_no_op",
        SAFETY,
        "        os.fsync(fd)\n",
        "        pass\n",
        (f"{CS}::test_every_part_the_dataset_and_their_directories_are_fsynced",),
    ),
    Mutant(
        "dataset.fsync_after_the_rename",
        SAFETY,
        "    fsync_path(tmp)\n    os.replace(tmp, final)\n",
        "    os.replace(tmp, final)\n    fsync_path(final)\n",
        (f"{CS}::test_every_part_the_dataset_and_their_directories_are_fsynced",),
    ),
    Mutant(
        "dataset.directory_not_fsynced",
        SAFETY,
        '    fsync_path(final.parent if str(final.parent) else Path("."))\n',
        "    pass\n",
        (f"{CS}::test_every_part_the_dataset_and_their_directories_are_fsynced",),
    ),
    Mutant(
        "dataset.output_written_in_place",
        SAFETY,
        "    tmp = tmp_name(final)\n",
        "    tmp = final\n",
        (f"{CS}::test_every_part_the_dataset_and_their_directories_are_fsynced",),
    ),
    Mutant(
        "dataset.lock_not_taken",
        SAFETY,
        "            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)\n",
        "            pass\n",
        ("tests/test_store.py::test_lock_is_exclusive", "tests/test_locks.py"),
    ),
    Mutant(
        "dataset.parts_not_reused",
        "bearing_cli/dataset/shards.py",
        "    found = read_parts(output)\n",
        "    found = {}\n",
        (f"{CS}::test_resume_simulates_only_the_runs_without_a_part",),
    ),
    Mutant(
        "dataset.parts_left_behind",
        RUNNER,
        "        dataset.remove_parts(self.output)\n        dataset.shards.remove_unreferenced",
        "        dataset.shards.remove_unreferenced",
        (f"{CS}::test_resume_simulates_only_the_runs_without_a_part",),
    ),
    Mutant(
        "dataset.feature_rows_dropped_by_a_sweep",
        "bearing_cli/dataset/assembly.py",
        "        if previous is not None:\n            carry_current_rows(",
        "        if False:\n            carry_current_rows(",
        (f"{CF}::test_a_sweep_that_rewrites_the_dataset_keeps_the_current_feature_rows",),
    ),
    Mutant(
        "dataset.stale_feature_rows_carried",
        "bearing_cli/dataset/feature_rows.py",
        "rid in run_attrs and fp == fingerprint(run_attrs[rid])\n",
        "rid in run_attrs\n",
        (f"{CF}::test_a_sweep_that_rewrites_the_dataset_keeps_the_current_feature_rows",),
    ),
    Mutant(
        "rosenbrock.coefficients_by_blas",
        "bearing_cli/rosenbrock.py",
        "A, C, M, E = _transformed_coefficients()\n",
        "_GI = np.linalg.inv(_GAMMA)\nA, C, M, E = (_ALPHA @ _GI, np.diag(1.0 / np.diag(_GAMMA))"
        " - _GI, _B @ _GI, (_B - _B_HAT) @ _GI)\n",
        (f"{TR}::test_coefficients_are_the_tableau_transformed_exactly",),
    ),
    Mutant(
        "dataset.ids_ignore_the_seed",
        IDENT,
        '        parts = {**self._parts, "seed": canonical_json(seed)}\n',
        "        parts = dict(self._parts)\n",
        ("tests/test_sweep.py",),
    ),
    Mutant(
        "dataset.ids_from_python_hash",
        IDENT,
        "        return hashlib.sha256(text.encode()).hexdigest()[:16]\n",
        '        return format(hash(text) & (2**64 - 1), "016x")\n',
        ("tests/test_sweep.py::test_ids_are_stable_across_processes",),
    ),
    Mutant(
        "simulation.averaged_stencil_second_order",
        SIM,
        "-x[:-4] + 16.0 * x[1:-3] - 30.0 * x[2:-2] + 16.0 * x[3:-1] - x[4:]",
        "12.0 * (x[1:-3] - 2.0 * x[2:-2] + x[3:-1])",
        ("tests/test_averaged_acceleration.py",),
    ),
    Mutant(
        "simulation.averaged_acceleration_sampled_anyway",
        SIM,
        'average = scenario.acceleration_recording == "averaged" and kind == DERIVATIVE',
        "average = False",
        ("tests/test_averaged_acceleration.py",),
    ),
    Mutant(
        "preload.equivalent_squeeze_carries_the_whole_contact_load",
        "bearing_cli/preload.py",
        "x = q * detmath.cos(alpha) / k_n",
        "x = q / k_n",
        ("tests/test_preload.py",),
    ),
    Mutant(
        "preload.free_contact_angle_without_the_clearance",
        "bearing_cli/preload.py",
        "return 2.0 * detmath.asin(math.sqrt(max(g.clearance_m, 0.0) / (4.0 * a0)))",
        "return 0.0",
        ("tests/test_preload.py",),
    ),
    Mutant(
        "pit.kernel_ignores_the_pit",
        "bearing_cli/kernel/contacts.py",
        "k_contact = k_hertz * factor[j] * pit_left[j]",
        "k_contact = k_hertz * factor[j]",
        ("tests/test_pit.py",),
    ),
    Mutant(
        "pit.strip_without_the_pressure_beyond_its_chord",
        "bearing_cli/pit.py",
        "strip = c * np.sqrt(np.maximum(r2 - c * c, 0.0)) + r2 * detmath.asin_array(",
        "strip = 0.0 * c * np.sqrt(np.maximum(r2 - c * c, 0.0)) + r2 * detmath.asin_array(",
        ("tests/test_pit.py",),
    ),
    Mutant(
        "pit.diameter_taken_for_the_radius",
        "bearing_cli/faults/local_defect.py",
        "arrays.add_pit(surface, centre, 0.5 * self.width_mm * 1e-3)",
        "arrays.add_pit(surface, centre, self.width_mm * 1e-3)",
        ("tests/test_pit.py",),
    ),
    Mutant(
        "dataset.seeds_ignore_the_repeat",
        IDENT,
        """f'{{"base_seed":{canonical_json(self._base_seed)},"repeat":{repeat},'""",
        """f'{{"base_seed":{canonical_json(self._base_seed)},"repeat":0,'""",
        ("tests/test_sweep.py",),
    ),
    # --- session 16: the model build, the designs and the real-data reader --------------
    Mutant(
        "geometry.bsf_without_the_square",
        "bearing_cli/geometry.py",
        "bsf=0.5 * shaft_hz * g.pitch_diameter_m / g.ball_diameter_m * (1.0 - gamma * gamma),",
        "bsf=0.5 * shaft_hz * g.pitch_diameter_m / g.ball_diameter_m * (1.0 - gamma),",
        ("tests/test_geometry.py",),
    ),
    Mutant(
        "geometry.ball_inertia_of_a_cylinder",
        "bearing_cli/geometry.py",
        "ball = BodyInertia(ball_mass, 0.4 * ball_mass * (rb * rb))",
        "ball = BodyInertia(ball_mass, 0.5 * ball_mass * (rb * rb))",
        ("tests/test_geometry.py",),
    ),
    Mutant(
        "geometry.centrifugal_force_at_the_outer_race",
        "bearing_cli/geometry.py",
        "return ball_mass_kg(g) * g.pitch_radius_m * (w * w)",
        "return ball_mass_kg(g) * g.outer_race_radius_m * (w * w)",
        ("tests/test_geometry.py",),
    ),
    Mutant(
        "hertz.outer_race_convex",
        "bearing_cli/hertz.py",
        "rho_21 = -2.0 / dw * gamma / (1.0 + gamma)",
        "rho_21 = 2.0 / dw * gamma / (1.0 + gamma)",
        ("tests/test_hertz.py",),
    ),
    Mutant(
        "hertz.modulus_without_poisson",
        "bearing_cli/hertz.py",
        "return young_pa / (1.0 - poisson * poisson)",
        "return young_pa",
        ("tests/test_hertz.py",),
    ),
    Mutant(
        "sampling.loguniform_drawn_uniform",
        "bearing_cli/sampling.py",
        "values = detmath.exp_array(lo + np.asarray(u, dtype=float) * (hi - lo))",
        "values = self.low + np.asarray(u, dtype=float) * (self.high - self.low)",
        ("tests/test_sampling.py",),
    ),
    Mutant(
        "sampling.integer_never_high",
        "bearing_cli/sampling.py",
        "count = self.high - self.low + 1\n",
        "count = self.high - self.low\n",
        ("tests/test_sampling.py",),
    ),
    Mutant(
        "sampling.lhs_drawn_iid",
        "bearing_cli/sampling.py",
        'if self.method == "random":',
        'if self.method in ("random", "lhs"):',
        ("tests/test_sampling.py",),
    ),
    Mutant(
        "surfaces.slope_without_the_order",
        "bearing_cli/surfaces.py",
        "return _profile_sums(profile, theta, np.zeros_like(a), a * profile.orders)",
        "return _profile_sums(profile, theta, np.zeros_like(a), a)",
        ("tests/test_surfaces.py",),
    ),
    Mutant(
        # (the coupling's sign would be an equivalent mutant: it enters det(K - w^2 M) squared)
        "housing.chain_housing_without_the_ring_spring",
        "bearing_cli/housing.py",
        "stiff = np.array([[k_ring, -k_ring], [-k_ring, k_ring + k_housing]])",
        "stiff = np.array([[k_ring, -k_ring], [-k_ring, k_housing]])",
        ("tests/test_housing.py",),
    ),
    Mutant(
        "sensor.mode_filter_not_prewarped",
        "bearing_cli/sensor_path.py",
        "return 2 * rate_hz * s / c",
        "return 2 * math.pi * frequency_hz + 0.0 * s / c",
        ("tests/test_sensor_path.py",),
    ),
    Mutant(
        "sensor.path_response_mode_damping_doubled",
        "bearing_cli/sensor_path.py",
        "m.gain * 2 * m.damping_ratio * w * s / (s * s + 2 * m.damping_ratio * w * s + w * w)",
        "m.gain * 4 * m.damping_ratio * w * s / (s * s + 4 * m.damping_ratio * w * s + w * w)",
        ("tests/test_sensor_path.py",),
    ),
    Mutant(
        "realdata.cwru_rpm_from_the_table_only",
        "bearing_cli/realdata/cwru.py",
        "speed = float(np.asarray(mat[rpm_key]).squeeze()) if rpm_key in mat else info.rpm",
        "speed = info.rpm",
        ("tests/test_realdata.py",),
    ),
    Mutant(
        "realdata.cwru_signals_in_g",
        "bearing_cli/realdata/cwru.py",
        "signals = {CHANNEL_NAMES[e]: raw[e] * G for e in order}",
        "signals = {CHANNEL_NAMES[e]: raw[e] for e in order}",
        ("tests/test_realdata.py",),
    ),
    Mutant(
        "step_control.pi_memory_inverted",
        "bearing_cli/step_control.py",
        "/ pow_fast(err_old, BETA) / SAFETY",
        "* pow_fast(err_old, BETA) / SAFETY",
        ("tests/test_step_control.py",),
    ),
    Mutant(
        "detmath.sin_cos_reduction_second_part",
        "bearing_cli/detmath.py",
        "PIO2_2 = 6.077100506303966e-11",
        "PIO2_2 = 6.077100506303966e-11 * (1.0 + 1e-9)",
        ("tests/test_detmath.py",),
    ),
    Mutant(
        "identity.ids_depend_on_key_order",
        IDENT,
        "obj, sort_keys=True, separators=",
        "obj, sort_keys=False, separators=",
        ("tests/test_sweep.py",),
    ),
    Mutant(
        "input.duplicate_yaml_keys_accepted",
        "bearing_cli/yamlio.py",
        "                if first is not key_node:\n",
        "                if False and first is not key_node:\n",
        ("tests/test_input_files.py",),
    ),
    Mutant(
        # (``duration_s >= 0`` in place of ``> 0`` is refused anyway, by the record's
        # sample count: near-equivalent, so the mutant is the typo that goes unnoticed)
        "input.unknown_scenario_keys_ignored",
        "bearing_cli/spec.py",
        'model_config = ConfigDict(extra="forbid", validate_default=True)',
        'model_config = ConfigDict(extra="ignore", validate_default=True)',
        ("tests/test_input_fields.py", "tests/test_input_files.py"),
    ),
    Mutant(
        "sweep.repeats_collapsed",
        "bearing_cli/sweep.py",
        "        for r in range(repeats):\n            seed = point_json.seed(r)\n",
        "        for r in range(min(repeats, 1)):\n            seed = point_json.seed(r)\n",
        ("tests/test_sweep.py",),
    ),
    Mutant(
        "features.skewness_sign",
        "bearing_cli/features/time_domain.py",
        "return _ratio(float(np.mean(d * d * d)), m2**1.5)",
        "return _ratio(-float(np.mean(d * d * d)), m2**1.5)",
        ("tests/test_features_time.py",),
    ),
    Mutant(
        "features.line_amplitude_without_the_enbw",
        "bearing_cli/features/spectral.py",
        "return float(np.sqrt(power / HANN_ENBW_BINS)), float(freqs[k])",
        "return float(np.sqrt(power)), float(freqs[k])",
        ("tests/test_features_spectral.py",),
    ),
    Mutant(
        "features.noise_floor_mean_taken_for_the_median",
        "bearing_cli/features/spectral.py",
        "mean_power = float(np.median(seg[keep])) / np.log(2.0)",
        "mean_power = float(np.median(seg[keep]))",
        ("tests/test_features_spectral.py",),
    ),
    Mutant(
        "features.band_energy_nyquist_bin_dropped",
        "bearing_cli/features/spectral.py",
        "        mask |= freqs == freqs[-1]\n",
        "        mask &= freqs != freqs[-1]\n",
        ("tests/test_features_spectral.py",),
    ),
    Mutant(
        "calibrate.tone_power_with_the_floor",
        "bearing_cli/calibrate.py",
        "power = float(np.sum(psd[lo:hi] - broadband[lo:hi]) * df)",
        "power = float(np.sum(psd[lo:hi]) * df)",
        ("tests/test_calibrate.py",),
    ),
    Mutant(
        "calibrate.fit_mode_damping_halved",
        "bearing_cli/calibrate.py",
        "two_zeta_w = 2 * zeta[None, :] * w",
        "two_zeta_w = zeta[None, :] * w",
        ("tests/test_calibrate.py",),
    ),
    Mutant(
        "dask.killed_runs_not_retried_alone",
        "bearing_cli/dask_backend.py",
        "for attempt in range(2, self.max_tries + 1):",
        "for attempt in range(2, 2):",
        ("tests/test_dask_backend.py",),
    ),
    Mutant(
        "labels.inactive_faults_counted",
        "bearing_cli/faults/labels.py",
        "active = [f for f in faults if f.is_active()]",
        "active = list(faults)",
        ("tests/test_fault_kinds.py", "tests/test_faults.py"),
    ),
    Mutant(
        "labels.unbalance_not_labelled",
        "bearing_cli/faults/labels.py",
        "    if unbalance_n > 0:\n        types.append",
        "    if unbalance_n > 1e300:\n        types.append",
        ("tests/test_fault_kinds.py", "tests/test_faults.py"),
    ),
    Mutant(
        "step_control.sliver_called_a_collapse",
        "bearing_cli/step_control.py",
        "return h < h_min and t < t_end",
        "return h < h_min",
        (
            "tests/test_integrator.py::test_a_sliver_left_before_the_end_is_stepped_not_called_a_collapse",
        ),
    ),
    Mutant(
        "kernel.pocket_reaction_missing_on_the_cage",
        K,
        "    acc[CAGE_X] += fx_pocket\n",
        "    acc[CAGE_X] += 0.0 * fx_pocket\n",
        (f"{FT}::test_pocket_contact_pushes_the_ball_back_to_its_pocket",),
    ),
    Mutant(
        "integrator.first_same_as_last_from_the_wrong_stage",
        INTEG,
        "k1[i] = k7[i]  # first same as last",
        "k1[i] = k6[i]  # first same as last",
        ("tests/test_integrator.py::test_agrees_with_solve_ivp",),
    ),
    Mutant(
        "imex.implicit_solve_with_twice_gamma",
        IMEX,
        "factor_stages(g, h * GAMMA, solve)",
        "factor_stages(g, 2.0 * h * GAMMA, solve)",
        (f"{TI}::test_integrate_takes_the_step_the_model_problems_check",),
    ),
)


# --- running ------------------------------------------------------------------------------
class AnchorError(RuntimeError):
    pass


def check_anchors(mutants, root: Path = ROOT) -> None:
    """Every anchor occurs exactly ``count`` times in its file, and the named test files
    exist; raises ``AnchorError`` naming every mutant that no longer fits the code."""
    problems = []
    for m in mutants:
        path = root / m.file
        if not path.is_file():
            problems.append(f"{m.name}: {m.file} does not exist")
            continue
        n = path.read_text().count(m.anchor)
        if n != m.count:
            problems.append(f"{m.name}: anchor found {n} times in {m.file}, expected {m.count}")
        for t in m.tests:
            if not (root / t.split("::")[0]).is_file():
                problems.append(f"{m.name}: test file {t.split('::')[0]} does not exist")
    if problems:
        raise AnchorError("mutants that no longer match the code:\n  " + "\n  ".join(problems))


def _tracked_files(root: Path) -> list[str]:
    out = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard"],
        cwd=root,
        capture_output=True,
        text=True,
        check=True,
    )
    return [f for f in out.stdout.splitlines() if (root / f).is_file()]


class Workspace:
    """A copy of the working tree, its numba cache, and a warm copy of that cache."""

    def __init__(self, root: Path, base: Path):
        self.root = root
        self.dir = Path(tempfile.mkdtemp(prefix="mutant-", dir=base))
        for f in _tracked_files(root):
            dst = self.dir / f
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(root / f, dst)
        self.cache = self.dir / ".numba-cache"
        self.warm = base / (self.dir.name + "-warm-cache")  # outside the tree's globs

    def env(self) -> dict[str, str]:
        env = dict(os.environ)
        env["PYTHONPATH"] = str(self.dir) + os.pathsep + env.get("PYTHONPATH", "")
        env["NUMBA_CACHE_DIR"] = str(self.cache)
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        env.pop("PYTEST_ADDOPTS", None)
        return env

    def _clear_cache(self) -> None:
        shutil.rmtree(self.cache, ignore_errors=True)
        for p in list(self.dir.rglob("*.nbi")) + list(self.dir.rglob("*.nbc")):
            p.unlink()  # caches beside the sources (numba's default without the variable)

    def check_import(self) -> None:
        out = subprocess.run(
            [sys.executable, "-c", "import bearing_cli; print(bearing_cli.__file__)"],
            cwd=self.dir,
            env=self.env(),
            capture_output=True,
            text=True,
            check=True,
        )
        if not out.stdout.strip().startswith(str(self.dir)):
            raise RuntimeError(
                f"the copy imports bearing_cli from {out.stdout.strip()}, not from {self.dir}"
            )

    def pytest(self, tests, timeout=TIMEOUT_S):
        cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
        started = time.perf_counter()
        try:
            out = subprocess.run(
                cmd, cwd=self.dir, env=self.env(), capture_output=True, text=True, timeout=timeout
            )
        except subprocess.TimeoutExpired:
            return None, "", time.perf_counter() - started
        return out.returncode, out.stdout + out.stderr, time.perf_counter() - started

    def warm_up(self, tests) -> None:
        """Run the union of the named tests unmutated: they must pass (or every mutant
        would look killed), and numba's cache of the unmutated code is kept."""
        self._clear_cache()
        rc, output, _ = self.pytest(tests)
        if rc != 0:
            raise RuntimeError(f"the named tests fail without any mutant:\n{output[-3000:]}")
        shutil.rmtree(self.warm, ignore_errors=True)
        if self.cache.is_dir():
            shutil.copytree(self.cache, self.warm)

    def run(self, m: Mutant) -> dict:
        """Apply ``m`` to this copy, run its tests, restore the file (from the copy itself:
        the working tree may move on while the mutants run)."""
        path = self.dir / m.file
        original = path.read_text()
        stamp = path.stat()
        if original.count(m.anchor) != m.count:
            raise AnchorError(f"{m.name}: anchor no longer matches {m.file}")
        self._clear_cache()
        if m.file not in COMPILED_SHARED and self.warm.is_dir():
            shutil.copytree(self.warm, self.cache)
        try:
            path.write_text(original.replace(m.anchor, m.replacement))
            rc, output, seconds = self.pytest(m.tests)
        finally:
            path.write_text(original)
            # the original timestamp: numba's warm cache keys on it
            os.utime(path, ns=(stamp.st_atime_ns, stamp.st_mtime_ns))
        if rc in (3, 4, 5):
            raise RuntimeError(f"{m.name}: pytest could not run {m.tests} (exit {rc}):\n{output}")
        failed = re.findall(r"^(?:FAILED|ERROR) (\S+)", output, flags=re.M)
        if rc is None:
            result, by = "killed", "timeout"
        elif rc == 0:
            result, by = "survived", ""
        elif "ERROR collecting" in output or rc == 2:
            result, by = "killed", "the tests do not even import (" + (failed[:1] or ["?"])[0] + ")"
        else:
            result, by = "killed", (failed[0] if failed else f"pytest exit {rc}")
        return {"mutant": m, "result": result, "by": by, "seconds": seconds}


def _table(rows) -> str:
    lines = [f"{'#':>3}  {'mutant':<42} {'result':<9} {'s':>6}  caught by"]
    for i, r in enumerate(rows, 1):
        m = r["mutant"]
        note = r["by"] if r["result"] == "killed" else (m.equivalent or "-")
        if r["result"] == "survived" and m.equivalent:
            note = f"equivalent: {m.equivalent}"
        lines.append(f"{i:>3}  {m.name:<42} {r['result']:<9} {r['seconds']:>6.0f}  {note}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-j", "--jobs", type=int, default=1, help="workers (copies of the tree)")
    ap.add_argument("-k", "--select", default="", help="only mutants whose name contains this")
    ap.add_argument("--check", action="store_true", help="check the anchors and stop")
    ap.add_argument("--list", action="store_true", help="list the mutants and stop")
    ap.add_argument("--keep", action="store_true", help="keep the temporary copies")
    args = ap.parse_args(argv)
    mutants = [m for m in MUTANTS if args.select in m.name]
    if args.list:
        for m in mutants:
            print(f"{m.name:<42} {m.file:<36} {' '.join(m.tests)}")
        return 0
    try:
        check_anchors(mutants)
    except AnchorError as exc:
        print(exc, file=sys.stderr)
        return 2
    print(f"{len(mutants)} mutants, anchors match the code")
    if args.check or not mutants:
        return 0
    base = Path(tempfile.mkdtemp(prefix="bearing-mutants-"))
    n_workers = max(1, min(args.jobs, len(mutants)))
    tests = sorted({t for m in mutants for t in m.tests})
    pool: list[Workspace] = []
    free: list[Workspace] = []
    lock = threading.Lock()
    try:
        for _ in range(n_workers):
            ws = Workspace(ROOT, base)
            ws.check_import()
            pool.append(ws)
        print(f"warming up {n_workers} copies (the named tests, unmutated)", flush=True)
        with ThreadPoolExecutor(n_workers) as ex:
            list(ex.map(lambda ws: ws.warm_up(tests), pool))
        free.extend(pool)

        def one(m):
            with lock:
                ws = free.pop()
            try:
                r = ws.run(m)
            finally:
                with lock:
                    free.append(ws)
            print(f"  {m.name:<42} {r['result']:<9} {r['seconds']:5.0f} s  {r['by']}", flush=True)
            return r

        with ThreadPoolExecutor(n_workers) as ex:
            rows = list(ex.map(one, mutants))
    finally:
        if not args.keep:
            shutil.rmtree(base, ignore_errors=True)
    print()
    print(_table(rows))
    killed = sum(r["result"] == "killed" for r in rows)
    print(f"RESULT killed={killed} of={len(rows)}")
    return 0 if killed == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
