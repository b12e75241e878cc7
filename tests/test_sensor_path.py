"""The housing -> sensor path (structural modes, sensor gain) and the coloured noise floor
against their closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from bearing_cli.sensor_path import (
    ModeSpec,
    NoiseFloorSpec,
    SensorPathSpec,
    apply_path,
    floor_psd,
    mode_filter,
    path_response,
    pink_noise,
    sensor_signal,
    white_noise,
)

RATE = 48_000.0
MODE = ModeSpec(frequency_hz=3000.0, damping_ratio=0.03, gain=4.0)


def test_mode_filter_peaks_at_its_frequency_with_its_gain():
    """Bilinear transform with the natural frequency pre-warped: the digital response at
    f_i is the analog one at w_i, i.e. exactly g_i (1e-9: round-off only)."""
    b, a = mode_filter(MODE, RATE)
    _, h = signal.freqz(b, a, worN=[MODE.frequency_hz], fs=RATE)
    assert abs(h[0]) == pytest.approx(MODE.gain, rel=1e-9)
    f = np.linspace(2500, 3500, 20001)
    _, h = signal.freqz(b, a, worN=f, fs=RATE)
    assert f[np.argmax(np.abs(h))] == pytest.approx(MODE.frequency_hz, abs=0.05)


def test_digital_mode_is_the_analog_one_on_the_warped_frequency_axis():
    """H_d(f) = H_a(f') with f' = f_i tan(pi f / fs) / tan(pi f_i / fs): the exact frequency
    map of a pre-warped bilinear transform (1e-9)."""
    b, a = mode_filter(MODE, RATE)
    f = np.array([100.0, 1000.0, 2900.0, 3100.0, 8000.0, 20000.0])
    _, h_digital = signal.freqz(b, a, worN=f, fs=RATE)
    warped = (
        MODE.frequency_hz * np.tan(np.pi * f / RATE) / math.tan(np.pi * MODE.frequency_hz / RATE)
    )
    path = SensorPathSpec(direct_gain=0.0, modes=[MODE])
    np.testing.assert_allclose(h_digital, path_response(path, warped), rtol=1e-9)


def test_half_power_bandwidth_is_two_zeta_f():
    """The band-pass 2 zeta w s / (s^2 + 2 zeta w s + w^2) falls to 1/sqrt(2) of its peak at
    w (sqrt(1 + zeta^2) +- zeta): bandwidth 2 zeta f exactly (found here to 1e-6 by
    root bracketing)."""
    from scipy.optimize import brentq

    path = SensorPathSpec(direct_gain=0.0, modes=[MODE])
    f0, z = MODE.frequency_hz, MODE.damping_ratio

    def level(f):
        return abs(path_response(path, np.array([f]))[0]) - MODE.gain / math.sqrt(2)

    lo = brentq(level, 0.5 * f0, f0)
    hi = brentq(level, f0, 2 * f0)
    assert hi - lo == pytest.approx(2 * z * f0, rel=1e-6)
    assert lo == pytest.approx(f0 * (math.sqrt(1 + z * z) - z), rel=1e-6)


def test_mode_free_decay_gives_its_damping_ratio():
    """The impulse response rings at the damped frequency with envelope exp(-zeta w t); the
    log-envelope slope over 8 time constants gives zeta within 2 % (the bilinear
    transform shifts the pole by O((w T)^2) = 4 % at 3 kHz / 48 kHz on w, less on zeta w)."""
    rate = 192_000.0  # 64 samples per period: the discretisation error is small
    b, a = mode_filter(MODE, rate)
    n = int(8 / (MODE.damping_ratio * 2 * np.pi * MODE.frequency_hz) * rate)
    impulse = np.zeros(n)
    impulse[0] = 1.0
    h = signal.lfilter(b, a, impulse)
    envelope = np.abs(signal.hilbert(h))
    t = np.arange(n) / rate
    core = slice(n // 8, 7 * n // 8)  # away from the Hilbert transform's end effects
    slope = np.polyfit(t[core], np.log(envelope[core]), 1)[0]
    zeta = -slope / (2 * np.pi * MODE.frequency_hz)
    assert zeta == pytest.approx(MODE.damping_ratio, rel=0.02)


def test_sensor_gain_scales_the_signal_exactly():
    rng = np.random.default_rng(3)
    x = rng.standard_normal(5000)
    one = apply_path(x, RATE, SensorPathSpec(gain=1.0, modes=[MODE]))
    three = apply_path(x, RATE, SensorPathSpec(gain=3.0, modes=[MODE]))
    np.testing.assert_allclose(three, 3.0 * one, rtol=1e-12)
    direct = apply_path(x, RATE, SensorPathSpec(gain=2.0, direct_gain=0.5))
    np.testing.assert_allclose(direct, x, rtol=1e-12)


def _welch(x, rate, nperseg=4096):
    return signal.welch(x, rate, nperseg=nperseg)


def test_white_noise_has_its_psd_level():
    """One-sided PSD S has variance S fs / 2. Welch over 2 s at 48 kHz averages ~46
    segments: the band mean over 2000 bins is then within 3 %."""
    rng = np.random.default_rng(1)
    x = white_noise(96_000, RATE, 2e-6, rng)
    f, p = _welch(x, RATE)
    band = (f > 100) & (f < 20_000)
    assert p[band].mean() == pytest.approx(2e-6, rel=0.03)


def test_pink_noise_falls_as_one_over_f():
    """Log-log slope of the Welch PSD between 20 Hz and 20 kHz: -1 within 0.05, and its
    level at 1 kHz within 10 % (band average over 800-1250 Hz, corrected for 1/f)."""
    rng = np.random.default_rng(2)
    x = pink_noise(192_000, RATE, 1e-6, 1.0, rng)
    f, p = _welch(x, RATE, nperseg=8192)
    band = (f > 20) & (f < 20_000)
    slope = np.polyfit(np.log(f[band]), np.log(p[band]), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.05)
    near = (f > 800) & (f < 1250)
    assert np.mean(p[near] * f[near] / 1000.0) == pytest.approx(1e-6, rel=0.1)


def test_noise_floor_psd_through_the_path_matches_its_closed_form():
    """Ambient white vibration through a two-mode path plus electronic white and 1/f
    noise: the measured PSD follows floor_psd (warped axis, see above) within 8 % on
    band averages around each mode and between them (Welch over 4 s at 48 kHz)."""
    modes = [MODE, ModeSpec(frequency_hz=800.0, damping_ratio=0.05, gain=2.0)]
    path = SensorPathSpec(gain=1.5, modes=modes)
    floor = NoiseFloorSpec(
        ambient_psd_m2_s4_per_hz=1e-5,
        white_psd_m2_s4_per_hz=2e-6,
        pink_psd_at_1khz_m2_s4_per_hz=3e-6,
    )
    rng = np.random.default_rng(4)
    x = sensor_signal(np.zeros(192_000), RATE, path, floor, rng)
    f, p = _welch(x, RATE)
    for lo, hi in [(700, 900), (1500, 2500), (2850, 3150), (5000, 8000)]:
        band = (f > lo) & (f < hi)
        expected = floor_psd(f[band], path, floor).mean()
        assert p[band].mean() == pytest.approx(expected, rel=0.08), (lo, hi)


def test_mode_above_nyquist_is_refused():
    with pytest.raises(ValueError, match="Nyquist"):
        mode_filter(ModeSpec(frequency_hz=30_000, damping_ratio=0.05, gain=1), RATE)


def test_tones_have_their_rms_and_frequency():
    """A tone of RMS A adds A^2 to the variance (to 1 %, 200 periods) at its frequency."""
    from bearing_cli.sensor_path import ToneSpec

    floor = NoiseFloorSpec(tones=[ToneSpec(frequency_hz=4145.5, rms_m_s2=0.5)])
    x = sensor_signal(np.zeros(48_000), RATE, SensorPathSpec(), floor, np.random.default_rng(5))
    assert np.std(x) == pytest.approx(0.5, rel=0.01)
    spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size)))
    assert np.fft.rfftfreq(x.size, 1 / RATE)[np.argmax(spectrum)] == pytest.approx(4145.5, abs=1.0)
