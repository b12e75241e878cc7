"""Figures of the paper's two cases for docs/validation.md ("How close to the paper"): run both
shipped configs (0.1 s records) and print the numbers the paper reports next to the
simulated ones.

    python scripts/paper_cases.py
"""

from __future__ import annotations

import numpy as np
from scipy import signal

from bearing_cli.scenario import load_scenario
from bearing_cli.simulation import simulate
from bearing_cli.surfaces import amplitude_spectrum, envelope_spectrum, peak_near


def main() -> None:
    sc = load_scenario("configs/paper_unbalance_roughness.yaml")
    r = simulate(sc)
    fs = r.sample_rate_hz
    for ch in ("outer_ring.accel_x", "outer_ring.accel_y"):
        x = r.signals[ch]
        f, s = amplitude_spectrum(x, fs)
        f1, a1 = peak_near(f, s, 530, 40)
        band = (f > 8000) & (f < 10000)
        share = np.sum(s[band] ** 2) / np.sum(s**2)
        i = np.argmax(np.where(band, s, 0))
        print(
            f"roughness {ch}: peak {np.abs(x).max():.0f} m/s^2, rms {x.std():.0f}, 1x line"
            f" {a1:.1f} m/s^2 at {f1:.1f} Hz, 8-10 kHz {100 * share:.0f} % of the power,"
            f" largest line there {s[i]:.1f} m/s^2 at {f[i]:.0f} Hz"
        )
    sc = load_scenario("configs/paper_local_defect.yaml")
    r = simulate(sc)
    fc = r.diagnostics.mean_cage_speed_hz
    x = r.signals["outer_ring.accel_y"]
    f, e = envelope_spectrum(x, fs, (4000, 20000))
    f0, a0 = peak_near(f, e, 10 * fc, 30)
    fa, sa = amplitude_spectrum(x, fs)
    fb, ab = peak_near(fa, sa, 10 * fc, 30)
    sos = signal.butter(6, (4000, 20000), btype="bandpass", fs=fs, output="sos")
    env = np.abs(signal.hilbert(signal.sosfiltfilt(sos, x)))
    period = int(round(fs / (10 * fc)))
    mins = [env[k : k + period].min() for k in range(0, env.size - period, period)]
    print(
        f"local defect: cage {fc:.2f} Hz (slip {100 * r.diagnostics.cage_slip:.2f} %),"
        f" Z fc = {10 * fc:.1f} Hz (kinematic 2352.5, paper 2384), envelope line"
        f" {f0:.1f} Hz, spectrum line {ab:.1f} m/s^2 at {fb:.1f} Hz, burst interval"
        f" {1e3 / (10 * fc):.3f} ms, envelope minimum between bursts"
        f" {np.median(mins) / env.mean():.2f} of its mean, peak {np.abs(x).max():.0f} m/s^2"
    )


if __name__ == "__main__":
    main()
