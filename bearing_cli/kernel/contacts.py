"""Contact physics of the kernel (compiled): the force laws and one pass per contact type.

* Ball-race (inner and outer): Hertz point contact ``Q = K delta^1.5`` with Hunt-Crossley
  damping ``Q = K delta^1.5 (1 + chi delta')``, clipped at zero so a contact never pulls.
  Hunt & Crossley (1975), ASME J. Appl. Mech. 42:440.
* Traction: a regularised Coulomb law in the slip *ratio* ``s = v_slip / u_entrainment``:
  ``mu(s) = mu_max s / sqrt(s^2 + s0^2)``. It has the shape of an EHL traction curve
  (linear at small slip, saturating at a few per cent), and unlike smoothing over a slip
  *velocity* it keeps the spin equations' time constants near ``m s0 u / (mu N)`` (~1e-5 s
  here) instead of ~1e-7 s.
* Ball-cage: each pocket is a circle of radial play ``clearance_m`` about its centre on
  the pitch circle; contact is Hertzian (sphere on flat) with the same damping law. The
  cage is ball-guided.
* Round pits in a race (local defects of ``shape: pit``): the race contact's Hertz force
  times ``1 - F``, ``F`` the share of its load the pit's area carried, read from a table
  at the contact ellipse's size (``pit.py``).
* Edge elements (local defects): small circles attached to a race (they touch balls) or to
  a ball (they touch both races), Hertzian with the circle's curvature.

The race and pocket passes are branch-free over all the work lanes, so LLVM compiles them
to SIMD code; they write each ball's forces into the ``work`` rows of ``layout``. Each pass
reads its own group of ``parameters.KernelParams``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import jit_cache
from ..detmath import sin_cos
from ..layout import (
    BALL_SPIN,
    BALL_VX,
    BALL_VY,
    BALL_X,
    BALL_Y,
    CAGE_PHI,
    CAGE_X,
    CAGE_Y,
    CONTACT_CAGE,
    EDGE_FX,
    EDGE_FY,
    EDGE_TORQUE,
    FIRST_BALL_BODY,
    FIRST_BALL_DOF,
    INNER_RING,
    INNER_ROWS,
    N_BODY_DOF,
    OUTER_RING,
    OUTER_ROWS,
    PHI,
    POCKET_COS,
    POCKET_FX,
    POCKET_FY,
    POCKET_SIN,
    POCKET_TORQUE,
    RACE_ANGLE,
    RACE_DEV,
    RACE_FACTOR,
    RACE_FORCE,
    RACE_FT,
    RACE_FX,
    RACE_FY,
    RACE_PIT_OFFSET,
    RACE_PIT_RADIUS,
    RACE_PIT_SUPPORT,
    RACE_SLIP,
    RACE_SLOPE_BALL,
    RACE_SLOPE_RACE,
    Surface,
    X,
    Y,
)
from .promises import lane_count, segment
from .reference import deref
from .surface_terms import gap_half_width, in_window

# before the @njit(cache=True) below: the cache is keyed on this file and what it imports
jit_cache.install()


@njit(cache=True, inline="always", error_model="numpy")
def hertz_hunt_crossley(k_hertz, delta, delta_rate, chi):
    """Hertz with Hunt-Crossley damping, never pulling, zero when ``delta <= 0`` (written
    without branches, so loops over the balls vectorise)."""
    d = max(delta, 0.0)
    return max(k_hertz * d * np.sqrt(d) * (1.0 + chi * delta_rate), 0.0)


@njit(cache=True, inline="always", error_model="numpy")
def pit_support(table, a_per_root, b_over_a, delta, s, r):
    """``1 - F``: the share of a race contact's Hertz load left when a round pit of radius
    ``r`` lies with its centre ``s`` (m) from the contact's centre along the race, at the
    approach ``delta`` (the ellipse ``a = A sqrt(delta)``, ``b = (b/a) a``); bilinear in
    ``pit.removed_share_table``. Exactly 1 where ``r = 0``."""
    a = a_per_root * np.sqrt(max(delta, 0.0))
    b = b_over_a * a
    n_s = table.shape[0] - 1
    n_r = table.shape[1] - 1
    fs = min(s / max(r + b, 1e-300), 1.0) * n_s
    i = min(int(fs), n_s - 1)
    fs -= i
    fr = r / max(r + a, 1e-300) * n_r
    k = min(int(fr), n_r - 1)
    fr -= k
    share = (1.0 - fr) * ((1.0 - fs) * table[i, k] + fs * table[i + 1, k]) + fr * (
        (1.0 - fs) * table[i, k + 1] + fs * table[i + 1, k + 1]
    )
    return 1.0 - share


@njit(cache=True, inline="always", error_model="numpy")
def traction(mu_max, s0, min_speed, slip, u_sum, normal):
    """Tangential force on the ball (along +t) opposing the slip, and the slip ratio."""
    ue = max(0.5 * abs(u_sum), min_speed)
    s = slip / ue
    return -mu_max * normal * s / np.sqrt(s * s + s0 * s0), s


@njit(cache=True, inline="always", error_model="numpy")
def race_approach(bx, by, rx, ry, sign, r_race, rb, dev):
    """A ball's offset ``(dx, dy)`` from the ring centre, its distance ``d`` and the
    approach ``delta`` of its contact with the race (``sign`` as in ``race_contacts``,
    ``dev`` the surface terms' change of the deflection)."""
    dx = bx - rx
    dy = by - ry
    d = np.sqrt(dx * dx + dy * dy)
    return dx, dy, d, sign * (d - r_race) + rb + dev


@njit(cache=True, inline="always", error_model="numpy")
def race_contacts(races, pits, y, work, nd, race):
    """Hertz, damping and traction of every ball on ``race`` (``Surface.OUTER_RACE`` or
    ``Surface.INNER_RACE``), into the race's work rows, branch-free over all the work
    lanes so that the loop vectorises. With a pit in the race (``pits.on[race]``) a first,
    scalar pass reads the share of the load left to each contact over a pit from its table
    (``pit_support``), so that the vectorised pass has no table lookup and no branch; the
    share is 1 elsewhere, and ``x * 1.0`` is ``x`` bit for bit.

    ``n`` points from the ring centre to the ball; ``sign`` is ``+1`` for the outer race
    (it pushes the ball along ``-n``) and ``-1`` for the inner race (along ``+n``)."""
    inner = race == Surface.INNER_RACE
    ring = N_BODY_DOF * (INNER_RING if inner else OUTER_RING)
    rows = INNER_ROWS if inner else OUTER_ROWS
    sign = -1.0 if inner else 1.0
    r_race = races.inner_race_radius_m if inner else races.outer_race_radius_m
    k_hertz = races.inner_hertz_n_m15 if inner else races.outer_hertz_n_m15
    rb = races.ball_radius_m
    chi = races.hunt_crossley_s_m
    mu = races.traction_coefficient
    s0 = races.traction_slip_ratio
    v_min = races.traction_min_speed_m_s
    rx, ry = y[ring + X], y[ring + Y]
    vel = segment(y, nd, nd)  # indexed by constants: no negative-index arithmetic
    rvx0, rvy0, rw = vel[ring + X], vel[ring + Y], vel[ring + PHI]
    # 1-D views indexed by the loop counter alone: provably in range and contiguous, so
    # the loop vectorises without gathers (the kernel runs without reference counting)
    bx, by, bvx, bvy, bw = work[BALL_X], work[BALL_Y], work[BALL_VX], work[BALL_VY], work[BALL_SPIN]
    dev = work[rows + RACE_DEV]
    slope_race = work[rows + RACE_SLOPE_RACE]
    slope_ball = work[rows + RACE_SLOPE_BALL]
    factor = work[rows + RACE_FACTOR]
    force = work[rows + RACE_FORCE]
    slip = work[rows + RACE_SLIP]
    fx = work[rows + RACE_FX]
    fy = work[rows + RACE_FY]
    ftan = work[rows + RACE_FT]
    pit_left = work[rows + RACE_PIT_SUPPORT]
    if pits.on[race] != 0:
        pit_offset = work[rows + RACE_PIT_OFFSET]
        pit_radius = work[rows + RACE_PIT_RADIUS]
        for j in range(lane_count(work)):
            if pit_radius[j] > 0.0:
                _, _, _, delta = race_approach(bx[j], by[j], rx, ry, sign, r_race, rb, dev[j])
                pit_left[j] = pit_support(
                    pits.table[race],
                    pits.a_per_root_m[race],
                    pits.b_over_a[race],
                    delta,
                    r_race * abs(pit_offset[j]),
                    pit_radius[j],
                )
            else:
                pit_left[j] = 1.0
    for j in range(lane_count(work)):
        dx, dy, d, delta = race_approach(bx[j], by[j], rx, ry, sign, r_race, rb, dev[j])
        inv_d = 1.0 / d
        nx = dx * inv_d
        ny = dy * inv_d
        rvx = bvx[j] - rvx0
        rvy = bvy[j] - rvy0
        vt = nx * rvy - ny * rvx  # ball velocity along t = (-n_y, n_x)
        w_contact = vt * inv_d  # angular rate of the contact point about the ring centre
        delta_rate = (
            sign * (rvx * nx + rvy * ny)
            - sign * slope_race[j] * (w_contact - rw)
            + slope_ball[j] * (w_contact - bw[j])
        )
        k_contact = k_hertz * factor[j] * pit_left[j]
        q = hertz_hunt_crossley(k_contact, delta, delta_rate, chi)
        u_ball = sign * rb * bw[j]
        u_race = r_race * rw - vt
        ft, s = traction(mu, s0, v_min, u_ball - u_race, u_ball + u_race, q)
        force[j] = q
        slip[j] = s if delta > 0.0 else 0.0
        fx[j] = -sign * q * nx - ft * ny
        fy[j] = -sign * q * ny + ft * nx
        ftan[j] = ft


@njit(cache=True, inline="always", error_model="numpy")
def pocket_contacts(pockets, y, work, nd):
    """Ball-pocket contacts, branch-free over all the work lanes so that the loop
    vectorises. The pocket is a circle of radial play ``clearance_m`` about its centre on
    the pitch circle."""
    rm = pockets.pitch_radius_m
    clearance = pockets.clearance_m
    k_hertz = pockets.hertz_n_m15
    chi = pockets.hunt_crossley_s_m
    vel = segment(y, nd, nd)  # indexed by constants: no negative-index arithmetic
    cx, cy, cvx, cvy, cw = y[CAGE_X], y[CAGE_Y], vel[CAGE_X], vel[CAGE_Y], vel[CAGE_PHI]
    bx, by, bvx, bvy = work[BALL_X], work[BALL_Y], work[BALL_VX], work[BALL_VY]
    pocket_cos, pocket_sin = work[POCKET_COS], work[POCKET_SIN]
    force = work[CONTACT_CAGE]
    fx = work[POCKET_FX]
    fy = work[POCKET_FY]
    torque = work[POCKET_TORQUE]
    for j in range(lane_count(work)):
        pc = pocket_cos[j]
        ps = pocket_sin[j]
        ex = bx[j] - (cx + rm * pc)
        ey = by[j] - (cy + rm * ps)
        e = np.sqrt(max(ex * ex + ey * ey, 1e-300))
        inv_e = 1.0 / e
        nx = ex * inv_e
        ny = ey * inv_e
        pvx = cvx - cw * rm * ps
        pvy = cvy + cw * rm * pc
        delta_rate = (bvx[j] - pvx) * nx + (bvy[j] - pvy) * ny
        q = hertz_hunt_crossley(k_hertz, e - clearance, delta_rate, chi)
        force[j] = q
        fx[j] = q * nx
        fy[j] = q * ny
        torque[j] = rm * (pc * q * ny - ps * q * nx)


# --- edge elements -------------------------------------------------------------------
# A ring's state as the edge elements need it: centre, angle, velocities and the
# direction cosines of its angle.
RING_X, RING_Y, RING_PHI, RING_VX, RING_VY, RING_W, RING_COS, RING_SIN = range(8)


@njit(cache=True, inline="always", error_model="numpy")
def _ring_state(y, nd, body, elements_act):
    """``(x, y, phi, vx, vy, omega, cos phi, sin phi)`` of ring ``body``. The cosines
    place the ring's own elements: only computed where ``elements_act`` (else 1 and 0,
    never read)."""
    q = N_BODY_DOF * body
    phi = y[q + PHI]
    sin_phi, cos_phi = sin_cos(phi) if elements_act else (0.0, 1.0)
    return (
        y[q + X],
        y[q + Y],
        phi,
        y[nd + q + X],
        y[nd + q + Y],
        y[nd + q + PHI],
        cos_phi,
        sin_phi,
    )


@njit(cache=True, inline="always", error_model="numpy")
def _race_element_on_ball(edges, m, ring, ball, rb, chi, acc, body, fbx, fby):
    """Element ``m`` on ring ``body`` (state ``ring``) against a ball at ``ball = (x, y,
    vx, vy)``: its Hertz force added to the ball's ``(fbx, fby)``, the reaction (force and
    moment about the ring centre) to the ring's accelerations."""
    bx, by, bvx, bvy = ball
    rx0, ry0 = ring[RING_X], ring[RING_Y]
    cphi, sphi = ring[RING_COS], ring[RING_SIN]
    rc = edges.center_radius_m[m]
    exm = rx0 + rc * (edges.cos[m] * cphi - edges.sin[m] * sphi)
    eym = ry0 + rc * (edges.sin[m] * cphi + edges.cos[m] * sphi)
    gx = bx - exm
    gy = by - eym
    reach = rb + edges.radius_m[m]
    g2 = gx * gx + gy * gy
    if g2 < reach * reach:
        g = np.sqrt(g2)
        delta = reach - g
        nx = gx / g
        ny = gy / g
        w0 = ring[RING_W]
        vx0 = ring[RING_VX] - w0 * (eym - ry0)
        vy0 = ring[RING_VY] + w0 * (exm - rx0)
        delta_rate = -((bvx - vx0) * nx + (bvy - vy0) * ny)
        q_e = hertz_hunt_crossley(edges.hertz_n_m15[m], delta, delta_rate, chi)
        fbx += q_e * nx
        fby += q_e * ny
        base = N_BODY_DOF * body
        acc[base + X] -= q_e * nx
        acc[base + Y] -= q_e * ny
        acc[base + PHI] -= (exm - rx0) * (-q_e * ny) - (eym - ry0) * (-q_e * nx)
    return fbx, fby


@njit(cache=True, inline="always", error_model="numpy")
def _ball_element(edges, m, ball, phi):
    """Element ``m`` on a ball ``(x, y, vx, vy, spin)`` turned by ``phi``: its centre,
    velocity and lever ``(x, y, vx, vy, lever_x, lever_y)``."""
    bx, by, bvx, bvy, bw = ball
    sin_a, cos_a = sin_cos(edges.angle_rad[m] + phi)
    exm = bx + edges.center_radius_m[m] * cos_a
    eym = by + edges.center_radius_m[m] * sin_a
    lever_x = exm - bx
    lever_y = eym - by
    return (exm, eym, bvx - bw * lever_y, bvy + bw * lever_x, lever_x, lever_y)


@njit(cache=True, inline="always", error_model="numpy")
def _ball_element_on_race(edges, m, races, race, ring, element, acc, forces):
    """Element ``m`` on a ball, at ``element = (x, y, vx, vy, lever_x, lever_y)``, against
    ``race`` (ring state ``ring``): its Hertz force and moment added to the ball's
    ``forces = (fx, fy, torque)``, the reaction force to the ring's accelerations."""
    exm, eym, evx, evy, lever_x, lever_y = element
    fbx, fby, tb = forces
    gx = exm - ring[RING_X]
    gy = eym - ring[RING_Y]
    g = np.sqrt(gx * gx + gy * gy)
    nx = gx / g
    ny = gy / g
    if race == Surface.OUTER_RACE:
        delta = g + edges.radius_m[m] - races.outer_race_radius_m
        sign = -1.0  # the outer race pushes the element inwards
        k_e = edges.hertz_n_m15[m]
        body = OUTER_RING
    else:
        delta = races.inner_race_radius_m + edges.radius_m[m] - g
        sign = 1.0
        k_e = edges.hertz_inner_n_m15[m]
        body = INNER_RING
    if delta > 0.0:
        delta_rate = -sign * ((evx - ring[RING_VX]) * nx + (evy - ring[RING_VY]) * ny)
        q_e = hertz_hunt_crossley(k_e, delta, delta_rate, races.hunt_crossley_s_m)
        fx = sign * q_e * nx
        fy = sign * q_e * ny
        fbx += fx
        fby += fy
        tb += lever_x * fy - lever_y * fx
        acc[N_BODY_DOF * body + X] -= fx
        acc[N_BODY_DOF * body + Y] -= fy
    return fbx, fby, tb


@njit(cache=True, inline="always", error_model="numpy")
def _ball_contact_angle(work, j, bphi, race):
    """Angle on ball ``j`` (turned by ``bphi``) of its contact with ``race``, in the ball's
    frame: the inner contact lies on the ball's far side."""
    if race == Surface.OUTER_RACE:
        return work[OUTER_ROWS + RACE_ANGLE, j] - bphi
    return (work[INNER_ROWS + RACE_ANGLE, j] + np.pi) - bphi


@njit(cache=True, inline="always", error_model="numpy")
def _ball_run_window(gaps, gap, theta, race):
    """``(acts, half-width)`` of a run of ball elements whose contact with ``race`` is at
    ball-frame angle ``theta``: whether the contact lies over the run's gap (an ungated
    run always acts), and the gap's half-width at this passage."""
    if gap < 0:
        return True, 0.0
    half = gap_half_width(gaps, gap, theta, race)
    return in_window(theta, gaps.center_rad[gap], half), half


@njit(cache=True, inline="always", error_model="numpy")
def _ball_run_acts(gaps, gap, work, j, bphi, outer_only):
    """Whether a run of elements on ball ``j`` (turned by ``bphi``) gated by ``gap``
    acts: the ball's contact with the outer race, or with the inner one unless
    ``outer_only``, lies over the gap."""
    acts = False
    for race in (Surface.OUTER_RACE, Surface.INNER_RACE):
        if race == Surface.INNER_RACE and outer_only:
            continue
        theta = _ball_contact_angle(work, j, bphi, race)
        acts = acts or _ball_run_window(gaps, gap, theta, race)[0]
    return acts


@njit(cache=True, inline="always", error_model="numpy")
def _run_end(edges, first):
    """One past the last element of the run starting at row ``first``: the consecutive
    elements on one body gated by one gap (a local defect's edges, added together)."""
    end = first + 1
    while (
        end < edges.body.shape[0]
        and edges.body[end] == edges.body[first]
        and edges.gap[end] == edges.gap[first]
    ):
        end += 1
    return end


@njit(cache=True, inline="always", error_model="numpy")
def _balls_over_gaps(p, y, work, outer_only):
    """``(first, last, outer_elements, inner_elements)``: the balls ``first .. last``
    (none if ``last < first``) whose contacts lie over the gap of a run of edge elements
    (all of them for an ungated run), and whether elements on the outer and the inner
    ring act. The windows are those ``edge_contacts`` tests, tested the same way, so it
    can leave out every other ball without changing a bit; a ball lies over a local
    defect 0.1-1 % of the time. The race runs' tests over all the balls vectorise."""
    edges, gaps = p.faults.edges, p.faults.gaps
    z = p.bodies.n_balls
    bphi0 = FIRST_BALL_DOF + PHI * z  # ball j's phi at bphi0 + j
    first, last = z, -1
    outer_elements = False
    inner_elements = False
    first_of_run = 0
    while first_of_run < edges.body.shape[0]:
        m = first_of_run
        first_of_run = _run_end(edges, m)
        body, gap = edges.body[m], edges.gap[m]
        if body == OUTER_RING or (body == INNER_RING and not outer_only):
            lo, hi = 0, z - 1
            if gap >= 0:
                angle = work[(OUTER_ROWS if body == OUTER_RING else INNER_ROWS) + RACE_ANGLE]
                ring_phi = y[N_BODY_DOF * body + PHI]
                centre, half = gaps.center_rad[gap], gaps.half_width_rad[gap]
                lo, hi = z, -1
                for j in range(z):
                    over = in_window(angle[j] - ring_phi, centre, half)
                    lo = min(lo, j if over else z)
                    hi = max(hi, j if over else -1)
            if lo <= hi:
                first, last = min(first, lo), max(last, hi)
                outer_elements = outer_elements or body == OUTER_RING
                inner_elements = inner_elements or body == INNER_RING
        elif body >= FIRST_BALL_BODY:
            j = body - FIRST_BALL_BODY
            if _ball_run_acts(gaps, gap, work, j, y[bphi0 + j], outer_only):
                first, last = min(first, j), max(last, j)
    return first, last, outer_elements, inner_elements


# ``_elements_may_act``'s count of the contacts in a race's fixed gap windows when the
# surface terms did not compute that race's angles
NOT_TESTED = -1


@njit(cache=True, inline="always", error_model="numpy")
def _elements_may_act(ref, y, work, outer_only, over_outer, over_inner):
    """``False`` only where ``_balls_over_gaps`` finds no ball: no ball lies over the gap
    of a race run, and there is no other kind of run (ungated or on a ball: for those the
    full search decides). A run on a ring gated by a fixed window of a gap on its own race
    takes the surface terms' verdict of that window (``over_outer``, ``over_inner``: how
    many contacts lie in the race's fixed windows, ``NOT_TESTED`` if unknown; 0 means none
    of its balls does); other race runs test their window here, the balls counted in one
    loop that vectorises. While no ball is over a race's local defect (86-96 % of the
    evaluations in the bench's defect cases), this is all the edge pass does. Its
    parameters are read from ``ref`` here, so only these few are loaded."""
    edges = deref(ref).faults.edges
    end = 0
    while end < edges.body.shape[0]:
        m = end
        end = _run_end(edges, m)
        body, gap = edges.body[m], edges.gap[m]
        if body == INNER_RING and outer_only:
            continue
        if (body != OUTER_RING and body != INNER_RING) or gap < 0:
            return True
        gaps = deref(ref).faults.gaps
        race = Surface.OUTER_RACE if body == OUTER_RING else Surface.INNER_RACE
        over = over_outer if body == OUTER_RING else over_inner
        # the window race_surface_terms tested: a fixed one, on this race, not a pit's
        fixed = gaps.surface[gap] == race and gaps.schedule[gap] < 0
        if fixed and gaps.pit_radius_m[gap] <= 0.0 and over != NOT_TESTED:
            if over > 0:
                return True
            continue
        z = deref(ref).bodies.n_balls
        angle = work[(OUTER_ROWS if body == OUTER_RING else INNER_ROWS) + RACE_ANGLE]
        ring_phi = y[N_BODY_DOF * body + PHI]
        centre, half = gaps.center_rad[gap], gaps.half_width_rad[gap]
        n_over = 0
        for j in range(z):
            n_over += 1 if in_window(angle[j] - ring_phi, centre, half) else 0
        if n_over > 0:
            return True
    return False


@njit(cache=True, inline="always", error_model="numpy")
def edge_contacts(ref, y, work, acc, nd, outer_only, over_outer, over_inner):
    """Forces of the edge elements of local defects: on each ball into its ``EDGE_*``
    work rows, the reactions straight into the rings' accelerations ``acc`` (``ref``:
    ``reference.params_ref`` of the parameters; ``over_outer``, ``over_inner``: the surface
    terms' counts of the contacts in the races' fixed gap windows).

    An element gated by a gap acts only while the ball is over that gap, where the
    surface is cut away (otherwise the contact would count twice). The elements come in
    runs sharing a body and a gap (``_run_end``): each run's window is tested once per
    ball, and only the balls over a gap are visited (``_balls_over_gaps``, after the
    prescreen ``_elements_may_act``). The forces add up ball by ball, element by element
    as the rows are ordered. With ``outer_only`` only the elements touching the outer race
    count."""
    edge_fx, edge_fy, edge_torque = work[EDGE_FX], work[EDGE_FY], work[EDGE_TORQUE]
    for j in range(lane_count(work)):
        edge_fx[j] = 0.0
        edge_fy[j] = 0.0
        edge_torque[j] = 0.0
    if _elements_may_act(ref, y, work, outer_only, over_outer, over_inner):
        _edge_forces(ref, y, work, acc, nd, outer_only)


@njit(cache=True, inline="always", error_model="numpy")
def _edge_forces(ref, y, work, acc, nd, outer_only):
    """``edge_contacts``' forces, once a ball is over a gap; the EDGE rows hold zeros on
    entry. It reads its parameters from ``ref`` here, so that they are loaded only then
    (some ball is over the gap at 4 % and 14 % of the evaluations of the bench's CWRU and
    paper defects). Not inlined, its call made LLVM address the outer-race pass's rows with
    one induction variable each (80 -> 117 instructions a vector of balls, docs/speed.md)."""
    p = deref(ref)
    first_ball, last_ball, outer_elements, inner_elements = _balls_over_gaps(p, y, work, outer_only)
    z = p.bodies.n_balls
    edges, gaps, races = p.faults.edges, p.faults.gaps, p.races
    # ball j's x, y and phi: q[FIRST_BALL_DOF + k Z + j] (the coordinate-major balls)
    bx0, by0, bphi0 = FIRST_BALL_DOF + X * z, FIRST_BALL_DOF + Y * z, FIRST_BALL_DOF + PHI * z
    rb = races.ball_radius_m
    chi = races.hunt_crossley_s_m
    inner = _ring_state(y, nd, INNER_RING, inner_elements)
    outer = _ring_state(y, nd, OUTER_RING, outer_elements)
    for j in range(first_ball, last_ball + 1):
        bx, by, bphi = y[bx0 + j], y[by0 + j], y[bphi0 + j]
        bvx, bvy, bw = y[nd + bx0 + j], y[nd + by0 + j], y[nd + bphi0 + j]
        fbx = 0.0
        fby = 0.0
        tb = 0.0
        end = 0
        while end < edges.body.shape[0]:
            first = end
            end = _run_end(edges, first)
            body, gap = edges.body[first], edges.gap[first]
            if body == OUTER_RING or (body == INNER_RING and not outer_only):
                ring = outer if body == OUTER_RING else inner
                if gap >= 0:
                    rows = OUTER_ROWS if body == OUTER_RING else INNER_ROWS
                    theta = work[rows + RACE_ANGLE, j] - ring[RING_PHI]
                    if not in_window(theta, gaps.center_rad[gap], gaps.half_width_rad[gap]):
                        continue
                for m in range(first, end):
                    fbx, fby = _race_element_on_ball(
                        edges, m, ring, (bx, by, bvx, bvy), rb, chi, acc, body, fbx, fby
                    )
            elif body == FIRST_BALL_BODY + j:
                # elements on this ball: they touch the outer and the inner race
                theta_o = _ball_contact_angle(work, j, bphi, Surface.OUTER_RACE)
                over_o, half_o = _ball_run_window(gaps, gap, theta_o, Surface.OUTER_RACE)
                over_i, half_i = False, 0.0
                if not outer_only:
                    theta_i = _ball_contact_angle(work, j, bphi, Surface.INNER_RACE)
                    over_i, half_i = _ball_run_window(gaps, gap, theta_i, Surface.INNER_RACE)
                if not (over_o or over_i):
                    continue
                # a scheduled gap's edges follow this passage's chord
                scheduled = gap >= 0 and gaps.schedule[gap] >= 0
                ball = (bx, by, bvx, bvy, bw)
                for m in range(first, end):
                    element = _ball_element(edges, m, ball, bphi)
                    for race in (Surface.OUTER_RACE, Surface.INNER_RACE):
                        outer_race = race == Surface.OUTER_RACE
                        if not (over_o if outer_race else over_i):
                            continue
                        at = element
                        if scheduled:
                            half = half_o if outer_race else half_i
                            shift = edges.shift_side[m] * (half - gaps.half_width_rad[gap])
                            at = _ball_element(edges, m, ball, bphi + shift)
                        fbx, fby, tb = _ball_element_on_race(
                            edges,
                            m,
                            races,
                            race,
                            outer if outer_race else inner,
                            at,
                            acc,
                            (fbx, fby, tb),
                        )
        work[EDGE_FX, j] = fbx
        work[EDGE_FY, j] = fby
        work[EDGE_TORQUE, j] = tb
