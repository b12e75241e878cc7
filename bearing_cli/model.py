"""A scenario made ready for the kernel: parameters, quasi-static start, initial state.

``build_model`` composes the kernel's parameter groups (``parameters.kernel_params``),
solves the static equilibrium of the rings and the balls under the static loads
(``quasistatic.solve_static``; the balls on their kinematic orbit, ball 0 on the load
line) and puts the state there, every body moving as if rolling without slip.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import detmath
from .faults import fault_arrays
from .geometry import BearingGeometry, BearingMasses, bearing_masses, kinematic_frequencies
from .housing import OuterSupport, static_outer_support
from .layout import CAGE, FIRST_BALL_BODY, INNER_RING, OUTER_RING, PHI, StateLayout, X, Y
from .parameters import KernelParams, gravity_vector, kernel_params, radial_load_vector
from .quasistatic import StaticProblem, StaticSolution, StaticSolutionError, solve_static
from .scenario import Scenario, ScenarioError

# Largest static contact deflection accepted, in ball diameters: ISO 76's static capacity
# (4.2 GPa) corresponds to about 0.008 Dw on these bearings; beyond 0.02 Dw the contact is
# plastic and Hertz theory no longer applies.
MAX_ELASTIC_DEFLECTION = 0.02


@dataclass
class Model:
    """A scenario made ready for the kernel."""

    scenario: Scenario
    geometry: BearingGeometry
    masses: BearingMasses
    layout: StateLayout
    params: KernelParams
    y0: np.ndarray
    static: StaticSolution
    inner_hertz_n_m15: float
    outer_hertz_n_m15: float
    shaft_speed_rad_s: float
    kinematic_cage_speed_hz: float


@dataclass
class KinematicStart:
    """The kinematic start: the shaft's and the cage's angular speeds, and the angle of
    ball 0 (on the load line when there is a radial load)."""

    shaft_rad_s: float
    cage_rad_s: float
    first_ball_rad: float


def _hertz_deflection(load_n: float, k_hertz: float) -> float:
    q = max(load_n, 0.0) / k_hertz
    return detmath.cbrt(q * q)


def _orbit(scenario: Scenario, g: BearingGeometry) -> KinematicStart:
    op = scenario.operating
    w0 = 2 * math.pi * op.shaft_speed_hz
    r_orbit = 0.5 * (g.inner_race_radius_m + g.outer_race_radius_m)
    cage_w = w0 * g.inner_race_radius_m / (2 * r_orbit)  # rolling without slip on both races
    psi0 = math.radians(op.radial_load_direction_deg) if op.radial_load_n > 0 else 0.0
    return KinematicStart(w0, cage_w, psi0)


def _static_start(
    scenario: Scenario,
    g: BearingGeometry,
    masses: BearingMasses,
    layout: StateLayout,
    p: KernelParams,
    orbit: KinematicStart,
) -> tuple[StaticSolution, OuterSupport]:
    """Static equilibrium of the rings and the balls under the loads, gravity and the
    balls' centrifugal force on the kinematic orbit; ``ScenarioError`` when there is none
    or it is beyond Hertz's elastic range."""
    op = scenario.operating
    mass, stiffness = p.bodies.mass, p.bodies.support_stiffness
    ri, ro, rb = g.inner_race_radius_m, g.outer_race_radius_m, g.ball_radius_m
    r_orbit = 0.5 * (ri + ro)
    cage_w = orbit.cage_rad_s
    ball_m = masses.ball.mass_kg
    gravity = gravity_vector(op)
    load = radial_load_vector(op)
    phase = p.loads.unbalance_phase_rad
    sin_phase, cos_phase = detmath.sin_cos(phase)
    unbalance = op.unbalance_n * np.array([cos_phase, sin_phase])
    outer_support = static_outer_support(layout, mass, stiffness, gravity)
    k_in, k_out = p.races.inner_hertz_n_m15, p.races.outer_hertz_n_m15
    problem = StaticProblem(
        ball_angles_rad=orbit.first_ball_rad + p.pockets.angle_rad,
        ball_radius_m=rb,
        inner_race_radius_m=ri,
        outer_race_radius_m=ro,
        inner_hertz_n_m15=k_in,
        outer_hertz_n_m15=k_out,
        centrifugal_n=ball_m * r_orbit * (cage_w * cage_w),
        ball_weight_n=ball_m * gravity,
        inner_force_n=load + unbalance + mass[layout.pos(INNER_RING, X)] * gravity,
        outer_force_n=mass[layout.pos(OUTER_RING, X)] * gravity + outer_support.extra_force_n,
        inner_support_n_per_m=stiffness[layout.pos(INNER_RING, X) : layout.pos(INNER_RING, Y) + 1],
        outer_support_n_per_m=outer_support.stiffness_n_per_m,
    )
    try:
        static = solve_static(problem)
    except StaticSolutionError:
        static = None
    loads = (
        f"radial {op.radial_load_n:g} N, unbalance {op.unbalance_n:g} N, gravity"
        f" {'on' if op.gravity.enabled else 'off'}"
    )
    if static is None or static.residual_n > 1e-3:
        raise ScenarioError(
            f"operating / structure: the rings find no static equilibrium under the loads"
            f" ({loads}): a ring needs support stiffness (structure.outer_ring.support,"
            " structure.inner_ring.support) to carry a load, and the loads must stay within"
            " the bearing's range"
        )
    deepest = max(
        _hertz_deflection(static.inner_contact_n.max(), k_in),
        _hertz_deflection(static.outer_contact_n.max(), k_out),
    )
    if deepest > MAX_ELASTIC_DEFLECTION * g.ball_diameter_m:
        raise ScenarioError(
            f"operating: the loads ({loads}) press a ball {deepest * 1e6:.1f} um into its"
            f" race, beyond the elastic range of Hertz contact ({MAX_ELASTIC_DEFLECTION:g} Dw"
            f" = {MAX_ELASTIC_DEFLECTION * g.ball_diameter_m * 1e6:.0f} um); lower the loads"
        )
    return static, outer_support


def initial_state(
    layout: StateLayout,
    static: StaticSolution,
    outer_support: OuterSupport,
    orbit: KinematicStart,
    ball_radius_m: float,
) -> np.ndarray:
    """The rings (and the housing) at their static positions, the balls at theirs on the
    kinematic orbit with the cage's angular speed, each spinning (absolute spin, opposite
    to the orbit) as if rolling without slip; the inner ring at the shaft speed."""
    y0 = np.zeros(layout.n_state)
    inner, outer = layout.pos(INNER_RING, X), layout.pos(OUTER_RING, X)
    y0[inner : inner + 2] = static.inner_xy_m
    y0[outer : outer + 2] = static.outer_xy_m
    if layout.housing:
        h0 = layout.pos(layout.housing_body, X)
        y0[h0 : h0 + 2] = outer_support.housing_xy_m(static.outer_xy_m)
    cage_w = orbit.cage_rad_s
    y0[layout.pos(CAGE, PHI)] = orbit.first_ball_rad
    y0[layout.vel(INNER_RING, PHI)] = orbit.shaft_rad_s
    y0[layout.vel(CAGE, PHI)] = cage_w
    for j in range(layout.n_balls):
        b = FIRST_BALL_BODY + j
        x, y = static.ball_xy_m[j]
        r = math.sqrt(x * x + y * y)
        y0[layout.pos(b, X)] = x
        y0[layout.pos(b, Y)] = y
        y0[layout.vel(b, X)] = -cage_w * y
        y0[layout.vel(b, Y)] = cage_w * x
        y0[layout.vel(b, PHI)] = -cage_w * r / ball_radius_m
    return y0


def build_model(scenario: Scenario) -> Model:
    """Geometry, masses, kernel parameters and quasi-static initial state of a scenario."""
    g = scenario.geometry()
    op = scenario.operating
    layout = StateLayout(g.n_balls, housing=scenario.structure.housing is not None)
    masses = bearing_masses(g)
    params = kernel_params(
        scenario,
        g,
        masses,
        layout,
        fault_arrays(scenario.faults, g, scenario.seed, radial_load_n=op.radial_load_n),
    )
    orbit = _orbit(scenario, g)
    static, outer_support = _static_start(scenario, g, masses, layout, params, orbit)
    return Model(
        scenario=scenario,
        geometry=g,
        masses=masses,
        layout=layout,
        params=params,
        y0=initial_state(layout, static, outer_support, orbit, g.ball_radius_m),
        static=static,
        inner_hertz_n_m15=params.races.inner_hertz_n_m15,
        outer_hertz_n_m15=params.races.outer_hertz_n_m15,
        shaft_speed_rad_s=orbit.shaft_rad_s,
        kinematic_cage_speed_hz=kinematic_frequencies(
            g, 0.5 * (op.shaft_speed_hz + (op.shaft_speed_end_hz or op.shaft_speed_hz))
        ).ftf,
    )
