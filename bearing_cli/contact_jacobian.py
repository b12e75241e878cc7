"""Approximate Jacobian of the bearing model for linearly implicit integration.

The stiffness that pins an explicit step sits in a few force laws (each ball's radial
modes between its two races under load are 25-80 kHz; a traction law in slip ratio has
time constants near 10 us at low speed). This module linearises just those laws about a
state, as structural matrices ``K = -dF/dq`` and ``C = -dF/dq'``:

* ball-race normal contacts (Hertz with Hunt-Crossley damping,
  ``Q = K_H delta^1.5 (1 + chi delta')``): ``dQ/d delta = 1.5 Q / delta`` and
  ``dQ/d delta' = K_H chi delta^1.5`` along the contact normal, coupling the ball's centre
  with its ring's centre;
* ball-pocket contacts, the same law, coupling the ball's centre with the cage's centre
  and rotation (the pocket centre moves with the cage angle);
* race traction as a damper in the slip direction: ``F_t = T(s)``, ``s = v_slip / u_e``,
  ``dF_t / dv_slip = -mu Q s0^2 / (u_e (s^2 + s0^2)^1.5)``; the slip velocity is linear
  in the ball's centre velocity and spin and the ring's velocity and spin, and the
  traction acts along the same generalised direction, so it adds a symmetric rank-one
  damping term per contact;
* the spring-dampers of the rings, the cage and the housing.

Every contact term is rank one, ``k w w^T`` with ``w`` the generalised direction of the
contact on (ball, ring or cage), so the matrices have the arrow structure of the model:
each ball couples only to the "hub" bodies (the rings, the cage, the housing), never to
another ball. They are stored that way (``ArrowMatrix``): per-ball 3x3 blocks, per-ball
ball-hub couplings and the hub block.

The pocket normal turns as the ball moves across its pocket (geometric stiffness
``Q / e`` along the tangent, a few per cent of the normal stiffness when ``e`` is about the
pocket play), and that term is kept. Left out (a W-method needs only an approximation;
Hairer & Wanner, *Solving ODEs II*, sec. IV.7): the same term of the race contacts
(``Q / d`` with ``d`` about the race radius: 1e-4 of the normal stiffness), the pocket
damping's dependence on the cage angle (the pocket's velocity turns with it; not
symmetric), the traction's dependence on the normal force and on the entrainment speed,
surface slopes and edge elements of faults, the unbalance, and everything acting through
the prescribed inner-ring rotation. They stay explicit: what is left has frequencies
below 1/20 of the ball modes' (tests/test_rosenbrock.py).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from . import jit_cache
from .kernel.reference import deref
from .layout import (
    BALL_SPIN,
    BALL_VX,
    BALL_VY,
    BALL_X,
    BALL_Y,
    CAGE_PHI,
    CAGE_X,
    CAGE_Y,
    CONTACT_CAGE,
    FIRST_BALL_BODY,
    FIRST_BALL_DOF,
    INNER_RING,
    INNER_ROWS,
    INNER_X,
    INNER_Y,
    N_BODY_DOF,
    OUTER_PHI,
    OUTER_RING,
    OUTER_ROWS,
    OUTER_X,
    OUTER_Y,
    PHI,
    POCKET_COS,
    POCKET_SIN,
    RACE_DEV,
    RACE_FACTOR,
    RACE_FORCE,
    RACE_PIT_SUPPORT,
    RACE_SLIP,
    StateLayout,
    X,
    Y,
)

jit_cache.install()

# Hub degrees of freedom (columns of ``ArrowMatrix.ball_hub``): the inner ring's centre
# (its rotation is prescribed), the outer ring, the cage, then the housing if any.
HUB_INNER = 0  # x, y
HUB_OUTER = 2  # x, y, phi
HUB_CAGE = 5  # x, y, phi
HUB_HOUSING = 8  # x, y, phi
N_HUB = 8
NO_HUB = -1  # a ring rotation that is not a hub DoF (the prescribed inner ring)
# their indices in q, in hub order (the housing's follow from the layout)
HUB_Q = (INNER_X, INNER_Y, OUTER_X, OUTER_Y, OUTER_PHI, CAGE_X, CAGE_Y, CAGE_PHI)


class ArrowMatrix(NamedTuple):
    """A symmetric matrix over the model's DoFs (without the prescribed inner-ring
    rotation) in arrow form: ``ball[j]`` the 3x3 block of ball ``j`` (x, y, phi),
    ``ball_hub[j]`` its coupling to the hub DoFs, ``hub`` the hub block."""

    ball: np.ndarray  # (Z, 3, 3)
    ball_hub: np.ndarray  # (Z, 3, n_hub)
    hub: np.ndarray  # (n_hub, n_hub)


class Jacobian(NamedTuple):
    """Linearised forces: stiffness ``K = -dF/dq`` and damping ``C = -dF/dq'``."""

    stiffness: ArrowMatrix
    damping: ArrowMatrix


def n_hub(layout: StateLayout) -> int:
    return N_HUB + (N_BODY_DOF if layout.housing else 0)


def hub_dofs(layout: StateLayout) -> np.ndarray:
    """Indices in ``q`` of the hub DoFs, in hub order."""
    dofs = list(HUB_Q)
    if layout.housing:
        h0 = layout.pos(layout.housing_body, X)
        dofs += [h0 + k for k in range(N_BODY_DOF)]
    return np.array(dofs, dtype=np.int64)


def new_arrow(layout: StateLayout) -> ArrowMatrix:
    z, nh = layout.n_balls, n_hub(layout)
    return ArrowMatrix(
        np.zeros((z, N_BODY_DOF, N_BODY_DOF)), np.zeros((z, N_BODY_DOF, nh)), np.zeros((nh, nh))
    )


def new_jacobian(layout: StateLayout) -> Jacobian:
    return Jacobian(new_arrow(layout), new_arrow(layout))


def dense(a: ArrowMatrix, layout: StateLayout) -> np.ndarray:
    """The full ``(n_dof, n_dof)`` matrix (zero row and column for the prescribed inner
    ring rotation), for tests and inspection."""
    out = np.zeros((layout.n_dof, layout.n_dof))
    hub = hub_dofs(layout)
    out[np.ix_(hub, hub)] = a.hub
    for j in range(layout.n_balls):
        ball = np.array([layout.pos(FIRST_BALL_BODY + j, k) for k in range(N_BODY_DOF)])
        out[np.ix_(ball, ball)] = a.ball[j]
        out[np.ix_(ball, hub)] = a.ball_hub[j]
        out[np.ix_(hub, ball)] = a.ball_hub[j].T
    return out


@njit(cache=True, inline="always", _nrt=False)
def _add_contact(a, j, b0, b1, b2, h0, h1, h2, w0, w1, w2, coef):
    """``a += coef w w^T`` for a contact of ball ``j`` (direction ``b0, b1, b2`` on its
    x, y, phi) with a hub body (direction ``w0, w1, w2`` on hub DoFs ``h0, h1, h2``;
    ``h2 = NO_HUB`` drops the third)."""
    ball, ball_hub, hub = a.ball, a.ball_hub, a.hub
    bw = (b0, b1, b2)
    hw = (w0, w1, w2 if h2 != NO_HUB else 0.0)
    hi = (h0, h1, h2 if h2 != NO_HUB else h1)
    for r in range(3):
        for c in range(3):
            ball[j, r, c] += coef * bw[r] * bw[c]
            ball_hub[j, r, hi[c]] += coef * bw[r] * hw[c]
            hub[hi[r], hi[c]] += coef * hw[r] * hw[c]


@njit(cache=True, inline="always", _nrt=False)
def _add_ball(ball, j, b0, b1, b2, coef):
    """``ball[j] += coef b b^T``: the ball's own block of a contact term."""
    bw = (b0, b1, b2)
    for r in range(3):
        for c in range(3):
            ball[j, r, c] += coef * bw[r] * bw[c]


@njit(cache=True, inline="always", _nrt=False)
def _clear(a):
    a.ball[:] = 0.0
    a.ball_hub[:] = 0.0
    a.hub[:] = 0.0


@njit(cache=True, inline="always", _nrt=False)
def _race(p, y, work, jac, nd, inner, ball_only):
    """Normal and traction terms of every ball's contact with one race (``ball_only``:
    the damping terms of the balls' own blocks only)."""
    ring = N_BODY_DOF * (INNER_RING if inner else OUTER_RING)  # its x in q
    rows = INNER_ROWS if inner else OUTER_ROWS
    hub = HUB_INNER if inner else HUB_OUTER
    hub_phi = NO_HUB if inner else HUB_OUTER + 2
    sign = -1.0 if inner else 1.0
    r_race = p.races.inner_race_radius_m if inner else p.races.outer_race_radius_m
    k_hertz = p.races.inner_hertz_n_m15 if inner else p.races.outer_hertz_n_m15
    rb = p.races.ball_radius_m
    chi = p.races.hunt_crossley_s_m
    s0 = p.races.traction_slip_ratio
    rx, ry = y[ring + X], y[ring + Y]
    rvx, rvy, rw = y[nd + ring + X], y[nd + ring + Y], y[nd + ring + PHI]
    for j in range(p.bodies.n_balls):
        q = work[rows + RACE_FORCE, j]
        if q <= 0.0:
            continue
        dx = work[BALL_X, j] - rx
        dy = work[BALL_Y, j] - ry
        d = np.sqrt(dx * dx + dy * dy)
        nx = dx / d
        ny = dy / d
        delta = sign * (d - r_race) + rb + work[rows + RACE_DEV, j]
        if delta <= 0.0:
            continue
        k_n = 1.5 * q / delta
        k_contact = k_hertz * work[rows + RACE_FACTOR, j] * work[rows + RACE_PIT_SUPPORT, j]
        c_n = k_contact * chi * delta * np.sqrt(delta)
        if ball_only:
            _add_ball(jac.damping.ball, j, nx, ny, 0.0, c_n)
        else:
            _add_contact(jac.stiffness, j, nx, ny, 0.0, hub, hub + 1, hub_phi, -nx, -ny, 0.0, k_n)
            _add_contact(jac.damping, j, nx, ny, 0.0, hub, hub + 1, hub_phi, -nx, -ny, 0.0, c_n)
        # traction: slip velocity a . q' with a = (t, sign rb | -t, -r_race), t = (-ny, nx)
        vt = nx * (work[BALL_VY, j] - rvy) - ny * (work[BALL_VX, j] - rvx)
        u_ball = sign * rb * work[BALL_SPIN, j]
        u_race = r_race * rw - vt
        ue = max(0.5 * abs(u_ball + u_race), p.races.traction_min_speed_m_s)
        s = work[rows + RACE_SLIP, j]
        s_sq = s * s + s0 * s0  # (s^2 + s0^2)^1.5 as s_sq sqrt(s_sq): no libm pow
        c_t = p.races.traction_coefficient * q * s0 * s0 / (ue * (s_sq * np.sqrt(s_sq)))
        if ball_only:
            _add_ball(jac.damping.ball, j, -ny, nx, sign * rb, c_t)
        else:
            _add_contact(
                jac.damping, j, -ny, nx, sign * rb, hub, hub + 1, hub_phi, ny, -nx, -r_race, c_t
            )


@njit(cache=True, inline="always", _nrt=False)
def _pockets(p, y, work, jac, ball_only):
    """Normal terms of the ball-pocket contacts (the pocket centre moves with the cage's
    centre and angle; ``ball_only``: the damping of the balls' own blocks only)."""
    rm = p.pockets.pitch_radius_m
    cx, cy = y[CAGE_X], y[CAGE_Y]
    for j in range(p.bodies.n_balls):
        q = work[CONTACT_CAGE, j]
        if q <= 0.0:
            continue
        pc = work[POCKET_COS, j]
        ps = work[POCKET_SIN, j]
        ex = work[BALL_X, j] - (cx + rm * pc)
        ey = work[BALL_Y, j] - (cy + rm * ps)
        e = np.sqrt(ex * ex + ey * ey)
        nx = ex / e
        ny = ey / e
        delta = e - p.pockets.clearance_m
        if delta <= 0.0:
            continue
        k_n = 1.5 * q / delta
        c_n = p.pockets.hertz_n_m15 * p.pockets.hunt_crossley_s_m * delta * np.sqrt(delta)
        if ball_only:
            _add_ball(jac.damping.ball, j, nx, ny, 0.0, c_n)
            continue
        arm = -rm * (pc * ny - ps * nx)
        h = HUB_CAGE
        _add_contact(jac.stiffness, j, nx, ny, 0.0, h, h + 1, h + 2, -nx, -ny, arm, k_n)
        _add_contact(jac.damping, j, nx, ny, 0.0, h, h + 1, h + 2, -nx, -ny, arm, c_n)
        # the normal turns as the ball moves across its pocket: Q / e along t = (-ny, nx)
        # (a few per cent of the normal stiffness with e ~ the pocket play)
        arm_t = -rm * (pc * nx + ps * ny)
        _add_contact(jac.stiffness, j, -ny, nx, 0.0, h, h + 1, h + 2, ny, -nx, arm_t, q / e)


@njit(cache=True, inline="always", _nrt=False)
def _supports(p, jac, z):
    """Spring-dampers of the rings and the cage to ground, or of the outer ring to the
    housing and of the housing to ground."""
    k, c = jac.stiffness.hub, jac.damping.hub
    for h in range(N_HUB):
        k[h, h] += p.bodies.support_stiffness[HUB_Q[h]]
        c[h, h] += p.bodies.support_damping[HUB_Q[h]]
    if p.bodies.housing:
        h0 = FIRST_BALL_DOF + N_BODY_DOF * z  # layout.housing_dof
        for m in range(N_BODY_DOF):
            o, h = HUB_OUTER + m, HUB_HOUSING + m
            ko = p.bodies.support_stiffness[OUTER_X + m]
            co = p.bodies.support_damping[OUTER_X + m]
            k[o, h] -= ko
            k[h, o] -= ko
            k[h, h] += ko + p.bodies.support_stiffness[h0 + m]
            c[o, h] -= co
            c[h, o] -= co
            c[h, h] += co + p.bodies.support_damping[h0 + m]


@njit(cache=True, _nrt=False)
def assemble(y, p, work, jac):
    """Fill ``jac`` (``Jacobian``) at state ``y``. ``work`` must hold the kernel's output
    of ``rhs`` at ``y`` (its contact forces, slip ratios and surface terms). ``p``: the
    ``KernelParams`` or, from compiled code, ``kernel.reference.params_ref`` of them (one
    word passed instead of ~470), as for ``assemble_ball_damping``."""
    p = deref(p)
    z = p.bodies.n_balls
    nd = FIRST_BALL_DOF + N_BODY_DOF * (z + (1 if p.bodies.housing else 0))
    _clear(jac.stiffness)
    _clear(jac.damping)
    _supports(p, jac, z)
    _race(p, y, work, jac, nd, False, False)
    _race(p, y, work, jac, nd, True, False)
    _pockets(p, y, work, jac, False)


@njit(cache=True, _nrt=False)
def assemble_ball_damping(y, p, work, jac):
    """Fill only ``jac.damping.ball`` (each ball's own damping block: traction slopes and
    contact dampers) at state ``y``, as ``assemble`` would; ``work`` as for ``assemble``.
    A third of its cost: what an integrator with only the balls' damping implicit needs.
    ``p``: the ``KernelParams`` or, from compiled code, ``kernel.reference.params_ref`` of
    them (one word passed instead of ~470)."""
    p = deref(p)
    z = p.bodies.n_balls
    nd = FIRST_BALL_DOF + N_BODY_DOF * (z + (1 if p.bodies.housing else 0))
    jac.damping.ball[:] = 0.0
    _race(p, y, work, jac, nd, False, True)
    _race(p, y, work, jac, nd, True, True)
    _pockets(p, y, work, jac, True)
