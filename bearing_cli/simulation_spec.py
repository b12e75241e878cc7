"""The scenario's ``simulation:`` section: how a run is integrated and recorded, and the
defaults measured for the band the sensor records (``auto``).

Every field carries its unit in its name or description; ``Scenario`` resolves ``auto``
with the sensor rate (``Scenario.integrator_method``, ``Scenario.acceleration_recording``)
and decides what of it enters a run's identity.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, ValidationError, field_validator

from .spec import SpecModel

_Model = SpecModel


# ``simulation.method``, ``simulation.rtol`` and ``simulation.acceleration`` default to
# ``auto``: the choice measured for the band the sensor records (docs/integrators.md, "The
# default: by the recorded band"). Accelerations are averaged at every sensor rate: a
# sampled record folds the balls' contact modes and the edge impacts into its low band,
# at 12 kHz and, with a local defect, at 100 kHz too (docs/model.md, "How accelerations
# are recorded"), and it costs a kernel evaluation per instant. The method is ark436l2sa up to a
# 48 kHz sensor, where it agrees with dopri5 at rtol 1e-6 in 2-4x fewer evaluations: at
# rtol 1e-4 up to 12 kHz; above, a defect's in-band RMS reads 0.5-1 % high at 1e-4 in every
# seed family, so there it takes 1e-5. Above 48 kHz, dopri5 at 1e-4, the reference every
# validation uses.
AUTO = "auto"
IMEX_UP_TO_SAMPLE_RATE_HZ = 48_000.0
IMEX_AT_DEFAULT_RTOL_UP_TO_SAMPLE_RATE_HZ = 12_000.0
DEFAULT_RTOL = 1e-4
IMEX_WIDE_BAND_RTOL = 1e-5
RTOL_RANGE = (1e-10, 1e-2)


def auto_method(sample_rate_hz: float) -> str:
    """The integrator ``simulation.method: auto`` takes at this sensor rate."""
    return "ark436l2sa" if sample_rate_hz <= IMEX_UP_TO_SAMPLE_RATE_HZ else "dopri5"


def auto_rtol(sample_rate_hz: float, method: str) -> float:
    """The relative tolerance ``simulation.rtol: auto`` takes for ``method`` at this sensor
    rate: ark436l2sa's long steps need 1e-5 above a 12 kHz sensor, everything else 1e-4."""
    wide_band = sample_rate_hz > IMEX_AT_DEFAULT_RTOL_UP_TO_SAMPLE_RATE_HZ
    return IMEX_WIDE_BAND_RTOL if method == "ark436l2sa" and wide_band else DEFAULT_RTOL


# the recording ``simulation.acceleration: auto`` takes, at every sensor rate since session
# 15 (sampled above 48 kHz before)
AUTO_ACCELERATION = "averaged"


# what a scenario took before ``auto`` existed, when it named none of them, and which of
# them its dump wrote then (``method`` and ``acceleration`` were left out at their default)
LEGACY_CHOICE = {"method": "dopri5", "acceleration": "sampled", "rtol": DEFAULT_RTOL}
WRITTEN_BEFORE_AUTO = ("rtol",)


class SimulationSpec(_Model):
    """``simulation:``: the record's length, the integrator and its tolerances, and how
    accelerations are recorded (``method_at``, ``rtol_at``, ``acceleration_at`` resolve
    ``auto``)."""

    duration_s: Annotated[float, Field(gt=0, le=100)] = Field(description="length of the record, s")
    warmup_s: Annotated[float, Field(ge=0, le=10)] = Field(
        0.01, description="simulated before the record starts and dropped, s"
    )
    rtol: Annotated[float, Field(ge=RTOL_RANGE[0], le=RTOL_RANGE[1])] | Literal["auto"] = Field(
        AUTO,
        description="relative tolerance of the integrator (absolute ones scale with it): auto"
        " (1e-5 for ark436l2sa above a 12 kHz sensor, else 1e-4: the measured choice) or a"
        " number",
    )
    oversampling: Annotated[int, Field(ge=2, le=16)] = Field(
        4, description="integrator output rate / sample rate, before the anti-alias FIR"
    )
    max_step_s: Annotated[float, Field(gt=0, le=1e-3)] = Field(
        2e-5, description="largest integrator step, s"
    )
    method: Literal["auto", "dopri5", "ros34pw2", "ark436l2sa"] = Field(
        AUTO,
        description="integrator: auto (ark436l2sa up to a 48 kHz sensor, dopri5 above: the"
        " measured choice), dopri5 (explicit Dormand-Prince 5(4), the"
        " reference),"
        " ros34pw2 (linearly implicit Rosenbrock-W 3(2) that steps over the balls' contact"
        " modes) or ark436l2sa (additive IMEX Runge-Kutta 4(3), only the balls' spin"
        " relaxation implicit); docs/integrators.md",
    )
    acceleration: Literal["auto", "sampled", "averaged"] = Field(
        AUTO,
        description="how acceleration channels are recorded at the integrator rate: auto"
        " (averaged: the measured choice at every sensor rate), sampled"
        " (force over mass at each instant; content above half that rate, such as the balls'"
        " contact modes and edge impacts, aliases into the record) or averaged (the"
        " fourth-order central second difference of the dense output's displacement: the"
        " acceleration averaged over +-2 instants, so every impact's impulse is counted and"
        " nothing above the rate folds back unattenuated; no kernel evaluation at the"
        " recording instants); docs/model.md",
    )

    @field_validator("rtol", mode="wrap")
    @classmethod
    def _rtol(cls, value, handler):
        # one message for both kinds of value (pydantic gives one per branch of the union)
        try:
            return handler(value)
        except ValidationError:
            low, high = RTOL_RANGE
            raise ValueError(f"must be auto or a number from {low:g} to {high:g}") from None

    def method_at(self, sample_rate_hz: float) -> str:
        """The integrator a run recording at ``sample_rate_hz`` takes."""
        return auto_method(sample_rate_hz) if self.method == AUTO else self.method

    def rtol_at(self, sample_rate_hz: float) -> float:
        """The relative tolerance a run recording at ``sample_rate_hz`` takes."""
        if self.rtol == AUTO:
            return auto_rtol(sample_rate_hz, self.method_at(sample_rate_hz))
        return self.rtol

    def acceleration_at(self, sample_rate_hz: float) -> str:
        """How a run recording at ``sample_rate_hz`` records its accelerations."""
        if self.acceleration == AUTO:
            return AUTO_ACCELERATION
        return self.acceleration

    def spell_as_before_auto(self, dumped: dict, sample_rate_hz: float) -> None:
        """Edit ``dumped``, this section's dump, so that a run taking what it took before
        ``auto`` existed (dopri5, rtol 1e-4, sampled), where ``auto`` would take it again,
        is spelled as it was then: ``method`` and ``acceleration`` left out, ``rtol`` the
        number. Those runs keep their ids and the dump validates back to the same run;
        elsewhere the fields stay as set (``auto`` included), and the runs ``auto``
        changed get new ids."""
        method = self.method_at(sample_rate_hz)
        resolved = {
            "method": method,
            "acceleration": self.acceleration_at(sample_rate_hz),
            "rtol": self.rtol_at(sample_rate_hz),
        }
        by_auto = {
            "method": auto_method(sample_rate_hz),
            "acceleration": AUTO_ACCELERATION,
            "rtol": auto_rtol(sample_rate_hz, method),
        }
        for name, legacy in LEGACY_CHOICE.items():
            if resolved[name] == by_auto[name] == legacy:
                if name in WRITTEN_BEFORE_AUTO:
                    dumped[name] = legacy
                else:
                    dumped.pop(name, None)
