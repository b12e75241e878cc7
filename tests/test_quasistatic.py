"""Static radial load distribution (Harris & Kotzalas ch. 7; Stribeck) and centrifugal
loading."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import bearing_cli.model as model_module
import bearing_cli.quasistatic as quasistatic
from bearing_cli.geometry import lookup_bearing
from bearing_cli.hertz import hertz_constant, series_constant
from bearing_cli.layout import Surface
from bearing_cli.quasistatic import radial_load_distribution
from bearing_cli.simulation import build_model
from bearing_cli.sweep import load_plan

G6003 = lookup_bearing("6003")
ROOT = Path(__file__).resolve().parents[1]


def _zero_clearance(g):
    return replace(g, clearance_m=0.0)


def test_stribeck_at_zero_clearance():
    """Z Q_max / F_r = 4.37 (Stribeck; NSK's catalogue) at zero clearance with a ball on
    the load line, within 1 % (the discrete value is 4.38; docs/model.md §4)."""
    for load in (100.0, 500.0, 1000.0):
        s = radial_load_distribution(_zero_clearance(G6003), load)
        assert 10 * s.inner_contact_n.max() / load == pytest.approx(4.37, rel=0.01)


@pytest.mark.parametrize(
    "pd_um, load, on_line, delta_um, qmax",
    [
        (0, 100, True, 3.489, 43.8),
        (0, 1000, True, 16.20, 437.9),
        (10, 100, True, 9.22, 58.2),
        (10, 100, False, 9.33, 51.2),
        (10, 500, True, 16.16, 250.5),
        (10, 1000, False, 22.12, 431.7),
    ],
)
def test_discrete_equilibrium_matches_reference_solver(pd_um, load, on_line, delta_um, qmax):
    """Ring approach and largest ball load against an independent discrete solver's values,
    same K and Pd, no centrifugal force: 0.5 % (they are given to 3-4 digits)."""
    s = radial_load_distribution(
        replace(G6003, clearance_m=pd_um * 1e-6), load, ball_on_load_line=on_line
    )
    assert -s.inner_xy_m[1] * 1e6 == pytest.approx(delta_um, rel=5e-3)
    assert s.inner_contact_n.max() == pytest.approx(qmax, rel=5e-3)
    assert s.residual_n < 1e-6


def _continuous_solution(g, load):
    """Sjovall's load-zone integral: F = Z Q_max J_r(eps), solved for delta_r."""
    kn = series_constant(
        hertz_constant(g, Surface.INNER_RACE), hertz_constant(g, Surface.OUTER_RACE)
    )
    pd = g.clearance_m

    def jr(eps):
        lim = np.arccos(max(-1.0, 1 - 2 * eps))
        f = lambda psi: max(0.0, 1 - (1 - np.cos(psi)) / (2 * eps)) ** 1.5 * np.cos(psi)  # noqa: E731
        return quad(f, -lim, lim)[0] / (2 * np.pi)

    def residual(delta):
        eps = 0.5 * (1 - pd / (2 * delta))
        qmax = kn * (delta - pd / 2) ** 1.5
        return g.n_balls * qmax * jr(eps) - load

    delta = brentq(residual, pd / 2 + 1e-12, 1e-3)
    return delta, kn * (delta - pd / 2) ** 1.5


@pytest.mark.parametrize("pd_um, load", [(10, 100), (10, 500), (10, 1000), (0, 500)])
def test_load_zone_integral_with_clearance(pd_um, load):
    """Against the continuous load-zone integral (Harris ch. 7): delta_r within 2 %, Q_max
    within 5 % with a ball on the load line (the discrete and continuous forms differ by
    up to 1.1 % in delta_r; Q_max with few loaded balls deviates more)."""
    g = replace(G6003, clearance_m=pd_um * 1e-6)
    delta, qmax = _continuous_solution(g, load)
    s = radial_load_distribution(g, load)
    assert -s.inner_xy_m[1] == pytest.approx(delta, rel=0.02)
    assert s.inner_contact_n.max() == pytest.approx(qmax, rel=0.05)


def test_deflection_scales_with_two_thirds_power():
    """At zero clearance the linearised problem is homogeneous: delta(1000 N) / delta(100 N)
    = 10^(2/3) = 4.642 (docs/model.md §4). The solver uses the exact contact geometry
    (centre distances, not delta cos psi), which adds a relative term of order delta_r / Dw
    (16 um / 4.76 mm = 3e-3 at 1000 N): tolerance 1e-3."""
    g = _zero_clearance(G6003)
    d100 = -radial_load_distribution(g, 100.0).inner_xy_m[1]
    d1000 = -radial_load_distribution(g, 1000.0).inner_xy_m[1]
    assert d1000 / d100 == pytest.approx(10 ** (2 / 3), rel=1e-3)


def test_centrifugal_force_raises_outer_loads():
    """At 530 Hz (cage 216.46 Hz) the centrifugal force (docs/model.md §4-5) raises delta_r
    at 100 N, Pd = 0 from 3.49 to 3.88 um and Q_o,max from 43.8 to 56.6 N (1 %); unloaded balls keep
    Q_o = F_c = 10.68 N."""
    s = radial_load_distribution(_zero_clearance(G6003), 100.0, cage_speed_hz=216.46)
    assert -s.inner_xy_m[1] * 1e6 == pytest.approx(3.88, rel=0.01)
    assert s.outer_contact_n.max() == pytest.approx(56.6, rel=0.01)
    assert s.outer_contact_n.min() == pytest.approx(10.68, rel=0.01)


@pytest.fixture(scope="module")
def cwru_start():
    """The static problem ``build_model`` solves for the CWRU rig (6205-2RS, 29.95 Hz,
    300 N down, gravity, the outer ring on its support), its solution, and how many
    ``least_squares`` solves it took."""
    seen, calls = [], []
    solve, least_squares = model_module.solve_static, quasistatic.least_squares
    mp = pytest.MonkeyPatch()
    mp.setattr(model_module, "solve_static", lambda p: seen.append(p) or solve(p))
    mp.setattr(
        quasistatic, "least_squares", lambda *a, **k: calls.append(1) or least_squares(*a, **k)
    )
    try:
        model = build_model(
            load_plan(ROOT / "configs" / "cwru_6205_1797rpm.yaml").runs[0].scenario()
        )
    finally:
        mp.undo()
    return seen[0], model.static, len(calls)


def test_cwru_start_balances_every_body(cwru_start):
    """Every body of the CWRU rig's start in equilibrium: the inner ring's contact forces
    sum to its load (300 N and its weight), the outer ring's to its support force less its
    weight, each ball's radial contacts to its centrifugal force plus weight. The solver
    stops at ~1e-10 N and rounding is ~1e-12 N (300 N x 1e-16 x 9 balls x conditioning),
    so 1e-8 N (3e-11 of the load) leaves a 100x margin yet fails a solve that stopped at
    the acceptance bound (1e-6 of the load, 3e-4 N)."""
    p, s, _ = cwru_start
    ni = (s.ball_xy_m - s.inner_xy_m) / np.linalg.norm(s.ball_xy_m - s.inner_xy_m, axis=1)[:, None]
    no = (s.ball_xy_m - s.outer_xy_m) / np.linalg.norm(s.ball_xy_m - s.outer_xy_m, axis=1)[:, None]
    on_inner = (s.inner_contact_n[:, None] * ni).sum(0)
    np.testing.assert_allclose(
        on_inner, p.inner_force_n - p.inner_support_n_per_m * s.inner_xy_m, atol=1e-8
    )
    on_outer = (s.outer_contact_n[:, None] * no).sum(0)
    np.testing.assert_allclose(
        p.outer_support_n_per_m * s.outer_xy_m - p.outer_force_n, on_outer, atol=1e-8
    )
    e = s.ball_xy_m / np.linalg.norm(s.ball_xy_m, axis=1)[:, None]
    radial = s.outer_contact_n * (no * e).sum(1) - s.inner_contact_n * (ni * e).sum(1)
    np.testing.assert_allclose(radial, p.centrifugal_n + e @ p.ball_weight_n, atol=1e-8)
    assert np.hypot(*p.inner_force_n) == pytest.approx(300.0 + 0.42, abs=0.05)  # load + ring


def test_cwru_start_deflections_follow_the_ring_approach(cwru_start):
    """Harris ch. 7's compatibility of rigid rings: a ball on its radial line ``e``
    touching both races is pressed by ``delta_i + delta_o = (c_i - c_o) . e - Pd/2`` (the
    inner ring's approach relative to the outer ring along the ball's line, less Pd/2 =
    R_o - R_i - D_w), each ``delta = (Q/K)^(2/3)`` (Hertz). That is first order in the ring
    offsets ``c``; the exact distances add ``(c x e)^2 / 2 rho`` for each ring (3 nm for
    the balls beside the load line here), kept in the expected value. What remains is of
    fourth order (~1e-15 m) and the solver's ~1e-10 N residual (~1e-14 m): 1e-12 m of a
    4.5-7.4 um deflection. The largest ball load against Harris's discrete rigid-ring
    equation ``F = sum K_n (delta_r cos psi - Pd/2)^1.5 cos psi`` solved for ``delta_r``
    (series constant ``K_n``; Z Q_max / F = 5.2 at this clearance, against Stribeck's 4.37
    at none), 0.5 %: the centrifugal force (0.23 N) the rigid form leaves out is 0.13 % of
    that ball's 174 N, the second-order geometry 0.07 % of its deflection."""
    p, s, _ = cwru_start
    e = s.ball_xy_m / np.linalg.norm(s.ball_xy_m, axis=1)[:, None]
    rho_i = np.linalg.norm(s.ball_xy_m - s.inner_xy_m, axis=1)
    rho_o = np.linalg.norm(s.ball_xy_m - s.outer_xy_m, axis=1)
    both = s.inner_contact_n > 0
    assert both.sum() == 3  # the ball on the load line and its two neighbours
    half_pd = p.outer_race_radius_m - p.inner_race_radius_m - 2 * p.ball_radius_m
    harris = e @ (s.inner_xy_m - s.outer_xy_m) - half_pd

    def across(c):
        return e[:, 0] * c[1] - e[:, 1] * c[0]

    exact = (
        harris + across(s.outer_xy_m) ** 2 / (2 * rho_o) - across(s.inner_xy_m) ** 2 / (2 * rho_i)
    )
    pressed = (s.inner_contact_n / p.inner_hertz_n_m15) ** (2 / 3) + (
        s.outer_contact_n / p.outer_hertz_n_m15
    ) ** (2 / 3)
    np.testing.assert_allclose(pressed[both], exact[both], rtol=0, atol=1e-12)
    assert abs(s.inner_xy_m[0]) < 1e-12  # symmetric about the load line
    load = np.hypot(*p.inner_force_n)
    psi = np.arctan2(e[:, 1], e[:, 0]) + np.pi / 2  # from the load line (down)
    kn = series_constant(p.inner_hertz_n_m15, p.outer_hertz_n_m15)

    def harris_balance(delta_r):
        return (
            kn * np.maximum(delta_r * np.cos(psi) - half_pd, 0) ** 1.5 * np.cos(psi)
        ).sum() - load

    delta_r = brentq(harris_balance, half_pd, 1e-3)
    q_max = kn * (delta_r - half_pd) ** 1.5
    print(
        s.inner_contact_n.max() / q_max - 1,
        np.abs(pressed[both] - exact[both]).max(),
        np.abs(pressed[both] - harris[both]).max(),
    )
    assert s.inner_contact_n.max() == pytest.approx(q_max, rel=5e-3)


def test_cwru_start_takes_the_joint_solve(cwru_start):
    """The CWRU rig's start converges in the second joint solve, from balanced balls (the
    first, from balls seated on the outer race, misses; before the balanced start it ran
    the nested fallback after it: 3 solves and 9x the time, scripts/bench_start.py)."""
    _, s, calls = cwru_start
    assert calls == 2
    assert s.residual_n < 1e-8


def _joint_residual_by_arrays(u_um, p, e, push, r_mid):
    """The balances as numpy array expressions (the form ``_joint_residual`` had before it
    was compiled), the reference the compiled loop must equal."""
    inner_xy, outer_xy = u_um[:2] * 1e-6, u_um[2:4] * 1e-6
    balls = (r_mid + u_um[4:] * 1e-6)[:, None] * e
    qi, qo, ni, no = quasistatic._contacts(balls, inner_xy, outer_xy, p)
    f_inner = p.inner_force_n - p.inner_support_n_per_m * inner_xy - (qi[:, None] * ni).sum(0)
    f_outer = p.outer_force_n - p.outer_support_n_per_m * outer_xy + (qo[:, None] * no).sum(0)
    f_balls = qo * quasistatic._dot(no, e.T) - qi * quasistatic._dot(ni, e.T) - push
    return np.concatenate([f_inner, f_outer, f_balls])


def test_the_compiled_balances_equal_the_array_formula_bit_for_bit(cwru_start):
    """The static start decides every record's realisation to its last bits (the model is
    chaotic), so compiling the balances must not move a single one: the compiled residual
    against the array form at 500 states around the CWRU start (ring offsets and ball radii
    within +-30 um, many balls off both races), and a ball's own balance against the array
    form's at each of them, exactly equal."""
    p, s, _ = cwru_start
    psi = np.asarray(p.ball_angles_rad, dtype=float)
    e = np.stack([np.cos(psi), np.sin(psi)], axis=1)
    push = p.centrifugal_n + quasistatic._dot(e, p.ball_weight_n)
    r_mid = 0.5 * (p.inner_race_radius_m + p.outer_race_radius_m)
    start = np.concatenate(
        [s.inner_xy_m * 1e6, s.outer_xy_m * 1e6, (np.hypot(*s.ball_xy_m.T) - r_mid) * 1e6]
    )
    rng = np.random.default_rng(7)
    for _ in range(500):
        u = start + rng.uniform(-30.0, 30.0, start.shape)
        compiled = quasistatic._joint_residual(u, p, e, push, r_mid)
        np.testing.assert_array_equal(compiled, _joint_residual_by_arrays(u, p, e, push, r_mid))
        j = int(rng.integers(len(psi)))
        r = r_mid + u[4 + j] * 1e-6
        qi, qo, ni, no = quasistatic._contacts(r * e[j], u[:2] * 1e-6, u[2:4] * 1e-6, p)
        # the dot products written out, as the package writes them (quasistatic._dot): a
        # BLAS `@` sums in its CPU's own way (with fused multiply-adds on AVX-512)
        along_o = no[0] * e[j, 0] + no[1] * e[j, 1]
        along_i = ni[0] * e[j, 0] + ni[1] * e[j, 1]
        by_arrays = float(qo * along_o - qi * along_i - push[j])
        races = quasistatic._races(p)
        compiled_ball = quasistatic._ball_balance(r, *e[j], *(u[:4] * 1e-6), push[j], races)
        assert compiled_ball == by_arrays
