"""Condition indicators of bearing vibration signals, and dataset-level feature tables.

Pure signal functions (each ``f(signal, sample rate, params)``, SI units, Hz):

* ``time_domain``: RMS, peak, peak-to-peak, crest, kurtosis, skewness, shape, impulse,
  clearance factors;
* ``norms``: generalised norms ``M_p`` of real-order derivatives (Lahdelma & Juuso 2011);
* ``spectral``: amplitude spectrum, line amplitudes, band energies;
* ``kurtogram``: fast kurtogram (Antoni 2007);
* ``envelope``: demodulation, envelope spectrum, fault-line amplitudes;
* ``extract``: every feature of one channel (``channel_features``) and ``FeatureConfig``;
* ``table``: per-run extraction over an HDF5 dataset in parallel, storage, ranking.
"""

from .envelope import complex_envelope, envelope_features, envelope_spectrum
from .extract import (
    FEATURE_SET_VERSION,
    FeatureConfig,
    channel_features,
    fault_frequencies_hz,
    feature_names,
)
from .kurtogram import Kurtogram, complex_kurtosis, fast_kurtogram
from .norms import generalised_norm, norm_features, real_order_derivative
from .spectral import amplitude_spectrum, band_energy, line_amplitude, spectral_features
from .time_domain import (
    clearance_factor,
    crest_factor,
    impulse_factor,
    kurtosis,
    peak,
    peak_to_peak,
    rms,
    shape_factor,
    skewness,
    time_features,
)

__all__ = [
    "FEATURE_SET_VERSION",
    "FeatureConfig",
    "Kurtogram",
    "amplitude_spectrum",
    "band_energy",
    "channel_features",
    "clearance_factor",
    "complex_envelope",
    "complex_kurtosis",
    "crest_factor",
    "envelope_features",
    "envelope_spectrum",
    "fast_kurtogram",
    "fault_frequencies_hz",
    "feature_names",
    "generalised_norm",
    "impulse_factor",
    "kurtosis",
    "line_amplitude",
    "norm_features",
    "peak",
    "peak_to_peak",
    "real_order_derivative",
    "rms",
    "shape_factor",
    "skewness",
    "spectral_features",
    "time_features",
]
