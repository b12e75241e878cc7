"""The package's size floor (issue 14): modules of at most 600 lines, plain functions of
at most 100 (compiled kernels exempt), checked by scripts/size_floor.py."""

from __future__ import annotations

from conftest import load_script


def _floor():
    return load_script("size_floor")


def test_no_module_or_plain_function_beyond_the_floor(capsys):
    assert _floor().main([]) == 0, capsys.readouterr().out


def test_compiled_functions_are_exempt_and_plain_ones_counted(tmp_path):
    body = "\n".join(f"    x{i} = {i}" for i in range(120))
    (tmp_path / "m.py").write_text(
        "from numba import njit\n\n\n@njit(cache=True)\ndef kernel():\n"
        + body
        + "\n\n\ndef plain():\n"
        + body
        + "\n"
    )
    rows = {name: (n, compiled) for name, n, compiled in _floor().functions(tmp_path / "m.py")}
    assert rows == {"kernel": (122, True), "plain": (121, False)}
