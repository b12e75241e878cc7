"""The polynomial coefficients of ``bearing_cli/detmath.py``, derived with mpmath.

Each polynomial approximates a smooth remainder function on its reduced interval (the
function's leading Taylor terms removed, so the fit works on a function of order 1):
a Chebyshev fit (``mpmath.chebyfit``: the near-minimax interpolant at Chebyshev nodes,
in 60 digits), its coefficients rounded to doubles. The degree is the smallest at which
the error of the rounded polynomial, measured in units of 2**-53 of the final result, is
below ~0.06 (the floor set by rounding the coefficients themselves).

    python scripts/detmath_coefficients.py          # prints the coefficient tuples
    python scripts/detmath_coefficients.py --check  # and their error on a dense grid

``tests/test_detmath.py`` checks that the module's tuples are these.
"""

from __future__ import annotations

import functools
import sys

import mpmath as mp

mp.mp.dps = 60


def _remainders():
    """name -> (function of the reduced variable, interval, number of coefficients, the
    error weight that turns an error of the polynomial into units of 2**-53 of the result).
    """
    sqrt = mp.sqrt
    pio4_sq = (mp.pi / 4) ** 2
    tan_pio8_sq = mp.tan(mp.pi / 8) ** 2
    half_ln2 = mp.log(2) / 2
    s_max_sq = ((sqrt(2) - 1) / (sqrt(2) + 1)) ** 2
    ulp = mp.mpf(2) ** 53
    return {
        # sin(r) = r + r^3 S(r^2), |r| <= pi/4
        "SIN": (
            lambda z: (mp.sin(sqrt(z)) / sqrt(z) - 1) / z,
            (0, pio4_sq),
            7,
            lambda z: z * sqrt(z) / mp.sin(sqrt(z)) * ulp,
        ),
        # cos(r) = 1 - r^2/2 + r^4 C(r^2), |r| <= pi/4
        "COS": (
            lambda z: (mp.cos(sqrt(z)) - 1 + z / 2) / z**2,
            (0, pio4_sq),
            6,
            lambda z: z**2 / mp.cos(sqrt(z)) * ulp,
        ),
        # atan(u) = u + u^3 A(u^2), |u| <= tan(pi/8)
        "ATAN": (
            lambda z: (mp.atan(sqrt(z)) / sqrt(z) - 1) / z,
            (0, tan_pio8_sq),
            12,
            lambda z: z * ulp,
        ),
        # exp(r) = 1 + r + r^2 E(r), |r| <= ln(2)/2
        "EXP": (
            lambda r: mp.mpf(1) / 2 if r == 0 else (mp.exp(r) - 1 - r) / r**2,
            (-half_ln2, half_ln2),
            11,
            lambda r: r**2 / mp.exp(r) * ulp,
        ),
        # log((1+s)/(1-s)) = 2s + s^3 L(s^2), |s| <= (sqrt2-1)/(sqrt2+1)
        "LOG": (
            lambda z: (mp.log((1 + sqrt(z)) / (1 - sqrt(z))) - 2 * sqrt(z)) / (sqrt(z) * z),
            (0, s_max_sq),
            8,
            lambda z: z / 2 * ulp,
        ),
        # tanh(x) = x + x^3 T(x^2), |x| <= 1/4
        "TANH": (
            lambda z: (mp.tanh(sqrt(z)) / sqrt(z) - 1) / z,
            (0, mp.mpf(1) / 16),
            8,
            lambda z: z * ulp,
        ),
    }


def _near(function, z, interval):
    """``function`` at ``z``, at a point 1e-20 of the interval inside for a removable 0."""
    return function(z if z != 0 else interval[1] * mp.mpf(10) ** -20)


def coefficients() -> dict[str, tuple[float, ...]]:
    """name -> the coefficients as doubles, constant term first (Horner from the end)."""
    out = {}
    for name, (function, interval, count, _) in _remainders().items():
        fit = functools.partial(_near, function, interval=interval)
        try:  # mpmath >= 1.4 orders the coefficients as asked
            fitted = mp.chebyfit(fit, interval, count, asc=True)
        except TypeError:
            fitted = mp.chebyfit(fit, interval, count)[::-1]
        out[name] = tuple(float(c) for c in fitted)
    return out


def worst_error(name: str, coeffs: tuple[float, ...], points: int = 2000) -> float:
    """Max over a grid of the rounded polynomial's error, in units of 2**-53 of the result."""
    function, (a, b), _, weight = _remainders()[name]
    worst = mp.mpf(0)
    for i in range(points + 1):
        z = _near(lambda t: t, a + (b - a) * mp.mpf(i) / points, (a, b))
        value = mp.mpf(0)
        for c in reversed(coeffs):
            value = value * z + mp.mpf(c)
        worst = max(worst, abs(value - function(z)) * weight(z))
    return float(worst)


def main(argv: list[str]) -> int:
    for name, coeffs in coefficients().items():
        print(f"{name}_COEFFS = (")
        for c in coeffs:
            print(f"    {c!r},")
        print(")")
        if "--check" in argv:
            print(f"# {name}: worst error {worst_error(name, coeffs):.3f} x 2**-53 of the result")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
