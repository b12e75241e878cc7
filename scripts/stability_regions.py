"""How far explicit Runge-Kutta pairs can step over the balls' contact modes (issue 13).

The balls' radial modes between the races (~42 kHz on the CWRU rig at 300 N, 6.5 %
damped) sit in the explicit part of every method here (``ark436l2sa`` puts only the
balls' damping blocks in its implicit part, docs/integrators.md). For the test equation
``y' = lambda y`` a step multiplies a mode by the stability function

    R(z) = 1 + z b^T (I - z A)^-1 1,   z = lambda h,

so for an undamped mode ``z = i omega h``: ``|R|`` is the amplitude a step keeps (the exact
flow keeps 1) and ``arg(R exp(-i omega h))`` the phase a step gets wrong (rad). This script prints,
for each explicit tableau, how far its stability region reaches along the imaginary axis
and along the ray of a 6.5 %-damped mode, per evaluation, and ``|R|`` and the phase at
given ``omega h``.

What the records allowed (docs/integrators.md, "Tried and not kept", session 16): at
12 kHz ``ark436l2sa``'s mean step of 11.7 us is ``omega h = 3.1`` on the 42 kHz mode, and
its records agree with the reference over 24 starts; ARK4(3)7L[2]SA1 capped at 16 us
(``omega h = 4.2``, inside its stability region, every step accepted by its error
estimate) reads the in-band x acceleration 3-8 % low in every case. So the records need
about two steps per period of the balls' contact modes, whatever the error estimate says.
An explicit ``s``-stage method is stable on the imaginary axis at most to ``s - 1``
(Vichnevetsky 1983, Math. Comput. Simul. 25:244), so ``omega h = 3.1`` takes at least five
evaluations a step: no explicit one-step method can cut the evaluations of the 12 kHz
runs by more than 1/6 at the step the records allow.

Tableaux: ``ark436l2sa`` and ``dopri5`` as the package compiles them; the explicit parts
of ARK4(3)7L[2]SA1 and ARK5(4)8L[2]SA2 from Kennedy & Carpenter (2019), "Higher-order
additive Runge-Kutta schemes for ordinary differential equations", Appl. Numer. Math.
136:183-205 (their rational coefficients). Usage:
``python scripts/stability_regions.py [--omega-h 2,2.5,3.1,3.5,4.2] [--damping 0.065]``.
"""

from __future__ import annotations

import argparse

import numpy as np

from bearing_cli import imex, integrator


def explicit_tableau(rows, b) -> tuple[np.ndarray, np.ndarray]:
    """``(A, b)`` of an explicit method from the rows of ``A`` below the diagonal (row
    ``i`` has ``i`` entries, the first row's none)."""
    s = len(rows) + 1
    a = np.zeros((s, s))
    for i, row in enumerate(rows, start=1):
        a[i, :i] = row
    return a, np.asarray(b, dtype=float)


def dopri5() -> tuple[np.ndarray, np.ndarray]:
    """Dormand-Prince 5(4) as ``bearing_cli.integrator`` steps it (7 stages, the last the
    next step's first: 6 evaluations a step)."""
    m = integrator
    weights = (m.B1, 0.0, m.B3, m.B4, m.B5, m.B6)
    rows = [
        (m.A21,),
        (m.A31, m.A32),
        (m.A41, m.A42, m.A43),
        (m.A51, m.A52, m.A53, m.A54),
        (m.A61, m.A62, m.A63, m.A64, m.A65),
        weights,
    ]
    return explicit_tableau(rows, (*weights, 0.0))


# Kennedy & Carpenter (2019): the explicit parts of ARK4(3)7L[2]SA1 (order 4) and
# ARK5(4)8L[2]SA2 (order 5), their rational coefficients, row by row
ARK437_ROWS = [
    (247 / 1000,),
    (247 / 4000, 2694949928731 / 7487940209513),
    (464650059369 / 8764239774964, 878889893998 / 2444806327765, -952945855348 / 12294611323341),
    (
        476636172619 / 8159180917465,
        -1271469283451 / 7793814740893,
        -859560642026 / 4356155882851,
        1723805262919 / 4571918432560,
    ),
    (
        6338158500785 / 11769362343261,
        -4970555480458 / 10924838743837,
        3326578051521 / 2647936831840,
        -880713585975 / 1841400956686,
        -1428733748635 / 8843423958496,
    ),
    (
        760814592956 / 3276306540349,
        760814592956 / 3276306540349,
        -47223648122716 / 6934462133451,
        71187472546993 / 9669769126921,
        -13330509492149 / 9695768672337,
        11565764226357 / 8513123442827,
    ),
]
ARK437_B = (
    0.0,
    0.0,
    9164257142617 / 17756377923965,
    -10812980402763 / 74029279521829,
    1335994250573 / 5691609445217,
    2273837961795 / 8368240463276,
    247 / 2000,
)
ARK548_ROWS = [
    (4 / 9,),
    (1 / 9, 1183333538310 / 1827251437969),
    (895379019517 / 9750411845327, 477606656805 / 13473228687314, -112564739183 / 9373365219272),
    (
        -4458043123994 / 13015289567637,
        -2500665203865 / 9342069639922,
        983347055801 / 8893519644487,
        2185051477207 / 2551468980502,
    ),
    (
        -167316361917 / 17121522574472,
        1605541814917 / 7619724128744,
        991021770328 / 13052792161721,
        2342280609577 / 11279663441611,
        3012424348531 / 12792462456678,
    ),
    (
        6680998715867 / 14310383562358,
        5029118570809 / 3897454228471,
        2415062538259 / 6382199904604,
        -3924368632305 / 6964820224454,
        -4331110370267 / 15021686902756,
        -3944303808049 / 11994238218192,
    ),
    (
        2193717860234 / 3570523412979,
        2193717860234 / 3570523412979,
        5952760925747 / 18750164281544,
        -4412967128996 / 6196664114337,
        4151782504231 / 36106512998704,
        572599549169 / 6265429158920,
        -457874356192 / 11306498036315,
    ),
]
ARK548_B = (
    0.0,
    0.0,
    3517720773327 / 20256071687669,
    4569610470461 / 17934693873752,
    2819471173109 / 11655438449929,
    3296210113763 / 10722700128969,
    -1142099968913 / 5710983926999,
    2 / 9,
)


# name: (A, b, right-hand-side evaluations per accepted step)
TABLEAUX = {
    "ark436l2sa": (imex.A_E, imex.B, 6),
    "dopri5": (*dopri5(), 6),
    "ARK4(3)7L[2]SA1": (*explicit_tableau(ARK437_ROWS, ARK437_B), 7),
    "ARK5(4)8L[2]SA2": (*explicit_tableau(ARK548_ROWS, ARK548_B), 8),
}


def stability_function(a: np.ndarray, b: np.ndarray, z: complex) -> complex:
    """``R(z) = 1 + z b^T (I - z A)^-1 1`` of the tableau ``(a, b)``."""
    s = b.shape[0]
    return 1.0 + z * (b @ np.linalg.solve(np.eye(s) - z * a, np.ones(s)))


def reach(a: np.ndarray, b: np.ndarray, damping: float, step: float = 1e-3) -> float:
    """The largest ``omega h`` up to which ``|R| <= 1`` along the ray of a mode with
    ``damping`` (fraction of critical) from the origin, to ``step``."""
    direction = complex(-damping, np.sqrt(1.0 - damping**2))
    x = step
    while x < 20.0 and abs(stability_function(a, b, x * direction)) <= 1.0 + 1e-12:
        x += step
    return x - step


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--omega-h", default="2,2.5,3.1,3.5,4.2", help="comma-separated")
    ap.add_argument("--damping", type=float, default=0.065, help="of the damped ray")
    args = ap.parse_args()
    points = [float(v) for v in args.omega_h.split(",")]
    print(
        f"{'tableau':18s} {'evals':>5s} {'imag. axis':>10s} {'per eval':>8s}"
        f" {f'{args.damping:g} damped':>12s} {'per eval':>8s}"
    )
    for name, (a, b, evals) in TABLEAUX.items():
        imag, damped = reach(a, b, 0.0), reach(a, b, args.damping)
        print(
            f"{name:18s} {evals:5d} {imag:10.3f} {imag / evals:8.3f} {damped:12.3f}"
            f" {damped / evals:8.3f}"
        )
    print("per step at omega h: the amplitude kept |R(i omega h)| and the phase error (rad)")
    for name, (a, b, _) in TABLEAUX.items():
        cells = []
        for wh in points:
            r = stability_function(a, b, 1j * wh)
            cells.append(f"{wh:g}: {abs(r):.3f} {np.angle(r * np.exp(-1j * wh)):+.3f}")
        print(f"  {name:18s} " + "   ".join(cells))


if __name__ == "__main__":
    main()
