"""The kernel's fault arrays, built by asking each fault to add itself.

The kernel (``kernel/``) knows four fault mechanisms, all indexed by *surface*
(``layout.Surface``: the outer race, the inner race, ball ``j`` at ``Surface.BALL + j``):
a radius-deviation table, local gaps, stiffness windows and edge elements.
``FaultArraysBuilder`` collects them row by row; each fault kind's ``add_arrays`` says
which rows it adds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import pit, surfaces
from ..geometry import BearingGeometry
from ..layout import Surface
from .checks import check_faults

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
    orders = [k for f in faults if (k := f.profile_order()) is not None]
    need = POINTS_PER_WAVE * max(orders, default=1)
    return int(min(PROFILE_TABLE_SIZE, max(MIN_TABLE_SIZE, 1 << (need - 1).bit_length())))


@dataclass(frozen=True)
class FaultArrays:
    """The fault arrays, one row per gap, window or edge element (their meaning: the
    ``faults`` group of ``parameters.KernelParams``), and the profile tables the kernel
    receives as Hermite coefficients (``parameters.fault_params``)."""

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
    edge_gap: np.ndarray
    edge_hertz_inner_n_m15: np.ndarray
    gap_schedule: np.ndarray
    gap_schedule_half_rad: np.ndarray
    edge_shift_side: np.ndarray
    gap_pit_radius_m: np.ndarray
    pit_on: np.ndarray
    pit_table: np.ndarray
    pit_a_per_root_m: np.ndarray
    pit_b_over_a: np.ndarray


class FaultArraysBuilder:
    """Rows of the fault arrays of one bearing, added fault by fault (``add_*``), then
    ``finish``-ed. ``seed`` is the run's, for profiles and schedules drawn at random;
    ``radial_load_n`` sizes the contacts (a ball defect's track, ``spin_axis.py``)."""

    def __init__(
        self, geometry: BearingGeometry, seed: int, table_size: int, radial_load_n: float = 0.0
    ):
        self.geometry = geometry
        self.seed = seed
        self.radial_load_n = radial_load_n
        self.table_size = table_size
        n_surfaces = Surface.BALL + geometry.n_balls  # the races, then every ball
        self._value = np.zeros((n_surfaces, table_size))
        self._slope = np.zeros((n_surfaces, table_size))
        self._profile_on = np.zeros(n_surfaces, dtype=np.int64)
        self._gaps: list[tuple[int, float, float, float, float]] = []
        self._gap_schedule: list[int] = []
        self._schedules: list[np.ndarray] = []
        self._windows: list[tuple[int, float, float, float]] = []
        self._edges: list[tuple[int, float, float, float, float, int, float, float]] = []

    def add_profile(self, row: int, profile: surfaces.Profile) -> None:
        """Add a radius-deviation profile to surface ``row``'s table."""
        v, s = surfaces.profile_table(profile, self.table_size)
        self._value[row] += v
        self._slope[row] += s
        self._profile_on[row] = 1

    def add_window(self, row: int, centre_rad: float, half_rad: float, factor: float) -> None:
        """Scale the Hertz constant of race ``row``'s contacts by ``factor`` in a window."""
        self._windows.append((row, centre_rad, half_rad, factor))

    def add_gap(
        self,
        row: int,
        centre_rad: float,
        half_rad: float,
        depth_m: float,
        passage_half_rad: np.ndarray | None = None,
    ) -> int:
        """A gap in surface ``row``; returns its gap row (for ``add_edge``).
        ``passage_half_rad`` (a ball's gap): its half-width at each passage through a
        contact, outer and inner race alternating (``spin_axis.passage_schedule``)."""
        self._gaps.append((row, centre_rad, half_rad, depth_m, 0.0))
        if passage_half_rad is None:
            self._gap_schedule.append(-1)
        else:
            self._gap_schedule.append(len(self._schedules))
            self._schedules.append(np.asarray(passage_half_rad, dtype=float))
        return len(self._gaps) - 1

    def add_pit(self, race: Surface, centre_rad: float, radius_m: float) -> None:
        """A round pit of radius ``radius_m`` in ``race`` (``pit.py``): a gap row that
        removes no depth and carries the pit's radius, over the arc a contact can overlap."""
        half = pit.window_half_rad(self.geometry, race, radius_m, self.radial_load_n)
        self._gaps.append((int(race), centre_rad, half, 0.0, radius_m))
        self._gap_schedule.append(-1)

    def add_edge(
        self,
        body: int,
        element: surfaces.EdgeElement,
        hertz_outer_n_m15: float,
        gap_row: int,
        hertz_inner_n_m15: float,
        shift_side: float = 0.0,
    ) -> None:
        """An edge element on ``body``, gated by gap ``gap_row``; its Hertz constants
        against the outer race and (ball elements) the inner race. ``shift_side`` (+-1, on
        a gap with a passage schedule): the side of the gap's centre it sits on, where it
        follows the gap's half-width at each passage."""
        e = element
        row = (e.angle_rad, e.center_radius_m, e.radius_m, hertz_outer_n_m15)
        self._edges.append((body, *row, gap_row, hertz_inner_n_m15, shift_side))

    def finish(self) -> FaultArrays:
        value, slope = self._value, self._slope
        if not self._profile_on.any():
            value = np.zeros((value.shape[0], 1))
            slope = np.zeros((slope.shape[0], 1))
        gaps, wins, edges = self._gaps, self._windows, self._edges

        def col(rows, k, dtype=float):
            return np.array([r[k] for r in rows], dtype=dtype)

        pit_radius = col(gaps, 4)
        races = (Surface.OUTER_RACE, Surface.INNER_RACE)
        pit_on = np.array([(pit_radius[col(gaps, 0, np.int64) == r] > 0).any() for r in races])
        if pit_on.any():
            shapes = [pit.ellipse_shape(self.geometry, r) for r in races]
            pit_table = np.stack([pit.removed_share_table(ratio) for _, ratio in shapes])
        else:
            shapes = [(0.0, 0.0)] * 2
            pit_table = np.zeros((2, 2, 2))
        return FaultArrays(
            profile_on=self._profile_on,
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
            # ball-attached elements touch both races: K against the outer race here,
            # against the inner race in edge_hertz_inner_n_m15 (the grooves' conformity
            # differs: fi 0.52 against fo 0.53 for the 6003, 15 % apart); race elements
            # have one constant
            edge_hertz_n_m15=col(edges, 4),
            edge_gap=col(edges, 5, np.int64),
            edge_hertz_inner_n_m15=col(edges, 6),
            gap_schedule=np.array(self._gap_schedule, dtype=np.int64),
            gap_schedule_half_rad=(
                np.stack(self._schedules) if self._schedules else np.zeros((0, 2))
            ),
            edge_shift_side=col(edges, 7),
            gap_pit_radius_m=pit_radius,
            pit_on=pit_on.astype(np.int64),
            pit_table=pit_table,
            pit_a_per_root_m=np.array([a for a, _ in shapes]),
            pit_b_over_a=np.array([ratio for _, ratio in shapes]),
        )


def fault_arrays(
    faults: list,
    geometry: BearingGeometry,
    seed: int,
    *,
    shaft_speed_hz: float | None = None,
    sample_rate_hz: float | None = None,
    radial_load_n: float = 0.0,
) -> FaultArrays:
    """Kernel arrays for ``faults`` (an empty list gives a healthy bearing).

    Raises ``ValueError`` naming the field for a fault the model cannot represent (the
    speed- and sample-rate checks only when those are given; ``radial_load_n`` sizes the
    contacts a ball defect's spin-axis model needs). A fault of zero size (a local
    defect of zero width or depth, a waviness or roughness of zero amplitude, a stiffness
    factor of 1) leaves the bearing healthy and adds nothing.
    """
    check_faults(faults, geometry, shaft_speed_hz, sample_rate_hz)
    builder = FaultArraysBuilder(geometry, seed, profile_table_size(faults), radial_load_n)
    for i, f in enumerate(faults):
        if f.is_active():
            f.add_arrays(builder, i)
    return builder.finish()
