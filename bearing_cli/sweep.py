"""Sweeps: a ``sweep:`` section beside the scenario keys, expanded into runs.

A sweep file is a scenario file (the *base*) with one more top-level key::

    bearing: 6205-2RS
    operating: {shaft_speed_hz: 29.95, radial_load_n: 500}
    simulation: {duration_s: 0.5}
    seed: 7
    sweep:
      grid:                                    # cartesian product of these axes
        operating.shaft_speed_hz: [10, 20, 30]                     # a value list
        operating.radial_load_n: {start: 100, stop: 1000, num: 4}  # linear range
        structure.contact.damping_s_per_m: {start: 0.1, stop: 1, num: 3, scale: log}
      zip:                                     # groups of lists that vary together
        - {faults: [[], [{kind: ...}]], name: [healthy, faulty]}
      repeats: 3                               # independent seeds per grid point

Paths are dotted scenario paths (``faults.0.size_mm`` indexes a list); a path must exist
in the scenario format. Ranges include both ends; their values are rounded to 12
significant digits so that they are the same on every machine. The runs are the
cartesian product of every ``grid`` axis, every ``zip`` group (one axis each) and the
``repeats`` (innermost).

Identity and seeds (never from a worker or the order of the runs):

* the run's seed is derived from the run itself: the first 63 bits of the SHA-256 of
  the canonical JSON of ``{"base_seed", "repeat", "scenario"}``, where ``scenario`` is
  the fully resolved run scenario without ``seed`` and ``name`` and ``base_seed`` the
  scenario's ``seed`` (swept or not);
* the run id is the first 16 hex digits of the SHA-256 of the canonical JSON (sorted
  keys, no spaces) of the fully resolved run scenario, derived seed included. Changing
  anything in a run, its name included, makes it a new run.

The package version is not part of the id: after an upgrade that changes the physics,
regenerate with ``bearing sweep --recompute``.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

# canonical JSON, seeds and ids live in ``identity``; their names stay importable here
from . import detmath
from .identity import PointJson, canonical_json, derive_seed, run_id_of  # noqa: F401
from .identity import sha256_hex as sha256_hex
from .limits import MAX_RUNS
from .sampling import DISTRIBUTIONS, SampleSpec, dist_error_hint
from .scenario import (
    AS_SET,
    BearingSpec,
    Scenario,
    ScenarioError,
    format_validation_error,
    read_yaml,
)

RANGE_DIGITS = 12


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Range(_Model):
    """``num`` values from ``start`` to ``stop`` (both included), linear or logarithmic."""

    start: Annotated[float, Field(allow_inf_nan=False)]
    stop: Annotated[float, Field(allow_inf_nan=False)]
    num: Annotated[int, Field(ge=1, le=MAX_RUNS)]
    scale: Literal["linear", "log"] = "linear"

    @model_validator(mode="after")
    def _log_positive(self):
        if self.scale == "log" and (self.start <= 0 or self.stop <= 0):
            raise ValueError("a log range needs start > 0 and stop > 0")
        return self

    def values(self) -> list[float]:
        if self.num == 1:
            raw = [self.start]
        elif self.scale == "log":
            # detmath: the same points on every machine (np.geomspace takes numpy's log10
            # and power, which end in CPU-specific code)
            step = detmath.log(self.stop / self.start) / (self.num - 1)
            raw = [self.start * detmath.exp(i * step) for i in range(self.num)]
            raw[0], raw[-1] = self.start, self.stop
        else:
            raw = np.linspace(self.start, self.stop, self.num).tolist()
        return [_round(v) for v in raw]


def _round(value: float) -> float:
    return float(f"{value:.{RANGE_DIGITS}g}")


AXIS_HELP = "a list of values, or a range {start, stop, num, scale: linear|log}"


def _axis(path: str, value: Any) -> list[Any] | Range:
    if isinstance(value, list):
        return value
    if isinstance(value, dict):
        try:
            return Range.model_validate(value)
        except ValidationError as exc:
            problems = "; ".join(
                (".".join(str(p) for p in e["loc"]) + ": " if e["loc"] else "")
                + ("unknown key" if e["type"] == "extra_forbidden" else e["msg"])
                for e in exc.errors()
            )
            raise ValueError(f"{path}: bad range ({problems}); give {AXIS_HELP}") from None
    if isinstance(value, Range):
        return value
    raise ValueError(f"{path}: give {AXIS_HELP}, not {value!r}")


AxisSchema = Annotated[list[Any] | Range, Field(description=AXIS_HELP)]


class SweepSpec(_Model):
    """The ``sweep:`` section of a config file."""

    grid: dict[str, AxisSchema] = Field(
        default_factory=dict, description="scenario path -> value list or range; cartesian"
    )
    zip: list[dict[str, AxisSchema]] = Field(
        default_factory=list,
        description="groups of scenario paths whose values vary together (same length)",
    )
    repeats: Annotated[int, Field(ge=1, le=MAX_RUNS)] = Field(
        1, description="runs per grid point, each with its own seed"
    )
    sample: SampleSpec | None = Field(
        None, description="n runs drawn from distributions over scenario paths (one axis)"
    )

    @field_validator("sample", mode="before")
    @classmethod
    def _sample(cls, value):
        if isinstance(value, dict) and isinstance(value.get("params"), dict):
            for path, raw in value["params"].items():
                hint = dist_error_hint(f"params.{path}", raw)
                if hint is not None:
                    raise ValueError(hint)
        return value

    @field_validator("grid", mode="before")
    @classmethod
    def _grid(cls, value):
        if not isinstance(value, dict):
            raise ValueError("grid: give a mapping of scenario path -> " + AXIS_HELP)
        return {k: _axis(f"grid.{k}", v) for k, v in value.items()}

    @field_validator("zip", mode="before")
    @classmethod
    def _zip(cls, value):
        if not isinstance(value, list) or not all(isinstance(g, dict) for g in value):
            raise ValueError(
                "zip: give a list of groups, each a mapping of scenario path -> value list"
            )
        return [{k: _axis(f"zip.{i}.{k}", v) for k, v in g.items()} for i, g in enumerate(value)]


# --- paths ---------------------------------------------------------------------------
def split_path(path: str) -> list[str | int]:
    parts: list[str | int] = []
    for part in path.split("."):
        if part == "":
            raise ValueError("empty part in the path")
        parts.append(int(part) if part.isdigit() else part)
    return parts


class PathError(ValueError):
    pass


def set_path(data: dict, path: str, value: Any, create: bool) -> None:
    """Set ``value`` at dotted ``path`` in ``data`` (``PathError`` when it does not exist;
    missing mapping keys are created when ``create``)."""
    parts = split_path(path)
    node: Any = data
    where = []
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        here = ".".join(where) or "the scenario"
        if isinstance(node, dict):
            if isinstance(part, int):
                raise PathError(f"`{here}` is a section, not a list: no entry {part}")
            if part not in node:
                if not create:
                    keys = ", ".join(str(k) for k in node) or "none"
                    raise PathError(f"`{here}` has no field `{part}` (its fields: {keys})")
                if not last:
                    node[part] = {}
            if last:
                node[part] = value
                return
            node = node[part]
        elif isinstance(node, list):
            if not isinstance(part, int):
                raise PathError(f"`{here}` is a list: index it with a number, not `{part}`")
            if part >= len(node):
                raise PathError(
                    f"`{here}` has {len(node)} entr{'y' if len(node) == 1 else 'ies'},"
                    f" no entry {part}"
                )
            if last:
                node[part] = value
                return
            node = node[part]
        else:
            raise PathError(f"`{here}` is a value ({node!r}), not a section")
        where.append(str(part))


def get_path(data: Any, path: str) -> Any:
    node = data
    for part in split_path(path):
        node = node[part]
    return node


# --- runs ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Run:
    """One run of a sweep: a fully resolved scenario, its id and seed."""

    index: int  # position in the grid (display only; never used for seeds or ids)
    run_id: str
    repeat: int
    seed: int
    point: dict  # swept path -> value as given in the sweep
    resolved: dict  # Scenario.model_dump(mode="json") with the derived seed

    def scenario(self) -> Scenario:
        return Scenario.model_validate(self.resolved)

    def scenario_yaml(self) -> str:
        return yaml.safe_dump(self.resolved, sort_keys=False, allow_unicode=True)

    def swept_values(self, paths: list[str]) -> dict[str, Any]:
        """Resolved value at each swept path (what the table columns hold)."""
        return {p: get_path(self.resolved, p) for p in paths}

    @property
    def simulated_s(self) -> float:
        sim = self.resolved["simulation"]
        return sim["duration_s"] + sim["warmup_s"]


@dataclass
class SweepPlan:
    """A config file expanded into runs."""

    source: str
    text: str  # the config file as given
    base: dict  # the base scenario as written (without `sweep:`)
    spec: SweepSpec | None
    runs: list[Run]
    paths: list[str] = field(default_factory=list)  # swept paths, in order
    name: str = ""

    @property
    def config_sha256(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()

    @property
    def run_ids(self) -> list[str]:
        return [r.run_id for r in self.runs]

    def kinematic_orders(self) -> dict[str, tuple[str, dict[str, float]]]:
        """Run id -> (bearing model, kinematic orders: bpfo, bpfi, bsf, ftf per shaft
        revolution), for the dataset's tables."""
        from .geometry import kinematic_frequencies

        by_bearing: dict[str, tuple[str, dict[str, float]]] = {}
        out = {}
        for run in self.runs:
            key = json.dumps(run.resolved["bearing"], sort_keys=True)
            if key not in by_bearing:
                g = BearingSpec.model_validate(run.resolved["bearing"]).resolve()
                by_bearing[key] = g.name, kinematic_frequencies(g, 1.0).orders
            out[run.run_id] = by_bearing[key]
        return out

    def swept_table(self) -> dict[str, list[Any]]:
        """Swept path -> its value in each run (the seed as swept: the run's is derived)."""
        return {
            p: [r.point[p] if p == "seed" else get_path(r.resolved, p) for r in self.runs]
            for p in self.paths
        }


def _axes(
    spec: SweepSpec, source: str, base_seed: int = 0
) -> list[tuple[list[str], list[list[Any]]]]:
    """Axes of the product: (paths, rows of values); the draws of ``sample`` are one."""
    axes = []
    for path, axis in spec.grid.items():
        values = axis.values() if isinstance(axis, Range) else list(axis)
        axes.append(([path], [[v] for v in values], f"sweep.grid.{path}"))
    for g, group in enumerate(spec.zip):
        if not group:
            raise ScenarioError(f"{source}: sweep.zip.{g}: an empty group")
        lists = {p: (a.values() if isinstance(a, Range) else list(a)) for p, a in group.items()}
        lengths = {p: len(v) for p, v in lists.items()}
        if len(set(lengths.values())) > 1:
            shown = ", ".join(f"{p}: {n}" for p, n in lengths.items())
            raise ScenarioError(
                f"{source}: sweep.zip.{g}: the lists of a zip group must have the same"
                f" length (got {shown})"
            )
        paths = list(lists)
        rows = [list(vals) for vals in zip(*lists.values(), strict=True)]
        axes.append((paths, rows, f"sweep.zip.{g}"))
    if spec.sample is not None:
        axes.append((list(spec.sample.params), spec.sample.draws(base_seed), "sweep.sample"))
    seen: dict[str, str] = {}
    for paths, rows, where in axes:
        for p in paths:
            if p in seen:
                raise ScenarioError(f"{source}: {where}: `{p}` is swept twice (also in {seen[p]})")
            seen[p] = where
            try:
                split_path(p)
            except ValueError as exc:
                raise ScenarioError(f"{source}: {where}: bad path {p!r}: {exc}") from None
        if not rows:
            raise ScenarioError(
                f"{source}: {where}: an empty value list makes the grid empty (no runs)"
            )
    for paths, _, where in axes:
        for p in paths:
            for other in seen:
                if other != p and other.startswith(p + "."):
                    raise ScenarioError(
                        f"{source}: {where}: `{p}` and `{other}` are both swept; sweep one of them"
                    )
    return axes


def _axis_length(axis: list[Any] | Range) -> int:
    return axis.num if isinstance(axis, Range) else len(axis)


def check_run_count(spec: SweepSpec, source: str) -> int:
    """The number of runs of ``spec``, from the axes' lengths (nothing is expanded);
    ``ScenarioError`` above ``limits.MAX_RUNS``."""
    factors = [_axis_length(a) for a in spec.grid.values()]
    factors += [min(map(_axis_length, g.values()), default=0) for g in spec.zip]
    if spec.sample is not None:
        factors.append(spec.sample.n)
    n_runs = math.prod(factors) * spec.repeats
    if n_runs > MAX_RUNS:
        shown = " x ".join(f"{n:,}" for n in factors) or "1"
        raise ScenarioError(
            f"{source}: sweep: {n_runs:,} runs ({shown} x {spec.repeats:,} repeat(s)), more"
            f" than the {MAX_RUNS:,} runs a dataset may have; split the sweep into several"
            " files or draw a sample of it (sweep.sample)"
        )
    return n_runs


def _base_for_paths(base: dict) -> tuple[dict, bool]:
    """The base scenario with every default filled in when it validates on its own (so that
    every existing path is a key), else the base as written (missing keys are created)."""
    try:
        as_set = {AS_SET: True}  # ``auto`` stays ``auto``: a swept path may change the rate
        return Scenario.model_validate(base).model_dump(mode="json", context=as_set), False
    except ValidationError:
        return copy.deepcopy(base), True


def _describe_point(paths: list[str], values: list[Any]) -> str:
    return ", ".join(f"{p}={_short(v)}" for p, v in zip(paths, values, strict=True))


def _short(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, str) else value
    return text if len(text) <= 60 else text[:57] + "..."


def expand(data: Any, text: str, source: str) -> SweepPlan:
    """Expand a parsed config file (scenario keys + optional ``sweep:``) into runs.

    Raises ``ScenarioError`` with one line per problem (file, field path, allowed values).
    """
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: the file must be a mapping of keys, got {data!r}")
    data = dict(data)
    raw_sweep = data.pop("sweep", None)
    spec = None
    if raw_sweep is not None:
        if not isinstance(raw_sweep, dict):
            raise ScenarioError(
                f"{source}: sweep: give a mapping with grid, zip and/or repeats, not {raw_sweep!r}"
            )
        try:
            spec = SweepSpec.model_validate(raw_sweep)
        except ValidationError as exc:
            raise ScenarioError(_sweep_errors(exc, source)) from None
    if spec is None:  # a plain scenario: one run, with the seed it gives
        from .scenario import scenario_from_dict

        return plan_from_scenario(scenario_from_dict(data, source), text, source)
    check_run_count(spec, source)  # before any axis is built
    base_seed = data.get("seed", 0)
    axes = _axes(spec, source, base_seed if isinstance(base_seed, int) else 0)
    repeats = spec.repeats
    paths = [p for ps, _, _ in axes for p in ps]
    # parents before children (a swept list, then an entry of it)
    order = sorted(range(len(paths)), key=lambda i: len(split_path(paths[i])))
    start, create = _base_for_paths(data)

    errors: list[str] = []
    seen_errors: set[str] = set()
    runs: list[Run] = []
    by_id: dict[str, str] = {}
    cache: dict[str, tuple[dict | None, str | None]] = {}
    index = 0
    for combo in itertools.product(*[rows for _, rows, _ in axes]):
        values = [v for row in combo for v in row]
        point = dict(zip(paths, values, strict=True))
        key = canonical_json([point])
        if key not in cache:
            cache[key] = _resolve(start, create, paths, values, order, axes, source)
        resolved, error = cache[key]
        if error is not None:
            if error not in seen_errors:
                seen_errors.add(error)
                errors.append(error)
            index += repeats
            continue
        point_json = PointJson(resolved)
        for r in range(repeats):
            seed = point_json.seed(r)
            run_dict = {**resolved, "seed": seed}  # sections shared: read-only
            rid = point_json.run_id(seed)
            where = _describe_point(paths, values) + (f", repeat {r}" if repeats > 1 else "")
            if rid in by_id:
                errors.append(
                    f"{source}: runs ({by_id[rid]}) and ({where}) are the same"
                    " scenario; remove the duplicate value"
                )
            by_id[rid] = where or "base"
            runs.append(
                Run(
                    index=index,
                    run_id=rid,
                    repeat=r,
                    seed=seed,
                    point={**point, **({"repeat": r} if repeats > 1 else {})},
                    resolved=run_dict,
                )
            )
            index += 1
        if len(errors) >= 20:
            break
    if errors:
        raise ScenarioError("\n".join(errors))
    if not runs:
        raise ScenarioError(f"{source}: the sweep has no runs (empty grid)")
    name = str(data.get("name") or Path(source).stem)
    return SweepPlan(
        source=source, text=text, base=data, spec=spec, runs=runs, paths=paths, name=name
    )


def _sweep_errors(exc: ValidationError, source: str) -> str:
    lines = []
    for err in exc.errors():
        parts = [str(p) for p in err["loc"]]
        if len(parts) > 3 and parts[:2] == ["sample", "params"] and parts[3] in DISTRIBUTIONS:
            del parts[3]  # the union's tag: the path and the field say it all
        loc = ".".join(["sweep", *parts])
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key" + (
                " (a sweep has grid, zip, sample and repeats)" if len(err["loc"]) == 1 else ""
            )
        elif err["type"] == "value_error" and err["loc"] and err["loc"][-1] in ("grid", "zip"):
            lines.append(f"{source}: sweep.{msg}")
            continue
        value = err.get("input")
        shown = f" (got {value!r})" if isinstance(value, (int, float, str)) else ""
        lines.append(f"{source}: {loc}: {msg}{shown if err['type'] != 'value_error' else ''}")
    return "\n".join(lines)


def _resolve(start, create, paths, values, order, axes, source):
    run = dict(start)  # copied along each swept path only: ``start`` is shared
    where_of = {p: w for ps, _, w in axes for p in ps}
    for i in order:
        _copy_along(run, paths[i])
        try:
            set_path(run, paths[i], copy.deepcopy(values[i]), create)
        except PathError as exc:
            return None, (
                f"{source}: {where_of[paths[i]]}: the sweep path `{paths[i]}` does not"
                f" exist in the scenario format: {exc}"
            )
    try:
        scenario = Scenario.model_validate(run)
    except ValidationError as exc:
        lines = []
        for err in exc.errors():
            loc = ".".join(str(p) for p in err["loc"])
            swept = next((p for p in paths if loc == p or loc.startswith(p + ".")), None)
            if err["type"] == "extra_forbidden" and swept is not None and create:
                lines.append(
                    f"{source}: {where_of[swept]}: the sweep path `{swept}` does not"
                    " exist in the scenario format (see `bearing schema`)"
                )
                continue
            if swept is None:
                swept = next((p for p in paths if p.startswith(loc + ".")), None)
            one = format_validation_error(_OneError(err), source)
            if swept is not None:
                value = _short(values[paths.index(swept)])
                one = one.replace(f"{source}: ", f"{source}: {where_of[swept]} = {value}: ", 1)
            lines.append(one)
        return None, "\n".join(dict.fromkeys(lines))
    resolved = scenario.model_dump(mode="json")
    if not create:  # ``start`` is the base resolved: share the sections nothing changed
        for key, section in resolved.items():
            if isinstance(section, dict | list) and start.get(key) == section:
                resolved[key] = start[key]
    return resolved, None


def _copy_along(data: dict, path: str) -> None:
    """Replace every container on the way to ``path`` by a shallow copy, so that setting
    the value there leaves the containers it shares with other runs alone."""
    node = data
    for part in split_path(path)[:-1]:
        try:
            child = node[part]
        except (KeyError, IndexError, TypeError):
            return  # set_path reports the missing part
        if not isinstance(child, dict | list):
            return
        node[part] = child = copy.copy(child)
        node = child


class _OneError:
    """Adapter so that ``format_validation_error`` formats a single pydantic error."""

    def __init__(self, err: dict):
        self._err = err

    def errors(self) -> list[dict]:
        return [self._err]


def load_plan(path: str | Path) -> SweepPlan:
    """Read, validate and expand a config file (a scenario, with or without ``sweep:``)."""
    data, text = read_yaml(path)
    return expand(data, text, str(path))


def plan_from_scenario(scenario: Scenario, text: str, source: str) -> SweepPlan:
    """A one-run plan for ``bearing simulate``: the scenario as given, its own seed."""
    resolved = scenario.model_dump(mode="json")
    run = Run(
        index=0,
        run_id=run_id_of(resolved),
        repeat=0,
        seed=scenario.seed,
        point={},
        resolved=resolved,
    )
    name = scenario.name or Path(source).stem
    return SweepPlan(source=source, text=text, base=resolved, spec=None, runs=[run], name=name)
