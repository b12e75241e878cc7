"""Envelope analysis: demodulation band, envelope spectrum and fault-line amplitudes.

The signal is band-passed in the frequency domain (ideal band ``[f_lo, f_hi]``), made
analytic and shifted to base band; its magnitude is the envelope (Randall & Antoni,
"Rolling element bearing diagnostics - a tutorial", MSSP 25 (2011) 485-520, sec. 3).
The band comes from the fast kurtogram (``kurtogram.fast_kurtogram``) unless given.
The envelope spectrum is an ``amplitude_spectrum`` of the envelope with its mean removed:
``A (1 + m cos 2 pi fm t) cos 2 pi fc t`` demodulated around ``fc`` shows a line of
height ``A m`` at ``fm``. Fault lines are searched within ``+- slip`` of each harmonic
(the rolling elements slip, so the lines wander by 1-2 %, Randall & Antoni 2011).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import scipy.fft as sp_fft
from scipy.fft import next_fast_len

from .kurtogram import complex_kurtosis, fast_kurtogram
from .spectral import amplitude_spectrum, line_amplitude, noise_floor


def complex_envelope(
    x,
    fs: float,
    band_hz: tuple[float, float],
    spectrum: np.ndarray | None = None,
    min_rate_hz: float = 0.0,
) -> tuple[np.ndarray, float]:
    """Complex envelope of ``x`` in ``band_hz`` and its sample rate ``(c, fs_env)``.

    The bins of ``rfft(x)`` in the band are moved to base band and inverse-transformed on
    ``M >= 2 x band bins`` points, so ``fs_env = M fs / N`` (at least ``min_rate_hz``; never
    above ``fs``); ``|c|`` equals the magnitude of the full-rate analytic band signal.
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    X = sp_fft.rfft(x) if spectrum is None else spectrum
    df = fs / n
    f_lo, f_hi = max(band_hz[0], 0.0), min(band_hz[1], fs / 2)
    if not f_hi > f_lo:
        raise ValueError(f"empty demodulation band {band_hz} Hz at fs = {fs:g} Hz")
    k_lo = max(int(np.ceil(f_lo / df)), 1)
    k_hi = min(int(np.floor(f_hi / df)), X.shape[0] - 1)
    if k_hi < k_lo:
        raise ValueError(f"demodulation band {band_hz} Hz holds no frequency bin")
    seg = X[k_lo : k_hi + 1]
    m = max(2 * seg.shape[0], int(np.ceil(min_rate_hz / df)), 16)
    m = min(next_fast_len(m), n)
    Z = np.zeros(m, dtype=complex)
    Z[: seg.shape[0]] = 2.0 * seg
    # same scaling as the full-length analytic signal: ifft of length m divides by m
    c = sp_fft.ifft(Z) * (m / n)
    return c, m * df


def envelope_spectrum(env, fs_env: float) -> tuple[np.ndarray, np.ndarray]:
    """``amplitude_spectrum`` of the real envelope ``env`` with its mean removed."""
    env = np.asarray(env, dtype=float)
    return amplitude_spectrum(env - env.mean(), fs_env)


def fault_line_features(
    freqs: np.ndarray,
    amp: np.ndarray,
    fault_hz: Mapping[str, float],
    harmonics: int = 3,
    slip: float = 0.02,
    prefix: str = "env",
) -> dict[str, float]:
    """Amplitudes of harmonics ``1..harmonics`` of each fault frequency in a spectrum.

    ``<prefix>_<name>_h<k>``: strongest line within ``k f (1 +- slip)``;
    ``<prefix>_<name>_h<k>_snr_db``: the same over the local noise floor
    (``spectral.noise_floor``), ``20 log10(line / floor)``; ~0 dB on pure noise.
    """
    out: dict[str, float] = {}
    for name, f in fault_hz.items():
        for h in range(1, harmonics + 1):
            f0 = h * f
            a, _ = line_amplitude(freqs, amp, f0, slip * f0)
            floor = noise_floor(freqs, amp, f0, slip * f0)
            key = f"{prefix}_{name}_h{h}"
            out[key] = a
            if np.isfinite(a) and np.isfinite(floor) and floor > 0 and a > 0:
                out[key + "_snr_db"] = float(20.0 * np.log10(a / floor))
            else:
                out[key + "_snr_db"] = float("nan")
    return out


def envelope_features(
    x,
    fs: float,
    fault_hz: Mapping[str, float],
    band_hz: tuple[float, float] | None = None,
    harmonics: int = 3,
    slip: float = 0.02,
    nlevel: int = 6,
    spectrum: np.ndarray | None = None,
) -> dict[str, float]:
    """Envelope-spectrum features of ``x`` for the fault frequencies ``fault_hz`` (Hz).

    ``band_hz=None`` picks the band of largest spectral kurtosis with the fast kurtogram.
    Keys: ``env_band_lo_hz``, ``env_band_hi_hz``, ``env_band_sk`` (spectral kurtosis of the
    complex envelope in the band), ``kurtogram_max`` (NaN for a given band) and
    ``fault_line_features`` of the envelope spectrum.
    """
    x = np.asarray(x, dtype=float)
    out: dict[str, float] = {}
    if band_hz is None:
        kg = fast_kurtogram(x, fs, nlevel=nlevel)
        band_hz = kg.band_hz
        out["kurtogram_max"] = kg.kurtosis_max
    else:
        out["kurtogram_max"] = float("nan")
    f_top = max([harmonics * f * (1 + 3 * slip) for f in fault_hz.values()] + [0.0])
    c, fs_env = complex_envelope(x, fs, band_hz, spectrum=spectrum, min_rate_hz=2.5 * f_top)
    out["env_band_lo_hz"] = float(band_hz[0])
    out["env_band_hi_hz"] = float(band_hz[1])
    out["env_band_sk"] = float(complex_kurtosis(c))
    freqs, amp = envelope_spectrum(np.abs(c), fs_env)
    out.update(fault_line_features(freqs, amp, fault_hz, harmonics, slip))
    return out
