"""``roughness``: generalised roughness, a sum of random sinusoids of distinct orders
scaled to a maximum deviation (paper eqs. 3-5), drawn from the run's seed."""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from .. import surfaces
from .arrays import MAX_TABLE_ORDER
from .deviation import RadiusDeviation

if TYPE_CHECKING:
    from .labels import LabelParts


class Roughness(RadiusDeviation):
    """Generalised roughness: a sum of random sinusoids scaled to a maximum deviation
    (paper eqs. 3-5; the paper used N = 50 and 0.5 um, the pump 1.3 um)."""

    label_detail: ClassVar[str] = "roughness"
    deviation_field: ClassVar[str] = "max_deviation_um"
    order_field: ClassVar[str] = "order_max"

    kind: Literal["roughness"]
    max_deviation_um: float = Field(
        ge=0, allow_inf_nan=False, description="largest |radius deviation|, um"
    )
    n_components: int = Field(50, ge=1, le=MAX_TABLE_ORDER, description="number of sinusoids")
    order_min: int = Field(2, ge=1, le=MAX_TABLE_ORDER, description="lowest order drawn")
    order_max: int = Field(60, ge=1, le=MAX_TABLE_ORDER, description="highest order drawn")

    @model_validator(mode="after")
    def _orders(self):
        if self.order_min > self.order_max:
            raise ValueError(f"order_min ({self.order_min}) is above order_max ({self.order_max})")
        n = self.order_max - self.order_min + 1
        if self.n_components > n:
            raise ValueError(
                f"n_components: {self.n_components} distinct orders do not fit in"
                f" [{self.order_min}, {self.order_max}] ({n} orders)"
            )
        return self

    def deviation_um(self) -> float:
        return self.max_deviation_um

    def profile_order(self) -> int:
        return self.order_max

    def profile(self, seed: int, fault_index: int, ball: int | None = None) -> surfaces.Profile:
        """Drawn from ``numpy.random.default_rng([seed, fault_index, ball])``: reproducible,
        and independent between entries and between balls."""
        rng = np.random.default_rng([seed, 0xFA, fault_index, 0 if ball is None else ball + 1])
        return surfaces.random_profile(
            self.n_components, self.order_min, self.order_max, self.max_deviation_um * 1e-6, rng
        )

    def add_label(self, label: LabelParts) -> None:
        label.amplitude_um = max(label.amplitude_um, self.max_deviation_um)
        label.orders.append(f"{self.order_min}-{self.order_max}")
