"""The same config and seed give the same numbers on any worker (scripts/reproducibility.py).

Workers differ in the code their shared libraries pick for the CPU: glibc's libm takes
FMA or non-FMA variants of ``sin``, ``exp``, ``pow`` ... (different in the last bit on
~0.1 % of inputs), OpenBLAS takes CPU-specific kernels (other summation orders). The model
is chaotic, so one differing bit anywhere gives another realisation. Here two cases run
in subprocesses under emulated older CPUs, and every stage up to the record must be
bit-identical to the plain run: the roughness case (random surface profile tables,
unbalance, the quasi-static start) and the calibrated CWRU rig with a pink noise floor
(housing, sensor path filters, coloured and white noise, the implicit integrator).

The guard below keeps the build and recording path free of the calls that end in
CPU-specific code, read from the source's syntax tree (so comments and docstrings do not
count).
"""

from __future__ import annotations

import ast
import json
import platform
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import load_script

PACKAGE = Path(__file__).resolve().parents[1] / "bearing_cli"
CASES = ["paper_unbalance_roughness", "cwru_rig_pink_noise"]
DURATION_S = 0.005


def _variations(script):
    names = ["plain", "openblas-prescott"]
    if platform.libc_ver()[0] == "glibc":  # the tunable is glibc's
        names.append("glibc-nofma")
    return [v for v in script.VARIATIONS if v.name in names]


def test_records_are_the_same_under_other_libm_and_blas_variants(tmp_path):
    """Under ``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA`` and ``OPENBLAS_CORETYPE=
    Prescott`` the kernel's parameters, the start, the trajectory and the record of both
    cases are the same to the bit as in the plain environment."""
    script = load_script("reproducibility")
    variations = _variations(script)
    running = {}
    for v in variations:
        out = tmp_path / f"{v.name}.json"
        args = [sys.executable, script.__file__, "worker", str(out), "--no-features"]
        args += ["--duration", repr(DURATION_S)]
        args += [a for case in CASES for a in ("-k", case)]
        env = script.variation_env(v, tmp_path)
        running[v.name] = (out, subprocess.Popen(args, env=env))
    results = {}
    for name, (out, process) in running.items():
        assert process.wait(timeout=300) == 0, f"{name}: the worker failed"
        results[name] = json.loads(out.read_text())
    plain = results["plain"]
    assert not plain["errors"] and sorted(plain["cases"]) == sorted(CASES)
    for name, result in results.items():
        assert not result["errors"], name
        for case in CASES:
            diff = script.differences(plain["cases"][case], result["cases"][case])
            assert diff == [], f"{case} under {name}: {diff}"


# --- the guard: no CPU-specific call on the build and recording path -----------------
BUILD_PATH = [
    "model.py",
    "quasistatic.py",
    "parameters.py",
    "geometry.py",
    "hertz.py",
    "surfaces.py",
    "pit.py",
    "preload.py",
    "housing.py",
    "sensor_path.py",
    "simulation.py",
    "sampling.py",
    "sweep.py",
    "fft.py",
    *sorted(str(p.relative_to(PACKAGE)) for p in (PACKAGE / "faults").glob("*.py")),
    # the integrators and the kernel: their compiled code freezes their module-level arrays,
    # so those must not come from BLAS either (ros34pw2's coefficients did until session 17)
    "integrator.py",
    "imex.py",
    "rosenbrock.py",
    "step_control.py",
    "contact_jacobian.py",
    "arrow.py",
    *sorted(str(p.relative_to(PACKAGE)) for p in (PACKAGE / "kernel").glob("*.py")),
]
# elementary functions of libm / numpy's SIMD loops, BLAS and LAPACK products, and numpy
# helpers built on them
TRANSCENDENTAL = {
    "sin", "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "asin", "acos", "atan",
    "atan2", "sinh", "cosh", "tanh", "exp", "exp2", "expm1", "log", "log2", "log10",
    "log1p", "pow", "power", "float_power", "hypot", "cbrt", "erf", "erfc", "gamma",
    "lgamma", "sinc", "i0", "kaiser", "hanning", "hamming", "blackman", "bartlett",
    "geomspace", "logspace", "dot", "vdot", "inner", "matmul", "einsum", "tensordot",
    "convolve", "correlate", "polyval", "roots", "interp",
}  # fmt: skip
# LAPACK and BLAS, FFTs with libm's twiddles, cephes' special functions
LIBRARIES = {(lib, sub) for lib in ("np", "numpy", "scipy") for sub in ("linalg", "fft", "special")}
# numpy's generator draws these by ziggurats and inversions that call libm
DISTRIBUTIONS = {"standard_normal", "normal", "lognormal", "exponential", "standard_exponential",
                 "gamma", "standard_gamma", "vonmises", "standard_cauchy"}  # fmt: skip
# scipy.signal functions of basic operations only (kaiserord: arithmetic; resample_poly with
# given taps: upfirdn's loops; lfilter: the difference equation)
SIGNAL_BASIC = {"kaiserord", "resample_poly", "lfilter"}
# analysis helpers that no scenario's record goes through (tests, calibration reports)
OFF_PATH = {
    ("surfaces.py", "envelope_spectrum"),
    ("surfaces.py", "amplitude_spectrum"),
    ("surfaces.py", "peak_near"),
    ("housing.py", "chain_frequencies_hz"),
    ("sensor_path.py", "path_response"),
    ("sensor_path.py", "floor_psd"),
}


def _dotted(node) -> str:
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
    return ".".join(reversed(parts))


def _int_power(node: ast.BinOp) -> bool:
    """``2**30``-like: both sides whole-number literals (Python's int power is exact)."""
    return all(
        isinstance(side, ast.Constant) and type(side.value) is int
        for side in (node.left, node.right)
    )


def _offences(path: Path) -> list[str]:
    """``file:line: what`` of every CPU-specific call in ``path`` outside ``OFF_PATH``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    name = str(path.relative_to(PACKAGE))
    skipped = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef) and (name, node.name) in OFF_PATH:
            skipped |= {id(n) for n in ast.walk(node)}
    found = []
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        what = None
        if isinstance(node, ast.Call):
            dotted = _dotted(node.func)
            head, _, attr = dotted.rpartition(".")
            if head in {"math", "np", "numpy"} and attr in TRANSCENDENTAL:
                what = dotted
            elif tuple(dotted.split(".")[:2]) in LIBRARIES:
                what = dotted
            elif head == "signal" and attr not in SIGNAL_BASIC:
                what = dotted
            elif attr in DISTRIBUTIONS and head not in {"", "sensor_path"}:
                what = dotted
        elif isinstance(node, ast.BinOp) and isinstance(node.op, ast.MatMult):
            what = "@ (a BLAS product)"
        elif isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            if not _int_power(node):
                what = "** (libm's pow)"
        elif isinstance(node, ast.ImportFrom) and node.module == "scipy.special":
            what = "from scipy.special import"
        if what:
            found.append((node.lineno, f"{name}:{node.lineno}: {what}"))
    return [line for _, line in sorted(found)]


def test_the_build_path_calls_nothing_cpu_specific():
    """Every elementary function on the way from a scenario to the kernel's inputs and
    from the kernel's output to the record is ``detmath``'s or a basic IEEE operation:
    no ``math``/``numpy`` transcendental, no ``**`` (libm's ``pow``, integer exponents
    included), no BLAS or LAPACK product, no numpy FFT, no ``scipy.special``, no
    ``scipy.signal`` design routine, no numpy normal draws."""
    found = [line for f in BUILD_PATH for line in _offences(PACKAGE / f)]
    assert found == []


@pytest.mark.parametrize(
    "source, expected",
    [
        ("import math\nx = math.sin(1.0)\n", ["math.sin"]),
        ("import numpy as np\ny = np.linalg.solve(a, b)\n", ["np.linalg.solve"]),
        ("z = a @ b\n", ["@ (a BLAS product)"]),
        ("w = r ** 1.5\nv = 2**30\n", ["** (libm's pow)"]),
        ("n = rng.standard_normal(5)\n", ["rng.standard_normal"]),
        ("X = np.fft.rfft(x)\n", ["np.fft.rfft"]),
        ("b, a = signal.butter(2, 0.1)\ny = signal.lfilter(b, a, x)\n", ["signal.butter"]),
        ("from . import detmath\ns = detmath.sin(1.0)\nq = math.sqrt(2.0)\n", []),
    ],
)
def test_the_guard_reads_calls_not_text(tmp_path, monkeypatch, source, expected):
    """The guard flags the calls themselves and passes ``detmath``'s and ``sqrt``."""
    module = tmp_path / "bearing_cli" / "probe.py"
    module.parent.mkdir()
    module.write_text(source)
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", module.parent)
    assert [line.split(": ", 1)[1] for line in _offences(module)] == expected
