"""Scenario files: the pydantic v2 schema of one simulated run, and YAML loading.

Every field carries its unit in its name (``shaft_speed_hz``, ``width_mm``) or in its
description; extra keys are refused everywhere. ``load_scenario`` turns any problem with
a file (YAML syntax, unknown keys, wrong types, impossible geometry) into a
``ScenarioError`` that names the file, the field and what is allowed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    Field,
    ValidationError,
    field_validator,
    model_serializer,
    model_validator,
)

from .faults import FaultSpec
from .geometry import BearingGeometry, catalog_names, geometry_errors, lookup_bearing
from .sensor_path import NoiseFloorSpec, SensorPathSpec
from .simulation_spec import SimulationSpec
from .spec import SpecModel


class ScenarioError(ValueError):
    """A scenario that cannot be run, with a message meant for the user's screen."""


_Model = SpecModel


PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, Field(ge=0, allow_inf_nan=False)]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]


def Ranged(low: float, high: float, unit: str, low_open: bool = False):  # noqa: N802
    """A finite float in ``[low, high]`` (``(low, high]`` when ``low_open``), ``unit`` for
    the message. The ranges are wide (they cover bearings from miniature to large and
    every common bearing material) but keep the model's numbers finite: what is outside
    them is a typo or a unit mistake, refused with the range in the message."""
    bracket = "(" if low_open else "["

    def check(value: float) -> float:
        inside = (value > low if low_open else value >= low) and value <= high
        if not inside:
            raise ValueError(f"must lie in {bracket}{low:g}, {high:g}] {unit}".rstrip())
        return value

    bounds = {"exclusiveMinimum" if low_open else "minimum": low, "maximum": high}
    return Annotated[
        float, Field(allow_inf_nan=False, json_schema_extra=bounds), AfterValidator(check)
    ]


Length_mm = Ranged(0.1, 5000, "mm")
# Directions and phases: one turn either way. Beyond it an angle only loses precision
# (1e300 deg has no meaningful remainder), so it is a typo or a unit mistake.
Angle_deg = Ranged(-360, 360, "deg")


class BearingSpec(_Model):
    """A catalogue bearing (``catalog``) with optional overrides, or a custom geometry."""

    catalog: str | None = Field(None, description="catalogue designation, e.g. 6003, 6205-2RS")
    name: str | None = Field(None, description="name of a custom bearing")
    n_balls: int | None = Field(None, ge=1, le=100, description="number of balls Z")
    ball_diameter_mm: Length_mm | None = Field(None, description="ball diameter Dw, mm")
    pitch_diameter_mm: Length_mm | None = Field(None, description="pitch diameter dm, mm")
    inner_groove_ratio: float | None = Field(
        None, allow_inf_nan=False, description="inner groove radius / Dw, in (0.5, 0.6)"
    )
    outer_groove_ratio: float | None = Field(
        None, allow_inf_nan=False, description="outer groove radius / Dw, in (0.5, 0.6)"
    )
    clearance_um: Ranged(-1000, 1000, "um") | None = Field(
        None,
        description="diametral clearance Pd = d_o - d_i - 2 Dw (ISO radial clearance), um;"
        " negative: a preload, every ball squeezed by |Pd|/2",
    )
    bore_mm: Length_mm | None = Field(None, description="bore diameter d, mm")
    outer_diameter_mm: Length_mm | None = Field(None, description="outer diameter D, mm")
    width_mm: Length_mm | None = Field(None, description="width B, mm")
    # polymers (PEEK 4 GPa) to tungsten carbide (620 GPa)
    young_modulus_gpa: Ranged(1, 1000, "GPa") | None = Field(
        None, description="Young's modulus of the steel, GPa"
    )
    poisson_ratio: float | None = Field(None, allow_inf_nan=False, description="Poisson's ratio")
    # polymers (1000 kg/m^3) to tungsten carbide (15 600 kg/m^3)
    density_kg_m3: Ranged(500, 25_000, "kg/m^3") | None = Field(None, description="density, kg/m^3")
    catalog_mass_kg: Ranged(0, 10_000, "kg", low_open=True) | None = Field(
        None, description="total bearing mass used to scale the ring masses, kg"
    )

    @field_validator("catalog")
    @classmethod
    def _known(cls, value):
        if value is None:
            return value
        try:
            return lookup_bearing(value).name
        except KeyError:
            raise ValueError(
                f"unknown bearing {value!r}; known bearings: {', '.join(catalog_names())}"
            ) from None

    def resolve(self) -> BearingGeometry:
        """The geometry in SI units (raises ``ValueError`` with the field in the text)."""
        overrides = self.model_dump(exclude_none=True, exclude={"catalog"})
        if self.catalog is not None:
            base = lookup_bearing(self.catalog).to_dict()
        else:
            required = [
                "n_balls",
                "ball_diameter_mm",
                "pitch_diameter_mm",
                "bore_mm",
                "outer_diameter_mm",
                "width_mm",
            ]
            missing = [k for k in required if k not in overrides]
            if missing:
                raise ValueError(
                    f"a custom bearing needs {', '.join(missing)} (or give `catalog:` one of"
                    f" {', '.join(catalog_names())})"
                )
            base = {
                "name": "custom",
                "inner_groove_ratio": 0.52,
                "outer_groove_ratio": 0.53,
                "clearance_m": 10e-6,
                "source": "custom geometry from the scenario",
            }
        mm = {
            "ball_diameter_mm": "ball_diameter_m",
            "pitch_diameter_mm": "pitch_diameter_m",
            "bore_mm": "bore_m",
            "outer_diameter_mm": "outer_diameter_m",
            "width_mm": "width_m",
        }
        for key, value in overrides.items():
            if key in mm:
                base[mm[key]] = value * 1e-3
            elif key == "clearance_um":
                base["clearance_m"] = value * 1e-6
            elif key == "young_modulus_gpa":
                base["young_modulus_pa"] = value * 1e9
            else:
                base[key] = value
        geometry = BearingGeometry(**base)
        errors = geometry_errors(geometry)
        if errors:
            raise ValueError("; ".join(f"bearing.{field}: {msg}" for field, msg in errors))
        return geometry


class GravitySpec(_Model):
    enabled: bool = Field(True, description="in-plane gravity on every body")
    acceleration_m_s2: Ranged(0, 1000, "m/s^2") = 9.81  # up to 100 g (centrifuge rigs)
    direction_deg: Angle_deg = Field(
        270.0, description="direction gravity points to, degrees from +x (270: -y, down)"
    )


class OperatingSpec(_Model):
    shaft_speed_hz: PositiveFloat = Field(description="inner ring (shaft) speed, Hz")
    shaft_speed_end_hz: PositiveFloat | None = Field(
        None, description="speed at the end of the record for a linear ramp, Hz"
    )
    # the model refuses loads beyond the elastic range of its bearing when it starts
    radial_load_n: Ranged(0, 1e7, "N") = Field(
        0.0, description="static radial load on the inner ring, N"
    )
    radial_load_direction_deg: Angle_deg = Field(
        270.0, description="direction of the radial load on the inner ring, degrees from +x"
    )
    unbalance_n: Ranged(0, 1e7, "N") = Field(0.0, description="rotating unbalance force at 1x, N")
    unbalance_phase_deg: Angle_deg = Field(0.0, description="unbalance phase at t = 0, degrees")
    gravity: GravitySpec = Field(default_factory=GravitySpec)

    @field_validator("shaft_speed_hz", "shaft_speed_end_hz")
    @classmethod
    def _speed_range(cls, value):
        if value is not None and value > 3000:
            raise ValueError(f"{value:g} Hz is above the 3000 Hz (180 000 rpm) this model covers")
        return value


class SupportSpec(_Model):
    """Kelvin-Voigt spring-damper from a body to ground, per degree of freedom."""

    # up to ten times the stiffest steel housings (and far above a Hertz contact's
    # 1e8-1e9 N/m); the integrator's step follows the fastest mode
    stiffness_x_n_per_m: Ranged(0, 1e11, "N/m") = 0.0
    stiffness_y_n_per_m: Ranged(0, 1e11, "N/m") = 0.0
    stiffness_rot_n_m_per_rad: Ranged(0, 1e9, "N m/rad") = 0.0
    damping_x_n_s_per_m: Ranged(0, 1e7, "N s/m") = 0.0
    damping_y_n_s_per_m: Ranged(0, 1e7, "N s/m") = 0.0
    damping_rot_n_m_s_per_rad: Ranged(0, 1e5, "N m s/rad") = 0.0


class BodySpec(_Model):
    mass_kg: Ranged(1e-6, 1e4, "kg") | None = Field(
        None, description="mass; default from the geometry"
    )
    inertia_kg_m2: Ranged(1e-15, 1e4, "kg m^2") | None = Field(
        None, description="polar moment of inertia; default from the geometry"
    )
    support: SupportSpec = Field(default_factory=SupportSpec)


class InnerRingSpec(BodySpec):
    """The inner ring, and what its shaft adds to it."""

    added_fields = (*BodySpec.added_fields, "rotor_mass_kg")

    rotor_mass_kg: Ranged(0, 1e4, "kg") = Field(
        0.0,
        description="mass of shaft and rotor moving with the inner ring at this bearing (its"
        " share of them, press-fitted: the balls push on ring and shaft together), added to"
        " the ring's translational mass, kg; its weight acts with gravity like every body's"
        " (the rotation is prescribed, so no inertia is needed)",
    )


def _housing() -> BodySpec:
    # 20 g outer ring on 5.7e7 N/m: the ring-on-support resonance at 8.5 kHz, inside the
    # 7-10 kHz band the paper measured (Strackeljan et al., sec. 4); damping ratio about 5 %.
    return BodySpec(
        support=SupportSpec(
            stiffness_x_n_per_m=5.7e7,
            stiffness_y_n_per_m=5.7e7,
            stiffness_rot_n_m_per_rad=100.0,
            damping_x_n_s_per_m=100.0,
            damping_y_n_s_per_m=100.0,
            damping_rot_n_m_s_per_rad=5e-3,
        )
    )


def _cage() -> BodySpec:
    # Free cage; a small drag torque stands for oil and air drag.
    return BodySpec(support=SupportSpec(damping_rot_n_m_s_per_rad=1e-6))


class ContactSpec(_Model):
    hertz_method: Literal["exact", "brewe-hamrock"] = "exact"
    damping_s_per_m: Ranged(0, 100, "s/m") = Field(
        0.2, description="Hunt-Crossley coefficient chi in Q = K d^1.5 (1 + chi d'), s/m"
    )
    traction_coefficient: Ranged(0, 1, "") = Field(
        0.08, description="largest traction coefficient of the ball-race contacts"
    )
    traction_slip_ratio: Ranged(0, 1, "", low_open=True) = Field(
        0.02, description="slip ratio at which traction reaches 71 % of its largest value"
    )
    cage_pocket_clearance_mm: Ranged(0, 10, "mm", low_open=True) = Field(
        0.1, description="radial play of a ball in its cage pocket, mm"
    )
    cage_pocket_damping_s_per_m: Ranged(0, 1000, "s/m") = Field(
        5.0,
        description="Hunt-Crossley chi of the oil-lubricated pocket contacts, s/m"
        " (restitution about 0.7 at 0.1 m/s)",
    )
    cage_young_modulus_gpa: Ranged(0.1, 1000, "GPa") = Field(
        207.5, description="cage material, GPa"
    )


class HousingSpec(_Model):
    """A rigid housing between the outer ring and ground (the sensor's body)."""

    mass_kg: Ranged(1e-3, 1e5, "kg") = Field(description="mass of the housing, kg")
    inertia_kg_m2: Ranged(1e-12, 1e5, "kg m^2") = Field(
        description="polar moment of inertia, kg m^2"
    )
    support: SupportSpec = Field(description="spring-damper of the housing to ground")

    @model_validator(mode="after")
    def _carried(self):
        s = self.support
        if s.stiffness_x_n_per_m <= 0 or s.stiffness_y_n_per_m <= 0:
            raise ValueError(
                "support.stiffness_x_n_per_m and stiffness_y_n_per_m must be > 0: the housing"
                " carries the bearing's load to ground"
            )
        return self


class StructureSpec(_Model):
    inner_ring: InnerRingSpec = Field(default_factory=InnerRingSpec, description="ring and shaft")
    outer_ring: BodySpec = Field(
        default_factory=_housing,
        description="ring on its support: to ground, or to the housing when there is one",
    )
    cage: BodySpec = Field(default_factory=_cage)
    contact: ContactSpec = Field(default_factory=ContactSpec)
    housing: HousingSpec | None = Field(
        None, description="housing body between the outer ring and ground; none: ring on ground"
    )


CHANNEL_HELP = (
    "outer_ring.accel_x|y, inner_ring.accel_x|y (m/s^2), outer_ring.disp_x|y, "
    "inner_ring.disp_x|y (m), cage.speed_hz, ball<j>.inner_force_n|outer_force_n|cage_force_n"
    " (N), ball<j>.spin_hz (absolute spin, Hz); with structure.housing also housing.accel_x|y"
    " (m/s^2), housing.disp_x|y (m) and sensor.accel_x|y (housing acceleration through"
    " sensor.path, plus sensor.noise_floor, m/s^2)"
)


class NoiseSpec(_Model):
    # at most 10^5 g and 1 cm: beyond any accelerometer's or proximity probe's range
    accel_rms_m_s2: Ranged(0, 1e6, "m/s^2") = Field(
        0.0, description="white sensor noise on accel channels"
    )
    disp_rms_m: Ranged(0, 1e-2, "m") = Field(
        0.0, description="white noise on displacement channels"
    )


class SensorSpec(_Model):
    sample_rate_hz: Annotated[float, Field(ge=1000, le=1e6)] = 100_000.0
    channels: list[str] = Field(
        default_factory=lambda: ["outer_ring.accel_x", "outer_ring.accel_y"],
        description=CHANNEL_HELP,
    )
    noise: NoiseSpec = Field(default_factory=NoiseSpec)
    path: SensorPathSpec = Field(
        default_factory=SensorPathSpec,
        description="housing -> sensor: gain, direct transmission, structural modes",
    )
    noise_floor: NoiseFloorSpec = Field(
        default_factory=NoiseFloorSpec, description="coloured noise of the sensor.* channels"
    )

    @field_validator("channels")
    @classmethod
    def _channels(cls, value):
        from .channels import parse_channel

        if not value:
            raise ValueError("at least one channel is needed")
        # raises ValueError naming the allowed channels; ball08 -> ball8
        names = [parse_channel(name).name for name in value]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"channels listed twice: {', '.join(twice)}")
        return names


# ``Scenario.model_dump(context={AS_SET: True})``: every ``simulation`` field as the scenario
# sets it, ``auto`` included (the base a sweep edits, where the sensor rate may change)
AS_SET = "as_set"


class Scenario(_Model):
    """One simulated run. See the README (The scenario file) for every field."""

    bearing: BearingSpec
    operating: OperatingSpec
    structure: StructureSpec = Field(default_factory=StructureSpec)
    faults: list[FaultSpec] = Field(default_factory=list)
    sensor: SensorSpec = Field(default_factory=SensorSpec)
    simulation: SimulationSpec
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 0
    name: str | None = Field(
        None, max_length=200, description="free name of the scenario (printable text)"
    )

    @property
    def integrator_method(self) -> str:
        """The integrator this run takes (``simulation.method``, ``auto`` resolved)."""
        return self.simulation.method_at(self.sensor.sample_rate_hz)

    @property
    def acceleration_recording(self) -> str:
        """``sampled`` or ``averaged`` (``simulation.acceleration``, ``auto`` resolved)."""
        return self.simulation.acceleration_at(self.sensor.sample_rate_hz)

    @property
    def integration_rtol(self) -> float:
        """The integrator's relative tolerance (``simulation.rtol``, ``auto`` resolved)."""
        return self.simulation.rtol_at(self.sensor.sample_rate_hz)

    @model_serializer(mode="wrap")
    def _dump_without_added_defaults(self, handler, info):
        data = handler(self)
        simulation = data.get("simulation")
        # a run's dump spells what it took before ``auto`` existed as it was spelled then
        # (stable ids); the base a sweep edits keeps every field as set
        if isinstance(simulation, dict) and not (info.context or {}).get(AS_SET):
            self.simulation.spell_as_before_auto(simulation, self.sensor.sample_rate_hz)
        return data

    @field_validator("name")
    @classmethod
    def _printable(cls, value):
        if value is not None and not value.isprintable():
            bad = next(c for c in value if not c.isprintable())
            raise ValueError(f"must be printable text without control characters (found {bad!r})")
        return value

    @field_validator("bearing", mode="before")
    @classmethod
    def _bearing_name(cls, value):
        if isinstance(value, (str, int)):
            return {"catalog": str(value)}
        return value

    @model_validator(mode="after")
    def _geometry(self):
        from .faults import check_faults

        geometry = self.bearing.resolve()
        check_faults(
            self.faults, geometry, self.operating.shaft_speed_hz, self.sensor.sample_rate_hz
        )
        self._check_sensor_path()
        check_channels(self.sensor.channels, geometry)
        check_record_size(self.simulation, self.sensor)
        return self

    def _check_sensor_path(self):
        needs_housing = [
            c for c in self.sensor.channels if c.partition(".")[0] in ("housing", "sensor")
        ]
        if needs_housing and self.structure.housing is None:
            raise ValueError(
                f"sensor.channels: {', '.join(needs_housing)} need a housing: add"
                " structure.housing (mass_kg, inertia_kg_m2, support)"
            )
        rate = self.sensor.sample_rate_hz * self.simulation.oversampling
        cutoff = self.sensor.path.direct_cutoff_hz
        if cutoff is not None and cutoff >= 0.5 * rate:
            raise ValueError(
                f"sensor.path.direct_cutoff_hz: {cutoff:g} Hz must lie below half the"
                f" integrator output rate ({0.5 * rate:g} Hz)"
            )
        for i, mode in enumerate(self.sensor.path.modes):
            if mode.frequency_hz >= 0.5 * rate:
                raise ValueError(
                    f"sensor.path.modes.{i}.frequency_hz: {mode.frequency_hz:g} Hz must lie"
                    f" below half the integrator output rate ({0.5 * rate:g} Hz ="
                    " sample_rate_hz x oversampling / 2)"
                )

    def geometry(self) -> BearingGeometry:
        return self.bearing.resolve()


def check_channels(channels: list[str], geometry: BearingGeometry) -> None:
    """Ball channels must name a ball of the bearing (``ValueError`` naming the field)."""
    from .channels import parse_channel

    for name in channels:
        ball = parse_channel(name).ball_index
        if ball is not None and ball >= geometry.n_balls:
            raise ValueError(
                f"sensor.channels: {name!r}: the {geometry.name} bearing has"
                f" {geometry.n_balls} balls, ball0 to ball{geometry.n_balls - 1}"
            )


def record_memory_bytes(simulation: SimulationSpec, sensor: SensorSpec) -> int:
    """Memory a run's recording needs: the integrator records every channel (and the cage
    speed) at the output rate ``sample_rate x oversampling`` over the record, float64,
    plus the decimated signals (see ``simulation.simulate_model``)."""
    n_out = simulation.duration_s * sensor.sample_rate_hz
    n_recorded = len(sensor.channels) + 1
    return int(8 * n_out * (simulation.oversampling * (n_recorded + 1) + n_recorded))


def check_record_size(simulation: SimulationSpec, sensor: SensorSpec) -> None:
    """Refuse records too short to analyse or too large for memory (``limits``)."""
    from .limits import MAX_RUN_MEMORY_BYTES, MIN_RUN_SAMPLES

    fs = sensor.sample_rate_hz
    n_samples = round(simulation.duration_s * fs)
    if n_samples < MIN_RUN_SAMPLES:
        raise ValueError(
            f"simulation.duration_s: {simulation.duration_s:g} s at {fs:g} Hz gives"
            f" {n_samples} sample(s); at least {MIN_RUN_SAMPLES} are needed (duration_s >="
            f" {MIN_RUN_SAMPLES / fs:g} s)"
        )
    need = record_memory_bytes(simulation, sensor)
    if need > MAX_RUN_MEMORY_BYTES:
        raise ValueError(
            f"simulation.duration_s: {simulation.duration_s:g} s at {fs:g} Hz x oversampling"
            f" {simulation.oversampling} with {len(sensor.channels)} channel(s) needs about"
            f" {need / 2**30:.1f} GiB of memory, more than the {MAX_RUN_MEMORY_BYTES / 2**30:g}"
            " GiB a run may use; shorten the record, lower the sample rate, the oversampling"
            " or the channels (or split it into several runs)"
        )


def format_validation_error(exc: ValidationError, source: str) -> str:
    """One line per problem: ``source: field.path: message (got value)``."""
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key (not part of the scenario format; see `bearing schema`)"
        value = err.get("input")
        shown = (
            ""
            if isinstance(value, (dict, list, BaseModel)) or err["type"] == "missing"
            else (f" (got {value!r})")
        )
        lines.append(f"{source}: {loc}: {msg}{shown}" if loc else f"{source}: {msg}")
    return "\n".join(lines)


def read_yaml(path: str | Path) -> tuple[Any, str]:
    """``(data, text)`` of a config file, read safely (``yamlio.load``); any problem is a
    ``ScenarioError`` naming the file."""
    from .yamlio import ConfigFileError, load

    try:
        return load(path)
    except ConfigFileError as exc:
        raise ScenarioError(str(exc)) from None


def scenario_from_dict(data: Any, source: str = "scenario") -> Scenario:
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: the scenario must be a mapping of keys, got {data!r}")
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(format_validation_error(exc, source)) from None


def read_scenario(path: str | Path) -> tuple[Scenario, str]:
    """Read and validate a scenario YAML file: ``(scenario, text as read)`` (raises
    ``ScenarioError``)."""
    data, text = read_yaml(path)
    if isinstance(data, dict) and "sweep" in data:
        raise ScenarioError(
            f"{path}: has a `sweep:` section: run it with `bearing sweep {path} -o DATA.h5`"
            " (`bearing simulate` runs a single scenario)"
        )
    return scenario_from_dict(data, str(path)), text


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file (raises ``ScenarioError``)."""
    return read_scenario(path)[0]
