"""Spectra, line amplitudes and band energies against closed forms."""

import math

import numpy as np
import pytest

from bearing_cli.features import spectral
from bearing_cli.features.spectral import (
    amplitude_spectrum,
    band_energy,
    line_amplitude,
    noise_floor,
    power_spectrum,
    spectral_features,
)

FS = 100_000.0
N = 100_000  # 1 s: bins every 1 Hz


def tone(a, f, n=N, phase=0.3):
    return a * np.sin(2 * np.pi * f * np.arange(n) / FS + phase)


def test_bin_centred_sine_shows_its_amplitude():
    """Hann window scaled by 2/sum(w): a bin-centred sine of amplitude A peaks at A
    exactly (the window's DFT at 0 is sum(w)); a DC offset c shows c."""
    f, amp = amplitude_spectrum(tone(3.0, 1234.0) + 0.5, FS)
    k = int(np.argmax(amp[1:])) + 1
    assert f[k] == 1234.0
    assert amp[k] == pytest.approx(3.0, rel=1e-9)
    assert amp[0] == pytest.approx(0.5, rel=1e-6)


@pytest.mark.parametrize("offset", [0.0, 0.25, 0.5])
def test_line_amplitude_has_no_scalloping(offset):
    """A tone between bins: the Hann main lobe (+-2 bins) holds 99.9 % of the tone's power
    (ENBW 1.5 bins), so the estimate is within 0.1 % for any bin offset."""
    f0 = 2000.0 + offset
    freqs, amp = amplitude_spectrum(tone(1.7, f0), FS)
    a, f_peak = line_amplitude(freqs, amp, 2000.0, 10.0)
    assert a == pytest.approx(1.7, rel=1e-3)
    assert abs(f_peak - f0) <= 0.5


def test_line_amplitude_window():
    """Only lines inside f0 +- half-width count; a window outside the spectrum is NaN."""
    x = tone(1.0, 1000.0) + tone(0.1, 1050.0)
    freqs, amp = amplitude_spectrum(x, FS)
    assert line_amplitude(freqs, amp, 1045.0, 10.0)[0] == pytest.approx(0.1, rel=1e-2)
    assert line_amplitude(freqs, amp, 1020.0, 5.0)[0] < 1e-3
    assert math.isnan(line_amplitude(freqs, amp, 60_000.0, 10.0)[0])
    assert math.isnan(line_amplitude(freqs, amp, float("nan"), 10.0)[0])


def test_noise_floor_of_white_noise():
    """White noise of variance s^2: E amp_k^2 = 4 s^2 sum(w^2)/sum(w)^2 = 6 s^2/N (Hann),
    so the floor is sqrt(5 * 6 s^2 / N / 1.5) = s sqrt(20/N). The median of ~2000
    exponential bins has a relative standard error of ~2.3 % in power, 1.2 % in amplitude;
    tolerance 5 %."""
    s = 0.3
    x = s * np.random.default_rng(7).standard_normal(N)
    freqs, amp = amplitude_spectrum(x, FS)
    floor = noise_floor(freqs, amp, 10_000.0, exclude_hz=20.0)
    assert floor == pytest.approx(s * math.sqrt(20 / N), rel=0.05)


def test_parseval_and_band_energy():
    """The periodogram sums to mean(x^2) (Parseval, to rounding). A sine of amplitude A
    in a band gives A^2/2 there; white noise of variance s^2 gives s^2 B/(fs/2) with a
    relative standard error of sqrt(1/(number of bins)) = 1.4 % for 5000 bins; 5 sigma."""
    rng = np.random.default_rng(11)
    noise = 0.1 * rng.standard_normal(N)
    x = tone(2.0, 9000.0) + noise
    _, p = power_spectrum(x, FS)
    assert np.sum(p) == pytest.approx(np.mean(x * x), rel=1e-12)
    assert band_energy(x, FS, 8000, 10000) == pytest.approx(2.0 + 0.01 * 2000 / 50_000, rel=1e-3)
    assert band_energy(noise, FS, 20_000, 25_000) == pytest.approx(
        0.01 * 5000 / 50_000, rel=5 * math.sqrt(1 / 5000)
    )
    assert math.isnan(band_energy(x, FS, 60_000, 70_000))


def test_bands_partition_the_spectrum():
    """Contiguous bands covering [0, fs/2] add up to mean(x^2) (the Nyquist bin included)."""
    x = np.random.default_rng(2).standard_normal(N)
    edges = [0, 1000, 7000, 20_000, 50_000]
    total = sum(band_energy(x, FS, lo, hi) for lo, hi in zip(edges[:-1], edges[1:], strict=True))
    assert total == pytest.approx(np.mean(x * x), rel=1e-12)


def test_spectral_features():
    """Shaft lines and fault lines: amplitudes of tones at 1x, 2x, and at a fault
    frequency shifted by 1.5 % (inside the 2 % slip window, found; outside a 1 % one:
    only the Hann skirt 2.4 bins from the tone, -31 dB, is seen, so less than 10 % of the
    line). Band energies of the tone: A^2/2."""
    shaft = 100.0
    x = (
        tone(1.0, shaft)
        + tone(0.5, 2 * shaft)
        + tone(0.2, 357.0 * 1.015)
        + tone(0.3, 9000.0)
        + 1e-3 * np.random.default_rng(0).standard_normal(N)
    )
    f = spectral_features(
        x + 4.0,
        FS,
        shaft,
        {"bpfo": 357.0, "bpfi": 542.0},
        bands=[(8000, 10000), (60_000, 70_000)],
        slip=0.02,
    )
    assert f["spec_1x"] == pytest.approx(1.0, rel=1e-3)
    assert f["spec_2x"] == pytest.approx(0.5, rel=1e-3)
    assert f["spec_bpfo"] == pytest.approx(0.2, rel=1e-3)
    assert f["spec_bpfi"] < 1e-3
    assert f["band_8000_10000"] == pytest.approx(0.045, rel=1e-2)
    assert f["band_rel_8000_10000"] == pytest.approx(0.045 / np.mean((x - x.mean()) ** 2), rel=1e-2)
    assert math.isnan(f["band_60000_70000"])
    narrow = spectral_features(x, FS, shaft, {"bpfo": 357.0}, bands=[], slip=0.01)
    assert narrow["spec_bpfo"] < 0.1 * 0.2


def test_default_bands_include_paper_bands():
    assert (8000.0, 10000.0) in spectral.DEFAULT_BANDS_HZ
    assert any(lo <= 7000 < hi for lo, hi in spectral.DEFAULT_BANDS_HZ)
