"""Right-hand side of the planar multibody ball-bearing model (compiled with numba).

State layout (documented here once; ``StateLayout`` gives the indices by name)
-----------------------------------------------------------------------------
Bodies, in this order: ``0`` inner ring, ``1`` outer ring, ``2`` cage, ``3 + j`` ball
``j`` (``j = 0 .. Z-1``). Each body has three planar degrees of freedom ``x, y, phi``
(metres, metres, radians) in the fixed frame whose origin is the nominal bearing centre,
so there are ``n_dof = 3 (Z + 3)`` of them (the paper's eq. (1)). The state vector is
``y = [q, q']``: ``q[3 b + k]`` with ``k = 0, 1, 2`` for x, y, phi of body ``b``, then the
velocities in the same order from index ``n_dof``.

The inner ring's rotation is prescribed (shaft speed plus a constant acceleration for a
ramp): its ``phi''`` is set, not computed. Every other DoF obeys
``m q'' = f_support + f_contact + f_external``, with a Kelvin-Voigt spring-damper to
ground on each DoF (zero stiffness or damping allowed), gravity, a static radial load
and a rotating unbalance on the inner ring.

Contacts
--------
* Ball-race (inner and outer): Hertz point contact ``Q = K delta^1.5`` with
  Hunt-Crossley damping ``Q = K delta^1.5 (1 + chi delta')``, clipped at zero so a
  contact never pulls. Hunt & Crossley (1975), ASME J. Appl. Mech. 42:440.
* Traction: a regularised Coulomb law in the slip *ratio*
  ``s = v_slip / u_entrainment``: ``mu(s) = mu_max s / sqrt(s^2 + s0^2)``. It has the
  shape of an EHL traction curve (linear at small slip, saturating at a few per cent),
  and unlike smoothing over a slip *velocity* it keeps the spin equations' time
  constants near ``m s0 u / (mu N)`` (~1e-5 s here) instead of ~1e-7 s.
* Ball-cage: each pocket is a circle of radial play ``pocket_clearance`` about its
  centre on the pitch circle; contact is Hertzian (sphere on flat) with the same
  damping law. The cage is ball-guided.

Surfaces (hooks for the fault models)
-------------------------------------
Surface ``0`` is the outer race (angle in the outer ring's frame), ``1`` the inner race
(inner ring frame), ``2 + j`` ball ``j`` (ball frame). Each can carry
* a radius deviation ``dr(theta)`` from a periodic table with its slope (cubic Hermite
  interpolation); ``dr > 0`` enlarges the radius of that surface. Its rate enters the
  contact damping.
* local gaps (material removed over an angular window, to a depth);
* stiffness windows (``K`` multiplied by a factor while a contact lies in a window);
* edge elements: small circles attached to a race (they touch balls) or to a ball (they
  touch the races), for the rounded edges of a local defect.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .layout import (  # noqa: F401  (re-exported: the kernel's indices live there)
    CAGE,
    CONTACT_CAGE,
    CONTACT_INNER,
    CONTACT_OUTER,
    FIRST_BALL,
    FIRST_BALL_BODY,
    INNER_RACE,
    INNER_RING,
    N_CONTACT_COLUMNS,
    OUTER_RACE,
    OUTER_RING,
    SLIP_INNER,
    SLIP_OUTER,
    StateLayout,
)

TWO_PI = 2.0 * np.pi


class KernelParams(NamedTuple):
    """Everything the right-hand side needs, by name (SI units)."""

    n_balls: int
    ball_radius_m: float
    pitch_radius_m: float
    inner_race_radius_m: float
    outer_race_radius_m: float
    inner_hertz_n_m15: float
    outer_hertz_n_m15: float
    hunt_crossley_s_m: float  # chi in Q = K d^1.5 (1 + chi d')
    traction_coefficient: float  # mu_max
    traction_slip_ratio: float  # s0, slip ratio at which mu reaches 1/sqrt(2) mu_max
    traction_min_speed_m_s: float  # floor of the entrainment speed in the slip ratio
    pocket_clearance_m: float  # radial play of a ball in its pocket
    pocket_hertz_n_m15: float
    pocket_hunt_crossley_s_m: float
    pocket_cos: np.ndarray  # (Z,) cos(2 pi j / Z)
    pocket_sin: np.ndarray
    pocket_angle_rad: np.ndarray  # (Z,) 2 pi j / Z
    inv_mass: np.ndarray  # (n_dof,) 1/m or 1/J; 0 for the prescribed inner-ring rotation
    mass: np.ndarray  # (n_dof,) m or J
    support_stiffness: np.ndarray  # (n_dof,) N/m or N m/rad, to ground
    support_damping: np.ndarray  # (n_dof,) N s/m or N m s/rad
    gravity_x_m_s2: float
    gravity_y_m_s2: float
    load_x_n: float  # static radial load on the inner ring
    load_y_n: float
    unbalance_n: float  # rotating force on the inner ring, turning with its phi
    unbalance_phase_rad: float
    shaft_accel_rad_s2: float  # prescribed inner ring angular acceleration
    # surfaces: profile tables (n_surfaces, n_table), 0 rows when none
    profile_on: np.ndarray  # (n_surfaces,) 1 where a deviation table applies
    profile_value_m: np.ndarray  # (n_surfaces, n_table)
    profile_slope_m_rad: np.ndarray  # (n_surfaces, n_table) d(dr)/d(theta)
    profile_points_per_rad: float  # n_table / (2 pi)
    profile_step_rad: float  # 2 pi / n_table
    # local gaps: one row each
    gap_surface: np.ndarray  # (n_gaps,) int
    gap_center_rad: np.ndarray
    gap_half_width_rad: np.ndarray
    gap_depth_m: np.ndarray
    # stiffness windows
    window_surface: np.ndarray  # (n_windows,) int: 0 outer race, 1 inner race
    window_center_rad: np.ndarray
    window_half_width_rad: np.ndarray
    window_factor: np.ndarray
    # edge elements
    edge_body: np.ndarray  # (n_edges,) int body index: 0 inner ring, 1 outer ring, 3+j ball
    edge_angle_rad: np.ndarray  # angle of the element centre in its body's frame
    edge_center_radius_m: np.ndarray  # distance of the element centre from the body centre
    edge_radius_m: np.ndarray
    edge_hertz_n_m15: np.ndarray  # K against the outer race (race elements: against a ball)
    edge_hertz_inner_n_m15: np.ndarray  # ball elements: K against the inner race
    edge_gap: np.ndarray  # (n_edges,) gap row whose window gates the element; -1: always on
    surface_active: np.ndarray  # (n_surfaces,) 1 where a profile or a gap applies
    edge_cos: np.ndarray  # cos / sin of edge_angle_rad
    edge_sin: np.ndarray
    outer_angles: bool  # the outer contacts need their angles (a profile, gap or window)
    inner_angles: bool  # the same for the inner contacts


@njit(cache=True, inline="always", error_model="numpy")
def _wrap(angle):
    """Angle in [0, 2 pi)."""
    return angle - TWO_PI * np.floor(angle * (1.0 / TWO_PI))


@njit(cache=True, inline="always", error_model="numpy")
def _angle_from(ux, uy, nx, ny):
    """Angle from unit vector u to unit vector n. Balls stay within ~0.01 rad of their
    pocket direction; there atan(x) = x - x^3/3 + x^5/5 - x^7/7 errs by < x^9/9 (1e-19 at
    0.01, 2e-13 at the 0.05 cut-off), and it replaces an arctan2 per contact. Larger
    offsets fall back to arctan2."""
    cross = ux * ny - uy * nx
    dot = ux * nx + uy * ny
    if dot > 0.0 and abs(cross) < 0.05 * dot:
        x = cross / dot
        x2 = x * x
        return x * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.2 - x2 * (1.0 / 7.0))))
    return np.arctan2(cross, dot)


@njit(cache=True, inline="always", error_model="numpy")
def _in_window(theta, center, half_width):
    d = theta - center + np.pi
    d = d - TWO_PI * np.floor(d * (1.0 / TWO_PI)) - np.pi
    return -half_width <= d <= half_width


@njit(cache=True, inline="always", error_model="numpy")
def surface_deviation(p, surface, theta):
    """Radius deviation (m) and its slope (m/rad) of ``surface`` at body-frame ``theta``.

    Cubic Hermite interpolation in the periodic table, plus the depth of any gap there
    (a gap removes material: the outer race's radius grows, the others' shrink).
    """
    dev = 0.0
    slope = 0.0
    if p.profile_on[surface] != 0:
        n = p.profile_value_m.shape[1]
        u = _wrap(theta) * p.profile_points_per_rad
        i = int(u)
        if i >= n:
            i = n - 1
        f = u - i
        i1 = i + 1 if i + 1 < n else 0
        step = p.profile_step_rad
        v0 = p.profile_value_m[surface, i]
        v1 = p.profile_value_m[surface, i1]
        s0 = p.profile_slope_m_rad[surface, i] * step
        s1 = p.profile_slope_m_rad[surface, i1] * step
        # cubic Hermite in Horner form: v0 + f (s0 + f (c2 + f c3))
        c2 = 3.0 * (v1 - v0) - 2.0 * s0 - s1
        c3 = 2.0 * (v0 - v1) + s0 + s1
        dev = v0 + f * (s0 + f * (c2 + f * c3))
        slope = (s0 + f * (2.0 * c2 + 3.0 * f * c3)) * p.profile_points_per_rad
    for g in range(p.gap_surface.shape[0]):
        if p.gap_surface[g] == surface and _in_window(
            theta, p.gap_center_rad[g], p.gap_half_width_rad[g]
        ):
            dev += p.gap_depth_m[g] if surface == OUTER_RACE else -p.gap_depth_m[g]
    return dev, slope


@njit(cache=True, inline="always", error_model="numpy")
def _stiffness_factor(p, surface, theta):
    factor = 1.0
    for w in range(p.window_surface.shape[0]):
        if p.window_surface[w] == surface and _in_window(
            theta, p.window_center_rad[w], p.window_half_width_rad[w]
        ):
            factor *= p.window_factor[w]
    return factor


@njit(cache=True, inline="always", error_model="numpy")
def _normal_force(k_hertz, delta, delta_rate, chi):
    """Hertz with Hunt-Crossley damping, never pulling."""
    f = k_hertz * delta * np.sqrt(delta) * (1.0 + chi * delta_rate)
    return f if f > 0.0 else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _traction(p, slip, u_sum, normal):
    """Tangential force on the ball (along +t) opposing the slip, and the slip ratio."""
    ue = 0.5 * abs(u_sum)
    if ue < p.traction_min_speed_m_s:
        ue = p.traction_min_speed_m_s
    s = slip / ue
    s0 = p.traction_slip_ratio
    return -p.traction_coefficient * normal * s / np.sqrt(s * s + s0 * s0), s


@njit(cache=True, error_model="numpy")
def rhs(t, y, p, dydt, contact_out, outer_only=False):
    """Fill ``dydt`` with the time derivative of state ``y``; ``contact_out[j]`` with the
    inner, outer and pocket normal forces of ball ``j`` (N) and its two slip ratios.

    ``outer_only`` computes only the forces on the outer ring (its supports, the outer
    contacts and the edge elements touching the outer race): its accelerations are then
    exact and every other entry of ``dydt`` is incomplete. The integrator uses it at the
    recording instants when only outer-ring accelerations are recorded."""
    z = p.n_balls
    nd = 3 * (z + 3)
    rb = p.ball_radius_m
    chi = p.hunt_crossley_s_m
    acc = dydt[nd:]
    for k in range(nd):
        dydt[k] = y[nd + k]
        acc[k] = 0.0
    # supports act on the rings and the cage (the balls have none: they ride on contacts)
    for k in range(9):
        acc[k] = -p.support_stiffness[k] * y[k] - p.support_damping[k] * y[nd + k]
    for b in range(3):
        acc[3 * b] += p.mass[3 * b] * p.gravity_x_m_s2
        acc[3 * b + 1] += p.mass[3 * b + 1] * p.gravity_y_m_s2
    ball_weight_x = p.mass[9] * p.gravity_x_m_s2
    ball_weight_y = p.mass[9] * p.gravity_y_m_s2

    ix, iy, iphi = y[0], y[1], y[2]
    ivx, ivy, iw = y[nd], y[nd + 1], y[nd + 2]
    ox, oy, ophi = y[3], y[4], y[5]
    ovx, ovy, ow = y[nd + 3], y[nd + 4], y[nd + 5]
    cx, cy, cphi = y[6], y[7], y[8]
    cvx, cvy, cw = y[nd + 6], y[nd + 7], y[nd + 8]

    acc[0] += p.load_x_n
    acc[1] += p.load_y_n
    if p.unbalance_n != 0.0:
        un_angle = iphi + p.unbalance_phase_rad
        acc[0] += p.unbalance_n * np.cos(un_angle)
        acc[1] += p.unbalance_n * np.sin(un_angle)

    cos_c = np.cos(cphi)
    sin_c = np.sin(cphi)
    ri = p.inner_race_radius_m
    ro = p.outer_race_radius_m
    rm = p.pitch_radius_m
    n_edges = p.edge_body.shape[0]
    cos_o = 1.0
    sin_o = 0.0
    cos_i = 1.0
    sin_i = 0.0
    if n_edges > 0:
        cos_o = np.cos(ophi)
        sin_o = np.sin(ophi)
        cos_i = np.cos(iphi)
        sin_i = np.sin(iphi)
    reach_inner_sq = (ri + rb) * (ri + rb)

    for j in range(z):
        bb = 3 * (3 + j)
        bx, by, bphi = y[bb], y[bb + 1], y[bb + 2]
        bvx, bvy, bw = y[nd + bb], y[nd + bb + 1], y[nd + bb + 2]
        fbx = ball_weight_x
        fby = ball_weight_y
        tb = 0.0
        # pocket direction: also the reference for the contact angles (no arctan2)
        pc = cos_c * p.pocket_cos[j] - sin_c * p.pocket_sin[j]
        ps = sin_c * p.pocket_cos[j] + cos_c * p.pocket_sin[j]
        pocket_angle = cphi + p.pocket_angle_rad[j]
        ang_o = 0.0
        ang_i = 0.0

        # --- outer race: n points from the outer ring centre to the ball -------------
        dx = bx - ox
        dy = by - oy
        d = np.sqrt(dx * dx + dy * dy)
        inv_d = 1.0 / d
        nx = dx * inv_d
        ny = dy * inv_d
        tx = -ny
        ty = nx
        rvx = bvx - ovx
        rvy = bvy - ovy
        vt = rvx * tx + rvy * ty
        delta = d + rb - ro
        delta_rate = rvx * nx + rvy * ny
        k_o = p.outer_hertz_n_m15
        if p.outer_angles:
            ang_o = pocket_angle + _angle_from(pc, ps, nx, ny)
            if p.surface_active[OUTER_RACE] != 0:
                dev, slope = surface_deviation(p, OUTER_RACE, ang_o - ophi)
                delta -= dev
                delta_rate -= slope * (vt * inv_d - ow)
            if p.surface_active[FIRST_BALL + j] != 0:
                devb, slopeb = surface_deviation(p, FIRST_BALL + j, ang_o - bphi)
                delta += devb
                delta_rate += slopeb * (vt * inv_d - bw)
            k_o *= _stiffness_factor(p, OUTER_RACE, ang_o - ophi)
        q_o = 0.0
        s_o = 0.0
        if delta > 0.0:
            q_o = _normal_force(k_o, delta, delta_rate, chi)
            u_ball = rb * bw
            u_race = ro * ow - vt
            ft, s_o = _traction(p, u_ball - u_race, u_ball + u_race, q_o)
            fx = -q_o * nx + ft * tx
            fy = -q_o * ny + ft * ty
            fbx += fx
            fby += fy
            tb += rb * ft
            acc[3] -= fx
            acc[4] -= fy
            acc[5] -= ro * ft

        # --- inner race: n points from the inner ring centre to the ball -------------
        dx = bx - ix
        dy = by - iy
        q_i = 0.0
        s_i = 0.0
        # skip the square root for balls clear of the inner race (no deviation tables)
        if not outer_only and (p.inner_angles or dx * dx + dy * dy < reach_inner_sq):
            d = np.sqrt(dx * dx + dy * dy)
            inv_d = 1.0 / d
            nx = dx * inv_d
            ny = dy * inv_d
            tx = -ny
            ty = nx
            rvx = bvx - ivx
            rvy = bvy - ivy
            vt = rvx * tx + rvy * ty
            delta = ri + rb - d
            delta_rate = -(rvx * nx + rvy * ny)
            k_i = p.inner_hertz_n_m15
            if p.inner_angles:
                ang_i = pocket_angle + _angle_from(pc, ps, nx, ny)
                if p.surface_active[INNER_RACE] != 0:
                    dev, slope = surface_deviation(p, INNER_RACE, ang_i - iphi)
                    delta += dev
                    delta_rate += slope * (vt * inv_d - iw)
                if p.surface_active[FIRST_BALL + j] != 0:
                    devb, slopeb = surface_deviation(p, FIRST_BALL + j, ang_i + np.pi - bphi)
                    delta += devb
                    delta_rate += slopeb * (vt * inv_d - bw)
                k_i *= _stiffness_factor(p, INNER_RACE, ang_i - iphi)
            if delta > 0.0:
                q_i = _normal_force(k_i, delta, delta_rate, chi)
                u_ball = -rb * bw
                u_race = ri * iw - vt
                ft, s_i = _traction(p, u_ball - u_race, u_ball + u_race, q_i)
                fx = q_i * nx + ft * tx
                fy = q_i * ny + ft * ty
                fbx += fx
                fby += fy
                tb -= rb * ft
                acc[0] -= fx
                acc[1] -= fy
                acc[2] -= ri * ft  # reaction torque; the ring's rotation is prescribed

        # --- cage pocket ---------------------------------------------------------------
        px = cx + rm * pc
        py = cy + rm * ps
        ex = bx - px
        ey = by - py
        e2 = ex * ex + ey * ey
        q_c = 0.0
        if not outer_only and e2 > p.pocket_clearance_m * p.pocket_clearance_m:
            e = np.sqrt(e2)
            delta = e - p.pocket_clearance_m
            nx = ex / e
            ny = ey / e
            pvx = cvx - cw * rm * ps
            pvy = cvy + cw * rm * pc
            delta_rate = (bvx - pvx) * nx + (bvy - pvy) * ny
            q_c = _normal_force(p.pocket_hertz_n_m15, delta, delta_rate, p.pocket_hunt_crossley_s_m)
            fbx -= q_c * nx
            fby -= q_c * ny
            acc[6] += q_c * nx
            acc[7] += q_c * ny
            acc[8] += rm * (pc * q_c * ny - ps * q_c * nx)

        # --- edge elements of local defects ---------------------------------------------
        for m in range(n_edges):
            body = p.edge_body[m]
            gap = p.edge_gap[m]
            if body == OUTER_RING or (body == INNER_RING and not outer_only):
                # an edge element only acts while the ball is over its gap, where the race
                # surface is cut away (otherwise the contact would count twice)
                if gap >= 0:
                    theta = ang_o - ophi if body == OUTER_RING else ang_i - iphi
                    if not _in_window(theta, p.gap_center_rad[gap], p.gap_half_width_rad[gap]):
                        continue
                rx0, ry0 = (ox, oy) if body == OUTER_RING else (ix, iy)
                cphi, sphi = (cos_o, sin_o) if body == OUTER_RING else (cos_i, sin_i)
                rc = p.edge_center_radius_m[m]
                exm = rx0 + rc * (p.edge_cos[m] * cphi - p.edge_sin[m] * sphi)
                eym = ry0 + rc * (p.edge_sin[m] * cphi + p.edge_cos[m] * sphi)
                gx = bx - exm
                gy = by - eym
                reach = rb + p.edge_radius_m[m]
                g2 = gx * gx + gy * gy
                if g2 < reach * reach:
                    g = np.sqrt(g2)
                    delta = reach - g
                    nx = gx / g
                    ny = gy / g
                    w0 = ow if body == OUTER_RING else iw
                    vx0 = (ovx if body == OUTER_RING else ivx) - w0 * (eym - ry0)
                    vy0 = (ovy if body == OUTER_RING else ivy) + w0 * (exm - rx0)
                    delta_rate = -((bvx - vx0) * nx + (bvy - vy0) * ny)
                    q_e = _normal_force(p.edge_hertz_n_m15[m], delta, delta_rate, chi)
                    fbx += q_e * nx
                    fby += q_e * ny
                    base = 3 * body
                    acc[base] -= q_e * nx
                    acc[base + 1] -= q_e * ny
                    acc[base + 2] -= (exm - rx0) * (-q_e * ny) - (eym - ry0) * (-q_e * nx)
            elif body == FIRST_BALL_BODY + j:
                # element on this ball: it touches the outer and the inner race
                a = p.edge_angle_rad[m] + bphi
                exm = bx + p.edge_center_radius_m[m] * np.cos(a)
                eym = by + p.edge_center_radius_m[m] * np.sin(a)
                lever_x = exm - bx
                lever_y = eym - by
                evx = bvx - bw * lever_y
                evy = bvy + bw * lever_x
                for race in range(1 if outer_only else 2):
                    if gap >= 0:
                        theta = ang_o - bphi if race == 0 else ang_i + np.pi - bphi
                        if not _in_window(theta, p.gap_center_rad[gap], p.gap_half_width_rad[gap]):
                            continue
                    rx0, ry0 = (ox, oy) if race == 0 else (ix, iy)
                    vx0, vy0 = (ovx, ovy) if race == 0 else (ivx, ivy)
                    gx = exm - rx0
                    gy = eym - ry0
                    g = np.sqrt(gx * gx + gy * gy)
                    nx = gx / g
                    ny = gy / g
                    if race == 0:
                        delta = g + p.edge_radius_m[m] - ro
                        sign = -1.0  # the outer race pushes the element inwards
                    else:
                        delta = ri + p.edge_radius_m[m] - g
                        sign = 1.0
                    if delta > 0.0:
                        delta_rate = -sign * ((evx - vx0) * nx + (evy - vy0) * ny)
                        k_e = p.edge_hertz_n_m15[m] if race == 0 else p.edge_hertz_inner_n_m15[m]
                        q_e = _normal_force(k_e, delta, delta_rate, chi)
                        fx = sign * q_e * nx
                        fy = sign * q_e * ny
                        fbx += fx
                        fby += fy
                        tb += lever_x * fy - lever_y * fx
                        base = 3 * (OUTER_RING if race == 0 else INNER_RING)
                        acc[base] -= fx
                        acc[base + 1] -= fy

        acc[bb] += fbx
        acc[bb + 1] += fby
        acc[bb + 2] += tb
        contact_out[j, CONTACT_INNER] = q_i
        contact_out[j, CONTACT_OUTER] = q_o
        contact_out[j, CONTACT_CAGE] = q_c
        contact_out[j, SLIP_INNER] = s_i
        contact_out[j, SLIP_OUTER] = s_o

    for k in range(nd):
        acc[k] *= p.inv_mass[k]
    acc[2] = p.shaft_accel_rad_s2  # prescribed shaft rotation
