"""The recording path, against references that do not come from it.

The kernel's observables are recorded at ``oversampling x sample_rate`` and brought to the
sample rate by ``simulation.decimate_record`` (a linear-phase Kaiser FIR designed for
90 dB from the output Nyquist on, then decimation). These tests put synthetic tones
through that function, compare a simulated record with a twice-as-fast record of the
same trajectory low-passed by an ideal (FFT brick-wall) filter, and check the sensor
noise and the channels' units against their definitions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import make_scenario

from bearing_cli.simulation import decimate_record, recording_pad, simulate

FS = 100_000.0
N_OUT = 4000


def _through_the_path(freq_hz, oversampling, phase=0.3):
    """A unit tone sampled at the integrator rate over the record and its pads, through
    the recording path; also the tone at the output instants."""
    q = oversampling
    pad = recording_pad(q)
    n = N_OUT * q + 2 * pad
    t = (np.arange(n) - pad) / (FS * q)  # output sample k sits at t = k / FS
    y = decimate_record(np.sin(2 * np.pi * freq_hz * t + phase), q, N_OUT)
    t_out = np.arange(N_OUT) / FS
    return y, np.sin(2 * np.pi * freq_hz * t_out + phase)


def _amplitude(y, freq_hz):
    """Least-squares amplitude of a sine at ``freq_hz`` (aliased into the output band)."""
    f = abs((freq_hz + FS / 2) % FS - FS / 2)
    t = np.arange(y.size) / FS
    basis = np.stack([np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t), np.ones_like(t)], 1)
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return math.hypot(coef[0], coef[1])


@pytest.mark.parametrize("oversampling", [2, 4, 8])
@pytest.mark.parametrize("ratio", [1.002, 1.05, 1.3, 1.9])
def test_tone_above_the_output_nyquist_comes_out_80_db_down(oversampling, ratio):
    """A tone from just above the output Nyquist (50.1 kHz) up to the integrator's Nyquist
    leaves the path at least 80 dB down (1e-4) wherever it folds: the FIR is designed for
    90 dB from the output Nyquist on, which leaves 10 dB for the Kaiser design's
    approximation and the record's edges. (A cut-off moved to 0.99 Nyquist leaves -9 dB at
    Nyquist; no filter at all, 0 dB.)"""
    freq = ratio * FS / 2
    assert freq < oversampling * FS / 2  # representable at the integrator rate
    y, _ = _through_the_path(freq, oversampling)
    level = _amplitude(y, freq)
    print(f"q {oversampling}, {freq / 1e3:.1f} kHz: {20 * math.log10(level + 1e-300):.1f} dB")
    assert level < 1e-4


@pytest.mark.parametrize("oversampling", [2, 4, 8])
@pytest.mark.parametrize("freq_hz", [530.0, 10_000.0, 30_000.0, 41_000.0])
def test_in_band_tone_passes_within_0_1_db_and_on_time(oversampling, freq_hz):
    """Tones up to 41 kHz (0.82 of the output Nyquist, inside the FIR's 0.84 flat band) keep
    their amplitude within 0.1 dB (1.2 %) and come out at the right instants: the output
    equals the tone sampled at the output times to 1.2 % of its amplitude, so the path
    neither delays nor advances the record (one integrator sample of shift at 41 kHz
    would already be a 6 % error at q = 8)."""
    y, ideal = _through_the_path(freq_hz, oversampling)
    assert abs(20 * math.log10(_amplitude(y, freq_hz))) < 0.1
    assert np.max(np.abs(y - ideal)) < 0.012


def test_record_equals_a_faster_record_low_passed_by_an_ideal_filter():
    """The same trajectory recorded at 100 kHz (oversampling 4) and at 200 kHz (oversampling
    2: the same integrator rate, and the recording does not touch the step sequence): the
    200 kHz record, low-passed by an FFT brick wall at 40 kHz and taken every second sample,
    is an independent reference for the 100 kHz record below 40 kHz. They agree within 1 %
    of the RMS in that band (measured ~1e-4; the FIR's transition band 42-50 kHz and the
    two records' own filters differ above 40 kHz only). Dropping the filter (``x[::q]``)
    folds the 50-200 kHz content onto the band and fails this by far."""
    channels = {"channels": ["outer_ring.accel_y"]}
    slow = simulate(make_scenario(sensor=channels, simulation={"oversampling": 4}))
    fast = simulate(
        make_scenario(sensor={**channels, "sample_rate_hz": 2 * FS}, simulation={"oversampling": 2})
    )
    x100 = slow.signals["outer_ring.accel_y"]
    x200 = fast.signals["outer_ring.accel_y"]
    assert x200.size == 2 * x100.size

    def band(x, fs):
        spec = np.fft.rfft(x)
        spec[np.fft.rfftfreq(x.size, 1 / fs) > 40_000] = 0
        return np.fft.irfft(spec, x.size)

    reference = band(x200, 2 * FS)[::2]
    mine = band(x100, FS)
    # compare away from the ends, where the brick wall's circular wrap-around acts
    core = slice(200, -200)
    err = np.sqrt(np.mean((mine[core] - reference[core]) ** 2)) / np.std(reference[core])
    print(f"in-band difference {err:.2e} of the RMS")
    assert err < 0.01


def test_sensor_noise_is_white_at_the_configured_rms():
    """Sensor noise is added after the recording path: the noisy record minus the noise-free
    one (same trajectory) has RMS 0.5 m/s^2 within 6 % (four standard errors of an RMS
    estimate from 2000 samples, 1/sqrt(2 n) = 1.6 %), zero mean, no correlation between
    neighbouring samples (|r1| < 4 / sqrt(n) = 0.09), and it goes on acceleration channels
    only: the displacement channel gets its own 1 nm."""
    names = ["outer_ring.accel_x", "outer_ring.disp_y"]
    quiet = simulate(make_scenario(sensor={"channels": names}, seed=3))
    noisy = simulate(
        make_scenario(
            sensor={"channels": names, "noise": {"accel_rms_m_s2": 0.5, "disp_rms_m": 1e-9}},
            seed=3,
        )
    )
    n = noisy.signals[names[0]] - quiet.signals[names[0]]
    assert n.size == 2000
    assert np.sqrt(np.mean(n**2)) == pytest.approx(0.5, rel=0.06)
    assert abs(n.mean()) < 4 * 0.5 / math.sqrt(n.size)
    assert abs(np.corrcoef(n[:-1], n[1:])[0, 1]) < 4 / math.sqrt(n.size)
    d = noisy.signals[names[1]] - quiet.signals[names[1]]
    assert np.sqrt(np.mean(d**2)) == pytest.approx(1e-9, rel=0.06)


def test_speed_channels_are_in_hertz():
    """``cage.speed_hz`` and ``ball0.spin_hz`` are rates in Hz (rad/s over 2 pi): the cage
    turns at the kinematic FTF (216.46 Hz at 530 Hz, docs/model.md §2) and a ball spins at
    ``-FTF dm / Dw`` absolute (-1181.7 Hz, against the orbit), both within 1 % (the
    traction slip of a few 1e-3)."""
    names = ["cage.speed_hz", "ball0.spin_hz"]
    r = simulate(make_scenario(sensor={"channels": names}))
    assert r.signals["cage.speed_hz"].mean() == pytest.approx(216.46, rel=0.01)
    assert r.signals["ball0.spin_hz"].mean() == pytest.approx(-216.46 * 26.0 / 4.7625, rel=0.01)
