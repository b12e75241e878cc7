"""Elementary functions that give the same bits on every IEEE-754 machine.

Why: glibc's libm picks a CPU-specific variant of ``sin``, ``cos``, ``exp``, ``pow``... at
load time (``__sin_fma`` on a CPU with FMA, another without), and numba may call Intel's
SVML in vectorised loops where it is installed; the variants differ in the last bit on a
fraction of a per cent of the inputs. The model is chaotic (cage-pocket impacts), so one
such bit gives another realisation: the same config and seed would not give the same
record on every worker. Each function here is built only from ``+ - * /`` and ``sqrt``,
which IEEE-754 rounds correctly (hence identically) everywhere, in a fixed order: no libm
call, and no fused multiply-add (numba's default ``fastmath=False`` lets LLVM neither
contract ``a * b + c`` nor reorder). The code depends on that: its exact-error steps
(``_two_sum``, ``_two_prod`` by Veltkamp splitting) are only exact without contraction.

Method (the textbook one: Muller, *Elementary Functions*, 3rd ed., 2016; Cody & Waite,
*Software Manual for the Elementary Functions*, 1980): reduce the argument exactly or in
double-double to a small interval, evaluate a polynomial there, reconstruct, and round
once at the end. The polynomials approximate the remainder after the leading Taylor terms
(Chebyshev fits at 60 digits, coefficients rounded to doubles), derived and checked by
``scripts/detmath_coefficients.py``.

Accuracy, measured against mpmath by ``tests/test_detmath.py`` (the largest error seen on
dense samples, in units in the last place of the exact result):

=================  =============================================  ===========
function           range                                          max error
=================  =============================================  ===========
``sin_cos``        ``|x| <= 2**20 pi/2`` (~1.6e6 rad)             < 1 ulp
``atan2``          all finite ``y, x``, signed zeros, infinities  < 1 ulp
``asin, acos``     ``[-1, 1]``                                    < 1 ulp
``exp``            all doubles (overflow to inf, underflow to 0)  < 1 ulp
``log``            all positive doubles (subnormals included)     < 1 ulp
``tanh``           all doubles                                    < 1 ulp
``cbrt``           all doubles                                    < 1 ulp
``pow(x, y)``      ``x > 0``, ``|y log x| <= 25``                 < 1 ulp
``pow_fast(x, y)`` ``x > 0`` (plain double: a third of the cost)  (3 + |y log x|) ulp
=================  =============================================  ===========

Beyond ``|x| = 2**20 pi/2`` the reduction of ``sin_cos`` loses accuracy gradually (the
result stays deterministic); the model's angles (the cage turns ~75 rad/s) stay below 1e5
for runs of twenty minutes. ``sin_cos`` reduces by a three-part ``pi/2`` (Cody-Waite):
the first two parts have 33 bits, so ``k * part`` is exact for ``|k| < 2**20``. ``pow``'s
error grows beyond its range by about ``|y log x| / 40`` ulp (its logarithm is good to
~2**-59).

Use: every scalar function is ``@njit(inline="always")``, for the compiled kernel (it
inlines, so loops over balls still vectorise), and callable from plain Python on floats.
For arrays (the model build), ``*_array`` are numba ufuncs (``sin_array(a)``: any shape,
broadcasting, float64 out) and ``sin_cos_array(a)`` returns both arrays.
"""

from __future__ import annotations

import numpy as np
from numba import njit, vectorize

from . import jit_cache

# before the @njit(cache=True) below: the cache is keyed on this file
jit_cache.install()

_JIT = {"cache": True, "inline": "always", "error_model": "numpy"}

# pi/2 in three parts (Cody-Waite): 33 + 33 bits, then the rest rounded; pi/2 - sum ~ 1e-37
PIO2_1 = 1.5707963267341256
PIO2_2 = 6.077100506303966e-11
PIO2_3 = 2.0222662487959506e-21
TWO_OVER_PI = 0.6366197723675814
PIO4_HI = 0.7853981633974483  # the double nearest pi/4: 50 bits, so 3 * PIO4_HI is exact
PIO4_LO = 3.061616997868383e-17
TAN_PIO8 = 0.41421356237309503
LN2_HI = 0.6931471805598903  # 42 bits: k * LN2_HI is exact for |k| < 2**11
LN2_LO = 5.497923018708371e-14
INV_LN2 = 1.4426950408889634
SQRT2 = 1.4142135623730951
_ROUND_SHIFT = 6755399441055744.0  # 1.5 * 2**52: (v + it) - it rounds v to an integer
_SPLIT = 134217729.0  # 2**27 + 1, Veltkamp's splitter for doubles
_TINY = 2.2250738585072014e-308  # the smallest normal double
# powers of two as constants (numba compiles ``2.0**-600`` to a call that can raise)
_2_P54, _2_P500, _2_P600 = 2.0**54, 2.0**500, 2.0**600
_2_M60, _2_M500, _2_M600 = 2.0**-60, 2.0**-500, 2.0**-600

# the polynomial coefficients, constant term first (scripts/detmath_coefficients.py)
# sin(r) = r + r^3 S(r^2) on |r| <= pi/4
SIN_COEFFS = (
    -0.16666666666666666,
    0.008333333333333331,
    -0.00019841269841265065,
    2.7557319219339167e-06,
    -2.5052106232447578e-08,
    1.6058531618986147e-10,
    -7.586697117706918e-13,
)
# cos(r) = 1 - r^2/2 + r^4 C(r^2) on |r| <= pi/4
COS_COEFFS = (
    0.041666666666666664,
    -0.0013888888888887398,
    2.480158729876569e-05,
    -2.7557317271729793e-07,
    2.08761462684032e-09,
    -1.1382632425521717e-11,
)
# atan(u) = u + u^3 A(u^2) on |u| <= tan(pi/8)
ATAN_COEFFS = (
    -0.3333333333333333,
    0.19999999999999804,
    -0.14285714285659828,
    0.11111111105155447,
    -0.09090908753500877,
    0.07692296375032143,
    -0.06666424885738255,
    0.05878928997834775,
    -0.05230454270650244,
    0.04551593220626549,
    -0.034570561981427744,
    0.016285756855221028,
)
# exp(r) = 1 + r + r^2 E(r) on |r| <= ln(2)/2
EXP_COEFFS = (
    0.5,
    0.1666666666666667,
    0.04166666666666667,
    0.008333333333326141,
    0.0013888888888883798,
    0.00019841269874800493,
    2.4801587325448033e-05,
    2.7557255425746435e-06,
    2.755727373239142e-07,
    2.510520637395701e-08,
    2.0914657868766653e-09,
)
# log((1+s)/(1-s)) = 2s + s^3 L(s^2) on |s| <= (sqrt2-1)/(sqrt2+1)
LOG_COEFFS = (
    0.6666666666666666,
    0.4000000000000088,
    0.28571428570803614,
    0.22222222391713917,
    0.18181795640132906,
    0.15386239702814658,
    0.13268773138656886,
    0.13086626147840102,
)
# tanh(x) = x + x^3 T(x^2) on |x| <= 1/4
TANH_COEFFS = (
    -0.3333333333333333,
    0.1333333333333302,
    -0.053968253967195144,
    0.021869488400359696,
    -0.008863226966122328,
    0.0035918341340072982,
    -0.0014502234715960424,
    0.0005336803027405916,
)


# ---- exact building blocks -------------------------------------------------------------
@njit(**_JIT)
def _poly(z, coeffs):
    """``coeffs[0] + coeffs[1] z + ...`` by Horner's rule (unrolled by LLVM)."""
    acc = coeffs[len(coeffs) - 1]
    for i in range(len(coeffs) - 2, -1, -1):
        acc = acc * z + coeffs[i]
    return acc


@njit(**_JIT)
def _two_sum(a, b):
    """``(s, e)`` with ``s = fl(a + b)`` and ``s + e = a + b`` exactly (Knuth)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@njit(**_JIT)
def _fast_two_sum(a, b):
    """``_two_sum`` for ``|a| >= |b|`` (Dekker)."""
    s = a + b
    return s, b - (s - a)


@njit(**_JIT)
def _dd_add(a, a_lo, b, b_lo):
    """The double-double sum ``(a + a_lo) + (b + b_lo)``, renormalised."""
    s, e = _two_sum(a, b)
    return _fast_two_sum(s, e + (a_lo + b_lo))


@njit(**_JIT)
def _split(a):
    """``a = hi + lo`` with 26-bit halves (Veltkamp), so their products are exact."""
    t = _SPLIT * a
    hi = t - (t - a)
    return hi, a - hi


@njit(**_JIT)
def _two_prod(a, b):
    """``(p, e)`` with ``p = fl(a b)`` and ``p + e = a b`` exactly (Dekker, no FMA)."""
    p = a * b
    a_hi, a_lo = _split(a)
    b_hi, b_lo = _split(b)
    return p, ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo


@njit(**_JIT)
def _pow2(k):
    """``2.0 ** k`` for an integer ``-1022 <= k <= 1023``, from its bits."""
    return np.int64((k + 1023) << 52).view(np.float64)


@njit(**_JIT)
def _exponent(x):
    """``(e, m)`` with ``x = m 2**e``, ``1 <= m < 2``, for a positive normal ``x``."""
    bits = np.float64(x).view(np.int64)
    e = ((bits >> 52) & 0x7FF) - 1023
    m = np.int64((bits & 0xFFFFFFFFFFFFF) | 0x3FF0000000000000).view(np.float64)
    return e, m


# ---- sine and cosine -------------------------------------------------------------------
@njit(**_JIT)
def _reduce_pio2(x):
    """``(n, r_hi, r_lo)`` with ``x = n pi/2 + r``, ``|r| <= pi/4`` in double-double
    (Cody-Waite with a three-part pi/2; exact to ~1e-31 rad for ``|n| < 2**20``)."""
    k = (x * TWO_OVER_PI + _ROUND_SHIFT) - _ROUND_SHIFT
    w = x - k * PIO2_1  # k * PIO2_1 is exact and within a factor 2 of x: exact
    r1, e1 = _two_sum(w, -(k * PIO2_2))  # k * PIO2_2 exact too
    r2, e2 = _two_sum(r1, -(k * PIO2_3))
    r_hi, r_lo = _fast_two_sum(r2, e1 + e2)
    return np.int64(k), r_hi, r_lo


@njit(**_JIT)
def _sin_kernel(x, y):
    """sin(x + y) for ``|x| <= pi/4``, ``|y| <= ulp(x)``: x + (x^3 S(x^2) + y cos x)."""
    z = x * x
    return x + (z * x * _poly(z, SIN_COEFFS) + y * (1.0 - 0.5 * z))


@njit(**_JIT)
def _cos_kernel(x, y):
    """cos(x + y) for ``|x| <= pi/4``: ``1 - x^2/2`` with the rounding of the subtraction
    recovered, plus ``x^4 C(x^2) - x y`` (an exact x^2 would gain 0.02 ulp for 15 more
    instructions)."""
    z = x * x
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * z * _poly(z, COS_COEFFS) - x * y))


@njit(**_JIT)
def sin_cos(x):
    """``(sin x, cos x)`` to < 1 ulp for ``|x| <= 2**20 pi/2``; branch-free, so a loop
    of them vectorises."""
    n, r, r_lo = _reduce_pio2(x)
    s = _sin_kernel(r, r_lo)
    c = _cos_kernel(r, r_lo)
    swap = (n & 1) != 0
    sin_x = c if swap else s
    cos_x = s if swap else c
    sin_x = -sin_x if (n & 2) != 0 else sin_x
    cos_x = -cos_x if ((n + 1) & 2) != 0 else cos_x
    sin_x = x if abs(x) < 1e-9 else sin_x  # keeps -0.0 and subnormals exact
    return sin_x, cos_x


@njit(**_JIT)
def sin(x):
    """``sin x`` (``sin_cos``'s accuracy and range)."""
    return sin_cos(x)[0]


@njit(**_JIT)
def cos(x):
    """``cos x`` (``sin_cos``'s accuracy and range)."""
    return sin_cos(x)[1]


# ---- inverse tangent family ------------------------------------------------------------
@njit(**_JIT)
def _atan_ratio(a, a_lo, b, b_lo):
    """atan((a + a_lo)/(b + b_lo)) for ``0 <= a <= b``, ``b > 0``, as ``(far, u, tail)``:
    the angle is ``far pi/4 + u + tail``. Above tan(pi/8) it uses
    atan(t) = pi/4 + atan((t - 1)/(t + 1)); the reduced ratio ``u`` is formed in
    double-double (its division's remainder by ``_two_prod``), so only ``u``'s own
    rounding, carried in ``tail``, and the polynomial's reach the result."""
    far = a > TAN_PIO8 * b
    n, n_lo = _two_sum(a, -b)
    d, d_lo = _two_sum(a, b)
    n, n_lo = (n, n_lo + (a_lo - b_lo)) if far else (a, a_lo)
    d, d_lo = (d, d_lo + (a_lo + b_lo)) if far else (b, b_lo)
    u = n / d
    p, p_lo = _two_prod(u, d)
    u_lo = (((n - p) - p_lo) + (n_lo - u * d_lo)) / d
    z = u * u
    return (1.0 if far else 0.0), u, u_lo + u * z * _poly(z, ATAN_COEFFS)


@njit(**_JIT)
def _angle(a, a_lo, b, b_lo, negative_b):
    """The angle of the vector ``(±b, a)`` for ``a, b >= 0`` (``negative_b``: ``-b``),
    in [0, pi], rounded once: ``m pi/4 ± atan(min/max)`` with ``m`` an integer."""
    swap = a > b
    lo_hi, lo_lo = (b, b_lo) if swap else (a, a_lo)
    hi_hi, hi_lo = (a, a_lo) if swap else (b, b_lo)
    far, u, tail = _atan_ratio(lo_hi, lo_lo, hi_hi, hi_lo)
    sign = -1.0 if swap != negative_b else 1.0
    m = (2.0 if swap else (4.0 if negative_b else 0.0)) + sign * far
    hi, lo = _two_sum(m * PIO4_HI, sign * u)
    return hi + (lo + (m * PIO4_LO + sign * tail))


@njit(**_JIT)
def atan2(y, x):
    """The angle of ``(x, y)`` in [-pi, pi] to < 1 ulp, with C99's signed zeros and
    infinities (``atan2(±0, -0) = ±pi``); branch-free, so a loop of them vectorises."""
    ax = abs(x)
    ay = abs(y)
    big = max(ax, ay)
    # scale by a power of two so the exact products cannot overflow or lose bits
    scale = _2_M600 if big > _2_P500 else (_2_P600 if big < _2_M500 else 1.0)
    infinite = big == np.inf
    ax = (1.0 if ax == np.inf else 0.0) if infinite else ax * scale
    ay = (1.0 if ay == np.inf else 0.0) if infinite else ay * scale
    zero = big == 0.0
    ax = 1.0 if zero else ax  # atan2(±0, ±0): the axis the signs name
    angle = _angle(ay, 0.0, ax, 0.0, np.copysign(1.0, x) < 0.0)
    # a ratio below 2**-60 is the angle; formed unscaled, it may be rounded subnormal
    angle = abs(y) / abs(x) if abs(y) < _2_M60 * abs(x) and x > 0.0 else angle
    return np.copysign(angle, y) if x == x and y == y else x + y


@njit(**_JIT)
def _cosine_of_asin(x):
    """``sqrt(1 - x^2)`` for ``|x| <= 1`` in double-double."""
    p, p_lo = _two_prod(x, x)
    w2, w2_lo = _two_sum(1.0, -p)
    w2, w2_lo = _fast_two_sum(w2, w2_lo - p_lo)
    w = np.sqrt(w2)
    q, q_lo = _two_prod(w, w)
    w_lo = (((w2 - q) - q_lo) + w2_lo) / (2.0 * w) if w > 0.0 else 0.0
    return w, w_lo


@njit(**_JIT)
def asin(x):
    """``asin x`` for ``|x| <= 1`` to < 1 ulp: the angle of ``(sqrt(1 - x^2), x)``
    with the root in double-double (NaN outside [-1, 1])."""
    w, w_lo = _cosine_of_asin(x)
    return np.copysign(_angle(abs(x), 0.0, w, w_lo, False), x)


@njit(**_JIT)
def acos(x):
    """``acos x`` for ``|x| <= 1`` to < 1 ulp: the angle of ``(x, sqrt(1 - x^2))``."""
    w, w_lo = _cosine_of_asin(x)
    return _angle(w, w_lo, abs(x), 0.0, x < 0.0)


# ---- exponential and logarithm ---------------------------------------------------------
@njit(**_JIT)
def _exp_parts(x):
    """``(k, hi, lo)`` with ``exp(x) = (hi + lo) 2**k``, ``hi + lo`` in [0.7, 1.42] to
    ~2**-60, for ``|x| < 709.8`` (x = k ln2 + r, r in double-double)."""
    k = (x * INV_LN2 + _ROUND_SHIFT) - _ROUND_SHIFT
    r0 = x - k * LN2_HI  # exact: k * LN2_HI is exact and close to x
    r_tail = k * LN2_LO
    r = r0 - r_tail
    r_lo = (r0 - r) - r_tail
    small = r * r * _poly(r, EXP_COEFFS) + r_lo * (1.0 + r)
    hi, lo = _fast_two_sum(1.0, r)
    hi, lo = _fast_two_sum(hi, lo + small)
    return np.int64(k), hi, lo


@njit(**_JIT)
def _scale(v, k):
    """``v 2**k`` rounded once, for ``v`` near 1 and ``-1080 < k < 1025`` (two exact
    powers of two, so a subnormal result is rounded by the last product only)."""
    half = k >> 1
    return v * _pow2(half) * _pow2(k - half)


@njit(**_JIT)
def exp(x):
    """``e**x`` to < 1 ulp; ``inf`` above 709.78, ``0`` below -745.13, as IEEE rounds."""
    if x > 709.782712893384:
        return np.inf
    if x < -745.1332191019412:
        return 0.0
    if x != x:
        return x
    k, hi, lo = _exp_parts(x)
    return _scale(hi + lo, k)


@njit(**_JIT)
def _log_parts(x):
    """``log x = hi + lo`` (unrounded) for positive finite ``x``: x = 2**e m,
    m in [sqrt(1/2), sqrt(2)), f = m - 1 (exact), s = f/(2 + f) and
    log(1 + f) = f - f^2/2 + s (f^2/2 + s^2 L(s^2)), with ``e ln2 + f`` and ``f^2`` exact."""
    subnormal = x < _TINY
    e, m = _exponent(x * _2_P54 if subnormal else x)
    e = e - 54 if subnormal else e
    if m > SQRT2:
        m *= 0.5
        e += 1
    f = m - 1.0
    d, d_lo = _fast_two_sum(2.0, f)
    s = f / d
    p, p_lo = _two_prod(s, d)
    s_lo = (((f - p) - p_lo) - s * d_lo) / d
    z = s * s
    ff, ff_lo = _two_prod(f, f)
    inner, inner_lo = _two_sum(0.5 * ff, z * _poly(z, LOG_COEFFS))
    inner_lo += 0.5 * ff_lo
    t, t_lo = _two_prod(s, inner)
    t_lo += s * inner_lo + s_lo * inner + e * LN2_LO
    hi, lo = _two_sum(e * LN2_HI, f)
    hi, lo = _dd_add(hi, lo, -0.5 * ff, -0.5 * ff_lo)
    return _dd_add(hi, lo, t, t_lo)


@njit(**_JIT)
def log(x):
    """Natural logarithm to < 1 ulp (``-inf`` at 0, NaN below, subnormals included)."""
    if not x > 0.0 or x == np.inf:
        return -np.inf if x == 0.0 else (x if x == np.inf else np.nan)
    hi, lo = _log_parts(x)
    return hi + lo


@njit(**_JIT)
def pow(x, y):  # noqa: A001 - the mathematical name, as math.pow
    """``x**y`` for ``x > 0`` as exp(y log x) in double-double: < 1 ulp while
    ``|y log x| <= 25`` (NaN for ``x <= 0``). For ``x**0.5``, ``x**1.5``, ``x**(1/3)``
    use ``sqrt``, ``x * sqrt(x)``, ``cbrt``: exact or closer."""
    if not x > 0.0 or y != y:
        return np.nan
    if x == 1.0 or y == 0.0:
        return 1.0
    if x == np.inf:
        return np.inf if y > 0.0 else 0.0
    l_hi, l_lo = _log_parts(x)
    t = y * l_hi
    if t > 709.79:
        return np.inf
    if t < -745.2:
        return 0.0
    t, t_lo = _two_prod(y, l_hi)
    t, t_lo = _fast_two_sum(t, t_lo + y * l_lo)
    if t > 709.782712893384:
        return np.inf
    k, hi, lo = _exp_parts(t)
    return _scale(hi + (lo + hi * t_lo), k)


@njit(**_JIT)
def pow_fast(x, y):
    """``x**y`` for ``x > 0`` in plain double arithmetic, a third of ``pow``'s cost:
    deterministic, relative error <= (3 + |y log x|) 2**-53, ``x`` below the smallest
    normal double taken as it, ``|y log x|`` clipped at 700. For the step-size control."""
    e, m = _exponent(max(x, _TINY))
    e, m = (e + 1, 0.5 * m) if m > SQRT2 else (e, m)
    f = m - 1.0
    s = f / (2.0 + f)
    z = s * s
    hfsq = 0.5 * f * f
    t = y * (e * LN2_HI + (f - (hfsq - (s * (hfsq + z * _poly(z, LOG_COEFFS)) + e * LN2_LO))))
    t = min(700.0, max(-700.0, t))
    k = (t * INV_LN2 + _ROUND_SHIFT) - _ROUND_SHIFT
    r = (t - k * LN2_HI) - k * LN2_LO
    return (1.0 + (r + r * r * _poly(r, EXP_COEFFS))) * _pow2(np.int64(k))


@njit(**_JIT)
def tanh(x):
    """``tanh x`` to < 1 ulp: x + x^3 T(x^2) below 1/4, else (E - 1)/(E + 1) with
    E = exp(2|x|) and the quotient in double-double; ±1 beyond 22."""
    ax = abs(x)
    if ax < 0.25:
        z = x * x
        return x + x * z * _poly(z, TANH_COEFFS)
    if ax > 22.0:
        return np.copysign(1.0, x)
    if x != x:
        return x
    k, hi, lo = _exp_parts(2.0 * ax)
    scale = _pow2(k)
    e, e_lo = hi * scale, lo * scale
    num, num_lo = _two_sum(e, -1.0)
    den, den_lo = _two_sum(e, 1.0)
    q = num / den
    p, p_lo = _two_prod(q, den)
    q_lo = (((num - p) - p_lo) + (num_lo + e_lo) - q * (den_lo + e_lo)) / den
    return np.copysign(q + q_lo, x)


@njit(**_JIT)
def cbrt(x):
    """The real cube root to < 1 ulp (nearly correctly rounded): Newton's iteration from
    a linear seed, then one correction with the residual ``v - y^3`` formed exactly."""
    ax = abs(x)
    if ax == 0.0 or ax == np.inf or x != x:
        return x
    subnormal = ax < _TINY
    e, m = _exponent(ax * _2_P54 if subnormal else ax)
    e = e - 54 if subnormal else e
    q = e // 3
    v = m * _pow2(e - 3 * q)  # in [1, 8), cbrt(v) in [1, 2)
    y = (v + 2.0) / 3.0 if v < 2.0 else 1.0134 + 0.1233 * v  # within 6 %
    for _ in range(4):  # each squares the relative error: 6e-2, 4e-3, 1e-5, 1e-10, 2e-20
        y = (2.0 * y + v / (y * y)) / 3.0
    p, p_lo = _two_prod(y, y)
    c, c_lo = _two_prod(p, y)
    residual = ((v - c) - c_lo) - p_lo * y
    return np.copysign((y + residual / (3.0 * p)) * _pow2(q), x)


# ---- arrays (the model build): numba ufuncs, compiled on first use ---------------------
@vectorize(cache=True)
def sin_array(x):
    return sin(x)


@vectorize(cache=True)
def cos_array(x):
    return cos(x)


@vectorize(cache=True)
def atan2_array(y, x):
    return atan2(y, x)


@vectorize(cache=True)
def asin_array(x):
    return asin(x)


@vectorize(cache=True)
def acos_array(x):
    return acos(x)


@vectorize(cache=True)
def exp_array(x):
    return exp(x)


@vectorize(cache=True)
def log_array(x):
    return log(x)


@vectorize(cache=True)
def tanh_array(x):
    return tanh(x)


@vectorize(cache=True)
def cbrt_array(x):
    return cbrt(x)


@vectorize(cache=True)
def pow_array(x, y):
    return pow(x, y)


@njit(cache=True)
def _sin_cos_flat(a):
    s = np.empty_like(a)
    c = np.empty_like(a)
    for i in range(a.size):
        s[i], c[i] = sin_cos(a[i])
    return s, c


def sin_cos_array(a) -> tuple[np.ndarray, np.ndarray]:
    """``(sin a, cos a)`` elementwise for an array of any shape (``sin_cos``)."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    s, c = _sin_cos_flat(a.reshape(-1))
    return s.reshape(a.shape), c.reshape(a.shape)
