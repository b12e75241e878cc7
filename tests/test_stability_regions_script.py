"""``scripts/stability_regions.py``: its tableaux are the methods they name, and its
stability reach is the one ``bearing_cli.imex`` states for ``ark436l2sa``."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))

import stability_regions as S  # noqa: E402


def _order_residuals(a, b):
    """The order conditions up to order 5 (Butcher's 17 trees), each as ``b^T Phi - 1 /
    gamma(tree)``, for the tableau ``(a, b)``."""
    c = a.sum(axis=1)
    ac, ac2, ac3 = a @ c, a @ c**2, a @ c**3
    conditions = [
        (b.sum(), 1),
        (b @ c, 1 / 2),
        (b @ c**2, 1 / 3),
        (b @ ac, 1 / 6),
        (b @ c**3, 1 / 4),
        (b @ (c * ac), 1 / 8),
        (b @ ac2, 1 / 12),
        (b @ (a @ ac), 1 / 24),
        (b @ c**4, 1 / 5),
        (b @ (c**2 * ac), 1 / 10),
        (b @ ac**2, 1 / 20),
        (b @ (c * ac2), 1 / 15),
        (b @ ac3, 1 / 20),
        (b @ (c * (a @ ac)), 1 / 30),
        (b @ (a @ (c * ac)), 1 / 40),
        (b @ (a @ ac2), 1 / 60),
        (b @ (a @ (a @ ac)), 1 / 120),
    ]
    return np.array([value - exact for value, exact in conditions])


# trees of order <= 4 are the first 8 conditions, order 5 the other 9
@pytest.mark.parametrize(
    "name, order",
    [("ark436l2sa", 4), ("dopri5", 5), ("ARK4(3)7L[2]SA1", 4), ("ARK5(4)8L[2]SA2", 5)],
)
def test_tableaux_have_the_order_they_are_named_for(name, order):
    """A coefficient copied wrong from Kennedy & Carpenter (2019) breaks an order
    condition by far more than rounding (the rationals are rounded to doubles: residuals
    ~1e-15), and a method of order 4 misses some condition of order 5."""
    a, b, _ = S.TABLEAUX[name]
    residuals = _order_residuals(a, b)
    n_conditions = 8 if order == 4 else 17
    assert np.abs(residuals[:n_conditions]).max() < 1e-12
    if order == 4:
        assert np.abs(residuals[8:]).max() > 1e-4


def test_ark436l2sa_reach_is_the_one_its_module_states():
    """``bearing_cli.imex``'s docstring: the explicit region holds the imaginary axis to 4.0
    and a 6.5 %-damped mode to ``omega h = 3.91``; the scan steps by 1e-3."""
    a, b, _ = S.TABLEAUX["ark436l2sa"]
    assert S.reach(a, b, 0.0) == pytest.approx(4.0, abs=2e-3)
    assert S.reach(a, b, 0.065) == pytest.approx(3.91, abs=1.5e-2)


def test_an_undamped_mode_keeps_its_amplitude_exactly_at_small_steps():
    """``R(i omega h) -> exp(i omega h)`` as ``omega h -> 0`` for any consistent method:
    at ``omega h = 0.01`` a 4th-order method's amplitude and phase errors are ~1e-12."""
    for a, b, _ in S.TABLEAUX.values():
        r = S.stability_function(a, b, 0.01j)
        assert abs(r - np.exp(0.01j)) < 1e-10
