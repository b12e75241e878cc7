"""An axial spring preload, and its planar stand-in: a negative diametral clearance.

Electric motors usually preload their deep-groove ball bearings axially with a wave
spring, so that every ball carries load and the bearing runs quietly without skidding;
SKF recommends a spring force ``F_a = k d`` (kN, bore ``d`` in mm) with ``k`` between
0.005 and 0.01 (SKF, *Rolling bearings* catalogue, "Preloading with springs"): 125-250 N
for a 6205's 25 mm bore. Under ``F_a`` every ball of a bearing with diametral clearance
``Pd`` is loaded at the contact angle ``alpha`` given by (Harris & Kotzalas, *Rolling
Bearing Analysis* 5th ed., vol. 1, ch. 7, thrust-loaded ball bearing)

    A0 = (f_i + f_o - 1) D_w,   cos(alpha_0) = 1 - Pd / (2 A0),
    delta(alpha) = A0 (cos(alpha_0) / cos(alpha) - 1),   Q = K_n delta^1.5,
    F_a = Z Q sin(alpha),

where ``A0`` is the distance between the groove centres, ``alpha_0`` the free contact
angle, ``delta`` the normal approach of both contacts and ``K_n`` their series Hertz
constant (``hertz.series_constant``; the curvatures at zero contact angle, as in the
planar model: at the 10-20 deg here they differ by a few per cent).

The planar model has no axial direction. It carries such a preload as a uniform squeeze
of every ball between the races, a negative ``Pd`` (``geometry.BearingGeometry``): the
squeeze that loads each ball in the plane with the radial part ``Q cos(alpha)`` of its
preload contact force, ``Pd_eq = -2 (Q cos(alpha) / K_n)^(2/3)``. What the stand-in leaves
out: the spring's softness (the real preload is a force, nearly constant as the rings
move; the squeeze is a displacement) and the axial load's share of the contact stiffness.
"""

from __future__ import annotations

import math

from scipy.optimize import brentq

from . import detmath
from .geometry import BearingGeometry
from .hertz import hertz_constant, series_constant
from .layout import Surface

# SKF's range of the spring factor k in F_a = k d (kN per mm of bore)
SKF_SPRING_FACTOR_KN_PER_MM = (0.005, 0.01)


def free_contact_angle_rad(g: BearingGeometry) -> float:
    """``alpha_0``: the contact angle at which the balls take up the clearance axially."""
    a0 = (g.inner_groove_ratio + g.outer_groove_ratio - 1.0) * g.ball_diameter_m
    # acos(1 - c / (2 a0)) = 2 asin(sqrt(c / (4 a0))), exact in real arithmetic and
    # accurate near 0 where acos loses digits; detmath: the same bits on every machine
    return 2.0 * detmath.asin(math.sqrt(max(g.clearance_m, 0.0) / (4.0 * a0)))


def axial_contact(g: BearingGeometry, axial_n: float) -> tuple[float, float]:
    """(contact angle alpha in rad, ball load Q in N) of each ball under the axial load
    ``axial_n`` (N) alone; ``(alpha_0, 0)`` for no load."""
    if axial_n < 0 or not math.isfinite(axial_n):
        raise ValueError(f"the axial load must be a finite force >= 0 N, got {axial_n:g} N")
    a0 = (g.inner_groove_ratio + g.outer_groove_ratio - 1.0) * g.ball_diameter_m
    alpha0 = free_contact_angle_rad(g)
    if axial_n == 0.0:
        return alpha0, 0.0
    k_n = series_constant(
        hertz_constant(g, Surface.INNER_RACE), hertz_constant(g, Surface.OUTER_RACE)
    )

    def load(alpha: float) -> float:
        delta = max(a0 * (detmath.cos(alpha0) / detmath.cos(alpha) - 1.0), 0.0)
        return k_n * delta * math.sqrt(delta)

    def residual(alpha: float) -> float:
        return g.n_balls * load(alpha) * detmath.sin(alpha) - axial_n

    alpha = brentq(residual, alpha0, 0.5 * math.pi - 1e-9, xtol=1e-14, rtol=1e-14)
    return alpha, load(alpha)


def equivalent_preload_clearance_m(g: BearingGeometry, axial_n: float) -> float:
    """The (negative) diametral clearance by which the planar model carries an axial
    spring preload ``axial_n`` (N): every ball squeezed to the radial part of its preload
    load (module docstring)."""
    alpha, q = axial_contact(g, axial_n)
    k_n = series_constant(
        hertz_constant(g, Surface.INNER_RACE), hertz_constant(g, Surface.OUTER_RACE)
    )
    x = q * detmath.cos(alpha) / k_n
    return -2.0 * detmath.cbrt(x * x)
