"""Fault models: their scenario entries, labels and the kernel arrays they become.

The kernel (``kernel.py``) knows four fault mechanisms, all indexed by *surface*
(0 outer race, 1 inner race, 2 + j ball j): a radius-deviation table, local gaps,
stiffness windows and edge elements. This module turns the ``faults:`` entries of a
scenario into those arrays and into the run's label.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydantic import BaseModel, ConfigDict

from .geometry import BearingGeometry

PROFILE_TABLE_SIZE = 4096


class FaultSpec(BaseModel):
    """Placeholder until the fault models land: no fault entry is accepted yet."""

    model_config = ConfigDict(extra="forbid")


class FaultArrays(NamedTuple):
    """The fault fields of ``kernel.KernelParams`` (see there for their meaning)."""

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


def fault_arrays(faults: list, geometry: BearingGeometry, seed: int) -> FaultArrays:
    """Kernel arrays for ``faults`` (an empty list gives a healthy bearing)."""
    n_surfaces = 2 + geometry.n_balls
    empty_f = np.zeros(0)
    empty_i = np.zeros(0, dtype=np.int64)
    return FaultArrays(
        profile_on=np.zeros(n_surfaces, dtype=np.int64),
        profile_value_m=np.zeros((n_surfaces, 1)),
        profile_slope_m_rad=np.zeros((n_surfaces, 1)),
        gap_surface=empty_i, gap_center_rad=empty_f, gap_half_width_rad=empty_f,
        gap_depth_m=empty_f,
        window_surface=empty_i, window_center_rad=empty_f, window_half_width_rad=empty_f,
        window_factor=empty_f,
        edge_body=empty_i, edge_angle_rad=empty_f, edge_center_radius_m=empty_f,
        edge_radius_m=empty_f, edge_hertz_n_m15=empty_f,
        need_angles=False,
    )


def scenario_label(faults: list, unbalance_n: float) -> dict:
    """Label of a run in the bearing-datasets (schema 2) vocabulary."""
    types, locations, details = [], [], []
    if unbalance_n > 0:
        types.append("unbalance")
        locations.append("rig_shaft")
        details.append("unbalance")
    if not types:
        return {"fault_type": "normal", "fault_location": "none", "fault_detail": "none",
                "fault_size_mm": 0.0}
    return {"fault_type": "+".join(types), "fault_location": "+".join(locations),
            "fault_detail": "+".join(details), "fault_size_mm": 0.0}
