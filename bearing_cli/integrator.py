"""Adaptive Dormand-Prince 5(4) integrator with dense output, compiled with numba.

The integrator steps the kernel's right-hand side and, at every recording instant that
falls inside an accepted step, evaluates the 4th-order continuous extension (Dormand &
Prince 1986; the same interpolant as scipy's RK45), calls the right-hand side there and
stores the requested observables. Accelerations are therefore force over mass from the
kernel itself, never a numerical derivative.

Step-size control is Hairer's PI controller (Hairer, Norsett & Wanner, *Solving ODEs I*,
sec. II.4, code DOPRI5): ``err = ||h sum(e_i k_i) / (atol + rtol max(|y|, |y_new|))||_rms``,
``h_new = h err^-(0.2 - 0.75 beta) err_old^beta / safety`` (``step_control``). Impacts
shrink the step and it grows back by at most ``step_control.MAX_GROWTH`` per step.

The call follows scipy's ``solve_ivp`` / ``OdeResult`` by name, within numba's limits
(no allocation, no reference counting): ``integrate(state, t0, t_end, params, options,
recording, workspace)`` takes the step control in ``Options``, what to record in a
``Recording`` and the scratch arrays in a ``Workspace`` (``new_workspace``), all
NamedTuples, and returns the step statistics as a ``StepStats`` NamedTuple;
``IntegrationStats`` adds up those of successive calls on the Python side.

Observables (the kinds of ``bearing_cli.channels``): ``STATE`` reads ``y[i]``,
``DERIVATIVE`` ``dydt[i]``, ``CONTACT`` ``contacts.ravel()[i]`` (row ``i // Z``, ball
``i % Z`` of the kernel's contact output), ``CONTACT_MAX`` the largest ``contacts[i, :]``
over the balls. A ``Recording`` holds two sets of them:
sampled at the recording instants (dense output), and their largest values at the ends of
the accepted steps (``peak_*``: the largest contact forces of the diagnostics).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from . import jit_cache, kernel, step_control
from .channels import CONTACT, DERIVATIVE, STATE
from .kernel.promises import DisjointArrays
from .kernel.rhs import params_ref, rhs_ref

# before the @njit(cache=True) below: the cache is keyed on this file, the kernel and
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

# The workspace's vectors are padded to whole multiples of this many doubles (one AVX-512
# vector, two of AVX2), and the sums over them run over the padding too: loops without
# scalar remainders. The padding stays zero and the kernel never reads it (it reads the
# state by its layout's indices).
VECTOR_PAD = 8

# step control: Hairer's PI controller on the embedded order-4 estimate (step_control)
EXPONENT = step_control.pi_exponent(4)

# Status codes of ``integrate``.
OK, NON_FINITE, STEP_COLLAPSE, TOO_MANY_STEPS = 0, 1, 2, 3
STATUS_TEXT = {
    OK: "ok",
    NON_FINITE: "the state became non-finite",
    STEP_COLLAPSE: "the step size collapsed",
    TOO_MANY_STEPS: "the step limit was reached",
}


class Options(NamedTuple):
    """Step control: the error test ``|err_i| <= atol_i + rtol_i max(|y_i|, |y_new_i|)``
    (per-component arrays), the first, largest and smallest step (s) and the step limit
    (accepted plus rejected)."""

    atol: np.ndarray
    rtol: np.ndarray
    first_step: float
    max_step: float
    min_step: float
    max_steps: int


class Recording(NamedTuple):
    """What ``integrate`` records. Row ``k`` of ``out`` receives the observables
    ``(kind[m], index[m])`` at ``t0 + k dt`` (dense output); ``outer_only``: they need only
    the forces on the outer ring (``rhs(..., outer_only=True)``). ``peak[m]`` is raised to
    the largest value of observable ``(peak_kind[m], peak_index[m])`` at the ends of the
    accepted steps from ``t0`` on (the caller sets where it starts, e.g. ``-inf``)."""

    t0: float
    dt: float
    kind: np.ndarray
    index: np.ndarray
    out: np.ndarray
    outer_only: bool
    peak_kind: np.ndarray
    peak_index: np.ndarray
    peak: np.ndarray


class Workspace(NamedTuple):
    """Scratch arrays of ``integrate``, no two overlapping (``integrate`` declares them
    disjoint: ``kernel.promises.DisjointArrays``): the stage derivatives ``k1`` ... ``k7``,
    the state at the step's start ``y``, the stages' states ``y_stage``, the trial state
    ``y_new``, the squared scaled errors ``err_squared``, the dense-output state and
    derivative at a recording instant, the error test's ``atol`` and ``rtol`` (copied from
    ``Options``), and the kernel's work arrays for the steps and for the recording
    instants. The vectors are padded to whole multiples of ``VECTOR_PAD``: the padding
    stays zero, with ``atol`` 1 and ``rtol`` 0 there, so that it adds nothing to the error
    norm."""

    k1: np.ndarray
    k2: np.ndarray
    k3: np.ndarray
    k4: np.ndarray
    k5: np.ndarray
    k6: np.ndarray
    k7: np.ndarray
    y: np.ndarray
    y_stage: np.ndarray
    y_new: np.ndarray
    err_squared: np.ndarray
    y_dense: np.ndarray
    dydt_dense: np.ndarray
    atol: np.ndarray
    rtol: np.ndarray
    contact: np.ndarray
    contact_dense: np.ndarray


class StepStats(NamedTuple):
    """What one ``integrate`` call reports: a status code (``OK`` ...), RHS evaluations,
    accepted and rejected steps, the failure time (NaN when it did not fail), the last
    step size and the smallest accepted step (the final, shortened step excluded)."""

    status: int
    n_rhs: int
    n_accepted: int
    n_rejected: int
    t_fail: float
    h_last: float
    min_step: float


@dataclass
class IntegrationStats:
    """Statistics over successive ``integrate`` calls (the pieces of one run)."""

    status: int = OK
    n_rhs: int = 0
    n_accepted: int = 0
    n_rejected: int = 0
    t_fail: float = np.nan
    h_last: float = np.nan
    min_step: float = np.inf

    def add(self, piece: StepStats) -> None:
        """Count in the statistics of the next piece."""
        self.status = int(piece.status)
        self.n_rhs += int(piece.n_rhs)
        self.n_accepted += int(piece.n_accepted)
        self.n_rejected += int(piece.n_rejected)
        self.t_fail = float(piece.t_fail)
        self.h_last = float(piece.h_last)
        self.min_step = min(self.min_step, float(piece.min_step))

    @property
    def message(self) -> str:
        return STATUS_TEXT[self.status]


def new_workspace(n_state: int, n_balls: int) -> Workspace:
    """The arrays ``integrate`` works in. They are allocated here, outside compiled code,
    so that the integrator and the kernel run without reference counting (numba's NRT
    would otherwise wrap every kernel call)."""
    n_padded = -(-n_state // VECTOR_PAD) * VECTOR_PAD
    # the vectors are the rows of one block: disjoint, and close together in the caches
    # (allocated one by one they lay scattered, and the paper's defect case took 4 % more
    # L1 misses than instructions saved: docs/speed.md, session 12)
    vectors = np.zeros((len(Workspace._fields) - 2, n_padded))  # k1 ... rtol
    vectors[Workspace._fields.index("atol")] = 1.0  # overwritten up to n_state by integrate
    work = kernel.new_workspace(n_balls), kernel.new_workspace(n_balls)
    return Workspace(*vectors, *work)


@njit(cache=True, inline="always", _nrt=False)
def _padded_length(vector):
    """The length of a workspace vector, as LLVM sees it a whole number of ``VECTOR_PAD``
    (the bits below are zero: it is one), so that its loops need no scalar remainder."""
    return vector.shape[0] & -VECTOR_PAD


@njit(cache=True, _nrt=False)
def error_norm(y, y_new, err, atol, rtol):
    total = 0.0
    n = y.shape[0]
    for i in range(n):
        scale = atol[i] + rtol[i] * max(abs(y[i]), abs(y_new[i]))
        r = err[i] / scale
        total += r * r
    return np.sqrt(total / n)


@njit(cache=True, inline="always", _nrt=False)
def observable(kind, i, y, dydt, contact, n_balls):
    """Observable ``(kind, i)`` of state ``y`` with derivative ``dydt`` and the kernel's
    contact output ``contact`` (see the module docstring)."""
    if kind == STATE:
        return y[i]
    if kind == DERIVATIVE:
        return dydt[i]
    if kind == CONTACT:
        return contact[i // n_balls, i % n_balls]
    value = contact[i, 0]  # CONTACT_MAX
    for j in range(1, n_balls):
        value = max(value, contact[i, j])
    return value


@njit(cache=True, inline="always", _nrt=False)
def _step_error_norm(h, w, n):
    """``error_norm(y, y_new, err, atol, rtol)`` of the step ``h`` held in workspace ``w``
    (``n`` components, the rest padding), with ``err = h (E1 k1 + E3 k3 + ... + E7 k7)``,
    bit for bit, in two loops: the squared scaled errors (vectorised, into
    ``w.err_squared``), then their sum in order, the one part that has to stay
    sequential. The padding's squares are +0, which leave the sum's bits unchanged."""
    y, y_new, err_squared, atol, rtol = w.y, w.y_new, w.err_squared, w.atol, w.rtol
    k1, k3, k4, k5, k6, k7 = w.k1, w.k3, w.k4, w.k5, w.k6, w.k7
    n_padded = _padded_length(y)
    for i in range(n_padded):
        err = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i])
        r = err / (atol[i] + rtol[i] * max(abs(y[i]), abs(y_new[i])))
        err_squared[i] = r * r
    total = 0.0
    for i in range(n_padded):
        total += err_squared[i]
    return np.sqrt(total / n)


@njit(cache=True, inline="always", _nrt=False)
def _record(t, h, theta, w, ref, n_balls, obs_kind, obs_index, out_row, need_rhs, outer_only):
    """Store the observables at ``t + theta h`` (dense output of the step from ``t`` held
    in workspace ``w``) into ``out_row``, evaluating the right-hand side there if
    ``need_rhs``."""
    y, k1, k3, k4, k5, k6, k7 = w.y, w.k1, w.k3, w.k4, w.k5, w.k6, w.k7
    y_dense, dydt_dense = w.y_dense, w.dydt_dense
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
    if need_rhs:
        for i in range(_padded_length(y_dense)):
            y_dense[i] = y[i] + h * (
                w1 * k1[i] + w3 * k3[i] + w4 * k4[i] + w5 * k5[i] + w6 * k6[i] + w7 * k7[i]
            )
        rhs_ref(t + theta * h, y_dense, ref, dydt_dense, w.contact_dense, outer_only)
    for m in range(obs_kind.shape[0]):
        kind = obs_kind[m]
        i = obs_index[m]
        if kind == STATE:
            out_row[m] = y[i] + h * (
                w1 * k1[i] + w3 * k3[i] + w4 * k4[i] + w5 * k5[i] + w6 * k6[i] + w7 * k7[i]
            )
        else:
            out_row[m] = observable(kind, i, y_dense, dydt_dense, w.contact_dense, n_balls)


@njit(cache=True, inline="always", _nrt=False)
def raise_peaks(recording, y, dydt, contact, n_balls):
    """Raise ``recording.peak`` to the observables at a step end (state ``y``, derivative
    ``dydt``, the kernel's contact output ``contact``)."""
    for m in range(recording.peak_kind.shape[0]):
        value = observable(
            recording.peak_kind[m], recording.peak_index[m], y, dydt, contact, n_balls
        )
        recording.peak[m] = max(recording.peak[m], value)


# _nrt=False: the driver allocates every array (new_workspace), so no reference counting;
# DisjointArrays: no two of its arrays overlap, so the sums over the state vectorise
# without run-time overlap tests; error_model="numpy": no zero-divisor test per division
# (every divisor is positive), which kept the error norm's loop scalar
@njit(cache=True, _nrt=False, error_model="numpy", pipeline_class=DisjointArrays)
def integrate(state, t0, t_end, params, options, recording, workspace):
    """Integrate ``state`` (the state at ``t0``, overwritten with the state where the
    integration stops) from ``t0`` to ``t_end`` with the kernel's ``rhs(t, y, params, ...)``
    under ``options`` (``Options``), recording what ``recording`` (``Recording``) asks for,
    in ``workspace`` (``new_workspace``). Returns the ``StepStats``. No two of the arrays
    passed may overlap.
    """
    h0, h_max, h_min, max_steps = (
        options.first_step,
        options.max_step,
        options.min_step,
        options.max_steps,
    )
    record_t0, record_dt = recording.t0, recording.dt
    obs_kind, obs_index, out = recording.kind, recording.index, recording.out
    n_record = out.shape[0]
    record_outer_only = recording.outer_only
    record_needs_rhs = False
    for m in range(obs_kind.shape[0]):
        if obs_kind[m] != STATE:
            record_needs_rhs = True
    w = workspace
    contact = w.contact
    n = state.shape[0]
    k1, k2, k3, k4, k5, k6, k7 = w.k1, w.k2, w.k3, w.k4, w.k5, w.k6, w.k7
    y, y_stage, y_new = w.y, w.y_stage, w.y_new
    n_padded = _padded_length(y)  # the sums over the state run over the padding too
    for i in range(n):
        y[i] = state[i]
        w.atol[i] = options.atol[i]
        w.rtol[i] = options.rtol[i]

    t = t0
    h = min(h0, h_max)
    ref = params_ref(params)  # passed to rhs_ref by reference: see params_ref
    # the steps' outer_only, a plain bool like the recording's: a literal False would
    # compile rhs_ref a second time (~40 s of CPU; tests/test_kernel_specialisations.py)
    full = bool(False)  # noqa: UP018
    rhs_ref(t, y, ref, k1, contact, full)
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
        for i in range(n_padded):
            y_stage[i] = y[i] + h * A21 * k1[i]
        rhs_ref(t + C2 * h, y_stage, ref, k2, contact, full)
        for i in range(n_padded):
            y_stage[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i])
        rhs_ref(t + C3 * h, y_stage, ref, k3, contact, full)
        for i in range(n_padded):
            y_stage[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
        rhs_ref(t + C4 * h, y_stage, ref, k4, contact, full)
        for i in range(n_padded):
            y_stage[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
        rhs_ref(t + C5 * h, y_stage, ref, k5, contact, full)
        for i in range(n_padded):
            y_stage[i] = y[i] + h * (
                A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]
            )
        rhs_ref(t + h, y_stage, ref, k6, contact, full)
        for i in range(n_padded):
            y_new[i] = y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i])
        rhs_ref(t + h, y_new, ref, k7, contact, full)
        n_rhs += 6
        en = _step_error_norm(h, w, n)

        if not np.isfinite(en):
            # a non-finite trial state: retry smaller; fail only if the step collapses
            h *= step_control.MIN_SHRINK
            n_rej += 1
            rejected_last = True
            if h < h_min:
                status = NON_FINITE
                t_fail = t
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
                    _record(
                        t,
                        h,
                        theta,
                        w,
                        ref,
                        params.bodies.n_balls,
                        obs_kind,
                        obs_index,
                        out[next_rec],
                        record_needs_rhs,
                        record_outer_only,
                    )
                    if record_needs_rhs:
                        n_rhs += 1
                next_rec += 1
            t += h
            for i in range(n_padded):
                y[i] = y_new[i]
                k1[i] = k7[i]  # first same as last
            if t >= record_t0:
                # ``contact`` holds the kernel's output at the step end (the k7 evaluation)
                raise_peaks(recording, y, k7, contact, params.bodies.n_balls)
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
        if step_control.step_collapsed(h, h_min, t, t_end):
            status = STEP_COLLAPSE
            t_fail = t
            break

    for i in range(n):
        state[i] = y[i]
    return StepStats(status, n_rhs, n_acc, n_rej, t_fail, h, min_step)
