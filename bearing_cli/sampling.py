"""Random designs: the ``sample:`` section of a sweep, N runs drawn from distributions.

Beside ``grid`` and ``zip``, a sweep may draw its runs at random (domain randomisation,
Tobin et al., IROS 2017)::

    sweep:
      sample:
        n: 64                         # runs drawn
        method: sobol                 # random (default) | sobol | lhs
        seed: 11                      # default: the scenario's seed
        params:
          operating.shaft_speed_hz: {dist: uniform, low: 28.5, high: 30.2}
          faults.0.width_mm: {dist: loguniform, low: 0.15, high: 0.6}
          sensor.noise.accel_rms_m_s2: {dist: normal, mean: 0.2, std: 0.05, low: 0.05}
          faults.0.ball_index: {dist: integer, low: 0, high: 8}     # both ends included
          structure.contact.hertz_method: {dist: choice, values: [exact, brewe_hamrock]}

The draws form one axis of the sweep's product (``n`` rows, every parameter drawn
jointly), so they combine with ``grid``/``zip`` axes and ``repeats`` and get the grid's
run ids, seeds, resume and cron behaviour. A design is a matrix ``U`` of ``n x d`` points
in the unit cube, ``d`` the number of parameters, mapped through each distribution's
inverse CDF:

* ``random``: ``numpy.random.default_rng(seed).random((n, d))``; growing ``n`` keeps the
  first rows, so a larger design keeps every run already simulated;
* ``sobol``: scrambled Sobol points (``scipy.stats.qmc.Sobol``, Owen scrambling); also
  prefix-stable; balanced when ``n`` is a power of two;
* ``lhs``: Latin hypercube (``scipy.stats.qmc.LatinHypercube``): every parameter's range
  cut into ``n`` strata, one point in each; a new ``n`` redraws every row.

Drawn floats are rounded to 12 significant digits, like ranges, so the same file gives the
same runs on every machine.
"""

from __future__ import annotations

import warnings
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from . import detmath

MAX_DRAWS = 1_000_000
DIGITS = 12
FINITE = Field(allow_inf_nan=False)
DISTRIBUTIONS = ("uniform", "loguniform", "normal", "integer", "choice")
METHODS = ("random", "sobol", "lhs")


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Uniform(_Model):
    """Uniform on ``[low, high]``."""

    dist: Literal["uniform"]
    low: Annotated[float, FINITE]
    high: Annotated[float, FINITE]

    @model_validator(mode="after")
    def _ordered(self):
        _check_bounds(self.low, self.high)
        return self

    def ppf(self, u: np.ndarray) -> list[Any]:
        return [_round(v) for v in self.low + u * (self.high - self.low)]


class LogUniform(_Model):
    """Log-uniform on ``[low, high]``, ``0 < low``: equal odds for each decade."""

    dist: Literal["loguniform"]
    low: Annotated[float, FINITE, Field(gt=0)]
    high: Annotated[float, FINITE, Field(gt=0)]

    @model_validator(mode="after")
    def _ordered(self):
        _check_bounds(self.low, self.high)
        return self

    def ppf(self, u: np.ndarray) -> list[Any]:
        # detmath: the same draws on every machine (libm's log and exp differ in the last bit)
        lo, hi = detmath.log(self.low), detmath.log(self.high)
        values = detmath.exp_array(lo + np.asarray(u, dtype=float) * (hi - lo))
        return [_round(min(max(float(v), self.low), self.high)) for v in values]


class Normal(_Model):
    """Normal ``(mean, std)``, truncated to ``[low, high]`` (each optional)."""

    dist: Literal["normal"]
    mean: Annotated[float, FINITE]
    std: Annotated[float, FINITE, Field(gt=0)]
    low: Annotated[float, FINITE] | None = None
    high: Annotated[float, FINITE] | None = None

    @model_validator(mode="after")
    def _ordered(self):
        if self.low is not None and self.high is not None:
            _check_bounds(self.low, self.high)
        return self

    def ppf(self, u: np.ndarray) -> list[Any]:
        from scipy.stats import truncnorm

        a = -np.inf if self.low is None else (self.low - self.mean) / self.std
        b = np.inf if self.high is None else (self.high - self.mean) / self.std
        values = truncnorm.ppf(u, a, b, loc=self.mean, scale=self.std)
        lo = -np.inf if self.low is None else self.low
        hi = np.inf if self.high is None else self.high
        return [_round(float(np.clip(v, lo, hi))) for v in values]


class Integer(_Model):
    """Integers ``low, low + 1, ..., high`` (both included), equally likely."""

    dist: Literal["integer"]
    low: int
    high: int

    @model_validator(mode="after")
    def _ordered(self):
        _check_bounds(self.low, self.high)
        return self

    def ppf(self, u: np.ndarray) -> list[Any]:
        count = self.high - self.low + 1
        return [self.low + min(int(v * count), count - 1) for v in u]


class Choice(_Model):
    """One of ``values`` (any YAML values, e.g. fault lists), equally likely."""

    dist: Literal["choice"]
    values: Annotated[list[Any], Field(min_length=1)]

    def ppf(self, u: np.ndarray) -> list[Any]:
        count = len(self.values)
        return [self.values[min(int(v * count), count - 1)] for v in u]


Distribution = Annotated[
    Uniform | LogUniform | Normal | Integer | Choice, Field(discriminator="dist")
]


def _check_bounds(low, high) -> None:
    if not low <= high:
        raise ValueError(f"bounds inverted: low {low} > high {high}")


def _round(value: float) -> float:
    return float(f"{float(value):.{DIGITS}g}")


class SampleSpec(_Model):
    """The ``sample:`` section of a sweep: ``n`` joint draws of ``params``."""

    n: Annotated[int, Field(ge=1, le=MAX_DRAWS)] = Field(description="number of runs drawn")
    method: Literal["random", "sobol", "lhs"] = Field(
        "random", description="random (i.i.d.), sobol (scrambled) or lhs (Latin hypercube)"
    )
    seed: int | None = Field(None, description="seed of the design (default: the scenario's)")
    params: Annotated[dict[str, Distribution], Field(min_length=1)] = Field(
        description="scenario path -> {dist: uniform|loguniform|normal|integer|choice, ...}"
    )

    def unit_design(self, default_seed: int) -> np.ndarray:
        """The ``n x d`` points in ``[0, 1)`` that the distributions map (see module doc)."""
        seed = default_seed if self.seed is None else self.seed
        d = len(self.params)
        if self.method == "random":
            return np.random.default_rng(seed).random((self.n, d))
        from scipy.stats import qmc

        if self.method == "lhs":
            return qmc.LatinHypercube(d, seed=np.random.default_rng(seed)).random(self.n)
        with warnings.catch_warnings():  # n not a power of two: less balanced, still valid
            warnings.simplefilter("ignore", UserWarning)
            points = qmc.Sobol(d, scramble=True, seed=np.random.default_rng(seed)).random(self.n)
        return np.minimum(points, np.nextafter(1.0, 0.0))

    def draws(self, default_seed: int) -> list[list[Any]]:
        """``n`` rows, each the values of ``params`` (in their order) for one run."""
        u = self.unit_design(default_seed)
        columns = [dist.ppf(u[:, j]) for j, dist in enumerate(self.params.values())]
        return [list(row) for row in zip(*columns, strict=True)]


def dist_error_hint(path: str, raw: Any) -> str | None:
    """One line saying what is wrong with the distribution ``raw`` of ``path``, when the
    problem is its ``dist`` key (missing or unknown); None otherwise."""
    if not isinstance(raw, dict):
        return f"{path}: give a distribution mapping {{dist: ..., ...}}, not {raw!r}"
    dist = raw.get("dist")
    if dist is None:
        return f"{path}: no `dist` key; give one of {', '.join(DISTRIBUTIONS)}"
    if dist not in DISTRIBUTIONS:
        return f"{path}: unknown distribution {dist!r}; allowed: {', '.join(DISTRIBUTIONS)}"
    return None
