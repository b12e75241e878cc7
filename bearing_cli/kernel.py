"""Right-hand side of the planar multibody ball-bearing model (compiled with numba).

State layout (documented here once; ``StateLayout`` gives the indices by name)
-----------------------------------------------------------------------------
Bodies: ``0`` inner ring, ``1`` outer ring, ``2`` cage, ``3 + j`` ball ``j``
(``j = 0 .. Z-1``). Each body has three planar degrees of freedom ``x, y, phi`` (metres,
metres, radians) in the fixed frame whose origin is the nominal bearing centre, so there
are ``n_dof = 3 (Z + 3)`` of them (the paper's eq. (1)). The state vector is
``y = [q, q']``, the velocities in the same order as the coordinates from index
``n_dof``. In ``q``, ``q[3 b + k]`` (``k = 0, 1, 2`` for x, y, phi) for the rings and the
cage (``b < 3``), then the balls coordinate-major: ``q[9 + k Z + j]`` for ball ``j``, so
every loop over the balls runs over contiguous memory and vectorises.

The inner ring's rotation is prescribed (shaft speed plus a constant acceleration for a
ramp): its ``phi''`` is set, not computed. Every other DoF obeys
``m q'' = f_support + f_contact + f_external``, with a Kelvin-Voigt spring-damper to
ground on each DoF (zero stiffness or damping allowed), gravity, a static radial load
and a rotating unbalance on the inner ring.

Housing (optional, ``p.housing``): a rigid body with three more DoFs appended after the
balls (``q[9 + 3 Z + k]``). The outer ring's spring-damper then runs to the housing
instead of ground, ``f = -k (q_o - q_h) - c (q_o' - q_h')`` on the ring and ``-f`` on
the housing, and the housing's own spring-damper runs to ground. Without a housing the
state and every operation are those of the model without this option.

Contacts
--------
* Ball-race (inner and outer): Hertz point contact ``Q = K delta^1.5`` with
  Hunt-Crossley damping ``Q = K delta^1.5 (1 + chi delta')``, clipped at zero so a
  contact never pulls. Hunt & Crossley (1975), ASME J. Appl. Mech. 42:440.
* Traction: a regularised Coulomb law in the slip *ratio*
  ``s = v_slip / u_entrainment``: ``mu(s) = mu_max s / sqrt(s^2 + s0^2)``. It has the
  shape of an EHL traction curve (linear at small slip, saturating at a few per cent),
  and unlike smoothing over a slip *velocity* it keeps the spin equations' time
  constants near ``m s0 u / (mu N)`` (~1e-5 s here) instead of ~1e-7 s.
* Ball-cage: each pocket is a circle of radial play ``pocket_clearance`` about its
  centre on the pitch circle; contact is Hertzian (sphere on flat) with the same
  damping law. The cage is ball-guided.

Surfaces (hooks for the fault models)
-------------------------------------
Surface ``0`` is the outer race (angle in the outer ring's frame), ``1`` the inner race
(inner ring frame), ``2 + j`` ball ``j`` (ball frame). Each can carry
* a radius deviation ``dr(theta)`` from a periodic table with its slope (cubic Hermite
  interpolation); ``dr > 0`` enlarges the radius of that surface. Its rate enters the
  contact damping.
* local gaps (material removed over an angular window, to a depth);
* stiffness windows (``K`` multiplied by a factor while a contact lies in a window);
* edge elements: small circles attached to a race (they touch balls) or to a ball (they
  touch the races), for the rounded edges of a local defect.

Evaluation order
----------------
``rhs`` works in passes over the balls: it copies their state into rows of the ``work``
array (``new_workspace``), whose columns are the balls padded to ``layout.work_lanes``
(16 for up to 16 balls: LLVM vectorises a loop only from 16 iterations on); then, when a
fault needs them, the contact angles and surface terms; then one branch-free loop per
contact type (outer race, inner race, pocket) that LLVM compiles to SIMD code; then the
edge elements (local defects only); and finally the sums of the per-ball forces into the
accelerations. The first rows of ``work`` hold the contact forces and slip ratios the
integrator can record. ``rhs`` allocates nothing and is compiled without numba's
reference counting (``_nrt=False``), which would otherwise cost as much as the physics.
"""

from __future__ import annotations

import inspect
import sys
from typing import NamedTuple

import numpy as np
from numba import njit

from . import jit_cache
from .layout import (  # noqa: F401  (re-exported: the kernel's indices live there)
    BALL_SPIN,
    BALL_VX,
    BALL_VY,
    BALL_X,
    BALL_Y,
    CAGE,
    CONTACT_CAGE,
    CONTACT_INNER,
    CONTACT_OUTER,
    EDGE_FX,
    EDGE_FY,
    EDGE_TORQUE,
    FIRST_BALL,
    FIRST_BALL_BODY,
    FIRST_BALL_DOF,
    INNER_RACE,
    INNER_RING,
    INNER_ROWS,
    N_WORK_ROWS,
    OUTER_RACE,
    OUTER_RING,
    OUTER_ROWS,
    POCKET_ANGLE,
    POCKET_COS,
    POCKET_FX,
    POCKET_FY,
    POCKET_SIN,
    POCKET_TORQUE,
    RACE_ANGLE,
    RACE_DEV,
    RACE_FACTOR,
    RACE_FORCE,
    RACE_FT,
    RACE_FX,
    RACE_FY,
    RACE_SLIP,
    RACE_SLOPE_BALL,
    RACE_SLOPE_RACE,
    RACE_U_RACE,
    SLIP_INNER,
    SLIP_OUTER,
    StateLayout,
    work_lanes,
)

# before the @njit(cache=True) below: the cache is keyed on this file and what it imports
jit_cache.install()

TWO_PI = 2.0 * np.pi


def uncompiled_rhs():
    """``rhs`` from this module's source run as plain Python, helpers included
    (``rhs.py_func`` alone would still call the compiled helpers): the same equations for
    ``solve_ivp`` references and for speed comparisons."""
    module = sys.modules[__name__]
    source = inspect.getsource(module).replace(
        "from numba import njit\n", "def njit(*args, **options):\n    return lambda f: f\n", 1
    )
    namespace = {"__name__": __name__ + "_uncompiled", "__package__": __package__}
    exec(compile(source, module.__file__, "exec"), namespace)
    return namespace["rhs"]


def new_workspace(n_balls: int) -> np.ndarray:
    """The ``work`` array ``rhs`` fills (rows in ``layout``): ``work[CONTACT_INNER, j]``,
    ``work[SLIP_OUTER, j]``... are ball ``j``'s contact forces and slip ratios, the other
    rows intermediate results. A healthy model never writes the surface rows, so they keep
    the neutral values set here."""
    work = np.zeros((N_WORK_ROWS, work_lanes(n_balls)))
    work[OUTER_ROWS + RACE_FACTOR] = 1.0
    work[INNER_ROWS + RACE_FACTOR] = 1.0
    work[BALL_X, n_balls:] = 1.0  # padding lanes: a ball 1 m off centre (finite forces)
    work[POCKET_COS, n_balls:] = 1.0
    return work


class KernelParams(NamedTuple):
    """Everything the right-hand side needs, by name (SI units)."""

    n_balls: int
    ball_radius_m: float
    pitch_radius_m: float
    inner_race_radius_m: float
    outer_race_radius_m: float
    inner_hertz_n_m15: float
    outer_hertz_n_m15: float
    hunt_crossley_s_m: float  # chi in Q = K d^1.5 (1 + chi d')
    traction_coefficient: float  # mu_max
    traction_slip_ratio: float  # s0, slip ratio at which mu reaches 1/sqrt(2) mu_max
    traction_min_speed_m_s: float  # floor of the entrainment speed in the slip ratio
    pocket_clearance_m: float  # radial play of a ball in its pocket
    pocket_hertz_n_m15: float
    pocket_hunt_crossley_s_m: float
    pocket_cos: np.ndarray  # (Z,) cos(2 pi j / Z)
    pocket_sin: np.ndarray
    pocket_angle_rad: np.ndarray  # (Z,) 2 pi j / Z
    inv_mass: np.ndarray  # (n_dof,) 1/m or 1/J; 0 for the prescribed inner-ring rotation
    mass: np.ndarray  # (n_dof,) m or J
    support_stiffness: np.ndarray  # (n_dof,) N/m or N m/rad, to ground
    support_damping: np.ndarray  # (n_dof,) N s/m or N m s/rad
    gravity_x_m_s2: float
    gravity_y_m_s2: float
    load_x_n: float  # static radial load on the inner ring
    load_y_n: float
    unbalance_n: float  # rotating force on the inner ring, turning with its phi
    unbalance_phase_rad: float
    shaft_accel_rad_s2: float  # prescribed inner ring angular acceleration
    # surfaces: periodic radius-deviation tables (a single point each when none applies)
    profile_on: np.ndarray  # (n_surfaces,) 1 where a deviation table applies
    # (n_surfaces, n_table, 4): the cubic of each table interval in the fraction f of
    # the interval, dr = c0 + f (c1 + f (c2 + f c3)) (surfaces.hermite_coefficients)
    profile_coef: np.ndarray
    profile_points_per_rad: float  # n_table / (2 pi)
    # local gaps: one row each
    gap_surface: np.ndarray  # (n_gaps,) int
    gap_center_rad: np.ndarray
    gap_half_width_rad: np.ndarray
    gap_depth_m: np.ndarray
    # stiffness windows
    window_surface: np.ndarray  # (n_windows,) int: 0 outer race, 1 inner race
    window_center_rad: np.ndarray
    window_half_width_rad: np.ndarray
    window_factor: np.ndarray
    # edge elements
    edge_body: np.ndarray  # (n_edges,) int body index: 0 inner ring, 1 outer ring, 3+j ball
    edge_angle_rad: np.ndarray  # angle of the element centre in its body's frame
    edge_center_radius_m: np.ndarray  # distance of the element centre from the body centre
    edge_radius_m: np.ndarray
    edge_hertz_n_m15: np.ndarray  # K against the outer race (race elements: against a ball)
    edge_hertz_inner_n_m15: np.ndarray  # ball elements: K against the inner race
    edge_gap: np.ndarray  # (n_edges,) gap row whose window gates the element; -1: always on
    edge_cos: np.ndarray  # cos / sin of edge_angle_rad
    edge_sin: np.ndarray
    ball_profiles: bool  # a ball surface has a deviation table
    outer_angles: bool  # the outer contacts need their angles (a profile, gap or window)
    inner_angles: bool  # the same for the inner contacts
    # a housing body after the balls: the outer ring's support (DoFs 3-5) runs to it and
    # its own support (``support_*[housing_dof(Z) + k]``) to ground
    housing: bool


@njit(cache=True, inline="always", error_model="numpy")
def _wrap(angle):
    """Angle in [0, 2 pi)."""
    return angle - TWO_PI * np.floor(angle * (1.0 / TWO_PI))


@njit(cache=True, inline="always", error_model="numpy")
def _angle_from(ux, uy, nx, ny):
    """Angle from direction u to direction n (of any lengths: only their ratio counts,
    u is a unit vector in the kernel's calls). Balls stay within ~0.01 rad of their
    pocket direction; there atan(x) = x - x^3/3 + x^5/5 - x^7/7 errs by < x^9/9 (1e-19 at
    0.01, 2e-13 at the 0.05 cut-off), and it replaces an arctan2 per contact. Larger
    offsets fall back to arctan2."""
    cross = ux * ny - uy * nx
    dot = ux * nx + uy * ny
    if dot > 0.0 and abs(cross) < 0.05 * dot:
        x = cross / dot
        x2 = x * x
        return x * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.2 - x2 * (1.0 / 7.0))))
    return np.arctan2(cross, dot)


@njit(cache=True, inline="always", error_model="numpy")
def _in_window(theta, center, half_width):
    d = theta - center + np.pi
    d = d - TWO_PI * np.floor(d * (1.0 / TWO_PI)) - np.pi
    return -half_width <= d <= half_width


@njit(cache=True, inline="always", error_model="numpy")
def _table_position(theta, points_per_rad):
    """Position in a periodic profile table of body-frame angle ``theta`` (table points,
    in [0, n))."""
    return _wrap(theta) * points_per_rad


@njit(cache=True, inline="always", error_model="numpy")
def _hermite(p, surface, u):
    """Radius deviation (m) and slope (m/rad) at table position ``u`` of ``surface``:
    the cubic Hermite polynomial of the table interval holding ``u``."""
    i = min(int(u), p.profile_coef.shape[1] - 1)
    f = u - i
    c0 = p.profile_coef[surface, i, 0]
    c1 = p.profile_coef[surface, i, 1]
    c2 = p.profile_coef[surface, i, 2]
    c3 = p.profile_coef[surface, i, 3]
    dev = c0 + f * (c1 + f * (c2 + f * c3))
    slope = (c1 + f * (2.0 * c2 + 3.0 * f * c3)) * p.profile_points_per_rad
    return dev, slope


@njit(cache=True, inline="always", error_model="numpy")
def _stiffness_factor(p, surface, theta):
    factor = 1.0
    for w in range(p.window_surface.shape[0]):
        if p.window_surface[w] == surface and _in_window(
            theta, p.window_center_rad[w], p.window_half_width_rad[w]
        ):
            factor *= p.window_factor[w]
    return factor


@njit(cache=True, inline="always", error_model="numpy")
def _hertz_hunt_crossley(k_hertz, delta, delta_rate, chi):
    """Hertz with Hunt-Crossley damping, never pulling, zero when ``delta <= 0`` (written
    without branches, so loops over the balls vectorise)."""
    d = max(delta, 0.0)
    return max(k_hertz * d * np.sqrt(d) * (1.0 + chi * delta_rate), 0.0)


@njit(cache=True, inline="always", error_model="numpy")
def _traction(mu_max, s0, min_speed, slip, u_sum, normal):
    """Tangential force on the ball (along +t) opposing the slip, and the slip ratio."""
    ue = max(0.5 * abs(u_sum), min_speed)
    s = slip / ue
    return -mu_max * normal * s / np.sqrt(s * s + s0 * s0), s


@njit(cache=True, inline="always", error_model="numpy")
def _race_surface_terms(p, y, work, z, inner):
    """Contact angles, surface deviations and stiffness factors of every ball's contact
    with one race, into its work rows.

    The angles and race-table positions of all lanes come from one branch-free loop
    (vectorised). The table lookups follow in short loops ball by ball (their
    data-dependent indices keep LLVM from vectorising them, but each ball's lookup is
    independent of the others, so the processor overlaps them), one per kind of term and
    only for the kinds the faults have: race profile, ball profiles, gaps, windows."""
    ring = 3 * (INNER_RING if inner else OUTER_RING)
    rows = INNER_ROWS if inner else OUTER_ROWS
    race = INNER_RACE if inner else OUTER_RACE
    rx, ry, rphi = y[ring], y[ring + 1], y[ring + 2]
    bphi0 = FIRST_BALL_DOF + 2 * z
    # a larger outer-race radius opens the contact, a larger inner one closes it; the
    # inner contact lies on the ball's far side
    race_sign = 1.0 if inner else -1.0
    ball_side = np.pi if inner else 0.0
    ppr = p.profile_points_per_rad
    bx, by = work[BALL_X], work[BALL_Y]
    pocket_cos, pocket_sin, pocket_angle = work[POCKET_COS], work[POCKET_SIN], work[POCKET_ANGLE]
    angle = work[rows + RACE_ANGLE]
    u_race = work[rows + RACE_U_RACE]
    dev = work[rows + RACE_DEV]
    n_far = 0
    for j in range(work.shape[1]):
        # the angle from the pocket direction (the series of _angle_from); it needs no
        # unit normal (it is a ratio)
        dx = bx[j] - rx
        dy = by[j] - ry
        cross = pocket_cos[j] * dy - pocket_sin[j] * dx
        dot = pocket_cos[j] * dx + pocket_sin[j] * dy
        x = cross / dot
        x2 = x * x
        ang = pocket_angle[j] + x * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.2 - x2 * (1.0 / 7.0))))
        angle[j] = ang
        u_race[j] = _table_position(ang - rphi, ppr)
        n_far += 0 if (dot > 0.0 and abs(cross) < 0.05 * dot) else 1
    if n_far > 0:
        # a ball far from its pocket centre (large pocket play): the exact angles
        for j in range(z):
            ang = pocket_angle[j] + _angle_from(
                pocket_cos[j], pocket_sin[j], bx[j] - rx, by[j] - ry
            )
            angle[j] = ang
            u_race[j] = _table_position(ang - rphi, ppr)
    if p.profile_on[race] != 0:
        slope_race = work[rows + RACE_SLOPE_RACE]
        for j in range(z):
            d_race, s_race = _hermite(p, race, u_race[j])
            dev[j] = race_sign * d_race
            slope_race[j] = s_race
    else:
        for j in range(z):
            dev[j] = 0.0
    if p.ball_profiles:
        slope_ball = work[rows + RACE_SLOPE_BALL]
        for j in range(z):
            ball = FIRST_BALL + j
            if p.profile_on[ball] != 0:
                u_ball = _table_position(angle[j] + ball_side - y[bphi0 + j], ppr)
                d_ball, s_ball = _hermite(p, ball, u_ball)
                dev[j] += d_ball
                slope_ball[j] = s_ball
    # gaps remove material: the contact deflection drops by their depth
    for g in range(p.gap_surface.shape[0]):
        surface = p.gap_surface[g]
        for j in range(z):
            if surface == race:
                theta = angle[j] - rphi
            elif surface == FIRST_BALL + j:
                theta = angle[j] + ball_side - y[bphi0 + j]
            else:
                continue
            if _in_window(theta, p.gap_center_rad[g], p.gap_half_width_rad[g]):
                dev[j] -= p.gap_depth_m[g]
    if p.window_surface.shape[0] > 0:
        factor = work[rows + RACE_FACTOR]
        for j in range(z):
            factor[j] = _stiffness_factor(p, race, angle[j] - rphi)


@njit(cache=True, inline="always", error_model="numpy")
def _race_contacts(p, y, work, nd, inner):
    """Hertz, damping and traction of every ball on the inner or the outer race, into the
    race's work rows, branch-free over all the work lanes so that the loop vectorises.

    ``n`` points from the ring centre to the ball; ``sign`` is ``+1`` for the outer race
    (it pushes the ball along ``-n``) and ``-1`` for the inner race (along ``+n``)."""
    ring = 3 * (INNER_RING if inner else OUTER_RING)
    rows = INNER_ROWS if inner else OUTER_ROWS
    sign = -1.0 if inner else 1.0
    r_race = p.inner_race_radius_m if inner else p.outer_race_radius_m
    k_hertz = p.inner_hertz_n_m15 if inner else p.outer_hertz_n_m15
    rb = p.ball_radius_m
    chi = p.hunt_crossley_s_m
    mu = p.traction_coefficient
    s0 = p.traction_slip_ratio
    v_min = p.traction_min_speed_m_s
    rx, ry = y[ring], y[ring + 1]
    rvx0, rvy0, rw = y[nd + ring], y[nd + ring + 1], y[nd + ring + 2]
    # 1-D views indexed by the loop counter alone: provably in range and contiguous, so
    # the loop vectorises without gathers (the kernel runs without reference counting)
    bx, by, bvx, bvy, bw = work[BALL_X], work[BALL_Y], work[BALL_VX], work[BALL_VY], work[BALL_SPIN]
    dev = work[rows + RACE_DEV]
    slope_race = work[rows + RACE_SLOPE_RACE]
    slope_ball = work[rows + RACE_SLOPE_BALL]
    factor = work[rows + RACE_FACTOR]
    force = work[rows + RACE_FORCE]
    slip = work[rows + RACE_SLIP]
    fx = work[rows + RACE_FX]
    fy = work[rows + RACE_FY]
    ftan = work[rows + RACE_FT]
    for j in range(work.shape[1]):
        dx = bx[j] - rx
        dy = by[j] - ry
        d = np.sqrt(dx * dx + dy * dy)
        inv_d = 1.0 / d
        nx = dx * inv_d
        ny = dy * inv_d
        rvx = bvx[j] - rvx0
        rvy = bvy[j] - rvy0
        vt = nx * rvy - ny * rvx  # ball velocity along t = (-n_y, n_x)
        w_contact = vt * inv_d  # angular rate of the contact point about the ring centre
        delta = sign * (d - r_race) + rb + dev[j]
        delta_rate = (
            sign * (rvx * nx + rvy * ny)
            - sign * slope_race[j] * (w_contact - rw)
            + slope_ball[j] * (w_contact - bw[j])
        )
        q = _hertz_hunt_crossley(k_hertz * factor[j], delta, delta_rate, chi)
        u_ball = sign * rb * bw[j]
        u_race = r_race * rw - vt
        ft, s = _traction(mu, s0, v_min, u_ball - u_race, u_ball + u_race, q)
        force[j] = q
        slip[j] = s if delta > 0.0 else 0.0
        fx[j] = -sign * q * nx - ft * ny
        fy[j] = -sign * q * ny + ft * nx
        ftan[j] = ft


@njit(cache=True, inline="always", error_model="numpy")
def _pocket_contacts(y, work, nd, rm, clearance, k_hertz, chi):
    """Ball-pocket contacts, branch-free over all the work lanes so that the loop
    vectorises. The pocket is a circle of radial play ``clearance`` about its centre on
    the pitch circle."""
    cx, cy, cvx, cvy, cw = y[6], y[7], y[nd + 6], y[nd + 7], y[nd + 8]
    bx, by, bvx, bvy = work[BALL_X], work[BALL_Y], work[BALL_VX], work[BALL_VY]
    pocket_cos, pocket_sin = work[POCKET_COS], work[POCKET_SIN]
    force = work[CONTACT_CAGE]
    fx = work[POCKET_FX]
    fy = work[POCKET_FY]
    torque = work[POCKET_TORQUE]
    for j in range(work.shape[1]):
        pc = pocket_cos[j]
        ps = pocket_sin[j]
        ex = bx[j] - (cx + rm * pc)
        ey = by[j] - (cy + rm * ps)
        e = np.sqrt(max(ex * ex + ey * ey, 1e-300))
        inv_e = 1.0 / e
        nx = ex * inv_e
        ny = ey * inv_e
        pvx = cvx - cw * rm * ps
        pvy = cvy + cw * rm * pc
        delta_rate = (bvx[j] - pvx) * nx + (bvy[j] - pvy) * ny
        q = _hertz_hunt_crossley(k_hertz, e - clearance, delta_rate, chi)
        force[j] = q
        fx[j] = q * nx
        fy[j] = q * ny
        torque[j] = rm * (pc * q * ny - ps * q * nx)


@njit(cache=True, inline="always", error_model="numpy")
def _housing_supports(p, y, acc, nd, h0):
    """Forces of the housing's spring-dampers (``h0``: its first DoF): the outer ring's
    support runs to the housing (``acc[3 + k]`` holds ``-k q_o - c q_o'`` on entry), the
    housing carries the reaction, its own support to ground and its weight."""
    for k in range(3):
        o = OUTER_RING * 3 + k
        h = h0 + k
        acc[o] += p.support_stiffness[o] * y[h] + p.support_damping[o] * y[nd + h]
        acc[h] = -acc[o] - p.support_stiffness[h] * y[h] - p.support_damping[h] * y[nd + h]
    acc[h0] += p.mass[h0] * p.gravity_x_m_s2
    acc[h0 + 1] += p.mass[h0 + 1] * p.gravity_y_m_s2


# _nrt=False: no reference counting (rhs allocates nothing); see the module docstring
@njit(cache=True, error_model="numpy", _nrt=False)
def rhs(t, y, p, dydt, work, outer_only=False):
    """Fill ``dydt`` with the time derivative of state ``y``, and ``work`` (see
    ``new_workspace``) with every ball's contact forces and slip ratios
    (``work[CONTACT_INNER, j]``, ``work[CONTACT_OUTER, j]``, ``work[CONTACT_CAGE, j]``,
    ``work[SLIP_INNER, j]``, ``work[SLIP_OUTER, j]``).

    ``outer_only`` computes only the forces on the outer ring (its supports, the outer
    contacts and the edge elements touching the outer race): its accelerations are then
    exact and every other entry of ``dydt`` is incomplete. The integrator uses it at the
    recording instants when only outer-ring accelerations are recorded."""
    z = p.n_balls
    nd = 3 * (z + 3) + (3 if p.housing else 0)
    bx0, by0, bphi0 = FIRST_BALL_DOF, FIRST_BALL_DOF + z, FIRST_BALL_DOF + 2 * z
    rb = p.ball_radius_m
    ri = p.inner_race_radius_m
    ro = p.outer_race_radius_m
    chi = p.hunt_crossley_s_m
    acc = dydt[nd:]
    for k in range(nd):
        dydt[k] = y[nd + k]
    # supports act on the rings and the cage (the balls have none: they ride on contacts)
    for k in range(9):
        acc[k] = -p.support_stiffness[k] * y[k] - p.support_damping[k] * y[nd + k]
    if p.housing:
        _housing_supports(p, y, acc, nd, FIRST_BALL_DOF + 3 * z)  # layout.housing_dof
    for b in range(3):
        acc[3 * b] += p.mass[3 * b] * p.gravity_x_m_s2
        acc[3 * b + 1] += p.mass[3 * b + 1] * p.gravity_y_m_s2
    acc[0] += p.load_x_n
    acc[1] += p.load_y_n
    if p.unbalance_n != 0.0 and not outer_only:
        un_angle = y[2] + p.unbalance_phase_rad
        acc[0] += p.unbalance_n * np.cos(un_angle)
        acc[1] += p.unbalance_n * np.sin(un_angle)

    # --- the balls' state and pocket directions into the work lanes ---------------------
    inner_angles = p.inner_angles and not outer_only
    for j in range(z):
        work[BALL_X, j] = y[bx0 + j]
        work[BALL_Y, j] = y[by0 + j]
        work[BALL_VX, j] = y[nd + bx0 + j]
        work[BALL_VY, j] = y[nd + by0 + j]
        work[BALL_SPIN, j] = y[nd + bphi0 + j]
    if not outer_only or p.outer_angles:
        cos_c = np.cos(y[8])
        sin_c = np.sin(y[8])
        for j in range(z):
            work[POCKET_COS, j] = cos_c * p.pocket_cos[j] - sin_c * p.pocket_sin[j]
            work[POCKET_SIN, j] = sin_c * p.pocket_cos[j] + cos_c * p.pocket_sin[j]

    # --- surface terms of the race contacts (faults only): angles, deviations, windows --
    if p.outer_angles or inner_angles:
        for j in range(z):
            work[POCKET_ANGLE, j] = y[8] + p.pocket_angle_rad[j]
        if p.outer_angles:
            _race_surface_terms(p, y, work, z, False)
        if inner_angles:
            _race_surface_terms(p, y, work, z, True)

    # --- race and pocket contacts: one vectorised loop each ------------------------------
    _race_contacts(p, y, work, nd, False)
    if not outer_only:
        _race_contacts(p, y, work, nd, True)
        _pocket_contacts(
            y,
            work,
            nd,
            p.pitch_radius_m,
            p.pocket_clearance_m,
            p.pocket_hertz_n_m15,
            p.pocket_hunt_crossley_s_m,
        )

    # --- edge elements of local defects ------------------------------------------------
    n_edges = p.edge_body.shape[0]
    if n_edges > 0:
        ix, iy, iphi = y[0], y[1], y[2]
        ivx, ivy, iw = y[nd], y[nd + 1], y[nd + 2]
        ox, oy, ophi = y[3], y[4], y[5]
        ovx, ovy, ow = y[nd + 3], y[nd + 4], y[nd + 5]
        cos_o = np.cos(ophi)
        sin_o = np.sin(ophi)
        cos_i = np.cos(iphi)
        sin_i = np.sin(iphi)
        for j in range(z):
            bx, by, bphi = y[bx0 + j], y[by0 + j], y[bphi0 + j]
            bvx, bvy, bw = y[nd + bx0 + j], y[nd + by0 + j], y[nd + bphi0 + j]
            ang_o = work[OUTER_ROWS + RACE_ANGLE, j]
            ang_i = work[INNER_ROWS + RACE_ANGLE, j]
            fbx = 0.0
            fby = 0.0
            tb = 0.0
            for m in range(n_edges):
                body = p.edge_body[m]
                gap = p.edge_gap[m]
                if body == OUTER_RING or (body == INNER_RING and not outer_only):
                    # an edge element only acts while the ball is over its gap, where the race
                    # surface is cut away (otherwise the contact would count twice)
                    if gap >= 0:
                        theta = ang_o - ophi if body == OUTER_RING else ang_i - iphi
                        if not _in_window(theta, p.gap_center_rad[gap], p.gap_half_width_rad[gap]):
                            continue
                    rx0, ry0 = (ox, oy) if body == OUTER_RING else (ix, iy)
                    cphi, sphi = (cos_o, sin_o) if body == OUTER_RING else (cos_i, sin_i)
                    rc = p.edge_center_radius_m[m]
                    exm = rx0 + rc * (p.edge_cos[m] * cphi - p.edge_sin[m] * sphi)
                    eym = ry0 + rc * (p.edge_sin[m] * cphi + p.edge_cos[m] * sphi)
                    gx = bx - exm
                    gy = by - eym
                    reach = rb + p.edge_radius_m[m]
                    g2 = gx * gx + gy * gy
                    if g2 < reach * reach:
                        g = np.sqrt(g2)
                        delta = reach - g
                        nx = gx / g
                        ny = gy / g
                        w0 = ow if body == OUTER_RING else iw
                        vx0 = (ovx if body == OUTER_RING else ivx) - w0 * (eym - ry0)
                        vy0 = (ovy if body == OUTER_RING else ivy) + w0 * (exm - rx0)
                        delta_rate = -((bvx - vx0) * nx + (bvy - vy0) * ny)
                        q_e = _hertz_hunt_crossley(p.edge_hertz_n_m15[m], delta, delta_rate, chi)
                        fbx += q_e * nx
                        fby += q_e * ny
                        base = 3 * body
                        acc[base] -= q_e * nx
                        acc[base + 1] -= q_e * ny
                        acc[base + 2] -= (exm - rx0) * (-q_e * ny) - (eym - ry0) * (-q_e * nx)
                elif body == FIRST_BALL_BODY + j:
                    # element on this ball: it touches the outer and the inner race
                    a = p.edge_angle_rad[m] + bphi
                    exm = bx + p.edge_center_radius_m[m] * np.cos(a)
                    eym = by + p.edge_center_radius_m[m] * np.sin(a)
                    lever_x = exm - bx
                    lever_y = eym - by
                    evx = bvx - bw * lever_y
                    evy = bvy + bw * lever_x
                    for race in range(1 if outer_only else 2):
                        if gap >= 0:
                            theta = ang_o - bphi if race == 0 else ang_i + np.pi - bphi
                            if not _in_window(
                                theta, p.gap_center_rad[gap], p.gap_half_width_rad[gap]
                            ):
                                continue
                        rx0, ry0 = (ox, oy) if race == 0 else (ix, iy)
                        vx0, vy0 = (ovx, ovy) if race == 0 else (ivx, ivy)
                        gx = exm - rx0
                        gy = eym - ry0
                        g = np.sqrt(gx * gx + gy * gy)
                        nx = gx / g
                        ny = gy / g
                        if race == 0:
                            delta = g + p.edge_radius_m[m] - ro
                            sign = -1.0  # the outer race pushes the element inwards
                        else:
                            delta = ri + p.edge_radius_m[m] - g
                            sign = 1.0
                        if delta > 0.0:
                            delta_rate = -sign * ((evx - vx0) * nx + (evy - vy0) * ny)
                            k_e = (
                                p.edge_hertz_n_m15[m] if race == 0 else p.edge_hertz_inner_n_m15[m]
                            )
                            q_e = _hertz_hunt_crossley(k_e, delta, delta_rate, chi)
                            fx = sign * q_e * nx
                            fy = sign * q_e * ny
                            fbx += fx
                            fby += fy
                            tb += lever_x * fy - lever_y * fx
                            base = 3 * (OUTER_RING if race == 0 else INNER_RING)
                            acc[base] -= fx
                            acc[base + 1] -= fy

            work[EDGE_FX, j] = fbx
            work[EDGE_FY, j] = fby
            work[EDGE_TORQUE, j] = tb

    # --- sums over the balls: ball accelerations, reactions on the rings and the cage ----
    # (the sums run in local variables, which stay in registers)
    fx_outer = 0.0
    fy_outer = 0.0
    torque_outer = 0.0
    for j in range(z):
        fx_outer += work[OUTER_ROWS + RACE_FX, j]
        fy_outer += work[OUTER_ROWS + RACE_FY, j]
        torque_outer += work[OUTER_ROWS + RACE_FT, j]
    acc[3] -= fx_outer
    acc[4] -= fy_outer
    acc[5] -= ro * torque_outer
    if outer_only:
        for j in range(z):
            acc[bx0 + j] = 0.0
            acc[by0 + j] = 0.0
            acc[bphi0 + j] = 0.0
    else:
        weight_x = p.mass[FIRST_BALL_DOF] * p.gravity_x_m_s2
        weight_y = p.mass[FIRST_BALL_DOF] * p.gravity_y_m_s2
        fx_inner = 0.0
        fy_inner = 0.0
        torque_inner = 0.0
        fx_pocket = 0.0
        fy_pocket = 0.0
        torque_pocket = 0.0
        for j in range(z):
            # the edge rows stay zero without local defects
            acc[bx0 + j] = (
                weight_x
                + work[OUTER_ROWS + RACE_FX, j]
                + work[INNER_ROWS + RACE_FX, j]
                - work[POCKET_FX, j]
                + work[EDGE_FX, j]
            )
            acc[by0 + j] = (
                weight_y
                + work[OUTER_ROWS + RACE_FY, j]
                + work[INNER_ROWS + RACE_FY, j]
                - work[POCKET_FY, j]
                + work[EDGE_FY, j]
            )
            acc[bphi0 + j] = (
                rb * (work[OUTER_ROWS + RACE_FT, j] - work[INNER_ROWS + RACE_FT, j])
                + work[EDGE_TORQUE, j]
            )
            fx_inner += work[INNER_ROWS + RACE_FX, j]
            fy_inner += work[INNER_ROWS + RACE_FY, j]
            torque_inner += work[INNER_ROWS + RACE_FT, j]
            fx_pocket += work[POCKET_FX, j]
            fy_pocket += work[POCKET_FY, j]
            torque_pocket += work[POCKET_TORQUE, j]
        acc[0] -= fx_inner
        acc[1] -= fy_inner
        acc[2] -= ri * torque_inner  # reaction torque; the rotation is prescribed
        acc[6] += fx_pocket
        acc[7] += fy_pocket
        acc[8] += torque_pocket
    for k in range(nd):
        acc[k] *= p.inv_mass[k]
    acc[2] = p.shaft_accel_rad_s2  # prescribed shaft rotation
