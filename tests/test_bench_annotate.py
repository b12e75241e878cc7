"""scripts/bench_annotate.py: reading callgrind's instruction-level dumps and numba's
mangled names (no valgrind, no timing)."""

from __future__ import annotations

from conftest import load_script


def _script():
    return load_script("bench_annotate")


DUMP = """\
version: 1
positions: instr line
events: Ir
fn=(1) 0x0000000027659160
0x27659160 0 5
+4 0 3
cfn=(2) 0x27700000
calls=9 0x27700000 0
+2 0 900
* 0 2
fn=(2)
0x27700000 0 7
-8 0 1
"""


def test_self_cost_per_instruction_leaves_out_the_calls(tmp_path):
    """Addresses given absolute, relative (+/-) and repeated (*); the line after
    ``calls=`` is the callee's inclusive cost, not the caller's own."""
    path = tmp_path / "cg.out.1"
    path.write_text(DUMP)
    costs = _script().parse_dump(str(path))
    assert dict(costs["0x0000000027659160"]) == {0x27659160: 5, 0x27659164: 3, 0x27659166: 2}
    assert dict(costs["0x27700000"]) == {0x27700000: 7, 0x276FFFF8: 1}


def test_numba_names_are_read_from_the_mangled_symbols():
    readable = _script()._readable
    symbol = "_ZN11bearing_cli6kernel3rhs7rhs_refB3v21B46c8tJTIeFIjxB2IKSgI4CrvSCKg1MMbCQ"
    assert readable(symbol) == "bearing_cli.kernel.rhs.rhs_ref"
    assert readable("_ZN7cpython11bearing_cli4imex9integrateB2v1B40c8") == (
        "cpython.bearing_cli.imex.integrate"
    )
