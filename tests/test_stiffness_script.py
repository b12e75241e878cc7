"""scripts/stiffness.py: the Dormand-Prince stability function and the step limit it
gives, against closed forms (the script's eigenvalues are the kernel's, by differences)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import load_script


def _script():
    return load_script("stiffness")


def test_the_stability_function_is_exp_to_fifth_order():
    """A 5th-order method's R(z) agrees with e^z up to z^5: at |z| = 0.01 the difference
    is ~z^6 / 720 x (1 - 720 b.A^5 1) ~ 1e-15, below 1e-13 in every direction."""
    r = _script().dopri5_amplification
    for angle in np.linspace(0, 2 * np.pi, 8, endpoint=False):
        z = 0.01 * np.exp(1j * angle)
        assert abs(r(z) - np.exp(z)) < 1e-13


def test_step_limits_on_the_real_and_imaginary_axes():
    """Dormand-Prince 5(4) advances with R(z) = sum_k<=5 z^k / k! + z^6 / 600 (its sixth
    coefficient b.A^5.1 = 1/600; Hairer, Norsett & Wanner, Solving ODEs I, sec. IV.2).
    Its region meets the negative real axis at -3.3066 and holds the imaginary axis only
    up to 0.9972 (the roots of |R| = 1 of that polynomial;
    1e-3 here). A growing mode limits no step: it is left to the accuracy control."""
    script = _script()
    sixth = script._B @ np.linalg.matrix_power(script._A, 5) @ np.ones(7)
    assert sixth == pytest.approx(1 / 600, rel=1e-12)
    limit = script.stability_limit_s
    assert limit(np.array([-1.0e6])) * 1e6 == pytest.approx(3.3066, rel=1e-3)
    assert limit(np.array([1.0e6j, -1.0e6j])) * 1e6 == pytest.approx(0.9972, rel=1e-3)
    assert limit(np.array([-1.0e6, 5.0e3])) == limit(np.array([-1.0e6]))
