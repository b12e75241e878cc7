"""Indices of the model's state and fault arrays, without numba (cheap to import).

See ``kernel.py`` for the full description of the state: bodies ``0`` inner ring, ``1``
outer ring, ``2`` cage, ``3 + j`` ball ``j``; three DoFs (x, y, phi) each; ``y = [q, q']``.
"""

from __future__ import annotations

from typing import NamedTuple

# Surfaces in the fault arrays.
OUTER_RACE = 0
INNER_RACE = 1
FIRST_BALL = 2

# Bodies.
INNER_RING = 0
OUTER_RING = 1
CAGE = 2
FIRST_BALL_BODY = 3

# Columns of the per-ball contact output (``contact_out[j, column]``).
CONTACT_INNER, CONTACT_OUTER, CONTACT_CAGE, SLIP_INNER, SLIP_OUTER = range(5)
N_CONTACT_COLUMNS = 5


class StateLayout(NamedTuple):
    n_balls: int

    @property
    def n_bodies(self) -> int:
        return self.n_balls + 3

    @property
    def n_dof(self) -> int:
        return 3 * self.n_bodies

    @property
    def n_state(self) -> int:
        return 2 * self.n_dof

    def pos(self, body: int, k: int) -> int:
        """Index of coordinate ``k`` (0 x, 1 y, 2 phi) of ``body`` in the state."""
        return 3 * body + k

    def vel(self, body: int, k: int) -> int:
        return self.n_dof + 3 * body + k
