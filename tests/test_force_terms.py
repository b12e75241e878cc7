"""Each force term of the compiled kernel at chosen states, against its closed form.

The kernel is evaluated at hand-built states of the 6003 (rings centred, every ball at the
centre of its pocket on the pitch circle, which leaves the radial play of Pd/2 = 2.5 um
free on both races, so no contact acts unless a test makes one). One term is switched on
at a time: a body displaced onto its support, one ball pressed into a race, a ball pushed
against its pocket wall. The expected values are the textbook laws written out here, not
taken from the model:

* Hertz point contact ``Q = K delta^1.5`` with the exact elliptic-contact constants of
  Harris & Kotzalas, *Rolling Bearing Analysis* 5th ed., ch. 6 (6003: K_i = 1.982e10,
  K_o = 1.824e10 N/m^1.5, the same values ``test_hertz`` checks ``hertz_constant`` against);
* Hunt & Crossley (1975), ASME J. Appl. Mech. 42:440: ``Q = K delta^1.5 (1 + chi delta')``
  and the coefficient of restitution it implies (closed form below);
* the regularised Coulomb traction law ``mu(s) = mu_max s / sqrt(s^2 + s0^2)`` of the
  kernel's documentation, in the slip ratio ``s = (u_ball - u_race) / ((u_ball + u_race)/2)``;
* sphere on flat for the pockets, ``K = (4/3) E* sqrt(R)`` (Johnson, *Contact Mechanics*,
  1985, ch. 4);
* Kelvin-Voigt supports, gravity, the static load and the unbalance ``U (cos, sin)(phi + p)``
  turning with the shaft angle ``phi``.

Kernel forces are plain arithmetic on the state, so they must match to rounding (1e-12
relative) wherever the expected value uses the model's own constants; where it uses the
textbook constants the tolerance is the 0.5 % the exact Hertz solution is held to (the
elliptic integrals are solved to 1e-4 in ``test_hertz``'s reference values).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import make_scenario, replace_params
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from bearing_cli import kernel
from bearing_cli.kernel import new_workspace
from bearing_cli.layout import (
    CAGE,
    CONTACT_CAGE,
    CONTACT_INNER,
    CONTACT_OUTER,
    FIRST_BALL_BODY,
    INNER_RING,
    OUTER_RING,
    Surface,
)
from bearing_cli.simulation import build_model, simulate

K_INNER_HARRIS = 1.982e10  # N/m^1.5, 6003, exact Hertz (Harris & Kotzalas ch. 6)
K_OUTER_HARRIS = 1.824e10


@pytest.fixture(scope="module")
def model():
    """The 6003 at 530 Hz under 100 N along -y, gravity along 200 degrees, 30 N of
    unbalance at a phase of 40 degrees (each test reads what it needs)."""
    return build_model(
        make_scenario(
            operating={
                "radial_load_n": 100.0,
                "unbalance_n": 30.0,
                "unbalance_phase_deg": 40.0,
                "gravity": {"enabled": True, "direction_deg": 200.0},
            }
        )
    )


def _free_state(model):
    """Rings centred and at rest, every ball at rest at its pocket centre (no contact)."""
    lay = model.layout
    rm = model.geometry.pitch_radius_m
    y = np.zeros(lay.n_state)
    for j in range(lay.n_balls):
        a = 2 * np.pi * j / lay.n_balls
        y[lay.pos(FIRST_BALL_BODY + j, 0)] = rm * math.cos(a)
        y[lay.pos(FIRST_BALL_BODY + j, 1)] = rm * math.sin(a)
    return y


def _eval(model, y, params=None):
    """Accelerations (second half of dydt) and the kernel's work rows at state ``y``."""
    dydt = np.zeros_like(y)
    work = new_workspace(model.layout.n_balls)
    kernel.rhs(0.0, y, params or model.params, dydt, work)
    return dydt[model.layout.n_dof :], work


def _quiet(model):
    """The model's parameters without gravity, static load and unbalance."""
    p = model.params
    quiet = p.loads._replace(
        gravity_x_m_s2=0.0, gravity_y_m_s2=0.0, load_x_n=0.0, load_y_n=0.0, unbalance_n=0.0
    )
    return p._replace(loads=quiet)


def _dof(model, body, k):
    return model.layout.pos(body, k)


def test_free_state_has_no_contact(model):
    acc, work = _eval(model, _free_state(model), _quiet(model))
    z = model.layout.n_balls
    for row in (CONTACT_INNER, CONTACT_OUTER, CONTACT_CAGE):
        assert np.all(work[row, :z] == 0.0)
    assert np.all(acc[:2] == 0) and np.all(acc[3:] == 0)


def test_gravity_accelerates_every_body_at_g(model):
    """Without contacts every body falls at g along 200 degrees, the inner ring at g plus
    (load + unbalance) / m."""
    p = model.params
    g = 9.81 * np.array([math.cos(math.radians(200)), math.sin(math.radians(200))])
    acc, _ = _eval(
        model,
        _free_state(model),
        replace_params(p, loads__load_x_n=0.0, loads__load_y_n=0.0, loads__unbalance_n=0.0),
    )
    for body in [INNER_RING, OUTER_RING, CAGE] + [FIRST_BALL_BODY + j for j in range(10)]:
        for k in (0, 1):
            assert acc[_dof(model, body, k)] == pytest.approx(g[k], rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("shaft_angle", [0.0, 0.3, 2.0, 4.5])
def test_load_and_unbalance_on_the_inner_ring(model, shaft_angle):
    """The static load (100 N along -y) and the unbalance U = 30 N along the shaft angle
    plus its phase (40 degrees): the rotating force points along phi + phase, so it turns
    forwards with the shaft (forward whirl) and has its phase at phi = 0."""
    p = replace_params(model.params, loads__gravity_x_m_s2=0.0, loads__gravity_y_m_s2=0.0)
    y = _free_state(model)
    y[_dof(model, INNER_RING, 2)] = shaft_angle
    acc, _ = _eval(model, y, p)
    m = p.bodies.mass[_dof(model, INNER_RING, 0)]
    force = m * np.array([acc[0], acc[1]]) - np.array([0.0, -100.0])
    phase = math.radians(40.0)
    expected = 30.0 * np.array([math.cos(shaft_angle + phase), math.sin(shaft_angle + phase)])
    np.testing.assert_allclose(force, expected, rtol=0, atol=1e-12 * 100)
    # forward whirl: the force direction advances with the shaft angle
    assert math.atan2(force[1], force[0]) == pytest.approx(
        math.remainder(shaft_angle + math.radians(40), 2 * math.pi), abs=1e-12
    )


def test_supports_are_kelvin_voigt_springs_to_ground(model):
    """The outer ring displaced by (1, -0.7) um and turned by 1 mrad, moving at
    (0.02, 0.01) m/s and 3 rad/s, within the play (no contact): m a = -k x - c v on each
    DoF with the housing's 5.7e7 N/m, 100 N s/m, 100 N m/rad, 5e-3 N m s/rad."""
    lay = model.layout
    y = _free_state(model)
    pos = np.array([1e-6, -0.7e-6, 1e-3])
    vel = np.array([0.02, 0.01, 3.0])
    for k in range(3):
        y[lay.pos(OUTER_RING, k)] = pos[k]
        y[lay.vel(OUTER_RING, k)] = vel[k]
    acc, work = _eval(model, y, _quiet(model))
    assert np.all(work[CONTACT_OUTER, :10] == 0.0)
    mass = model.params.bodies.mass[3:6]
    expected = (
        -np.array([5.7e7, 5.7e7, 100.0]) * pos - np.array([100.0, 100.0, 5e-3]) * vel
    ) / mass
    np.testing.assert_allclose(acc[3:6], expected, rtol=1e-12)
    # the inner ring's rotation is prescribed: its acceleration is the ramp's, nothing else
    assert acc[2] == model.params.loads.shaft_accel_rad_s2


def _press(model, race, delta, rate=0.0, angle=0.7):
    """Ball 0 on the radial line at ``angle`` (its pocket turned there), pressed ``delta``
    into one race, approaching it at ``rate``."""
    lay, g = model.layout, model.geometry
    y = _free_state(model)
    y[_dof(model, CAGE, 2)] = angle
    for j in range(lay.n_balls):
        a = angle + 2 * np.pi * j / lay.n_balls
        y[lay.pos(FIRST_BALL_BODY + j, 0)] = g.pitch_radius_m * math.cos(a)
        y[lay.pos(FIRST_BALL_BODY + j, 1)] = g.pitch_radius_m * math.sin(a)
    if race == Surface.OUTER_RACE:
        r, sign = g.outer_race_radius_m - g.ball_radius_m + delta, 1.0
    else:
        r, sign = g.inner_race_radius_m + g.ball_radius_m - delta, -1.0
    e = np.array([math.cos(angle), math.sin(angle)])
    y[lay.pos(FIRST_BALL_BODY, 0)], y[lay.pos(FIRST_BALL_BODY, 1)] = r * e
    y[lay.vel(FIRST_BALL_BODY, 0)], y[lay.vel(FIRST_BALL_BODY, 1)] = sign * rate * e
    return y, e


@pytest.mark.parametrize(
    "race, k_textbook, ring",
    [(Surface.OUTER_RACE, K_OUTER_HARRIS, OUTER_RING), (Surface.INNER_RACE, K_INNER_HARRIS, 0)],
)
def test_hertz_contact_force_and_reaction(model, race, k_textbook, ring):
    """Ball 0 pressed 1 um and 4 um into a race: ``Q = K delta^1.5`` with Harris's exact K
    (0.5 %), the 1.5 power (Q(4 um) / Q(1 um) = 8 to 1e-9: the penetrations are
    differences of radii of 1e-2 m, exact to ~1e-12 of the radius), pointing from the
    race into the ball, and the ring receives the opposite force (Newton's third law, to
    rounding)."""
    p = _quiet(model)
    m_b = model.masses.ball.mass_kg
    forces = []
    for delta in (1e-6, 4e-6):
        y, e = _press(model, race, delta)
        acc, work = _eval(model, y, p)
        row = CONTACT_OUTER if race == Surface.OUTER_RACE else CONTACT_INNER
        q = work[row, 0]
        forces.append(q)
        on_ball = m_b * np.array(
            [acc[_dof(model, FIRST_BALL_BODY, 0)], acc[_dof(model, FIRST_BALL_BODY, 1)]]
        )
        inward = -1.0 if race == Surface.OUTER_RACE else 1.0
        np.testing.assert_allclose(on_ball, inward * q * e, rtol=1e-12, atol=1e-12 * q)
        m_ring = p.bodies.mass[3 * ring]
        on_ring = m_ring * np.array([acc[3 * ring], acc[3 * ring + 1]])
        np.testing.assert_allclose(on_ring, -on_ball, rtol=1e-12, atol=1e-12 * q)
    assert forces[0] == pytest.approx(k_textbook * (1e-6) ** 1.5, rel=5e-3)
    assert forces[1] / forces[0] == pytest.approx(8.0, rel=1e-9)


@pytest.mark.parametrize("race", [Surface.OUTER_RACE, Surface.INNER_RACE])
def test_hunt_crossley_damping_factor(model, race):
    """At 2 um and an approach rate of +-0.8 m/s the force is ``K delta^1.5 (1 + chi delta')``
    with the configured chi = 0.2 s/m: factors 1.16 and 0.84 on the static force."""
    p = _quiet(model)
    row = CONTACT_OUTER if race == Surface.OUTER_RACE else CONTACT_INNER
    static = _eval(model, _press(model, race, 2e-6)[0], p)[1][row, 0]
    for rate in (0.8, -0.8):
        q = _eval(model, _press(model, race, 2e-6, rate)[0], p)[1][row, 0]
        assert q == pytest.approx(static * (1 + 0.2 * rate), rel=1e-12)


def _hunt_crossley_restitution(chi_v):
    """Coefficient of restitution of ``m d'' = -K d^n (1 + chi d')`` for an impact at speed
    v with chi v = ``chi_v``: integrating ``m v dv / (1 + chi v) = -K d^n dd`` from
    contact to the deepest point and back gives
    ``chi v - ln(1 + chi v) = -chi v_out - ln(1 - chi v_out)``, independent of K, n and m
    (Hunt & Crossley 1975; to first order e = 1 - 2/3 chi v)."""
    lhs = chi_v - math.log1p(chi_v)
    x = brentq(lambda u: -u - math.log1p(-u) - lhs, 1e-12, 1 - 1e-12, xtol=1e-15)
    return x / chi_v


@pytest.mark.parametrize("speed", [0.5, 2.0])
def test_restitution_of_a_ball_dropped_on_the_outer_race(model, speed):
    """One ball, every ring and the cage held fixed, thrown radially at the outer race at
    0.5 and 2 m/s (chi v = 0.1, 0.4): its rebound speed over its impact speed is Hunt and
    Crossley's closed form (0.93748, 0.78854) within 1e-5 (solve_ivp's RK45 at rtol 1e-11;
    measured within 1e-6). The closed form differs from e = 1 (no damping) by 0.06 and
    0.21, and from the first-order 1 - 2/3 chi v by 4e-3 and 5.5e-2."""
    lay = model.layout
    fixed = np.array(model.params.bodies.inv_mass)
    fixed[:9] = 0.0  # rings and cage do not move
    p = replace_params(_quiet(model), bodies__inv_mass=fixed, races__traction_coefficient=0.0)
    y0, e = _press(model, Surface.OUTER_RACE, -1e-6, rate=speed)  # 1 um short of the race
    dydt = np.zeros_like(y0)
    work = new_workspace(lay.n_balls)

    def f(t, y):
        kernel.rhs(t, y, p, dydt, work)
        return dydt.copy()

    seat = model.geometry.outer_race_radius_m - model.geometry.ball_radius_m
    ix, iy = lay.pos(FIRST_BALL_BODY, 0), lay.pos(FIRST_BALL_BODY, 1)

    def back_at_start(t, y):  # 1 um short of the race again, on the way back
        return y[ix] * e[0] + y[iy] * e[1] - (seat - 1e-6)

    back_at_start.terminal, back_at_start.direction = True, -1
    sol = solve_ivp(
        f,
        (0, 1e-3),
        y0,
        method="RK45",
        rtol=1e-11,
        atol=1e-14,
        max_step=2e-7,
        events=back_at_start,
    )
    assert sol.status == 1  # it came back (the event ended the integration)
    v = sol.y[[lay.vel(FIRST_BALL_BODY, 0), lay.vel(FIRST_BALL_BODY, 1)], -1]
    rebound = -float(v @ e)
    expected = _hunt_crossley_restitution(0.2 * speed)
    print(f"v {speed} m/s: e = {rebound / speed:.6f}, closed form {expected:.6f}")
    assert rebound / speed == pytest.approx(expected, abs=1e-5)


def _rolling_state(model, slip_ratio, delta=2e-6, angle=0.7):
    """Ball 0 pressed 2 um into the fixed outer race, orbiting at 5 m/s along the race,
    with a spin that makes the slip ratio ``s`` between its surface speed ``u_b = rb |w|``
    and the race's relative surface speed ``u_r = |v_t|``:
    ``s = (u_b - u_r) / ((u_b + u_r) / 2)``."""
    lay, g = model.layout, model.geometry
    y, e = _press(model, Surface.OUTER_RACE, delta, angle=angle)
    t = np.array([-e[1], e[0]])
    vt = 5.0
    y[lay.vel(FIRST_BALL_BODY, 0)], y[lay.vel(FIRST_BALL_BODY, 1)] = vt * t
    u_ball = vt * (1 + slip_ratio / 2) / (1 - slip_ratio / 2)
    y[lay.vel(FIRST_BALL_BODY, 2)] = -u_ball / g.ball_radius_m  # rolls against the orbit
    return y


@pytest.mark.parametrize("ratio", [0.25, 1.0, 4.0, -1.0])
def test_traction_law_value_and_direction(model, ratio):
    """Slip ratios of 1/4, 1, 4 and -1 times s0 = 0.02: the tangential force on the ball is
    ``mu_max N s / sqrt(s^2 + s0^2)`` (mu_max = 0.08; 0.0194, 0.0566, 0.0776, 0.0566 N per N)
    to rounding, and it opposes the slip: a ball spinning faster than rolling is braked
    (its spin magnitude decreases), a slower one driven."""
    p = _quiet(model)
    s = ratio * 0.02
    y = _rolling_state(model, s)
    acc, work = _eval(model, y, p)
    q = work[CONTACT_OUTER, 0]
    j_ball = model.masses.ball.inertia_kg_m2
    rb = model.geometry.ball_radius_m
    spin_acc = acc[_dof(model, FIRST_BALL_BODY, 2)]
    tangential = j_ball * spin_acc / rb  # only the outer race touches the ball
    expected = 0.08 * q * abs(s) / math.hypot(s, 0.02)
    assert abs(tangential) == pytest.approx(expected, rel=1e-9)
    spin = y[model.layout.vel(FIRST_BALL_BODY, 2)]
    assert np.sign(spin_acc) == (1.0 if s > 0 else -1.0) * -np.sign(spin)


def test_pocket_contact_pushes_the_ball_back_to_its_pocket(model):
    """Ball 0 moved tangentially 1.5 um beyond its pocket's 0.1 mm play: the pocket pushes it
    back along the line to the pocket centre with ``K (1.5 um)^1.5``, K = (4/3) E* sqrt(rb)
    for steel on steel (E* = E / (2 (1 - nu^2)), 207.5 GPa, 0.3) to 1e-12; the cage gets
    the opposite force and the torque ``r_m x F`` about its centre."""
    lay, g = model.layout, model.geometry
    p = _quiet(model)
    y = _free_state(model)
    extra = 1.5e-6
    rm, c = g.pitch_radius_m, model.params.pockets.clearance_m
    y[lay.pos(FIRST_BALL_BODY, 0)] = rm
    y[lay.pos(FIRST_BALL_BODY, 1)] = c + extra  # tangential at angle 0
    acc, work = _eval(model, y, p)
    e_star = 207.5e9 / (2 * (1 - 0.3**2))
    k = 4 / 3 * e_star * math.sqrt(g.ball_radius_m)
    assert work[CONTACT_CAGE, 0] == pytest.approx(k * extra**1.5, rel=1e-12)
    q = work[CONTACT_CAGE, 0]
    m_b = model.masses.ball.mass_kg
    assert acc[_dof(model, FIRST_BALL_BODY, 0)] == pytest.approx(0.0, abs=1e-9)
    assert m_b * acc[_dof(model, FIRST_BALL_BODY, 1)] == pytest.approx(-q, rel=1e-12)
    m_c, j_c = p.bodies.mass[6], p.bodies.mass[8]
    assert m_c * acc[_dof(model, CAGE, 1)] == pytest.approx(q, rel=1e-12)
    assert j_c * acc[_dof(model, CAGE, 2)] == pytest.approx(rm * q, rel=1e-12)
    # ball 1, pushed the same way in its pocket at 2 pi / Z: the force and the cage's
    # reaction have both components, (-sin a, cos a) q (to 1e-9: the pocket's direction
    # here from libm's sine, in the kernel from detmath's, ~1e-16 apart)
    y = _free_state(model)
    a = 2 * np.pi / lay.n_balls
    tangent = np.array([-math.sin(a), math.cos(a)])
    centre = rm * np.array([math.cos(a), math.sin(a)])
    y[lay.pos(FIRST_BALL_BODY + 1, 0)], y[lay.pos(FIRST_BALL_BODY + 1, 1)] = (
        centre + (c + extra) * tangent
    )
    acc, work = _eval(model, y, p)
    assert work[CONTACT_CAGE, 1] == pytest.approx(q, rel=1e-9)
    for k in range(2):
        ball = m_b * acc[_dof(model, FIRST_BALL_BODY + 1, k)]
        assert ball == pytest.approx(-q * tangent[k], rel=1e-9)
        assert m_c * acc[_dof(model, CAGE, k)] == pytest.approx(q * tangent[k], rel=1e-9)
    assert j_c * acc[_dof(model, CAGE, 2)] == pytest.approx(rm * q, rel=1e-9)


def test_static_start_balances_the_kernel_forces(model):
    """The quasi-static start (100 N, gravity, unbalance at its phase) is an equilibrium of
    the kernel's normal contact forces: with the rate-dependent terms off (Hunt-Crossley
    damping and traction, which act at the start because the balls' kinematic velocities
    have a small normal component on the offset rings), each ball's radial acceleration is
    the centripetal one the start gives it, ``-(F_c + m g . e) / m + g . e = -r_m omega_c^2``
    (F_c = m_b r_m omega_c^2 on the kinematic orbit, docs/model.md §5), to 1e-6 (the static solver's
    residual is ~1e-9 N on contacts of ~50 N), and the rings' accelerations vanish to 1e-6
    of F / m."""
    lay, g = model.layout, model.geometry
    p = replace_params(model.params, races__hunt_crossley_s_m=0.0, races__traction_coefficient=0.0)
    acc, _ = _eval(model, model.y0, p)
    w_c = model.y0[lay.vel(CAGE, 2)]
    r_m = 0.5 * (g.inner_race_radius_m + g.outer_race_radius_m)
    for j in range(lay.n_balls):
        b = FIRST_BALL_BODY + j
        x, yy = model.y0[lay.pos(b, 0)], model.y0[lay.pos(b, 1)]
        r = math.hypot(x, yy)
        radial = (acc[lay.pos(b, 0)] * x + acc[lay.pos(b, 1)] * yy) / r
        assert radial == pytest.approx(-(w_c**2) * r_m, rel=1e-6)
    for ring in (INNER_RING, OUTER_RING):
        m = model.params.bodies.mass[3 * ring]
        assert np.all(np.abs(acc[3 * ring : 3 * ring + 2]) < 1e-6 * 100.0 / m)


def test_gravity_sags_the_housing_by_the_whole_weight():
    """Averaged over 20 ms, all bodies at rest on average, the housing spring carries the
    load and every body's weight: mean y_o = -(F + (m_i + m_o + m_c + Z m_b) g) / k_o.
    With gravity on against off the mean sag grows by W / k_o = 0.383 N / 5.7e7 N/m = 6.7 nm
    (0.38 % of the 100 N sag). One record's difference is not a converging statistic: the
    cage falls onto its balls in the warm-up and still bounces in its pockets, and the
    momentum the bodies hold at the record's ends moves the mean by +-5 % of W from one
    start to the next (measured over 6 starts: +5.9, +6.7, +1.2, -5.5, -3.9, -2.6 %). The
    mean over 6 perturbed starts (warm-ups 0.7 ms apart) has a standard error of ~2 % and
    measured +0.3 %: held to 5 % of W. The 100 N sag alone: within 1e-3 in every start (the
    traction forces of the loaded balls have a small mean vertical resultant, measured
    within -4.4e-4..+4.6e-4 of F over the 6 starts)."""
    channels = {"channels": ["outer_ring.disp_y"]}
    m = build_model(make_scenario()).params.bodies.mass
    weight = 9.81 * (m[0] + m[3] + m[6] + 10 * m[9])
    added = []
    for warmup_s in 0.010 + 0.0007 * np.arange(6):
        sag = {}
        for on in (False, True):
            sc = make_scenario(
                operating={"gravity": {"enabled": on}},
                sensor=channels,
                simulation={"warmup_s": float(warmup_s)},
            )
            sag[on] = simulate(sc).signals["outer_ring.disp_y"].mean()
        assert -sag[False] == pytest.approx(100.0 / 5.7e7, rel=1e-3)
        added.append(sag[False] - sag[True])
    print(f"gravity adds {np.mean(added) * 1e9:.4f} nm (W / k_o {weight / 5.7e7 * 1e9:.4f} nm)")
    assert np.mean(added) == pytest.approx(weight / 5.7e7, rel=0.05)


@pytest.mark.parametrize(
    "operating",
    [
        {"radial_load_n": 0.0, "gravity": {"enabled": True}},
        {"radial_load_n": 3.0},
        {"radial_load_n": 0.0, "unbalance_n": 10.0, "gravity": {"enabled": True}},
    ],
)
def test_light_loads_have_a_static_start(operating):
    """Gravity alone (0.125 N on the inner ring), 3 N, or 10 N of unbalance: the inner ring
    must cross the whole radial play (5 um) to reach the balls, which sit on the outer
    race under their centrifugal force. The start is a static equilibrium: the balls'
    inner contacts carry the inner ring's load to 1e-9 N (it once floated clear of every
    ball: no equilibrium was found below ~25 N)."""
    model = build_model(make_scenario(operating=operating))
    s, p = model.static, model.params
    loads = p.loads
    load = np.array([loads.load_x_n, loads.load_y_n])
    load += loads.unbalance_n * np.array(
        [math.cos(loads.unbalance_phase_rad), math.sin(loads.unbalance_phase_rad)]
    )
    load += p.bodies.mass[0] * np.array([loads.gravity_x_m_s2, loads.gravity_y_m_s2])
    normals = s.ball_xy_m - s.inner_xy_m
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    carried = (s.inner_contact_n[:, None] * normals).sum(axis=0)
    assert s.inner_contact_n.max() > 0
    np.testing.assert_allclose(carried, load, rtol=0, atol=1e-9)


def test_start_is_on_the_kinematic_orbit(model):
    """The balls start rolling without slip with the cage: the cage at
    ``omega_s r_i / (r_i + r_o)`` on the races' own radii (216.41 Hz at 530 Hz; the
    catalogue FTF 216.46 Hz uses dm and Dw, which the 5 um play shifts by 2.4e-4), each
    ball moving forwards (the shaft's sense) at ``omega_c r`` along its orbit and spinning
    at ``-omega_c r / r_b`` (against the orbit, docs/model.md §2); the inner ring at the
    shaft speed. To rounding: the start is arithmetic."""
    lay, g = model.layout, model.geometry
    y0 = model.y0
    w_c = y0[lay.vel(CAGE, 2)]
    ri, ro = g.inner_race_radius_m, g.outer_race_radius_m
    assert w_c == pytest.approx(2 * np.pi * 530.0 * ri / (ri + ro), rel=1e-12)
    assert w_c / (2 * np.pi) == pytest.approx(216.4591, rel=5e-4)
    assert y0[lay.vel(INNER_RING, 2)] == pytest.approx(2 * np.pi * 530.0, rel=1e-12)
    rb = model.geometry.ball_radius_m
    for j in range(lay.n_balls):
        b = FIRST_BALL_BODY + j
        x, yy = y0[lay.pos(b, 0)], y0[lay.pos(b, 1)]
        v = np.array([y0[lay.vel(b, 0)], y0[lay.vel(b, 1)]])
        r = math.hypot(x, yy)
        np.testing.assert_allclose(v, w_c * np.array([-yy, x]), rtol=1e-12)
        assert y0[lay.vel(b, 2)] == pytest.approx(-w_c * r / rb, rel=1e-12)


def test_the_integrator_resolves_an_impact(model):
    """The same ball thrown at the outer race at 2 m/s, integrated by the model's own
    Dormand-Prince integrator (step control and dense output) at rtol 1e-7: between the
    rebound and the next impact its radial speed is Hunt and Crossley's e = 0.78854 of the
    impact speed within 5e-5 (the step control has to shrink the step into the ~10 us
    contact and accept only steps that pass the error test; measured errors: 6.4e-5 at
    rtol 1e-6, 4.5e-6 at 1e-7, 9e-7 at 1e-9, so 5e-5 is ten times the error at 1e-7)."""
    from dataclasses import replace

    from bearing_cli.channels import STATE
    from bearing_cli.simulation import integrate_model

    lay = model.layout
    fixed = np.array(model.params.bodies.inv_mass)
    fixed[:9] = 0.0
    p = replace_params(_quiet(model), bodies__inv_mass=fixed, races__traction_coefficient=0.0)
    y0, e = _press(model, Surface.OUTER_RACE, -1e-6, rate=2.0)
    m = replace(model, params=p, y0=y0)
    m.scenario.simulation.rtol = 1e-7
    b = FIRST_BALL_BODY
    idx = np.array([lay.pos(b, 0), lay.pos(b, 1), lay.vel(b, 0), lay.vel(b, 1)])
    n = 400
    raw = integrate_model(m, 4e-5, 0.0, 1e-7, n, np.full(4, STATE), idx)
    assert raw.status == 0
    seat = model.geometry.outer_race_radius_m - model.geometry.ball_radius_m
    pos = raw.values[:, :2] @ e - seat
    vel = raw.values[:, 2:] @ e
    free = np.flatnonzero((pos < -0.3e-6) & (vel < 0))
    assert free.size > 20  # it came back and flew free for > 2 us
    rebound = -np.median(vel[free[:20]])
    print(f"e = {rebound / 2.0:.7f} against {_hunt_crossley_restitution(0.4):.7f}")
    assert rebound / 2.0 == pytest.approx(_hunt_crossley_restitution(0.4), abs=5e-5)
