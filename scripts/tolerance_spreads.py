"""The spreads behind the tests' tolerances: each statistic over 5 perturbed starts
(warm-ups 0.7 ms apart: other points of the chaotic attractor) or 5 seeds.

    nice python scripts/tolerance_spreads.py slip|compliance|impacts|paper

* ``slip``: cage slip at 100 and 500 N (test_dynamics::test_cage_speed_comes_from_traction);
* ``compliance``: the Z f_c line across the load at 100 and 500 N
  (test_dynamics::test_varying_compliance_line_at_ball_pass);
* ``impacts``: 4-20 kHz level ratios over defect widths and depths
  (test_faults_dynamic::test_impacts_grow_with_width_and_depth);
* ``paper``: peak, 1x line and 8-10 kHz share of the paper's roughness case over 5 seeds
  (test_faults_dynamic::test_paper_unbalance_roughness_case).

The waviness margins have their own script, ``waviness_margins.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from conftest import line_amplitude, make_scenario  # noqa: E402

from bearing_cli.scenario import load_scenario  # noqa: E402
from bearing_cli.simulation import simulate  # noqa: E402
from bearing_cli.surfaces import amplitude_spectrum, peak_near  # noqa: E402

FS = 100_000.0
STARTS = 5


def slip():
    for load in (100.0, 500.0):
        values = []
        for r in range(STARTS):
            sc = make_scenario(
                operating={"radial_load_n": load}, simulation={"warmup_s": 0.01 + 0.0007 * r}
            )
            values.append(simulate(sc).diagnostics.cage_slip)
        print(
            f"slip {load:.0f} N: " + " ".join(f"{v:.5f}" for v in values),
            f"mean {np.mean(values):.5f} std {np.std(values, ddof=1):.5f}",
        )


def compliance():
    for load in (100.0, 500.0):
        amps = []
        for r in range(STARTS):
            sc = make_scenario(
                operating={"radial_load_n": load},
                simulation={"duration_s": 0.1, "warmup_s": 0.01 + 0.0007 * r},
            )
            res = simulate(sc)
            fc = res.diagnostics.mean_cage_speed_hz
            amps.append(line_amplitude(res.signals["outer_ring.accel_x"], FS, 10 * fc, 30)[0])
        print(f"Z f_c line {load:.0f} N: " + " ".join(f"{a:.4g}" for a in amps), "m/s^2")


def impacts():
    import test_faults_dynamic as T

    def level(faults, r):
        sc = make_scenario(
            operating={"radial_load_n": 200.0},
            faults=faults,
            sensor={"channels": ["outer_ring.accel_y"]},
            simulation={"duration_s": 0.05, "warmup_s": 0.02 + 0.0007 * r},
        )
        return T._impact_level(simulate(sc).signals["outer_ring.accel_y"])

    for r in range(STARTS):
        w = [level([T._defect("outer_race", w)], r) for w in (0.2, 0.5, 1.0)]
        d = [
            level([T._defect("outer_race", 1.0, depth_um=dd, edge_radius_mm=0.0005)], r)
            for dd in (1, 2, 4)
        ]
        print(
            f"start {r}: width ratios {w[1] / w[0]:.3f} {w[2] / w[1]:.3f},"
            f" depth ratios {d[1] / d[0]:.3f} {d[2] / d[1]:.3f}"
        )


def paper():
    base = load_scenario(str(ROOT / "configs/paper_unbalance_roughness.yaml"))
    for seed in range(STARTS):
        sim = base.simulation.model_copy(update={"duration_s": 0.05})
        res = simulate(base.model_copy(update={"seed": seed, "simulation": sim}))
        x = res.signals["outer_ring.accel_y"]
        f, s = amplitude_spectrum(x, FS)
        f1, a1 = peak_near(f, s, 530, 40)
        band = (f > 8000) & (f < 10000)
        print(
            f"seed {seed}: peak {np.abs(x).max():.0f} m/s^2, 1x {a1:.2f} m/s^2 at {f1:.1f} Hz,"
            f" 8-10 kHz share {np.sum(s[band] ** 2) / np.sum(s**2):.3f}"
        )


if __name__ == "__main__":
    {"slip": slip, "compliance": compliance, "impacts": impacts, "paper": paper}[sys.argv[1]]()
