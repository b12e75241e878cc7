"""Faults the model cannot represent: each kind's own checks, and the one check that
looks at all faults together (the radial play left between the races)."""

from __future__ import annotations

import numpy as np

from ..geometry import BearingGeometry
from ..layout import RACES, Surface
from .base import CheckContext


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
    ctx = CheckContext(g, shaft_speed_hz, sample_rate_hz)
    z = g.n_balls
    for i, f in enumerate(faults):
        where = f"faults.{i}"
        if f.rolling_surface == Surface.BALL and f.ball_index is not None and f.ball_index >= z:
            errors.append(
                (f"{where}.ball_index", f"the bearing has balls 0..{z - 1}, got {f.ball_index}")
            )
            continue
        errors.extend((f"{where}.{key}", message) for key, message in f.errors(i, ctx))
    errors.extend(radial_play_errors(faults, g))
    return errors


def radial_play_errors(faults: list, g: BearingGeometry) -> list[tuple[str, str]]:
    """Radius deviations: the inward peaks met by one ball must fit in the radial play
    Pd/2 (the outer and inner race's, and twice the largest on one ball)."""
    play_um = 0.5 * g.clearance_m * 1e6
    z = g.n_balls
    inward = dict.fromkeys(RACES, 0.0)
    ball_dev = np.zeros(z)
    last_field = {}
    for i, f in enumerate(faults):
        deviation = f.radius_deviation()
        if deviation is None or deviation[1] == 0.0:
            continue
        key, a = deviation
        surface = f.rolling_surface
        if surface == Surface.BALL:
            idx = f.ball_indices(z)
            if any(j >= z for j in idx):
                continue
            ball_dev[idx] += a
        else:
            inward[surface] += a
        last_field[surface] = f"faults.{i}.{key}"
    ball_max = float(ball_dev.max(initial=0.0))
    outer, inner = inward[Surface.OUTER_RACE], inward[Surface.INNER_RACE]
    total = outer + inner + 2.0 * ball_max
    # a preloaded bearing (Pd < 0) squeezes every ball by design: a deviation adds to that
    # squeeze, which the quasi-static start and the contacts handle like any other
    if total == 0.0 or play_um < 0.0 or total <= play_um + 1e-12:
        return []
    field = list(last_field.values())[-1]
    return [
        (
            field,
            f"radius deviations of up to {total:g} um towards the balls (outer race"
            f" {outer:g}, inner race {inner:g}, twice the ball's"
            f" {ball_max:g}) exceed the radial play Pd/2 ="
            f" {play_um:g} um of this bearing: where the peaks meet, a ball would be squeezed"
            " between the races with the rings centred; reduce the deviation or raise"
            " bearing.clearance_um",
        )
    ]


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
