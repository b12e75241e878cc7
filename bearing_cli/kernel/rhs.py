"""The right-hand side ``rhs`` of the bearing model (compiled): the list of its passes.

``rhs(t, y, p, dydt, work)`` works in passes over the balls (``p``: the grouped
``parameters.KernelParams``; ``work``: ``new_workspace``'s array, whose columns are the
balls padded to whole SIMD vectors, ``layout.work_lanes``: 12 lanes for 9 balls on AVX2):

1. the supports, gravity and the loads on the rings and the cage;
2. the balls' state and their pockets' directions copied into rows of ``work``;
3. when a fault needs them, the contact angles and surface terms (``surface_terms``);
4. one branch-free loop per contact type, outer race, inner race, pocket (``contacts``),
   which LLVM compiles to SIMD code;
5. the edge elements (local defects only);
6. the sums of the per-ball forces into the accelerations of the balls and the
   reactions on the rings and the cage, then ``M^-1``.

The first rows of ``work`` hold the contact forces and slip ratios the integrator can
record. ``rhs`` allocates nothing and is compiled without numba's reference counting
(``_nrt=False``), which would otherwise cost as much as the physics. The compiled
integrators call it as ``rhs_ref(t, y, params_ref(p), ...)``, the parameters passed by
reference (``params_ref``); ``rhs_ref``, inlined into them, passes the arrays on to the
compiled kernel ``rhs_ref_body`` as their data pointers (``reference.array_ref``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import jit_cache
from ..detmath import sin_cos
from ..layout import (
    BALL_SPIN,
    BALL_VX,
    BALL_VY,
    BALL_X,
    BALL_Y,
    CAGE_PHI,
    CAGE_X,
    CAGE_Y,
    EDGE_FX,
    EDGE_FY,
    EDGE_TORQUE,
    FIRST_BALL_BODY,
    FIRST_BALL_DOF,
    INNER_PHI,
    INNER_ROWS,
    INNER_X,
    INNER_Y,
    N_BODY_DOF,
    N_WORK_ROWS,
    OUTER_PHI,
    OUTER_ROWS,
    OUTER_X,
    OUTER_Y,
    PHI,
    POCKET_ANGLE,
    POCKET_COS,
    POCKET_FX,
    POCKET_FY,
    POCKET_SIN,
    POCKET_TORQUE,
    RACE_FACTOR,
    RACE_FT,
    RACE_FX,
    RACE_FY,
    RACE_PIT_SUPPORT,
    Surface,
    X,
    Y,
    work_lanes,
)
from .contacts import NOT_TESTED, edge_contacts, pocket_contacts, race_contacts
from .promises import MAX_LANES, MIN_LANES, segment
from .reference import array_at, array_ref, deref, params_ref
from .surface_terms import race_surface_terms

# before the @njit(cache=True) below: the cache is keyed on this file and what it imports
jit_cache.install()


def new_workspace(n_balls: int) -> np.ndarray:
    """The ``work`` array ``rhs`` fills (rows in ``layout``): ``work[CONTACT_INNER, j]``,
    ``work[SLIP_OUTER, j]``... are ball ``j``'s contact forces and slip ratios, the other
    rows intermediate results. A healthy model never writes the surface rows, so they keep
    the neutral values set here."""
    lanes = work_lanes(n_balls)
    if not MIN_LANES <= lanes <= MAX_LANES:  # the compiled loops rely on it (kernel.promises)
        raise ValueError(
            f"{lanes} work lanes for {n_balls} balls: the kernel takes {MIN_LANES} to {MAX_LANES}"
        )
    work = np.zeros((N_WORK_ROWS, lanes))
    work[OUTER_ROWS + RACE_FACTOR] = 1.0
    work[INNER_ROWS + RACE_FACTOR] = 1.0
    work[OUTER_ROWS + RACE_PIT_SUPPORT] = 1.0
    work[INNER_ROWS + RACE_PIT_SUPPORT] = 1.0
    work[BALL_X, n_balls:] = 1.0  # padding lanes: a ball 1 m off centre (finite forces)
    work[POCKET_COS, n_balls:] = 1.0
    return work


@njit(cache=True, inline="always", error_model="numpy")
def _housing_supports(bodies, y, acc, nd, gravity_x, gravity_y):
    """Forces of the housing's spring-dampers: the outer ring's support runs to the
    housing (``acc[OUTER_X + k]`` holds ``-k q_o - c q_o'`` on entry), the housing carries
    the reaction, its own support to ground and its weight."""
    h0 = bodies.housing_dof
    for k in range(N_BODY_DOF):
        o = OUTER_X + k
        h = h0 + k
        acc[o] += bodies.support_stiffness[o] * y[h] + bodies.support_damping[o] * y[nd + h]
        acc[h] = (
            -acc[o] - bodies.support_stiffness[h] * y[h] - bodies.support_damping[h] * y[nd + h]
        )
    acc[h0 + X] += bodies.mass[h0 + X] * gravity_x
    acc[h0 + Y] += bodies.mass[h0 + Y] * gravity_y


@njit(cache=True, inline="always", error_model="numpy")
def _supports_and_loads(p, y, acc, nd, outer_only):
    """Pass 1: spring-dampers to ground on the rings and the cage (the balls have none:
    they ride on contacts), the housing's chain, gravity, the static load and the
    unbalance on the inner ring."""
    bodies, loads = p.bodies, p.loads
    vel = segment(y, nd, nd)  # a view indexed by k alone (no negative-index arithmetic)
    for k in range(FIRST_BALL_DOF):
        acc[k] = -bodies.support_stiffness[k] * y[k] - bodies.support_damping[k] * vel[k]
    if bodies.housing:
        _housing_supports(bodies, y, acc, nd, loads.gravity_x_m_s2, loads.gravity_y_m_s2)
    for b in range(FIRST_BALL_BODY):
        q = N_BODY_DOF * b
        acc[q + X] += bodies.mass[q + X] * loads.gravity_x_m_s2
        acc[q + Y] += bodies.mass[q + Y] * loads.gravity_y_m_s2
    acc[INNER_X] += loads.load_x_n
    acc[INNER_Y] += loads.load_y_n
    if loads.unbalance_n != 0.0 and not outer_only:
        sin_u, cos_u = sin_cos(y[INNER_PHI] + loads.unbalance_phase_rad)
        acc[INNER_X] += loads.unbalance_n * cos_u
        acc[INNER_Y] += loads.unbalance_n * sin_u


@njit(cache=True, inline="always", error_model="numpy")
def _ball_lanes(p, y, work, nd, outer_only):
    """Pass 2: the balls' state into the work lanes, and their pockets' directions (the
    cage's rotation applied to the pocket angles) where a contact needs them."""
    z = p.bodies.n_balls
    # ball j's x, y and phi: q[FIRST_BALL_DOF + k Z + j] (the coordinate-major balls)
    bx0, by0, bphi0 = FIRST_BALL_DOF + X * z, FIRST_BALL_DOF + Y * z, FIRST_BALL_DOF + PHI * z
    # views indexed by the ball alone (no negative-index arithmetic per element)
    qx, qy = segment(y, bx0, z), segment(y, by0, z)
    vx, vy = segment(y, nd + bx0, z), segment(y, nd + by0, z)
    w = segment(y, nd + bphi0, z)
    lane_x, lane_y, lane_vx, lane_vy = work[BALL_X], work[BALL_Y], work[BALL_VX], work[BALL_VY]
    lane_spin = work[BALL_SPIN]
    for j in range(z):
        lane_x[j] = qx[j]
        lane_y[j] = qy[j]
        lane_vx[j] = vx[j]
        lane_vy[j] = vy[j]
        lane_spin[j] = w[j]
    if not outer_only or p.faults.outer_angles:
        pockets = p.pockets
        sin_c, cos_c = sin_cos(y[CAGE_PHI])
        for j in range(z):
            work[POCKET_COS, j] = cos_c * pockets.cos[j] - sin_c * pockets.sin[j]
            work[POCKET_SIN, j] = sin_c * pockets.cos[j] + cos_c * pockets.sin[j]


@njit(cache=True, inline="always", error_model="numpy")
def _surface_terms(ref, y, work, outer_only):
    """Pass 3 (faults only): the contact angles and the surface terms of the races whose
    contacts need them (``ref``: ``params_ref`` of the parameters). Returns, for the outer
    and the inner race, how many contacts lie in a fixed window of a gap on it
    (``race_surface_terms``), or ``NOT_TESTED`` where its angles are not computed."""
    p = deref(ref)
    over_outer, over_inner = NOT_TESTED, NOT_TESTED
    faults = p.faults
    z = p.bodies.n_balls
    inner_angles = faults.inner_angles and not outer_only
    if faults.outer_angles or inner_angles:
        # the cage's angle read once (a store into work might otherwise change y) and
        # a row view: the loop vectorises
        cage_phi = y[CAGE_PHI]
        pocket_angle, angle_rad = work[POCKET_ANGLE], p.pockets.angle_rad
        for j in range(z):
            pocket_angle[j] = cage_phi + angle_rad[j]
        if faults.outer_angles:
            over_outer = race_surface_terms(ref, y, work, Surface.OUTER_RACE)
        if inner_angles:
            over_inner = race_surface_terms(ref, y, work, Surface.INNER_RACE)
    return over_outer, over_inner


@njit(cache=True, inline="always", error_model="numpy")
def _sum_ball_forces(p, work, acc, outer_only):
    """Pass 6: the balls' accelerations from their contact forces and weight, and the sums
    of the reactions on the rings and the cage (in local variables, which stay in
    registers). With ``outer_only``, only the outer ring's."""
    z = p.bodies.n_balls
    # ball j's x, y and phi: q[FIRST_BALL_DOF + k Z + j] (the coordinate-major balls)
    bx0, by0, bphi0 = FIRST_BALL_DOF + X * z, FIRST_BALL_DOF + Y * z, FIRST_BALL_DOF + PHI * z
    rb = p.races.ball_radius_m
    fx_outer = 0.0
    fy_outer = 0.0
    torque_outer = 0.0
    for j in range(z):
        fx_outer += work[OUTER_ROWS + RACE_FX, j]
        fy_outer += work[OUTER_ROWS + RACE_FY, j]
        torque_outer += work[OUTER_ROWS + RACE_FT, j]
    acc[OUTER_X] -= fx_outer
    acc[OUTER_Y] -= fy_outer
    acc[OUTER_PHI] -= p.races.outer_race_radius_m * torque_outer
    # views indexed by the ball alone (no negative-index arithmetic per element)
    ax, ay, aphi = segment(acc, bx0, z), segment(acc, by0, z), segment(acc, bphi0, z)
    if outer_only:
        for j in range(z):
            ax[j] = 0.0
            ay[j] = 0.0
            aphi[j] = 0.0
        return
    weight_x = p.bodies.mass[FIRST_BALL_DOF] * p.loads.gravity_x_m_s2
    weight_y = p.bodies.mass[FIRST_BALL_DOF] * p.loads.gravity_y_m_s2
    fx_inner = 0.0
    fy_inner = 0.0
    torque_inner = 0.0
    fx_pocket = 0.0
    fy_pocket = 0.0
    torque_pocket = 0.0
    for j in range(z):
        # the edge rows stay zero without local defects
        ax[j] = (
            weight_x
            + work[OUTER_ROWS + RACE_FX, j]
            + work[INNER_ROWS + RACE_FX, j]
            - work[POCKET_FX, j]
            + work[EDGE_FX, j]
        )
        ay[j] = (
            weight_y
            + work[OUTER_ROWS + RACE_FY, j]
            + work[INNER_ROWS + RACE_FY, j]
            - work[POCKET_FY, j]
            + work[EDGE_FY, j]
        )
        aphi[j] = (
            rb * (work[OUTER_ROWS + RACE_FT, j] - work[INNER_ROWS + RACE_FT, j])
            + work[EDGE_TORQUE, j]
        )
        fx_inner += work[INNER_ROWS + RACE_FX, j]
        fy_inner += work[INNER_ROWS + RACE_FY, j]
        torque_inner += work[INNER_ROWS + RACE_FT, j]
        fx_pocket += work[POCKET_FX, j]
        fy_pocket += work[POCKET_FY, j]
        torque_pocket += work[POCKET_TORQUE, j]
    acc[INNER_X] -= fx_inner
    acc[INNER_Y] -= fy_inner
    acc[INNER_PHI] -= p.races.inner_race_radius_m * torque_inner  # reaction; prescribed
    acc[CAGE_X] += fx_pocket
    acc[CAGE_Y] += fy_pocket
    acc[CAGE_PHI] += torque_pocket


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
    recording instants when only outer-ring accelerations are recorded. The compiled
    integrators call ``rhs_ref``, the same with ``params_ref(p)``."""
    rhs_ref(t, y, params_ref(p), dydt, work, bool(outer_only))


# inlined into every caller (a few instructions): the kernel below is compiled once
@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def rhs_ref(t, y, ref, dydt, work, outer_only=False):
    """``rhs`` with ``ref = params_ref(p)`` in place of ``p``. It passes the kernel
    (``rhs_ref_body``) each array as its data pointer (``reference.array_ref``), with
    the two lengths it reads: 5 words where the arrays themselves were 23 (seven or nine
    each), most of them pushed on the stack at every call. ``dydt`` has ``y``'s length,
    ``work`` is ``new_workspace``'s (``N_WORK_ROWS`` rows), all three C-contiguous."""
    rhs_ref_body(
        t,
        ref,
        array_ref(y),
        array_ref(dydt),
        y.shape[0],
        array_ref(work),
        work.shape[1],
        bool(outer_only),
    )


@njit(cache=True, error_model="numpy", _nrt=False)
def rhs_ref_body(t, ref, y_at, dydt_at, n_state, work_at, lanes, outer_only):
    """``rhs_ref``'s kernel: ``y``, ``dydt`` (``n_state`` long) and ``work`` (``lanes``
    wide) are rebuilt from their data pointers (``reference.array_at``)."""
    y = array_at(y_at, n_state)
    dydt = array_at(dydt_at, n_state)
    work = array_at(work_at, (N_WORK_ROWS, lanes))
    # each pass reads its parameters from ``ref`` where it runs (``deref``: a load of only
    # the fields it uses). Loaded once at entry, the ~100 fields all the passes read stayed
    # live through the whole function and were copied to its stack at every call
    # (docs/speed.md, session 10)
    nd = deref(ref).bodies.n_dof
    # the velocities and accelerations: views built without numba's slice arithmetic
    # (promises.segment), which every evaluation paid a dozen times
    acc = segment(dydt, nd, nd)
    vel = segment(y, nd, nd)
    for k in range(nd):
        dydt[k] = vel[k]
    _supports_and_loads(deref(ref), y, acc, nd, outer_only)
    _ball_lanes(deref(ref), y, work, nd, outer_only)
    over_outer, over_inner = _surface_terms(ref, y, work, outer_only)
    race_contacts(deref(ref).races, deref(ref).faults.pits, y, work, nd, Surface.OUTER_RACE)
    if not outer_only:
        race_contacts(deref(ref).races, deref(ref).faults.pits, y, work, nd, Surface.INNER_RACE)
        pocket_contacts(deref(ref).pockets, y, work, nd)
    if deref(ref).faults.edges.body.shape[0] > 0:
        edge_contacts(ref, y, work, acc, nd, outer_only, over_outer, over_inner)
    _sum_ball_forces(deref(ref), work, acc, outer_only)
    inv_mass = deref(ref).bodies.inv_mass
    for k in range(nd):
        acc[k] *= inv_mass[k]
    acc[INNER_PHI] = deref(ref).loads.shaft_accel_rad_s2  # prescribed shaft rotation
