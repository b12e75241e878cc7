"""Output channels: names users write in ``sensor.channels`` and what each one records.

A channel is ``<body>.<quantity>``. Each maps to an observable of the integrator
(see ``integrator.integrate``): a state entry, a derivative entry or a contact force.
"""

from __future__ import annotations

import math
import re
from typing import NamedTuple

from .layout import (
    CAGE,
    CONTACT_CAGE,
    CONTACT_INNER,
    CONTACT_OUTER,
    FIRST_BALL_BODY,
    INNER_RING,
    OUTER_RING,
    StateLayout,
)

# the observable kinds of the integrator (bearing_cli.integrator: recorded and peak values)
STATE, DERIVATIVE, CONTACT, CONTACT_MAX = 0, 1, 2, 3

_RING_QUANTITIES = {
    "accel_x": ("acceleration", "m/s^2", "x"),
    "accel_y": ("acceleration", "m/s^2", "y"),
    "disp_x": ("displacement", "m", "x"),
    "disp_y": ("displacement", "m", "y"),
}
_BALL_QUANTITIES = {
    "inner_force_n": CONTACT_INNER,
    "outer_force_n": CONTACT_OUTER,
    "cage_force_n": CONTACT_CAGE,
}
_BALL = re.compile(r"^ball(\d+)\.(\w+)$")
# bodies whose state is recorded directly; the housing exists with structure.housing only
_RIGID_BODIES = ("outer_ring", "inner_ring", "housing")
# the accelerometer on the housing: the housing's acceleration through the sensor path
# (bearing_cli.sensor_path), applied to the recorded housing acceleration
SENSOR = "sensor"
_SENSOR_QUANTITIES = ("accel_x", "accel_y")


class Channel(NamedTuple):
    name: str
    quantity: str  # vocabulary of bearing-datasets: acceleration, displacement, force, speed
    unit: str
    axis: str  # x / y / none
    body: str

    @property
    def ball_index(self) -> int | None:
        """The ball a ball channel belongs to (None for the rings and the cage)."""
        match = re.fullmatch(r"ball(\d+)", self.body)
        return int(match.group(1)) if match else None


def parse_channel(name: str) -> Channel:
    """Validate a channel name (``ValueError`` lists the allowed forms). Ball numbers are
    normalised (``ball08`` and ``ball8`` are the same channel, named ``ball8``)."""
    allowed = (
        "outer_ring.accel_x|accel_y|disp_x|disp_y, inner_ring.accel_x|accel_y|disp_x|"
        "disp_y, housing.accel_x|accel_y|disp_x|disp_y, sensor.accel_x|accel_y, cage.speed_hz,"
        " ball<j>.inner_force_n|outer_force_n|cage_force_n|spin_hz"
    )
    body, _, quantity = name.partition(".")
    if body in _RIGID_BODIES and quantity in _RING_QUANTITIES:
        q, unit, axis = _RING_QUANTITIES[quantity]
        return Channel(name, q, unit, axis, body)
    if body == SENSOR and quantity in _SENSOR_QUANTITIES:
        q, unit, axis = _RING_QUANTITIES[quantity]
        return Channel(name, q, unit, axis, body)
    if name == "cage.speed_hz":
        return Channel(name, "speed", "Hz", "none", "cage")
    match = _BALL.match(name)
    if match:
        ball, quantity = f"ball{int(match.group(1))}", match.group(2)
        if quantity in _BALL_QUANTITIES:
            return Channel(f"{ball}.{quantity}", "force", "N", "radial", ball)
        if quantity == "spin_hz":
            return Channel(f"{ball}.{quantity}", "speed", "Hz", "none", ball)
    raise ValueError(f"unknown channel {name!r}; allowed: {allowed}")


def observable(name: str, layout: StateLayout) -> tuple[int, int, float]:
    """``(kind, index, scale)`` of a channel for the integrator; the recorded value times
    ``scale`` is the channel in its unit (a ``sensor.*`` channel records the housing's
    acceleration, which the simulation then sends through the sensor path)."""
    body, _, quantity = name.partition(".")
    if body in _RIGID_BODIES or body == SENSOR:
        if body in ("housing", SENSOR):
            if not layout.housing:
                raise ValueError(f"channel {name!r} needs a housing (structure.housing)")
            b = layout.housing_body
        else:
            b = OUTER_RING if body == "outer_ring" else INNER_RING
        k = 0 if quantity.endswith("x") else 1
        if quantity.startswith("accel"):
            return DERIVATIVE, layout.vel(b, k), 1.0
        return STATE, layout.pos(b, k), 1.0
    if name == "cage.speed_hz":
        return STATE, layout.vel(CAGE, 2), 1.0 / (2 * math.pi)
    match = _BALL.match(name)
    if match:
        j = int(match.group(1))
        if j >= layout.n_balls:
            raise ValueError(f"channel {name!r}: the bearing has balls 0..{layout.n_balls - 1}")
        if match.group(2) == "spin_hz":  # absolute spin (negative: against the orbit)
            return STATE, layout.vel(FIRST_BALL_BODY + j, 2), 1.0 / (2 * math.pi)
        return CONTACT, _BALL_QUANTITIES[match.group(2)] * layout.n_balls + j, 1.0
    raise ValueError(f"unknown channel {name!r}")
