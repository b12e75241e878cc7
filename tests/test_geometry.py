"""Geometry, catalogue, masses and rolling kinematics (ISO 15 boundary dimensions, ISO 76
ratings; kinematic frequencies as in Harris & Kotzalas, *Rolling Bearing Analysis*, ch. 8)."""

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
    """FTF/BPFO/BPFI/BSF against the closed forms (Harris & Kotzalas; docs/model.md §2),
    evaluated independently here.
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
    # the reference values (2 decimals, docs/model.md §2): 216.46, 2164.59, 3135.41, 1398.18 Hz
    assert (f.ftf, f.bpfo, f.bpfi, f.bsf) == pytest.approx(
        (216.46, 2164.59, 3135.41, 1398.18), abs=0.006
    )


def test_cwru_multipliers_6205():
    """The CWRU rig's published multipliers for the 6205-2RS: BPFI 5.4152, BPFO 3.5848,
    FTF 0.39828 and 'BSF' 4.7135, which is 2 x BSF (docs/model.md §2). Tolerance 1e-4 relative: CWRU
    rounds to 5 significant digits (its FTF is off by 7.5e-5)."""
    orders = kinematic_frequencies(lookup_bearing("6205-2RS"), 29.95).orders
    assert orders["bpfi"] == pytest.approx(5.4152, rel=1e-4)
    assert orders["bpfo"] == pytest.approx(3.5848, rel=1e-4)
    assert orders["ftf"] == pytest.approx(0.39828, rel=1e-4)
    assert 2 * orders["bsf"] == pytest.approx(4.7135, rel=1e-4)
    assert lookup_bearing("6205") is lookup_bearing("6205-2RS")


def test_cwru_fan_end_6203():
    """The CWRU fan-end 6203-2RS (8 balls, Dw 0.2656 in, dm 1.122 in): the closed forms
    (Harris & Kotzalas; docs/model.md §2) evaluated here independently to 1e-9, and CWRU's
    published multipliers BPFI 4.9469, BPFO 3.0530, FTF 0.3817 and 'rolling element'
    3.9874, which is 2 x BSF (BSF itself is 1.994). Tolerance 2e-4 relative: CWRU quotes
    FTF to 4 digits (a unit of its last digit is 2.6e-4 of it) and its figures come from
    dimensions quoted to 4 digits (Dw to 1.9e-4); the largest gap is FTF's, 1.6e-4. The
    boundary dimensions are the ISO 15 ones of a 6203 (17 x 40 x 12 mm) to CWRU's 1e-4 in."""
    g = lookup_bearing("6203-2RS")
    assert lookup_bearing("6203") is g and g.n_balls == 8
    assert (g.bore_m, g.outer_diameter_m, g.width_m) == pytest.approx(
        (17e-3, 40e-3, 12e-3), abs=1e-4 * INCH
    )
    fs = 29.95
    gamma = 0.2656 / 1.122
    ftf = fs / 2 * (1 - gamma)
    f = kinematic_frequencies(g, fs)
    assert f.ftf == pytest.approx(ftf, rel=1e-9)
    assert f.bpfo == pytest.approx(8 * ftf, rel=1e-9)
    assert f.bpfi == pytest.approx(8 * (fs - ftf), rel=1e-9)
    assert f.bsf == pytest.approx(fs * 1.122 / (2 * 0.2656) * (1 - gamma**2), rel=1e-9)
    orders = f.orders
    assert orders["bpfi"] == pytest.approx(4.9469, rel=2e-4)
    assert orders["bpfo"] == pytest.approx(3.0530, rel=2e-4)
    assert orders["ftf"] == pytest.approx(0.3817, rel=2e-4)
    assert 2 * orders["bsf"] == pytest.approx(3.9874, rel=2e-4)
    assert not orders["bsf"] == pytest.approx(3.9874, rel=0.1)
    assert geometry_errors(g) == []


INCH = 25.4e-3


@pytest.mark.parametrize(
    "name, bore, outer, z, dw, dm, catalogue, ball_o1, rings_o1",
    [
        ("6003", 17e-3, 35e-3, 10, 3 / 16 * INCH, 26e-3, 0.039, 0.4440e-3, (12.6e-3, 20.0e-3)),
        (
            "6205-2RS",
            0.9843 * INCH,
            2.0472 * INCH,
            9,
            0.3126 * INCH,
            1.537 * INCH,
            0.128,
            2.058e-3,
            (42.9e-3, 60.2e-3),
        ),
    ],
)
def test_masses_against_o1(name, bore, outer, z, dw, dm, catalogue, ball_o1, rings_o1):
    """Balls: ``rho pi Dw^3 / 6`` and ``J = 2/5 m r^2`` (steel, 7850 kg/m^3) to 1e-12, and
    the published 0.4440 g / 2.058 g within 5e-4 (their last digit, 2.4e-4, and the 6205's
    Dw = 0.3126 in quoted to 1e-4 in: 3 x 1.6e-4 in mass). Rings, balls and cage add
    up to the catalogue mass (0.039 / 0.128 kg) to 1e-12, the cage is 5 % of it, and the
    rings share the rest in the ratio of their annulus volumes (bore to dm/2 - Dw/4, and
    dm/2 + Dw/4 to D) to 1e-4 (the pitch diameter is quoted to 0.1 %). Each ring is within
    1.5 % of the catalogue-scaled estimate (12.6 / 20.0 g, 42.9 / 60.2 g), whose shoulders
    sit 0.3 Dw from the pitch circle instead of 0.25 Dw: that convention alone moves 1.2 %
    of the inner ring's mass to the outer ring."""
    m = bearing_masses(lookup_bearing(name))
    ball = 7850.0 * math.pi * dw**3 / 6
    assert m.ball.mass_kg == pytest.approx(ball, rel=1e-12)
    assert m.ball.mass_kg == pytest.approx(ball_o1, rel=5e-4)
    assert m.ball.inertia_kg_m2 == pytest.approx(0.4 * m.ball.mass_kg * (dw / 2) ** 2, rel=1e-12)
    total = m.inner_ring.mass_kg + m.outer_ring.mass_kg + m.cage.mass_kg + z * m.ball.mass_kg
    assert total == pytest.approx(catalogue, rel=1e-12)
    assert m.cage.mass_kg == pytest.approx(0.05 * catalogue, rel=1e-12)
    v_inner = (dm / 2 - dw / 4) ** 2 - (bore / 2) ** 2
    v_outer = (outer / 2) ** 2 - (dm / 2 + dw / 4) ** 2
    assert m.inner_ring.mass_kg / m.outer_ring.mass_kg == pytest.approx(v_inner / v_outer, rel=1e-3)
    assert m.inner_ring.mass_kg == pytest.approx(rings_o1[0], rel=0.015)
    assert m.outer_ring.mass_kg == pytest.approx(rings_o1[1], rel=0.015)


def test_centrifugal_force_closed_form():
    """F_c = m_b (dm/2) omega_c^2 = 10.68 N for the 6003 at 530 Hz (1 %; docs/model.md §5)."""
    g = lookup_bearing("6003")
    assert centrifugal_force_n(g, kinematic_frequencies(g, 530).ftf) == pytest.approx(
        10.68, rel=0.01
    )


@pytest.mark.parametrize(
    "change, field",
    [
        ({"ball_diameter_m": 10e-3}, "ball_diameter_mm"),  # balls do not fit the section
        ({"n_balls": 20}, "n_balls"),  # balls overlap on the pitch circle
        ({"clearance_m": -150e-6}, "clearance_um"),  # a squeeze past yield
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
