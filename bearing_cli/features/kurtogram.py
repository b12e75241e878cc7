"""Fast kurtogram (Antoni 2007) on a 1/3-binary tree of analytic filter banks.

J. Antoni, "Fast computation of the kurtogram for the detection of transient faults",
*Mech. Syst. Signal Process.* 21 (2007) 108-124.

The analytic signal of ``x`` (band ``[0, fs/2]``, level 0) is split recursively into two
half-bands by a pair of complex quasi-analytic FIR filters (a low-pass prototype, cut-off
0.4 x Nyquist, modulated to the centres of the lower and upper half-bands) followed by
decimation by 2; level ``k`` then holds ``2^k`` bands of width ``fs / 2^(k+1)``. Each node
of level ``k`` is also split into three bands by a ternary bank (prototype cut-off 0.267,
decimation by 3), giving the intermediate level ``k + log2(3)`` with ``3 2^k`` bands of
width ``fs / (3 2^(k+1))``: the levels are 0, 1, 1.6, 2, 2.6, ... as in Antoni's paper.
The upper half-band and the middle third alias to negative frequencies after decimation
and are shifted back by ``(-1)^m``, so every node holds its band in ``[0, fs'/2]`` in
increasing frequency order.

The spectral kurtosis of a band is the kurtosis of its complex envelope ``c``:
``SK = E|c|^4 / (E|c|^2)^2 - 2`` (0 for stationary Gaussian noise, Antoni 2006 MSSP 20
282-307); negative values are clipped to 0 as in the paper. This implementation is our
own: all nodes of a level are filtered and decimated at once in the frequency domain
(product with the filters' DFTs, then spectral folding), which is the same filter bank
applied circularly to the record; the first samples of each node, which the wrap-around
can reach, are left out of the kurtosis as the filter transients are in Antoni's code.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache, lru_cache

import numpy as np
import scipy.fft as sp_fft
from numba import njit
from scipy.signal import firwin

from .. import jit_cache

jit_cache.install()  # before the @njit(cache=True) below

FIR_LENGTH = 16  # prototype order (Antoni's default), the ternary one is 3/2 longer
FIR_CUTOFF = 0.4  # prototype cut-off, fraction of Nyquist


@dataclass(frozen=True)
class Kurtogram:
    """Result of ``fast_kurtogram``.

    ``levels[i]`` is a level (0, 1, 1.585, 2, ...), ``kurtosis[i]`` the SK of its
    ``len(kurtosis[i])`` bands in increasing frequency. ``fc_hz``, ``bandwidth_hz``,
    ``level`` and ``kurtosis_max`` describe the band of largest SK. ``as_map(n_cols)``
    gives the rectangular image for plotting (rows: levels, columns: frequency).
    """

    fs: float
    levels: tuple[float, ...]
    kurtosis: tuple[np.ndarray, ...]
    fc_hz: float
    bandwidth_hz: float
    level: float
    kurtosis_max: float

    @property
    def band_hz(self) -> tuple[float, float]:
        return (self.fc_hz - self.bandwidth_hz / 2, self.fc_hz + self.bandwidth_hz / 2)

    def as_map(self, n_cols: int | None = None) -> np.ndarray:
        """``(n_levels, n_cols)`` array: each level's SK repeated over its bands' columns."""
        if n_cols is None:
            n_cols = int(np.lcm.reduce([len(k) for k in self.kurtosis]))
        cols = (np.arange(n_cols) + 0.5) / n_cols
        rows = [k[np.minimum((cols * len(k)).astype(int), len(k) - 1)] for k in self.kurtosis]
        return np.vstack(rows)


@cache
def _filters(n: int = FIR_LENGTH, cutoff: float = FIR_CUTOFF):
    """Complex analytic filter banks: 2 half-band and 3 third-band filters."""
    t = np.arange(n + 1)
    proto = firwin(n + 1, cutoff)
    binary = [proto * np.exp(2j * np.pi * t * c) for c in (0.125, 0.375)]
    n3 = (3 * n) // 2
    t3 = np.arange(n3 + 1)
    proto3 = firwin(n3 + 1, 2.0 / 3.0 * cutoff)
    ternary = [proto3 * np.exp(2j * np.pi * t3 * c) for c in (1 / 12, 3 / 12, 5 / 12)]
    return tuple(binary), tuple(ternary)


@lru_cache(maxsize=64)
def _filter_dft(bank: str, m: int) -> tuple[np.ndarray, ...]:
    """DFTs on ``m`` points of the binary or ternary filters (cached: runs share lengths)."""
    binary, ternary = _filters()
    bank_filters = binary if bank == "binary" else ternary
    out = tuple(sp_fft.fft(h, m).astype(np.complex64) for h in bank_filters)
    for h in out:
        h.setflags(write=False)
    return out


def _split(spectra: np.ndarray, bank: str) -> np.ndarray:
    """Filter every node by each filter of ``bank`` (``binary``: 2 half-band filters and
    decimation by 2; ``ternary``: 3 third-band filters and decimation by 3), in the
    frequency domain.

    ``spectra`` holds the DFTs (length ``M``, divisible by ``2 down``) of the nodes, one per
    row; filtering is a product with the filter's DFT, decimation folds the spectrum
    (``Y_d[k] = (1/down) sum_r Y[k + r M/down]``) and the shift by ``fs'/2`` of the
    aliased children is a roll by half the new length. Returns the children's DFTs, row
    ``down*i + j`` being child ``j`` of node ``i`` (increasing frequency).
    """
    n_nodes, m = spectra.shape
    down = 2 if bank == "binary" else 3
    md = m // down
    out = np.empty((n_nodes * down, md), dtype=np.complex64)
    spectra = np.ascontiguousarray(spectra, dtype=np.complex64)
    for j, hf in enumerate(_filter_dft(bank, m)):
        # aliased to negative frequencies (odd j): shift by fs'/2
        _fold(spectra, hf, down, md // 2 if j % 2 == 1 else 0, out, j)
    return out


@njit(cache=True)
def _fold(spectra, hf, down, shift, out, j):  # pragma: no cover - compiled
    """``out[down*i + j] = roll(fold(spectra[i] * hf), shift) / down`` for every node i."""
    n_nodes, m = spectra.shape
    md = m // down
    scale = np.float32(1.0 / down)
    for i in range(n_nodes):
        row = down * i + j
        for k in range(md):
            acc = spectra[i, k] * hf[k]
            for r in range(1, down):
                acc += spectra[i, k + r * md] * hf[k + r * md]
            out[row, (k + shift) % md] = acc * scale


@njit(cache=True)
def _row_kurtosis(c, skip):  # pragma: no cover - compiled
    n_rows, n = c.shape
    out = np.zeros(n_rows)
    count = n - skip
    if count <= 0:
        return out
    for i in range(n_rows):
        mr = 0.0
        mi = 0.0
        for k in range(skip, n):
            mr += c[i, k].real
            mi += c[i, k].imag
        mr /= count
        mi /= count
        s2 = 0.0
        s4 = 0.0
        for k in range(skip, n):
            dr = c[i, k].real - mr
            di = c[i, k].imag - mi
            p = dr * dr + di * di
            s2 += p
            s4 += p * p
        m2 = s2 / count
        if m2 > 0:
            out[i] = (s4 / count) / (m2 * m2) - 2.0
    return out


def _node_kurtosis(spectra: np.ndarray, skip: int) -> np.ndarray:
    """SK of every node from its DFT, leaving out the first ``skip`` samples."""
    return _row_kurtosis(sp_fft.ifft(spectra, axis=1), skip)


def complex_kurtosis(c: np.ndarray, axis: int = -1) -> np.ndarray:
    """Spectral kurtosis ``E|c|^4 / (E|c|^2)^2 - 2`` of complex envelopes along ``axis``.

    The mean is removed first; 0 for circular complex Gaussian noise; 0 where ``c`` is 0.
    """
    c = c - c.mean(axis=axis, keepdims=True)
    p = c.real**2 + c.imag**2
    m2 = p.mean(axis=axis, dtype=float)
    m4 = (p * p).mean(axis=axis, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        k = m4 / (m2 * m2) - 2.0
    return np.where(m2 > 0, k, 0.0)


def max_level(n_samples: int) -> int:
    """Deepest sensible level: ``log2(N) - 7`` (Antoni 2007), at least 1."""
    return max(int(np.floor(np.log2(max(n_samples, 2)))) - 7, 1)


def fast_kurtogram(x, fs: float, nlevel: int = 6) -> Kurtogram:
    """Fast kurtogram of ``x`` sampled at ``fs`` Hz down to level ``nlevel``.

    ``nlevel`` is capped at ``max_level(len(x))``. The best band is the (level, band) of
    largest SK; ties go to the coarser level. See the module docstring for the method.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.shape[0] < 64:
        raise ValueError("the kurtogram needs a 1-D signal of at least 64 samples")
    nlevel = int(min(max(nlevel, 1), max_level(x.shape[0])))
    _, ternary = _filters()
    # the filtering is circular: drop the samples a wrap-around could reach
    skip = 2 * len(ternary[0])
    unit = 3 * 2 ** (nlevel + 1)
    n = (x.shape[0] // unit) * unit
    x = x[:n] - x[:n].mean()
    # analytic signal: positive frequencies, doubled (n is even); single precision in the
    # tree: SK needs ~4 digits, float32 halves the memory traffic
    spectra = np.zeros((1, n), dtype=np.complex64)
    spectra[0, : n // 2 + 1] = sp_fft.rfft(x)
    spectra[0, 1 : n // 2] *= 2.0
    levels: list[float] = [0.0]
    kurt: list[np.ndarray] = [_node_kurtosis(spectra, skip)]
    for k in range(1, nlevel + 1):
        if k <= nlevel - 1:
            ternary_k = _node_kurtosis(_split(spectra, "ternary"), skip)
        spectra = _split(spectra, "binary")
        levels.append(float(k))
        kurt.append(_node_kurtosis(spectra, skip))
        if k <= nlevel - 1:
            levels.append(k - 1 + float(np.log2(3.0)))
            kurt.append(ternary_k)
    kurt = [np.maximum(np.nan_to_num(kk), 0.0) for kk in kurt]
    best_level, best_band, best_k = 0, 0, -1.0
    for i, kk in enumerate(kurt):
        j = int(np.argmax(kk))
        if kk[j] > best_k:
            best_level, best_band, best_k = i, j, float(kk[j])
    n_bands = len(kurt[best_level])
    bw = fs / 2.0 / n_bands
    return Kurtogram(
        fs=float(fs),
        levels=tuple(levels),
        kurtosis=tuple(kurt),
        fc_hz=(best_band + 0.5) * bw,
        bandwidth_hz=bw,
        level=levels[best_level],
        kurtosis_max=best_k,
    )
