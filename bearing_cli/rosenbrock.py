"""Linearly implicit ROS34PW2 integrator with the model's structured Jacobian (numba).

The method
----------
ROS34PW2 (Rang & Angermann 2005, BIT 45:761) is a Rosenbrock-W method: four stages, one
linear system matrix per step, order 3 with an embedded order-2 solution for the step
control, L-stable and stiffly accurate. As a *W*-method it keeps its order with any
approximation ``W`` of the Jacobian (Steihaug & Wolfbrandt 1979; Hairer & Wanner,
*Solving ODEs II*, sec. IV.7), so ``W`` holds only the stiff force laws
(``contact_jacobian``: ball-race and ball-pocket normal contacts, traction in the slip
direction, supports) and every other term stays explicit. L-stability damps the ball's
radial modes between the races (25-80 kHz, far above any recorded band) instead of
resolving them, and the step follows the accuracy of the slow motion and the contact
events, which the embedded error estimate measures.

In the transformed variables ``u_i = h sum_j gamma_ij k_j`` (Hairer & Wanner IV.7, eq.
(7.4')) a stage is

    (I / (h gamma) - W) u_i = f(y + sum_{j<i} a_ij u_j) + sum_{j<i} (c_ij / h) u_j
    y_new = y + sum_i m_i u_i,   err = sum_i (m_i - m^_i) u_i.

The right-hand side is autonomous (the kernel does not read ``t``), so the time-derivative
term vanishes.

The linear system
-----------------
With ``y = [q, v]`` and ``W = [[0, I], [-M^-1 K, -M^-1 C]]`` the stage system
``(I / g - W) [a; b] = [r_q; r_v]`` (``g = h gamma``) reduces to the velocities,

    (M + g C + g^2 K) b = g M r_v - g^2 K r_q,    a = g (r_q + b),

a symmetric system with the arrow structure of the bearing, solved by block elimination
(``arrow``). The prescribed inner-ring rotation has ``b = g r_v``.

Dense output and recording
--------------------------
Between the ends of an accepted step the state is the cubic Hermite interpolant of ``y``
and ``f`` at both ends (third order, as the method), and the recording evaluates the
kernel there exactly as the Dormand-Prince integrator does (``integrator``): the same
``Options``, ``Recording`` and ``StepStats``, so the two are interchangeable.
``f(y_new)`` is the next step's first stage, so a step costs four evaluations of ``rhs``,
one Jacobian and one factorisation.

Step control: the elementary controller of ``step_control``,
``h_new = h min(5, max(MIN_SHRINK, SAFETY err^-1/3))`` on the embedded order-2 estimate,
with the error norm of ``integrator``; the step does not grow right after a rejection.
"""

from __future__ import annotations

from fractions import Fraction
from typing import NamedTuple

import numpy as np
from numba import njit

from . import arrow, contact_jacobian, jit_cache, kernel, step_control
from .channels import STATE
from .integrator import (
    NON_FINITE,
    OK,
    STEP_COLLAPSE,
    TOO_MANY_STEPS,
    StepStats,
    error_norm,
    observable,
    raise_peaks,
)
from .kernel.rhs import params_ref, rhs_ref
from .layout import StateLayout

jit_cache.install()

NAME = "ros34pw2"

# ROS34PW2 in the form of Rang & Angermann (2005): alpha (strictly lower), Gamma (lower,
# diagonal gamma), b and the embedded b^.
GAMMA = 4.3586652150845900e-01
_ALPHA = np.array(
    [
        [0.0, 0.0, 0.0, 0.0],
        [8.7173304301691801e-01, 0.0, 0.0, 0.0],
        [8.4457060015369423e-01, -1.1299064236484185e-01, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ]
)
_GAMMA = np.array(
    [
        [GAMMA, 0.0, 0.0, 0.0],
        [-8.7173304301691801e-01, GAMMA, 0.0, 0.0],
        [-9.0338057013044082e-01, 5.4180672388095326e-02, GAMMA, 0.0],
        [2.4212380706095346e-01, -1.2232505839045147e00, 5.4526025533510214e-01, GAMMA],
    ]
)
_B = np.array([2.4212380706095346e-01, -1.2232505839045147e00, 1.5452602553351020e00, GAMMA])
_B_HAT = np.array([3.7810903145819369e-01, -9.6042292212423178e-02, 0.5, 2.1793326075422950e-01])


def _exact_lower_inverse(g: list[list[Fraction]]) -> list[list[Fraction]]:
    """The inverse of a lower-triangular matrix, exactly (forward substitution)."""
    n = len(g)
    inv = [[Fraction(0)] * n for _ in range(n)]
    for j in range(n):
        inv[j][j] = 1 / g[j][j]
        for i in range(j + 1, n):
            inv[i][j] = -sum(g[i][k] * inv[k][j] for k in range(j, i)) / g[i][i]
    return inv


def _transformed_coefficients():
    """``a = alpha Gamma^-1``, ``c = diag(1/gamma) - Gamma^-1``, ``m = b Gamma^-1`` and
    ``m - m^`` (Hairer & Wanner IV.7), in exact rational arithmetic on the doubles above,
    each rounded once. ``np.linalg.inv`` and ``@`` sum in the order of the CPU's BLAS
    kernel and gave other last bits on AVX-512, AVX2 and SSE3 kernels (docs/model.md §16):
    the compiled integrator freezes these arrays, so every step of a ``ros34pw2`` run
    depended on the machine that compiled it."""

    def exact(rows) -> list[list[Fraction]]:  # a double's exact binary value
        return [[Fraction(float(x)) for x in row] for row in rows]

    alpha, gamma = exact(_ALPHA), exact(_GAMMA)
    b, b_hat = exact([_B])[0], exact([_B_HAT])[0]
    inv = _exact_lower_inverse(gamma)
    n = len(gamma)

    def times_inv(row):
        return [sum(row[k] * inv[k][j] for k in range(n)) for j in range(n)]

    a = [times_inv(row) for row in alpha]
    c = [[(1 / gamma[i][i] if i == j else 0) - inv[i][j] for j in range(n)] for i in range(n)]
    m = times_inv(b)
    e = times_inv([bi - bh for bi, bh in zip(b, b_hat, strict=True)])
    return tuple(np.array(x, dtype=float) for x in (a, c, m, e))


A, C, M, E = _transformed_coefficients()
N_STAGES = 4

# Velocity scale (m/s) of the error test on the rings' centres (simulation.tolerances):
# their in-band vibration is ~1e-4 m/s (a few m/s^2 at 5 kHz), far below the balls'
# orbit speed that sets the scale of the other velocities. An explicit method at its
# stability limit resolves it anyway; a method that steps over the stiffness must be told,
# or its numerical damping (ROS34PW2: zeta ~ 0.026 (omega h)^3) flattens the rings'
# support resonances.
RING_VELOCITY_M_S = 1e-3

# step control: the elementary controller on the order-2 estimate (step_control)
EXPONENT = -1.0 / 3.0
MAX_GROWTH = 5.0

# Rows of ``Workspace.stages``.
U1, U2, U3, U4, F0, F1, Y, Y_STAGE, Y_NEW, ERR, Y_TMP, DYDT_TMP, RHS, K_RQ = range(14)
N_STAGE_ROWS = 14


class Workspace(NamedTuple):
    """Scratch arrays of ``integrate``: stage vectors, the kernel's work arrays (steps and
    recording instants), the Jacobian and its factorisation."""

    stages: np.ndarray
    contact: np.ndarray
    contact_tmp: np.ndarray
    jacobian: contact_jacobian.Jacobian
    factor: arrow.ArrowFactor


def new_workspace(layout: StateLayout) -> Workspace:
    return Workspace(
        np.zeros((N_STAGE_ROWS, layout.n_state)),
        kernel.new_workspace(layout.n_balls),
        kernel.new_workspace(layout.n_balls),
        contact_jacobian.new_jacobian(layout),
        arrow.new_factor(layout),
    )


@njit(cache=True, _nrt=False)
def stage_solve(mass, jac, fac, g, r, u, k_rq, z):
    """``u = (I / g - W)^-1 r`` with ``fac`` holding ``M + g C + g^2 K`` factorised."""
    nd = mass.shape[0]
    arrow.multiply(jac.stiffness, r[:nd], k_rq, z)
    for i in range(nd):
        u[nd + i] = g * mass[i] * r[nd + i] - g * g * k_rq[i]
    u[nd + 2] = g * r[nd + 2]  # prescribed rotation: no system row
    arrow.solve(fac, u[nd:], z)
    for i in range(nd):
        u[i] = g * (r[i] + u[nd + i])


@njit(cache=True, inline="always", _nrt=False)
def _record(t, h, theta, stages, ref, n_balls, recording, row, contact_tmp):
    """Observables at ``t + theta h`` from the Hermite interpolant of the step; returns
    whether the right-hand side was evaluated."""
    y, y_new, f0, f1 = stages[Y], stages[Y_NEW], stages[F0], stages[F1]
    y_tmp, dydt_tmp = stages[Y_TMP], stages[DYDT_TMP]
    th2 = theta * theta
    th3 = th2 * theta
    w_y0 = 2.0 * th3 - 3.0 * th2 + 1.0
    w_f0 = h * (th3 - 2.0 * th2 + theta)
    w_y1 = 1.0 - w_y0
    w_f1 = h * (th3 - th2)
    for i in range(y.shape[0]):
        y_tmp[i] = w_y0 * y[i] + w_y1 * y_new[i] + w_f0 * f0[i] + w_f1 * f1[i]
    need_rhs = False
    for m in range(recording.kind.shape[0]):
        if recording.kind[m] != STATE:
            need_rhs = True
    if need_rhs:
        rhs_ref(t + theta * h, y_tmp, ref, dydt_tmp, contact_tmp, recording.outer_only)
    for m in range(recording.kind.shape[0]):
        row[m] = observable(
            recording.kind[m],
            recording.index[m],
            y_tmp,
            dydt_tmp,
            contact_tmp,
            n_balls,
        )
    return need_rhs


@njit(cache=True, inline="always", _nrt=False)
def record_step(t, h, final, next_rec, stages, ref, n_balls, recording, contact_tmp):
    """Record the instants from ``next_rec`` on that fall in the accepted step ``[t, t + h]``
    (all that are left on the ``final`` step) from its Hermite interpolant (``stages``
    holds y, y_new, f0, f1; ``ref``: ``params_ref`` of the kernel's parameters). Returns
    the next instant to record and the right-hand-side evaluations spent; shared by every
    integrator with this dense output."""
    n_rhs = 0
    while next_rec < recording.out.shape[0]:
        t_rec = recording.t0 + next_rec * recording.dt
        if t_rec > t + h and not final:
            break
        if t_rec >= t:
            theta = min(1.0, (t_rec - t) / h)
            if _record(
                t, h, theta, stages, ref, n_balls, recording, recording.out[next_rec], contact_tmp
            ):
                n_rhs += 1
        next_rec += 1
    return next_rec, n_rhs


# _nrt=False: the driver allocates every array (new_workspace), so no reference counting
@njit(cache=True, _nrt=False)
def integrate(state, t0, t_end, params, options, recording, workspace):
    """Integrate ``state`` from ``t0`` to ``t_end`` like ``integrator.integrate`` (same
    arguments and ``StepStats``), with ROS34PW2 and ``workspace`` from ``new_workspace``."""
    atol, rtol = options.atol, options.rtol
    h_max, h_min, max_steps = options.max_step, options.min_step, options.max_steps
    st = workspace.stages
    contact, contact_tmp = workspace.contact, workspace.contact_tmp
    jac, fac = workspace.jacobian, workspace.factor
    mass = params.bodies.mass
    z = params.bodies.n_balls
    nd = mass.shape[0]
    n = state.shape[0]
    y, y_stage, y_new, err = st[Y], st[Y_STAGE], st[Y_NEW], st[ERR]
    f0, f1, r, k_rq = st[F0], st[F1], st[RHS], st[K_RQ]
    for i in range(n):
        y[i] = state[i]

    t = t0
    h = min(options.first_step, h_max)
    ref = params_ref(params)  # passed to rhs_ref by reference: see params_ref
    # the steps' outer_only, a plain bool like the recording's: a literal False would
    # compile rhs_ref a second time (~40 s of CPU; tests/test_kernel_specialisations.py)
    full = bool(False)  # noqa: UP018
    rhs_ref(t, y, ref, f0, contact, full)
    contact_jacobian.assemble(y, params, contact, jac)
    n_rhs = 1
    n_acc = 0
    n_rej = 0
    rejected_last = False
    next_rec = 0
    min_step = h_max
    status = OK
    t_fail = np.nan

    while t < t_end:
        if n_acc + n_rej >= max_steps:
            status = TOO_MANY_STEPS
            t_fail = t
            break
        final = t + h >= t_end
        if final:
            h = t_end - t
        g = h * GAMMA
        arrow.factor(mass, jac, g, fac)
        for s in range(N_STAGES):
            u = st[U1 + s]
            if s == 0:
                for i in range(n):
                    r[i] = f0[i]
            else:
                for i in range(n):
                    acc = y[i]
                    for m in range(s):
                        acc += A[s, m] * st[U1 + m, i]
                    y_stage[i] = acc
                rhs_ref(t + h, y_stage, ref, r, contact, full)
                n_rhs += 1
                for i in range(n):
                    acc = r[i]
                    for m in range(s):
                        acc += (C[s, m] / h) * st[U1 + m, i]
                    r[i] = acc
            stage_solve(mass[:nd], jac, fac, g, r, u, k_rq, z)
        for i in range(n):
            dy = 0.0
            de = 0.0
            for m in range(N_STAGES):
                dy += M[m] * st[U1 + m, i]
                de += E[m] * st[U1 + m, i]
            y_new[i] = y[i] + dy
            err[i] = de
        en = error_norm(y, y_new, err, atol, rtol)

        if not np.isfinite(en):
            h *= step_control.MIN_SHRINK
            n_rej += 1
            rejected_last = True
            if h < h_min:
                status = NON_FINITE
                t_fail = t
                break
            continue

        if en <= 1.0:
            rhs_ref(t + h, y_new, ref, f1, contact, full)
            n_rhs += 1
            next_rec, n_rec_rhs = record_step(
                t, h, final, next_rec, st, ref, z, recording, contact_tmp
            )
            n_rhs += n_rec_rhs
            t += h
            for i in range(n):
                y[i] = y_new[i]
                f0[i] = f1[i]
            if t >= recording.t0:
                raise_peaks(recording, y, f0, contact, z)
            contact_jacobian.assemble(y, params, contact, jac)
            n_acc += 1
            if h < min_step and t < t_end:
                min_step = h
            h_next = step_control.i_accepted(h, en, EXPONENT, MAX_GROWTH, rejected_last)
            rejected_last = False
            h = min(h_next, h_max)
        else:
            h = step_control.i_rejected(h, en, EXPONENT)
            n_rej += 1
            rejected_last = True
        if step_control.step_collapsed(h, h_min, t, t_end):
            status = STEP_COLLAPSE
            t_fail = t
            break

    for i in range(n):
        state[i] = y[i]
    return StepStats(status, n_rhs, n_acc, n_rej, t_fail, h, min_step)
