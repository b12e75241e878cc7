"""scripts/bench_lanes.py: the lane override and the callgrind summary it prints (no
timing: speed is measured by running the script, never by a test)."""

from __future__ import annotations

import pytest
from conftest import load_script


def _script():
    return load_script("bench_lanes")


def test_lane_override_sets_the_work_columns_and_restores_the_rule():
    """Inside ``lanes(n)`` the kernel's work arrays have ``n`` columns, fewer than the
    balls are refused, and outside it ``layout.work_lanes`` decides again."""
    from bearing_cli.kernel import new_workspace
    from bearing_cli.layout import work_lanes

    bench_lanes = _script()
    with bench_lanes.lanes(16):
        assert new_workspace(9).shape[1] == 16
    assert new_workspace(9).shape[1] == work_lanes(9)
    with pytest.raises(ValueError, match="8 lanes for 9 balls"), bench_lanes.lanes(8):
        new_workspace(9)
    assert new_workspace(9).shape[1] == work_lanes(9)


def _dump(span, integrate_self, callee, other, misses):
    """A callgrind profile as ``callgrind_control --dump`` writes it: the integrator
    (entry 0x1000) with its own cost and a call into 0x2000 (which costs ``callee``),
    and the rest of the process (``other``)."""
    zeros = " 0" * 8

    def cost(ir, m=0):
        return f"{ir} 0 0 {m} 0 0 {m} 0 0 0 {m} 0 0"

    total = integrate_self + callee + other
    return (
        "positions: line\n"
        "events: Ir Dr Dw I1mr D1mr D1mw ILmr DLmr DLmw Bc Bcm Bi Bim\n"
        f"desc: Trigger: dump 12k lanes=12 simulated={span} integrators=0x1000\n"
        f"fn=(1) 0x0000000000001000\n0 {cost(integrate_self, misses)}\n"
        f"cfn=(2) 0x0000000000002000\ncalls=10 0\n0 {cost(callee)}\n"
        f"fn=(2)\n0 {cost(callee)}\n"
        f"fn=(3) _PyEval_EvalFrameDefault\n0 {other}{zeros} 0 0 0 0\n"
        f"totals: {cost(total, misses)}\n"
    )


def test_summary_is_the_difference_of_two_record_lengths(tmp_path, capsys):
    """Per simulated second: (counts of the longer run - the shorter's) / (0.1 s - 0.06 s),
    so the costs both runs share cancel, for the whole process and for the compiled
    integrators with what they call (the callee counted once, through the call); the
    cycle estimate weighs branch and L1 misses by 10 and last-level misses by 100."""
    runs = [(0.06, 600_000, 300_000, 100_000, 0), (0.1, 2_600_000, 1_300_000, 500_000, 1000)]
    for n, run in enumerate(runs, 1):
        (tmp_path / f"cg.out.{n}").write_text(_dump(*run))
    _script().summarise([str(tmp_path / "cg.out")])
    out = capsys.readouterr().out
    assert out.startswith("12k         lanes  12")
    # integrate: (3.9e6 - 0.9e6) / 0.04 s; CEst adds (10 + 10 + 100) x 1000 misses
    assert "integrate Ir 0.0750 G/s (+0.00 %) integrate CEst 0.0780 G/s" in out
    assert "all Ir 0.0850 G/s (+0.00 %) all CEst 0.0880 G/s" in out
