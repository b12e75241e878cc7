"""Generalised norms of a signal and of its real-order derivatives.

Lahdelma & Juuso, "Signal processing and feature extraction by using real order
derivatives and generalised norms", *Int. J. Condition Monitoring* 1(2) (2011) 46-53 and
Part 2, 1(2) 54-66 (the paper's refs. 7-8):

    M_p = ( (1/N) sum_i |x_i|^p )^(1/p)

for a real order ``p`` (p = 2 is the RMS, p = 1 the mean absolute value). The signal may
first be differentiated to a real order ``alpha`` (``alpha = 0``: the signal itself,
``alpha = 1``: d/dt, fractional orders in between), computed in the frequency domain by
multiplying the one-sided FFT by ``(i 2 pi f)^alpha``; the mean is removed with it (the DC
bin is zero for alpha > 0). A derivative of order alpha of a signal in unit U has unit
U s^-alpha.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np
import scipy.fft as sp_fft

DEFAULT_ORDERS: tuple[float, ...] = (0.5, 1.0, 2.0, 3.0, 4.0)
DEFAULT_DERIVATIVES: tuple[float, ...] = (0.0, 0.5, 1.0, 1.5, 2.0)


def generalised_norm(x, p: float) -> float:
    """Generalised norm ``M_p = (mean |x|^p)^(1/p)`` (Lahdelma & Juuso 2011), ``p != 0``.

    For a sine of amplitude A: ``M_p = A (Gamma((p+1)/2) / (sqrt(pi) Gamma(p/2+1)))^(1/p)``.
    """
    if p == 0:
        raise ValueError("the generalised norm needs p != 0")
    a = np.abs(np.asarray(x, dtype=float))
    return float(_mean_power(a, float(p)) ** (1.0 / p))


def _mean_power(a: np.ndarray, p: float) -> float:
    """``mean(a^p)`` for ``a >= 0`` with cheap paths for the common orders."""
    if p == 1.0:
        return float(a.mean())
    if p == 2.0:
        return float(np.mean(a * a))
    if p == 3.0:
        return float(np.mean(a * a * a))
    if p == 4.0:
        a2 = a * a
        return float(np.mean(a2 * a2))
    if p == 0.5:
        return float(np.mean(np.sqrt(a)))
    if p < 0:
        with np.errstate(divide="ignore"):
            return float(np.mean(a**p))
    return float(np.mean(a**p))


def real_order_derivative(x, fs: float, alpha: float, spectrum: np.ndarray | None = None):
    """Derivative of real order ``alpha`` of ``x`` sampled at ``fs`` Hz (FFT method).

    ``D^alpha x = IFFT[(i 2 pi f)^alpha FFT x]`` (Lahdelma & Juuso 2011); the record is
    treated as periodic, the DC bin is zeroed for ``alpha > 0`` and the Nyquist bin keeps
    only its real part (``irfft``). ``spectrum`` may pass a precomputed ``rfft(x)``.
    For ``A sin(2 pi f0 t)`` the result is ``A (2 pi f0)^alpha sin(2 pi f0 t + alpha pi/2)``.
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[-1]
    X = sp_fft.rfft(x) if spectrum is None else spectrum
    if alpha == 0:
        return sp_fft.irfft(X, n) if spectrum is not None else x.copy()
    return sp_fft.irfft(X * _derivative_gain(n, float(fs), float(alpha)), n)


@lru_cache(maxsize=32)
def _derivative_gain(n: int, fs: float, alpha: float) -> np.ndarray:
    """``(i 2 pi f)^alpha`` on the ``rfft`` bins, DC zeroed (cached: runs share lengths)."""
    w = 2.0 * np.pi * np.fft.rfftfreq(n, 1.0 / fs)
    gain = w**alpha * np.exp(0.5j * np.pi * alpha)
    gain[0] = 0.0
    gain.setflags(write=False)
    return gain


def norm_name(p: float, alpha: float) -> str:
    """Column name of ``M_p`` of the derivative of order ``alpha``: ``norm_p2_a0.5``."""
    return f"norm_p{p:g}_a{alpha:g}"


def norm_features(
    x,
    fs: float,
    orders: Sequence[float] = DEFAULT_ORDERS,
    derivatives: Sequence[float] = DEFAULT_DERIVATIVES,
    spectrum: np.ndarray | None = None,
) -> dict[str, float]:
    """``M_p`` for every ``p`` in ``orders`` of every real-order derivative in ``derivatives``.

    The signal is centred for every alpha (alpha = 0 included), so norms measure the
    vibration, not a static offset. Keys are ``norm_name(p, alpha)``.
    """
    x = np.asarray(x, dtype=float)
    X = sp_fft.rfft(x) if spectrum is None else spectrum
    out: dict[str, float] = {}
    for alpha in derivatives:
        if alpha == 0:
            y = x - x.mean()
        else:
            y = real_order_derivative(x, fs, alpha, spectrum=X)
        a = np.abs(y)
        for p in orders:
            if p == 0:
                raise ValueError("the generalised norm needs p != 0")
            out[norm_name(p, alpha)] = float(_mean_power(a, float(p)) ** (1.0 / p))
    return out
