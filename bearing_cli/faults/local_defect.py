"""``local_defect``: a gap in a surface with rounded edges (the paper's second model), or
a round pit in a race narrower than the contact.

``shape: slot`` (the paper's): the gap spans the whole contact. A ball entering it loses
the surface and meets the circles rounding its edges (the kernel's edge elements); that
contact is Hertzian with the circle's curvature, so entry and exit impacts come from
geometry. The sharp-edge closed forms (how deep a ball sinks into a gap) are in
``surfaces.py``.

``shape: pit`` (a race only): a round pit of diameter ``width_mm``, as EDM seeds them. The
race beside the pit still carries the ball, whose contact force loses the share of its
Hertz load the pit's area carried (``pit.py``); no edge elements.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from .. import detmath, surfaces
from ..geometry import BearingGeometry
from ..hertz import ContactCurvature, hertz_constant_exact
from ..layout import FIRST_BALL_BODY, Surface
from .base import CheckContext, Fault
from .spin_axis import ABSENT_RAD, BallSpinAxis, passage_schedule

if TYPE_CHECKING:
    from .arrays import FaultArraysBuilder
    from .labels import LabelParts

# Depth given to a gap without ``depth_um``: far beyond any drop (the sharp-edge drop,
# docs/model.md §10, is 65 um for a 1 mm gap on the 6003's inner race), so its bottom is
# never touched.
THROUGH_DEPTH_M = 1e-3


def edge_hertz_constant(
    g: BearingGeometry, edge_radius_m: float, surface: Surface, race: Surface | None = None
) -> float:
    """``K`` (N/m^1.5) of a fault element of radius ``re`` (exact Hertz, ``hertz.py``).

    * race element (``surface`` a race): the ball (``2/Dw`` both ways) on a convex circle
      ``1/re`` in the rolling direction, with the groove's transverse curvature
      ``-1/(f Dw)`` of that race;
    * ball element (``surface`` ``Surface.BALL``) on ``race``: the element (``1/re``
      rolling, the ball's ``2/Dw`` transverse) on the race (``+1/R_i`` convex inner,
      ``-1/R_o`` concave outer, groove ``-1/(f Dw)`` transverse).
    """
    dw = g.ball_diameter_m
    if surface != Surface.BALL:
        curv = ContactCurvature(
            2.0 / dw, 2.0 / dw, 1.0 / edge_radius_m, -1.0 / (g.groove_ratio(surface) * dw)
        )
    else:
        rho_21 = (
            1.0 / g.inner_race_radius_m
            if race == Surface.INNER_RACE
            else -1.0 / g.outer_race_radius_m
        )
        curv = ContactCurvature(
            1.0 / edge_radius_m, 2.0 / dw, rho_21, -1.0 / (g.groove_ratio(race) * dw)
        )
    return hertz_constant_exact(curv, g.young_modulus_pa, g.poisson_ratio)


def defect_drop_m(g: BearingGeometry, surface: Surface, width_m: float) -> float:
    """How deep the mating body reaches into a sharp-edged gap (docs/model.md §10): the
    ball centre's drop for a race gap; for a ball gap the larger of the two races' reach."""
    rb = g.ball_radius_m
    if surface != Surface.BALL:
        return surfaces.race_gap_drop_m(g.surface_radius_m(surface), rb, width_m, surface)
    return max(
        surfaces.ball_gap_drop_m(rb, g.outer_race_radius_m, width_m, Surface.OUTER_RACE),
        surfaces.ball_gap_drop_m(rb, g.inner_race_radius_m, width_m, Surface.INNER_RACE),
    )


class LocalDefect(Fault):
    """A gap in a surface with rounded edges (the paper's second fault model)."""

    label_detail: ClassVar[str] = "local"
    # without spin_axis an entry dumps as before it existed (run ids, seeds, labels)
    added_fields = ("spin_axis", "shape")

    kind: Literal["local_defect"]
    position_deg: float = Field(
        270.0,
        ge=-360,
        le=360,
        allow_inf_nan=False,
        description="centre of the gap, degrees from +x in the surface's frame",
    )
    width_mm: float = Field(
        ge=0, allow_inf_nan=False, description="arc length of the gap (a pit: its diameter), mm"
    )
    shape: Literal["slot", "pit"] = Field(
        "slot",
        description="slot: a gap across the whole contact, the ball drops onto its edges;"
        " pit (races): a round pit, the race beside it still carries the ball (pit.py)",
    )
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
    spin_axis: BallSpinAxis | None = Field(
        None,
        description="surface ball: the ball's spin axis wanders, so the defect meets the"
        " races only at some passages, off the track's centre (spin_axis.py); omit for the"
        " planar model's defect, on the track at every passage",
    )

    @model_validator(mode="after")
    def _defect(self):
        if self.rolling_surface == Surface.BALL and self.ball_index is None:
            raise ValueError("a local defect on a ball needs ball_index")
        if self.spin_axis is not None and self.rolling_surface != Surface.BALL:
            raise ValueError(f"spin_axis is only for surface: ball (got {self.surface})")
        if self.shape == "pit" and self.rolling_surface == Surface.BALL:
            raise ValueError(
                "shape: pit is for a race (outer_race or inner_race); a ball's defect is a"
                " slot whose chord follows the defect's place in the contact (spin_axis)"
            )
        if self.shape == "pit" and self.depth_um is not None:
            raise ValueError(
                "depth_um: a ball sinks a few um into a pit narrower than its contact"
                " (pit.pit_sink_m), never to the bottom; leave depth_um out for shape: pit"
            )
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

    def is_active(self) -> bool:
        return not (self.width_mm == 0.0 or self.depth_um == 0.0)

    # --- checks ---------------------------------------------------------------------------
    def errors(self, index: int, ctx: CheckContext) -> list[tuple[str, str]]:
        """The gap must fit on its surface, be bridged by the ball, be no deeper than the
        ball reaches, have edges that fit, and not overlap another gap."""
        if self.width_mm <= 0:
            return []
        g = ctx.geometry
        surface = self.rolling_surface
        radius = g.surface_radius_m(surface)
        w = self.width_mm * 1e-3
        circumference = 2 * math.pi * radius
        if self.shape == "pit":
            return self._pit_errors(index, ctx, radius)
        if w >= circumference:
            return [
                (
                    "width_mm",
                    f"a {self.width_mm:g} mm gap is wider than the {self.surface_name} itself"
                    f" ({circumference * 1e3:.3f} mm round)",
                )
            ]
        try:
            drop = defect_drop_m(g, surface, w)
        except ValueError:
            return [("width_mm", self._unbridgeable(g, radius))]
        errors = []
        if self.depth_um is not None and self.depth_um * 1e-6 > drop:
            errors.append(("depth_um", self._too_deep(drop)))
        re = self.edge_radius_mm * 1e-3
        rho_e = radius + (re if surface == Surface.OUTER_RACE else -re)
        if rho_e <= re:
            message = f"{self.edge_radius_mm:g} mm does not fit on the {self.surface_name}"
            return [*errors, ("edge_radius_mm", message)]
        half = w / (2 * radius) + detmath.asin(re / rho_e)
        centre = math.radians(self.position_deg)
        for j in ctx.claim_arc((surface, self.ball_index), index, centre, half):
            errors.append(
                (
                    "position_deg",
                    f"this gap overlaps the gap of faults.{j} on the {self.surface_name}",
                )
            )
        return errors

    def _pit_errors(self, index: int, ctx: CheckContext, radius: float) -> list:
        """A pit must be narrower than the ball (its rims then stay out of reach: the
        sink is a few um, ``pit.py``) and not overlap another gap."""
        g = ctx.geometry
        if self.width_mm * 1e-3 >= g.ball_diameter_m:
            return [
                (
                    "width_mm",
                    f"a {self.width_mm:g} mm pit is as wide as the"
                    f" {g.ball_diameter_m * 1e3:.4g} mm ball or wider: the ball would fall in;"
                    " shape: pit is for pits narrower than the ball",
                )
            ]
        half = 0.5 * self.width_mm * 1e-3 / radius
        centre = math.radians(self.position_deg)
        return [
            ("position_deg", f"this pit overlaps the gap of faults.{j} on the {self.surface_name}")
            for j in ctx.claim_arc((self.rolling_surface, self.ball_index), index, centre, half)
        ]

    def _unbridgeable(self, g: BearingGeometry, radius: float) -> str:
        limit = (
            2 * radius * detmath.asin(g.ball_radius_m / radius)
            if self.rolling_surface != Surface.BALL
            else math.pi * g.ball_radius_m
        )
        return (
            f"a {self.width_mm:g} mm gap on the {self.surface_name} is wider than the ball"
            f" can bridge (at most {limit * 1e3:.3f} mm): the ball would"
            " fall in and meet the gap's walls, which are not modelled"
        )

    def _too_deep(self, drop: float) -> str:
        return (
            f"{self.depth_um:g} um is deeper than the ball can reach in a {self.width_mm:g}"
            f" mm gap on the {self.surface_name}: resting on both edges it sinks only"
            f" {drop * 1e6:.2f} um (sharp-edge geometry), so it never touches a deeper"
            " bottom"
            f" and the depth changes nothing; give depth_um <= {drop * 1e6:.2f}, or"
            " leave it out for a gap whose bottom is never touched"
        )

    # --- kernel arrays and label ------------------------------------------------------------
    def add_arrays(self, arrays: FaultArraysBuilder, index: int) -> None:
        """One gap row (the window where the surface is missing) and the edge elements on
        the body carrying the surface, gated by that row."""
        g = arrays.geometry
        surface = self.rolling_surface
        radius = g.surface_radius_m(surface)
        re = self.edge_radius_mm * 1e-3
        centre = math.radians(self.position_deg)
        if self.shape == "pit":
            arrays.add_pit(surface, centre, 0.5 * self.width_mm * 1e-3)
            return
        elements, half = surfaces.edge_elements(
            radius,
            centre,
            self.width_mm * 1e-3,
            re,
            material_outside=(surface == Surface.OUTER_RACE),
            per_edge=self.n_edge_elements,
        )
        depth = THROUGH_DEPTH_M if self.depth_um is None else self.depth_um * 1e-6
        if surface == Surface.BALL:
            row = Surface.BALL + self.ball_index
            body = FIRST_BALL_BODY + self.ball_index
            k_out = edge_hertz_constant(g, re, Surface.BALL, Surface.OUTER_RACE)
            k_in = edge_hertz_constant(g, re, Surface.BALL, Surface.INNER_RACE)
        else:
            row = surface
            body = surface.ring
            k_out = k_in = edge_hertz_constant(g, re, surface)
        schedule = self._passage_half_widths(arrays, index, half)
        gap_row = arrays.add_gap(row, centre, half, depth, schedule)
        for e in elements:
            side = 0.0 if schedule is None else math.copysign(1.0, e.angle_rad - centre)
            arrays.add_edge(body, e, k_out, gap_row, k_in, side)

    def _passage_half_widths(self, arrays: FaultArraysBuilder, index: int, half: float):
        """With ``spin_axis``: the gap window's half-width (rad) at each passage (its chord's
        half angle plus the edge fillet's, ``ABSENT_RAD`` where the defect misses the
        contact), from ``rng([seed, index, ball_index])``; else ``None``."""
        if self.spin_axis is None:
            return None
        g = arrays.geometry
        rb = g.ball_radius_m
        w = self.width_mm * 1e-3
        rng = np.random.default_rng([arrays.seed, index, self.ball_index])
        _, chord = passage_schedule(g, self.spin_axis, w, arrays.radial_load_n, rng)
        fillet = half - w / (2.0 * rb)
        return np.where(chord > 0.0, chord / (2.0 * rb) + fillet, ABSENT_RAD)

    def add_label(self, label: LabelParts) -> None:
        label.size_mm = max(label.size_mm, self.width_mm)
        # a gap whose bottom is never touched marks the depth -1 (the entries' order decides
        # between such a gap and a later one of finite depth)
        label.depth_um = -1.0 if self.depth_um is None else max(label.depth_um, self.depth_um)
