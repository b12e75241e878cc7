"""The compiled integrators call one specialisation of the kernel.

numba compiles a function once per set of argument types, and a literal ``False`` or an
omitted ``outer_only`` has a type of its own (``Literal[bool](False)``, ``omitted``):
called that way from the steps and with the recording's run-time ``bool``, ``rhs_ref``
was compiled twice, ~40 s of CPU each on a fresh cache (docs/speed.md, session 10). The
integrators therefore pass the steps' ``outer_only`` as a plain ``bool`` (``bool(False)``);
these tests keep it so: numba's typing of that idiom, and every call in the integrators."""

from __future__ import annotations

import ast
from pathlib import Path

from numba import njit, types

PACKAGE = Path(__file__).resolve().parents[1] / "bearing_cli"
INTEGRATORS = ("imex.py", "integrator.py", "rosenbrock.py")


@njit
def _kernel_like(x, outer_only=False):
    return x + 1.0 if outer_only else x


@njit
def _steps_like(x):
    full = bool(False)  # noqa: UP018 - as the integrators write it
    return _kernel_like(x, full)


@njit
def _recording_like(x, outer_only):
    return _kernel_like(x, outer_only)


def test_a_plain_false_and_a_run_time_bool_share_one_specialisation():
    _steps_like(1.0)
    _recording_like(1.0, True)
    (signature,) = _kernel_like.signatures
    assert signature[1] == types.boolean


def _rhs_ref_calls(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "rhs_ref":
            yield node


def test_the_integrators_pass_outer_only_as_a_run_time_bool():
    calls = {name: list(_rhs_ref_calls(PACKAGE / name)) for name in INTEGRATORS}
    assert all(calls.values()), calls
    for name, found in calls.items():
        for call in found:
            where = f"{name}:{call.lineno}"
            assert len(call.args) == 6 and not call.keywords, f"{where}: outer_only omitted"
            assert not isinstance(call.args[5], ast.Constant), f"{where}: a literal outer_only"
