"""Indices of the model's state and fault arrays, without numba (cheap to import).

See ``kernel/__init__.py`` for the full description of the state: bodies ``0`` inner ring, ``1``
outer ring, ``2`` cage, ``3 + j`` ball ``j``; three DoFs (x, y, phi) each; ``y = [q, q']``.
The rings and the cage come first, body by body; the balls follow coordinate by
coordinate (all x, then all y, then all phi), so the kernel's loops over the balls read
and write contiguous memory. An optional housing (body ``3 + Z``, between the outer ring
and ground) comes last, so a model without one keeps exactly today's state.
"""

from __future__ import annotations

from enum import IntEnum
from typing import Literal, NamedTuple, get_args


class Surface(IntEnum):
    """The rolling surfaces, numbered as the rows of the fault arrays: the outer race, the
    inner race, then the balls (ball ``j``'s row is ``Surface.BALL + j``). The kernel
    compares with these members directly (numba folds them to integers); scenarios spell
    them ``outer_race``, ``inner_race`` and ``ball`` (``config_name``)."""

    OUTER_RACE = 0
    INNER_RACE = 1
    BALL = 2

    @classmethod
    def named(cls, config_name: str) -> Surface:
        """The member a scenario names (``"outer_race"`` -> ``Surface.OUTER_RACE``)."""
        return cls[config_name.upper()]

    @property
    def config_name(self) -> str:
        return self.name.lower()

    @property
    def is_race(self) -> bool:
        return self is not Surface.BALL

    @property
    def ring(self) -> int:
        """The body carrying a race."""
        if self is Surface.BALL:
            raise ValueError("a ball is not carried by a ring")
        return OUTER_RING if self is Surface.OUTER_RACE else INNER_RING


RACES = (Surface.OUTER_RACE, Surface.INNER_RACE)
# the surfaces as scenarios spell them (``Surface.config_name``), for their schemas
SurfaceName = Literal["outer_race", "inner_race", "ball"]
RaceName = Literal["outer_race", "inner_race"]
assert get_args(SurfaceName) == tuple(s.config_name for s in Surface)
assert get_args(RaceName) == tuple(s.config_name for s in RACES)

# Bodies.
INNER_RING = 0
OUTER_RING = 1
CAGE = 2
FIRST_BALL_BODY = 3

# Coordinates of a body (``k`` in ``StateLayout.pos``) and the DoFs of the rings and the
# cage in q (``3 b + k``).
X, Y, PHI = 0, 1, 2
N_BODY_DOF = 3
INNER_X, INNER_Y, INNER_PHI = (N_BODY_DOF * INNER_RING + k for k in (X, Y, PHI))
OUTER_X, OUTER_Y, OUTER_PHI = (N_BODY_DOF * OUTER_RING + k for k in (X, Y, PHI))
CAGE_X, CAGE_Y, CAGE_PHI = (N_BODY_DOF * CAGE + k for k in (X, Y, PHI))
# Index of the first ball coordinate in q (after the rings and the cage).
FIRST_BALL_DOF = N_BODY_DOF * FIRST_BALL_BODY

# Rows of the kernel's per-ball work array (``work[row, j]`` for ball ``j``). Each race
# contact has a block of rows in the same order (offsets ``RACE_*``); the normal forces
# and slip ratios are the contact output the integrator can record.
(
    RACE_FORCE,  # normal force (N)
    RACE_SLIP,  # slip ratio
    RACE_FX,  # force of the race on the ball, x and y (N)
    RACE_FY,
    RACE_FT,  # its tangential (traction) component along t = (-n_y, n_x)
    RACE_DEV,  # change of the deflection from surface deviations (m), when faulty
    RACE_SLOPE_RACE,  # d(dr)/d(theta) of the race and of the ball there (m/rad)
    RACE_SLOPE_BALL,
    RACE_FACTOR,  # stiffness-window factor
    RACE_ANGLE,  # contact angle in the fixed frame (rad), when faults need it
    RACE_U_RACE,  # position of the contact in the race's profile table
    RACE_PIT_OFFSET,  # the contact's distance from a pit's centre along the race (m)
    RACE_PIT_RADIUS,  # that pit's radius (m); 0: no pit under the contact
    RACE_PIT_SUPPORT,  # 1 - the share of the Hertz load the pit takes out (pit.py)
) = range(14)
N_RACE_ROWS = 14
# the races' blocks, in the order of ``Surface``
OUTER_ROWS = N_RACE_ROWS * int(Surface.OUTER_RACE)
INNER_ROWS = N_RACE_ROWS * int(Surface.INNER_RACE)
CONTACT_OUTER = OUTER_ROWS + RACE_FORCE
SLIP_OUTER = OUTER_ROWS + RACE_SLIP
CONTACT_INNER = INNER_ROWS + RACE_FORCE
SLIP_INNER = INNER_ROWS + RACE_SLIP
POCKET_ROWS = N_RACE_ROWS * len(RACES)
CONTACT_CAGE = POCKET_ROWS  # pocket normal force (N)
POCKET_FX = POCKET_ROWS + 1  # force of the ball on its pocket, x and y (N)
POCKET_FY = POCKET_ROWS + 2
POCKET_TORQUE = POCKET_ROWS + 3  # its moment about the cage centre (N m)
EDGE_FX = POCKET_ROWS + 4  # forces of edge elements on the ball (N, N m)
EDGE_FY = POCKET_ROWS + 5
EDGE_TORQUE = POCKET_ROWS + 6
# the balls' state, copied from y, and their pockets' directions (cos, sin, angle)
BALL_ROWS = POCKET_ROWS + 7
BALL_X, BALL_Y, BALL_VX, BALL_VY, BALL_SPIN = range(BALL_ROWS, BALL_ROWS + 5)
POCKET_COS, POCKET_SIN, POCKET_ANGLE = range(BALL_ROWS + 5, BALL_ROWS + 8)
N_WORK_ROWS = BALL_ROWS + 8


def work_lanes(n_balls: int) -> int:
    """Columns of the work array: the balls padded to whole SIMD vectors of the CPU numba
    compiles for. With AVX2 the kernel's loops over the balls run 4 doubles a vector and
    from 4 iterations on (9 balls: 12 lanes, 3 vector iterations; 16 lanes take 1-4 % more
    instructions, 10 leave 2 iterations scalar: docs/speed.md, session 9). On AVX-512 (8
    doubles a vector) session 5 found them vectorised only from 16 iterations on, so
    there the rule is at least 16 lanes in multiples of 8. Session 17 measured it again on
    a Zen 4 VM: 12 lanes there take 1.2-1.4x the time of 16, and 12 lanes in 4-double
    vectors (LLVM's ``prefer-256-bit``) gain nothing (-9 to +10 %). The padding lanes
    hold a ball far outside the bearing, so they carry no force: the records do not
    depend on the padding."""
    from llvmlite import binding  # here: this module does not import numba otherwise
    from numba.core import config

    features = config.CPU_FEATURES  # NUMBA_CPU_FEATURES, as numba's own target
    if features is None:
        features = binding.get_host_cpu_features().flatten()
    if "+avx512f" in features.split(","):
        return max(16, -(-n_balls // 8) * 8)
    return -(-n_balls // 4) * 4


def housing_dof(n_balls: int) -> int:
    """Index in q of the housing's x coordinate (y and phi follow), after the balls."""
    return FIRST_BALL_DOF + N_BODY_DOF * n_balls


class StateLayout(NamedTuple):
    n_balls: int
    housing: bool = False  # a housing body between the outer ring and ground

    @property
    def housing_body(self) -> int:
        """Body index of the housing (only meaningful when ``housing``)."""
        return FIRST_BALL_BODY + self.n_balls

    @property
    def n_bodies(self) -> int:
        return FIRST_BALL_BODY + self.n_balls + int(self.housing)

    @property
    def n_dof(self) -> int:
        return N_BODY_DOF * self.n_bodies

    @property
    def n_state(self) -> int:
        return 2 * self.n_dof

    def pos(self, body: int, k: int) -> int:
        """Index of coordinate ``k`` (0 x, 1 y, 2 phi) of ``body`` in the state."""
        if body < FIRST_BALL_BODY:
            return N_BODY_DOF * body + k
        if self.housing and body == self.housing_body:
            return housing_dof(self.n_balls) + k
        return FIRST_BALL_DOF + k * self.n_balls + body - FIRST_BALL_BODY

    def vel(self, body: int, k: int) -> int:
        return self.n_dof + self.pos(body, k)
