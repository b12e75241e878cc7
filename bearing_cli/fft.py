"""A discrete Fourier transform that gives the same bits on every machine.

numpy's FFT (pocketfft) takes its twiddle factors from the C++ library's ``cos`` and
``sin``, which end in libm's CPU-specific variants. The noise the simulation adds to a
record must not depend on the worker, so the one FFT on that path (the shaping of the
sensor's 1/f noise, ``sensor_path.pink_noise``) is this one: iterative radix-2
Cooley-Tukey (decimation in time, bit-reversed input order; Cooley & Tukey 1965, Press et
al., *Numerical Recipes* 3rd ed., sec. 12.2), its twiddles from ``detmath.sin_cos``, every
butterfly in a fixed order. Lengths are powers of two.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import detmath, jit_cache

jit_cache.install()


def next_power_of_two(n: int) -> int:
    """The least power of two ``>= n`` (1 for ``n <= 1``)."""
    return 1 << max(0, int(n) - 1).bit_length()


@njit(cache=True)
def _transform(re, im, sign):
    """In place: ``X_k = sum_j x_j exp(sign 2 pi i j k / N)`` of ``re + i im``, ``N`` a
    power of two."""
    n = re.shape[0]
    j = 0
    for i in range(1, n):  # bit-reversal permutation
        bit = n >> 1
        while j & bit:
            j ^= bit
            bit >>= 1
        j |= bit
        if i < j:
            re[i], re[j] = re[j], re[i]
            im[i], im[j] = im[j], im[i]
    half = n // 2
    w_re = np.empty(max(half, 1))
    w_im = np.empty(max(half, 1))
    for k in range(half):  # exp(sign 2 pi i k / N) once, then by stride for each size
        s, c = detmath.sin_cos(2.0 * math.pi * k / n)
        w_re[k] = c
        w_im[k] = sign * s
    size = 2
    while size <= n:
        step = n // size
        for start in range(0, n, size):
            for k in range(size // 2):
                a = start + k
                b = a + size // 2
                tr = w_re[k * step] * re[b] - w_im[k * step] * im[b]
                ti = w_re[k * step] * im[b] + w_im[k * step] * re[b]
                re[b] = re[a] - tr
                im[b] = im[a] - ti
                re[a] = re[a] + tr
                im[a] = im[a] + ti
        size *= 2


def fft(x: np.ndarray) -> np.ndarray:
    """The DFT ``X_k = sum_j x_j exp(-2 pi i j k / N)`` of ``x`` (real or complex, length a
    power of two), as ``numpy.fft.fft`` defines it (to ~1e-15 of its values)."""
    x = np.asarray(x)
    _check_length(x.shape[0])
    re, im = np.array(x.real, dtype=np.float64), np.array(x.imag, dtype=np.float64)
    _transform(re, im, -1.0)
    return re + 1j * im


def ifft(x: np.ndarray) -> np.ndarray:
    """The inverse DFT ``x_j = (1/N) sum_k X_k exp(2 pi i j k / N)``, as ``numpy.fft.ifft``."""
    x = np.asarray(x)
    _check_length(x.shape[0])
    re, im = np.array(x.real, dtype=np.float64), np.array(x.imag, dtype=np.float64)
    _transform(re, im, 1.0)
    return (re + 1j * im) / x.shape[0]


def _check_length(n: int) -> None:
    if n < 1 or n & (n - 1):
        raise ValueError(f"the transform needs a power-of-two length, got {n}")
