"""A preload: the negative diametral clearance by which the planar model carries an axial
spring preload (bearing_cli/preload.py, docs/model.md "Preload")."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import make_scenario

from bearing_cli.geometry import geometry_errors, lookup_bearing
from bearing_cli.hertz import hertz_constant, series_constant
from bearing_cli.layout import Surface
from bearing_cli.preload import (
    axial_contact,
    equivalent_preload_clearance_m,
    free_contact_angle_rad,
)
from bearing_cli.quasistatic import StaticProblem, solve_static
from bearing_cli.simulation import build_model, simulate_model
from bearing_cli.sweep import expand


def _with_clearance(name: str, clearance_m: float):
    from dataclasses import replace

    return replace(lookup_bearing(name), clearance_m=clearance_m)


def _static_loads(g, **forces):
    """Inner and outer contact loads of every ball of ``g`` at rest: no centrifugal force,
    no weight, the outer ring held, ``forces`` on the inner ring (default none)."""
    z = g.n_balls
    k_i, k_o = hertz_constant(g, Surface.INNER_RACE), hertz_constant(g, Surface.OUTER_RACE)
    problem = StaticProblem(
        ball_angles_rad=-np.pi / 2 + 2 * np.pi / z * np.arange(z),
        ball_radius_m=0.5 * g.ball_diameter_m,
        inner_race_radius_m=g.inner_race_radius_m,
        outer_race_radius_m=g.outer_race_radius_m,
        inner_hertz_n_m15=k_i,
        outer_hertz_n_m15=k_o,
        centrifugal_n=0.0,
        ball_weight_n=np.zeros(2),
        inner_force_n=np.asarray(forces.get("inner_force_n", np.zeros(2))),
        outer_force_n=np.zeros(2),
        inner_support_n_per_m=np.zeros(2),
        outer_support_n_per_m=np.array([1e20, 1e20]),
    )
    s = solve_static(problem)
    normals = s.ball_xy_m - s.inner_xy_m  # inner ring centre -> ball
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    return s.inner_contact_n, s.outer_contact_n, series_constant(k_i, k_o), normals


@pytest.mark.parametrize("clearance_um", [-2.0, -10.0, -30.0])
def test_negative_clearance_squeezes_every_ball_by_half_of_it(clearance_um):
    """With the rings centred and no load, a diametral clearance ``Pd < 0`` squeezes each
    ball by ``|Pd| / 2`` between the races, its two contacts in series (Harris &
    Kotzalas ch. 7): every ball carries ``Q = K_n (|Pd| / 2)^1.5`` on both contacts. The
    static solve balances forces to ~1e-9 N on loads of 10-500 N, so 1e-7 relative is
    the solver's tolerance with a margin."""
    g = _with_clearance("6205-2RS", clearance_um * 1e-6)
    qi, qo, k_n, _ = _static_loads(g)
    expected = k_n * (0.5 * abs(clearance_um) * 1e-6) ** 1.5
    np.testing.assert_allclose(qi, expected, rtol=1e-7)
    np.testing.assert_allclose(qo, expected, rtol=1e-7)


def test_preloaded_bearing_carries_a_radial_load_on_every_ball():
    """What a preload is for: under a radial load ``F`` a bearing with clearance leaves
    the balls opposite the load unloaded, a preloaded one keeps every ball loaded, and the
    radial load is the sum of the balls' load changes projected on it (exact balance, to
    the solver's 1e-9 N)."""
    force = np.array([0.0, -300.0])
    loose = _with_clearance("6205-2RS", 10e-6)
    tight = _with_clearance("6205-2RS", -10e-6)
    qi_loose = _static_loads(loose, inner_force_n=force)[0]
    qi_tight, _, k_n, normals = _static_loads(tight, inner_force_n=force)
    assert np.sum(qi_loose < 1e-9) >= 4
    assert qi_tight.min() > 0.1 * k_n * (5e-6) ** 1.5
    balance = (qi_tight[:, None] * normals).sum(axis=0)  # the balls' push on the inner ring
    np.testing.assert_allclose(balance, force, atol=1e-6)


def test_contact_angle_small_angle_limit():
    """With no clearance (``alpha_0 = 0``) the approach is ``delta = A0 (1/cos a - 1) ~
    A0 a^2 / 2``, so ``F_a = Z K_n (A0/2)^1.5 a^4`` for small angles: at a ~ 1 deg the
    neglected terms are O(a^2) ~ 3e-4 relative, checked to 1e-3."""
    g = _with_clearance("6205-2RS", 0.0)
    assert free_contact_angle_rad(g) == 0.0
    a0 = (g.inner_groove_ratio + g.outer_groove_ratio - 1.0) * g.ball_diameter_m
    k_n = series_constant(
        hertz_constant(g, Surface.INNER_RACE), hertz_constant(g, Surface.OUTER_RACE)
    )
    target = math.radians(1.0)
    axial_n = g.n_balls * k_n * (a0 / 2) ** 1.5 * target**4
    alpha, q = axial_contact(g, axial_n)
    assert alpha == pytest.approx(target, rel=1e-3)
    assert g.n_balls * q * math.sin(alpha) == pytest.approx(axial_n, rel=1e-10)


def test_free_contact_angle_of_the_6205():
    """``cos a0 = 1 - Pd / (2 A0)``: the 6205 (f_i 0.52, f_o 0.53, Dw 7.94 mm, Pd 10 um) has
    A0 = 0.397 mm and a0 = 9.10 deg (exact arithmetic, to 1e-3 deg)."""
    g = lookup_bearing("6205-2RS")
    a0 = (g.inner_groove_ratio + g.outer_groove_ratio - 1.0) * g.ball_diameter_m
    expected = math.degrees(math.acos(1 - g.clearance_m / (2 * a0)))
    assert math.degrees(free_contact_angle_rad(g)) == pytest.approx(expected, abs=1e-12)
    assert math.degrees(free_contact_angle_rad(g)) == pytest.approx(9.10, abs=1e-2)


@pytest.mark.parametrize("axial_n", [60.0, 125.0, 250.0])
def test_equivalent_clearance_loads_each_ball_with_the_radial_part(axial_n):
    """The stand-in: in the planar static solve, the equivalent clearance loads every ball
    with ``Q cos(alpha)`` of the axial preload's contact (same solver tolerance as above),
    and a stronger spring gives a deeper squeeze. SKF's spring range for the 6205
    (125-250 N) gives -7.7 to -11.4 um."""
    g = lookup_bearing("6205-2RS")
    alpha, q = axial_contact(g, axial_n)
    pd = equivalent_preload_clearance_m(g, axial_n)
    qi = _static_loads(_with_clearance("6205-2RS", pd))[0]
    np.testing.assert_allclose(qi, q * math.cos(alpha), rtol=1e-7)
    assert pd < 0
    assert equivalent_preload_clearance_m(g, 2 * axial_n) < pd
    if axial_n == 250.0:
        assert pd * 1e6 == pytest.approx(-11.4, abs=0.1)


def test_geometry_refuses_an_impossible_preload():
    """A squeeze past ISO 76's static capacity is a typo: the field and the limit are named."""
    ok = geometry_errors(_with_clearance("6205-2RS", -10e-6))
    assert ok == []
    (field, message), *_ = geometry_errors(_with_clearance("6205-2RS", -150e-6))
    assert field == "clearance_um"
    assert "-150" in message and ">= -100" in message and "preload" in message


def test_axial_load_must_be_a_force():
    with pytest.raises(ValueError, match="axial load"):
        axial_contact(lookup_bearing("6205-2RS"), -1.0)


def test_preloaded_cage_runs_at_the_kinematic_speed():
    """Why motors preload their bearings: with every ball loaded the balls roll and the cage
    turns at the kinematic speed ``f_c = f_r (1 - gamma) / 2``, where a lightly loaded
    bearing with clearance lets it lag (the unloaded balls are driven by the cage, not the
    races). Mean cage speed over 20 ms after 10 ms of warm-up, 6003 at 530 Hz under 20 N:
    with a 5 um squeeze (Pd -10 um) within 0.05 % of kinematic (measured +0.02 %), with
    10 um of clearance more than 0.1 % off (measured -0.26 %)."""
    runs = {}
    for pd in (-10.0, 10.0):
        sc = make_scenario(
            bearing={"catalog": "6003", "clearance_um": pd}, operating={"radial_load_n": 20.0}
        )
        model = build_model(sc)
        runs[pd] = (
            simulate_model(model).diagnostics.mean_cage_speed_hz / model.kinematic_cage_speed_hz
        )
    assert abs(runs[-10.0] - 1) < 5e-4
    assert abs(runs[10.0] - 1) > 1e-3


def test_a_sweep_draws_the_clearance_of_a_catalogue_bearing():
    """``bearing.clearance_um`` is a sweep path of a scenario that names its bearing by its
    catalogue designation only (the sim-to-real domain draws it)."""
    text = """
name: preload sweep
bearing: 6205-2RS
operating: {shaft_speed_hz: 30, radial_load_n: 300}
sensor: {sample_rate_hz: 12000}
simulation: {duration_s: 0.1}
sweep:
  sample:
    n: 4
    seed: 1
    params:
      bearing.clearance_um: {dist: uniform, low: -11.4, high: 20}
"""
    import yaml

    plan = expand(yaml.safe_load(text), text, "preload.yaml")
    values = [run.scenario().bearing.clearance_um for run in plan.runs]
    assert len(values) == 4 and len(set(values)) == 4
    assert all(-11.4 <= v <= 20 for v in values)
