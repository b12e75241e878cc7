"""The measurement path from the housing to the accelerometer: structural modes, the
sensor's gain and a coloured noise floor.

A real accelerometer does not sit on the outer ring: on the CWRU rig it is screwed to
the motor casing, so an impact in the bearing reaches it through the housing and the
casing's resonances, and it records on top of the machine's ambient vibration and its
own electronic noise. The housing itself is a body of the multibody model
(``structure.housing``); this module maps its acceleration ``a_h`` to the sensor signal

    a_s = G [ d L a_h + sum_i H_i a_h ] + n_e,
    H_i(s) = g_i 2 zeta_i w_i s / (s^2 + 2 zeta_i w_i s + w_i^2),
    L(s) = w_c^2 / (s^2 + sqrt(2) w_c s + w_c^2)   (or L = 1 without ``direct_cutoff_hz``),

a modal superposition (Ewins, *Modal Testing*, 2000, ch. 2): a direct (rigid) term ``d``
(the casing moving with the housing at low frequency; the optional Butterworth ``L``
stands for the casing's mass line, which stops following the housing above ``w_c``)
and one band-pass per structural mode ``i`` of natural frequency ``w_i = 2 pi f_i``,
damping ratio ``zeta_i`` and modal gain ``g_i``. This form of ``H_i`` peaks at exactly
``w_i`` with ``|H_i| = g_i`` and has the half-power bandwidth ``2 zeta_i f_i``, so
``g_i`` and ``zeta_i`` read directly off a measured spectrum. ``G`` is the sensor gain.

The noise floor adds, at the integrator rate and before the anti-alias filter (so the
record's band edge treats it as it treats the signal):
* ambient vibration of the housing, a white acceleration of one-sided PSD ``S_a``
  that goes through the same path (so it carries the casing resonances, as a healthy
  record does);
* the sensor's electronic noise: white ``S_w`` plus a ``1/f`` part ``S_p (1 kHz / f)``;
* narrow background lines (``tones``: sinusoids of given RMS and random phase).
All levels are one-sided power spectral densities in (m/s^2)^2/Hz, so a floor means the
same at any sample rate. The modes are discretised by the bilinear transform with the
natural frequency pre-warped (Oppenheim & Schafer, *Discrete-Time Signal Processing*,
sec. 7.1), so the digital peak sits at ``f_i`` with gain ``g_i`` exactly.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field
from scipy import signal

from . import detmath, fft
from .spec import SpecModel

_Model = SpecModel


# Upper bounds keep the numbers finite, not the physics: a gain of 1e6 turns 1 mm/s^2 of
# housing vibration into 100 g; PSDs of 1e6 (m/s^2)^2/Hz are a 1e5 g noise floor over
# 10 kHz. Beyond them a value is a typo or a unit mistake, refused before simulating
# (a simulation would otherwise end with non-finite samples).
MAX_GAIN = 1e6
MAX_PSD_M2_S4_PER_HZ = 1e6
MAX_LEVEL_M_S2 = 1e6
MAX_FREQUENCY_HZ = 1e7


class ModeSpec(_Model):
    """One structural mode between housing and sensor."""

    frequency_hz: float = Field(
        gt=0, le=MAX_FREQUENCY_HZ, allow_inf_nan=False, description="natural frequency, Hz"
    )
    damping_ratio: float = Field(gt=0, lt=1, description="modal damping ratio zeta")
    gain: float = Field(
        ge=0,
        le=MAX_GAIN,
        allow_inf_nan=False,
        description="modal gain: |H| at the natural frequency",
    )


class SensorPathSpec(_Model):
    """Housing acceleration -> sensor: ``G (d a_h + sum_i H_i a_h)``."""

    gain: float = Field(1.0, gt=0, le=MAX_GAIN, allow_inf_nan=False, description="sensor gain G")
    direct_gain: float = Field(
        1.0,
        ge=0,
        le=MAX_GAIN,
        allow_inf_nan=False,
        description="rigid transmission d of the housing motion",
    )
    direct_cutoff_hz: float | None = Field(
        None,
        gt=0,
        le=MAX_FREQUENCY_HZ,
        allow_inf_nan=False,
        description="corner of the 2nd-order Butterworth low-pass L on the direct term"
        " (the casing's mass line); none: flat",
    )
    modes: list[ModeSpec] = Field(default_factory=list, description="structural modes")


class ToneSpec(_Model):
    """A narrow line of the machine's background (electrical, fan, coupling), as found in
    a healthy record: a sinusoid of random phase."""

    frequency_hz: float = Field(
        gt=0, le=MAX_FREQUENCY_HZ, allow_inf_nan=False, description="frequency, Hz"
    )
    rms_m_s2: float = Field(
        ge=0, le=MAX_LEVEL_M_S2, allow_inf_nan=False, description="RMS level, m/s^2"
    )


class NoiseFloorSpec(_Model):
    """Coloured noise floor of the sensor channels; one-sided PSDs in (m/s^2)^2/Hz."""

    ambient_psd_m2_s4_per_hz: float = Field(
        0.0,
        ge=0,
        le=MAX_PSD_M2_S4_PER_HZ,
        allow_inf_nan=False,
        description="white ambient housing vibration, via the path",
    )
    white_psd_m2_s4_per_hz: float = Field(
        0.0,
        ge=0,
        le=MAX_PSD_M2_S4_PER_HZ,
        allow_inf_nan=False,
        description="white electronic noise of the sensor",
    )
    pink_psd_at_1khz_m2_s4_per_hz: float = Field(
        0.0,
        ge=0,
        le=MAX_PSD_M2_S4_PER_HZ,
        allow_inf_nan=False,
        description="1/f noise, its PSD at 1 kHz",
    )
    pink_low_hz: float = Field(
        1.0, gt=0, allow_inf_nan=False, description="below this the 1/f noise stays flat, Hz"
    )
    tones: list[ToneSpec] = Field(
        default_factory=list, description="narrow background lines at the sensor"
    )


def mode_filter(mode: ModeSpec, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """``(b, a)`` of the digital band-pass of one mode at ``rate_hz``: the bilinear
    transform of ``g 2 zeta w s / (s^2 + 2 zeta w s + w^2)`` with ``w`` pre-warped, so
    the peak is at ``frequency_hz`` with gain ``gain``."""
    nyquist = 0.5 * rate_hz
    if not 0 < mode.frequency_hz < nyquist:
        raise ValueError(
            f"mode at {mode.frequency_hz:g} Hz: needs to lie below the {nyquist:g} Hz Nyquist"
            " frequency of the rate it is applied at"
        )
    w = _prewarped(mode.frequency_hz, rate_hz)
    two_zeta_w = 2 * mode.damping_ratio * w
    return _bilinear_second_order(
        (0.0, mode.gain * two_zeta_w, 0.0), (1.0, two_zeta_w, w * w), rate_hz
    )


def _prewarped(frequency_hz: float, rate_hz: float) -> float:
    """``2 fs tan(pi f / fs)``: the analog frequency the bilinear transform maps to ``f``
    (``detmath``: the same bits on every machine, as every filter coefficient here)."""
    s, c = detmath.sin_cos(math.pi * frequency_hz / rate_hz)
    return 2 * rate_hz * s / c


def _bilinear_second_order(num, den, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """``(b, a)`` of ``(n2 s^2 + n1 s + n0) / (d2 s^2 + d1 s + d0)`` under the bilinear
    transform ``s = 2 fs (z - 1) / (z + 1)``, normalised to ``a[0] = 1``; ``num`` and ``den``
    are ``(s^2, s, 1)`` coefficients. In closed form by basic operations (``scipy.signal``'s
    ``bilinear`` raises ``2 fs`` to powers with libm's ``pow`` and ``butter`` places its poles
    with numpy's complex ``exp``)."""
    k = 2.0 * rate_hz
    k2 = k * k

    def mapped(c2, c1, c0):
        # the z^2, z and 1 coefficients of c2 K^2 (z-1)^2 + c1 K (z^2-1) + c0 (z+1)^2
        return (c2 * k2 + c1 * k + c0, 2.0 * (c0 - c2 * k2), c2 * k2 - c1 * k + c0)

    b, a = np.array(mapped(*num)), np.array(mapped(*den))
    return b / a[0], a / a[0]


def path_response(path: SensorPathSpec, freq_hz: np.ndarray) -> np.ndarray:
    """The continuous-time transfer ``G (d + sum_i H_i(j 2 pi f))`` (complex)."""
    s = 2j * np.pi * np.asarray(freq_hz, dtype=float)
    total = np.full(s.shape, complex(path.direct_gain))
    if path.direct_cutoff_hz is not None:
        wc = 2 * np.pi * path.direct_cutoff_hz
        total *= wc * wc / (s * s + math.sqrt(2.0) * wc * s + wc * wc)
    for m in path.modes:
        w = 2 * np.pi * m.frequency_hz
        total += (
            m.gain * 2 * m.damping_ratio * w * s / (s * s + 2 * m.damping_ratio * w * s + w * w)
        )
    return path.gain * total


def direct_filter(cutoff_hz: float, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """``(b, a)`` of the 2nd-order Butterworth low-pass on the direct term (bilinear,
    pre-warped at the corner: ``|L| = 1/sqrt(2)`` there exactly)."""
    if not 0 < cutoff_hz < 0.5 * rate_hz:
        raise ValueError(
            f"direct_cutoff_hz {cutoff_hz:g} Hz: needs to lie below the {0.5 * rate_hz:g} Hz"
            " Nyquist frequency of the rate it is applied at"
        )
    wc = _prewarped(cutoff_hz, rate_hz)
    return _bilinear_second_order((0.0, 0.0, wc * wc), (1.0, math.sqrt(2.0) * wc, wc * wc), rate_hz)


def settling_samples(path: SensorPathSpec, rate_hz: float) -> int:
    """Samples for the slowest mode's (or the low-pass's, decay rate w_c / sqrt(2)) free
    response to decay by e^-6 (about 0.25 %)."""
    rates = [m.damping_ratio * 2 * np.pi * m.frequency_hz for m in path.modes]
    if path.direct_cutoff_hz is not None:
        rates.append(2 * np.pi * path.direct_cutoff_hz / math.sqrt(2.0))
    if not rates:
        return 0
    return int(math.ceil(6.0 / min(rates) * rate_hz))


def apply_path(accel: np.ndarray, rate_hz: float, path: SensorPathSpec) -> np.ndarray:
    """The sensor signal of the housing acceleration ``accel`` sampled at ``rate_hz``.

    The mode filters start from the state a time-reversed copy of the record's start
    leaves them in (the padding of ``scipy.signal.filtfilt``), so the record opens in a
    steady state instead of ringing in from rest."""
    x = np.asarray(accel, dtype=float)
    lead = min(settling_samples(path, rate_hz), x.shape[0] - 1)
    padded = np.concatenate([2 * x[0] - x[lead:0:-1], x])
    if path.direct_cutoff_hz is None:
        out = path.direct_gain * x
    else:
        b, a = direct_filter(path.direct_cutoff_hz, rate_hz)
        out = path.direct_gain * signal.lfilter(b, a, padded)[lead:]
    if path.modes:
        for m in path.modes:
            b, a = mode_filter(m, rate_hz)
            out = out + signal.lfilter(b, a, padded)[lead:]
    return path.gain * out


def pink_noise(n: int, rate_hz: float, psd_at_1khz: float, low_hz: float, rng) -> np.ndarray:
    """Gaussian noise of one-sided PSD ``psd_at_1khz (1000 / f)`` for ``f >= low_hz``
    (flat below, zero mean), shaped in the frequency domain: white noise of the next
    power-of-two length through ``fft`` (the same bits on every machine), the first ``n``
    samples of the (stationary, circular) result."""
    if psd_at_1khz <= 0 or n < 2:
        return np.zeros(n)
    size = fft.next_power_of_two(n)
    bins = np.arange(size)
    freq = np.minimum(bins, size - bins) * (rate_hz / size)  # |f| of each bin, both signs
    target = psd_at_1khz * 1000.0 / np.maximum(freq, low_hz)
    target[0] = 0.0
    # white noise of unit one-sided PSD has variance rate/2; scale each bin to the target
    white = standard_normal(rng, size) * math.sqrt(0.5 * rate_hz)
    return fft.ifft(fft.fft(white) * np.sqrt(target)).real[:n].copy()


def standard_normal(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` standard normal samples from ``rng``'s uniform doubles by the Box-Muller
    transform, ``sqrt(-2 ln u) (cos 2 pi v, sin 2 pi v)`` (Box & Muller 1958), with
    ``detmath``'s ``log`` and ``sin_cos``: the same numbers on every machine (numpy's
    ``standard_normal`` calls libm's ``exp`` and ``log1p`` in its ziggurat). The uniform
    doubles themselves are exact (53 bits of the generator's integers)."""
    pairs = (n + 1) // 2
    u = rng.random((pairs, 2))
    radius = np.sqrt(-2.0 * detmath.log_array(1.0 - u[:, 0]))  # 1 - u in (0, 1]
    angle = 2.0 * math.pi * u[:, 1]
    out = np.empty((pairs, 2))
    out[:, 0] = radius * detmath.cos_array(angle)
    out[:, 1] = radius * detmath.sin_array(angle)
    return out.reshape(-1)[:n]


def white_noise(n: int, rate_hz: float, psd: float, rng) -> np.ndarray:
    """Gaussian white noise of one-sided PSD ``psd`` at ``rate_hz`` (variance psd rate/2)."""
    if psd <= 0:
        return np.zeros(n)
    return math.sqrt(psd * 0.5 * rate_hz) * standard_normal(rng, n)


def sensor_signal(
    housing_accel: np.ndarray,
    rate_hz: float,
    path: SensorPathSpec,
    floor: NoiseFloorSpec,
    rng: np.random.Generator,
) -> np.ndarray:
    """Housing acceleration at ``rate_hz`` -> sensor signal with its noise floor (same
    rate; the caller low-passes and decimates)."""
    n = housing_accel.shape[0]
    ambient = white_noise(n, rate_hz, floor.ambient_psd_m2_s4_per_hz, rng)
    out = apply_path(housing_accel + ambient, rate_hz, path)
    out += white_noise(n, rate_hz, floor.white_psd_m2_s4_per_hz, rng)
    out += pink_noise(n, rate_hz, floor.pink_psd_at_1khz_m2_s4_per_hz, floor.pink_low_hz, rng)
    t = np.arange(n) / rate_hz
    for tone in floor.tones:
        if tone.frequency_hz < 0.5 * rate_hz:
            phase = rng.uniform(0.0, 2 * np.pi)
            out += (
                tone.rms_m_s2
                * math.sqrt(2.0)
                * detmath.sin_array(2 * np.pi * tone.frequency_hz * t + phase)
            )
    return out


def floor_psd(freq_hz: np.ndarray, path: SensorPathSpec, floor: NoiseFloorSpec) -> np.ndarray:
    """One-sided PSD of the noise floor alone at the sensor (before the anti-alias filter):
    ``S_a |path|^2 + S_w + S_p 1000 / max(f, f_low)``."""
    f = np.asarray(freq_hz, dtype=float)
    ambient = floor.ambient_psd_m2_s4_per_hz * np.abs(path_response(path, f)) ** 2
    pink = floor.pink_psd_at_1khz_m2_s4_per_hz * 1000.0 / np.maximum(f, floor.pink_low_hz)
    return ambient + floor.white_psd_m2_s4_per_hz + pink
