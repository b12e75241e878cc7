"""A ball defect that meets the races only now and then: the ball's spin axis wanders.

Why (docs/model.md §12): the planar model turns every ball about
the bearing's axis, so a defect on the ball's equator crosses both contacts at every ball
revolution. In a deep-groove bearing under radial load (zero contact angle) nothing fixes a
ball's spin axis in the ball: spin about the contact normals (from the groove curvature's
differential slip, the cage pocket's friction and gyroscopic moments) turns the ball about
the line of its two contacts, so the great circle the races roll on -- the *track* --
moves over the ball's surface (Harris & Kotzalas, *Rolling Bearing Analysis* 5th ed.,
vol. 2, ball spin and gyroscopic motion). A defect therefore lies in the track only for part
of the revolutions, and off the track's centre line at most of those: this is the reason
commonly given why ball faults of the CWRU data are hard to see (Smith & Randall, MSSP 64-65
(2015) 100-131; Randall & Antoni, MSSP 25 (2011) 485-520).

The model, in the ball's own frame:

* the spin axis ``a`` performs isotropic Brownian motion on the unit sphere with angular
  diffusion coefficient ``D`` (rad^2 per ball revolution): no direction in the ball is
  preferred, so the motion has no drift and its stationary law is uniform;
* the defect sits at the unit vector ``d``; its distance from the track's central plane is
  ``y = r u`` with ``u = d . a`` (``r`` the ball radius). By Archimedes' hat-box theorem
  ``u`` is uniform on [-1, 1] under the stationary law;
* it is sampled at every passage of the defect through a contact (two per revolution:
  outer, then inner race), a discrete walk whose steps are von Mises-Fisher rotations with
  ``coth k - 1/k = exp(-D)``, so ``E[a_m . a_0] = exp(-2 D t_m)`` (``t_m = m / 2``
  revolutions) holds exactly at the sample times, as for the continuous motion. The step
  acts on ``u`` alone by the spherical law of cosines,
  ``u' = w u + sqrt((1 - w^2)(1 - u^2)) cos(phi)`` (``w`` the step's cosine, ``phi``
  uniform): ``d`` need not be drawn;
* the defect (a pit of diameter ``w_d``) touches the contact when ``|y| < h``,
  ``h = a_c + w_d / 2``, with ``a_c`` the Hertz contact ellipse's semi-axis across the
  rolling direction at that race (at the most loaded ball, Stribeck's ``Q = 5 F_r / Z``).
  Its chance of doing so is ``h / r`` under the stationary law (the duty cycle);
* at such a passage the planar gap is given the chord ``c = w_d (1 - (y/h)^2)^(1/4)``: the
  load the pit takes out of the contact is ~ the Hertz pressure at its place,
  ``p ~ sqrt(1 - (y/a)^2)``, the drop of the ball into a gap grows as ``c^2`` (its sagitta,
  ``surfaces.ball_gap_drop_m``) and the approach of a Hertz contact as the load lost, so
  ``c^2 ~ sqrt(1 - (y/h)^2)`` (``a`` widened by the pit's radius so that the chord vanishes
  where the pit leaves the ellipse). On the centre line ``c = w_d``: the planar defect.

With ``D = 0`` and the defect started on the centre line the schedule is the planar
defect at every passage. The schedule covers ``SCHEDULE_REVOLUTIONS`` ball revolutions and
repeats after them.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, ConfigDict, Field
from scipy.optimize import brentq

from .. import detmath
from ..geometry import BearingGeometry
from ..hertz import contact_semi_axes_m, race_curvature
from ..layout import Surface

# Ball revolutions the schedule covers (a 6205 at 30 Hz: 58 s), then it repeats.
SCHEDULE_REVOLUTIONS = 4096
# Half-width given to a passage where the defect misses the contact: never inside.
ABSENT_RAD = -1.0
# Stribeck's share of a radial load on the most loaded ball, Q = 5 F_r / Z (nominal play;
# Harris & Kotzalas vol. 1, ch. 7)
STRIBECK_FACTOR = 5.0


class BallSpinAxis(BaseModel):
    """How the spin axis of a defective ball wanders (``faults[i].spin_axis``)."""

    model_config = ConfigDict(extra="forbid")

    diffusion_rad2_per_rev: float = Field(
        ge=0,
        le=100,
        allow_inf_nan=False,
        description="angular diffusion coefficient of the ball's spin axis in the ball, rad^2"
        " per ball revolution (0: a fixed axis; the axis decorrelates in 1/(2 D) revolutions)",
    )
    start_latitude_deg: float | None = Field(
        None,
        ge=-90,
        le=90,
        allow_inf_nan=False,
        description="the defect's angle from the track's central plane at the start, deg;"
        " omit to draw it from the stationary law (a ball that has run a while)",
    )
    track_half_width_mm: float | None = Field(
        None,
        ge=0,
        le=10,
        allow_inf_nan=False,
        description="half-width of the contact across the rolling direction, mm; omit for"
        " the Hertz semi-axis at the most loaded ball (5 F_r / Z) of each race",
    )


def langevin_kappa(mean_cos: float) -> float:
    """Concentration ``k`` of the von Mises-Fisher law on the sphere whose mean cosine
    ``coth k - 1/k`` is ``mean_cos`` (in (0, 1))."""
    if mean_cos > 1.0 - 1e-4:
        return 1.0 / (1.0 - mean_cos)  # coth k = 1 to double precision for k > 19
    if mean_cos < 1e-4:
        return 3.0 * mean_cos  # L(k) = k/3 - k^3/45 + ...

    def excess(k):
        return 1.0 / detmath.tanh(k) - 1.0 / k - mean_cos

    return brentq(excess, 1e-6, 1e5, xtol=1e-12)


def latitude_walk(
    rng: np.random.Generator, n_steps: int, diffusion_per_step: float, start: float | None
) -> np.ndarray:
    """``u_m = d . a_m`` at ``n_steps`` steps of a von Mises-Fisher walk of the axis ``a``
    whose ``E[a_m . a_0] = exp(-2 diffusion_per_step m)``; ``u_0 = start`` or, for ``None``,
    drawn uniform on [-1, 1] (the stationary law)."""
    u0 = rng.uniform(-1.0, 1.0) if start is None else start
    u = np.empty(n_steps)
    u[0] = u0
    if diffusion_per_step == 0.0:
        u[:] = u0
        return u
    k = langevin_kappa(detmath.exp(-2.0 * diffusion_per_step))
    xi = rng.random(n_steps - 1)
    if k < 1e-4:  # uniform to within a mean cosine of k/3
        w = 2.0 * xi - 1.0
    else:  # cosine of each step's angle (exact inversion of the vMF law on the sphere)
        floor = detmath.exp(-2.0 * k)
        w = np.clip(1.0 + detmath.log_array(xi + (1.0 - xi) * floor) / k, -1.0, 1.0)
    side = np.sqrt(1.0 - w * w) * detmath.cos_array(rng.uniform(0.0, 2.0 * math.pi, n_steps - 1))
    x = u0
    for m in range(n_steps - 1):
        x = w[m] * x + side[m] * math.sqrt(max(1.0 - x * x, 0.0))
        u[m + 1] = x
    return u


def track_half_widths_m(
    g: BearingGeometry, spin: BallSpinAxis, radial_load_n: float, width_m: float
) -> tuple[float, float]:
    """``h = a_c + w_d / 2`` (m) at the outer and the inner race."""
    if spin.track_half_width_mm is not None:
        a = (spin.track_half_width_mm * 1e-3,) * 2
    else:
        q = STRIBECK_FACTOR * max(radial_load_n, 0.0) / g.n_balls
        a = tuple(
            contact_semi_axes_m(race_curvature(g, race), q, g.young_modulus_pa, g.poisson_ratio)[0]
            for race in (Surface.OUTER_RACE, Surface.INNER_RACE)
        )
    return a[0] + 0.5 * width_m, a[1] + 0.5 * width_m


def effective_chord_m(width_m: float, offset_m: np.ndarray, half_track_m: float) -> np.ndarray:
    """Chord ``w_d (1 - (y/h)^2)^(1/4)`` of the planar gap at a passage ``y`` off the
    track's centre; 0 where ``|y| >= h`` (the defect misses the contact)."""
    x = -1.0
    if half_track_m > 0:
        ratio = np.asarray(offset_m) / half_track_m
        x = 1.0 - ratio * ratio
    return width_m * np.sqrt(np.sqrt(np.maximum(x, 0.0)))


def passage_schedule(
    g: BearingGeometry,
    spin: BallSpinAxis,
    width_m: float,
    radial_load_n: float,
    rng: np.random.Generator,
    n_revolutions: int = SCHEDULE_REVOLUTIONS,
) -> tuple[np.ndarray, np.ndarray]:
    """Per passage ``m`` (even: outer race, odd: inner race of revolution ``m // 2``): the
    defect's offset ``y_m`` (m) from the track's centre, and the chord of the planar gap
    (m; 0 where it misses the contact)."""
    n = 2 * n_revolutions
    start = None
    if spin.start_latitude_deg is not None:
        start = detmath.sin(math.radians(spin.start_latitude_deg))
    u = latitude_walk(rng, n, 0.5 * spin.diffusion_rad2_per_rev, start)
    y = g.ball_radius_m * u
    h_outer, h_inner = track_half_widths_m(g, spin, radial_load_n, width_m)
    chord = np.empty(n)
    chord[0::2] = effective_chord_m(width_m, y[0::2], h_outer)
    chord[1::2] = effective_chord_m(width_m, y[1::2], h_inner)
    return y, chord


def duty_cycle(g: BearingGeometry, half_track_m: float) -> float:
    """Share of passages on which the defect touches a contact under the stationary law,
    ``min(h / r, 1)`` (``u`` uniform on [-1, 1])."""
    return min(half_track_m / g.ball_radius_m, 1.0)
