"""Adaptive Dormand-Prince 5(4) integrator with dense output, compiled with numba.

The integrator steps the kernel's right-hand side and, at every recording instant that
falls inside an accepted step, evaluates the 4th-order continuous extension (Dormand &
Prince 1986; the same interpolant as scipy's RK45), calls the right-hand side there and
stores the requested observables. Accelerations are therefore force over mass from the
kernel itself, never a numerical derivative.

Step-size control is Hairer's PI controller (Hairer, Norsett & Wanner, *Solving ODEs I*,
sec. II.4, code DOPRI5): ``err = ||h sum(e_i k_i) / (atol + rtol max(|y|, |y_new|))||_rms``,
``h_new = h err^-(0.2 - 0.75 beta) err_old^beta / safety``. Impacts shrink the step and it
grows back by at most ``MAX_GROWTH`` per step.

Observables: ``obs_kind[m]`` 0 reads ``y[obs_index[m]]``, 1 reads ``dydt[obs_index[m]]``,
2 reads ``contacts.ravel()[obs_index[m]]`` (row ``i // Z``, ball ``i % Z`` of the kernel's
contact output), 3 the largest ``contacts[obs_index[m], :]`` over the balls.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import jit_cache
from .kernel import CONTACT_INNER, CONTACT_OUTER, new_workspace, rhs

# before the @njit(cache=True) below: the cache is keyed on this file, kernel.py and
# layout.py, so a changed kernel is never run from a stale integrator build
jit_cache.install()

# Dormand-Prince 5(4) tableau.
C2, C3, C4, C5 = 1 / 5, 3 / 10, 4 / 5, 8 / 9
A21 = 1 / 5
A31, A32 = 3 / 40, 9 / 40
A41, A42, A43 = 44 / 45, -56 / 15, 32 / 9
A51, A52, A53, A54 = 19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729
A61, A62, A63, A64, A65 = 9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656
B1, B3, B4, B5, B6 = 35 / 384, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84
E1, E3, E4, E5, E6, E7 = (-71 / 57600, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40)
# Dense-output polynomial (rows: stages 1, 3, 4, 5, 6, 7; columns: theta^1..theta^4).
P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)

SAFETY = 0.9
BETA = 0.04
MIN_SHRINK = 0.2
MAX_GROWTH = 10.0

# Status codes of ``integrate``.
OK, NON_FINITE, STEP_COLLAPSE, TOO_MANY_STEPS = 0, 1, 2, 3
STATUS_TEXT = {
    OK: "ok",
    NON_FINITE: "the state became non-finite",
    STEP_COLLAPSE: "the step size collapsed",
    TOO_MANY_STEPS: "the step limit was reached",
}

# Indices of ``stats``.
N_RHS, N_ACCEPTED, N_REJECTED, T_FAIL, H_LAST, MIN_STEP = range(6)
MAX_INNER_CONTACT, MAX_OUTER_CONTACT = 6, 7
N_STATS = 8


# Rows of the integrator's scratch array (``new_scratch``).
K1, K2, K3, K4, K5, K6, K7, Y, Y_STAGE, Y_NEW, ERR, Y_TMP, DYDT_TMP = range(13)
N_SCRATCH = 13


def new_scratch(n_state: int, n_balls: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The arrays ``integrate`` works in: stage derivatives and states (``N_SCRATCH`` rows),
    and the kernel's work arrays for the steps and for the recording instants. They are
    allocated here, outside compiled code, so that the integrator and the kernel run
    without reference counting (numba's NRT would otherwise wrap every kernel call)."""
    return np.zeros((N_SCRATCH, n_state)), new_workspace(n_balls), new_workspace(n_balls)


@njit(cache=True, _nrt=False)
def _error_norm(y, y_new, err, atol, rtol):
    total = 0.0
    n = y.shape[0]
    for i in range(n):
        scale = atol[i] + rtol[i] * max(abs(y[i]), abs(y_new[i]))
        r = err[i] / scale
        total += r * r
    return np.sqrt(total / n)


@njit(cache=True, inline="always", _nrt=False)
def _record(t, h, theta, scratch, params, obs_kind, obs_index, out_row, contact_tmp, outer_only):
    """Store the observables at ``t + theta h`` (dense output of the step from ``t`` held
    in ``scratch``) into ``out_row``; returns whether the right-hand side was evaluated."""
    y, k1, k3, k4 = scratch[Y], scratch[K1], scratch[K3], scratch[K4]
    k5, k6, k7 = scratch[K5], scratch[K6], scratch[K7]
    y_tmp, dydt_tmp = scratch[Y_TMP], scratch[DYDT_TMP]
    q1 = theta
    q2 = theta * theta
    q3 = q2 * theta
    q4 = q3 * theta
    w1 = P[0, 0] * q1 + P[0, 1] * q2 + P[0, 2] * q3 + P[0, 3] * q4
    w3 = P[1, 1] * q2 + P[1, 2] * q3 + P[1, 3] * q4
    w4 = P[2, 1] * q2 + P[2, 2] * q3 + P[2, 3] * q4
    w5 = P[3, 1] * q2 + P[3, 2] * q3 + P[3, 3] * q4
    w6 = P[4, 1] * q2 + P[4, 2] * q3 + P[4, 3] * q4
    w7 = P[5, 1] * q2 + P[5, 2] * q3 + P[5, 3] * q4
    need_rhs = False
    for m in range(obs_kind.shape[0]):
        if obs_kind[m] != 0:
            need_rhs = True
    if need_rhs:
        for i in range(y.shape[0]):
            y_tmp[i] = y[i] + h * (
                w1 * k1[i] + w3 * k3[i] + w4 * k4[i] + w5 * k5[i] + w6 * k6[i] + w7 * k7[i]
            )
        rhs(t + theta * h, y_tmp, params, dydt_tmp, contact_tmp, outer_only)
    for m in range(obs_kind.shape[0]):
        kind = obs_kind[m]
        i = obs_index[m]
        if kind == 0:
            out_row[m] = y[i] + h * (
                w1 * k1[i] + w3 * k3[i] + w4 * k4[i] + w5 * k5[i] + w6 * k6[i] + w7 * k7[i]
            )
        elif kind == 1:
            out_row[m] = dydt_tmp[i]
        elif kind == 2:
            z = params.n_balls
            out_row[m] = contact_tmp[i // z, i % z]
        else:
            largest = contact_tmp[i, 0]
            for j in range(1, params.n_balls):
                largest = max(largest, contact_tmp[i, j])
            out_row[m] = largest
    return need_rhs


# _nrt=False: the driver allocates every array (new_scratch), so no reference counting
@njit(cache=True, _nrt=False)
def integrate(
    y0,
    t0,
    t_end,
    record_t0,
    record_dt,
    n_record,
    params,
    obs_kind,
    obs_index,
    atol,
    rtol,
    h0,
    h_max,
    h_min,
    max_steps,
    out,
    stats,
    y_final,
    scratch,
    contact,
    contact_tmp,
    record_outer_only=False,
):
    """Integrate from ``t0`` to ``t_end``; record ``n_record`` rows of observables at
    ``record_t0 + k record_dt`` into ``out``. Returns a status code (``OK`` ...).

    ``stats`` receives RHS evaluations, accepted and rejected steps, the failure time, the
    last step size, the smallest accepted step and the largest inner and outer contact
    forces at the step ends from ``record_t0`` on; ``y_final`` the final state.
    ``record_outer_only``: the recorded derivatives are outer-ring accelerations only, so
    the recording evaluates ``rhs(..., outer_only=True)``. ``scratch``, ``contact`` and
    ``contact_tmp`` come from ``new_scratch``.
    """
    n = y0.shape[0]
    z = params.n_balls
    k1, k2, k3, k4 = scratch[K1], scratch[K2], scratch[K3], scratch[K4]
    k5, k6, k7 = scratch[K5], scratch[K6], scratch[K7]
    y, y_stage, y_new, err = scratch[Y], scratch[Y_STAGE], scratch[Y_NEW], scratch[ERR]
    for i in range(n):
        y[i] = y0[i]

    t = t0
    h = min(h0, h_max)
    rhs(t, y, params, k1, contact)
    n_rhs = 1
    n_acc = 0
    n_rej = 0
    err_old = 1e-4
    rejected_last = False
    next_rec = 0
    min_step = h_max
    max_inner = 0.0
    max_outer = 0.0
    status = OK
    stats[T_FAIL] = np.nan

    while t < t_end:
        if n_acc + n_rej >= max_steps:
            status = TOO_MANY_STEPS
            stats[T_FAIL] = t
            break
        final = t + h >= t_end
        if final:
            h = t_end - t
        for i in range(n):
            y_stage[i] = y[i] + h * A21 * k1[i]
        rhs(t + C2 * h, y_stage, params, k2, contact)
        for i in range(n):
            y_stage[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i])
        rhs(t + C3 * h, y_stage, params, k3, contact)
        for i in range(n):
            y_stage[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
        rhs(t + C4 * h, y_stage, params, k4, contact)
        for i in range(n):
            y_stage[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
        rhs(t + C5 * h, y_stage, params, k5, contact)
        for i in range(n):
            y_stage[i] = y[i] + h * (
                A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]
            )
        rhs(t + h, y_stage, params, k6, contact)
        for i in range(n):
            y_new[i] = y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i])
        rhs(t + h, y_new, params, k7, contact)
        n_rhs += 6
        for i in range(n):
            err[i] = h * (
                E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]
            )
        en = _error_norm(y, y_new, err, atol, rtol)

        if not np.isfinite(en):
            # a non-finite trial state: retry smaller; fail only if the step collapses
            h *= MIN_SHRINK
            n_rej += 1
            rejected_last = True
            if h < h_min:
                status = NON_FINITE
                stats[T_FAIL] = t
                break
            continue

        if en <= 1.0:
            # accepted: record every sample instant in (t, t + h] (on the final step all
            # that remain: t + h may round below t_end)
            while next_rec < n_record:
                t_rec = record_t0 + next_rec * record_dt
                if t_rec > t + h and not final:
                    break
                if t_rec >= t:
                    theta = min(1.0, (t_rec - t) / h)
                    if _record(
                        t,
                        h,
                        theta,
                        scratch,
                        params,
                        obs_kind,
                        obs_index,
                        out[next_rec],
                        contact_tmp,
                        record_outer_only,
                    ):
                        n_rhs += 1
                next_rec += 1
            t += h
            for i in range(n):
                y[i] = y_new[i]
                k1[i] = k7[i]  # first same as last
            if t >= record_t0:
                # ``contact`` holds the forces at the step end (the k7 evaluation)
                for j in range(z):
                    max_inner = max(max_inner, contact[CONTACT_INNER, j])
                    max_outer = max(max_outer, contact[CONTACT_OUTER, j])
            n_acc += 1
            if h < min_step and t < t_end:
                min_step = h
            fac11 = en ** (0.2 - 0.75 * BETA) if en > 0.0 else 0.0
            fac = fac11 / err_old**BETA / SAFETY
            fac = min(1.0 / MIN_SHRINK, max(1.0 / MAX_GROWTH, fac))
            h_next = h / fac
            if rejected_last:
                h_next = min(h_next, h)
            rejected_last = False
            err_old = max(en, 1e-4)
            h = min(h_next, h_max)
        else:
            fac11 = en ** (0.2 - 0.75 * BETA)
            h = h / min(1.0 / MIN_SHRINK, fac11 / SAFETY)
            n_rej += 1
            rejected_last = True
        if h < h_min:
            status = STEP_COLLAPSE
            stats[T_FAIL] = t
            break

    stats[N_RHS] = n_rhs
    stats[N_ACCEPTED] = n_acc
    stats[N_REJECTED] = n_rej
    stats[H_LAST] = h
    stats[MIN_STEP] = min_step
    stats[MAX_INNER_CONTACT] = max_inner
    stats[MAX_OUTER_CONTACT] = max_outer
    for i in range(n):
        y_final[i] = y[i]
    return status
