"""Surface models of the fault module as plain functions (SI units, angles in radians).

Two families, both from J. Strackeljan, T. Doguer et al., "Simulation of high-speed
bearing faults" (the seed paper of this project), section 3:

* **Surface imperfection** (the paper's third model, eqs. 2-6): the radius deviation
  ``dr(theta)`` of a race or a ball as a function of the angle on that surface, either one
  sinusoid (eq. 2) or a sum of ``N`` sinusoids with random amplitudes and random orders
  (eq. 3), scaled so its largest magnitude is a given maximum deviation (eq. 5). Orders are
  whole waves per circumference, so the profile closes on itself. ``dr > 0`` enlarges the
  radius of that surface (the kernel's convention).
* **Local defect** (the paper's second model): a gap of arc width ``w`` in a surface, its
  edges rounded by circular fault elements. The closed forms for a sharp-edged gap (ball
  centre drop, passage time) are the plane geometry of a circle resting on two
  edges; the ball-defect drop is the same
  construction with the roles of ball and race exchanged.

Plus a small envelope-spectrum helper (band-pass, Hilbert, FFT) used by the tests.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from scipy import signal

from . import detmath, jit_cache
from .layout import Surface

jit_cache.install()

TWO_PI = 2.0 * math.pi


# --- surface profiles (paper eqs. 2-6) ------------------------------------------------
class Profile(NamedTuple):
    """``dr(theta) = sum_i a_i sin(k_i theta + p_i)`` (m, whole orders ``k_i``)."""

    orders: np.ndarray  # int, waves per circumference
    amplitudes_m: np.ndarray
    phases_rad: np.ndarray


def sinusoid_profile(amplitude_m: float, order: int, phase_rad: float = 0.0) -> Profile:
    """One sinusoid of ``order`` waves per circumference (paper eq. 2, ``lambda = 2 pi R / k``)."""
    return Profile(
        np.array([int(order)]), np.array([float(amplitude_m)]), np.array([float(phase_rad)])
    )


# The profile tables enter the kernel, so they must be the same to the last bit on every
# machine: sines from ``detmath`` (not libm's or numpy's CPU-specific variants) summed in
# the components' order (not a BLAS product, whose kernels sum in other orders).
@njit(cache=True)
def _harmonic_sums(theta, orders, phases, sin_weights, cos_weights):
    """``sum_i s_i sin(k_i t + p_i) + c_i cos(k_i t + p_i)`` at every ``t`` of ``theta``
    (flat), summed over ``i`` in order."""
    out = np.empty(theta.shape[0])
    for j in range(theta.shape[0]):
        total = 0.0
        for i in range(orders.shape[0]):
            s, c = detmath.sin_cos(theta[j] * orders[i] + phases[i])
            total += sin_weights[i] * s + cos_weights[i] * c
        out[j] = total
    return out


def _profile_sums(profile: Profile, theta, sin_weights, cos_weights) -> np.ndarray:
    theta = np.asarray(theta, dtype=float)
    flat = np.ascontiguousarray(theta.reshape(-1))
    orders = np.asarray(profile.orders, dtype=np.float64)
    phases = np.asarray(profile.phases_rad, dtype=np.float64)
    w_sin, w_cos = (np.asarray(w, dtype=np.float64) for w in (sin_weights, cos_weights))
    return _harmonic_sums(flat, orders, phases, w_sin, w_cos).reshape(theta.shape)


def profile_value(profile: Profile, theta) -> np.ndarray:
    """``dr`` (m) at surface angles ``theta`` (rad)."""
    a = profile.amplitudes_m
    return _profile_sums(profile, theta, a, np.zeros_like(a))


def profile_slope(profile: Profile, theta) -> np.ndarray:
    """``d(dr)/d(theta)`` (m/rad), analytic."""
    a = profile.amplitudes_m
    return _profile_sums(profile, theta, np.zeros_like(a), a * profile.orders)


def profile_peak(profile: Profile) -> tuple[float, float]:
    """Largest ``|dr|`` over the circumference and the angle where it is reached.

    A grid of 32 points per shortest wave brackets every extremum; Newton steps on the
    analytic slope then place it to machine precision (the profile is a trigonometric
    polynomial, so its maximum is not at a grid point in general).
    """
    k_max = int(np.max(profile.orders))
    n = max(256, 32 * k_max)
    theta = np.arange(n) * (TWO_PI / n)
    values = profile_value(profile, theta)
    # refine the few largest grid candidates: two extrema may be close in height
    best_val, best_theta = 0.0, 0.0
    k2_amplitudes = profile.amplitudes_m * profile.orders * profile.orders
    zero = np.zeros_like(k2_amplitudes)
    for i in np.argsort(-np.abs(values), kind="stable")[:8]:
        t = theta[i]
        for _ in range(30):
            d1 = float(profile_slope(profile, t))
            d2 = float(_profile_sums(profile, t, -k2_amplitudes, zero))
            if d2 == 0.0:
                break
            step = d1 / d2
            t -= step
            if abs(step) < 1e-15:
                break
        v = abs(float(profile_value(profile, t)))
        if v > best_val:
            best_val, best_theta = v, t % TWO_PI
    return best_val, best_theta


def random_profile(
    n_components: int,
    order_min: int,
    order_max: int,
    max_deviation_m: float,
    rng: np.random.Generator,
) -> Profile:
    """Sum of ``n_components`` sinusoids with random amplitudes, phases and *distinct* whole
    orders drawn from ``[order_min, order_max]``, scaled so that ``max |dr|`` is exactly
    ``max_deviation_m`` (paper eqs. 3 and 5: random amplitudes ``a r_1``, random frequencies,
    ``dr = u / max|u| dr_max``).

    Orders are drawn without replacement, so the profile holds exactly ``n_components``
    harmonics (a repeated order would merge two components into one). The draw uses only
    ``rng``: the same seed gives the same surface.
    """
    n_orders = order_max - order_min + 1
    if not 1 <= n_components <= n_orders:
        raise ValueError(
            f"n_components: {n_components} distinct orders do not fit in"
            f" [{order_min}, {order_max}] ({n_orders} orders)"
        )
    orders = np.sort(rng.choice(np.arange(order_min, order_max + 1), n_components, replace=False))
    amplitudes = rng.uniform(0.0, 1.0, n_components)
    amplitudes[amplitudes == 0.0] = 1.0  # keep every drawn order present
    phases = rng.uniform(0.0, TWO_PI, n_components)
    unit = Profile(orders.astype(np.int64), amplitudes, phases)
    if max_deviation_m == 0.0:
        return Profile(unit.orders, np.zeros(n_components), phases)
    peak, _ = profile_peak(unit)
    return Profile(unit.orders, amplitudes * (max_deviation_m / peak), phases)


def profile_table(profile: Profile, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Values (m) and analytic slopes (m/rad) at ``theta_i = 2 pi i / n``: the periodic table
    the kernel interpolates with cubic Hermite polynomials."""
    theta = np.arange(n) * (TWO_PI / n)
    return profile_value(profile, theta), profile_slope(profile, theta)


def hermite_coefficients(value: np.ndarray, slope: np.ndarray) -> np.ndarray:
    """Cubic Hermite polynomial of every interval of periodic tables (the last axis):
    ``(..., n, 4)`` coefficients such that between points ``i`` and ``i + 1`` (the last
    interval wraps to point 0), at the fraction ``f`` of the interval,
    ``value = c0 + f (c1 + f (c2 + f c3))`` and ``slope = (c1 + f (2 c2 + 3 f c3)) / step``,
    ``step = 2 pi / n``. The polynomial matches the values and slopes at both ends; the
    kernel reads its four coefficients from one place instead of assembling them."""
    step = TWO_PI / value.shape[-1]
    v0, v1 = value, np.roll(value, -1, axis=-1)
    s0 = slope * step
    s1 = np.roll(s0, -1, axis=-1)
    c2 = 3.0 * (v1 - v0) - 2.0 * s0 - s1
    c3 = 2.0 * (v0 - v1) + s0 + s1
    return np.ascontiguousarray(np.stack([v0, s0, c2, c3], axis=-1))


def hermite_table_error(max_order: int, n: int) -> float:
    """Bound on the relative error of cubic Hermite interpolation of ``sin(k theta)`` on a
    table of ``n`` points: ``h^4 max|f''''| / 384`` with ``h = 2 pi k / n`` in units of the
    wave (de Boor, *A Practical Guide to Splines*, ch. 2)."""
    h = TWO_PI * max_order / n
    return (h * h) * (h * h) / 384.0


# --- local defects: sharp-edged closed forms (circle on two edges) -----------------------------
def race_gap_drop_m(
    race_radius_m: float, ball_radius_m: float, width_m: float, race: Surface
) -> float:
    """Radial travel of the ball centre into a sharp-edged gap of arc width ``width_m`` on a
    race of radius ``race_radius_m``, the ball resting on both edges (plane geometry,
    docs/model.md §10).

    With ``h = w / (2 R)`` the edges are the points ``(R cos h, +-R sin h)``:

    * outer race: ``rho = R cos h - sqrt(r^2 - R^2 sin^2 h)``, drop ``rho - (R - r)``;
    * inner race: drop ``(R + r) - [R cos h + sqrt(r^2 - R^2 sin^2 h)]``.

    Raises ``ValueError`` when the chord ``2 R sin h`` is not shorter than the ball diameter
    (the ball falls into the gap).
    """
    big_r, r = race_radius_m, ball_radius_m
    h = width_m / (2.0 * big_r)
    sin_h, cos_h = detmath.sin_cos(h)
    half_chord = big_r * sin_h
    if half_chord >= r:
        raise ValueError(
            f"a {width_m * 1e3:g} mm gap (chord {2e3 * half_chord:.3f} mm) is wider than the"
            f" {2e3 * r:.4g} mm ball: it falls in"
        )
    root = math.sqrt(r * r - half_chord * half_chord)
    if race == Surface.OUTER_RACE:
        return big_r * cos_h - root - (big_r - r)
    if race == Surface.INNER_RACE:
        return (big_r + r) - (big_r * cos_h + root)
    raise ValueError(f"race must be Surface.OUTER_RACE or Surface.INNER_RACE, got {race!r}")


def ball_gap_drop_m(
    ball_radius_m: float, race_radius_m: float, width_m: float, race: Surface
) -> float:
    """Approach of the ball centre to a race when a sharp-edged gap of arc width ``width_m``
    on the *ball* faces that race, the race resting on both edges of the gap.

    With ``h = w / (2 r)`` the ball's edges sit at ``r`` from its centre, ``+-h`` from the
    contact normal; they lie on the race circle when

    * outer race (concave, radius R): ``rho = sqrt(R^2 - r^2 sin^2 h) - r cos h``, drop
      ``rho - (R - r)`` (the centre moves outwards);
    * inner race (convex): ``rho = r cos h + sqrt(R^2 - r^2 sin^2 h)``, drop ``(R + r) - rho``.

    This is the race-gap construction (``race_gap_drop_m``) with ball and race exchanged;
    for small ``w`` both are ``w^2/(8 r) -+ w^2/(8 R)``, the same as for race gaps.
    """
    r, big_r = ball_radius_m, race_radius_m
    h = width_m / (2.0 * r)
    if h >= 0.5 * math.pi:
        raise ValueError(f"a {width_m * 1e3:g} mm gap covers half the ball or more")
    sin_h, cos_h = detmath.sin_cos(h)
    half_chord = r * sin_h
    root = math.sqrt(big_r * big_r - half_chord * half_chord)
    if race == Surface.OUTER_RACE:
        return root - r * cos_h - (big_r - r)
    if race == Surface.INNER_RACE:
        return (big_r + r) - (r * cos_h + root)
    raise ValueError(f"race must be Surface.OUTER_RACE or Surface.INNER_RACE, got {race!r}")


def gap_drop_small_width_m(
    race_radius_m: float, ball_radius_m: float, width_m: float, race: Surface
) -> float:
    """The small-width limit ``w^2/(8 r) -+ w^2/(8 R)`` (- outer race, + inner race)."""
    sign = -1.0 if race == Surface.OUTER_RACE else 1.0
    w2 = width_m * width_m
    return w2 / (8.0 * ball_radius_m) + sign * w2 / (8.0 * race_radius_m)


def gap_passage_time_s(
    width_m: float, surface_radius_m: float, relative_speed_rad_s: float
) -> float:
    """Time the contact needs to cross a gap of arc width ``w``: ``w / (R omega_rel)``
    (docs/model.md §10),
    ``omega_rel`` the angular speed of the contact relative to the surface carrying the gap
    (cage speed for the outer race, shaft minus cage for the inner race, ball spin relative to
    the cage for a ball)."""
    return width_m / (surface_radius_m * abs(relative_speed_rad_s))


class EdgeElement(NamedTuple):
    """A circular fault element in its body's frame (the kernel's edge element)."""

    angle_rad: float  # of the element centre, from the body centre
    center_radius_m: float  # distance of the element centre from the body centre
    radius_m: float


def edge_elements(
    surface_radius_m: float,
    center_rad: float,
    width_m: float,
    edge_radius_m: float,
    material_outside: bool,
    per_edge: int = 1,
) -> tuple[list[EdgeElement], float]:
    """Fault elements rounding the two edges of a gap, and the half-width (rad) of the
    window in which the surface itself is missing.

    The gap's walls are the radial lines at ``center +- h``, ``h = w / (2 R)``; the sharp
    edges are where they meet the surface circle of radius ``R``. Each edge is rounded by a
    circle of radius ``re`` inside the material, tangent to the surface and to the wall (a
    fillet): its centre lies at ``R + re`` (material outside the surface: the outer race) or
    ``R - re`` (material inside: the inner race, a ball), at ``beta = asin(re / rho_e)``
    beyond the wall. The surface is missing from the fillet's tangent point on, so the
    window's half-width is ``h + beta``: at that angle the ball's penetration of the element
    equals its penetration of the surface, with the same slope, so a ball rolling in hands
    over from surface to element without a jump.

    As ``re -> 0`` the element centres tend to the sharp edges and the drop onto them tends
    to the sharp-edge closed form (``race_gap_drop_m``). ``per_edge > 1`` stacks further
    circles of the same radius down each wall (each tangent to the one above), for gaps a
    ball can sink into.
    """
    h = width_m / (2.0 * surface_radius_m)
    sign = 1.0 if material_outside else -1.0
    elements = []
    half_window = None
    for k in range(per_edge):
        rho = surface_radius_m + sign * (2 * k + 1) * edge_radius_m
        beta = detmath.asin(edge_radius_m / rho)
        if k == 0:
            half_window = h + beta
        for side in (-1.0, 1.0):
            elements.append(EdgeElement(center_rad + side * (h + beta), rho, edge_radius_m))
    return elements, half_window


# --- envelope analysis (test helper) --------------------------------------------------
def envelope_spectrum(
    x: np.ndarray, sample_rate_hz: float, band_hz: tuple[float, float], order: int = 6
) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum of the envelope of ``x`` band-passed to ``band_hz``.

    Zero-phase Butterworth band-pass (second-order sections), ``|hilbert|``, mean removed,
    Hann window, one-sided amplitude scaling (a sinusoidal envelope component of amplitude
    ``A`` reads ``A`` at its bin). Returns ``(frequencies_hz, amplitude)``.
    """
    sos = signal.butter(order, band_hz, btype="bandpass", fs=sample_rate_hz, output="sos")
    y = signal.sosfiltfilt(sos, x)
    env = np.abs(signal.hilbert(y))
    env = env - env.mean()
    win = np.hanning(env.size)
    spec = np.abs(np.fft.rfft(env * win)) * 2.0 / win.sum()
    return np.fft.rfftfreq(env.size, 1.0 / sample_rate_hz), spec


def amplitude_spectrum(x: np.ndarray, sample_rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Hann-windowed one-sided amplitude spectrum (a sinusoid of amplitude ``A`` reads ``A``)."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    win = np.hanning(x.size)
    spec = np.abs(np.fft.rfft(x * win)) * 2.0 / win.sum()
    return np.fft.rfftfreq(x.size, 1.0 / sample_rate_hz), spec


def peak_near(
    freqs: np.ndarray, spec: np.ndarray, f0: float, half_width_hz: float
) -> tuple[float, float]:
    """Frequency (parabolic interpolation on the log spectrum) and height of the largest bin
    within ``f0 +- half_width_hz``."""
    sel = np.flatnonzero(np.abs(freqs - f0) <= half_width_hz)
    i = sel[np.argmax(spec[sel])]
    if 0 < i < spec.size - 1 and spec[i - 1] > 0 and spec[i + 1] > 0:
        a, b, c = np.log(spec[i - 1]), np.log(spec[i]), np.log(spec[i + 1])
        den = a - 2 * b + c
        shift = 0.5 * (a - c) / den if den != 0 else 0.0
    else:
        shift = 0.0
    return float(freqs[i] + shift * (freqs[1] - freqs[0])), float(spec[i])
