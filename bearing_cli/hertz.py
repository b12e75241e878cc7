"""Hertzian point-contact stiffness of a ball on its races.

A ball pressed on a race by ``Q`` approaches it by ``delta`` with ``Q = K delta^1.5``.
``K`` follows from the principal curvatures of both bodies and their elastic constants;
the exact solution needs the ellipticity ``kappa = a / b`` of the contact ellipse, the
root of ``F(rho) = [(kappa^2 + 1) E(e) - 2 K(e)] / [(kappa^2 - 1) E(e)]`` with
``e^2 = 1 - 1 / kappa^2`` (complete elliptic integrals of the first and second kind).

References: T. A. Harris, M. N. Kotzalas, *Rolling Bearing Analysis* 5th ed., ch. 6;
W. J. Anderson, D. E. Brewe, B. J. Hamrock (1977) as printed in Hamrock & Dowson,
NASA TM-81691 (1981), ch. 3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq

from . import detmath
from .geometry import BearingGeometry
from .layout import Surface


def complete_elliptic_integrals(m: float) -> tuple[float, float]:
    """``(K(m), E(m))``, the complete elliptic integrals of the first and second kind of
    parameter ``m = e^2`` in [0, 1), by the arithmetic-geometric mean (Abramowitz & Stegun
    17.6.1-17.6.4): ``K = pi / (2 a_N)``, ``E = K (1 - sum_n 2^(n-1) c_n^2)``. Square roots
    and basic operations only, so the Hertz constants are the same to the last bit on every
    machine (``scipy.special.ellipk`` and ``ellipe`` call libm's ``log``); they agree with
    those to ~1e-15."""
    a, b = 1.0, math.sqrt(1.0 - m)
    weight, total = 0.5, 0.5 * m  # 2^(n-1) and the sum, from c_0^2 = m
    for _ in range(40):  # quadratic convergence: 6 steps reach 1e-16 at m = 0.9999
        c = 0.5 * (a - b)
        if c == 0.0:
            break
        a, b = 0.5 * (a + b), math.sqrt(a * b)
        weight *= 2.0
        total += weight * c * c
    k = math.pi / (2.0 * a)
    return k, k * (1.0 - total)


def _cube_root_of_square(x: float) -> float:
    """``x^(2/3)`` (``detmath.cbrt``: the same bits on every machine)."""
    return detmath.cbrt(x * x)


def _power_three_halves(x: float) -> float:
    """``x^1.5`` as ``x sqrt(x)`` (exact basic operations; ``**`` is libm's ``pow``)."""
    return x * math.sqrt(x)


@dataclass(frozen=True)
class ContactCurvature:
    """Principal curvatures (1/m) of a ball-race contact, Harris's sign convention."""

    rho_11: float  # ball, rolling direction
    rho_12: float  # ball, transverse
    rho_21: float  # race, rolling direction (+ convex inner race, - concave outer race)
    rho_22: float  # race groove, transverse (always concave: negative)

    @property
    def curvature_sum(self) -> float:
        return self.rho_11 + self.rho_12 + self.rho_21 + self.rho_22

    @property
    def curvature_difference(self) -> float:
        """``F(rho) = [(rho_11 - rho_12) + (rho_21 - rho_22)] / sum(rho)``."""
        return ((self.rho_11 - self.rho_12) + (self.rho_21 - self.rho_22)) / self.curvature_sum


def race_curvature(g: BearingGeometry, race: Surface) -> ContactCurvature:
    """Curvatures of the ball on ``race`` (``Surface.INNER_RACE`` or ``OUTER_RACE``; zero
    contact angle)."""
    dw, gamma = g.ball_diameter_m, g.gamma
    if race == Surface.INNER_RACE:
        rho_21 = 2.0 / dw * gamma / (1.0 - gamma)
    elif race == Surface.OUTER_RACE:
        rho_21 = -2.0 / dw * gamma / (1.0 + gamma)
    else:
        raise ValueError(f"race must be Surface.INNER_RACE or Surface.OUTER_RACE, got {race!r}")
    rho_22 = -1.0 / (g.groove_ratio(race) * dw)
    return ContactCurvature(2.0 / dw, 2.0 / dw, rho_21, rho_22)


def _ellipticity_exact(f_rho: float) -> float:
    """Root ``kappa >= 1`` of Harris's ``F(rho)`` equation."""
    if f_rho <= 1e-12:
        return 1.0  # equal curvatures: a circular contact

    def residual(kappa: float) -> float:
        k2 = kappa * kappa
        k_int, e_int = complete_elliptic_integrals(1.0 - 1.0 / k2)
        return ((k2 + 1.0) * e_int - 2.0 * k_int) / ((k2 - 1.0) * e_int) - f_rho

    return brentq(residual, 1.0 + 1e-9, 1e4, xtol=1e-14, rtol=1e-15)


def _reduced_modulus(young_pa: float, poisson: float) -> float:
    """``E' = E / (1 - nu^2)``, one body; both bodies equal gives ``2 / E'`` in Harris's sum."""
    return young_pa / (1.0 - poisson * poisson)


def hertz_constant_exact(curv: ContactCurvature, young_pa: float, poisson: float) -> float:
    """``K`` (N/m^1.5) of ``Q = K delta^1.5`` from the exact elliptic solution (Harris ch. 6).

    ``delta = delta* (sum rho / 2) (3 Q sum[(1 - nu^2)/E] / (2 sum rho))^(2/3)`` with
    ``delta* = (2 K(e)/pi) (pi / (2 kappa^2 E(e)))^(1/3)``; both bodies of one steel.
    """
    sum_rho = curv.curvature_sum
    kappa = _ellipticity_exact(curv.curvature_difference)
    k2 = kappa * kappa
    k_int, e_int = complete_elliptic_integrals(1.0 - 1.0 / k2)
    delta_star = (2.0 * k_int / math.pi) * detmath.cbrt(math.pi / (2.0 * k2 * e_int))
    compliance = 2.0 / _reduced_modulus(young_pa, poisson)
    # delta = C * Q^(2/3)  ->  K = C^(-3/2)
    c = delta_star * (sum_rho / 2.0) * _cube_root_of_square(3.0 * compliance / (2.0 * sum_rho))
    return 1.0 / _power_three_halves(c)


def contact_semi_axes_m(
    curv: ContactCurvature, load_n: float, young_pa: float, poisson: float
) -> tuple[float, float]:
    """Semi-axes ``(a, b)`` (m) of the contact ellipse under ``load_n``, ``a >= b``
    (Harris & Kotzalas ch. 6): ``a = a* (3 Q sum[(1 - nu^2)/E] / (2 sum rho))^(1/3)``,
    ``a* = (2 kappa^2 E(e) / pi)^(1/3)``, ``b* = (2 E(e) / (pi kappa))^(1/3)``; both bodies
    of one steel. For a ball in a groove ``a`` lies across the rolling direction."""
    if load_n <= 0.0:
        return 0.0, 0.0
    sum_rho = curv.curvature_sum
    kappa = _ellipticity_exact(curv.curvature_difference)
    k2 = kappa * kappa
    _, e_int = complete_elliptic_integrals(1.0 - 1.0 / k2)
    compliance = 2.0 / _reduced_modulus(young_pa, poisson)
    scale = detmath.cbrt(3.0 * load_n * compliance / (2.0 * sum_rho))
    a_star = detmath.cbrt(2.0 * k2 * e_int / math.pi)
    b_star = detmath.cbrt(2.0 * e_int / (math.pi * kappa))
    return a_star * scale, b_star * scale


def semi_axis_per_root_approach(curv: ContactCurvature, young_pa: float, poisson: float) -> float:
    """``A`` (m^0.5) of ``a = A sqrt(delta)``: the contact ellipse's semi-axis ``a`` (across
    the rolling direction) at the approach ``delta``. Both grow with the load as ``Q^(1/3)``
    and ``Q^(2/3)`` (``contact_semi_axes_m``, ``hertz_constant_exact``), so ``a^2 / delta``
    does not depend on the load."""
    k = hertz_constant_exact(curv, young_pa, poisson)
    a, _ = contact_semi_axes_m(curv, 1.0, young_pa, poisson)
    return a / math.sqrt(1.0 / _cube_root_of_square(k))  # delta(1 N) = K^(-2/3)


def hertz_constant_brewe_hamrock(curv: ContactCurvature, young_pa: float, poisson: float) -> float:
    """``K`` (N/m^1.5) from the Brewe-Hamrock 1977 approximations (NASA TM-81691 ch. 3)."""
    rx = 1.0 / (curv.rho_11 + curv.rho_21)
    ry = 1.0 / (curv.rho_12 + curv.rho_22)
    r_eq = 1.0 / curv.curvature_sum
    # E' of the pair: 2 / E' = sum (1 - nu^2) / E  ->  E' = E / (1 - nu^2) for equal bodies
    e_prime = _reduced_modulus(young_pa, poisson)
    log_ratio = detmath.log(ry / rx)
    kappa = 1.0339 * detmath.exp(0.636 * log_ratio)  # (ry / rx)^0.636
    e_int = 1.0003 + 0.5968 * rx / ry
    k_int = 1.5277 + 0.6023 * log_ratio
    inv = 1.0 / (math.pi * kappa * e_prime)
    c = k_int * detmath.cbrt((9.0 / (2.0 * e_int * r_eq)) * (inv * inv))
    return 1.0 / _power_three_halves(c)


def hertz_constant(g: BearingGeometry, race: Surface, method: str = "exact") -> float:
    """``K`` (N/m^1.5) of the ball on its ``race`` (a ``Surface`` race)."""
    curv = race_curvature(g, race)
    if method == "exact":
        return hertz_constant_exact(curv, g.young_modulus_pa, g.poisson_ratio)
    if method == "brewe-hamrock":
        return hertz_constant_brewe_hamrock(curv, g.young_modulus_pa, g.poisson_ratio)
    raise ValueError(f"method must be 'exact' or 'brewe-hamrock', got {method!r}")


def series_constant(k_inner: float, k_outer: float) -> float:
    """Both contacts of one ball in series: ``K_n = (K_i^(-2/3) + K_o^(-2/3))^(-3/2)``."""
    compliance = 1.0 / _cube_root_of_square(k_inner) + 1.0 / _cube_root_of_square(k_outer)
    return 1.0 / _power_three_halves(compliance)


def sphere_on_flat_constant(
    radius_m: float, young_pa: float, poisson: float, flat_young_pa: float, flat_poisson: float
) -> float:
    """``K = (4/3) E* sqrt(R)`` of a sphere on a flat (used for the cage pockets)."""
    e_star = 1.0 / (
        (1 - poisson * poisson) / young_pa + (1 - flat_poisson * flat_poisson) / flat_young_pa
    )
    return 4.0 / 3.0 * e_star * math.sqrt(radius_m)
