"""Spectra, line amplitudes and band energies.

Normalisation (used throughout ``bearing_cli.features``):

* ``amplitude_spectrum``: one-sided, Hann-windowed, scaled by ``2 / sum(w)`` so that a
  sine of amplitude A whose frequency falls on a bin shows a peak of height A (DC is scaled
  by ``1 / sum(w)``). Unit: the signal's unit (e.g. m/s^2), frequencies in Hz.
* ``line_amplitude``: the amplitude A of a sinusoid near a frequency, from the power of the
  Hann main lobe (peak bin +- 2 bins) divided by the window's equivalent noise bandwidth
  (1.5 bins): exact within 0.1 % wherever the tone falls between bins (no scalloping loss).
* ``band_energy``: mean-square value (signal unit squared) of the part of the signal in a
  band, from the rectangular-window periodogram, so that the sum over all bands equals
  ``mean(x^2)`` (Parseval). A sine of amplitude A inside the band gives A^2/2.

References: Harris, "On the use of windows for harmonic analysis with the DFT",
Proc. IEEE 66 (1978) 51-83 (window gains, ENBW); Randall (2011) ch. 3.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np
import scipy.fft as sp_fft

HANN_ENBW_BINS = 1.5
LOBE_BINS = 2  # half-width of the Hann main lobe, in bins
DEFAULT_BANDS_HZ: tuple[tuple[float, float], ...] = (
    (0.0, 1000.0),
    (1000.0, 4000.0),
    (4000.0, 6500.0),
    (6500.0, 7500.0),  # the 7 kHz region
    (8000.0, 10000.0),  # the paper's 8-10 kHz band
    (10000.0, 20000.0),
    (20000.0, 50000.0),
)


@lru_cache(maxsize=16)
def _hann(n: int) -> np.ndarray:
    w = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)
    w.setflags(write=False)
    return w


@lru_cache(maxsize=16)
def rfft_freqs(n: int, fs: float) -> np.ndarray:
    """Frequencies (Hz) of the ``rfft`` bins of ``n`` samples at ``fs``; cached, read-only."""
    f = sp_fft.rfftfreq(int(n), 1.0 / float(fs))
    f.setflags(write=False)
    return f


def hann(n: int) -> np.ndarray:
    """Periodic Hann window of length ``n`` (DFT-even, Harris 1978); cached, read-only."""
    return _hann(int(n))


def amplitude_spectrum(x, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Hann amplitude spectrum ``(freqs_hz, amplitude)`` of ``x`` sampled at ``fs``.

    Scaled so that a bin-centred sine of amplitude A shows A (see module docstring).
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    w = hann(n)
    amp = np.abs(sp_fft.rfft(x * w)) * (2.0 / w.sum())
    amp[0] *= 0.5
    if n % 2 == 0:
        amp[-1] *= 0.5
    return rfft_freqs(n, fs), amp


def _window_bins(freqs: np.ndarray, f_lo: float, f_hi: float) -> tuple[int, int]:
    df = freqs[1] - freqs[0]
    lo = max(int(np.ceil(f_lo / df)), 1)
    hi = min(int(np.floor(f_hi / df)), freqs.shape[0] - 1)
    return lo, hi


def line_amplitude(
    freqs: np.ndarray, amp: np.ndarray, f0: float, half_width_hz: float
) -> tuple[float, float]:
    """Amplitude and frequency of the strongest line within ``f0 +- half_width_hz``.

    ``amp`` is an ``amplitude_spectrum``; the search window is widened to at least +- 1 bin.
    The amplitude is ``sqrt(sum of amp^2 over peak +- 2 bins / 1.5)`` (Hann main-lobe power
    over its ENBW) when the strongest bin is a local maximum; when it is not (the window
    only catches the skirt of a line outside it) the bin's own value is returned.
    Returns ``(nan, nan)`` when the window lies outside the spectrum.
    """
    if not np.isfinite(f0) or f0 <= 0:
        return float("nan"), float("nan")
    df = freqs[1] - freqs[0]
    hw = max(half_width_hz, df)
    lo, hi = _window_bins(freqs, f0 - hw, f0 + hw)
    if hi < lo:
        return float("nan"), float("nan")
    k = lo + int(np.argmax(amp[lo : hi + 1]))
    if (k > 0 and amp[k - 1] > amp[k]) or (k + 1 < amp.shape[0] and amp[k + 1] > amp[k]):
        return float(amp[k]), float(freqs[k])
    a, b = max(k - LOBE_BINS, 0), min(k + LOBE_BINS + 1, amp.shape[0])
    power = float(np.sum(amp[a:b] ** 2))
    return float(np.sqrt(power / HANN_ENBW_BINS)), float(freqs[k])


def noise_floor(
    freqs: np.ndarray,
    amp: np.ndarray,
    f0: float,
    exclude_hz: float,
    width: float = 0.1,
    min_bins: int = 25,
) -> float:
    """Local noise floor near ``f0`` in the units of ``line_amplitude``.

    Median of ``amp^2`` over ``f0 (1 +- width)`` (at least ``min_bins`` bins each side),
    leaving out ``f0 +- exclude_hz``; for Gaussian noise ``amp^2`` is exponential, so
    ``median / ln 2`` is its mean and the floor is what ``line_amplitude`` returns on pure
    noise: ``sqrt(5 mean / 1.5)``. NaN if fewer than 5 bins remain.
    """
    df = freqs[1] - freqs[0]
    if not np.isfinite(f0) or f0 <= 0:
        return float("nan")
    hw = max(width * f0, min_bins * df)
    lo, hi = _window_bins(freqs, f0 - hw, f0 + hw)
    if hi < lo:
        return float("nan")
    seg_f = freqs[lo : hi + 1]
    seg = amp[lo : hi + 1] ** 2
    keep = np.abs(seg_f - f0) > max(exclude_hz, df) + LOBE_BINS * df
    if np.count_nonzero(keep) < 5:
        return float("nan")
    mean_power = float(np.median(seg[keep])) / np.log(2.0)
    return float(np.sqrt((2 * LOBE_BINS + 1) * mean_power / HANN_ENBW_BINS))


def power_spectrum(x, fs: float, spectrum: np.ndarray | None = None):
    """One-sided periodogram ``(freqs_hz, P)`` with ``sum(P) == mean(x^2)`` (Parseval).

    Rectangular window; ``spectrum`` may pass a precomputed ``rfft(x)``.
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    X = sp_fft.rfft(x) if spectrum is None else spectrum
    p = (np.abs(X) ** 2) * (2.0 / (n * n))
    p[0] *= 0.5
    if n % 2 == 0:
        p[-1] *= 0.5
    return rfft_freqs(n, fs), p


def band_energy(
    x, fs: float, f_lo: float, f_hi: float, spectrum: np.ndarray | None = None
) -> float:
    """Mean-square value of ``x`` in ``[f_lo, f_hi)`` Hz (signal unit squared).

    A sine of amplitude A in the band gives A^2/2; white noise of variance s^2 gives
    ``s^2 (f_hi - f_lo) / (fs/2)``. NaN if the band starts above the Nyquist frequency.
    """
    freqs, p = power_spectrum(x, fs, spectrum)
    return _band_sum(freqs, p, f_lo, f_hi, fs)


def _band_sum(freqs, p, f_lo, f_hi, fs) -> float:
    if f_lo >= fs / 2:
        return float("nan")
    mask = (freqs >= f_lo) & (freqs < f_hi)
    if f_hi >= fs / 2:
        mask |= freqs == freqs[-1]
    return float(np.sum(p[mask]))


def band_name(f_lo: float, f_hi: float) -> str:
    """Column name of a band energy: ``band_8000_10000`` (Hz)."""
    return f"band_{f_lo:g}_{f_hi:g}"


def spectral_features(
    x,
    fs: float,
    shaft_hz: float,
    fault_hz: dict[str, float],
    bands: Sequence[tuple[float, float]] = DEFAULT_BANDS_HZ,
    slip: float = 0.02,
    shaft_tolerance: float = 0.01,
    spectrum: np.ndarray | None = None,
) -> dict[str, float]:
    """Line amplitudes and band energies of ``x`` (centred first).

    * ``spec_1x``, ``spec_2x``: amplitude at 1x and 2x shaft speed (+- ``shaft_tolerance``);
    * ``spec_<name>`` for each entry of ``fault_hz`` (e.g. ``ftf``, ``bpfo``, ``bpfi``,
      ``2bsf``), searched within +- ``slip``;
    * ``band_<lo>_<hi>`` mean-square energy and ``band_rel_<lo>_<hi>`` its share of
      ``mean(x^2)`` for each band (NaN above Nyquist).
    """
    x = np.asarray(x, dtype=float)
    x = x - x.mean()
    freqs, amp = amplitude_spectrum(x, fs)
    out: dict[str, float] = {}
    for name, f0 in (("1x", shaft_hz), ("2x", 2 * shaft_hz)):
        out[f"spec_{name}"] = line_amplitude(freqs, amp, f0, shaft_tolerance * f0)[0]
    for name, f0 in fault_hz.items():
        out[f"spec_{name}"] = line_amplitude(freqs, amp, f0, slip * f0)[0]
    if spectrum is None:
        spectrum = sp_fft.rfft(x)
    else:
        spectrum = spectrum.copy()
        spectrum[0] = 0.0
    pf, p = power_spectrum(x, fs, spectrum)
    total = float(np.sum(p))
    for f_lo, f_hi in bands:
        e = _band_sum(pf, p, f_lo, f_hi, fs)
        out[band_name(f_lo, f_hi)] = e
        out["band_rel" + band_name(f_lo, f_hi)[4:]] = e / total if total > 0 else float("nan")
    return out
