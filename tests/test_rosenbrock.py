"""The linearly implicit ROS34PW2 integrator (``simulation.method: ros34pw2``): its
coefficients, its structured Jacobian and linear solves, and its trajectories against the
Dormand-Prince reference."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_scenario
from scipy.integrate import solve_ivp

from bearing_cli import arrow, contact_jacobian, kernel, rosenbrock
from bearing_cli.channels import STATE
from bearing_cli.layout import CAGE, CONTACT_CAGE, FIRST_BALL_BODY, OUTER_RING
from bearing_cli.scenario import ScenarioError, scenario_from_dict
from bearing_cli.simulation import build_model, integrate_model, simulate

LOADED = {"radial_load_n": 300.0, "unbalance_n": 20.0}


def _ros_step(f, jac, y, h):
    """One ROS34PW2 step in the transformed form the compiled integrator uses, with the
    module's coefficients, in plain numpy (``jac``: any matrix, the W of a W-method)."""
    lhs = np.eye(len(y)) / (h * rosenbrock.GAMMA) - jac
    u = []
    for s in range(rosenbrock.N_STAGES):
        stage = y + sum(rosenbrock.A[s, m] * u[m] for m in range(s))
        rhs = f(stage) + sum(rosenbrock.C[s, m] / h * u[m] for m in range(s))
        u.append(np.linalg.solve(lhs, rhs))
    y_new = y + sum(rosenbrock.M[s] * u[s] for s in range(rosenbrock.N_STAGES))
    err = sum(rosenbrock.E[s] * u[s] for s in range(rosenbrock.N_STAGES))
    return y_new, err


def _van_der_pol(y):
    return np.array([y[1], (1.0 - y[0] ** 2) * y[1] - y[0]])


def _van_der_pol_jacobian(y):
    return np.array([[0.0, 1.0], [-2.0 * y[0] * y[1] - 1.0, 1.0 - y[0] ** 2]])


@pytest.mark.parametrize("jacobian", ["exact", "zero", "half"])
def test_third_order_with_any_jacobian(jacobian):
    """ROS34PW2 is a W-method: order 3 whatever matrix stands for the Jacobian (Rang &
    Angermann 2005), which is what lets the bearing's W keep only the stiff force laws.
    On the van der Pol oscillator (mu = 1) over 1 s, halving the step divides the global
    error by 2^3 = 8: the observed order lies within 3 +- 0.3 (the asymptotic range is
    reached at these steps; a wrong coefficient in the transformed tableau drops it to 2
    or less), and the embedded solution's local error is O(h^3), so the estimate shrinks
    by 2^3 per halving too (within 8 +- 30 %)."""
    w = {
        "exact": _van_der_pol_jacobian,
        "zero": lambda y: np.zeros((2, 2)),
        "half": lambda y: 0.5 * _van_der_pol_jacobian(y),
    }[jacobian]
    y0 = np.array([2.0, 0.0])
    ref = solve_ivp(lambda t, y: _van_der_pol(y), (0, 1), y0, rtol=1e-13, atol=1e-13).y[:, -1]
    errors, estimates = [], []
    for n in (20, 40, 80):
        y, h = y0.copy(), 1.0 / n
        for step in range(n):
            y, err = _ros_step(_van_der_pol, w(y), y, h)
            if step == 0:
                estimates.append(np.abs(err).max())
        errors.append(np.abs(y - ref).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 3.0) < 0.3), orders
    ratios = np.array(estimates[:-1]) / np.array(estimates[1:])
    assert np.all(np.abs(ratios / 8.0 - 1.0) < 0.3), ratios


def test_coefficients_are_the_tableau_transformed_exactly():
    """``a = alpha Gamma^-1``, ``c = diag(1/gamma) - Gamma^-1``, ``m = b Gamma^-1`` and
    ``m - m^ = (b - b^) Gamma^-1`` of the published doubles, computed at 50 digits (mpmath)
    and rounded once: each coefficient is that double exactly, so no CPU's BLAS kernel
    enters them (LAPACK's inverse had left ~1e-16 above the diagonal and moved a_21 = 2 by
    one ulp). The mpmath value is within 1e-50 of the exact rational one, far inside half
    an ulp."""
    import mpmath

    mpmath.mp.dps = 50
    r = rosenbrock
    gamma_inv = mpmath.matrix(r._GAMMA.tolist()) ** -1
    n = r.N_STAGES

    def rounded(matrix) -> np.ndarray:
        return np.array(
            [[float(matrix[i, j]) for j in range(matrix.cols)] for i in range(matrix.rows)]
        )

    a = rounded(mpmath.matrix(r._ALPHA.tolist()) * gamma_inv)
    c = rounded(mpmath.diag([1 / mpmath.mpf(r._GAMMA[i, i]) for i in range(n)]) - gamma_inv)
    m = rounded(mpmath.matrix([r._B.tolist()]) * gamma_inv)[0]
    b_minus_b_hat = [mpmath.mpf(b) - mpmath.mpf(bh) for b, bh in zip(r._B, r._B_HAT, strict=True)]
    e = rounded(mpmath.matrix([b_minus_b_hat]) * gamma_inv)[0]
    np.testing.assert_array_equal(r.A, a)
    np.testing.assert_array_equal(r.C, c)
    np.testing.assert_array_equal(r.M, m)
    np.testing.assert_array_equal(r.E, e)
    assert r.A[1, 0] == 2.0 and not np.triu(r.A).any() and not np.triu(r.C, 1).any()


def test_l_stable_and_stiffly_accurate():
    """L-stability is what damps the ball's contact modes instead of resolving them: the
    stability function R(z) = 1 + b^T (I - z (alpha + Gamma))^-1 z 1 vanishes at
    z -> -inf (to the rounding of the 17-digit coefficients) and |R(iy)| <= 1 on the
    imaginary axis."""
    total = rosenbrock._ALPHA + rosenbrock._GAMMA

    def stability(z):
        k = np.linalg.solve(np.eye(4) - z * total, z * np.ones(4))
        return 1.0 + rosenbrock._B @ k

    assert abs(stability(-1e12)) < 1e-8
    assert all(abs(stability(1j * y)) <= 1.0 + 1e-12 for y in np.geomspace(1e-3, 1e3, 61))


@pytest.fixture(scope="module")
def loaded_state():
    """The 6003 at 530 Hz under 300 N and a 20 N unbalance, 0.5 ms after the quasi-static
    start (every ball on both races, unloaded ones on their centrifugal force), with the cage
    shifted by its pocket play plus 2 um so that balls press on their pockets."""
    model = build_model(make_scenario(operating=LOADED))
    lay = model.layout
    idx = np.arange(lay.n_state)
    raw = integrate_model(model, 5e-4, 5e-4, 1e-4, 1, np.full(idx.shape, STATE), idx)
    y = raw.y_final.copy()
    y[lay.pos(CAGE, 0)] += model.params.pockets.clearance_m + 2e-6
    work = kernel.new_workspace(lay.n_balls)
    f = np.zeros(lay.n_state)
    kernel.rhs(0.0, y, model.params, f, work)
    return model, y, work


def _finite_difference(model, y):
    """Structural stiffness ``-dF/dq`` and damping ``-dF/dq'`` of the kernel's forces by
    central differences (1e-10 m, 1e-6 m/s: truncation and rounding both below 1e-6 of
    the contact terms)."""
    p, lay = model.params, model.layout
    nd = lay.n_dof
    work = kernel.new_workspace(lay.n_balls)
    f = np.zeros(lay.n_state)

    def force(yy):
        kernel.rhs(0.0, yy, p, f, work)
        return f[nd:] * p.bodies.mass

    out = []
    for offset, eps in ((0, 1e-10), (nd, 1e-6)):
        m = np.zeros((nd, nd))
        for i in range(nd):
            yp, ym = y.copy(), y.copy()
            yp[offset + i] += eps
            ym[offset + i] -= eps
            m[:, i] = -(force(yp) - force(ym)) / (2 * eps)
        m[2, :] = m[:, 2] = 0.0  # the prescribed inner-ring rotation
        out.append(m)
    return out


def test_jacobian_holds_the_stiff_part_of_the_forces(loaded_state):
    """The W of the implicit method against the kernel's Jacobian by finite differences:
    what it leaves out must be non-stiff. The largest eigenvalue of M^-1 K is ~2.6e11 s^-2
    here (ball modes near 80 kHz); that of the part left out stays below 2e-3 of it (its
    frequencies below 1/20 of the ball modes', ~3 kHz: an explicit stage integrates them
    at any step the recorded band allows). It is ~1.3e-3, mostly the pocket damping's
    dependence on the cage angle (the pocket's speed turns with it; a non-symmetric term
    the arrow form leaves out), then the race geometric stiffness Q/d, the traction's
    dependence on the normal force and the entrainment speed. The damping's remainder is
    below 1e-3 as well. Every loaded ball's normal stiffness (largest eigenvalue of its 2x2
    block) and spin damping agree to 1e-3 (1e-5 without a pocket contact; the finite
    differences are good to ~1e-6), and the pocket contacts' ball-cage stiffness to 0.5 %
    of its largest entry (that damping term again: it makes the kernel's block
    non-symmetric by ~0.3 %)."""
    model, y, work = loaded_state
    lay = model.layout
    keep = [i for i in range(lay.n_dof) if i != 2]
    inv_m = 1.0 / model.params.bodies.mass[keep][:, None]
    jac = contact_jacobian.new_jacobian(lay)
    contact_jacobian.assemble(y, model.params, work, jac)
    k = contact_jacobian.dense(jac.stiffness, lay)
    c = contact_jacobian.dense(jac.damping, lay)
    k_fd, c_fd = _finite_difference(model, y)

    def rho(m):
        return np.abs(np.linalg.eigvals(inv_m * m[np.ix_(keep, keep)])).max()

    assert rho(k_fd - k) < 2e-3 * rho(k_fd)
    assert rho(c_fd - c) < 1e-3 * rho(c_fd)
    pockets = 0
    for j in range(lay.n_balls):
        xy = [lay.pos(FIRST_BALL_BODY + j, d) for d in (0, 1)]
        spin = lay.pos(FIRST_BALL_BODY + j, 2)
        np.testing.assert_allclose(
            np.linalg.eigvalsh(k[np.ix_(xy, xy)]).max(),
            np.linalg.eigvals(k_fd[np.ix_(xy, xy)]).real.max(),
            rtol=1e-3,
        )
        np.testing.assert_allclose(c[spin, spin], c_fd[spin, spin], rtol=1e-3)
        if work[CONTACT_CAGE, j] > 0:
            pockets += 1
            cage = [lay.pos(CAGE, d) for d in (0, 1, 2)]
            block = k_fd[np.ix_(xy, cage)]
            np.testing.assert_allclose(k[np.ix_(xy, cage)], block, atol=5e-3 * np.abs(block).max())
    assert pockets >= 1


def test_arrow_solve_matches_a_dense_solve(loaded_state):
    """Block elimination (per-ball 3x3 blocks, Schur complement on the hub) solves
    ``(M + g C + g^2 K) x = r`` as a dense solver does, to 1e-10 relative (the matrix's
    condition number at g = 1e-5 s is ~1e4), and ``arrow.multiply`` is the dense product."""
    model, y, work = loaded_state
    lay = model.layout
    z = lay.n_balls
    jac = contact_jacobian.new_jacobian(lay)
    contact_jacobian.assemble(y, model.params, work, jac)
    g = 1e-5
    dense = (
        np.diag(model.params.bodies.mass)
        + g * contact_jacobian.dense(jac.damping, lay)
        + g * g * contact_jacobian.dense(jac.stiffness, lay)
    )
    keep = [i for i in range(lay.n_dof) if i != 2]
    rng = np.random.default_rng(3)
    r = rng.standard_normal(lay.n_dof)
    fac = arrow.new_factor(lay)
    arrow.factor(model.params.bodies.mass, jac, g, fac)
    x = r.copy()
    arrow.solve(fac, x, z)
    expected = np.linalg.solve(dense[np.ix_(keep, keep)], r[keep])
    np.testing.assert_allclose(x[keep], expected, rtol=1e-10, atol=1e-10 * np.abs(expected).max())
    product = np.zeros(lay.n_dof)
    arrow.multiply(jac.stiffness, r, product, z)
    k = contact_jacobian.dense(jac.stiffness, lay)
    np.testing.assert_allclose(product, k @ r, rtol=1e-12, atol=1e-12 * np.abs(k @ r).max())


def test_arrow_solve_with_a_housing():
    """The same with a housing body (three more hub DoFs, coupled to the outer ring)."""
    sc = make_scenario(
        operating=LOADED,
        structure={
            "housing": {
                "mass_kg": 2.0,
                "inertia_kg_m2": 0.01,
                "support": {"stiffness_x_n_per_m": 2e7, "stiffness_y_n_per_m": 2e7},
            }
        },
    )
    model = build_model(sc)
    lay = model.layout
    work = kernel.new_workspace(lay.n_balls)
    kernel.rhs(0.0, model.y0, model.params, np.zeros(lay.n_state), work)
    jac = contact_jacobian.new_jacobian(lay)
    contact_jacobian.assemble(model.y0, model.params, work, jac)
    g = 1e-5
    k = contact_jacobian.dense(jac.stiffness, lay)
    h = lay.pos(lay.housing_body, 0)
    assert k[lay.pos(OUTER_RING, 0), h] < 0 < k[h, h]
    dense = (
        np.diag(model.params.bodies.mass) + g * contact_jacobian.dense(jac.damping, lay) + g * g * k
    )
    keep = [i for i in range(lay.n_dof) if i != 2]
    r = np.random.default_rng(4).standard_normal(lay.n_dof)
    fac = arrow.new_factor(lay)
    arrow.factor(model.params.bodies.mass, jac, g, fac)
    x = r.copy()
    arrow.solve(fac, x, lay.n_balls)
    expected = np.linalg.solve(dense[np.ix_(keep, keep)], r[keep])
    np.testing.assert_allclose(x[keep], expected, rtol=1e-10, atol=1e-10 * np.abs(expected).max())


SPAN_S = 1.5e-3
N_REC = 31


def _trajectory(method, rtol, scenario=None):
    sc = scenario or make_scenario(operating=LOADED)
    sc.simulation.method = method
    sc.simulation.rtol = rtol
    model = build_model(sc)
    idx = np.arange(model.layout.n_state)
    raw = integrate_model(
        model, SPAN_S, 0.0, SPAN_S / (N_REC - 1), N_REC, np.full(idx.shape, STATE), idx
    )
    assert raw.status == 0
    return model, raw


def test_converges_to_the_reference_trajectory():
    """Over 1.5 ms from the quasi-static start (before the chaotic cage-pocket dynamics
    amplify differences, errors grow ~e-fold per 0.3 ms), ROS34PW2 follows Dormand-Prince
    at rtol 1e-10, recorded through its Hermite dense output at 31 instants: the ring
    centres within 2e-11 m at rtol 1e-8 (contact deflections are ~1e-6 m), and tightening
    rtol 10x shrinks the error by 10x within a factor 3 (the error follows the tolerance
    proportionally, as the step control intends)."""
    model, ref = _trajectory("dopri5", 1e-10)
    lay = model.layout
    rings = [lay.pos(b, k) for b in (0, 1) for k in (0, 1)]
    errors = []
    for rtol in (1e-7, 1e-8):
        _, raw = _trajectory(rosenbrock.NAME, rtol)
        errors.append(np.abs(raw.values[:, rings] - ref.values[:, rings]).max())
    assert errors[1] < 2e-11
    assert 10 / 3 < errors[0] / errors[1] < 30


def test_method_is_a_scenario_field_and_recorded():
    """``simulation.method`` picks the integrator; the record's parameters name it
    (``integrator``, also at the default ``auto``, resolved by the sensor rate: dopri5 at
    this 100 kHz, where the scenario dump leaves it out), and an unknown method is rejected
    naming the field and the allowed values."""
    sc = make_scenario(simulation={"duration_s": 0.002, "warmup_s": 0.001, "method": "ros34pw2"})
    result = simulate(sc)
    assert result.parameters["scenario"]["simulation"]["method"] == "ros34pw2"
    assert result.parameters["integrator"] == "ros34pw2"
    assert result.diagnostics.accepted_steps > 0
    default = make_scenario(simulation={"duration_s": 0.002, "warmup_s": 0.001})
    assert default.simulation.method == "auto"
    assert default.integrator_method == "dopri5"
    assert "method" not in default.model_dump(mode="json")["simulation"]
    assert simulate(default).parameters["integrator"] == "dopri5"
    with pytest.raises(ScenarioError, match="simulation.method"):
        scenario_from_dict(
            {
                "bearing": "6003",
                "operating": {"shaft_speed_hz": 530.0},
                "simulation": {"duration_s": 0.01, "method": "rk4"},
            }
        )


def test_step_shrinks_into_an_impact_and_grows_back():
    """The impact of tests/test_force_terms.py (ball 0 thrown at the outer race at 2 m/s,
    rings and cage held, no traction) integrated by ros34pw2 at rtol 1e-7: the step control
    shrinks the step into the ~10 us contact (smallest accepted step below 1 us; measured
    2.5e-8 s at the first touch), grows it back in the free flight after it (last step
    above 5x the smallest; measured 1.3e-6 s), and the rebound speed is Hunt and Crossley's
    e = 0.78854 of the impact speed within 5e-5 as for dopri5 (measured error 5e-6: the
    step control resolves the contact instead of damping it away)."""
    from dataclasses import replace

    from conftest import replace_params
    from test_force_terms import _hunt_crossley_restitution, _press, _quiet
    from test_force_terms import model as force_model

    from bearing_cli.layout import Surface

    model = force_model.__wrapped__()
    lay = model.layout
    fixed = np.array(model.params.bodies.inv_mass)
    fixed[:9] = 0.0
    p = replace_params(_quiet(model), bodies__inv_mass=fixed, races__traction_coefficient=0.0)
    y0, e = _press(model, Surface.OUTER_RACE, -1e-6, rate=2.0)
    m = replace(model, params=p, y0=y0)
    m.scenario.simulation.rtol = 1e-7
    m.scenario.simulation.method = rosenbrock.NAME
    b = FIRST_BALL_BODY
    idx = np.array([lay.pos(b, 0), lay.pos(b, 1), lay.vel(b, 0), lay.vel(b, 1)])
    raw = integrate_model(m, 4e-5, 0.0, 1e-7, 400, np.full(4, STATE), idx)
    assert raw.status == 0
    seat = model.geometry.outer_race_radius_m - model.geometry.ball_radius_m
    pos = raw.values[:, :2] @ e - seat
    vel = raw.values[:, 2:] @ e
    free = np.flatnonzero((pos < -0.3e-6) & (vel < 0))
    assert free.size > 20
    rebound = -np.median(vel[free[:20]])
    print(
        f"e = {rebound / 2.0:.7f}; {raw.stats.n_accepted} steps,"
        f" smallest {raw.stats.min_step:.2e} s, last {raw.stats.h_last:.2e} s"
    )
    assert raw.stats.min_step < 1e-6
    assert raw.stats.h_last > 5 * raw.stats.min_step
    assert rebound / 2.0 == pytest.approx(_hunt_crossley_restitution(0.4), abs=5e-5)
