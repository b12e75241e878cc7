"""Surface terms of the ball-race contacts (compiled): where on each surface a contact
lies, and what the faults put there.

For every ball and race: the contact angle in the fixed frame and its position in the
race's and the ball's profile tables; the radius deviation there and its slopes (cubic
Hermite interpolation of a periodic table), the depth of a local gap the contact lies in,
the factor of a stiffness window, and the offset and radius of a pit it overlaps. Surfaces
are numbered by ``layout.Surface`` (ball ``j`` at ``Surface.BALL + j``); angles of a
surface are measured in its body's frame. The tables and windows are the ``faults`` group
of ``parameters.KernelParams``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import jit_cache
from ..detmath import atan2
from ..layout import (
    BALL_X,
    BALL_Y,
    FIRST_BALL_DOF,
    INNER_RING,
    INNER_ROWS,
    N_BODY_DOF,
    OUTER_RING,
    OUTER_ROWS,
    PHI,
    POCKET_ANGLE,
    POCKET_COS,
    POCKET_SIN,
    RACE_ANGLE,
    RACE_DEV,
    RACE_FACTOR,
    RACE_PIT_OFFSET,
    RACE_PIT_RADIUS,
    RACE_SLOPE_BALL,
    RACE_SLOPE_RACE,
    RACE_U_RACE,
    Surface,
    X,
    Y,
)
from .promises import lane_count
from .reference import deref

# before the @njit(cache=True) below: the cache is keyed on this file and what it imports
jit_cache.install()

TWO_PI = 2.0 * np.pi


@njit(cache=True, inline="always", error_model="numpy")
def wrap(angle):
    """Angle in [0, 2 pi)."""
    return angle - TWO_PI * np.floor(angle * (1.0 / TWO_PI))


@njit(cache=True, inline="always", error_model="numpy")
def angle_from(ux, uy, nx, ny):
    """Angle from direction u to direction n (of any lengths: only their ratio counts,
    u is a unit vector in the kernel's calls). Balls stay within ~0.01 rad of their
    pocket direction; there atan(x) = x - x^3/3 + x^5/5 - x^7/7 errs by < x^9/9 (1e-19 at
    0.01, 2e-13 at the 0.05 cut-off), and it replaces an arctan2 per contact. Larger
    offsets fall back to ``detmath.atan2``."""
    cross = ux * ny - uy * nx
    dot = ux * nx + uy * ny
    if dot > 0.0 and abs(cross) < 0.05 * dot:
        x = cross / dot
        x2 = x * x
        return x * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.2 - x2 * (1.0 / 7.0))))
    return atan2(cross, dot)


@njit(cache=True, inline="always", error_model="numpy")
def window_offset(theta, center):
    """``theta - center`` wrapped to [-pi, pi)."""
    d = theta - center + np.pi
    return d - TWO_PI * np.floor(d * (1.0 / TWO_PI)) - np.pi


@njit(cache=True, inline="always", error_model="numpy")
def in_window(theta, center, half_width):
    """Whether angle ``theta`` lies within ``center +- half_width`` (periodically)."""
    return -half_width <= window_offset(theta, center) <= half_width


@njit(cache=True, inline="always", error_model="numpy")
def gap_half_width(gaps, g, theta, race):
    """Half-width (rad) of gap ``g`` while the contact with ``race`` is at surface angle
    ``theta`` (unwrapped): fixed, or its scheduled value at this passage
    (faults/spin_axis.py). The passage count changes half a turn away from the gap's
    centre, so it is constant while the contact crosses the gap; ``k + 1 >= 0`` from the
    start on (the contact advances over the ball)."""
    row = gaps.schedule[g]
    if row < 0:
        return gaps.half_width_rad[g]
    k = int(np.floor((theta - gaps.center_rad[g]) * (1.0 / TWO_PI) + 0.5))
    n = gaps.schedule_half_rad.shape[1] // 2
    inner = 1 if race == Surface.INNER_RACE else 0  # outer, inner passages alternate
    return gaps.schedule_half_rad[row, 2 * ((k + 1) % n) + inner]


@njit(cache=True, inline="always", error_model="numpy")
def table_position(theta, points_per_rad):
    """Position in a periodic profile table of body-frame angle ``theta`` (table points,
    in [0, n))."""
    return wrap(theta) * points_per_rad


@njit(cache=True, inline="always", error_model="numpy")
def hermite(profiles, surface, u):
    """Radius deviation (m) and slope (m/rad) at table position ``u`` of ``surface``:
    the cubic Hermite polynomial of the table interval holding ``u``."""
    i = min(int(u), profiles.coef.shape[1] - 1)
    f = u - i
    c0 = profiles.coef[surface, i, 0]
    c1 = profiles.coef[surface, i, 1]
    c2 = profiles.coef[surface, i, 2]
    c3 = profiles.coef[surface, i, 3]
    dev = c0 + f * (c1 + f * (c2 + f * c3))
    slope = (c1 + f * (2.0 * c2 + 3.0 * f * c3)) * profiles.points_per_rad
    return dev, slope


@njit(cache=True, inline="always", error_model="numpy")
def stiffness_factor(windows, surface, theta):
    """Product of the factors of ``surface``'s stiffness windows holding angle ``theta``."""
    factor = 1.0
    for w in range(windows.surface.shape[0]):
        if windows.surface[w] == surface and in_window(
            theta, windows.center_rad[w], windows.half_width_rad[w]
        ):
            factor *= windows.factor[w]
    return factor


@njit(cache=True, inline="always", error_model="numpy")
def race_surface_terms(ref, y, work, race):
    """Contact angles, surface deviations and stiffness factors of every ball's contact
    with ``race`` (``Surface.OUTER_RACE`` or ``Surface.INNER_RACE``), into its work rows.

    The angles and race-table positions of all lanes come from one branch-free loop
    (vectorised). The table lookups follow in short loops ball by ball (their
    data-dependent indices keep LLVM from vectorising them, but each ball's lookup is
    independent of the others, so the processor overlaps them), one per kind of term and
    only for the kinds the faults have: race profile, ball profiles, gaps, windows. Each
    kind reads its parameters from ``ref`` (``reference.params_ref``) where it runs: read
    at the top, those of the kinds a fault does not have were loaded and kept on the
    stack at every evaluation.

    Returns how many of the balls' contacts lie in a fixed window of a gap on this race
    (a ball over two counts twice): the edge pass needs no window test of its own while
    it is 0 (``contacts._elements_may_act``)."""
    z = deref(ref).bodies.n_balls
    inner = race == Surface.INNER_RACE
    ring = N_BODY_DOF * (INNER_RING if inner else OUTER_RING)
    rows = INNER_ROWS if inner else OUTER_ROWS
    rx, ry, rphi = y[ring + X], y[ring + Y], y[ring + PHI]
    bphi0 = FIRST_BALL_DOF + PHI * z  # ball j's phi at bphi0 + j
    # a larger outer-race radius opens the contact, a larger inner one closes it; the
    # inner contact lies on the ball's far side
    race_sign = 1.0 if inner else -1.0
    ball_side = np.pi if inner else 0.0
    ppr = deref(ref).faults.profiles.points_per_rad
    bx, by = work[BALL_X], work[BALL_Y]
    pocket_cos, pocket_sin, pocket_angle = work[POCKET_COS], work[POCKET_SIN], work[POCKET_ANGLE]
    angle = work[rows + RACE_ANGLE]
    u_race = work[rows + RACE_U_RACE]
    dev = work[rows + RACE_DEV]
    n_far = 0
    for j in range(lane_count(work)):
        # the angle from the pocket direction (the series of angle_from); it needs no
        # unit normal (it is a ratio)
        dx = bx[j] - rx
        dy = by[j] - ry
        cross = pocket_cos[j] * dy - pocket_sin[j] * dx
        dot = pocket_cos[j] * dx + pocket_sin[j] * dy
        x = cross / dot
        x2 = x * x
        ang = pocket_angle[j] + x * (1.0 - x2 * (1.0 / 3.0 - x2 * (0.2 - x2 * (1.0 / 7.0))))
        angle[j] = ang
        u_race[j] = table_position(ang - rphi, ppr)
        dev[j] = 0.0  # the terms below add to it (zeroed here, not by a call of memset)
        n_far += 0 if (dot > 0.0 and abs(cross) < 0.05 * dot) else 1
    if n_far > 0:
        # a ball far from its pocket centre (large pocket play): the exact angles
        for j in range(z):
            ang = pocket_angle[j] + angle_from(pocket_cos[j], pocket_sin[j], bx[j] - rx, by[j] - ry)
            angle[j] = ang
            u_race[j] = table_position(ang - rphi, ppr)
    if deref(ref).faults.profiles.on[race] != 0:
        profiles = deref(ref).faults.profiles
        slope_race = work[rows + RACE_SLOPE_RACE]
        for j in range(z):
            d_race, s_race = hermite(profiles, race, u_race[j])
            dev[j] = race_sign * d_race
            slope_race[j] = s_race
    if deref(ref).faults.ball_profiles:
        profiles = deref(ref).faults.profiles
        slope_ball = work[rows + RACE_SLOPE_BALL]
        for j in range(z):
            ball = Surface.BALL + j
            if profiles.on[ball] != 0:
                u_ball = table_position(angle[j] + ball_side - y[bphi0 + j], ppr)
                d_ball, s_ball = hermite(profiles, ball, u_ball)
                dev[j] += d_ball
                slope_ball[j] = s_ball
    # a round pit under a contact: its offset (rad) and radius, for the contact's law
    # (contacts.pit_support); the radius row is 0 where no pit lies under the contact
    pits_here = deref(ref).faults.pits.on[race] != 0
    if pits_here:
        pit_offset = work[rows + RACE_PIT_OFFSET]
        pit_radius = work[rows + RACE_PIT_RADIUS]
        for j in range(z):
            pit_radius[j] = 0.0
    # gaps remove material: the contact deflection drops by their depth
    gaps = deref(ref).faults.gaps
    n_over = 0
    for g in range(gaps.surface.shape[0]):
        surface = gaps.surface[g]
        centre, depth = gaps.center_rad[g], gaps.depth_m[g]
        if surface == race and gaps.pit_radius_m[g] > 0.0:
            half = gaps.half_width_rad[g]
            for j in range(z):
                d = window_offset(angle[j] - rphi, centre)
                if -half <= d <= half:  # in_window, keeping the offset
                    pit_offset[j] = d
                    pit_radius[j] = gaps.pit_radius_m[g]
        elif surface == race and gaps.schedule[g] < 0:
            # a fixed window on the race: every ball, branch-free (x - 0.0 is x, bit for
            # bit), so that the loop vectorises
            half = gaps.half_width_rad[g]
            for j in range(z):
                over = in_window(angle[j] - rphi, centre, half)
                dev[j] -= depth if over else 0.0
                n_over += 1 if over else 0
        elif surface == race:
            for j in range(z):
                theta = angle[j] - rphi
                if in_window(theta, centre, gap_half_width(gaps, g, theta, race)):
                    dev[j] -= depth
        elif Surface.BALL <= surface < Surface.BALL + z:
            # a ball's gap: only that ball's contact
            j = surface - Surface.BALL
            theta = angle[j] + ball_side - y[bphi0 + j]
            if in_window(theta, centre, gap_half_width(gaps, g, theta, race)):
                dev[j] -= depth
    if deref(ref).faults.windows.surface.shape[0] > 0:
        windows = deref(ref).faults.windows
        factor = work[rows + RACE_FACTOR]
        for j in range(z):
            factor[j] = stiffness_factor(windows, race, angle[j] - rphi)
    return n_over
