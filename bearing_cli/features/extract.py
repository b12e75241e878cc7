"""All features of one channel, and the feature-set configuration and version."""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
import scipy.fft as sp_fft

from .envelope import envelope_features
from .multiband import multiband_features
from .norms import DEFAULT_DERIVATIVES, DEFAULT_ORDERS, norm_features
from .spectral import DEFAULT_BANDS_HZ, spectral_features
from .time_domain import time_features

# Bump when a definition changes: stored features with another version are recomputed.
FEATURE_SET_VERSION = "1"

FAULT_KEYS = ("ftf", "bpfo", "bpfi", "2bsf")


# |x|^p overflows float64 beyond p ~ 64 for shocks of 1e5 m/s^2; Lahdelma & Juuso use
# derivative orders 0..4; the kurtogram's finest level has 3 x 2^12 bands
MAX_NORM_ORDER = 64.0
MAX_DERIVATIVE_ORDER = 8.0
MAX_KURTOGRAM_LEVEL = 12


@dataclass(frozen=True)
class FeatureConfig:
    """Parameters of the feature set (SI units, Hz). ``digest`` identifies it in the store.

    ``band_hz=None``: demodulation band from the fast kurtogram down to ``nlevel``.
    """

    orders: tuple[float, ...] = DEFAULT_ORDERS
    derivatives: tuple[float, ...] = DEFAULT_DERIVATIVES
    bands_hz: tuple[tuple[float, float], ...] = DEFAULT_BANDS_HZ
    slip: float = 0.02
    shaft_tolerance: float = 0.01
    harmonics: int = 3
    band_hz: tuple[float, float] | None = None
    nlevel: int = 6
    channels: tuple[str, ...] | None = field(default=None)  # None: every 1-D channel
    # band bank of ``multiband`` (None: no mb_ features)
    multiband_width_hz: float | None = 1500.0
    multiband_step_hz: float = 1000.0
    multiband_max_hz: float = 20000.0

    def __post_init__(self):
        # NaN, inf, negative and huge orders are typos (see MAX_NORM_ORDER)
        bad = [p for p in self.orders if not (0 < p <= MAX_NORM_ORDER)]
        if bad or not self.orders:
            raise ValueError(
                f"--orders: norm orders p must lie in (0, {MAX_NORM_ORDER:g}], got"
                f" {', '.join(f'{p:g}' for p in bad) or 'none'}"
            )
        bad = [a for a in self.derivatives if not (0 <= a <= MAX_DERIVATIVE_ORDER)]
        if bad or not self.derivatives:
            raise ValueError(
                f"--derivatives: derivative orders alpha must lie in [0,"
                f" {MAX_DERIVATIVE_ORDER:g}], got {', '.join(f'{a:g}' for a in bad) or 'none'}"
            )
        for lo, hi in self.bands_hz:
            if not (0 <= lo < hi < math.inf):
                raise ValueError(f"band ({lo:g}, {hi:g}) Hz: need 0 <= low < high")
        if self.band_hz is not None and not 0 <= self.band_hz[0] < self.band_hz[1] < math.inf:
            raise ValueError(f"demodulation band {self.band_hz} Hz: need 0 <= low < high")
        if not 0 <= self.slip < 0.5:
            raise ValueError(f"slip must be in [0, 0.5), got {self.slip:g}")
        if self.harmonics < 1 or not 1 <= self.nlevel <= MAX_KURTOGRAM_LEVEL:
            raise ValueError(
                f"--nlevel must lie in [1, {MAX_KURTOGRAM_LEVEL}] and harmonics be >= 1"
            )
        if self.multiband_width_hz is not None and not (
            self.multiband_width_hz > 0 and self.multiband_step_hz > 0
        ):
            raise ValueError("multiband width and step must be > 0 Hz")

    def to_dict(self) -> dict:
        d = asdict(self)
        d["version"] = FEATURE_SET_VERSION
        return d

    @property
    def digest(self) -> str:
        """Short hash of the version and every parameter."""
        text = json.dumps(self.to_dict(), sort_keys=True, default=list)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def fault_frequencies_hz(shaft_hz: float, orders: Mapping[str, float]) -> dict[str, float]:
    """FTF, BPFO, BPFI and 2 x BSF in Hz from orders of the shaft speed (``bsf`` = BSF)."""
    return {
        "ftf": orders["ftf"] * shaft_hz,
        "bpfo": orders["bpfo"] * shaft_hz,
        "bpfi": orders["bpfi"] * shaft_hz,
        "2bsf": 2.0 * orders["bsf"] * shaft_hz,
    }


def channel_features(
    x,
    fs: float,
    shaft_hz: float,
    fault_hz: Mapping[str, float],
    config: FeatureConfig | None = None,
) -> dict[str, float]:
    """Every feature of one channel ``x`` sampled at ``fs`` Hz.

    ``fault_hz`` maps names (``ftf``, ``bpfo``, ``bpfi``, ``2bsf``) to frequencies in Hz.
    The signal is centred; one FFT is shared by norms, bands and demodulation. Keys are
    stable for a given config (NaN where a feature is undefined, e.g. a band above Nyquist).
    """
    config = config or FeatureConfig()
    x = np.asarray(x, dtype=float)
    x = x - x.mean()
    X = sp_fft.rfft(x)
    out = time_features(x)
    out.update(norm_features(x, fs, config.orders, config.derivatives, spectrum=X))
    out.update(
        spectral_features(
            x,
            fs,
            shaft_hz,
            dict(fault_hz),
            config.bands_hz,
            config.slip,
            config.shaft_tolerance,
            spectrum=X,
        )
    )
    out.update(
        envelope_features(
            x,
            fs,
            fault_hz,
            config.band_hz,
            config.harmonics,
            config.slip,
            config.nlevel,
            spectrum=X,
        )
    )
    if config.multiband_width_hz is not None:
        out.update(
            multiband_features(
                x,
                fs,
                shaft_hz,
                fault_hz,
                config.multiband_width_hz,
                config.multiband_step_hz,
                config.slip,
                spectrum=X,
                max_hz=config.multiband_max_hz,
            )
        )
    return out


def feature_names(
    config: FeatureConfig | None = None, fault_names: Sequence[str] = FAULT_KEYS
) -> list[str]:
    """Names returned by ``channel_features`` for ``config`` (order as computed)."""
    config = config or FeatureConfig()
    rng = np.random.default_rng(0)
    x = rng.standard_normal(4096)
    faults = {name: 100.0 + 10 * i for i, name in enumerate(fault_names)}
    return list(channel_features(x, 1e5, 50.0, faults, config))
