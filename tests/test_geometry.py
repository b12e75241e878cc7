"""Geometry, catalogue, masses and rolling kinematics (ORACLES.md O1, O2, O7)."""

import math
from dataclasses import replace

import pytest

from bearing_cli.geometry import (
    bearing_masses,
    centrifugal_force_n,
    geometry_errors,
    kinematic_frequencies,
    lookup_bearing,
)


def test_kinematic_formulas_6003():
    """FTF/BPFO/BPFI/BSF against the closed forms of O2, evaluated independently here.
    Tolerance 1e-9 relative: the same arithmetic, only rounding differs."""
    g = lookup_bearing("6003")
    fs = 530.0
    gamma = 4.7625 / 26.0
    ftf = fs / 2 * (1 - gamma)
    f = kinematic_frequencies(g, fs)
    assert f.ftf == pytest.approx(ftf, rel=1e-9)
    assert f.bpfo == pytest.approx(10 * ftf, rel=1e-9)
    assert f.bpfi == pytest.approx(10 * (fs - ftf), rel=1e-9)
    assert f.bsf == pytest.approx(fs * 26.0 / (2 * 4.7625) * (1 - gamma**2), rel=1e-9)
    # O2's table (2 decimals printed): 216.46, 2164.59, 3135.41, 1398.18 Hz
    assert (f.ftf, f.bpfo, f.bpfi, f.bsf) == pytest.approx(
        (216.46, 2164.59, 3135.41, 1398.18), abs=0.006
    )


def test_cwru_multipliers_6205():
    """The CWRU rig's published multipliers for the 6205-2RS: BPFI 5.4152, BPFO 3.5848,
    FTF 0.39828 and 'BSF' 4.7135, which is 2 x BSF (O2). Tolerance 1e-4 relative: CWRU
    rounds to 5 significant digits (its FTF is off by 7.5e-5)."""
    orders = kinematic_frequencies(lookup_bearing("6205-2RS"), 29.95).orders
    assert orders["bpfi"] == pytest.approx(5.4152, rel=1e-4)
    assert orders["bpfo"] == pytest.approx(3.5848, rel=1e-4)
    assert orders["ftf"] == pytest.approx(0.39828, rel=1e-4)
    assert 2 * orders["bsf"] == pytest.approx(4.7135, rel=1e-4)
    assert lookup_bearing("6205") is lookup_bearing("6205-2RS")


def test_masses_against_o1():
    """Ball mass exact within 0.5 % (O1: 0.4440 g, J 1.007e-9); ring masses within 20 %
    of O1's catalogue-scaled estimates (12.6 g, 20.0 g; themselves +-15 %)."""
    m = bearing_masses(lookup_bearing("6003"))
    assert m.ball.mass_kg == pytest.approx(0.4440e-3, rel=5e-3)
    assert m.ball.inertia_kg_m2 == pytest.approx(1.007e-9, rel=5e-3)
    assert m.inner_ring.mass_kg == pytest.approx(12.6e-3, rel=0.2)
    assert m.outer_ring.mass_kg == pytest.approx(20.0e-3, rel=0.2)
    m = bearing_masses(lookup_bearing("6205-2RS"))
    assert m.ball.mass_kg == pytest.approx(2.058e-3, rel=5e-3)
    assert m.inner_ring.mass_kg == pytest.approx(42.9e-3, rel=0.2)
    assert m.outer_ring.mass_kg == pytest.approx(60.2e-3, rel=0.2)


def test_centrifugal_force_o7():
    """O7: F_c = m_b (dm/2) omega_c^2 = 10.68 N for the 6003 at 530 Hz (1 %)."""
    g = lookup_bearing("6003")
    assert centrifugal_force_n(g, kinematic_frequencies(g, 530).ftf) == pytest.approx(
        10.68, rel=0.01
    )


@pytest.mark.parametrize(
    "change, field",
    [
        ({"ball_diameter_m": 10e-3}, "ball_diameter_mm"),  # balls do not fit the section
        ({"n_balls": 20}, "n_balls"),  # balls overlap on the pitch circle
        ({"clearance_m": -5e-6}, "clearance_um"),  # interference
        ({"width_m": -1e-3}, "width_mm"),
        ({"ball_diameter_m": math.nan}, "ball_diameter_mm"),
    ],
)
def test_impossible_geometry_is_named(change, field):
    g = replace(lookup_bearing("6003"), **change)
    assert field in [f for f, _ in geometry_errors(g)]


def test_unknown_bearing_lists_known():
    with pytest.raises(KeyError, match="6003.*6205-2RS"):
        lookup_bearing("6310")
