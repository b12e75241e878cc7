"""Time-domain indicators and generalised norms against closed forms."""

import math

import numpy as np
import pytest

from bearing_cli.features import norms, time_domain
from bearing_cli.features.norms import generalised_norm, norm_features, real_order_derivative

FS = 10_000.0


def sine(amplitude=2.0, f=50.0, n=10_000, phase=0.0):
    """Integer number of periods, 200 samples per period, a sample on each crest."""
    t = np.arange(n) / FS
    return amplitude * np.sin(2 * np.pi * f * t + phase)


def test_sine_closed_forms():
    """Sums of sin^2 and sin^4 over whole periods are exact (N/2, 3N/8) for >= 5 samples
    per period, so RMS, crest factor and kurtosis match to rounding (1e-12); a sample
    sits on each crest, so the peak is exact too. Mean |sin| and mean sqrt|sin| are
    Riemann sums of functions with kinks at the zero crossings: with 2000 samples per
    period their error is below 3e-4 (sqrt|sin| converges slowest), tolerance 1e-3."""
    a = 2.0
    x = sine(a, f=5.0)
    assert time_domain.rms(x) == pytest.approx(a / math.sqrt(2), rel=1e-12)
    assert time_domain.peak(x) == pytest.approx(a, rel=1e-12)
    assert time_domain.peak_to_peak(x) == pytest.approx(2 * a, rel=1e-12)
    assert time_domain.crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-12)
    assert time_domain.kurtosis(x) == pytest.approx(1.5, rel=1e-12)
    assert time_domain.skewness(x) == pytest.approx(0.0, abs=1e-12)
    assert time_domain.shape_factor(x) == pytest.approx(math.pi / (2 * math.sqrt(2)), rel=1e-3)
    assert time_domain.impulse_factor(x) == pytest.approx(math.pi / 2, rel=1e-3)
    mean_sqrt = math.gamma(0.75) / (math.sqrt(math.pi) * math.gamma(1.25))  # E sqrt|sin|
    assert time_domain.clearance_factor(x) == pytest.approx(1 / mean_sqrt**2, rel=1e-3)


def test_square_wave_all_factors_one():
    """A +-1 square wave: |x| = 1 everywhere, so every factor is exactly 1, kurtosis 1."""
    x = np.sign(sine(1.0, phase=0.1))
    f = time_domain.time_features(x)
    for key in ("crest_factor", "shape_factor", "impulse_factor", "clearance_factor", "kurtosis"):
        assert f[key] == pytest.approx(1.0, abs=1e-12), key


def test_gaussian_within_sampling_bounds():
    """N = 2e5 Gaussian samples. Standard errors: kurtosis sqrt(24/N) = 0.011, skewness
    sqrt(6/N) = 0.0055, shape factor (delta method) ~ 0.0013 relative; tolerance 5 sigma.
    The crest factor of 2e5 Gaussian samples: the maximum of |x| lies within 3.5-6."""
    n = 200_000
    x = np.random.default_rng(42).standard_normal(n)
    assert time_domain.kurtosis(x) == pytest.approx(3.0, abs=5 * math.sqrt(24 / n))
    assert time_domain.skewness(x) == pytest.approx(0.0, abs=5 * math.sqrt(6 / n))
    assert time_domain.shape_factor(x) == pytest.approx(math.sqrt(math.pi / 2), rel=0.007)
    assert 3.5 < time_domain.crest_factor(x) < 6.0


def test_impulsive_signal_kurtosis():
    """One spike of height h in N zeros: kurtosis = (N-1)^3/N^2 + ... approximately N for
    large N (m4/m2^2 with central moments, exact value computed here in closed form)."""
    n = 1000
    x = np.zeros(n)
    x[10] = 1.0
    p = 1 / n
    exact = (p * (1 - p) ** 4 + (1 - p) * p**4) / (p * (1 - p)) ** 2
    assert time_domain.kurtosis(x) == pytest.approx(exact, rel=1e-12)


def test_time_features_of_a_pulse_train_in_closed_form():
    """A pulse train (height A = 2 on a fraction d = 0.1 of the samples, 0 elsewhere) has
    every time feature in closed form: RMS A sqrt(d), peak A, peak-to-peak A, crest 1/sqrt(d),
    shape 1/sqrt(d), impulse 1/d, clearance 1/d^2 (mean sqrt|x| = sqrt(A) d), and the
    Bernoulli moments: skewness (1 - 2d) / sqrt(d (1 - d)), kurtosis
    (1 - 3d + 3d^2) / (d (1 - d)). ``time_features`` must give each, in its documented
    order, to rounding."""
    a, d, n = 2.0, 0.1, 10_000
    x = np.zeros(n)
    x[:: int(1 / d)] = a
    expected = {
        "rms": a * np.sqrt(d),
        "peak": a,
        "peak_to_peak": a,
        "crest_factor": 1 / np.sqrt(d),
        "kurtosis": (1 - 3 * d + 3 * d * d) / (d * (1 - d)),
        "skewness": (1 - 2 * d) / np.sqrt(d * (1 - d)),
        "shape_factor": 1 / np.sqrt(d),
        "impulse_factor": 1 / d,
        "clearance_factor": 1 / d**2,
    }
    f = time_domain.time_features(x)
    assert list(f) == list(time_domain.TIME_FEATURES)
    assert set(f) == set(expected)
    for key, value in expected.items():
        assert f[key] == pytest.approx(value, rel=1e-12), key
        # each indicator's own function too (``time_features`` takes the moments in one pass)
        assert getattr(time_domain, key)(x) == pytest.approx(value, rel=1e-12), key


def test_bad_signals():
    with pytest.raises(ValueError):
        time_domain.rms(np.array([]))
    with pytest.raises(ValueError):
        time_domain.kurtosis(np.zeros((3, 3)))
    assert math.isnan(time_domain.crest_factor(np.zeros(10)))


# --- generalised norms -------------------------------------------------------------
def sine_norm(a, p):
    """M_p of A sin: (Gamma((p+1)/2) / (sqrt(pi) Gamma(p/2 + 1)))^(1/p) A."""
    return a * (math.gamma((p + 1) / 2) / (math.sqrt(math.pi) * math.gamma(p / 2 + 1))) ** (1 / p)


@pytest.mark.parametrize("p", [0.5, 1.0, 2.0, 3.0, 4.0, 1.7])
def test_generalised_norm_of_sine(p):
    """Riemann sums over whole periods with 2000 samples per period: the error is below
    1e-4 for p >= 0.5 (the kinks at the zero crossings limit it); tolerance 1e-3."""
    t = np.arange(20_000) / 20_000
    x = 3.0 * np.sin(2 * np.pi * 10 * t + 1e-3)
    assert generalised_norm(x, p) == pytest.approx(sine_norm(3.0, p), rel=1e-3)


def test_norm_two_is_rms():
    x = np.random.default_rng(3).standard_normal(1000)
    assert generalised_norm(x, 2) == pytest.approx(time_domain.rms(x), rel=1e-12)
    with pytest.raises(ValueError):
        generalised_norm(x, 0)


@pytest.mark.parametrize("alpha", [0.5, 1.0, 1.5, 2.0])
def test_real_order_derivative_of_sine(alpha):
    """For a bin-centred sine the FFT derivative is exact: D^a A sin(w t) =
    A w^a sin(w t + a pi/2), to rounding (1e-9 relative to the amplitude)."""
    f, a = 50.0, 2.0
    x = sine(a, f)
    t = np.arange(x.shape[0]) / FS
    w = 2 * np.pi * f
    d = real_order_derivative(x, FS, alpha)
    expected = a * w**alpha * np.sin(w * t + alpha * np.pi / 2)
    np.testing.assert_allclose(d, expected, atol=1e-9 * a * w**alpha)


def test_half_derivatives_compose():
    """Semigroup property of the Fourier derivative: D^0.5 D^0.5 x = D^1 x (zero-mean x)."""
    x = np.random.default_rng(5).standard_normal(4096)
    x -= x.mean()
    half = real_order_derivative(real_order_derivative(x, FS, 0.5), FS, 0.5)
    full = real_order_derivative(x, FS, 1.0)
    # the Nyquist bin of D^0.5 is complex and dropped by irfft: compare below Nyquist
    lowpass = np.fft.rfft(half - full)
    lowpass[-1] = 0
    assert np.max(np.abs(np.fft.irfft(lowpass, 4096))) < 1e-9 * np.max(np.abs(full))


def test_norm_features_of_sine_derivatives():
    """M_p of D^alpha (A sin w t) = w^alpha M_p(A sin)."""
    f, a = 50.0, 2.0
    x = sine(a, f) + 5.0  # the offset is removed before the norms
    feats = norm_features(x, FS, orders=(1.0, 2.0, 4.0), derivatives=(0.0, 1.0, 2.0))
    w = 2 * np.pi * f
    assert len(feats) == 9
    for alpha in (0.0, 1.0, 2.0):
        for p in (1.0, 2.0, 4.0):
            got = feats[norms.norm_name(p, alpha)]
            assert got == pytest.approx(w**alpha * sine_norm(a, p), rel=1e-3), (p, alpha)


def test_norm_features_default_orders():
    assert set(norms.DEFAULT_ORDERS) >= {0.5, 1.0, 2.0, 3.0, 4.0}
    feats = norm_features(np.random.default_rng(0).standard_normal(1000), FS)
    assert "norm_p0.5_a0" in feats and "norm_p4_a2" in feats
    assert all(np.isfinite(v) for v in feats.values())
