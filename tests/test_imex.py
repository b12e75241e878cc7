"""ARK4(3)6L[2]SA with the balls' velocity relaxation implicit (``bearing_cli.imex``).

The step's arithmetic (``factor_stages``, ``_stage``, ``_combine``, the compiled functions
``integrate`` runs) is driven here on model problems with closed forms, through a small
Python loop that evaluates the right-hand side: the order of convergence with a coupled
implicit block and an explicit oscillator, the decay of a stiff transient, the stability
function's stiff limit. The CWRU rig is then compared with the Dormand-Prince reference in
a statistic that converges.
"""

from __future__ import annotations

from collections import namedtuple
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import linalg, signal

from bearing_cli import imex
from bearing_cli.layout import FIRST_BALL_DOF
from bearing_cli.scenario import scenario_from_dict
from bearing_cli.simulation import PASSBAND, build_model, simulate_model

CONFIGS = Path(__file__).resolve().parents[1] / "configs"

# a one-ball state: the rings and the cage (FIRST_BALL_DOF DoFs), then the ball's x, y, phi
Z = 1
ND = FIRST_BALL_DOF + 3 * Z
BALL_V = ND + FIRST_BALL_DOF + np.arange(3) * Z  # the ball's velocities in the state
BallVectors = namedtuple("BallVectors", "vx vy vw dx dy dw")


def _phi(t):
    return np.array([np.cos(t), np.sin(2 * t), np.cos(3 * t)])


def _dphi(t):
    return np.array([-np.sin(t), 2 * np.cos(2 * t), -3 * np.sin(3 * t)])


def _problem(g):
    """``v' = -G (v - phi(t)) + phi'(t)`` on the ball's velocities (solution
    ``phi(t) + expm(-G t) (v0 - phi(0))``) and the oscillator ``x'' = -x`` on the inner
    ring's x (solution ``cos t``)."""

    def f(t, y):
        dy = np.zeros_like(y)
        dy[0] = y[ND]
        dy[ND] = -y[0]
        dy[BALL_V] = -g @ (y[BALL_V] - _phi(t)) + _dphi(t)
        return dy

    def exact(t, v0):
        return np.cos(t), _phi(t) + linalg.expm(-g * t) @ (v0 - _phi(0.0))

    return f, exact


def _ball_vectors(zp):
    """The balls' velocity and increment vectors ``_stage`` reads as ``w.vx`` ...
    ``w.dw`` (``imex.Workspace``'s fields), ``zp`` lanes each."""
    return BallVectors(*np.zeros((6, zp)))


def _stage_rows(y_stage, nd, z, zp):
    """The stage's x, y and spin velocities, ``zp`` lanes from each row's first ball
    (``imex._ball_rows``: views)."""
    v0 = nd + FIRST_BALL_DOF
    return tuple(y_stage[v0 + r * z : v0 + r * z + zp] for r in range(3))


def _step(f, t, y, h, g, nd=ND, z=Z):
    """One ARK step from ``y`` at ``t`` with the compiled stage arithmetic; returns the new
    state and the embedded error estimate. ``g``: the one ball's 3x3 block, or the ``z``
    balls' blocks as ``[row, column, ball]`` (``nd`` DoFs)."""
    zp = imex.padded_balls(z)
    st = np.zeros((imex.N_STAGE_ROWS, y.shape[0]))
    y_stage = np.zeros(y.shape[0] + zp - z)
    implicit = np.zeros((imex.N_STAGES, 3, zp))
    blocks = np.zeros((3, 3, zp))  # [row, column, ball], the padding lanes zero
    blocks[:, :, :z] = g[:, :, None] if g.ndim == 2 else g[:, :, :z]
    solve = np.zeros((3, 3, zp))
    w = _ball_vectors(zp)
    st[imex.Y] = y
    st[imex.F0] = f(t, y)
    imex.factor_stages(blocks, h * imex.GAMMA, solve)
    first_velocity = nd + FIRST_BALL_DOF
    for r, v in enumerate((w.vx, w.vy, w.vw)):
        v[:z] = y[first_velocity + r * z : first_velocity + (r + 1) * z]
    sv = _stage_rows(y_stage, nd, z, zp)
    for s in range(1, imex.N_STAGES):
        imex._stage(s, h, st, y_stage, sv, implicit, blocks, solve, w, z)
        st[imex.FIRST_STAGE + s - 1] = f(t + imex.C_NODES[s] * h, y_stage[: y.shape[0]])
    imex._combine(h, st)
    return st[imex.Y_NEW].copy(), st[imex.ERR].copy()


def _solve(g, v0, n_steps, t_end=1.0, block=None, every=1):
    """Errors of position and ball velocities at ``t_end`` after ``n_steps`` steps on the
    problem with block ``g``; the split's block is ``g`` itself, or ``block(y)`` assembled
    at the start and every ``every`` steps (``integrate``'s ``refresh_every``)."""
    f, exact = _problem(g)
    y = np.zeros(2 * ND)
    y[0] = 1.0
    y[BALL_V] = v0
    h = t_end / n_steps
    split = g
    for k in range(n_steps):
        if block is not None and k % every == 0:
            split = block(y)
        y, _ = _step(f, k * h, y, h, split)
    x_ref, v_ref = exact(t_end, v0)
    return abs(y[0] - x_ref), np.max(np.abs(y[BALL_V] - v_ref))


# a coupled, non-symmetric block like M^-1 C of a ball (eigenvalues 4.5-13 1/s)
G_MILD = np.array([[6.0, 2.0, 0.5], [1.0, 8.0, 2.0], [0.3, 3.0, 10.0]])
V0 = np.array([1.5, -0.5, 2.0])


def test_fourth_order_with_a_coupled_implicit_block():
    """With ``h lambda <= 1.3`` (no order reduction) the global error at t = 1 falls as
    ``h^4`` in both parts (Kennedy & Carpenter's ARK4(3)6L[2]SA is of order 4, coupling
    conditions included): the observed order between 20 and 40 steps is within 0.3 of 4
    (the next error term, ``h^5``, is what is left at these steps)."""
    e20 = _solve(G_MILD, V0, 20)
    e40 = _solve(G_MILD, V0, 40)
    for coarse, fine in zip(e20, e40, strict=True):
        order = np.log2(coarse / fine)
        assert 3.7 < order < 4.5, order


def _scaled_block(y):
    """A block that is not the problem's Jacobian: ``G_MILD`` scaled column by column by
    ``1 + v^2 / 4`` at the state where it is assembled."""
    return G_MILD * (1.0 + 0.25 * y[BALL_V] ** 2)


@pytest.mark.parametrize("every", [1, 4, 7])
def test_fourth_order_with_the_block_refreshed_every_k_steps(every):
    """``f_E + f_I = f`` for any ``G``, so a block that is not the problem's Jacobian
    (its columns scaled 1.06-2x by the state where it was assembled) and is refreshed only
    every ``every`` steps leaves the method of order 4: the observed order between 40 and
    80 steps (``h lambda <= 0.65``) is within 0.3 of 4 (measured 3.87-3.88 for 1, 4 and 7;
    3.89 with the exact block)."""
    e40 = _solve(G_MILD, V0, 40, block=_scaled_block, every=every)
    e80 = _solve(G_MILD, V0, 80, block=_scaled_block, every=every)
    for coarse, fine in zip(e40, e80, strict=True):
        order = np.log2(coarse / fine)
        assert 3.7 < order < 4.5, order


def test_embedded_estimate_is_third_order():
    """The local error estimate of one step scales as ``h^4`` (embedded order 3): halving
    ``h`` divides it by 16 within 20 %."""
    f, _ = _problem(G_MILD)
    y = np.zeros(2 * ND)
    y[0] = 1.0
    y[BALL_V] = V0
    errs = [np.max(np.abs(_step(f, 0.0, y, h, G_MILD)[1])) for h in (0.02, 0.01)]
    assert errs[0] / errs[1] == pytest.approx(16.0, rel=0.2)


def _reference_stage(s, h, st, implicit, g, solve, v, nd, z):
    """Stage ``s`` as ``integrate`` computed it before its ball arrays were padded (NumPy,
    the same operations in the same order, so the same bits): the stage's state and the
    implicit part, ``v`` the balls' velocities at the step's start as ``[velocity, ball]``."""
    acc = imex.A_E[s, 0] * st[imex.F0]
    for m in range(1, s):
        acc = acc + imex.A_E[s, m] * st[imex.FIRST_STAGE + m - 1]
    y_stage = st[imex.Y] + h * acc
    v0 = nd + FIRST_BALL_DOF
    sv = y_stage[v0 : v0 + 3 * z].reshape(3, z)  # a view: written below
    d = sv - v
    for m in range(1, s):
        d = d + h * imex.A_DIFF[s, m] * implicit[m, :, :z]
    e = [solve[r, 0, :z] * d[0] + solve[r, 1, :z] * d[1] + solve[r, 2, :z] * d[2] for r in range(3)]
    sv[:] = v + np.array(e)
    part = [-(g[r, 0, :z] * e[0] + g[r, 1, :z] * e[1] + g[r, 2, :z] * e[2]) for r in range(3)]
    return y_stage, np.array(part)


def test_padded_stages_factors_and_fused_error_norm_are_bit_identical():
    """``integrate``'s step arithmetic over the balls padded to ``BALL_PAD`` lanes
    (``factor_stages``, ``_stage_unrolled``: their loops run over the padding, the rows
    of the stage state spill into the next one's first balls) and its fused error norm
    give the very bits of the unpadded arithmetic and of ``_combine`` followed by
    ``integrator.error_norm``: on random stages of nine balls with blocks like the CWRU
    rig's (to 1e6 1/s, at its 11.7 us steps) and a housing after the balls, whose
    velocities the last row must leave as the explicit sums wrote them. So the records
    stay those of the code before."""
    from bearing_cli.integrator import error_norm

    rng = np.random.default_rng(13)
    z, zp = 9, imex.padded_balls(9)
    nd = FIRST_BALL_DOF + 3 * z + 3  # a housing's three DoFs after the balls
    n = 2 * nd
    h = 1.17e-5
    g = np.zeros((3, 3, zp))
    g[:, :, :z] = rng.uniform(-1e5, 1e6, (3, 3, z))  # [row, column, ball]
    solve = np.full((3, 3, zp), np.nan)
    imex.factor_stages(g, h * imex.GAMMA, solve)
    for j in range(z):
        assert np.array_equal(solve[:, :, j], _cofactor_inverse(g[:, :, j], h * imex.GAMMA))
    assert np.array_equal(solve[:, :, z:], np.broadcast_to(np.eye(3)[:, :, None], (3, 3, zp - z)))
    st = rng.standard_normal((imex.N_STAGE_ROWS, n)) * rng.uniform(1e-6, 1e3, n)
    y_stage = np.zeros(n + zp - z)
    implicit = np.zeros((imex.N_STAGES, 3, zp))
    ref_implicit = implicit.copy()
    v0 = nd + FIRST_BALL_DOF
    w = _ball_vectors(zp)
    v = st[imex.Y, v0 : v0 + 3 * z].reshape(3, z)
    for r, vr in enumerate((w.vx, w.vy, w.vw)):
        vr[:z] = v[r]
    sv = _stage_rows(y_stage, nd, z, zp)
    for s in range(1, imex.N_STAGES):
        ref, ref_implicit[s, :, :z] = _reference_stage(s, h, st, ref_implicit, g, solve, v, nd, z)
        imex._stage_unrolled(s, h, st, y_stage, sv, implicit, g, solve, w, z)
        assert np.array_equal(y_stage[:n], ref)
        assert np.array_equal(implicit[:, :, :z], ref_implicit[:, :, :z])
        st[imex.FIRST_STAGE + s - 1] = rng.standard_normal(n) * rng.uniform(1e-6, 1e3, n)
    atol = rng.uniform(1e-10, 1e-6, n)
    rtol = np.full(n, 1e-4)
    fused = st.copy()
    imex._combine(h, st)
    expected = error_norm(st[imex.Y], st[imex.Y_NEW], st[imex.ERR], atol, rtol)
    assert imex._combine_error_norm(h, fused, atol, rtol) == expected
    assert np.array_equal(fused[imex.Y_NEW], st[imex.Y_NEW])


def _cofactor_inverse(g, hg):
    """``(I + hg g)^-1`` by cofactors in ``factor_stages``' order of operations."""
    m = np.eye(3) + hg * g
    m[0, 1], m[0, 2], m[1, 0], m[1, 2], m[2, 0], m[2, 1] = (
        hg * g[[0, 0, 1, 1, 2, 2], [1, 2, 0, 2, 0, 1]]
    )
    c00 = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    c01 = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    c02 = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    inv_det = 1.0 / (m[0, 0] * c00 + m[0, 1] * c01 + m[0, 2] * c02)
    out = np.empty((3, 3))
    out[:, 0] = c00 * inv_det, c01 * inv_det, c02 * inv_det
    out[0, 1] = (m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]) * inv_det
    out[1, 1] = (m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]) * inv_det
    out[2, 1] = (m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]) * inv_det
    out[0, 2] = (m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]) * inv_det
    out[1, 2] = (m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]) * inv_det
    out[2, 2] = (m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]) * inv_det
    return out


def test_stiff_transient_decays():
    """``e' = lambda e`` split as the integrator splits it (implicit ``lambda (e - e_n)``,
    the rest explicit) has the stability function of the ESDIRK: ``|R(z)| <= 1`` on the
    negative real axis from -1e-2 to -1e9 and ``R -> 0`` (L-stable, stiffly accurate):
    a transient with ``h lambda = 1e9`` is gone after one step, to 1e-6 of itself. (The
    explicit method alone holds only to -4.24.)"""
    r = []
    for z in -np.logspace(-2, 9, 45):
        g = np.diag([-z, -z, -z])  # lambda = z, h = 1

        def f_hom(t, y, g=g):
            dy = np.zeros_like(y)
            dy[BALL_V] = -g @ y[BALL_V]
            return dy

        y = np.zeros(2 * ND)
        y[BALL_V] = 1.0
        r.append(_step(f_hom, 0.0, y, 1.0, g)[0][BALL_V[0]])
    r = np.array(r)
    assert np.all(np.abs(r) <= 1.0)
    assert abs(r[-1]) < 1e-6


def test_forced_stiff_relaxation_in_the_bearings_regime():
    """Prothero-Robinson ``v' = -G (v - phi(t)) + phi'(t)`` with ``h lambda = 10..100``
    (the CWRU rig's spin relaxation, 1.2e6 1/s, at its 11.7 us steps: 14): the error at
    t = 1 stays below 1.5e-3 of the unit amplitude at 100 steps and falls at least 2.4x
    per halving of ``h`` (measured 2.7x: order reduction, the forcing ``G phi`` sits in the
    explicit part, whose weights are not stiffly accurate; in the stiff limit the error
    grows like ``G h^3``, so it is the bearing's ``h lambda``, not ``R(-inf)``, that
    makes the split usable)."""
    g = np.diag([1e3, 3e3, 1e4])
    e100 = _solve(g, V0, 100)[1]
    e200 = _solve(g, V0, 200)[1]
    assert e100 < 1.5e-3
    assert e100 / e200 > 2.4


def _in_band_rms(result):
    """RMS of both outer-ring channels below the FIR's pass edge (Welch, Hann, 1024)."""
    fs = result.sample_rate_hz
    power = 0.0
    for x in result.signals.values():
        f, p = signal.welch(x, fs, nperseg=1024)
        power += p[f <= PASSBAND * fs / 2].sum() * (f[1] - f[0])
    return np.sqrt(power / len(result.signals))


def _config_rtol(rate_hz):
    """The rtol the CWRU config's sweep runs its ``rate_hz`` runs at (zipped with the rate:
    the tolerance by the recorded band, docs/integrators.md)."""
    sweep = yaml.safe_load((CONFIGS / "cwru_6205_1797rpm.yaml").read_text())["sweep"]
    (rates,) = [z for z in sweep["zip"] if "sensor.sample_rate_hz" in z]
    return rates["simulation.rtol"][rates["sensor.sample_rate_hz"].index(rate_hz)]


def _cwru_runs(method, rtol, starts=12, duration_s=0.5):
    """In-band RMS of the healthy CWRU rig from ``starts`` independent starts (family 0 of
    ``tests/starts.py``: each turned by its own random 1e-6 rad angles, so the records,
    after the config's 50 ms warm-up, are uncorrelated pieces of the attractor)."""
    from starts import independent_start

    data = yaml.safe_load((CONFIGS / "cwru_6205_1797rpm.yaml").read_text())
    data.pop("sweep")
    data["faults"] = []  # healthy
    data["simulation"].update(duration_s=duration_s, method=method, rtol=rtol)
    sc = scenario_from_dict(data, "cwru healthy")
    return np.array(
        [
            _in_band_rms(simulate_model(independent_start(build_model(sc), (0, k))))
            for k in range(starts)
        ]
    )


def test_cwru_in_band_rms_agrees_with_the_reference():
    """The CWRU rig at 12 kHz (healthy, 0.5 s from twelve independent starts): the mean
    in-band RMS of the two outer-ring channels from ark436l2sa at the config's 12 kHz rtol
    (1e-4) and from dopri5 at rtol 1e-6 (the converged reference, docs/integrators.md)
    differ by less than three standard errors of their difference, estimated from the same
    starts (Welch's t with ~22 degrees of freedom: a 0.7 % false-alarm rate), and by less
    than 6 %. One start's RMS scatters by 4.6 % (8 starts of each method, measured), so the
    difference of two 12-start means has a standard error of ~1.9 % and 6 % is 3.2 of them.
    (The starts were once the cage turned by 1e-4 rad steps from one point: correlated, so
    the test passed or failed with the realisation of that point.)"""
    ref = _cwru_runs("dopri5", 1e-6)
    ark = _cwru_runs(imex.NAME, _config_rtol(12_000))
    sem = np.sqrt(ref.var(ddof=1) / ref.size + ark.var(ddof=1) / ark.size)
    assert abs(ark.mean() - ref.mean()) < 3.0 * sem
    assert ark.mean() == pytest.approx(ref.mean(), rel=0.06)


def test_ball_damping_blocks_are_those_of_the_full_jacobian():
    """``assemble_ball_damping`` (what the integrator uses for ``G``) fills each ball's
    damping block exactly as ``contact_jacobian.assemble`` does, on the loaded CWRU start
    (same terms, same order of operations: equal to rounding)."""
    from bearing_cli import contact_jacobian, kernel
    from bearing_cli.kernel import rhs

    data = yaml.safe_load((CONFIGS / "cwru_6205_1797rpm.yaml").read_text())
    data.pop("sweep")
    data["simulation"]["duration_s"] = 0.01
    model = build_model(scenario_from_dict(data, "cwru"))
    work = kernel.new_workspace(model.layout.n_balls)
    rhs(0.0, model.y0, model.params, np.zeros_like(model.y0), work)
    full = contact_jacobian.new_jacobian(model.layout)
    part = contact_jacobian.new_jacobian(model.layout)
    contact_jacobian.assemble(model.y0, model.params, work, full)
    contact_jacobian.assemble_ball_damping(model.y0, model.params, work, part)
    assert np.abs(full.damping.ball).max() > 0.0
    np.testing.assert_allclose(part.damping.ball, full.damping.ball, rtol=1e-14, atol=0.0)


def _cwru_defect(name):
    """The faults of the CWRU config's sweep run called ``name``."""
    sweep = yaml.safe_load((CONFIGS / "cwru_6205_1797rpm.yaml").read_text())["sweep"]
    (zipped,) = [z for z in sweep["zip"] if "name" in z]
    return zipped["faults"][zipped["name"].index(name)]


def _bpfo(fr, fc, g):
    return [q * g.n_balls * fc for q in (1, 2)]


def _bpfi_and_sidebands(fr, fc, g):
    bpfi = g.n_balls * (fr - fc)
    return [bpfi, 2 * bpfi, bpfi - fr, bpfi + fr]


def _ball_lines(fr, fc, g):
    two_bsf = 2 * fc * g.outer_race_radius_m / g.ball_radius_m
    return [fc, two_bsf, two_bsf - fc, two_bsf + fc]


def _cwru_envelope_lines(faults, lines_hz, method, rtol=None, starts=4):
    """The CWRU rig at 12 kHz with ``faults``, noise off, ``starts`` independent starts of
    0.5 s (``tests/starts.py``, family 0) with ``method`` (at ``rtol``, else the config's):
    the envelope spectrum (1-5 kHz band) of accel_y at ``lines_hz(fr, fc, geometry)`` (the
    shaft rate and the simulated cage speed), means over the starts of each line's
    frequency and amplitude, shape (lines, 2)."""
    from starts import independent_start

    from bearing_cli.surfaces import envelope_spectrum, peak_near

    data = yaml.safe_load((CONFIGS / "cwru_6205_1797rpm.yaml").read_text())
    data.pop("sweep")
    data["faults"] = faults
    data["sensor"]["noise"] = {"accel_rms_m_s2": 0.0}
    data["simulation"].update(
        duration_s=0.5, method=method, rtol=_config_rtol(12_000) if rtol is None else rtol
    )
    sc = scenario_from_dict(data, f"cwru {method}")
    per_start = []
    for k in range(starts):
        model = independent_start(build_model(sc), (0, k))
        r = simulate_model(model)
        fr, fc = r.parameters["shaft_speed_hz"], r.diagnostics.mean_cage_speed_hz
        f, env = envelope_spectrum(r.signals["outer_ring.accel_y"], r.sample_rate_hz, (1e3, 5e3))
        per_start.append(
            [peak_near(f, env, f0, 3 * f[1]) for f0 in lines_hz(fr, fc, model.geometry)]
        )
    return np.mean(per_start, axis=0)


def _assert_lines_agree(ref, got, level_tol_db):
    """Each line's frequency within 1 % and level within its ``level_tol_db``."""
    for (f_ref, a_ref), (f_got, a_got), tol_db in zip(ref, got, level_tol_db, strict=True):
        assert abs(f_got / f_ref - 1) < 0.01
        assert abs(20 * np.log10(a_got / a_ref)) < tol_db


def test_cwru_defect_envelope_lines_agree_with_the_reference():
    """The CWRU rig at 12 kHz with the 0.18 mm (0.007 in) outer-race defect in the load
    zone, four independent starts of 0.5 s (``tests/starts.py``): the envelope spectrum
    (1-5 kHz band) of accel_y has its BPFO line (Z x the simulated cage speed) and the
    second harmonic at the same frequencies within 1 % and levels within 0.5 dB (BPFO) and
    0.75 dB (2 x BPFO) of dopri5 at rtol 1e-6, means over the starts, ark436l2sa at the
    config's 12 kHz rtol (1e-4; two seed families of 12 starts there: BPFO +0.04 and
    +0.03 +- 0.06 dB, 2 x BPFO +0.01 and +0.13 +- 0.08 dB). Measured at rtol 1e-5 over three
    seed families (``scripts/method_agreement_cwru.py``): frequencies +0.01 to +0.04 %
    (+-0.03 %), BPFO level +0.01 to +0.17 dB (+-0.1-0.2 dB),
    2 x BPFO -0.36 to +0.20 dB (+-0.14-0.18 dB): the issue's 0.5 dB holds for the BPFO line
    with 1.6 standard errors to spare in the worst family; its harmonic, weaker and more
    scattered, gets 0.75 dB, as in ``test_method_agreement``. (Session 7, two families of
    12 starts: a start's BPFO level scatters by 0.22 dB, 2 x BPFO by 0.31 dB, so three
    standard errors of a four-start difference are 0.47 and 0.66 dB.)"""
    faults = _cwru_defect("outer race 0.007 in @ 6:00")
    ref = _cwru_envelope_lines(faults, _bpfo, "dopri5", 1e-6)
    ark = _cwru_envelope_lines(faults, _bpfo, imex.NAME)
    _assert_lines_agree(ref, ark, (0.5, 0.75))


# a start's level scatter of each line in dB (session 7: two seed families of 12 starts of
# 0.5 s, both methods pooled; scripts/method_agreement_cwru.py), and the tolerance: three
# standard errors of the difference of two four-start means, 3 sqrt(2) sd / 2, rounded up
INNER_RACE_LINES_SD_DB = (0.49, 0.71, 0.53, 0.45)  # BPFI, 2 BPFI, BPFI - fr, BPFI + fr
BALL_LINES_SD_DB = (0.34, 0.38, 0.43, 0.40)  # fc, 2 BSF, 2 BSF - fc, 2 BSF + fc


def _three_se_of_four_start_difference(sd_db):
    return tuple(np.ceil(30 * np.sqrt(2) * sd / 2) / 10 for sd in sd_db)


@pytest.mark.parametrize(
    ("name", "lines_hz", "sd_db"),
    [
        ("inner race 0.007 in", _bpfi_and_sidebands, INNER_RACE_LINES_SD_DB),
        ("ball 0.007 in", _ball_lines, BALL_LINES_SD_DB),
    ],
    ids=["inner_race", "ball"],
)
def test_cwru_inner_race_and_ball_envelope_lines_agree_with_the_reference(name, lines_hz, sd_db):
    """The config's other two 0.007 in defects at 12 kHz, as the outer race above: the
    inner race's BPFI = Z (fr - fc), its harmonic and the shaft sidebands BPFI +- fr (the
    defect turns through the load zone once a revolution); the ball's 2 x BSF (BSF = fc r_o
    / r_b, the ball's spin relative to the cage; the defect meets both races once a spin),
    its cage sidebands 2 x BSF +- fc and the cage line fc (the ball carries the defect round
    the load zone). ark436l2sa at the config's 12 kHz rtol (1e-4) against dopri5 at 1e-6, four
    independent starts of 0.5 s: frequencies within 1 % (the issue's; a start scatters by
    0.02-0.1 %), levels within three standard errors of the difference of the four-start
    means from the measured scatter (``INNER_RACE_LINES_SD_DB``, ``BALL_LINES_SD_DB``):
    1.1, 1.6, 1.2, 1.0 dB (inner race), 0.8, 0.9, 1.0, 0.9 dB (ball). Over 24 starts
    (``scripts/method_agreement_cwru.py``, families 0 and 1) every difference is within
    -0.37..+0.40 dB at 1e-4 (-0.45..+0.39 dB at 1e-5; at 3e-4 every ball line reads
    0.14-0.45 dB high, and this test's four starts put 2 x BSF at +1.02 dB, failing it) and
    the issue's 0.5 dB; four starts cannot test 0.5 dB. The ball's own
    BSF line stands no higher than the envelope floor (not a statistic, not tested). What
    fails it: ark's defect 30 % wider (+2.2 to +3.0 dB on every line, as on the outer race);
    ark at rtol 1e-3 passes (within 0.45 dB): these lines see the impacts, not the
    integration tolerance (docs/integrators.md)."""
    faults = _cwru_defect(name)
    ref = _cwru_envelope_lines(faults, lines_hz, "dopri5", 1e-6)
    ark = _cwru_envelope_lines(faults, lines_hz, imex.NAME)
    _assert_lines_agree(ref, ark, _three_se_of_four_start_difference(sd_db))


def _cwru_48k_shaft_region(
    method, rtol=None, max_step_s=None, acceleration=None, starts=2, duration_s=0.3
):
    """The CWRU rig's 48 kHz run with the 0.007 in inner-race defect, noise off, ``starts``
    independent starts (family 0) of ``duration_s``: per start, accel_y's RMS between 10 and
    500 Hz (Welch, 8 Hz bins) and its 1x line (Hann amplitude spectrum), both in dB re
    1 m/s^2, shape (starts, 2)."""
    from starts import independent_start

    from bearing_cli.surfaces import amplitude_spectrum, peak_near

    data = yaml.safe_load((CONFIGS / "cwru_6205_1797rpm.yaml").read_text())
    data.pop("sweep")
    data["faults"] = _cwru_defect("inner race 0.007 in")
    data["sensor"].update(sample_rate_hz=48000, noise={"accel_rms_m_s2": 0.0})
    data["simulation"].update(duration_s=duration_s, method=method)
    if rtol is not None:
        data["simulation"]["rtol"] = rtol
    if max_step_s is not None:
        data["simulation"]["max_step_s"] = max_step_s
    if acceleration is not None:
        data["simulation"]["acceleration"] = acceleration
    sc = scenario_from_dict(data, f"cwru 48 kHz inner race {method}")
    out = []
    for k in range(starts):
        r = simulate_model(independent_start(build_model(sc), (0, k)))
        x, fs = r.signals["outer_ring.accel_y"], r.sample_rate_hz
        f, p = signal.welch(x, fs, nperseg=int(fs / 8))
        band = (f >= 10.0) & (f <= 500.0)
        f1, spec = amplitude_spectrum(x, fs)
        line = peak_near(f1, spec, r.parameters["shaft_speed_hz"], 3 * f1[1])[1]
        out.append((10 * np.log10(p[band].sum() * (f[1] - f[0])), 20 * np.log10(line)))
    return np.array(out)


def test_cwru_48k_shaft_region_agrees_with_the_reference():
    """ark436l2sa's 48 kHz shaft-region artefact (docs/integrators.md, "The 48 kHz
    shaft-region artefact"): with ``simulation.acceleration: sampled`` (force over mass at
    each recording instant) its accel_y on the config's 48 kHz inner-race run carries
    9.7 dB more power between 10 and 500 Hz than dopri5 at rtol 1e-6 (24 starts); the
    config's ``averaged`` acceleration (second differences of the recorded displacement)
    reads the trajectory, which agrees. Two independent starts of 0.3 s each, the config as
    it is (ark at rtol 1e-5, its natural steps): the mean 10-500 Hz level of ark is within
    3.5 dB of dopri5's, three standard errors of the difference of two-start means at the
    measured scatter of a 0.3 s record's level (up to 1.1 dB); measured +0.55 dB. With
    ``sampled`` for both methods ark fails it by 9.5 dB on the same starts (-29.6 against
    -39.1 dB); sampled with ark's step capped at 5 us it passes (+0.7 dB over 24 starts)."""
    ref = _cwru_48k_shaft_region("dopri5", rtol=1e-6)
    ark = _cwru_48k_shaft_region(imex.NAME)
    assert abs(ark[:, 0].mean() - ref[:, 0].mean()) < 3.5


def _cwru_12k_healthy(duration_s):
    data = yaml.safe_load((CONFIGS / "cwru_6205_1797rpm.yaml").read_text())
    data.pop("sweep")
    data["faults"] = []
    data["sensor"]["noise"] = {"accel_rms_m_s2": 0.0}
    data["simulation"].update(duration_s=duration_s, rtol=_config_rtol(12_000))
    return build_model(scenario_from_dict(data, "cwru healthy"))


def _cwru_steps(monkeypatch, refresh_every):
    """Accepted and rejected steps of the CWRU rig at 12 kHz (healthy, noise off, its 12 kHz
    rtol, 0.07 s from the config's start: the warm-up's transient and 20 ms recorded) with
    the balls' damping blocks assembled every ``refresh_every`` accepted steps."""
    import functools

    workspace = functools.partial(imex.new_workspace, refresh_every=refresh_every)
    monkeypatch.setattr(imex, "new_workspace", workspace)
    d = simulate_model(_cwru_12k_healthy(0.02)).diagnostics
    monkeypatch.undo()
    return d.accepted_steps, d.rejected_steps


def test_damping_blocks_refreshed_every_k_steps_keep_the_step(monkeypatch):
    """The blocks ``G`` decide which modes the step passes over stably, not the order: on
    the CWRU rig refreshed every ``REFRESH_EVERY`` steps (the default) or every 8, the step
    is that of a refresh every step (accepted steps within 1 %, measured -0.05 % at 8,
    rejections within 10 of it), while ``G`` assembled only at the start of each
    integration chunk (0.05 s) and after rejections costs 28 % more steps: the spin
    relaxation outruns a stale block (6446, 6443 and 8225 steps, 1, 1 and 8 rejected)."""
    every_step = _cwru_steps(monkeypatch, 1)
    for every in {imex.REFRESH_EVERY, 8}:
        acc, rej = _cwru_steps(monkeypatch, every)
        assert acc == pytest.approx(every_step[0], rel=0.01)
        assert rej <= every_step[1] + 10
    stale = _cwru_steps(monkeypatch, 10**9)
    assert stale[0] > 1.1 * every_step[0]


def test_refresh_every_is_at_least_one():
    with pytest.raises(ValueError, match="refresh_every must be at least 1, got 0"):
        imex.new_workspace(_cwru_12k_healthy(0.01).layout, refresh_every=0)


def test_integrate_takes_the_step_the_model_problems_check():
    """One step of ``imex.integrate`` on the bearing model is ``_step``, the stage
    arithmetic the closed-form tests above check: with the compiled kernel for ``f`` and the
    balls' damping blocks assembled at the start (``ball_relaxation``), to the last bit
    (the same compiled pieces in the same order; ``_combine_error_norm`` gives
    ``_combine``'s bits). The 6003 under 100 N, one step of 0.1 us from the quasi-static
    start, where ``h G`` reaches ~0.1 on the loaded balls' spin, so a wrong implicit
    solve shows far above rounding."""
    from conftest import make_scenario

    from bearing_cli import contact_jacobian, kernel
    from bearing_cli.channels import STATE
    from bearing_cli.simulation import integrate_model

    model = build_model(make_scenario(simulation={"method": "ark436l2sa", "max_step_s": 1e-7}))
    lay, params = model.layout, model.params
    z = lay.n_balls
    work = kernel.new_workspace(z)

    def f(t, y):
        dydt = np.zeros_like(y)
        kernel.rhs(t, y, params, dydt, work)
        return dydt

    f(0.0, model.y0)  # the kernel's output at the start, which the blocks are read from
    blocks = np.zeros((3, 3, imex.padded_balls(z)))
    imex.ball_relaxation(model.y0, params, work, contact_jacobian.new_jacobian(lay), blocks)
    assert np.abs(blocks).max() * 1e-7 > 0.01  # the implicit part matters at this step
    expected, _ = _step(f, 0.0, model.y0, 1e-7, blocks, nd=lay.n_dof, z=z)
    raw = integrate_model(model, 1e-7, 0.0, 1e-7, 1, np.full(1, STATE), np.zeros(1, int))
    assert raw.status == 0 and raw.stats.n_accepted == 1
    np.testing.assert_array_equal(raw.y_final, expected)
