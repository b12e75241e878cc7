"""A round pit in a race narrower than the contact ellipse: the share of the load it takes
away.

CWRU-type faults are round pits (EDM, 0.18-0.71 mm across), and a ball's contact with a
deep-groove race is an ellipse far wider across the rolling direction than along it
(6205 outer race at 150 N: ``a = 0.58 mm`` across, ``b = 0.10 mm`` along). A pit narrower
than the ellipse does not let the ball drop onto its rims as a slot across the whole track
does (``local_defect`` with ``shape: slot``): the race on either side of the pit still
carries the ball, which sinks only until what is left of the contact carries the load.

The model (``shape: pit``): at the approach ``delta`` the contact would be the Hertz
ellipse of semi-axes ``a = A sqrt(delta)`` (across) and ``b = kappa a`` (along the
rolling direction) with the pressure ``p = p0 sqrt(1 - x^2/b^2 - y^2/a^2)`` (Johnson,
*Contact Mechanics*, 1985, sec. 4.2; ``hertz.py``). The pit, a disc of radius ``r`` whose
centre lies ``s`` from the contact's centre along the rolling direction, removes the
pressure over the part of the ellipse it covers; the rest of the pressure stays as it
was. The contact force is then

    Q = K delta^1.5 (1 - F(s, r, a, b)),   F = (1/Q_H) int_{pit and ellipse} p dA,

``F`` the share of the Hertz load ``Q_H = K delta^1.5`` the pit's area carried. In the
normalised ellipse (``x = b xi``, ``y = a eta``) the removed strip at each ``xi`` is
``|eta| < c(xi) = sqrt(r^2 - (b xi - s)^2) / a`` clipped to the ellipse's
``R(xi) = sqrt(1 - xi^2)``, whose pressure integrates in closed form,
``int_{-c}^{c} sqrt(R^2 - eta^2) d eta = c sqrt(R^2 - c^2) + R^2 asin(c / R)``, so

    F = 3 / (2 pi) int_{-1}^{1} [c sqrt(R^2 - c^2) + R^2 asin(c / R)] d xi

(``= 1`` when the pit covers the whole ellipse: ``int (pi/2)(1 - xi^2) = 2 pi / 3``).

What it leaves out: the pressure's redistribution onto the rest of the contact (an elastic
half-space with a hole carries a little more than the Hertz pressure outside it), so ``F``
is an upper bound of the load lost and the sink an upper bound; the pit's bottom and walls
(a ball sinks a few um into a pit 0.28 mm deep, ``pit_sink_m``) and its rims in the rolling
plane (the sink stays below their sagitta ``r^2 / (2 R_x)``, checked in the tests over the
training ranges). The ball's own defects keep the planar gap (``faults/spin_axis.py``
already gives their chord from the pit's place in the contact).

Since ``a / b`` depends only on the curvatures (``hertz._ellipticity_exact``), ``F`` is a
function of ``s / (r + b)`` and ``r / (r + a)`` for each race: the kernel reads it from a
table of both (``removed_share_table``), bilinear, with ``a`` from the approach at each
evaluation (``kernel.contacts.pit_removed_share``).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from . import detmath
from .geometry import BearingGeometry
from .hertz import (
    contact_semi_axes_m,
    hertz_constant_exact,
    race_curvature,
    semi_axis_per_root_approach,
)
from .layout import Surface

# Gauss-Legendre points over the ellipse's length in the quadrature of F (on xi = sin u,
# which removes the square-root ends): F to better than 1e-5 (tests/test_pit.py)
QUADRATURE_POINTS = 400
# The kernel's table: points in s / (r + b) and in r / (r + a) (both 0 to 1); bilinear, it
# reads F within 0.005 where r / (r + a) < 0.7 (a pit narrower than 2.3 contact widths,
# every loaded ball of the training ranges) and 0.03 at the rim of a pit several times
# wider than the contact (tests/test_pit.py)
TABLE_POINTS = (129, 65)


def removed_share(s_m, r_m, a_m, b_m) -> np.ndarray:
    """``F``: the share of a Hertz contact's load (semi-axes ``a`` across, ``b`` along the
    rolling direction) that the area of a round pit of radius ``r`` carried, its centre
    ``s`` from the contact's centre along the rolling direction (arrays broadcast;
    ``a > 0``)."""
    s, r, a, b = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (s_m, r_m, a_m, b_m)))
    xi, dxi = _quadrature(QUADRATURE_POINTS)
    big_r = np.sqrt(np.maximum(1.0 - xi * xi, 0.0))
    s, r, a, b = (v[..., None] for v in (s, r, a, b))
    # the pit's half-chord across the track at each xi, clipped to the ellipse's (R > 0:
    # the Gauss nodes lie inside (-1, 1))
    d = b * xi - s
    c = np.minimum(np.sqrt(np.maximum(r * r - d * d, 0.0)) / a, big_r)
    r2 = big_r * big_r
    strip = c * np.sqrt(np.maximum(r2 - c * c, 0.0)) + r2 * detmath.asin_array(
        np.minimum(c / big_r, 1.0)
    )
    return 1.5 / math.pi * np.sum(strip * dxi, axis=-1)


def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes (ascending) and weights of the ``n``-point Gauss-Legendre rule on [-1, 1]:
    Newton's method on ``P_n`` by its three-term recurrence from the asymptotic starts
    ``cos(pi (i - 1/4) / (n + 1/2))``, weights ``2 / ((1 - x^2) P_n'(x)^2)`` (Abramowitz &
    Stegun 25.4.29). Basic operations only (``numpy.polynomial.legendre.leggauss`` takes
    LAPACK's eigenvalues, whose last bits depend on the BLAS kernel); it agrees with that
    to ~1e-15."""
    x = detmath.cos_array(math.pi * (np.arange(1, n + 1) - 0.25) / (n + 0.5))

    def legendre(x):  # P_n(x) and P_n'(x)
        p0, p1 = np.ones_like(x), x.copy()
        for k in range(2, n + 1):
            p0, p1 = p1, ((2 * k - 1) * x * p1 - (k - 1) * p0) / k
        return p1, n * (x * p1 - p0) / (x * x - 1.0)

    for _ in range(100):  # quadratic convergence: ~5 steps
        p, dp = legendre(x)
        step = p / dp
        x = x - step
        if np.max(np.abs(step)) < 1e-15:
            break
    _, dp = legendre(x)
    return x[::-1].copy(), (2.0 / ((1.0 - x * x) * dp * dp))[::-1].copy()


@lru_cache(maxsize=4)
def _quadrature(n: int) -> tuple[np.ndarray, np.ndarray]:
    """``xi = sin(u)`` at the Gauss nodes ``u`` on ``(-pi/2, pi/2)`` and the weights of
    ``d xi = cos(u) du`` (the substitution removes the square-root ends)."""
    nodes, weights = gauss_legendre(n)
    u = 0.5 * math.pi * nodes
    return detmath.sin_array(u), 0.5 * math.pi * weights * detmath.cos_array(u)


@lru_cache(maxsize=16)
def removed_share_table(b_over_a: float, points: tuple[int, int] = TABLE_POINTS) -> np.ndarray:
    """``F`` on the grid ``T[i, k]``: ``|s| / (r + b) = i / (n_s - 1)``, ``r / (r + a) =
    k / (n_r - 1)`` (a contact of unit ``a``, ``b = b_over_a``). Column ``k = 0`` (no pit)
    is exactly 0; column ``k = n_r - 1`` is the point contact (``a = 0``): 1 inside the
    pit, 0 at its rim."""
    n_s, n_r = points
    tau = np.linspace(0.0, 1.0, n_s)
    t = np.linspace(0.0, 1.0, n_r)
    table = np.zeros((n_s, n_r))
    r = t[1:-1] / (1.0 - t[1:-1])  # r / a
    s = tau[:, None] * (r[None, :] + b_over_a)
    table[:, 1:-1] = removed_share(s, r[None, :], 1.0, b_over_a)
    table[:-1, -1] = 1.0
    return table


def ellipse_shape(g: BearingGeometry, race: Surface) -> tuple[float, float]:
    """``(A, b / a)`` of a ball's contact with ``race``: ``a = A sqrt(delta)`` (m^0.5) and
    the ellipse's aspect ratio."""
    curv = race_curvature(g, race)
    a, b = contact_semi_axes_m(curv, 1.0, g.young_modulus_pa, g.poisson_ratio)
    return semi_axis_per_root_approach(curv, g.young_modulus_pa, g.poisson_ratio), b / a


# The window of a pit's kernel row reaches this many contact half-lengths ``b`` (at the most
# loaded ball, Stribeck's 5 F_r / Z) beyond the pit's rim: ``b`` grows as ``Q^(1/3)``, so
# a contact 27 times as loaded still lies inside it
WINDOW_HALF_LENGTHS = 3.0
# the least load that sizes the window (a bearing under no radial load)
WINDOW_MIN_LOAD_N = 10.0


def window_half_rad(g: BearingGeometry, race: Surface, r_m: float, radial_load_n: float) -> float:
    """Half-width (rad) of the race arc over which a contact can overlap a pit of radius
    ``r``: ``(r + WINDOW_HALF_LENGTHS b) / R`` with ``b`` at Stribeck's ``5 F_r / Z``."""
    load = max(5.0 * radial_load_n / g.n_balls, WINDOW_MIN_LOAD_N)
    _, b = contact_semi_axes_m(race_curvature(g, race), load, g.young_modulus_pa, g.poisson_ratio)
    return (r_m + WINDOW_HALF_LENGTHS * b) / g.surface_radius_m(race)


def pit_contact_force_n(
    g: BearingGeometry, race: Surface, delta_m: float, s_m: float, r_m: float
) -> float:
    """``K delta^1.5 (1 - F)``: the elastic force of a ball at approach ``delta`` whose
    contact centre lies ``s`` from the centre of a pit of radius ``r`` (exact Hertz ``K``)."""
    if delta_m <= 0.0:
        return 0.0
    k = hertz_constant_exact(race_curvature(g, race), g.young_modulus_pa, g.poisson_ratio)
    big_a, b_over_a = ellipse_shape(g, race)
    a = big_a * math.sqrt(delta_m)
    share = float(removed_share(s_m, r_m, a, b_over_a * a))
    return k * (delta_m * math.sqrt(delta_m)) * (1.0 - share)


def pit_sink_m(g: BearingGeometry, race: Surface, load_n: float, r_m: float) -> float:
    """How much further a ball carrying ``load_n`` approaches ``race`` with its contact
    centred on a pit of radius ``r`` than on the intact race: the root of
    ``pit_contact_force_n(delta) = load`` minus ``(load / K)^(2/3)``."""
    k = hertz_constant_exact(race_curvature(g, race), g.young_modulus_pa, g.poisson_ratio)
    q = load_n / k
    intact = detmath.cbrt(q * q)
    hi = intact
    while pit_contact_force_n(g, race, hi, 0.0, r_m) < load_n:
        hi *= 2.0
    root = brentq(
        lambda d: pit_contact_force_n(g, race, d, 0.0, r_m) - load_n, intact, hi, xtol=1e-12
    )
    return root - intact


def rim_sagitta_m(g: BearingGeometry, race: Surface, r_m: float) -> float:
    """``r^2 / (2 R_x)``: how far the ball (rolling-plane radius ``R_x`` relative to the
    race) must sink over a pit of radius ``r`` before it meets the pit's front and back rims
    in the rolling plane; the pit model holds while the sink stays below it."""
    curv = race_curvature(g, race)
    r_x = 1.0 / (curv.rho_11 + curv.rho_21)
    return r_m * r_m / (2.0 * r_x)
