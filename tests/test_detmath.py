"""bearing_cli.detmath: elementary functions from IEEE basic operations only.

The property users rely on: the same inputs give the same bits on every machine. glibc's
libm picks CPU-specific variants (``__sin_fma`` ...) that differ in the last bit on a few
inputs in a thousand; ``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA`` makes this machine's
glibc pick the variants of a CPU without FMA. Under it ``math.sin`` changes on some inputs
while detmath's results do not (the test of the point: the environment does change
libm, and detmath does not follow it), and detmath's compiled code calls no libm function
and holds no fused multiply-add.

Accuracy: the largest error on dense samples against mpmath (120 bits) must stay below
1 ulp of the exact value. That bound is the module's promise; the measured maxima are
0.5-0.75 ulp (one final rounding, 0.5 ulp, plus the polynomial's and the reduction's
errors, kept below ~0.25 ulp by double-double steps), so 1 ulp leaves room without
hiding a lost bit (a lost bit shows as >= 1 ulp).
"""

from __future__ import annotations

import ast
import math
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest
from conftest import load_script
from numba import njit

from bearing_cli import detmath as dm

mp.mp.prec = 120
PACKAGE = Path(dm.__file__).resolve().parent  # the bearing_cli these tests import


def _max_ulp(fn, ref, *args) -> tuple[float, tuple]:
    """The largest ``|fn - ref| / ulp(ref)`` over the samples ``zip(*args)``."""
    worst, at = 0.0, ()
    for point in zip(*args, strict=True):
        got = fn(*(float(v) for v in point))
        exact = ref(*(mp.mpf(float(v)) for v in point))
        err = float(abs(mp.mpf(got) - exact) / math.ulp(float(exact)))
        if err > worst:
            worst, at = err, point
    return worst, at


RNG = np.random.default_rng(20261221)
N = 1500


def _log_uniform(lo, hi, n=N):
    return np.exp(RNG.uniform(np.log(lo), np.log(hi), n))


def _near_multiples(step, count, offsets=(0.0, 1e-9, -3e-12, 1e-15)):
    """Doubles at and next to ``k step`` (the quadrant boundaries of the reduction)."""
    return np.array([k * step + d for k in range(-count, count + 1) for d in offsets])


X_POW = _log_uniform(1e-3, 1e3)
ACCURACY_CASES = {
    "sin |x|<=4": (dm.sin, mp.sin, [RNG.uniform(-4, 4, N)]),
    "cos |x|<=4": (dm.cos, mp.cos, [RNG.uniform(-4, 4, N)]),
    "sin |x|<=1e5": (dm.sin, mp.sin, [RNG.uniform(-1e5, 1e5, N)]),
    "cos |x|<=1e5": (dm.cos, mp.cos, [RNG.uniform(-1e5, 1e5, N)]),
    "sin 1e5..1.6e6": (dm.sin, mp.sin, [RNG.uniform(1e5, 1.6e6, N)]),
    "sin near k pi/2": (dm.sin, mp.sin, [_near_multiples(math.pi / 2, 150)]),
    "cos near k pi/2": (dm.cos, mp.cos, [_near_multiples(math.pi / 2, 150)]),
    "atan2 normal": (dm.atan2, mp.atan2, [RNG.normal(size=N), RNG.normal(size=N)]),
    "atan2 scales": (
        dm.atan2,
        mp.atan2,
        [RNG.normal(size=N) * _log_uniform(1e-300, 1e300) for _ in range(2)],
    ),
    "atan2 near tan(pi/8)": (
        dm.atan2,
        mp.atan2,
        [math.tan(math.pi / 8) * (1 + RNG.uniform(-1e-6, 1e-6, N)), np.ones(N)],
    ),
    "asin": (dm.asin, mp.asin, [RNG.uniform(-1, 1, N)]),
    "asin near 1": (dm.asin, mp.asin, [1 - _log_uniform(1e-16, 1e-2)]),
    "acos": (dm.acos, mp.acos, [RNG.uniform(-1, 1, N)]),
    "acos near -1": (dm.acos, mp.acos, [-1 + _log_uniform(1e-16, 1e-2)]),
    "exp": (dm.exp, mp.exp, [RNG.uniform(-708, 709.7, N)]),
    "exp |x|<=2": (dm.exp, mp.exp, [RNG.uniform(-2, 2, N)]),
    "log": (dm.log, mp.log, [_log_uniform(1e-300, 1e300)]),
    "log near 1": (dm.log, mp.log, [1 + RNG.choice([-1, 1], N) * _log_uniform(1e-15, 0.4)]),
    "tanh": (dm.tanh, mp.tanh, [RNG.uniform(-4, 4, N)]),
    "tanh small": (dm.tanh, mp.tanh, [_log_uniform(1e-10, 0.3)]),
    "cbrt": (
        dm.cbrt,
        lambda v: mp.sign(v) * mp.cbrt(abs(v)),
        [RNG.choice([-1, 1], N) * _log_uniform(1e-300, 1e300)],
    ),
    "pow |y log x|<=25": (dm.pow, mp.power, [X_POW, RNG.uniform(-25, 25, N) / np.log(X_POW)]),
}


@pytest.mark.parametrize("case", ACCURACY_CASES)
def test_error_below_one_ulp(case):
    fn, ref, args = ACCURACY_CASES[case]
    worst, at = _max_ulp(fn, ref, *args)
    assert worst < 1.0, (case, worst, at)


def test_edge_values():
    pi, nan, inf = math.pi, math.nan, math.inf
    assert dm.sin_cos(0.0) == (0.0, 1.0)
    assert math.copysign(1.0, dm.sin(-0.0)) == -1.0 and dm.sin(5e-324) == 5e-324
    for y, x in [(0.0, 1.0), (-0.0, 1.0), (0.0, -1.0), (-0.0, -1.0), (0.0, 0.0), (-0.0, 0.0)]:
        assert math.copysign(1, dm.atan2(y, x)) == math.copysign(1, y)
        assert dm.atan2(y, x) == math.atan2(y, x)
    assert dm.atan2(0.0, -0.0) == pi and dm.atan2(-0.0, -0.0) == -pi
    assert dm.atan2(1.0, 0.0) == pi / 2 and dm.atan2(-1.0, -0.0) == -pi / 2
    assert dm.atan2(inf, inf) == pi / 4 and dm.atan2(-inf, -inf) == -3 * pi / 4
    assert dm.atan2(1.0, -inf) == pi and dm.atan2(inf, 1.0) == pi / 2
    assert math.isnan(dm.atan2(nan, 1.0)) and math.isnan(dm.atan2(1.0, nan))
    assert dm.asin(1.0) == pi / 2 and dm.asin(-1.0) == -pi / 2 and dm.acos(-1.0) == pi
    assert dm.acos(1.0) == 0.0 and math.isnan(dm.asin(1.0 + 2**-52))
    assert dm.exp(0.0) == 1.0 and dm.exp(710.0) == inf and dm.exp(-746.0) == 0.0
    assert dm.exp(-745.0) == 5e-324 and math.isnan(dm.exp(nan))
    assert dm.log(1.0) == 0.0 and dm.log(0.0) == -inf and math.isnan(dm.log(-1.0))
    assert dm.log(inf) == inf and dm.log(5e-324) == math.log(5e-324)
    assert dm.tanh(inf) == 1.0 and dm.tanh(-30.0) == -1.0 and dm.tanh(1e-300) == 1e-300
    assert dm.cbrt(-8.0) == -2.0 and dm.cbrt(27.0) == 3.0 and dm.cbrt(-0.0) == 0.0
    assert dm.cbrt(1e-310) == float(mp.cbrt(mp.mpf(1e-310)))
    assert dm.pow(2.0, 0.5) == math.sqrt(2.0) and dm.pow(7.0, 0.0) == 1.0
    assert dm.pow(1.0, inf) == 1.0 and math.isnan(dm.pow(-2.0, 0.5))


def test_pow_fast_within_its_bound():
    """pow_fast (the step-size control's power): within (3 + |y log x|) ulp."""
    x, y = _log_uniform(1e-12, 1e12), RNG.uniform(-1, 1, N)
    for a, b in zip(x, y, strict=True):
        exact = mp.power(mp.mpf(a), mp.mpf(b))
        err = float(abs(mp.mpf(dm.pow_fast(a, b)) - exact) / math.ulp(float(exact)))
        assert err < 3 + abs(b * math.log(a)), (a, b, err)
    assert dm.pow_fast(0.0, 0.2) == dm.pow_fast(2.2250738585072014e-308, 0.2) > 0.0


def test_arrays_are_the_scalars_elementwise():
    a = RNG.uniform(-20, 20, (3, 5))
    assert np.array_equal(dm.sin_array(a), np.vectorize(dm.sin)(a))
    s, c = dm.sin_cos_array(a)
    assert s.shape == c.shape == (3, 5) and np.array_equal(c, np.vectorize(dm.cos)(a))
    b = RNG.uniform(-2, 2, 5)
    assert np.array_equal(dm.atan2_array(a, b), np.vectorize(dm.atan2)(a, b))
    assert np.array_equal(dm.pow_array(np.abs(a), 0.636), np.vectorize(dm.pow)(np.abs(a), 0.636))
    assert np.array_equal(dm.log_array(np.abs(a)), np.vectorize(dm.log)(np.abs(a)))


def test_coefficients_are_the_derived_ones():
    derived = load_script("detmath_coefficients").coefficients()
    for name, coeffs in derived.items():
        assert getattr(dm, f"{name}_COEFFS") == coeffs, name


def test_reduction_constants():
    """pi/2 = PIO2_1 + PIO2_2 + PIO2_3 to ~1e-37, the first two with 33 bits (so that
    ``k * PIO2_i`` is exact for |k| < 2**20); ln2's high part has 42 bits."""
    for part, bits in ((dm.PIO2_1, 33), (dm.PIO2_2, 33), (dm.LN2_HI, 42), (dm.PIO4_HI, 50)):
        mantissa = math.frexp(part)[0] * 2**bits
        assert mantissa == int(mantissa), part
    rest = mp.pi / 2 - mp.mpf(dm.PIO2_1) - mp.mpf(dm.PIO2_2) - mp.mpf(dm.PIO2_3)
    assert abs(rest) < 1e-36
    assert abs(mp.log(2) - mp.mpf(dm.LN2_HI) - mp.mpf(dm.LN2_LO)) < 1e-29


_LIBM_NAMES = "sin|cos|sincos|tan|atan|atan2|asin|acos|exp|expm1|log|log1p|tanh|cbrt|pow"


def _libm_calls(function, *args) -> list[str]:
    """The libm (or SVML) functions the machine code of ``function`` names, compiled here
    (numba keeps no assembly for cached code)."""
    fresh = njit(error_model="numpy")(function)
    fresh(*args)
    (asm,) = fresh.inspect_asm().values()
    assert "fma" not in asm.lower()  # a fused multiply-add would break _two_prod
    return re.findall(rf"(?:\$|call\w*\s+)_*((?:{_LIBM_NAMES}|__svml\w*))\b", asm)


def test_compiled_code_calls_no_libm_and_fuses_nothing():
    """Each scalar function's machine code: no call to a libm (or SVML) function, no
    FMA instruction; the same check finds the calls of numpy's own sin and arctan2."""
    assert _libm_calls(lambda x: np.sin(x) + np.arctan2(x, 2.0), 1.0) == ["sin", "atan2"]
    probes = [(dm.sin_cos, 1.0), (dm.atan2, 1.0, 2.0), (dm.asin, 0.5), (dm.acos, 0.5)]
    probes += [(dm.exp, 1.0), (dm.log, 2.0), (dm.tanh, 0.5), (dm.cbrt, 2.0), (dm.pow, 2.0, 0.5)]
    probes += [(dm.pow_fast, 2.0, 0.5)]
    for fn, *args in probes:
        assert _libm_calls(fn.py_func, *args) == [], fn


# the compiled integration path: the kernel, the integrators and what they inline
COMPILED = ["kernel/*.py", "contact_jacobian.py", "imex.py", "integrator.py", "rosenbrock.py"]
COMPILED += ["step_control.py", "arrow.py"]
_LIBM = set(_LIBM_NAMES.split("|")) | {"arcsin", "arccos", "arctan", "arctan2", "log2", "log10"}
_LIBM |= {"power", "sinh", "cosh", "hypot"}


def _libm_uses(path: Path) -> list[str]:
    """``np.<f>`` / ``math.<f>`` calls of a libm function and ``**`` with an exponent
    other than a small integer literal (numba compiles those to libm's pow)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
            if node.value.id in ("np", "numpy", "math") and node.attr in _LIBM:
                found.append(f"{path.name}:{node.lineno} {node.value.id}.{node.attr}")
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
            exponent = node.right
            if not (isinstance(exponent, ast.Constant) and isinstance(exponent.value, int)):
                found.append(f"{path.name}:{node.lineno} **")
    return found


def test_the_compiled_path_uses_no_libm_function(tmp_path):
    """The sources of the kernel and the integrators call detmath, not libm; the check
    finds a libm call and a fractional power where there are some."""
    files = [f for pattern in COMPILED for f in sorted(PACKAGE.glob(pattern))]
    assert len(files) >= 10
    assert [use for f in files for use in _libm_uses(f)] == []
    probe = tmp_path / "probe.py"
    probe.write_text("a = np.arctan2(y, x) + d**1.5 + d**2 + math.exp(d)\n")
    assert sorted(_libm_uses(probe)) == [
        "probe.py:1 **",
        "probe.py:1 math.exp",
        "probe.py:1 np.arctan2",
    ]


_PROBE = textwrap.dedent(
    """
    import hashlib, math, sys
    import numpy as np
    from bearing_cli import detmath as dm

    x = np.random.default_rng(1).uniform(-50.0, 50.0, 200_000)
    y = np.random.default_rng(2).uniform(-3.0, 3.0, 200_000)
    def digest(values):
        return hashlib.sha256(np.asarray(values, dtype=np.float64).tobytes()).hexdigest()
    ours = [dm.sin_cos_array(x), dm.atan2_array(y, x), dm.exp_array(y * 100.0),
            dm.log_array(np.abs(x)), dm.pow_array(np.abs(x), y), dm.tanh_array(y),
            dm.asin_array(y / 3.0), dm.cbrt_array(x),
            [dm.pow_fast(abs(a), b) for a, b in zip(x[:20000], y[:20000])]]
    libm = [[math.sin(v) for v in x], [math.exp(v) for v in y * 100.0],
            [math.pow(abs(a), b) for a, b in zip(x, y)], [math.atan2(b, a) for a, b in zip(x, y)]]
    print(digest(np.concatenate([np.ravel(v) for v in ours])), digest(libm))
    """
)


def _probe(extra_env: dict) -> tuple[str, str]:
    env = {**os.environ, "PYTHONPATH": str(PACKAGE.parent), **extra_env}
    out = subprocess.run(
        [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True
    )
    ours, libm = out.stdout.split()
    return ours, libm


def test_same_bits_when_glibc_picks_other_variants():
    """detmath's results do not change under the non-FMA libm variants, while libm's do
    (on a CPU with FMA; on one without, glibc picks the same variants in both runs and
    the test reduces to repeatability)."""
    ours, libm = _probe({})
    ours_nofma, libm_nofma = _probe({"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"})
    assert ours == ours_nofma
    cpuinfo = Path("/proc/cpuinfo")
    has_fma = cpuinfo.exists() and "fma" in cpuinfo.read_text().split()
    assert libm != libm_nofma or not has_fma  # the environment did change libm here
