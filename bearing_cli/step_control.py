"""Step-size control shared by the compiled integrators (``integrator``, ``imex``,
``rosenbrock``).

Each integrator computes its error norm ``err`` (``integrator.error_norm``: an RMS of the
embedded error over ``atol + rtol max(|y|, |y_new|)``, accepted when ``err <= 1``) and asks
this module for the next step:

- ``pi_accepted`` / ``pi_rejected``: Hairer's PI controller (Hairer, Norsett & Wanner,
  *Solving ODEs I*, sec. II.4, code DOPRI5; Gustafsson 1991),
  ``h_new = h err^-(1/(q+1) - 0.75 beta) err_old^beta / safety`` for an embedded estimate of
  order ``q`` (``pi_exponent``), limited to ``[1/MAX_GROWTH, 1/MIN_SHRINK]`` as a divisor;
  used by Dormand-Prince and the IMEX method.
- ``i_accepted`` / ``i_rejected``: the elementary controller
  ``h_new = h min(max_growth, max(MIN_SHRINK, safety err^-1/(q+1)))``, used by the
  Rosenbrock-W method (its order-2 estimate jumps with the Jacobian's refresh, which a PI
  term would feed back).

After a rejection the next accepted step does not grow. A non-finite trial state retries
with the step times ``MIN_SHRINK``. ``step_collapsed`` says when the next step has become
too small to go on. Every function is ``inline="always"``: the integrators'
loops compile them in place, with the operations in the order they had there. The powers
are ``detmath.pow_fast`` (libm's ``pow`` differs between CPUs in the last bit, and a step size
that differs in one bit gives another realisation of the chaotic model).
"""

from __future__ import annotations

from numba import njit

from . import jit_cache
from .detmath import pow_fast

jit_cache.install()

SAFETY = 0.9
BETA = 0.04
MIN_SHRINK = 0.2
MAX_GROWTH = 10.0
ERR_OLD_FLOOR = 1e-4  # the PI controller's memory of the last accepted error, at least


def pi_exponent(estimate_order: int) -> float:
    """The PI controller's exponent of the current error for an embedded estimate of
    order ``estimate_order``."""
    return 1.0 / (estimate_order + 1) - 0.75 * BETA


@njit(cache=True, inline="always", _nrt=False)
def pi_accepted(h, err, err_old, exponent, rejected_last):
    """``(h_next, err_old_next)`` after an accepted step of size ``h`` with error ``err``
    (``err_old``: the controller's memory, ``ERR_OLD_FLOOR`` at the start)."""
    fac = (pow_fast(err, exponent) if err > 0.0 else 0.0) / pow_fast(err_old, BETA) / SAFETY
    fac = min(1.0 / MIN_SHRINK, max(1.0 / MAX_GROWTH, fac))
    h_next = h / fac
    if rejected_last:
        h_next = min(h_next, h)
    return h_next, max(err, ERR_OLD_FLOOR)


@njit(cache=True, inline="always", _nrt=False)
def pi_rejected(h, err, exponent):
    """The retried step after step ``h`` was rejected with error ``err > 1``."""
    return h / min(1.0 / MIN_SHRINK, pow_fast(err, exponent) / SAFETY)


@njit(cache=True, inline="always", _nrt=False)
def i_accepted(h, err, exponent, max_growth, rejected_last):
    """The next step after an accepted step ``h`` with error ``err`` (elementary
    controller, ``exponent`` = -1/(q+1))."""
    fac = max_growth if err == 0.0 else min(max_growth, SAFETY * pow_fast(err, exponent))
    fac = max(MIN_SHRINK, fac)
    if rejected_last:
        fac = min(fac, 1.0)
    return h * fac


@njit(cache=True, inline="always", _nrt=False)
def i_rejected(h, err, exponent):
    """The retried step after step ``h`` was rejected with error ``err > 1``."""
    return h * max(MIN_SHRINK, SAFETY * pow_fast(err, exponent))


@njit(cache=True, inline="always", _nrt=False)
def step_collapsed(h, h_min, t, t_end):
    """Whether the next step ``h`` has fallen below ``h_min`` before the span's end ``t_end``
    (``t``: where the integration stands). Not at the end: a final step that was only the
    sliver left before ``t_end`` proposes ten times the sliver, which may be below
    ``h_min`` although the span is done (docs/integrators.md, "A capped run that failed at
    a piece's end")."""
    return h < h_min and t < t_end
