"""Fault models: their scenario entries, labels and the kernel arrays they become.

The kernel (``kernel.py``) knows four fault mechanisms, all indexed by *surface*
(0 outer race, 1 inner race, 2 + j ball j): a radius-deviation table, local gaps,
stiffness windows and edge elements. This module turns the ``faults:`` entries of a
scenario into those arrays and into the run's label. The geometry of each model is in
``surfaces.py`` (plain functions: the paper's equations and the sharp-edge closed forms
of a ball resting on a gap's edges).

Entries (one YAML mapping each under ``faults:``, told apart by ``kind``; combinable):

* ``local_defect`` -- the paper's second model: a gap at ``position_deg`` of arc width
  ``width_mm`` and depth ``depth_um`` (omit it for a gap whose bottom the ball never
  reaches), its two edges rounded by ``n_edge_elements`` circles of ``edge_radius_mm``
  each. A ball entering the gap loses the surface and meets the edge circles; that contact
  is Hertzian with the circle's curvature, so entry and exit impacts come from geometry.
* ``waviness`` -- one sinusoid of ``amplitude_um`` and whole ``order`` (paper eq. 2).
* ``roughness`` -- ``n_components`` sinusoids with random amplitudes, phases and distinct
  orders in ``[order_min, order_max]``, scaled to ``max_deviation_um`` (paper eqs. 3-5),
  drawn from the run's seed.
* ``stiffness_window`` -- the paper's simplest model: the Hertz constant of a race contact
  multiplied by ``stiffness_factor`` while the ball lies inside ``window_deg``.

``surface`` is ``outer_race`` (fixed ring frame), ``inner_race`` (rotating with the inner
ring; angles at t = 0 from +x) or ``ball`` (the ball's frame; ``ball_index`` picks the ball,
left out for a profile on every ball). Angles are degrees from +x in that surface's frame;
the default radial load points to 270 deg, so the load zone of the outer race is there.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, fields
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from . import surfaces
from .geometry import BearingGeometry, kinematic_frequencies
from .hertz import ContactCurvature, hertz_constant_exact

PROFILE_TABLE_SIZE = 4096  # the largest table
# Highest order the table carries: 16 points per wave keep the cubic Hermite error of
# sin(k theta) below (2 pi / 16)^4 / 384 = 6e-5 of its amplitude.
POINTS_PER_WAVE = 16
MAX_TABLE_ORDER = PROFILE_TABLE_SIZE // POINTS_PER_WAVE
MIN_TABLE_SIZE = 256


def profile_table_size(faults: list) -> int:
    """Points of the periodic profile tables: a power of two with POINTS_PER_WAVE points
    on the shortest wave of any profile (small tables stay in the L1 cache: the kernel
    reads them at every contact)."""
    orders = [
        f.order if isinstance(f, Waviness) else f.order_max
        for f in faults
        if isinstance(f, Waviness | Roughness)
    ]
    need = POINTS_PER_WAVE * max(orders, default=1)
    return int(min(PROFILE_TABLE_SIZE, max(MIN_TABLE_SIZE, 1 << (need - 1).bit_length())))


# Depth given to a gap without ``depth_um``: far beyond any drop (O9: 65 um for a 1 mm gap
# on the 6003's inner race), so its bottom is never touched.
THROUGH_DEPTH_M = 1e-3
# Orders of a surface must pass the contact below this share of the Nyquist frequency, so
# the anti-alias filter (flat to 0.84 Nyquist) keeps their lines.
NYQUIST_SHARE = 0.84

Surface = Literal["outer_race", "inner_race", "ball"]
RaceSurface = Literal["outer_race", "inner_race"]


class _Fault(BaseModel):
    model_config = ConfigDict(extra="forbid")

    surface: Surface = Field(description="outer_race, inner_race or ball")
    ball_index: int | None = Field(
        None, ge=0, description="ball carrying the fault (surface: ball); omit for every ball"
    )

    @model_validator(mode="after")
    def _ball_index(self):
        if self.surface != "ball" and self.ball_index is not None:
            raise ValueError(f"ball_index is only for surface: ball (got {self.surface})")
        return self


class LocalDefect(_Fault):
    """A gap in a surface with rounded edges (the paper's second fault model)."""

    kind: Literal["local_defect"]
    position_deg: float = Field(
        270.0,
        allow_inf_nan=False,
        description="centre of the gap, degrees from +x in the surface's frame",
    )
    width_mm: float = Field(ge=0, allow_inf_nan=False, description="arc length of the gap, mm")
    depth_um: float | None = Field(
        None,
        ge=0,
        allow_inf_nan=False,
        description="depth of the gap, um; omit for a gap whose bottom is never touched",
    )
    edge_radius_mm: float = Field(
        0.05,
        ge=1e-4,
        le=1.0,
        allow_inf_nan=False,
        description="radius of the circular fault elements rounding each edge, mm",
    )
    n_edge_elements: int = Field(
        1, ge=1, le=8, description="fault elements per edge, stacked down the gap's wall"
    )

    @model_validator(mode="after")
    def _defect(self):
        if self.surface == "ball" and self.ball_index is None:
            raise ValueError("a local defect on a ball needs ball_index")
        if (
            self.depth_um is not None
            and self.depth_um > 0
            and self.width_mm > 0
            and (self.edge_radius_mm * 1e3 > self.depth_um)
        ):
            raise ValueError(
                f"edge_radius_mm: a {self.edge_radius_mm:g} mm rounded edge needs a wall at"
                f" least that high, but the gap is {self.depth_um:g} um deep; use"
                f" edge_radius_mm <= {self.depth_um * 1e-3:g} or omit depth_um"
            )
        return self


class Waviness(_Fault):
    """One sinusoidal radius deviation of whole order (paper eq. 2)."""

    kind: Literal["waviness"]
    amplitude_um: float = Field(ge=0, allow_inf_nan=False, description="amplitude, um")
    order: int = Field(ge=1, le=MAX_TABLE_ORDER, description="whole waves per circumference")
    phase_deg: float = Field(0.0, allow_inf_nan=False, description="phase of the sinusoid")


class Roughness(_Fault):
    """Generalised roughness: a sum of random sinusoids scaled to a maximum deviation
    (paper eqs. 3-5; the paper used N = 50 and 0.5 um, the pump 1.3 um)."""

    kind: Literal["roughness"]
    max_deviation_um: float = Field(
        ge=0, allow_inf_nan=False, description="largest |radius deviation|, um"
    )
    n_components: int = Field(50, ge=1, le=MAX_TABLE_ORDER, description="number of sinusoids")
    order_min: int = Field(2, ge=1, le=MAX_TABLE_ORDER, description="lowest order drawn")
    order_max: int = Field(60, ge=1, le=MAX_TABLE_ORDER, description="highest order drawn")

    @model_validator(mode="after")
    def _orders(self):
        if self.order_min > self.order_max:
            raise ValueError(f"order_min ({self.order_min}) is above order_max ({self.order_max})")
        n = self.order_max - self.order_min + 1
        if self.n_components > n:
            raise ValueError(
                f"n_components: {self.n_components} distinct orders do not fit in"
                f" [{self.order_min}, {self.order_max}] ({n} orders)"
            )
        return self


class StiffnessWindow(_Fault):
    """Contact stiffness of a race multiplied by ``stiffness_factor`` inside a window."""

    kind: Literal["stiffness_window"]
    surface: RaceSurface = Field(description="outer_race or inner_race")
    position_deg: float = Field(270.0, allow_inf_nan=False, description="window centre, deg")
    window_deg: float = Field(gt=0, lt=360, allow_inf_nan=False, description="window width")
    stiffness_factor: float = Field(
        ge=0, le=1, allow_inf_nan=False, description="Hertz constant multiplier inside"
    )


FaultSpec = Annotated[
    LocalDefect | Waviness | Roughness | StiffnessWindow, Field(discriminator="kind")
]

_SURFACE_INDEX = {"outer_race": 0, "inner_race": 1}
_FAULT_TYPE = {"outer_race": "outer", "inner_race": "inner", "ball": "rolling_element"}
_DETAIL = {
    "local_defect": "local",
    "waviness": "waviness",
    "roughness": "roughness",
    "stiffness_window": "stiffness",
}
_TYPE_ORDER = ["inner", "outer", "rolling_element", "cage", "unbalance"]


@dataclass(frozen=True)
class FaultArrays:
    """The fault fields of ``kernel.KernelParams`` (see there for their meaning).

    ``need_angles`` summarises whether any contact angle is needed; the kernel derives its
    own per-race flags (``simulation._kernel_fault_fields``), and ``_asdict`` passes on only
    the fields ``KernelParams`` has.
    """

    profile_on: np.ndarray
    profile_value_m: np.ndarray
    profile_slope_m_rad: np.ndarray
    gap_surface: np.ndarray
    gap_center_rad: np.ndarray
    gap_half_width_rad: np.ndarray
    gap_depth_m: np.ndarray
    window_surface: np.ndarray
    window_center_rad: np.ndarray
    window_half_width_rad: np.ndarray
    window_factor: np.ndarray
    edge_body: np.ndarray
    edge_angle_rad: np.ndarray
    edge_center_radius_m: np.ndarray
    edge_radius_m: np.ndarray
    edge_hertz_n_m15: np.ndarray
    need_angles: bool
    edge_gap: np.ndarray
    edge_hertz_inner_n_m15: np.ndarray

    def _asdict(self) -> dict:
        from .kernel import KernelParams

        known = set(KernelParams._fields)
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name in known}


# --- geometry of the surfaces ---------------------------------------------------------
def _surface_radius(g: BearingGeometry, surface: str) -> float:
    return {
        "outer_race": g.outer_race_radius_m,
        "inner_race": g.inner_race_radius_m,
        "ball": g.ball_radius_m,
    }[surface]


def _groove_ratio(g: BearingGeometry, race: str) -> float:
    return g.outer_groove_ratio if race == "outer" else g.inner_groove_ratio


def edge_hertz_constant(
    g: BearingGeometry, edge_radius_m: float, surface: str, race: str | None = None
) -> float:
    """``K`` (N/m^1.5) of a fault element of radius ``re`` (exact Hertz, ``hertz.py``).

    * race element (``surface`` outer_race / inner_race): the ball (``2/Dw`` both ways) on a
      convex circle ``1/re`` in the rolling direction, with the groove's transverse
      curvature ``-1/(f Dw)`` of that race;
    * ball element (``surface`` ball) on ``race``: the element (``1/re`` rolling, the
      ball's ``2/Dw`` transverse) on the race (``+1/R_i`` convex inner, ``-1/R_o``
      concave outer, groove ``-1/(f Dw)`` transverse).
    """
    dw = g.ball_diameter_m
    if surface in ("outer_race", "inner_race"):
        r = "outer" if surface == "outer_race" else "inner"
        curv = ContactCurvature(
            2.0 / dw, 2.0 / dw, 1.0 / edge_radius_m, -1.0 / (_groove_ratio(g, r) * dw)
        )
    else:
        rho_21 = 1.0 / g.inner_race_radius_m if race == "inner" else -1.0 / g.outer_race_radius_m
        curv = ContactCurvature(
            1.0 / edge_radius_m, 2.0 / dw, rho_21, -1.0 / (_groove_ratio(g, race) * dw)
        )
    return hertz_constant_exact(curv, g.young_modulus_pa, g.poisson_ratio)


def defect_drop_m(g: BearingGeometry, surface: str, width_m: float) -> float:
    """How deep the mating body reaches into a sharp-edged gap (O9 drop): the ball centre's
    drop for a race gap; for a ball gap the larger of the two races' reach."""
    rb = g.ball_radius_m
    if surface == "outer_race":
        return surfaces.race_gap_drop_m(g.outer_race_radius_m, rb, width_m, "outer")
    if surface == "inner_race":
        return surfaces.race_gap_drop_m(g.inner_race_radius_m, rb, width_m, "inner")
    return max(
        surfaces.ball_gap_drop_m(rb, g.outer_race_radius_m, width_m, "outer"),
        surfaces.ball_gap_drop_m(rb, g.inner_race_radius_m, width_m, "inner"),
    )


def surface_speed_hz(g: BearingGeometry, surface: str, shaft_speed_hz: float) -> float:
    """Rate (rev/s) at which the contact travels round ``surface``, rolling without slip:
    cage speed on the outer race, shaft minus cage on the inner race, BSF on a ball."""
    kin = kinematic_frequencies(g, shaft_speed_hz)
    return {"outer_race": kin.ftf, "inner_race": shaft_speed_hz - kin.ftf, "ball": kin.bsf}[surface]


def _ball_indices(fault, n_balls: int) -> list[int]:
    if fault.surface != "ball":
        return []
    return list(range(n_balls)) if fault.ball_index is None else [fault.ball_index]


def _profile_max_um(fault) -> float:
    if isinstance(fault, Waviness):
        return fault.amplitude_um
    if isinstance(fault, Roughness):
        return fault.max_deviation_um
    return 0.0


def fault_errors(
    faults: list,
    g: BearingGeometry,
    shaft_speed_hz: float | None = None,
    sample_rate_hz: float | None = None,
) -> list[tuple[str, str]]:
    """Faults the model cannot represent, as ``(field, message)`` pairs (empty if sound).

    ``field`` is ``faults.<i>.<key>``. The checks that need the speed and the sample rate run
    only when they are given.
    """
    errors: list[tuple[str, str]] = []
    z = g.n_balls
    windows: dict[tuple, list[tuple[int, float, float]]] = {}
    for i, f in enumerate(faults):
        where = f"faults.{i}"
        if f.surface == "ball" and f.ball_index is not None and f.ball_index >= z:
            errors.append(
                (f"{where}.ball_index", f"the bearing has balls 0..{z - 1}, got {f.ball_index}")
            )
            continue
        radius = _surface_radius(g, f.surface)
        name = f.surface.replace("_", " ")
        if isinstance(f, LocalDefect) and f.width_mm > 0:
            w = f.width_mm * 1e-3
            circumference = 2 * math.pi * radius
            if w >= circumference:
                errors.append(
                    (
                        f"{where}.width_mm",
                        f"a {f.width_mm:g} mm gap is wider than the {name} itself"
                        f" ({circumference * 1e3:.3f} mm round)",
                    )
                )
                continue
            try:
                drop = defect_drop_m(g, f.surface, w)
            except ValueError:
                limit = (
                    2 * radius * math.asin(g.ball_radius_m / radius)
                    if f.surface != "ball"
                    else math.pi * g.ball_radius_m
                )
                errors.append(
                    (
                        f"{where}.width_mm",
                        f"a {f.width_mm:g} mm gap on the {name} is wider than the ball"
                        f" can bridge (at most {limit * 1e3:.3f} mm): the ball would"
                        " fall in and meet the gap's walls, which are not modelled",
                    )
                )
                continue
            if f.depth_um is not None and f.depth_um * 1e-6 > drop:
                errors.append(
                    (
                        f"{where}.depth_um",
                        f"{f.depth_um:g} um is deeper than the ball can reach in a {f.width_mm:g}"
                        f" mm gap on the {name}: resting on both edges it sinks only"
                        f" {drop * 1e6:.2f} um (sharp-edge geometry), so it never touches a deeper"
                        " bottom"
                        f" and the depth changes nothing; give depth_um <= {drop * 1e6:.2f}, or"
                        " leave it out for a gap whose bottom is never touched",
                    )
                )
            re = f.edge_radius_mm * 1e-3
            rho_e = radius + (re if f.surface == "outer_race" else -re)
            if rho_e <= re:
                errors.append(
                    (
                        f"{where}.edge_radius_mm",
                        f"{f.edge_radius_mm:g} mm does not fit on the {name}",
                    )
                )
                continue
            half = w / (2 * radius) + math.asin(re / rho_e)
            key = (f.surface, f.ball_index)
            c = math.radians(f.position_deg)
            for j, c2, half2 in windows.get(key, []):
                sep = abs((c - c2 + math.pi) % (2 * math.pi) - math.pi)
                if sep < half + half2:
                    errors.append(
                        (
                            f"{where}.position_deg",
                            f"this gap overlaps the gap of faults.{j} on the {name}",
                        )
                    )
            windows.setdefault(key, []).append((i, c, half))
        if isinstance(f, Roughness | Waviness) and shaft_speed_hz and sample_rate_hz:
            k = f.order_max if isinstance(f, Roughness) else f.order
            key = "order_max" if isinstance(f, Roughness) else "order"
            rate = surface_speed_hz(g, f.surface, shaft_speed_hz)
            limit = NYQUIST_SHARE * 0.5 * sample_rate_hz
            if k * rate > limit:
                errors.append(
                    (
                        f"{where}.{key}",
                        f"order {k} on the {name} passes a contact at {k} x {rate:.1f} Hz ="
                        f" {k * rate / 1e3:.1f} kHz, above the {limit / 1e3:.1f} kHz the record"
                        f" resolves at sensor.sample_rate_hz = {sample_rate_hz:g} (0.84 x"
                        f" Nyquist); at most order {int(limit // rate)} there",
                    )
                )
    # radius deviations: the inward peaks met by one ball must fit in the radial play Pd/2
    play_um = 0.5 * g.clearance_m * 1e6
    inward = {"outer_race": 0.0, "inner_race": 0.0}
    ball_dev = np.zeros(z)
    last_field = {}
    for i, f in enumerate(faults):
        a = _profile_max_um(f)
        if a == 0.0:
            continue
        key = "amplitude_um" if isinstance(f, Waviness) else "max_deviation_um"
        if f.surface == "ball":
            idx = _ball_indices(f, z)
            if any(j >= z for j in idx):
                continue
            ball_dev[idx] += a
            last_field["ball"] = f"faults.{i}.{key}"
        else:
            inward[f.surface] += a
            last_field[f.surface] = f"faults.{i}.{key}"
    total = inward["outer_race"] + inward["inner_race"] + 2.0 * float(ball_dev.max(initial=0.0))
    if total > play_um + 1e-12:
        field = list(last_field.values())[-1]
        errors.append(
            (
                field,
                f"radius deviations of up to {total:g} um towards the balls (outer race"
                f" {inward['outer_race']:g}, inner race {inward['inner_race']:g}, twice the ball's"
                f" {float(ball_dev.max(initial=0.0)):g}) exceed the radial play Pd/2 ="
                f" {play_um:g} um of this bearing: where the peaks meet, a ball would be squeezed"
                " between the races with the rings centred; reduce the deviation or raise"
                " bearing.clearance_um",
            )
        )
    return errors


def check_faults(
    faults: list,
    g: BearingGeometry,
    shaft_speed_hz: float | None = None,
    sample_rate_hz: float | None = None,
) -> None:
    """Raise ``ValueError`` naming every bad field (see ``fault_errors``)."""
    errors = fault_errors(faults, g, shaft_speed_hz, sample_rate_hz)
    if errors:
        raise ValueError("; ".join(f"{field}: {msg}" for field, msg in errors))


# --- kernel arrays --------------------------------------------------------------------
def surface_profile(
    fault, seed: int, fault_index: int, ball: int | None = None
) -> surfaces.Profile:
    """The profile of a ``waviness`` or ``roughness`` entry (on ball ``ball``), from
    ``numpy.random.default_rng([seed, fault_index, ball])``: reproducible, and independent
    between entries and between balls."""
    if isinstance(fault, Waviness):
        return surfaces.sinusoid_profile(
            fault.amplitude_um * 1e-6, fault.order, math.radians(fault.phase_deg)
        )
    rng = np.random.default_rng([seed, 0xFA, fault_index, 0 if ball is None else ball + 1])
    return surfaces.random_profile(
        fault.n_components, fault.order_min, fault.order_max, fault.max_deviation_um * 1e-6, rng
    )


def fault_arrays(
    faults: list,
    geometry: BearingGeometry,
    seed: int,
    *,
    shaft_speed_hz: float | None = None,
    sample_rate_hz: float | None = None,
) -> FaultArrays:
    """Kernel arrays for ``faults`` (an empty list gives a healthy bearing).

    Raises ``ValueError`` naming the field for a fault the model cannot represent (the
    speed- and sample-rate checks only when those are given). A local defect of zero width
    or zero depth, a waviness or roughness of zero amplitude and a stiffness factor of 1
    leave the bearing healthy and add nothing.
    """
    g = geometry
    check_faults(faults, g, shaft_speed_hz, sample_rate_hz)
    z = g.n_balls
    n_surfaces = 2 + z
    n = profile_table_size(faults)
    value = np.zeros((n_surfaces, n))
    slope = np.zeros((n_surfaces, n))
    profile_on = np.zeros(n_surfaces, dtype=np.int64)
    gaps: list[tuple[int, float, float, float]] = []
    wins: list[tuple[int, float, float, float]] = []
    edges: list[tuple[int, float, float, float, float, int, float]] = []

    for i, f in enumerate(faults):
        if isinstance(f, Waviness | Roughness):
            if _profile_max_um(f) == 0.0:
                continue
            if f.surface == "ball":
                targets = [(2 + j, j) for j in _ball_indices(f, z)]
            else:
                targets = [(_SURFACE_INDEX[f.surface], None)]
            for surface, ball in targets:
                v, s = surfaces.profile_table(surface_profile(f, seed, i, ball), n)
                value[surface] += v
                slope[surface] += s
                profile_on[surface] = 1
        elif isinstance(f, StiffnessWindow):
            if f.stiffness_factor == 1.0:
                continue
            wins.append(
                (
                    _SURFACE_INDEX[f.surface],
                    math.radians(f.position_deg),
                    0.5 * math.radians(f.window_deg),
                    f.stiffness_factor,
                )
            )
        elif isinstance(f, LocalDefect):
            if f.width_mm == 0.0 or f.depth_um == 0.0:
                continue
            radius = _surface_radius(g, f.surface)
            re = f.edge_radius_mm * 1e-3
            centre = math.radians(f.position_deg)
            elements, half = surfaces.edge_elements(
                radius,
                centre,
                f.width_mm * 1e-3,
                re,
                material_outside=(f.surface == "outer_race"),
                per_edge=f.n_edge_elements,
            )
            depth = THROUGH_DEPTH_M if f.depth_um is None else f.depth_um * 1e-6
            if f.surface == "ball":
                surface = 2 + f.ball_index
                body = 3 + f.ball_index
                k_out = edge_hertz_constant(g, re, "ball", "outer")
                k_in = edge_hertz_constant(g, re, "ball", "inner")
            else:
                surface = _SURFACE_INDEX[f.surface]
                body = 1 if f.surface == "outer_race" else 0  # outer ring / inner ring body
                k_out = k_in = edge_hertz_constant(g, re, f.surface)
            gap_row = len(gaps)
            gaps.append((surface, centre, half, depth))
            for e in elements:
                edges.append(
                    (body, e.angle_rad, e.center_radius_m, e.radius_m, k_out, gap_row, k_in)
                )

    if not profile_on.any():
        value = np.zeros((n_surfaces, 1))
        slope = np.zeros((n_surfaces, 1))

    def col(rows, k, dtype=float):
        return np.array([r[k] for r in rows], dtype=dtype)

    return FaultArrays(
        profile_on=profile_on,
        profile_value_m=value,
        profile_slope_m_rad=slope,
        gap_surface=col(gaps, 0, np.int64),
        gap_center_rad=col(gaps, 1),
        gap_half_width_rad=col(gaps, 2),
        gap_depth_m=col(gaps, 3),
        window_surface=col(wins, 0, np.int64),
        window_center_rad=col(wins, 1),
        window_half_width_rad=col(wins, 2),
        window_factor=col(wins, 3),
        edge_body=col(edges, 0, np.int64),
        edge_angle_rad=col(edges, 1),
        edge_center_radius_m=col(edges, 2),
        edge_radius_m=col(edges, 3),
        # ball-attached elements touch both races: K against the outer race here, against
        # the inner race in edge_hertz_inner_n_m15 (the grooves' conformity differs: fi 0.52
        # against fo 0.53 for the 6003, 15 % apart); race elements have one constant
        edge_hertz_n_m15=col(edges, 4),
        need_angles=bool(profile_on.any() or gaps or wins),
        edge_gap=col(edges, 5, np.int64),
        edge_hertz_inner_n_m15=col(edges, 6),
    )


# --- labels ---------------------------------------------------------------------------
def scenario_label(faults: list, unbalance_n: float) -> dict:
    """Label of a run in the bearing-datasets (schema 2) vocabulary.

    ``fault_type`` '+'-joins the distinct faulty parts (``inner``, ``outer``,
    ``rolling_element``, then ``unbalance``), ``fault_location`` gives each one's position
    in the same order (``test_bearing`` for the simulated bearing, ``rig_shaft`` for an
    unbalance), ``fault_detail`` '+'-joins the finer kinds (``local``, ``waviness``,
    ``roughness``, ``stiffness``, ``unbalance``). Beside them: ``fault_size_mm`` (the widest
    local defect, 0 without one), ``fault_depth_um`` (-1 for a gap whose bottom is never
    touched), ``fault_amplitude_um`` (largest waviness amplitude or roughness deviation),
    ``fault_orders`` and ``faults_json`` (every entry's parameters). Faults that leave the
    bearing healthy (zero width, depth or amplitude, a stiffness factor of 1) are not
    counted.
    """
    types: list[str] = []
    details: list[str] = []
    size = depth = amplitude = 0.0
    orders: list[str] = []
    active = []
    for f in faults:
        if isinstance(f, LocalDefect) and (f.width_mm == 0.0 or f.depth_um == 0.0):
            continue
        if isinstance(f, Waviness | Roughness) and _profile_max_um(f) == 0.0:
            continue
        if isinstance(f, StiffnessWindow) and f.stiffness_factor == 1.0:
            continue
        active.append(f)
        t = _FAULT_TYPE[f.surface]
        if t not in types:
            types.append(t)
        d = _DETAIL[f.kind]
        if d not in details:
            details.append(d)
        if isinstance(f, LocalDefect):
            size = max(size, f.width_mm)
            depth = -1.0 if f.depth_um is None else max(depth, f.depth_um)
        elif isinstance(f, Waviness):
            amplitude = max(amplitude, f.amplitude_um)
            orders.append(str(f.order))
        elif isinstance(f, Roughness):
            amplitude = max(amplitude, f.max_deviation_um)
            orders.append(f"{f.order_min}-{f.order_max}")
    types.sort(key=_TYPE_ORDER.index)
    locations = ["test_bearing"] * len(types)
    if unbalance_n > 0:
        types.append("unbalance")
        locations.append("rig_shaft")
        details.append("unbalance")
    if not types:
        return {
            "fault_type": "normal",
            "fault_location": "none",
            "fault_detail": "none",
            "fault_size_mm": 0.0,
            "fault_depth_um": 0.0,
            "fault_amplitude_um": 0.0,
            "fault_orders": "none",
            "faults_json": "[]",
        }
    return {
        "fault_type": "+".join(types),
        "fault_location": "+".join(locations),
        "fault_detail": "+".join(details),
        "fault_size_mm": float(size),
        "fault_depth_um": float(depth),
        "fault_amplitude_um": float(amplitude),
        "fault_orders": ",".join(orders) or "none",
        "faults_json": json.dumps([f.model_dump(mode="json") for f in active]),
    }
