"""Shared helpers: scenarios built from a few overrides, and line amplitudes of spectra."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from bearing_cli.scenario import scenario_from_dict

BASE = {
    "bearing": "6003",
    "operating": {"shaft_speed_hz": 530.0, "radial_load_n": 100.0, "gravity": {"enabled": False}},
    "sensor": {"sample_rate_hz": 100_000.0},
    "simulation": {"duration_s": 0.02, "warmup_s": 0.01},
    "seed": 0,
}


def _merge(base: dict, changes: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def make_scenario(**changes):
    """The 6003 at 530 Hz under 100 N, gravity off, 20 ms after 10 ms of warm-up, with
    nested ``changes`` merged in (``operating={"unbalance_n": 10}``)."""
    return scenario_from_dict(_merge(BASE, changes), "test scenario")


def line_amplitude(x: np.ndarray, fs: float, freq: float, search_hz: float = 0.0):
    """Amplitude (same unit as ``x``) of the spectral line nearest ``freq`` (within
    ``search_hz``), from a Hann-windowed FFT scaled so a sine of amplitude A reads A;
    returns ``(amplitude, frequency)``."""
    n = len(x)
    w = np.hanning(n)
    spec = np.abs(np.fft.rfft((x - x.mean()) * w)) * 2 / w.sum()
    f = np.fft.rfftfreq(n, 1 / fs)
    band = np.abs(f - freq) <= max(search_hz, f[1])
    i = np.flatnonzero(band)[np.argmax(spec[band])]
    return spec[i], f[i]


def noise_floor(x: np.ndarray, fs: float, freq: float, width_hz: float) -> float:
    """Median Hann spectrum amplitude within +-width_hz of ``freq`` (the local floor)."""
    n = len(x)
    w = np.hanning(n)
    spec = np.abs(np.fft.rfft((x - x.mean()) * w)) * 2 / w.sum()
    f = np.fft.rfftfreq(n, 1 / fs)
    band = (np.abs(f - freq) <= width_hz) & (np.abs(f - freq) > 5 * f[1])
    return float(np.median(spec[band]))


@pytest.fixture
def scenario_factory():
    return make_scenario
