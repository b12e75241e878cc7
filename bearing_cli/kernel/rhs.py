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
reference (``params_ref``).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.core import cgutils, types
from numba.extending import intrinsic, overload

from .. import jit_cache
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
from .contacts import edge_contacts, pocket_contacts, race_contacts
from .surface_terms import race_surface_terms

# before the @njit(cache=True) below: the cache is keyed on this file and what it imports
jit_cache.install()


def new_workspace(n_balls: int) -> np.ndarray:
    """The ``work`` array ``rhs`` fills (rows in ``layout``): ``work[CONTACT_INNER, j]``,
    ``work[SLIP_OUTER, j]``... are ball ``j``'s contact forces and slip ratios, the other
    rows intermediate results. A healthy model never writes the surface rows, so they keep
    the neutral values set here."""
    work = np.zeros((N_WORK_ROWS, work_lanes(n_balls)))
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
    for k in range(FIRST_BALL_DOF):
        acc[k] = -bodies.support_stiffness[k] * y[k] - bodies.support_damping[k] * y[nd + k]
    if bodies.housing:
        _housing_supports(bodies, y, acc, nd, loads.gravity_x_m_s2, loads.gravity_y_m_s2)
    for b in range(FIRST_BALL_BODY):
        q = N_BODY_DOF * b
        acc[q + X] += bodies.mass[q + X] * loads.gravity_x_m_s2
        acc[q + Y] += bodies.mass[q + Y] * loads.gravity_y_m_s2
    acc[INNER_X] += loads.load_x_n
    acc[INNER_Y] += loads.load_y_n
    if loads.unbalance_n != 0.0 and not outer_only:
        un_angle = y[INNER_PHI] + loads.unbalance_phase_rad
        acc[INNER_X] += loads.unbalance_n * np.cos(un_angle)
        acc[INNER_Y] += loads.unbalance_n * np.sin(un_angle)


@njit(cache=True, inline="always", error_model="numpy")
def _ball_lanes(p, y, work, nd, outer_only):
    """Pass 2: the balls' state into the work lanes, and their pockets' directions (the
    cage's rotation applied to the pocket angles) where a contact needs them."""
    z = p.bodies.n_balls
    # ball j's x, y and phi: q[FIRST_BALL_DOF + k Z + j] (the coordinate-major balls)
    bx0, by0, bphi0 = FIRST_BALL_DOF + X * z, FIRST_BALL_DOF + Y * z, FIRST_BALL_DOF + PHI * z
    for j in range(z):
        work[BALL_X, j] = y[bx0 + j]
        work[BALL_Y, j] = y[by0 + j]
        work[BALL_VX, j] = y[nd + bx0 + j]
        work[BALL_VY, j] = y[nd + by0 + j]
        work[BALL_SPIN, j] = y[nd + bphi0 + j]
    if not outer_only or p.faults.outer_angles:
        pockets = p.pockets
        cos_c = np.cos(y[CAGE_PHI])
        sin_c = np.sin(y[CAGE_PHI])
        for j in range(z):
            work[POCKET_COS, j] = cos_c * pockets.cos[j] - sin_c * pockets.sin[j]
            work[POCKET_SIN, j] = sin_c * pockets.cos[j] + cos_c * pockets.sin[j]


@njit(cache=True, inline="always", error_model="numpy")
def _surface_terms(p, y, work, outer_only):
    """Pass 3 (faults only): the contact angles and the surface terms of the races whose
    contacts need them."""
    faults = p.faults
    z = p.bodies.n_balls
    inner_angles = faults.inner_angles and not outer_only
    if faults.outer_angles or inner_angles:
        for j in range(z):
            work[POCKET_ANGLE, j] = y[CAGE_PHI] + p.pockets.angle_rad[j]
        if faults.outer_angles:
            race_surface_terms(faults, y, work, z, Surface.OUTER_RACE)
        if inner_angles:
            race_surface_terms(faults, y, work, z, Surface.INNER_RACE)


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
    if outer_only:
        for j in range(z):
            acc[bx0 + j] = 0.0
            acc[by0 + j] = 0.0
            acc[bphi0 + j] = 0.0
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
    acc[INNER_X] -= fx_inner
    acc[INNER_Y] -= fy_inner
    acc[INNER_PHI] -= p.races.inner_race_radius_m * torque_inner  # reaction; prescribed
    acc[CAGE_X] += fx_pocket
    acc[CAGE_Y] += fy_pocket
    acc[CAGE_PHI] += torque_pocket


def params_ref(p):
    """``p`` (``KernelParams``) by reference, for ``rhs_ref``: in compiled code a pointer to
    a copy of ``p`` in the caller's frame, so take it once, before the loop that calls
    ``rhs_ref``; in plain Python ``p`` itself. numba passes a tuple flattened, each array as
    its pointers, shape and strides: ~470 words copied into every call of ``rhs(..., p,
    ...)`` (~520 instructions, a tenth of a 12 kHz step), one word into ``rhs_ref``'s."""
    return p


def _deref(ref):
    """The ``KernelParams`` that ``ref`` (``params_ref``) points to."""
    return ref


@intrinsic
def _address_of(typingctx, value):
    """A pointer to a copy of ``value`` in the calling function's stack frame."""

    def codegen(context, builder, signature, args):
        model = context.data_model_manager[value]
        slot = cgutils.alloca_once(builder, model.get_data_type())  # in the entry block
        builder.store(model.as_data(builder, args[0]), slot)
        return slot

    return types.CPointer(value)(value), codegen


@intrinsic
def _load(typingctx, ref):
    """The value ``ref`` points to (``_address_of``)."""

    def codegen(context, builder, signature, args):
        return context.data_model_manager[ref.dtype].load_from_data_pointer(builder, args[0])

    return ref.dtype(ref), codegen


# inlined: the copy has to live in the caller's frame, not in a callee's that returns
@overload(params_ref, inline="always")
def _params_ref_compiled(p):
    return lambda p: _address_of(p)


@overload(_deref, inline="always")
def _deref_compiled(ref):
    if isinstance(ref, types.CPointer):
        return lambda ref: _load(ref)
    return lambda ref: ref  # rhs_ref called from Python, with params_ref(p) = p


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
    rhs_ref(t, y, params_ref(p), dydt, work, outer_only)


@njit(cache=True, error_model="numpy", _nrt=False)
def rhs_ref(t, y, ref, dydt, work, outer_only=False):
    """``rhs`` with ``ref = params_ref(p)`` in place of ``p``."""
    # one load at entry, before any store, so LLVM treats the fields as plain values (and
    # drops the ones rhs does not read)
    p = _deref(ref)
    nd = p.bodies.n_dof
    acc = dydt[nd:]
    for k in range(nd):
        dydt[k] = y[nd + k]
    _supports_and_loads(p, y, acc, nd, outer_only)
    _ball_lanes(p, y, work, nd, outer_only)
    _surface_terms(p, y, work, outer_only)
    race_contacts(p.races, p.faults.pits, y, work, nd, Surface.OUTER_RACE)
    if not outer_only:
        race_contacts(p.races, p.faults.pits, y, work, nd, Surface.INNER_RACE)
        pocket_contacts(p.pockets, y, work, nd)
    if p.faults.edges.body.shape[0] > 0:
        edge_contacts(p, y, work, acc, nd, outer_only)
    _sum_ball_forces(p, work, acc, outer_only)
    for k in range(nd):
        acc[k] *= p.bodies.inv_mass[k]
    acc[INNER_PHI] = p.loads.shaft_accel_rad_s2  # prescribed shaft rotation
