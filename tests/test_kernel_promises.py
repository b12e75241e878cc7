"""What the compiled code promises LLVM (``bearing_cli.kernel.promises``) holds.

``lane_count`` tells LLVM the work array's lane count is bounded (``llvm.assume``), and a
broken promise is undefined behaviour, not an error, so the allocation that makes it true
checks it: these tests keep it checking, and check that the promises are made at all (that
LLVM sees the assumption and the ``noalias`` arguments), since each only removes overlap
tests and a lost one would change no result, only the cost. ``segment`` is a slice built
without numba's bounds arithmetic: it must be the same view, compiled and in plain
Python."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
from numba import njit

from bearing_cli.kernel import new_workspace
from bearing_cli.kernel.promises import (
    MAX_LANES,
    MIN_LANES,
    DisjointArrays,
    lane_count,
    segment,
)

rhs_module = importlib.import_module("bearing_cli.kernel.rhs")


@pytest.mark.parametrize("lanes", [MIN_LANES - 1, MAX_LANES + 1])
def test_the_work_array_is_refused_outside_the_promised_lanes(monkeypatch, lanes):
    monkeypatch.setattr(rhs_module, "work_lanes", lambda n_balls: lanes)
    with pytest.raises(ValueError, match=f"{lanes} work lanes for 3 balls"):
        new_workspace(3)


@njit(_nrt=False)
def _promised(work):
    return lane_count(work)


@njit(_nrt=False, pipeline_class=DisjointArrays)
def _disjoint(a, b):
    for j in range(a.shape[0]):
        a[j] = b[j]


def test_the_promises_reach_llvm_and_change_no_value():
    work = np.zeros((2, 12))
    assert _promised(work) == 12
    ir = _promised.inspect_llvm(_promised.signatures[0])
    assert "llvm.assume" in ir
    _disjoint(work[0], work[1] + 1.0)
    assert np.all(work[0] == 1.0)
    ir = _disjoint.inspect_llvm(_disjoint.signatures[0])
    # numba's own function (its wrappers have no excinfo argument): after numba's own
    # noalias arguments (the return and exception slots), the arrays' data are noalias too
    (definition,) = [
        line for line in ir.splitlines() if line.startswith("define") and "excinfo" in line
    ]
    assert "noalias" in definition.split("excinfo", 1)[1]


@njit(_nrt=False)
def _segment_sum_and_write(y, start, length):
    view = segment(y, start, length)
    view[0] = -1.0  # a view: writes reach y
    total = 0.0
    for j in range(view.shape[0]):
        total += view[j]
    return total, view.shape[0]


def test_segment_is_the_slice_it_promises():
    y = np.arange(10.0)
    assert np.array_equal(segment(y, 3, 4), y[3:7])  # plain Python: the slice itself
    total, length = _segment_sum_and_write(y, 3, 4)
    assert length == 4 and y[3] == -1.0 and total == y[3:7].sum()
