"""Bearing geometry, catalogue, masses and rolling kinematics.

Everything here is SI (metres, kilograms, hertz). The planar model works at a zero
contact angle, so every kinematic formula takes ``cos(alpha) = 1`` unless an explicit
contact angle is given (it is only used to report frequencies).

Conventions (Harris & Kotzalas, *Rolling Bearing Analysis*, 5th ed., ch. 1-2):

* ``clearance_m`` is the *diametral* clearance ``Pd = d_o - d_i - 2 Dw`` (ISO 5753's
  radial internal clearance, the total play). The per-side radial gap is ``Pd / 2``.
  A negative ``Pd`` is a preload: with the rings centred every ball is squeezed by
  ``|Pd| / 2`` between the races, shared by its two contacts in series. It is the planar
  model's stand-in for an axial spring preload, which in the real bearing loads every ball
  at its contact angle (docs/model.md, "Preload").
* ``gamma = Dw cos(alpha) / dm``; the inner ring turns at ``fs``; the outer ring is fixed.

References: T. A. Harris, M. N. Kotzalas, *Rolling Bearing Analysis*, 5th ed., ch. 2
(geometry) and ch. 9 (kinematics).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from . import detmath
from .layout import Surface

STEEL_YOUNG_MODULUS_PA = 207.5e9
STEEL_POISSON_RATIO = 0.3
STEEL_DENSITY_KG_M3 = 7850.0

# Share of the catalogue mass taken by the cage (a guess of 5 % for pressed steel;
# docs/model.md §1).
CAGE_MASS_SHARE = 0.05
# Groove depth of the ring shoulders below the pitch circle, as a fraction of Dw; it sets
# only how the catalogue ring mass is split between inner and outer ring (+-15 %; docs/model.md §1).
SHOULDER_HEIGHT_FRACTION = 0.25
# The deepest preload accepted, as a negative diametral clearance: -100 um squeezes a
# 6205's balls by 50 um, ~30 kN each, far past the 4.2 GPa of ISO 76's static capacity, so
# anything beyond it is a typo or a unit mistake.
MAX_PRELOAD_CLEARANCE_M = 100e-6


@dataclass(frozen=True)
class BearingGeometry:
    """Internal geometry and material of a radial deep-groove ball bearing (SI units)."""

    name: str
    n_balls: int
    ball_diameter_m: float
    pitch_diameter_m: float
    inner_groove_ratio: float  # groove radius / Dw, the ISO "f_i"
    outer_groove_ratio: float
    clearance_m: float  # diametral clearance Pd
    bore_m: float
    outer_diameter_m: float
    width_m: float
    young_modulus_pa: float = STEEL_YOUNG_MODULUS_PA
    poisson_ratio: float = STEEL_POISSON_RATIO
    density_kg_m3: float = STEEL_DENSITY_KG_M3
    catalog_mass_kg: float | None = None
    source: str = field(default="custom", compare=False)

    # --- radii -------------------------------------------------------------------
    @property
    def ball_radius_m(self) -> float:
        return 0.5 * self.ball_diameter_m

    @property
    def pitch_radius_m(self) -> float:
        return 0.5 * self.pitch_diameter_m

    @property
    def inner_race_radius_m(self) -> float:
        """Radius of the inner groove bottom: ``d_i / 2`` with ``d_i = dm - Dw - Pd/2``."""
        return 0.5 * (self.pitch_diameter_m - self.ball_diameter_m - 0.5 * self.clearance_m)

    @property
    def outer_race_radius_m(self) -> float:
        """Radius of the outer groove bottom: ``d_o / 2`` with ``d_o = dm + Dw + Pd/2``."""
        return 0.5 * (self.pitch_diameter_m + self.ball_diameter_m + 0.5 * self.clearance_m)

    @property
    def gamma(self) -> float:
        return self.ball_diameter_m / self.pitch_diameter_m

    def surface_radius_m(self, surface: Surface) -> float:
        """Radius of a rolling surface: the race's groove bottom, or the ball's."""
        if surface == Surface.BALL:
            return self.ball_radius_m
        return (
            self.outer_race_radius_m if surface == Surface.OUTER_RACE else self.inner_race_radius_m
        )

    def groove_ratio(self, race: Surface) -> float:
        """Groove radius / Dw of a race (the ISO ``f_o`` or ``f_i``)."""
        return self.outer_groove_ratio if race == Surface.OUTER_RACE else self.inner_groove_ratio

    def to_dict(self) -> dict:
        return asdict(self)


def geometry_errors(g: BearingGeometry) -> list[tuple[str, str]]:
    """Physically impossible geometry, as ``(field, message)`` pairs (empty if sound)."""
    errors: list[tuple[str, str]] = []
    sizes = {
        "ball_diameter_mm": g.ball_diameter_m,
        "pitch_diameter_mm": g.pitch_diameter_m,
        "bore_mm": g.bore_m,
        "outer_diameter_mm": g.outer_diameter_m,
        "width_mm": g.width_m,
    }
    for key, value in sizes.items():
        if not (math.isfinite(value) and value > 0):
            errors.append((key, f"must be a finite size > 0, got {value * 1e3:g} mm"))
    if errors:
        return errors
    if g.n_balls < 3:
        errors.append(("n_balls", f"a bearing needs at least 3 balls, got {g.n_balls}"))
    for key, f in (
        ("inner_groove_ratio", g.inner_groove_ratio),
        ("outer_groove_ratio", g.outer_groove_ratio),
    ):
        if not (math.isfinite(f) and 0.5 < f < 0.6):
            errors.append((key, f"groove radius / ball diameter must lie in (0.5, 0.6), got {f:g}"))
    if not math.isfinite(g.clearance_m) or g.clearance_m < -MAX_PRELOAD_CLEARANCE_M:
        errors.append(
            (
                "clearance_um",
                f"the diametral clearance must be >= {-MAX_PRELOAD_CLEARANCE_M * 1e6:g} um, got"
                f" {g.clearance_m * 1e6:g} um: a negative clearance is a preload (every ball"
                " squeezed between the races), and beyond that the balls would yield",
            )
        )
    if g.inner_race_radius_m <= 0.5 * g.bore_m:
        errors.append(
            (
                "ball_diameter_mm",
                f"the inner groove (diameter {2e3 * g.inner_race_radius_m:.3f} mm) lies inside the"
                f" bore ({g.bore_m * 1e3:g} mm): the balls do not fit between the races",
            )
        )
    if g.outer_race_radius_m >= 0.5 * g.outer_diameter_m:
        errors.append(
            (
                "ball_diameter_mm",
                f"the outer groove (diameter {2e3 * g.outer_race_radius_m:.3f} mm) lies outside the"
                f" outer diameter ({g.outer_diameter_m * 1e3:g} mm): the balls do not fit",
            )
        )
    if g.n_balls >= 3:
        chord = 2 * g.pitch_radius_m * detmath.sin(math.pi / g.n_balls)
        if chord <= g.ball_diameter_m:
            errors.append(
                (
                    "n_balls",
                    f"{g.n_balls} balls of {g.ball_diameter_m * 1e3:g} mm overlap on a"
                    f" {g.pitch_diameter_m * 1e3:g} mm pitch circle (at most"
                    f" {_max_balls(g)})",
                )
            )
    for key, value, allowed in (
        ("young_modulus_gpa", g.young_modulus_pa, "> 0"),
        ("density_kg_m3", g.density_kg_m3, "> 0"),
    ):
        if not (math.isfinite(value) and value > 0):
            errors.append((key, f"must be {allowed}, got {value:g}"))
    if not (math.isfinite(g.poisson_ratio) and 0 <= g.poisson_ratio < 0.5):
        errors.append(("poisson_ratio", f"must lie in [0, 0.5), got {g.poisson_ratio:g}"))
    if g.catalog_mass_kg is not None and not errors:
        balls = g.n_balls * ball_mass_kg(g)
        least = balls / (1.0 - CAGE_MASS_SHARE)
        if not (math.isfinite(g.catalog_mass_kg) and g.catalog_mass_kg > least):
            errors.append(
                (
                    "catalog_mass_kg",
                    f"{g.catalog_mass_kg:g} kg leaves nothing for the rings: the balls and"
                    f" the cage alone weigh {least:.4g} kg",
                )
            )
    return errors


def _max_balls(g: BearingGeometry) -> int:
    """Most balls of this diameter that fit on the pitch circle without overlapping."""
    return int(math.pi / detmath.asin(min(1.0, g.ball_diameter_m / g.pitch_diameter_m)))


# --- catalogue ---------------------------------------------------------------------
_INCH = 25.4e-3

CATALOG: dict[str, BearingGeometry] = {
    # 6003: 17 x 35 x 10 mm (ISO 15 boundary dimensions). Internal geometry *inferred*:
    # 10 balls of 3/16 in on a 26 mm pitch circle reproduce SKF's C0 = 3.25 kN through
    # ISO 76's C0 = f0 Z Dw^2 (and ISO 281's C within SKF's usual +6 %); neither the SKF
    # catalogue nor the paper gives it. Groove
    # ratios 0.52/0.53 are the usual deep-groove values. Pd = 10 um, inside ISO 5753 CN
    # (3-18 um). Catalogue mass 0.039 kg (SKF).
    "6003": BearingGeometry(
        name="6003",
        n_balls=10,
        ball_diameter_m=3 / 16 * _INCH,
        pitch_diameter_m=26.0e-3,
        inner_groove_ratio=0.52,
        outer_groove_ratio=0.53,
        clearance_m=10e-6,
        bore_m=17e-3,
        outer_diameter_m=35e-3,
        width_m=10e-3,
        catalog_mass_kg=0.039,
        source="ISO 15 boundary; internal geometry inferred from SKF C0 via ISO 76",
    ),
    # 6205-2RS: the CWRU drive-end bearing. Case Western Reserve University Bearing Data
    # Center, "Bearing information": 9 balls, Dw 0.3126 in, dm 1.537 in, 0.9843 x 2.0472 x
    # 0.5906 in. Groove ratios assumed (0.52/0.53); Pd = 10 um inside CN (5-20 um).
    # Catalogue mass 0.128 kg (SKF).
    "6205-2RS": BearingGeometry(
        name="6205-2RS",
        n_balls=9,
        ball_diameter_m=0.3126 * _INCH,
        pitch_diameter_m=1.537 * _INCH,
        inner_groove_ratio=0.52,
        outer_groove_ratio=0.53,
        clearance_m=10e-6,
        bore_m=0.9843 * _INCH,
        outer_diameter_m=2.0472 * _INCH,
        width_m=0.5906 * _INCH,
        catalog_mass_kg=0.128,
        source="CWRU Bearing Data Center, drive-end bearing specifications",
    ),
    # 6203-2RS: the CWRU fan-end bearing (6203-2RS JEM SKF). Case Western Reserve University
    # Bearing Data Center, "Bearing information": 8 balls, Dw 0.2656 in, dm 1.122 in,
    # 0.6693 x 1.5748 x 0.4724 in (17 x 40 x 12 mm, the ISO 15 boundary of a 6203); its
    # published orders BPFI 4.9469, BPFO 3.0530, FTF 0.3817 and "rolling element" 3.9874,
    # which is 2 x BSF (tests/test_geometry.py). Groove ratios assumed (0.52/0.53) as for
    # the 6205; Pd = 10 um inside ISO 5753-1 group N (CN) for a bore over 10 up to 18 mm
    # (3-18 um), as for the 6003 of the same bore. Catalogue mass 0.067 kg (SKF, 6203-2RSH).
    "6203-2RS": BearingGeometry(
        name="6203-2RS",
        n_balls=8,
        ball_diameter_m=0.2656 * _INCH,
        pitch_diameter_m=1.122 * _INCH,
        inner_groove_ratio=0.52,
        outer_groove_ratio=0.53,
        clearance_m=10e-6,
        bore_m=0.6693 * _INCH,
        outer_diameter_m=1.5748 * _INCH,
        width_m=0.4724 * _INCH,
        catalog_mass_kg=0.067,
        source="CWRU Bearing Data Center, fan-end bearing specifications",
    ),
}


def catalog_names() -> list[str]:
    return sorted(CATALOG)


def lookup_bearing(name: str) -> BearingGeometry:
    """Catalogue entry by designation (``6205`` also finds ``6205-2RS``)."""
    key = str(name).strip().upper()
    for known, geometry in CATALOG.items():
        if key == known.upper() or key == known.split("-")[0].upper():
            return geometry
    raise KeyError(f"unknown bearing {name!r}; known bearings: {', '.join(catalog_names())}")


# --- kinematics --------------------------------------------------------------------
@dataclass(frozen=True)
class KinematicFrequencies:
    """Rolling-without-slip frequencies in Hz for a shaft speed ``shaft_hz``.

    ``bsf`` is the ball spin frequency relative to the cage (not 2 x BSF).
    """

    shaft_hz: float
    ftf: float
    bpfo: float
    bpfi: float
    bsf: float

    @property
    def orders(self) -> dict[str, float]:
        """The same frequencies in orders of the shaft speed."""
        s = self.shaft_hz
        return {
            "ftf": self.ftf / s,
            "bpfo": self.bpfo / s,
            "bpfi": self.bpfi / s,
            "bsf": self.bsf / s,
        }


def kinematic_frequencies(
    g: BearingGeometry, shaft_hz: float, contact_angle_rad: float = 0.0
) -> KinematicFrequencies:
    """FTF, BPFO, BPFI, BSF for a turning inner ring and a fixed outer ring.

    Harris & Kotzalas (5th ed.) ch. 9: ``FTF = fs/2 (1 - gamma)``, ``BPFO = Z FTF``,
    ``BPFI = Z (fs - FTF)``, ``BSF = fs dm / (2 Dw) (1 - gamma^2)`` with
    ``gamma = Dw cos(alpha) / dm``.
    """
    gamma = g.gamma * detmath.cos(contact_angle_rad)
    ftf = 0.5 * shaft_hz * (1.0 - gamma)
    return KinematicFrequencies(
        shaft_hz=shaft_hz,
        ftf=ftf,
        bpfo=g.n_balls * ftf,
        bpfi=g.n_balls * (shaft_hz - ftf),
        bsf=0.5 * shaft_hz * g.pitch_diameter_m / g.ball_diameter_m * (1.0 - gamma * gamma),
    )


# --- masses ------------------------------------------------------------------------
@dataclass(frozen=True)
class BodyInertia:
    mass_kg: float
    inertia_kg_m2: float  # polar moment about the bearing axis


@dataclass(frozen=True)
class BearingMasses:
    ball: BodyInertia
    inner_ring: BodyInertia
    outer_ring: BodyInertia
    cage: BodyInertia


def ball_mass_kg(g: BearingGeometry) -> float:
    """``rho pi Dw^3 / 6`` (the cube by multiplications: Python's ``**`` is libm's ``pow``,
    whose last bit depends on the CPU)."""
    dw = g.ball_diameter_m
    return g.density_kg_m3 * math.pi * (dw * dw * dw) / 6.0


def _annulus(r_in: float, r_out: float, width: float, density: float) -> BodyInertia:
    mass = density * math.pi * (r_out * r_out - r_in * r_in) * width
    return BodyInertia(mass, 0.5 * mass * (r_in * r_in + r_out * r_out))


def bearing_masses(g: BearingGeometry) -> BearingMasses:
    """Masses and polar inertias from the geometry and the steel density.

    Balls are exact (``rho pi Dw^3 / 6``, ``J = 2/5 m r^2``). Rings are annuli of the full
    width with shoulders ``SHOULDER_HEIGHT_FRACTION * Dw`` from the pitch circle, rescaled
    so rings + balls + cage make the catalogue mass when one is known (+-15 %,
    docs/model.md §1). The cage is ``CAGE_MASS_SHARE`` of the catalogue mass (or of the
    ring mass if none is known), on the pitch circle.
    """
    rb = g.ball_radius_m
    ball_mass = ball_mass_kg(g)
    ball = BodyInertia(ball_mass, 0.4 * ball_mass * (rb * rb))
    shoulder = SHOULDER_HEIGHT_FRACTION * g.ball_diameter_m
    inner = _annulus(0.5 * g.bore_m, g.pitch_radius_m - shoulder, g.width_m, g.density_kg_m3)
    outer = _annulus(
        g.pitch_radius_m + shoulder, 0.5 * g.outer_diameter_m, g.width_m, g.density_kg_m3
    )
    if g.catalog_mass_kg:
        cage_mass = CAGE_MASS_SHARE * g.catalog_mass_kg
        rings = g.catalog_mass_kg - g.n_balls * ball_mass - cage_mass
        scale = rings / (inner.mass_kg + outer.mass_kg)
        if scale > 0:
            inner = BodyInertia(inner.mass_kg * scale, inner.inertia_kg_m2 * scale)
            outer = BodyInertia(outer.mass_kg * scale, outer.inertia_kg_m2 * scale)
    else:
        cage_mass = CAGE_MASS_SHARE * (inner.mass_kg + outer.mass_kg + g.n_balls * ball_mass)
    cage = BodyInertia(cage_mass, cage_mass * (g.pitch_radius_m * g.pitch_radius_m))
    return BearingMasses(ball=ball, inner_ring=inner, outer_ring=outer, cage=cage)


def centrifugal_force_n(g: BearingGeometry, cage_speed_hz: float) -> float:
    """Ball centrifugal force ``m_b (dm/2) omega_c^2`` on the pitch circle (Harris & Kotzalas;
    docs/model.md §5)."""
    w = 2 * np.pi * cage_speed_hz
    return ball_mass_kg(g) * g.pitch_radius_m * (w * w)
