"""Time-domain condition indicators of a vibration signal.

Each indicator is a pure function of a 1-D signal ``x`` (any unit, e.g. m/s^2).
Definitions follow the usual condition-monitoring textbook forms, e.g. Randall,
*Vibration-based Condition Monitoring* (Wiley 2011), sec. 5.2, and Lahdelma & Juuso,
*Int. J. Condition Monitoring* 1 (2011) 46-53 for shape, impulse and clearance factors.
Moments of order 3 and 4 are central (about the mean); RMS, peak and the factors use
the signal as given (the dataset extractor centres each channel first).
"""

from __future__ import annotations

import numpy as np

TIME_FEATURES = (
    "rms",
    "peak",
    "peak_to_peak",
    "crest_factor",
    "kurtosis",
    "skewness",
    "shape_factor",
    "impulse_factor",
    "clearance_factor",
)


def _as_signal(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise ValueError(f"expected a non-empty 1-D signal, got shape {x.shape}")
    return x


def _ratio(num: float, den: float) -> float:
    return float(num / den) if den > 0 else float("nan")


def rms(x) -> float:
    """Root mean square ``sqrt(mean(x^2))``; a sine of amplitude A gives A/sqrt(2)."""
    x = _as_signal(x)
    return float(np.sqrt(np.mean(x * x)))


def peak(x) -> float:
    """Peak value ``max |x|``."""
    return float(np.max(np.abs(_as_signal(x))))


def peak_to_peak(x) -> float:
    """Peak-to-peak value ``max x - min x``; a sine of amplitude A gives 2A."""
    x = _as_signal(x)
    return float(np.max(x) - np.min(x))


def crest_factor(x) -> float:
    """Crest factor ``peak / rms``; sqrt(2) for a sine, ~4-5 for Gaussian records of 1e5."""
    return _ratio(peak(x), rms(x))


def kurtosis(x) -> float:
    """Kurtosis ``m4 / m2^2`` with central moments (Pearson, not excess).

    1.5 for a sine, 3 for Gaussian noise, large for impulsive signals (Randall 2011).
    """
    x = _as_signal(x)
    d = x - x.mean()
    d2 = d * d
    m2 = d2.mean()
    return _ratio(float(np.mean(d2 * d2)), m2 * m2)


def skewness(x) -> float:
    """Skewness ``m3 / m2^(3/2)`` with central moments; 0 for symmetric distributions."""
    x = _as_signal(x)
    d = x - x.mean()
    m2 = np.mean(d * d)
    return _ratio(float(np.mean(d * d * d)), m2**1.5)


def shape_factor(x) -> float:
    """Shape factor ``rms / mean|x|``; pi/(2 sqrt 2) = 1.1107 for a sine."""
    x = _as_signal(x)
    return _ratio(rms(x), float(np.mean(np.abs(x))))


def impulse_factor(x) -> float:
    """Impulse factor ``peak / mean|x|``; pi/2 for a sine."""
    x = _as_signal(x)
    return _ratio(peak(x), float(np.mean(np.abs(x))))


def clearance_factor(x) -> float:
    """Clearance (margin) factor ``peak / mean(sqrt|x|)^2``.

    For a sine of amplitude A, ``mean(sqrt|x|) = sqrt(A) Gamma(3/4) / (sqrt(pi) Gamma(5/4))``.
    """
    x = _as_signal(x)
    return _ratio(peak(x), float(np.mean(np.sqrt(np.abs(x)))) ** 2)


def time_features(x) -> dict[str, float]:
    """All indicators of ``TIME_FEATURES`` in one pass over the moments of ``x``."""
    x = _as_signal(x)
    ax = np.abs(x)
    pk = float(ax.max())
    ms = float(np.mean(x * x))
    r = float(np.sqrt(ms))
    mean_abs = float(ax.mean())
    mean_sqrt = float(np.mean(np.sqrt(ax)))
    d = x - x.mean()
    d2 = d * d
    m2 = float(d2.mean())
    return {
        "rms": r,
        "peak": pk,
        "peak_to_peak": float(x.max() - x.min()),
        "crest_factor": _ratio(pk, r),
        "kurtosis": _ratio(float(np.mean(d2 * d2)), m2 * m2),
        "skewness": _ratio(float(np.mean(d2 * d)), m2**1.5),
        "shape_factor": _ratio(r, mean_abs),
        "impulse_factor": _ratio(pk, mean_abs),
        "clearance_factor": _ratio(pk, mean_sqrt**2),
    }
