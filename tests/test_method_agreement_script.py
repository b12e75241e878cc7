"""``scripts/method_agreement_cwru.py``'s verdicts: each family's, and all families'
starts together (``--families``)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))

import method_agreement_cwru as M  # noqa: E402

ROW = "in-band RMS outer_ring.accel_x (m/s^2)"


def _family(rng, mean, n=12, sd=0.05):
    """One family's starts of one row: ``n`` draws of standard deviation ``sd`` whose
    sample mean and deviation are exactly ``mean`` and ``sd``."""
    x = rng.standard_normal(n)
    x = (x - x.mean()) / x.std(ddof=1)
    return {ROW: mean + sd * x}


def _verdict(ref, got):
    (line,) = M.compare(ref, got, "method")
    return line.split()[-1]


def test_pooled_families_are_all_their_starts_in_order():
    rng = np.random.default_rng(0)
    a, b = _family(rng, 1.0), _family(rng, 2.0, n=5)
    together = M.pooled([a, b])
    assert np.array_equal(together[ROW], np.concatenate([a[ROW], b[ROW]]))


def test_a_bias_below_three_standard_errors_in_each_family_differs_when_pooled():
    """Reference 1 +- 0.05 per start and a method 2.5 % low: over 12 starts the difference's
    standard error is sqrt(2) 0.05 / sqrt(12) = 2.04 %, so -2.5 % is 1.2 standard errors
    in each family and ``agrees``. Pooled, the deviation over ``k`` families' starts is
    0.05 sqrt(11 k / (12 k - 1)) (each family's mean is the same), so the bias is 2.5
    standard errors over four families' 48 starts (``agrees``) and 3.6 over eight
    families' 96 (``DIFFERS``): more starts resolve a bias no single family shows."""
    rng = np.random.default_rng(1)
    refs = [_family(rng, 1.0) for _ in range(8)]
    gots = [_family(rng, 0.975) for _ in range(8)]
    assert all(_verdict(r, g) == "agrees" for r, g in zip(refs, gots, strict=True))
    assert _verdict(M.pooled(refs[:4]), M.pooled(gots[:4])) == "agrees"
    assert _verdict(M.pooled(refs), M.pooled(gots)) == "DIFFERS"
