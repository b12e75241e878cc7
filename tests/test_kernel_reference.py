"""The kernel's equations do not change when its code moves: today's right-hand side at
the states stored in tests/data/kernel_rhs_reference.npz (made before the kernel became a
package with grouped parameters; tests/data/README.md) gives the stored derivatives and
contact forces, with a housing, gravity, unbalance, a speed ramp and every fault mechanism
(ball profiles, race roughness, a stiffness window, gaps and edge elements on both races
and on a ball) and balls pressed into their pockets, full and outer-ring only.

On the machine that made them they are bit-identical (``scripts/same_records.py``
compares whole records exactly). The tolerance, 1e-10 of each component's largest
magnitude, covers another CPU's libm: the deflections are differences of ~1e-2 m
positions at ~1e-6 m, so one ulp of a cosine (2e-18 m) moves a contact force by ~3e-12
relative; a changed force term, parameter or index moves them by far more."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from bearing_cli.kernel import new_workspace, rhs
from bearing_cli.kernel.reference import array_at, array_ref
from bearing_cli.kernel.rhs import params_ref, rhs_ref
from bearing_cli.scenario import scenario_from_dict
from bearing_cli.simulation import build_model

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from kernel_reference import EVERY_CHANNEL, evaluate  # noqa: E402

RTOL = 1e-10


@pytest.fixture(scope="module")
def evaluations():
    reference = np.load(ROOT / "tests" / "data" / "kernel_rhs_reference.npz")
    model = build_model(scenario_from_dict(EVERY_CHANNEL))
    return reference, evaluate(model, reference["states"])


@pytest.mark.parametrize("key", ["dydt", "dydt_outer", "contacts", "edge_fx"])
def test_rhs_gives_the_stored_values(evaluations, key):
    reference, now = evaluations
    ref = reference[key]
    allowed = RTOL * (np.abs(ref) + np.abs(ref).max(axis=0))
    excess = np.abs(now[key] - ref) / np.where(allowed > 0, allowed, 1.0)
    assert np.all(np.abs(now[key] - ref) <= allowed), f"{key}: {excess.max():.3g} x the tolerance"


def test_the_reference_states_exercise_the_edge_elements(evaluations):
    reference, _ = evaluations
    assert 0 < (reference["edge_fx"] > 0).sum() < len(reference["edge_fx"])


@njit(_nrt=False)
def _by_reference(states, p, dydt, work, outer_only):
    ref = params_ref(p)  # as the integrators take it: once, then every call by reference
    for i in range(states.shape[0]):
        rhs_ref(0.0, states[i], ref, dydt[i], work[i], outer_only)


@pytest.mark.parametrize("outer_only", [False, True])
def test_rhs_ref_called_by_reference_is_rhs_bit_for_bit(outer_only):
    reference = np.load(ROOT / "tests" / "data" / "kernel_rhs_reference.npz")
    model = build_model(scenario_from_dict(EVERY_CHANNEL))
    states = reference["states"]
    dydt, by_ref = np.zeros_like(states), np.zeros_like(states)
    work = np.stack([new_workspace(model.params.bodies.n_balls)] * len(states))
    work_ref = work.copy()
    for i, y in enumerate(states):
        rhs(0.0, y, model.params, dydt[i], work[i], outer_only)
    _by_reference(states, model.params, by_ref, work_ref, outer_only)
    assert np.array_equal(by_ref, dydt) and np.array_equal(work_ref, work)


@njit(_nrt=False)
def _through_a_pointer(y, work):
    # the arrays as rhs_ref hands them to the kernel: data pointers, rebuilt there
    y_again = array_at(array_ref(y), y.shape[0])
    work_again = array_at(array_ref(work), (work.shape[0], work.shape[1]))
    y_again[1] = 7.0
    work_again[1, 2] = 8.0
    return y_again.shape[0], work_again.shape[0], work_again.shape[1], work_again[2, 3]


def test_arrays_passed_as_pointers_are_the_same_arrays():
    y, work = np.zeros(5), np.arange(12.0).reshape(3, 4)
    assert array_at(array_ref(y), 5) is y  # plain Python: the array itself
    assert _through_a_pointer(y, work) == (5, 3, 4, 11.0)
    assert y[1] == 7.0 and work[1, 2] == 8.0
