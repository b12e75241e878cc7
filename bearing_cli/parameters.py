"""The kernel's parameters: what each group holds, and the one function that builds it.

``KernelParams`` is what the compiled right-hand side (``kernel``) reads, SI throughout,
as five NamedTuples by physics (numba passes nested tuples as flat as one tuple, so the
grouping costs nothing):

* ``bodies`` (``BodyParams``) -- masses and inertias of every DoF, their spring-dampers to
  ground (the housing's chain, ``housing.py``) and the state's size;
* ``races`` (``RaceParams``) -- the ball-race contacts: radii, Hertz constants, Hunt-Crossley
  damping and the traction law;
* ``pockets`` (``PocketParams``) -- the ball-cage contacts: the pockets on the pitch circle,
  their play, Hertz constant and damping;
* ``loads`` (``LoadParams``) -- what drives the bearing from outside: gravity, the static
  radial load and the rotating unbalance on the inner ring, the prescribed shaft ramp;
* ``faults`` (``FaultParams``) -- the four fault mechanisms the faults package writes
  (``faults.FaultArrays``), each indexed by ``layout.Surface``: periodic radius profiles,
  local gaps, stiffness windows and edge elements, and which contacts need their angles.

Each ``*_params`` function builds one group from the scenario's parts; ``kernel_params``
composes them. The model (``model.build_model``) adds the static start and the state.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import detmath
from .faults import FaultArrays
from .geometry import BearingGeometry, BearingMasses
from .hertz import hertz_constant, sphere_on_flat_constant
from .housing import fill_housing
from .layout import (
    CAGE,
    FIRST_BALL_BODY,
    INNER_RING,
    OUTER_RING,
    PHI,
    StateLayout,
    Surface,
    housing_dof,
)
from .surfaces import hermite_coefficients

# Floor of the entrainment speed in the traction law's slip ratio (m/s): below it the
# ratio would divide by a vanishing rolling speed.
TRACTION_MIN_SPEED_M_S = 0.01


class BodyParams(NamedTuple):
    """Inertia and supports of every DoF, in the state's order (``layout.StateLayout``)."""

    n_balls: int
    n_dof: int
    # a housing body after the balls: the outer ring's support runs to it and its own
    # support (``support_*[housing_dof + k]``) to ground
    housing: bool
    housing_dof: int  # the housing's first DoF (``layout.housing_dof``)
    mass: np.ndarray  # (n_dof,) m or J
    inv_mass: np.ndarray  # (n_dof,) 1/m or 1/J; 0 for the prescribed inner-ring rotation
    support_stiffness: np.ndarray  # (n_dof,) N/m or N m/rad, to ground
    support_damping: np.ndarray  # (n_dof,) N s/m or N m s/rad


class RaceParams(NamedTuple):
    """The ball-race contacts: Hertz ``Q = K d^1.5 (1 + chi d')`` and traction."""

    ball_radius_m: float
    inner_race_radius_m: float
    outer_race_radius_m: float
    inner_hertz_n_m15: float
    outer_hertz_n_m15: float
    hunt_crossley_s_m: float  # chi
    traction_coefficient: float  # mu_max
    traction_slip_ratio: float  # s0, slip ratio at which mu reaches 1/sqrt(2) mu_max
    traction_min_speed_m_s: float  # floor of the entrainment speed in the slip ratio


class PocketParams(NamedTuple):
    """The ball-cage contacts: pocket ``j`` is a circle of radial play ``clearance_m``
    about its centre at ``angle_rad[j]`` on the pitch circle (in the cage's frame)."""

    pitch_radius_m: float
    clearance_m: float
    hertz_n_m15: float
    hunt_crossley_s_m: float
    cos: np.ndarray  # (Z,) cos(2 pi j / Z)
    sin: np.ndarray
    angle_rad: np.ndarray  # (Z,) 2 pi j / Z


class LoadParams(NamedTuple):
    """External forces and the prescribed drive."""

    gravity_x_m_s2: float
    gravity_y_m_s2: float
    load_x_n: float  # static radial load on the inner ring
    load_y_n: float
    unbalance_n: float  # rotating force on the inner ring, turning with its phi
    unbalance_phase_rad: float
    shaft_accel_rad_s2: float  # prescribed inner ring angular acceleration


class ProfileTables(NamedTuple):
    """Periodic radius-deviation tables, one per surface (a single point each when none
    applies)."""

    on: np.ndarray  # (n_surfaces,) 1 where a deviation table applies
    # (n_surfaces, n_table, 4): the cubic of each table interval in the fraction f of
    # the interval, dr = c0 + f (c1 + f (c2 + f c3)) (surfaces.hermite_coefficients)
    coef: np.ndarray
    points_per_rad: float  # n_table / (2 pi)


class Gaps(NamedTuple):
    """Local gaps (material removed over an angular window), one row each."""

    surface: np.ndarray  # (n_gaps,) int, a ``layout.Surface`` row
    center_rad: np.ndarray
    half_width_rad: np.ndarray
    depth_m: np.ndarray
    # a ball gap's half-width at each passage through a contact (faults/spin_axis.py): row
    # schedule[g] of schedule_half_rad (-1: the fixed half_width_rad), outer and inner
    # passages alternating; < 0 where the defect misses the contact
    schedule: np.ndarray  # (n_gaps,) int
    schedule_half_rad: np.ndarray  # (n_schedules, 2 n_revolutions)
    # > 0: a round pit of this radius (m) in a race (pit.py), which removes no depth; the
    # window is the arc a contact can overlap it over
    pit_radius_m: np.ndarray  # (n_gaps,)


class Pits(NamedTuple):
    """What the race contacts need of round pits (``pit.py``), by race (``Surface``)."""

    on: np.ndarray  # (2,) int: 1 where the race has a pit
    # (2, n_s, n_r): the share F of the Hertz load a pit takes out, at |s| / (r + b) and
    # r / (r + a) on a uniform grid of [0, 1] each (pit.removed_share_table)
    table: np.ndarray
    a_per_root_m: np.ndarray  # (2,) A of the semi-axis across, a = A sqrt(delta)
    b_over_a: np.ndarray  # (2,) the contact ellipse's aspect ratio


class Windows(NamedTuple):
    """Stiffness windows: a race contact's ``K`` times ``factor`` inside the window."""

    surface: np.ndarray  # (n_windows,) int: Surface.OUTER_RACE or Surface.INNER_RACE
    center_rad: np.ndarray
    half_width_rad: np.ndarray
    factor: np.ndarray


class Edges(NamedTuple):
    """Edge elements: small circles on a race (they touch balls) or on a ball (they touch
    the races), rounding the edges of a local defect."""

    body: np.ndarray  # (n_edges,) int body index: inner ring, outer ring or 3 + j ball j
    angle_rad: np.ndarray  # angle of the element centre in its body's frame
    cos: np.ndarray  # cos / sin of angle_rad
    sin: np.ndarray
    center_radius_m: np.ndarray  # distance of the element centre from the body centre
    radius_m: np.ndarray
    hertz_n_m15: np.ndarray  # K against the outer race (race elements: against a ball)
    hertz_inner_n_m15: np.ndarray  # ball elements: K against the inner race
    gap: np.ndarray  # (n_edges,) gap row whose window gates the element; -1: always on
    shift_side: np.ndarray  # +-1: a ball element following its scheduled gap's half-width


class FaultParams(NamedTuple):
    profiles: ProfileTables
    gaps: Gaps
    windows: Windows
    edges: Edges
    pits: Pits
    ball_profiles: bool  # a ball surface has a deviation table
    outer_angles: bool  # the outer contacts need their angles (a profile, gap or window)
    inner_angles: bool  # the same for the inner contacts


class KernelParams(NamedTuple):
    """Everything the right-hand side needs, by group (SI units)."""

    bodies: BodyParams
    races: RaceParams
    pockets: PocketParams
    loads: LoadParams
    faults: FaultParams


def _support_arrays(spec):
    """Stiffness and damping of a body's support, per DoF (x, y, rotation)."""
    s = spec.support
    k = [s.stiffness_x_n_per_m, s.stiffness_y_n_per_m, s.stiffness_rot_n_m_per_rad]
    c = [s.damping_x_n_s_per_m, s.damping_y_n_s_per_m, s.damping_rot_n_m_s_per_rad]
    return np.array(k), np.array(c)


def body_params(structure, masses: BearingMasses, layout: StateLayout) -> BodyParams:
    """Masses (the structure's where given, else the bearing's) and supports of every
    DoF; the inner ring's rotation is prescribed (no inertia, no support)."""
    nd = layout.n_dof
    mass = np.zeros(nd)
    stiffness = np.zeros(nd)
    damping = np.zeros(nd)
    bodies = {
        INNER_RING: (structure.inner_ring, masses.inner_ring),
        OUTER_RING: (structure.outer_ring, masses.outer_ring),
        CAGE: (structure.cage, masses.cage),
    }
    for body, (spec, default) in bodies.items():
        m = spec.mass_kg or default.mass_kg
        if body == INNER_RING:
            m = m + structure.inner_ring.rotor_mass_kg  # the shaft's share moves with the ring
        j = spec.inertia_kg_m2 or default.inertia_kg_m2
        k, c = _support_arrays(spec)
        for dof, (mass_dof, k_dof, c_dof) in enumerate(zip((m, m, j), k, c, strict=True)):
            mass[layout.pos(body, dof)] = mass_dof
            stiffness[layout.pos(body, dof)] = k_dof
            damping[layout.pos(body, dof)] = c_dof
    if structure.housing is not None:
        fill_housing(structure.housing, layout, mass, stiffness, damping)
    ball = masses.ball
    for j in range(layout.n_balls):
        for dof, mass_dof in enumerate((ball.mass_kg, ball.mass_kg, ball.inertia_kg_m2)):
            mass[layout.pos(FIRST_BALL_BODY + j, dof)] = mass_dof
    inv_mass = 1.0 / mass
    inv_mass[layout.pos(INNER_RING, PHI)] = 0.0  # prescribed rotation
    stiffness[layout.pos(INNER_RING, PHI)] = 0.0
    damping[layout.pos(INNER_RING, PHI)] = 0.0
    return BodyParams(
        n_balls=layout.n_balls,
        n_dof=nd,
        housing=layout.housing,
        housing_dof=housing_dof(layout.n_balls),
        mass=mass,
        inv_mass=inv_mass,
        support_stiffness=stiffness,
        support_damping=damping,
    )


def race_params(g: BearingGeometry, contact) -> RaceParams:
    """The ball-race contacts of geometry ``g`` with ``structure.contact``'s laws."""
    return RaceParams(
        ball_radius_m=g.ball_radius_m,
        inner_race_radius_m=g.inner_race_radius_m,
        outer_race_radius_m=g.outer_race_radius_m,
        inner_hertz_n_m15=hertz_constant(g, Surface.INNER_RACE, contact.hertz_method),
        outer_hertz_n_m15=hertz_constant(g, Surface.OUTER_RACE, contact.hertz_method),
        hunt_crossley_s_m=contact.damping_s_per_m,
        traction_coefficient=contact.traction_coefficient,
        traction_slip_ratio=contact.traction_slip_ratio,
        traction_min_speed_m_s=TRACTION_MIN_SPEED_M_S,
    )


def pocket_params(g: BearingGeometry, contact) -> PocketParams:
    """The cage's pockets: Hertz of the ball on a flat of the cage's modulus (Poisson
    ratio 0.3), equally spaced on the pitch circle."""
    z = g.n_balls
    angles = 2 * math.pi * np.arange(z) / z
    k_pocket = sphere_on_flat_constant(
        g.ball_radius_m,
        g.young_modulus_pa,
        g.poisson_ratio,
        contact.cage_young_modulus_gpa * 1e9,
        0.3,
    )
    return PocketParams(
        pitch_radius_m=g.pitch_radius_m,
        clearance_m=contact.cage_pocket_clearance_mm * 1e-3,
        hertz_n_m15=k_pocket,
        hunt_crossley_s_m=contact.cage_pocket_damping_s_per_m,
        cos=detmath.cos_array(angles),
        sin=detmath.sin_array(angles),
        angle_rad=angles,
    )


def unit_vector(angle_rad: float) -> np.ndarray:
    """``(cos a, sin a)``, the same to the last bit on every machine (``detmath``)."""
    s, c = detmath.sin_cos(angle_rad)
    return np.array([c, s])


def gravity_vector(operating) -> np.ndarray:
    """Gravity in the bearing plane (m/s^2): zero when switched off."""
    gravity = np.zeros(2)
    if operating.gravity.enabled:
        a = math.radians(operating.gravity.direction_deg)
        gravity = operating.gravity.acceleration_m_s2 * unit_vector(a)
    return gravity


def radial_load_vector(operating) -> np.ndarray:
    """The static radial load on the inner ring (N)."""
    la = math.radians(operating.radial_load_direction_deg)
    return operating.radial_load_n * unit_vector(la)


def load_params(operating, duration_s: float) -> LoadParams:
    """Gravity, the loads on the inner ring, and the shaft's constant acceleration from
    ``shaft_speed_hz`` to ``shaft_speed_end_hz`` over the run's ``duration_s`` (warm-up
    included)."""
    gravity = gravity_vector(operating)
    load = radial_load_vector(operating)
    w0 = 2 * math.pi * operating.shaft_speed_hz
    w_end = 2 * math.pi * (operating.shaft_speed_end_hz or operating.shaft_speed_hz)
    return LoadParams(
        gravity_x_m_s2=float(gravity[0]),
        gravity_y_m_s2=float(gravity[1]),
        load_x_n=float(load[0]),
        load_y_n=float(load[1]),
        unbalance_n=operating.unbalance_n,
        unbalance_phase_rad=math.radians(operating.unbalance_phase_deg),
        shaft_accel_rad_s2=(w_end - w0) / duration_s,
    )


def fault_params(arrays: FaultArrays) -> FaultParams:
    """The fault arrays by mechanism, with what the kernel derives once: the profiles'
    Hermite coefficients, which contacts need their angles, the edge elements' direction
    cosines."""
    on = arrays.profile_on
    ball_rows = slice(Surface.BALL, None)
    ball_profiles = bool(on[ball_rows].any())
    balls = bool(ball_profiles or (arrays.gap_surface >= Surface.BALL).any())

    def race_needs_angles(surface: Surface) -> bool:
        return bool(
            on[surface]
            or (arrays.gap_surface == surface).any()
            or (arrays.window_surface == surface).any()
            or balls
        )

    n_table = arrays.profile_value_m.shape[1]
    return FaultParams(
        profiles=ProfileTables(
            on=on,
            coef=hermite_coefficients(arrays.profile_value_m, arrays.profile_slope_m_rad),
            points_per_rad=n_table / (2 * np.pi),
        ),
        gaps=Gaps(
            surface=arrays.gap_surface,
            center_rad=arrays.gap_center_rad,
            half_width_rad=arrays.gap_half_width_rad,
            depth_m=arrays.gap_depth_m,
            schedule=arrays.gap_schedule,
            schedule_half_rad=arrays.gap_schedule_half_rad,
            pit_radius_m=arrays.gap_pit_radius_m,
        ),
        windows=Windows(
            surface=arrays.window_surface,
            center_rad=arrays.window_center_rad,
            half_width_rad=arrays.window_half_width_rad,
            factor=arrays.window_factor,
        ),
        edges=Edges(
            body=arrays.edge_body,
            angle_rad=arrays.edge_angle_rad,
            cos=detmath.cos_array(arrays.edge_angle_rad),
            sin=detmath.sin_array(arrays.edge_angle_rad),
            center_radius_m=arrays.edge_center_radius_m,
            radius_m=arrays.edge_radius_m,
            hertz_n_m15=arrays.edge_hertz_n_m15,
            hertz_inner_n_m15=arrays.edge_hertz_inner_n_m15,
            gap=arrays.edge_gap,
            shift_side=arrays.edge_shift_side,
        ),
        pits=Pits(
            on=arrays.pit_on,
            table=arrays.pit_table,
            a_per_root_m=arrays.pit_a_per_root_m,
            b_over_a=arrays.pit_b_over_a,
        ),
        ball_profiles=ball_profiles,
        outer_angles=race_needs_angles(Surface.OUTER_RACE),
        inner_angles=race_needs_angles(Surface.INNER_RACE),
    )


def kernel_params(
    scenario, g: BearingGeometry, masses: BearingMasses, layout: StateLayout, arrays: FaultArrays
) -> KernelParams:
    """Every group of a scenario's kernel parameters."""
    st = scenario.structure
    sim = scenario.simulation
    return KernelParams(
        bodies=body_params(st, masses, layout),
        races=race_params(g, st.contact),
        pockets=pocket_params(g, st.contact),
        loads=load_params(scenario.operating, sim.warmup_s + sim.duration_s),
        faults=fault_params(arrays),
    )
