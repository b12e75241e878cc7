"""What one simulated run returns."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from .channels import Channel


class SimulationError(RuntimeError):
    """The integration failed (diverged); the message says when and why."""

    def __init__(self, message: str, time_s: float | None = None):
        super().__init__(message)
        self.time_s = time_s


@dataclass(frozen=True)
class Diagnostics:
    mean_cage_speed_hz: float  # over the record
    kinematic_cage_speed_hz: float  # FTF at the mean shaft speed, rolling without slip
    cage_slip: float  # 1 - mean / kinematic (positive: the cage lags)
    max_inner_contact_n: float
    max_outer_contact_n: float
    rhs_evaluations: int
    accepted_steps: int
    rejected_steps: int
    min_step_s: float
    wall_time_s: float

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class SimulationResult:
    """Signals of one run at ``sample_rate_hz``, with what is needed to label and trace it.

    ``signals[name]`` is a 1-D float64 array per channel (``channels[name]`` says its
    quantity, unit and axis); ``time_s`` starts at 0 at the end of the warm-up.
    ``label`` uses the bearing-datasets vocabulary (``fault_type``, ``fault_location``,
    ``fault_detail`` ...); ``parameters`` holds every resolved input in SI units;
    ``extras["cage_speed_hz"]`` is the cage speed at the sample rate (a diagnostic trace,
    not written to datasets).
    """

    sample_rate_hz: float
    time_s: np.ndarray
    signals: dict[str, np.ndarray]
    channels: dict[str, Channel]
    diagnostics: Diagnostics
    label: dict
    parameters: dict
    scenario_yaml: str = ""
    extras: dict = field(default_factory=dict)

    @property
    def n_samples(self) -> int:
        return int(self.time_s.shape[0])
