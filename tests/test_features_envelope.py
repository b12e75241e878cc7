"""Fast kurtogram and envelope analysis against signals with known answers."""

import math

import numpy as np
import pytest

from bearing_cli.features.envelope import (
    complex_envelope,
    envelope_features,
    envelope_spectrum,
    fault_line_features,
)
from bearing_cli.features.kurtogram import complex_kurtosis, fast_kurtogram, max_level

FS = 100_000.0
N = 100_000


def impulse_train(resonance_hz, rate_hz=123.0, zeta=0.05, noise=1.0, seed=0, n=N):
    """Unit impulses at ``rate_hz`` through a single-degree-of-freedom resonance
    (impulse response exp(-zeta w t) sin(w t)), scaled to unit RMS, plus white Gaussian
    noise of standard deviation ``noise`` (an SNR of 0 dB over the whole band)."""
    t = np.arange(n) / FS
    x = np.zeros(n)
    x[(np.arange(0, n / FS, 1 / rate_hz) * FS).astype(int)] = 1.0
    m = 3000
    w = 2 * np.pi * resonance_hz
    h = np.exp(-zeta * w * t[:m]) * np.sin(w * t[:m])
    y = np.convolve(x, h)[:n]
    y /= y.std()
    return y + noise * np.random.default_rng(seed).standard_normal(n)


# --- kurtogram ---------------------------------------------------------------------
def test_levels_and_bands():
    """The 1/3-binary grid of Antoni (2007): levels 0, 1, 1.6, 2, 2.6, ..., nlevel with
    2^level bands each (3 x 2^(k-1) for the third levels), of width fs / 2^(level+1)."""
    kg = fast_kurtogram(np.random.default_rng(0).standard_normal(N), FS, nlevel=5)
    expected = [
        0,
        1,
        math.log2(3),
        2,
        1 + math.log2(3),
        3,
        2 + math.log2(3),
        4,
        3 + math.log2(3),
        5,
    ]
    np.testing.assert_allclose(kg.levels, expected)
    for level, k in zip(kg.levels, kg.kurtosis, strict=True):
        assert len(k) == round(2**level)
    assert kg.bandwidth_hz == pytest.approx(FS / 2 ** (kg.level + 1))
    assert kg.as_map().shape == (10, 3 * 2**5)


def test_gaussian_noise_has_flat_kurtogram():
    """For circular complex Gaussian noise SK = 0 and the estimator's standard deviation
    is 2/sqrt(M) (delta method on E|c|^4/(E|c|^2)^2, |c|^2 exponential); the deepest
    level (6) has M ~ 1560 samples per band, sigma = 0.05 (more with the filters' ~1.6x
    oversampling, ~0.065); the largest of the ~600 cells stays below 0.5 (> 7 sigma)."""
    kg = fast_kurtogram(np.random.default_rng(1).standard_normal(N), FS, nlevel=6)
    assert kg.kurtosis_max < 0.5
    assert kg.kurtosis[0][0] < 4 * 2 / math.sqrt(N)


@pytest.mark.parametrize("resonance_hz", [12_000.0, 20_000.0, 37_000.0])
def test_kurtogram_picks_the_resonance_band(resonance_hz):
    """Impulses exciting a resonance at 0 dB SNR: the band of largest SK contains the
    resonance, and its SK is far above the noise bound of the previous test."""
    kg = fast_kurtogram(impulse_train(resonance_hz), FS, nlevel=6)
    lo, hi = kg.band_hz
    assert lo <= resonance_hz <= hi
    assert kg.kurtosis_max > 5.0


def test_complex_kurtosis_closed_forms():
    """SK = E|c|^4/(E|c|^2)^2 - 2: a constant-modulus tone exp(i w t) gives -1, circular
    Gaussian noise 0 +- 5 sigma (sigma = 2/sqrt(N)), a single impulse ~N - 2."""
    n = 100_000
    tone = np.exp(2j * np.pi * 0.1 * np.arange(n))
    assert complex_kurtosis(tone) == pytest.approx(-1.0, abs=1e-9)
    rng = np.random.default_rng(4)
    noise = (rng.standard_normal(n) + 1j * rng.standard_normal(n)) / math.sqrt(2)
    assert abs(complex_kurtosis(noise)) < 5 * 2 / math.sqrt(n)
    assert complex_kurtosis(np.zeros(10, dtype=complex)) == 0.0


def test_kurtogram_bad_input():
    assert max_level(100_000) == 9
    with pytest.raises(ValueError):
        fast_kurtogram(np.zeros(10), FS)


# --- envelope ------------------------------------------------------------------------
def test_am_signal_envelope_line():
    """A (1 + m cos 2 pi fm t) cos 2 pi fc t demodulated in a band around fc: the
    envelope is A (1 + m cos 2 pi fm t) exactly (ideal band-pass, bin-centred lines), so
    the envelope spectrum shows A m at fm (Hann line estimate: 0.1 %) and the mean A."""
    a, m, fm, fc = 2.0, 0.4, 150.0, 20_000.0
    t = np.arange(N) / FS
    x = a * (1 + m * np.cos(2 * np.pi * fm * t)) * np.cos(2 * np.pi * fc * t)
    c, fs_env = complex_envelope(x, FS, (18_000.0, 22_000.0))
    assert fs_env < FS
    env = np.abs(c)
    assert env.mean() == pytest.approx(a, rel=1e-6)
    freqs, amp = envelope_spectrum(env, fs_env)
    k = int(np.argmax(amp))
    assert freqs[k] == pytest.approx(fm)
    assert amp[k] == pytest.approx(a * m, rel=1e-3)


def test_envelope_features_of_impulse_train():
    """Impulses at 123 Hz through a 20 kHz resonance at 0 dB SNR, band from the
    kurtogram: the envelope spectrum has strong lines at 123 Hz and its 2nd and 3rd
    harmonics (> 20 dB over the local floor), and nothing at frequencies that are not
    harmonics of 123 Hz (|SNR| < 10 dB: on noise the max over the +-2 % window of
    ~5-15 bins exceeds the floor by a few dB only)."""
    x = impulse_train(20_000.0, rate_hz=123.0)
    faults = {"bpfo": 123.0, "bpfi": 157.0, "ftf": 47.0}  # no harmonic within 2 % of 123 k
    f = envelope_features(x, FS, faults)
    assert f["env_band_lo_hz"] <= 20_000 <= f["env_band_hi_hz"]
    assert f["env_band_sk"] > 5.0
    assert f["kurtogram_max"] > 5.0
    for h in (1, 2, 3):
        assert f[f"env_bpfo_h{h}_snr_db"] > 20.0
        assert abs(f[f"env_bpfi_h{h}_snr_db"]) < 10.0
    assert f["env_bpfo_h1"] > 10 * f["env_bpfi_h1"]


def test_envelope_band_given_and_slip_window():
    """A given band skips the kurtogram (kurtogram_max NaN). A line 1.5 % off the
    expected 1 kHz is found with a 2 % slip window, and with a 1 % window only the Hann
    skirt 5 bins away from the line (below -40 dB, so < 5 %) is seen."""
    t = np.arange(N) / FS
    fm = 1000.0 * 1.015
    x = (1 + 0.5 * np.cos(2 * np.pi * fm * t)) * np.cos(2 * np.pi * 9000 * t)
    band = (7000.0, 11000.0)
    wide = envelope_features(x, FS, {"bpfo": 1000.0}, band_hz=band, slip=0.02)
    narrow = envelope_features(x, FS, {"bpfo": 1000.0}, band_hz=band, slip=0.01)
    assert math.isnan(wide["kurtogram_max"])
    assert wide["env_bpfo_h1"] == pytest.approx(0.5, rel=1e-2)
    assert narrow["env_bpfo_h1"] < 0.05 * 0.5
    assert (wide["env_band_lo_hz"], wide["env_band_hi_hz"]) == band


def test_fault_line_features_keys():
    freqs = np.arange(0, 1000.0)
    amp = np.full(freqs.shape, 1e-3)
    f = fault_line_features(freqs, amp, {"bpfo": 100.0, "2bsf": 70.0}, harmonics=3)
    assert sorted(f) == sorted(
        [f"env_{n}_h{h}{s}" for n in ("bpfo", "2bsf") for h in (1, 2, 3) for s in ("", "_snr_db")]
    )
    # a flat spectrum: line estimate sqrt(5 a^2 / 1.5) equals the floor, 0 dB
    assert f["env_bpfo_h1_snr_db"] == pytest.approx(
        20 * math.log10(math.sqrt(math.log(2))), abs=1e-9
    )


def test_empty_band_is_an_error():
    with pytest.raises(ValueError):
        complex_envelope(np.zeros(1000), FS, (60_000.0, 70_000.0))
