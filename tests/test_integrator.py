"""The compiled Dormand-Prince integrator against scipy's solve_ivp on the same equations."""

import numpy as np
import pytest
from conftest import make_scenario, replace_params
from scipy.integrate import solve_ivp

from bearing_cli.channels import STATE
from bearing_cli.layout import CAGE, FIRST_BALL_BODY, INNER_RING, OUTER_RING
from bearing_cli.simulation import build_model, integrate_model, rhs_python, tolerances

SPAN_S = 1.5e-3
N_REC = 31


def _observed(model):
    lay = model.layout
    return np.array(
        [
            lay.pos(INNER_RING, 0),
            lay.pos(INNER_RING, 1),
            lay.pos(OUTER_RING, 0),
            lay.pos(OUTER_RING, 1),
            lay.pos(FIRST_BALL_BODY, 0),
            lay.pos(FIRST_BALL_BODY, 1),
            lay.vel(CAGE, 2),
            lay.vel(FIRST_BALL_BODY, 2),
        ]
    )


@pytest.fixture(scope="module")
def reference():
    """solve_ivp (DOP853, rtol 1e-11) on the un-compiled right-hand side (``uncompiled_rhs``),
    6003 at 530 Hz, 300 N radial load and 20 N unbalance, 1.5 ms from the quasi-static
    start, where every ball, ring and cage contact is active."""
    sc = make_scenario(operating={"radial_load_n": 300.0, "unbalance_n": 20.0})
    model = build_model(sc)
    atol, _ = tolerances(model.layout, 1e-11)
    t_eval = np.linspace(0.0, SPAN_S, N_REC)
    sol = solve_ivp(
        rhs_python(model),
        (0.0, SPAN_S),
        model.y0,
        method="DOP853",
        rtol=1e-11,
        atol=atol,
        t_eval=t_eval,
    )
    assert sol.success
    return model, sol.y[_observed(model)].T


def _compiled(model, rtol):
    model.scenario.simulation.rtol = rtol
    idx = _observed(model)
    raw = integrate_model(
        model, SPAN_S, 0.0, SPAN_S / (N_REC - 1), N_REC, np.full(idx.shape, STATE), idx
    )
    assert raw.status == 0
    return raw.values


def _errors(model, ref, values):
    ring = np.abs(values[:, :4] - ref[:, :4]).max()  # m
    ball = np.abs(values[:, 4:6] - ref[:, 4:6]).max()  # m
    speed = np.abs(values[:, 6:] - ref[:, 6:]).max() / np.abs(ref[:, 6:]).max()
    return ring, ball, speed


def test_agrees_with_solve_ivp(reference):
    """At rtol 1e-9 the compiled integrator follows solve_ivp's DOP853 (rtol 1e-11) to
    1e-11 m on ring and ball centres (contact deflections are ~1e-6 m: 1e-5 of them) and
    1e-8 relative on cage and ball speeds over 1.5 ms. Both integrate the same right-hand
    side; the bound is what the tolerances allow, before the chaotic cage-pocket
    dynamics (errors grow ~e-fold per 0.3 ms) amplify the differences."""
    model, ref = reference
    ring, ball, speed = _errors(model, ref, _compiled(model, 1e-9))
    print(f"rtol 1e-9: ring {ring:.2e} m, ball {ball:.2e} m, speed {speed:.2e}")
    assert ring < 1e-11
    assert ball < 1e-11
    assert speed < 1e-8


def test_converges_as_tolerance_tightens(reference):
    """The error against the reference falls as rtol is tightened (1e-4 -> 1e-6 -> 1e-8):
    at least 3x per two decades (a 5th-order method with a PI controller gains ~2.5x per
    decade on a smooth problem; contact switching costs some of it)."""
    model, ref = reference
    errs = [sum(_errors(model, ref, _compiled(model, rtol))[:2]) for rtol in (1e-4, 1e-6, 1e-8)]
    print("position errors (m):", ", ".join(f"{e:.2e}" for e in errs))
    assert errs[1] < errs[0] / 3
    assert errs[2] < errs[1] / 3


def test_rhs_overwrites_its_output():
    """The integrator reuses its stage arrays: the right-hand side must write every entry
    of ``dydt``, whatever the array held before (bit-identical results)."""
    from bearing_cli.kernel import new_workspace, rhs

    model = build_model(make_scenario(operating={"unbalance_n": 10.0}))
    contact = new_workspace(model.layout.n_balls)
    clean = np.zeros(model.layout.n_state)
    dirty = np.full(model.layout.n_state, 1e30)
    rhs(0.0, model.y0, model.params, clean, contact)
    rhs(0.0, model.y0, model.params, dirty, contact)
    assert np.array_equal(clean, dirty)


def test_non_finite_state_stops_with_time_and_reason():
    """A right-hand side that turns non-finite (here a NaN load put into the kernel
    parameters) must stop the run with a SimulationError that says when and why, never a
    record of garbage."""
    from bearing_cli.result import SimulationError
    from bearing_cli.simulation import simulate_model

    model = build_model(make_scenario())
    model.params = replace_params(model.params, loads__load_x_n=float("nan"))
    with pytest.raises(SimulationError, match=r"diverged at t = .*non-finite") as info:
        simulate_model(model)
    assert info.value.time_s is not None


def test_overload_is_refused_as_bad_input():
    """Loads that would press a ball beyond the elastic range (0.02 Dw) are refused before
    integrating, naming the operating fields."""
    from bearing_cli.scenario import ScenarioError

    with pytest.raises(ScenarioError, match="operating.*radial 1e\\+06 N"):
        build_model(make_scenario(operating={"radial_load_n": 1e6}))


@pytest.mark.parametrize(
    "faults",
    [
        [],
        [{"kind": "local_defect", "surface": "outer_race", "position_deg": 270, "width_mm": 1}],
        [{"kind": "local_defect", "surface": "ball", "ball_index": 0, "width_mm": 0.5}],
        [{"kind": "roughness", "surface": "outer_race", "max_deviation_um": 0.5}],
    ],
    ids=["healthy", "outer-defect", "ball-defect", "roughness"],
)
def test_outer_only_evaluation_gives_the_outer_ring_exactly(faults):
    """At the recording instants the integrator evaluates only the forces on the outer ring
    when only its accelerations are recorded: they must equal the full right-hand side's
    to the last bit, along a trajectory that crosses defect edges (every 0.1 ms of 3 ms)."""
    from bearing_cli.kernel import new_workspace, rhs

    model = build_model(make_scenario(operating={"unbalance_n": 20.0}, faults=faults))
    lay = model.layout
    idx = np.arange(lay.n_state)
    raw = integrate_model(model, 3e-3, 0.0, 1e-4, 31, np.full(idx.shape, STATE), idx)
    contact = new_workspace(lay.n_balls)
    for y in raw.values:
        full = np.zeros(lay.n_state)
        part = np.zeros(lay.n_state)
        rhs(0.0, y, model.params, full, contact)
        rhs(0.0, y, model.params, part, contact, True)
        for k in (0, 1):
            assert part[lay.vel(OUTER_RING, k)] == full[lay.vel(OUTER_RING, k)]


@pytest.mark.parametrize(
    "bearing",
    [
        "6205-2RS",
        {
            "n_balls": 18,
            "ball_diameter_mm": 6.0,
            "pitch_diameter_mm": 60.0,
            "bore_mm": 45.0,
            "outer_diameter_mm": 75.0,
            "width_mm": 16.0,
            "clearance_um": 5.0,
        },
    ],
    ids=["9-balls", "18-balls"],
)
def test_kernel_balances_the_static_loads_for_any_ball_count(bearing):
    """The kernel evaluates the balls in SIMD lanes padded to whole vectors
    (``layout.work_lanes``: 12 and 20 lanes with AVX2), and the padding must carry no
    force: whatever the padding lanes hold, and however many there are (the 16 and 24 of
    the AVX-512 rule), the derivative is bit-identical. At the quasi-static start the
    contact forces balance the radial load along it (the static solver's residual is
    < 1e-3 N; the rings' net force along the load must stay under 1e-2 N; across it the
    start carries the traction the static solution leaves out), for 9 and 18 balls."""
    from bearing_cli.kernel import new_workspace, rhs
    from bearing_cli.layout import BALL_X, BALL_Y, POCKET_COS, work_lanes

    model = build_model(make_scenario(bearing=bearing, operating={"radial_load_n": 500.0}))
    lay = model.layout
    z = lay.n_balls
    dydt = np.zeros(lay.n_state)
    work = new_workspace(z)
    lanes = work_lanes(z)
    assert work.shape[1] == lanes >= z and lanes % 4 == 0
    rhs(0.0, model.y0, model.params, dydt, work)
    other = new_workspace(z)
    other[BALL_X, z:] = 0.7
    other[BALL_Y, z:] = -0.3
    other[POCKET_COS, z:] = 0.5
    moved = np.zeros(lay.n_state)
    rhs(0.0, model.y0, model.params, moved, other)
    assert np.array_equal(dydt, moved)
    wide = np.repeat(new_workspace(z)[:, -1:], max(16, -(-z // 8) * 8), axis=1)
    wide[:, :lanes] = new_workspace(z)  # the extra columns: copies of a padding lane
    padded = np.zeros(lay.n_state)
    rhs(0.0, model.y0, model.params, padded, wide)
    assert np.array_equal(dydt, padded)
    for body in (INNER_RING, OUTER_RING):
        i = lay.vel(body, 1)
        assert abs(dydt[i] * model.params.bodies.mass[i - lay.n_dof]) < 1e-2


def test_dense_output_follows_a_damped_oscillator_between_steps():
    """The outer ring alone on its housing (5.7e7 N/m, 100 N s/m; every other body held
    still, no contact: 1 um within the play) is a damped oscillator at 8.5 kHz with a
    closed-form motion. At rtol 1e-6 the integrator takes ~19 us steps (max_step 20 us),
    a sixth of a period, and 997 samples recorded at instants that fall anywhere inside
    the steps come from the dense output: they follow the closed form within 2e-9 m
    (measured 3.9e-10 m; 2e-9 is five times that): the interpolant is 4th order, and one
    that drops a stage or reads the wrong instant errs by more."""
    from dataclasses import replace

    model = build_model(make_scenario())
    lay, p = model.layout, model.params
    p = replace_params(
        p,
        loads__gravity_x_m_s2=0.0,
        loads__gravity_y_m_s2=0.0,
        loads__load_x_n=0.0,
        loads__load_y_n=0.0,
    )
    y0 = np.zeros(lay.n_state)
    rm = model.geometry.pitch_radius_m
    for j in range(lay.n_balls):
        a = 2 * np.pi * j / lay.n_balls
        y0[lay.pos(FIRST_BALL_BODY + j, 0)] = rm * np.cos(a)
        y0[lay.pos(FIRST_BALL_BODY + j, 1)] = rm * np.sin(a)
    y0[lay.pos(OUTER_RING, 0)] = 1e-6
    m = replace(model, params=p, y0=y0)
    m.scenario.simulation.rtol = 1e-6
    n, span = 997, 1e-3
    idx = np.array([lay.pos(OUTER_RING, 0)])
    raw = integrate_model(m, span, 0.0, span / n, n, np.full(1, STATE), idx)
    assert raw.status == 0
    t = np.arange(n) * span / n
    k, c, mass = 5.7e7, 100.0, p.bodies.mass[lay.pos(OUTER_RING, 0)]
    w = np.sqrt(k / mass)
    zeta = c / (2 * np.sqrt(k * mass))
    wd = w * np.sqrt(1 - zeta**2)
    exact = 1e-6 * np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))
    err = np.abs(raw.values[:, 0] - exact).max()
    print(f"dense output: {err:.2e} m over {raw.stats.n_accepted} steps")
    assert err < 2e-9


def test_the_step_error_norm_gives_error_norms_bits_on_the_padded_workspace():
    """``integrate`` takes the error norm in two loops over its padded workspace
    (``_step_error_norm``: the squared scaled errors vectorised, then their sum in order)
    where it had ``err = h sum(E_i k_i)`` and ``error_norm``: on random stages of the
    paper case's size (78 states, padded to 80) with entries over 12 decades it gives the
    very bits of ``error_norm`` on the unpadded vectors, so the steps, and so the records,
    stay those of the code before it. The padding stays zero, with ``atol`` 1 and ``rtol``
    0, so it adds +0 to the sum; and no two of the workspace's arrays share memory, as
    ``integrate`` declares to LLVM (``DisjointArrays``)."""
    from itertools import combinations

    from bearing_cli import integrator as dp

    n = 78
    w = dp.new_workspace(n, 10)
    n_padded = w.y.shape[0]
    assert n_padded % dp.VECTOR_PAD == 0 and n <= n_padded < n + dp.VECTOR_PAD
    assert all(v.shape == (n_padded,) for v in w[: len(w) - 2])
    assert not any(np.shares_memory(a, b) for a, b in combinations(w, 2))
    assert np.all(w.atol[n:] == 1.0) and np.all(w.rtol[n:] == 0.0)
    rng = np.random.default_rng(12)
    scale = 10.0 ** rng.uniform(-9, 3, n)
    for v in (w.k1, w.k3, w.k4, w.k5, w.k6, w.k7, w.y, w.y_new):
        v[:n] = rng.standard_normal(n) * scale
    atol, rtol = rng.uniform(1e-12, 1e-6, n), np.full(n, 1e-4)
    w.atol[:n], w.rtol[:n] = atol, rtol
    h = 3.1e-7
    k = {i: getattr(w, f"k{i}")[:n] for i in (1, 3, 4, 5, 6, 7)}
    err = h * (
        dp.E1 * k[1] + dp.E3 * k[3] + dp.E4 * k[4] + dp.E5 * k[5] + dp.E6 * k[6] + dp.E7 * k[7]
    )
    expected = dp.error_norm(w.y[:n], w.y_new[:n], err, atol, rtol)
    assert dp._step_error_norm(h, w, n) == expected
    assert np.all(w.err_squared[n:] == 0.0)


@pytest.mark.parametrize("method", ["dopri5", "ark436l2sa", "ros34pw2"])
def test_a_sliver_left_before_the_end_is_stepped_not_called_a_collapse(method):
    """Steps held at ``simulation.max_step_s`` can end a hair short of a piece's end (their
    sum rounds below it): the last step is then the sliver ``t_end - t``, and the step it
    proposes, ten times the sliver, is below ``min_step`` (1e-13 s). That is no collapse:
    the piece is done and the next piece starts from that step and grows it. A run with a
    step cap of 8 us on the CWRU rig failed this way at the end of its third piece; here 50
    steps of 0.1 us end 3 fs short of ``t_end``, for each method."""
    sc = make_scenario(simulation={"method": method, "max_step_s": 1e-7})
    model = build_model(sc)
    t_end = 0.0
    for _ in range(50):
        t_end += 1e-7  # the integrator's own sum of its 50 capped steps
    t_end += 3e-15
    idx = _observed(model)
    raw = integrate_model(model, t_end, 0.0, 1e-7, 1, np.full(idx.shape, STATE), idx)
    assert raw.status == 0, raw.stats
    assert raw.stats.n_accepted == 51
