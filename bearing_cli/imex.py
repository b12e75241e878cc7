"""Additive IMEX Runge-Kutta ARK4(3)6L[2]SA with only the balls' own damping implicit.

Why this split
--------------
On the CWRU rig (6205 at 30 Hz, 300 N) the explicit step is pinned by 5-6 real
eigenvalues between -3e5 and -1.2e6 1/s carried by the loaded balls' spin velocities: the
traction law relaxes the spin to rolling at the rate ``(dF_t/dv_slip) r_b^2 / J_b`` per
race contact (docs/integrators.md, "What bounds dopri5's step"). Everything else (the
balls' contact modes, 42 kHz with 6.5 % damping; the rings' band-edge resonances) is
either oscillatory or slow and is best served by a high-order explicit method. So the
implicit part here is each ball's own damping block,

    f_I(y) = -G_j (v_j - v_j(t_n)),   G_j = M_j^-1 C_j   (3x3 on its x, y, spin velocity),

with ``C_j`` the ball's block of ``contact_jacobian``'s damping matrix (the traction
slopes ``mu Q s0^2 / (u_e (s^2 + s0^2)^1.5)`` along each race contact's slip direction,
which couples the spin with the tangential velocity, and the normal contact dampers),
frozen over a step (and assembled every ``REFRESH_EVERY`` steps, below), and ``f_E = f -
f_I``. ``f_E + f_I = f`` exactly and a frozen linear ``f_I`` is a legitimate additive
split, so the method keeps its order whatever ``G`` is; ``G`` only decides which modes
are stepped over. An implicit stage is one 3x3 solve per
ball, no coupled solve. (A spin-only diagonal, tried first, left the spin-tangential
coupling explicit: on the CWRU rig the step stayed near 7.7 us with a quarter of the steps
rejected at rtol 1e-4; the block takes 11.7 us steps with almost none.)

The method
----------
Kennedy & Carpenter (2003), Appl. Numer. Math. 44:139, ARK4(3)6L[2]SA: a 6-stage explicit
RK and an L-stable, stiffly accurate ESDIRK (diagonal 1/4) sharing the weights ``b``
(order 4, coupling conditions included) and the embedded ``b^`` (order 3) for the step
control. With ``F_s = f(Y_s)`` and ``F_I,s`` the implicit part at stage ``s``
(``c^E = c^I``, so this is the usual form with ``-G v`` implicit),

    Y_s = y + h sum_{m<s} (a^E_sm F_m + (a^I_sm - a^E_sm) F_I,m) + h gamma F_I,s
    y_new = y + h sum_s b_s F_s,   err = h sum_s (b_s - b^_s) F_s,

so apart from the balls' velocity rows a stage is an explicit RK stage. Its explicit stability
region holds the imaginary axis to 4.0 and the negative real axis to -4.24, and a
mode damped 6.5 % to ``omega h = 3.91`` (Dormand-Prince: 1.0, -3.31, 2.51;
tests/test_imex.py checks the order and the stiff decay on closed forms).

Step control and output
-----------------------
The error test and norm of ``integrator`` (``simulation.tolerances``), Hairer's PI
controller (``step_control``) with the embedded order 3 (exponent 1/4). ``f(y_new)`` is
the next step's first stage, so a step costs six evaluations of ``rhs`` (as Dormand-Prince)
and the 3x3 inverses ``(I + h gamma G_j)^-1`` (``factor_stages``, every step: they depend
on ``h``). The balls' damping blocks ``G`` (``contact_jacobian.assemble_ball_damping``,
~1.2 evaluations, 13 % of a step on the CWRU rig) are assembled at the start, every
``REFRESH_EVERY`` accepted steps and after a rejected step (with ``rhs`` at ``y`` first,
one more evaluation, unless ``G`` is already ``y``'s), and are kept from the step where
they were assembled in between; the split stays exact, only its stability margin moves.
``REFRESH_EVERY = 8``: on the CWRU rig it takes the same steps as refreshing every step
(within 0.3 %), 5-11 % fewer instructions and 7-14 % less time, and its records agree with
dopri5's by the criterion of docs/integrators.md (no excess that reproduces in another seed
family; "Refreshing the balls' damping blocks every K steps"; ``scripts/bench_refresh.py``);
``new_workspace(layout, 1)`` gives every-step blocks, the records before session 8.
Between the step ends the state is the cubic Hermite interpolant of ``y`` and ``f``
(``rosenbrock``'s recorder, the same rows of the stage array), and ``Options``,
``Recording`` and ``StepStats`` are ``integrator``'s.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from . import contact_jacobian, jit_cache, kernel, rosenbrock, step_control
from .integrator import (
    NON_FINITE,
    OK,
    STEP_COLLAPSE,
    TOO_MANY_STEPS,
    StepStats,
    raise_peaks,
)
from .kernel.promises import DisjointArrays
from .kernel.reference import deref, params_ref
from .kernel.rhs import rhs_ref
from .layout import FIRST_BALL_DOF, N_BODY_DOF, StateLayout

jit_cache.install()

NAME = "ark436l2sa"

# Kennedy & Carpenter (2003), ARK4(3)6L[2]SA, their Table 5 (rational coefficients).
GAMMA = 0.25
A_E = np.zeros((6, 6))
A_E[1, 0] = 1 / 2
A_E[2, :2] = (13861 / 62500, 6889 / 62500)
A_E[3, :3] = (
    -116923316275 / 2393684061468,
    -2731218467317 / 15368042101831,
    9408046702089 / 11113171139209,
)
A_E[4, :4] = (
    -451086348788 / 2902428689909,
    -2682348792572 / 7519795681897,
    12662868775082 / 11960479115383,
    3355817975965 / 11060851509271,
)
A_E[5, :5] = (
    647845179188 / 3216320057751,
    73281519250 / 8382639484533,
    552539513391 / 3454668386233,
    3354512671639 / 8306763924573,
    4040 / 17871,
)
A_I = np.zeros((6, 6))
A_I[1, :2] = (GAMMA, GAMMA)
A_I[2, :3] = (8611 / 62500, -1743 / 31250, GAMMA)
A_I[3, :4] = (5012029 / 34652500, -654441 / 2922500, 174375 / 388108, GAMMA)
A_I[4, :5] = (
    15267082809 / 155376265600,
    -71443401 / 120774400,
    730878875 / 902184768,
    2285395 / 8070912,
    GAMMA,
)
B = np.array([82889 / 524892, 0.0, 15625 / 83664, 69875 / 102672, -2260 / 8211, GAMMA])
A_I[5, :] = B  # stiffly accurate
B_HAT = np.array(
    [
        4586570599 / 29645900160,
        0.0,
        178811875 / 945068544,
        814220225 / 1159782912,
        -3700637 / 11593932,
        61727 / 225920,
    ]
)
C_NODES = A_E.sum(axis=1)
A_DIFF = A_I - A_E  # weight of the implicit parts in the stage sums
E = B - B_HAT
N_STAGES = 6

EXPONENT = step_control.pi_exponent(3)  # PI controller on an order-3 estimate

# Rows of ``Workspace.stages``: those rosenbrock's Hermite recorder reads, then the stages.
# (``Y_STAGE`` is unused: the stages' states are ``Workspace.y_stage``, a padded vector.)
Y, Y_NEW, F0, F1 = rosenbrock.Y, rosenbrock.Y_NEW, rosenbrock.F0, rosenbrock.F1
Y_STAGE, ERR = rosenbrock.Y_STAGE, rosenbrock.ERR
FIRST_STAGE = rosenbrock.N_STAGE_ROWS  # rows of F_2 .. F_6 (F_1 is F0)
N_STAGE_ROWS = FIRST_STAGE + N_STAGES - 1

# The balls' arrays (blocks, implicit parts, velocities) are padded to whole multiples of
# this many lanes (one AVX2 vector) and their loops run over the padding: no scalar
# remainder (9 balls were 2 vectors and a scalar ball whose set-up cost ~130 instructions
# a loop). The padding's blocks stay zero, so its inverses are the identity.
BALL_PAD = 4

# Accepted steps between two assemblies of the balls' damping blocks ``G`` (also assembled
# at the start of ``integrate`` and after a rejected step; docs/integrators.md).
REFRESH_EVERY = 8


class Workspace(NamedTuple):
    """Scratch arrays of ``integrate``, no two overlapping (it declares them disjoint:
    ``kernel.promises.DisjointArrays``): stage derivatives and states, the stages' state
    ``y_stage`` (padded: the balls' loops spill into its tail), the kernel's work arrays
    (steps and recording instants), the Jacobian the balls' damping is read from, each
    ball's ``G = M^-1 C`` and ``(I + h gamma G)^-1`` (3x3 on its x, y, spin
    velocities, as ``[row, column, ball]``), the implicit parts of the stages (``[stage,
    velocity, ball]``), the balls' x, y and spin velocities at the step's start and a
    stage's increments of them (the balls padded to ``BALL_PAD``); ``refresh_every``: the
    accepted steps between two assemblies of ``G``."""

    stages: np.ndarray
    y_stage: np.ndarray
    contact: np.ndarray
    contact_tmp: np.ndarray
    jacobian: contact_jacobian.Jacobian
    relaxation: np.ndarray
    solve: np.ndarray
    implicit: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    vw: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    dw: np.ndarray
    refresh_every: int


def padded_balls(n_balls: int) -> int:
    """The balls' lanes in ``Workspace``: ``n_balls`` up to a multiple of ``BALL_PAD``."""
    return -(-n_balls // BALL_PAD) * BALL_PAD


def new_workspace(layout: StateLayout, refresh_every: int = REFRESH_EVERY) -> Workspace:
    """The workspace of ``integrate`` for ``layout``; ``G`` is assembled every
    ``refresh_every`` (>= 1) accepted steps."""
    if refresh_every < 1:
        raise ValueError(f"refresh_every must be at least 1, got {refresh_every}")
    z = layout.n_balls
    zp = padded_balls(z)
    # the velocities and increments as rows of one block: disjoint, close in the caches
    ball_vectors = np.zeros((6, zp))
    return Workspace(
        np.zeros((N_STAGE_ROWS, layout.n_state)),
        np.zeros(layout.n_state + zp - z),
        kernel.new_workspace(z),
        kernel.new_workspace(z),
        contact_jacobian.new_jacobian(layout),
        np.zeros((N_BODY_DOF, N_BODY_DOF, zp)),
        np.zeros((N_BODY_DOF, N_BODY_DOF, zp)),
        np.zeros((N_STAGES, N_BODY_DOF, zp)),
        *ball_vectors,
        int(refresh_every),
    )


@njit(cache=True, _nrt=False)
def ball_relaxation(y, ref, work, jac, g):
    """``g[:, :, j] = M_j^-1 C_j``: ball ``j``'s damping block (traction slopes in its slip
    directions, the contact dampers along the normals; ``contact_jacobian``) over its mass
    and inertia, at ``y`` (``work``: the kernel's output at ``y``; ``ref``: the parameters
    by reference, ``params_ref``, or the parameters themselves). Lanes past the balls are
    left as they are (zero)."""
    contact_jacobian.assemble_ball_damping(y, ref, work, jac)
    bodies = deref(ref).bodies
    z = bodies.n_balls
    inv_mass = bodies.inv_mass
    for j in range(z):
        for r in range(N_BODY_DOF):
            w = inv_mass[FIRST_BALL_DOF + r * z + j]
            for c in range(N_BODY_DOF):
                g[r, c, j] = w * jac.damping.ball[j, r, c]


@njit(cache=True, inline="always", _nrt=False)
def _ball_lanes(a):
    """The balls' lanes of ``a`` (its last axis), as LLVM sees it a whole number of
    ``BALL_PAD``, so that the loops over them need no scalar remainder."""
    return a.shape[-1] & -BALL_PAD


# inlined into ``integrate`` (DisjointArrays, error_model="numpy"): the loop over the balls
# vectorises (the division's zero test kept it scalar, 736 instructions a step)
@njit(cache=True, inline="always", _nrt=False, error_model="numpy")
def factor_stages(g, hg, solve):
    """``solve[:, :, j] = (I + hg g[:, :, j])^-1`` (3x3, by cofactors), every lane."""
    for j in range(_ball_lanes(g)):
        m00 = 1.0 + hg * g[0, 0, j]
        m01 = hg * g[0, 1, j]
        m02 = hg * g[0, 2, j]
        m10 = hg * g[1, 0, j]
        m11 = 1.0 + hg * g[1, 1, j]
        m12 = hg * g[1, 2, j]
        m20 = hg * g[2, 0, j]
        m21 = hg * g[2, 1, j]
        m22 = 1.0 + hg * g[2, 2, j]
        c00 = m11 * m22 - m12 * m21
        c01 = m12 * m20 - m10 * m22
        c02 = m10 * m21 - m11 * m20
        inv_det = 1.0 / (m00 * c00 + m01 * c01 + m02 * c02)
        solve[0, 0, j] = c00 * inv_det
        solve[1, 0, j] = c01 * inv_det
        solve[2, 0, j] = c02 * inv_det
        solve[0, 1, j] = (m02 * m21 - m01 * m22) * inv_det
        solve[1, 1, j] = (m00 * m22 - m02 * m20) * inv_det
        solve[2, 1, j] = (m01 * m20 - m00 * m21) * inv_det
        solve[0, 2, j] = (m01 * m12 - m02 * m11) * inv_det
        solve[1, 2, j] = (m02 * m10 - m00 * m12) * inv_det
        solve[2, 2, j] = (m00 * m11 - m01 * m10) * inv_det


@njit(cache=True, inline="always", _nrt=False)
def _ball_rows(a, v0, z, lanes):
    """Views of ``lanes`` entries of ``a`` from the first ball of each of the balls' three
    velocity rows (``v0``: the first row's start, ``z`` balls a row), indexed by the ball
    alone (``a[v0 + j]`` took negative-index tests) and made once per ``integrate``: per
    stage their bounds tests cost ~40 instructions."""
    return a[v0 : v0 + lanes], a[v0 + z : v0 + z + lanes], a[v0 + 2 * z : v0 + 2 * z + lanes]


@njit(cache=True, inline="always", _nrt=False)
def _stage(s, h, st, y_stage, sv, implicit, g, solve, w, z):
    """Fill ``y_stage`` with stage ``s`` (>= 1) and ``implicit[s]`` with its implicit
    part: the explicit sums, then a 3x3 solve per ball on its velocities (``sv``: the
    stage's x, y and spin velocities, ``_ball_rows`` of ``y_stage`` with every lane; ``w``:
    the workspace, whose ``vx``, ``vy``, ``vw`` hold them at the step's start,
    ``_start_velocities``; the increments into ``dx``, ``dy``, ``dw``)."""
    y = st[Y]
    for i in range(y.shape[0]):
        acc = A_E[s, 0] * st[F0, i]
        for m in range(1, s):
            acc += A_E[s, m] * st[FIRST_STAGE + m - 1, i]
        y_stage[i] = y[i] + h * acc
    vx, vy, vw, dx, dy, dw = w.vx, w.vy, w.vw, w.dx, w.dy, w.dw
    zp = _ball_lanes(vx)
    # a row's lanes past the balls read the next row (or y_stage's tail), and only feed
    # those lanes
    sx, sy, sw = sv
    # two loops: one that reads the earlier stages' implicit parts, one that writes this
    # stage's, so that neither needs overlap tests between the rows of ``implicit``
    # (with them, LLVM left stages 4 and 5 scalar)
    for j in range(zp):
        d0 = sx[j] - vx[j]
        d1 = sy[j] - vy[j]
        d2 = sw[j] - vw[j]
        for m in range(1, s):  # the first stage's implicit part is zero
            d0 += h * A_DIFF[s, m] * implicit[m, 0, j]
            d1 += h * A_DIFF[s, m] * implicit[m, 1, j]
            d2 += h * A_DIFF[s, m] * implicit[m, 2, j]
        dx[j] = solve[0, 0, j] * d0 + solve[0, 1, j] * d1 + solve[0, 2, j] * d2
        dy[j] = solve[1, 0, j] * d0 + solve[1, 1, j] * d1 + solve[1, 2, j] * d2
        dw[j] = solve[2, 0, j] * d0 + solve[2, 1, j] * d1 + solve[2, 2, j] * d2
    for j in range(zp):
        e0, e1, e2 = dx[j], dy[j], dw[j]
        for r in range(N_BODY_DOF):
            implicit[s, r, j] = -(g[r, 0, j] * e0 + g[r, 1, j] * e1 + g[r, 2, j] * e2)
    # back into the state row by row, in this order: a row's padding lanes spill into the
    # next row's first balls, which the next loop then overwrites; the last row stops at
    # the balls (a housing's velocities follow them)
    for j in range(zp):
        sx[j] = vx[j] + dx[j]
    for j in range(zp):
        sy[j] = vy[j] + dy[j]
    for j in range(z):
        sw[j] = vw[j] + dw[j]


@njit(cache=True, inline="always", _nrt=False)
def _start_velocities(yv, w, z):
    """The balls' velocities (``yv``: ``_ball_rows`` of the state, ``z`` lanes) into
    ``w.vx``, ``w.vy``, ``w.vw``: the stages read them there, arrays of their own, so their
    loops need no overlap tests against the stage state they write. Their padding lanes
    stay zero."""
    vx, vy, vw = w.vx, w.vy, w.vw
    yx, yy, yw = yv
    for j in range(z):
        vx[j] = yx[j]
        vy[j] = yy[j]
        vw[j] = yw[j]


@njit(cache=True, inline="always", _nrt=False)
def _stage_unrolled(s, h, st, y_stage, sv, implicit, g, solve, w, z):
    """``_stage`` with a literal ``s`` in each branch: the sums over the earlier stages
    then have a known length, LLVM unrolls them and vectorises the loop over the state
    (with ``s`` a variable that loop ran scalar, a third of the step's own instructions)."""
    if s == 1:
        _stage(1, h, st, y_stage, sv, implicit, g, solve, w, z)
    elif s == 2:
        _stage(2, h, st, y_stage, sv, implicit, g, solve, w, z)
    elif s == 3:
        _stage(3, h, st, y_stage, sv, implicit, g, solve, w, z)
    elif s == 4:
        _stage(4, h, st, y_stage, sv, implicit, g, solve, w, z)
    else:
        _stage(5, h, st, y_stage, sv, implicit, g, solve, w, z)


@njit(cache=True, inline="always", _nrt=False)
def _combine(h, st):
    """``st[Y_NEW] = y + h sum b_s F_s`` and ``st[ERR] = h sum (b_s - b^_s) F_s``."""
    y, y_new, err = st[Y], st[Y_NEW], st[ERR]
    for i in range(y.shape[0]):
        dy = B[0] * st[F0, i]
        de = E[0] * st[F0, i]
        for m in range(1, N_STAGES):
            dy += B[m] * st[FIRST_STAGE + m - 1, i]
            de += E[m] * st[FIRST_STAGE + m - 1, i]
        y_new[i] = y[i] + h * dy
        err[i] = h * de


# error_model="numpy": no zero-divisor test per division, which kept the loop scalar (the
# scales are positive: atol > 0)
@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def _combine_error_norm(h, st, atol, rtol):
    """``_combine`` and then ``integrator.error_norm(y, y_new, err, atol, rtol)``, bit for
    bit, in three loops: ``y_new``; the squared scaled errors (into ``st[ERR]``); their
    sum in order, the one part that has to stay sequential. (``y_new`` and the error in
    one loop held twelve weights, which LLVM broadcast again in every iteration: 63
    instructions per 4 components.)"""
    y, y_new, err = st[Y], st[Y_NEW], st[ERR]
    n = y.shape[0]
    for i in range(n):
        dy = B[0] * st[F0, i]
        for m in range(1, N_STAGES):
            dy += B[m] * st[FIRST_STAGE + m - 1, i]
        y_new[i] = y[i] + h * dy
    for i in range(n):
        de = E[0] * st[F0, i]
        for m in range(1, N_STAGES):
            de += E[m] * st[FIRST_STAGE + m - 1, i]
        r = h * de / (atol[i] + rtol[i] * max(abs(y[i]), abs(y_new[i])))
        err[i] = r * r
    total = 0.0
    for i in range(n):
        total += err[i]
    return np.sqrt(total / n)


@njit(cache=True, inline="always", _nrt=False)
def _refresh_after_rejection(g_age, t, y, ref, full, scratch, contact, jac, g):
    """Assemble ``g`` at ``y`` again after a rejected step unless it was assembled there
    (``g_age`` 0); the stages overwrote ``contact``, so the kernel runs at ``y`` first
    (into ``scratch``, a free row). Returns the kernel evaluations it made (0 or 1). (A
    work array of its own for the step ends would keep ``y``'s output and save that
    evaluation, but on the CWRU rig the second array tripled the L1 misses:
    docs/speed.md, session 13.)"""
    if g_age == 0:
        return 0
    rhs_ref(t, y, ref, scratch, contact, full)
    ball_relaxation(y, ref, contact, jac, g)
    return 1


# _nrt=False: the driver allocates every array (new_workspace), so no reference counting;
# DisjointArrays: no two of its arrays overlap, so the per-ball loops vectorise;
# error_model="numpy": no zero-divisor tests (every divisor is positive: the blocks'
# determinants near 1, the error scales, the step)
@njit(cache=True, _nrt=False, error_model="numpy", pipeline_class=DisjointArrays)
def integrate(state, t0, t_end, params, options, recording, workspace):
    """Integrate ``state`` from ``t0`` to ``t_end`` like ``integrator.integrate`` (same
    arguments and ``StepStats``), with ARK4(3)6L[2]SA and ``workspace`` from
    ``new_workspace``."""
    atol, rtol = options.atol, options.rtol
    h_max, h_min, max_steps = options.max_step, options.min_step, options.max_steps
    w = workspace
    st, y_stage = w.stages, w.y_stage
    contact, contact_tmp = w.contact, w.contact_tmp
    jac, g, solve, implicit = w.jacobian, w.relaxation, w.solve, w.implicit
    refresh_every = w.refresh_every
    z = params.bodies.n_balls
    nd = params.bodies.mass.shape[0]
    n = state.shape[0]
    y, y_new, f0, f1 = st[Y], st[Y_NEW], st[F0], st[F1]
    for i in range(n):
        y[i] = state[i]
    v0 = nd + FIRST_BALL_DOF
    sv = _ball_rows(y_stage, v0, z, _ball_lanes(w.vx))  # every lane
    yv = _ball_rows(y, v0, z, z)

    t = t0
    h = min(options.first_step, h_max)
    ref = params_ref(params)  # passed to rhs_ref by reference: see params_ref
    # the steps' outer_only, a plain bool like the recording's: a literal False would
    # compile rhs_ref a second time (~40 s of CPU; tests/test_kernel_specialisations.py)
    full = bool(False)  # noqa: UP018
    rhs_ref(t, y, ref, f0, contact, full)
    ball_relaxation(y, ref, contact, jac, g)
    g_age = 0  # accepted steps since ``g`` was assembled (at the current ``y`` if 0)
    n_rhs = 1
    n_acc = 0
    n_rej = 0
    err_old = step_control.ERR_OLD_FLOOR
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
        factor_stages(g, h * GAMMA, solve)
        _start_velocities(yv, w, z)
        for s in range(1, N_STAGES):
            _stage_unrolled(s, h, st, y_stage, sv, implicit, g, solve, w, z)
            rhs_ref(t + C_NODES[s] * h, y_stage, ref, st[FIRST_STAGE + s - 1], contact, full)
        n_rhs += N_STAGES - 1
        en = _combine_error_norm(h, st, atol, rtol)

        if not np.isfinite(en):
            h *= step_control.MIN_SHRINK
            n_rej += 1
            rejected_last = True
            if h < h_min:
                status = NON_FINITE
                t_fail = t
                break
            n_rhs += _refresh_after_rejection(g_age, t, y, ref, full, f1, contact, jac, g)
            g_age = 0
            continue

        if en <= 1.0:
            rhs_ref(t + h, y_new, ref, f1, contact, full)
            n_rhs += 1
            next_rec, n_rec_rhs = rosenbrock.record_step(
                t, h, final, next_rec, st, ref, z, recording, contact_tmp
            )
            n_rhs += n_rec_rhs
            t += h
            for i in range(n):
                y[i] = y_new[i]
                f0[i] = f1[i]
            if t >= recording.t0:
                raise_peaks(recording, y, f0, contact, z)
            g_age += 1
            if g_age >= refresh_every:
                ball_relaxation(y, ref, contact, jac, g)
                g_age = 0
            n_acc += 1
            if h < min_step and t < t_end:
                min_step = h
            h_next, err_old = step_control.pi_accepted(h, en, err_old, EXPONENT, rejected_last)
            rejected_last = False
            h = min(h_next, h_max)
        else:
            h = step_control.pi_rejected(h, en, EXPONENT)
            n_rej += 1
            rejected_last = True
            n_rhs += _refresh_after_rejection(g_age, t, y, ref, full, f1, contact, jac, g)
            g_age = 0
        if step_control.step_collapsed(h, h_min, t, t_end):
            status = STEP_COLLAPSE
            t_fail = t
            break

    for i in range(n):
        state[i] = y[i]
    return StepStats(status, n_rhs, n_acc, n_rej, t_fail, h, min_step)
