"""Quasi-static equilibrium of the bearing: ring offsets and ball positions under load.

Each ball sits on its own radial line at angle ``psi_j``; for given ring centres its
radius is the root of the radial balance ``Q_o (n_o . e) - Q_i (n_i . e) = F_c + m g . e``
(outer contact minus inner contact equals the centrifugal force plus the weight), and
the ring centres are the root of the force balance of each ring on its support. With
no centrifugal force and no gravity the ball balance gives ``Q_i = Q_o``: the two contacts
act in series, ``K_n = (K_i^-2/3 + K_o^-2/3)^-3/2`` (Harris & Kotzalas,
ch. 7).

Reference: T. A. Harris, M. N. Kotzalas, *Rolling Bearing Analysis* 5th ed., ch. 7.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit
from scipy.optimize import brentq, least_squares

# absolute: scripts/bench_start.py loads this file outside its package to time another tree
from bearing_cli import detmath, jit_cache
from bearing_cli.hertz import series_constant

jit_cache.install()


class StaticSolutionError(ValueError):
    """No quasi-static equilibrium exists (loads far beyond the bearing's range)."""


@dataclass(frozen=True)
class StaticProblem:
    """Inputs of the static solution, SI units; vectors are (x, y) in the fixed frame."""

    ball_angles_rad: np.ndarray  # psi_j
    ball_radius_m: float
    inner_race_radius_m: float
    outer_race_radius_m: float
    inner_hertz_n_m15: float
    outer_hertz_n_m15: float
    centrifugal_n: float  # m_b r_m omega_c^2
    ball_weight_n: np.ndarray  # (2,) m_b g
    inner_force_n: np.ndarray  # (2,) all external force on the inner ring
    outer_force_n: np.ndarray  # (2,) external force on the outer ring (its weight)
    inner_support_n_per_m: np.ndarray  # (2,) kx, ky of the shaft
    outer_support_n_per_m: np.ndarray  # (2,) kx, ky of the housing


@dataclass(frozen=True)
class StaticSolution:
    inner_xy_m: np.ndarray
    outer_xy_m: np.ndarray
    ball_xy_m: np.ndarray  # (Z, 2)
    inner_contact_n: np.ndarray  # (Z,) Q_i
    outer_contact_n: np.ndarray  # (Z,) Q_o
    residual_n: float  # largest ring force imbalance left


def _contacts(ball_xy, inner_xy, outer_xy, p: StaticProblem):
    """Normal forces and unit normals (ring centre -> ball) of both contacts of each ball."""
    di = ball_xy - inner_xy
    do = ball_xy - outer_xy
    ri = np.sqrt(di[..., 0] * di[..., 0] + di[..., 1] * di[..., 1])
    ro = np.sqrt(do[..., 0] * do[..., 0] + do[..., 1] * do[..., 1])
    delta_i = np.maximum(p.inner_race_radius_m + p.ball_radius_m - ri, 0.0)
    delta_o = np.maximum(ro + p.ball_radius_m - p.outer_race_radius_m, 0.0)
    qi = p.inner_hertz_n_m15 * (delta_i * np.sqrt(delta_i))  # d^1.5 without libm's pow
    qo = p.outer_hertz_n_m15 * (delta_o * np.sqrt(delta_o))
    return qi, qo, di / ri[..., None], do / ro[..., None]


class _Races(NamedTuple):
    """The scalars and ring loads of a ``StaticProblem``, for the compiled balances."""

    inner_race_radius_m: float
    outer_race_radius_m: float
    ball_radius_m: float
    inner_hertz_n_m15: float
    outer_hertz_n_m15: float
    inner_force_n: np.ndarray
    outer_force_n: np.ndarray
    inner_support_n_per_m: np.ndarray
    outer_support_n_per_m: np.ndarray


def _races(p: StaticProblem) -> _Races:
    def vector(v):
        return np.ascontiguousarray(v, dtype=np.float64)

    return _Races(
        float(p.inner_race_radius_m),
        float(p.outer_race_radius_m),
        float(p.ball_radius_m),
        float(p.inner_hertz_n_m15),
        float(p.outer_hertz_n_m15),
        vector(p.inner_force_n),
        vector(p.outer_force_n),
        vector(p.inner_support_n_per_m),
        vector(p.outer_support_n_per_m),
    )


# The solvers call the balances hundreds of times on 9-ball arrays, where numpy's call
# overhead is most of the cost: compiled, with the arithmetic of ``_contacts`` in the same
# order, so every result is the same to the last bit (tests/test_quasistatic.py).
@njit(cache=True)
def _ball_contact(bx, by, ix, iy, ox, oy, c):
    """``(Q_i, Q_o, n_ix, n_iy, n_ox, n_oy)`` of the ball at ``(bx, by)``: its contact forces
    and unit normals (ring centre -> ball), as ``_contacts`` gives them for an array."""
    dix, diy = bx - ix, by - iy
    dox, doy = bx - ox, by - oy
    ri = np.sqrt(dix * dix + diy * diy)
    ro = np.sqrt(dox * dox + doy * doy)
    delta_i = max(c.inner_race_radius_m + c.ball_radius_m - ri, 0.0)
    delta_o = max(ro + c.ball_radius_m - c.outer_race_radius_m, 0.0)
    qi = c.inner_hertz_n_m15 * (delta_i * np.sqrt(delta_i))
    qo = c.outer_hertz_n_m15 * (delta_o * np.sqrt(delta_o))
    return qi, qo, dix / ri, diy / ri, dox / ro, doy / ro


@njit(cache=True)
def _ball_balance(r, ex, ey, ix, iy, ox, oy, push, c):
    """Radial force balance of a ball at radius ``r`` along ``(ex, ey)`` (N)."""
    qi, qo, nix, niy, nox, noy = _ball_contact(r * ex, r * ey, ix, iy, ox, oy, c)
    return qo * (nox * ex + noy * ey) - qi * (nix * ex + niy * ey) - push


@njit(cache=True)
def _joint_balance(u_um, e, push, r_mid, c):
    """``_joint_residual`` compiled (its docstring); ``c`` the problem's ``_Races``."""
    z = e.shape[0]
    ix, iy = u_um[0] * 1e-6, u_um[1] * 1e-6
    ox, oy = u_um[2] * 1e-6, u_um[3] * 1e-6
    out = np.empty(4 + z)
    inner_x = inner_y = outer_x = outer_y = 0.0  # the contacts' sums on each ring
    for j in range(z):
        r = r_mid + u_um[4 + j] * 1e-6
        qi, qo, nix, niy, nox, noy = _ball_contact(r * e[j, 0], r * e[j, 1], ix, iy, ox, oy, c)
        inner_x += qi * nix
        inner_y += qi * niy
        outer_x += qo * nox
        outer_y += qo * noy
        along_o = nox * e[j, 0] + noy * e[j, 1]
        along_i = nix * e[j, 0] + niy * e[j, 1]
        out[4 + j] = qo * along_o - qi * along_i - push[j]
    out[0] = c.inner_force_n[0] - c.inner_support_n_per_m[0] * ix - inner_x
    out[1] = c.inner_force_n[1] - c.inner_support_n_per_m[1] * iy - inner_y
    out[2] = c.outer_force_n[0] - c.outer_support_n_per_m[0] * ox + outer_x
    out[3] = c.outer_force_n[1] - c.outer_support_n_per_m[1] * oy + outer_y
    return out


def _norm(x, y) -> float:
    """``|(x, y)|`` by basic operations (libm's ``hypot`` differs between versions)."""
    return float(math.sqrt(x * x + y * y))


def _directions(psi) -> np.ndarray:
    """``(Z, 2)`` unit vectors ``(cos psi_j, sin psi_j)`` (``detmath``: the same bits on
    every machine)."""
    psi = np.asarray(psi, dtype=float)
    return np.stack([detmath.cos_array(psi), detmath.sin_array(psi)], axis=1)


def _dot(e: np.ndarray, v) -> np.ndarray:
    """``e @ v`` of ``(Z, 2)`` rows and a 2-vector, as ``e_x v_x + e_y v_y`` (a BLAS
    product sums in the order its CPU-specific kernel takes)."""
    return e[:, 0] * v[0] + e[:, 1] * v[1]


def _two_thirds_power(x) -> np.ndarray:
    """``x^(2/3)`` elementwise, ``x >= 0``."""
    x = np.asarray(x, dtype=float)
    return detmath.cbrt_array(x * x)


def _ball_radius(psi, inner_xy, outer_xy, p: StaticProblem, races: _Races) -> float:
    """The radius at which the ball on the line ``psi`` balances its contacts (``races``:
    ``_races(p)``, made once for all the balls)."""
    ey, ex = detmath.sin_cos(float(psi))
    push = p.centrifugal_n + float(p.ball_weight_n[0] * ex + p.ball_weight_n[1] * ey)
    ix, iy, ox, oy = (float(v) for v in (*inner_xy, *outer_xy))

    def balance(r):
        return _ball_balance(r, ex, ey, ix, iy, ox, oy, push, races)

    r_mid = 0.5 * (p.inner_race_radius_m + p.outer_race_radius_m)
    span = (p.outer_race_radius_m - p.inner_race_radius_m - 2 * p.ball_radius_m) + 2e-4
    span += _norm(*inner_xy) + _norm(*outer_xy)
    for _ in range(8):  # widen the bracket under extreme loads
        lo, hi = r_mid - span, r_mid + span
        f_lo, f_hi = balance(lo), balance(hi)
        if f_lo <= 0 <= f_hi:
            break
        span *= 2
    else:
        raise StaticSolutionError("no static position of a ball balances its contacts")
    if f_lo == 0.0 and f_hi == 0.0:
        return r_mid
    return brentq(balance, lo, hi, xtol=1e-15, rtol=1e-14)


def _balls(inner_xy, outer_xy, p: StaticProblem) -> np.ndarray:
    races = _races(p)
    return np.array(
        [
            _ball_radius(psi, inner_xy, outer_xy, p, races) * e
            for psi, e in zip(p.ball_angles_rad, _directions(p.ball_angles_rad), strict=True)
        ]
    )


def _ring_residual(u_um, p: StaticProblem):
    inner_xy = u_um[:2] * 1e-6
    outer_xy = u_um[2:] * 1e-6
    balls = _balls(inner_xy, outer_xy, p)
    qi, qo, ni, no = _contacts(balls, inner_xy, outer_xy, p)
    f_inner = p.inner_force_n - p.inner_support_n_per_m * inner_xy - (qi[:, None] * ni).sum(0)
    f_outer = p.outer_force_n - p.outer_support_n_per_m * outer_xy + (qo[:, None] * no).sum(0)
    return np.concatenate([f_inner, f_outer])


def _initial_guess_um(p: StaticProblem, take_up: float = 0.5, seat_m: float = 0.0) -> np.ndarray:
    """Outer ring on its housing under the whole load; inner ring displaced by ``take_up``
    of the radial play (plus ``seat_m``) and a Stribeck estimate of the Hertz deflection
    (Q_max ~ 5 F / Z)."""
    total = p.inner_force_n + p.outer_force_n
    k_h = p.outer_support_n_per_m
    outer = np.divide(total, k_h, out=np.zeros(2), where=k_h > 0)
    force = _norm(*p.inner_force_n)
    if force == 0.0:
        return np.concatenate([outer, outer]) * 1e6
    z = len(p.ball_angles_rad)
    k_n = series_constant(p.inner_hertz_n_m15, p.outer_hertz_n_m15)
    play = 0.5 * (p.outer_race_radius_m - p.inner_race_radius_m - 2 * p.ball_radius_m) * 2
    stribeck = 5.0 * force / (z * k_n)  # (Q_max / K_n)^(2/3)
    shift = take_up * play + detmath.cbrt(stribeck * stribeck)
    if seat_m:  # across the play to the nearest ball (it may straddle the load line)
        e = _directions(p.ball_angles_rad)
        toward = e[:, 0] * p.inner_force_n[0] / force + e[:, 1] * p.inner_force_n[1] / force
        shift += (take_up * play + seat_m) * (1.0 / float(toward.max()) - 1.0) + seat_m
    inner = outer + shift * p.inner_force_n / force
    return np.concatenate([inner, outer]) * 1e6


def _joint_residual(u_um, p: StaticProblem, e, push, r_mid):
    """Force balance of both rings and of every ball (N), for ring offsets and ball radii
    ``u_um = [inner xy, outer xy, r_j - r_mid]`` in micrometres."""
    u = np.ascontiguousarray(u_um, dtype=np.float64)
    return _joint_balance(u, np.ascontiguousarray(e), np.ascontiguousarray(push), r_mid, _races(p))


def _joint_solve(p: StaticProblem, u0, e, push, r_mid, scale):
    races, e, push = _races(p), np.ascontiguousarray(e), np.ascontiguousarray(push)
    return least_squares(
        lambda u: _joint_balance(u, e, push, r_mid, races) / scale,
        u0,
        method="lm",
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
        x_scale="jac",
        max_nfev=500,
    )


def solve_static(p: StaticProblem) -> StaticSolution:
    """Ring offsets and ball positions in static equilibrium (residuals ~1e-9 N).

    All of it at once by Levenberg-Marquardt, from the rings' estimate with every ball on
    the outer race under its centrifugal force; should that not converge, all of it at once
    again from every ball in its own balance between the estimated rings; failing that,
    first the rings' balance with each ball's own balance nested inside (robust from any
    start, ~10x slower), then all of it at once from there; and should a light load leave
    the inner ring floating clear of the balls, all of it at once with the inner ring
    started across the whole play.

    Why the second start: from the first, the loaded balls are pressed hundreds of newtons
    into the inner ring's estimate, and the solver's first, gradient-like steps can lift
    the balls opposite the load off both races where their centrifugal force is small
    (0.2 N, a 0.04 um seat, on the CWRU rig at 30 Hz): there their residual no longer
    depends on their radius (a zero Jacobian column) and the solve stops with that force
    unbalanced. From balanced balls only the rings' imbalance is left and the joint solve
    converges (on every config and test problem tried but three light loads, gravity alone
    or 3 N, which need the retries below). It is not the first start because it moves the
    equilibrium in its last bits (~1e-18 m) wherever the first one converges, the paper
    cases included, and with them the chaotic realisation every record and the statistical
    tests tuned on it hold (docs/speed.md)."""
    scale = 1.0 + float(np.abs(p.inner_force_n).sum() + np.abs(p.outer_force_n).sum())
    e = _directions(p.ball_angles_rad)
    push = p.centrifugal_n + _dot(e, p.ball_weight_n)
    r_mid = 0.5 * (p.inner_race_radius_m + p.outer_race_radius_m)
    rings = _initial_guess_um(p)
    seat = _two_thirds_power(np.maximum(push, 1e-3) / p.outer_hertz_n_m15)
    on_outer = p.outer_race_radius_m - p.ball_radius_m + seat + _dot(e, rings[2:] * 1e-6)
    sol = _joint_solve(p, np.concatenate([rings, (on_outer - r_mid) * 1e6]), e, push, r_mid, scale)
    residual = float(np.max(np.abs(_joint_residual(sol.x, p, e, push, r_mid))))
    if residual > 1e-6 * scale:
        try:  # every ball in its own balance between the estimated rings
            xy = _balls(rings[:2] * 1e-6, rings[2:] * 1e-6, p)
            radii = np.sqrt(xy[:, 0] * xy[:, 0] + xy[:, 1] * xy[:, 1])
        except StaticSolutionError:
            radii = None
        if radii is not None:
            u0 = np.concatenate([rings, (radii - r_mid) * 1e6])
            retry = _joint_solve(p, u0, e, push, r_mid, scale)
            retry_residual = float(np.max(np.abs(_joint_residual(retry.x, p, e, push, r_mid))))
            if retry_residual < residual:
                sol, residual = retry, retry_residual
    if residual > 1e-6 * scale:
        rough = least_squares(
            lambda u: _ring_residual(u, p) / scale,
            rings,
            method="lm",
            xtol=1e-6,
            ftol=1e-6,
            gtol=1e-10,
            max_nfev=200,
        )
        xy = _balls(rough.x[:2] * 1e-6, rough.x[2:] * 1e-6, p)
        radii = xy[:, 0] * e[:, 0] + xy[:, 1] * e[:, 1]
        u0 = np.concatenate([rough.x, (radii - r_mid) * 1e6])
        sol = _joint_solve(p, u0, e, push, r_mid, scale)
        residual = float(np.max(np.abs(_joint_residual(sol.x, p, e, push, r_mid))))
    force = np.asarray(p.inner_force_n, dtype=float)
    across = np.array([-force[1], force[0]]) / max(_norm(*force), 1e-300)
    for extra_m, side_m in ((1e-6, 0.0), (3e-6, 0.0), (1e-6, 1e-6), (1e-6, -1e-6)):
        if residual <= 1e-6 * scale:
            break
        # a light load (gravity alone, a few newtons): from half the play the inner ring
        # floats clear of every ball, where the residual does not depend on it; start it
        # across the whole play and the balls' centrifugal seat, and ``extra_m`` further so
        # that the balls beside the nearest one touch it too (a ring resting on a single
        # ball has no stiffness across the load)
        rings = _initial_guess_um(p, take_up=1.0, seat_m=float(seat.max()) + extra_m)
        rings[:2] += across * side_m * 1e6  # or beside the load line, onto two balls
        on_outer = p.outer_race_radius_m - p.ball_radius_m + seat + _dot(e, rings[2:] * 1e-6)
        u0 = np.concatenate([rings, (on_outer - r_mid) * 1e6])
        retry = _joint_solve(p, u0, e, push, r_mid, scale)
        retry_residual = float(np.max(np.abs(_joint_residual(retry.x, p, e, push, r_mid))))
        if retry_residual < residual:
            sol, residual = retry, retry_residual
    inner_xy = sol.x[:2] * 1e-6
    outer_xy = sol.x[2:4] * 1e-6
    balls = (r_mid + sol.x[4:] * 1e-6)[:, None] * e
    qi, qo, _, _ = _contacts(balls, inner_xy, outer_xy, p)
    return StaticSolution(inner_xy, outer_xy, balls, qi, qo, residual)


def radial_load_distribution(
    geometry,
    radial_load_n: float,
    cage_speed_hz: float = 0.0,
    ball_on_load_line: bool = True,
    hertz_method: str = "exact",
) -> StaticSolution:
    """Ball loads of ``geometry`` under a radial load on the inner ring (along -y), with
    the outer ring held fixed, and the centrifugal force of the cage speed.

    The rigid-ring problem of Harris ch. 7: ``Q_psi = K_n (delta_r cos psi - Pd/2)^1.5``
    when ``cage_speed_hz`` is 0.
    """
    from .geometry import bearing_masses
    from .hertz import hertz_constant
    from .layout import Surface

    z = geometry.n_balls
    offset = 0.0 if ball_on_load_line else np.pi / z
    ball_mass = bearing_masses(geometry).ball.mass_kg
    r_orbit = 0.5 * (geometry.inner_race_radius_m + geometry.outer_race_radius_m)
    problem = StaticProblem(
        ball_angles_rad=-0.5 * np.pi + offset + 2 * np.pi * np.arange(z) / z,
        ball_radius_m=geometry.ball_radius_m,
        inner_race_radius_m=geometry.inner_race_radius_m,
        outer_race_radius_m=geometry.outer_race_radius_m,
        inner_hertz_n_m15=hertz_constant(geometry, Surface.INNER_RACE, hertz_method),
        outer_hertz_n_m15=hertz_constant(geometry, Surface.OUTER_RACE, hertz_method),
        centrifugal_n=ball_mass
        * r_orbit
        * (2 * np.pi * cage_speed_hz)
        * (2 * np.pi * cage_speed_hz),
        ball_weight_n=np.zeros(2),
        inner_force_n=np.array([0.0, -radial_load_n]),
        outer_force_n=np.zeros(2),
        inner_support_n_per_m=np.zeros(2),
        outer_support_n_per_m=np.array([1e20, 1e20]),  # fixed outer ring
    )
    return solve_static(problem)
