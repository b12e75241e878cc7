"""How much of a recorded acceleration is aliased (scripts/aliasing.py).

The channels are taken from the integrator's dense output at ``oversampling x
sample_rate`` and only then low-passed and decimated (``simulation.decimate_record``). A
*sampled* acceleration (force over mass at each instant, ``simulation.acceleration:
sampled``) folds whatever the motion holds above half that rate into the record: on a
ball bearing the balls' contact modes (tens of kHz under load) and the broadband content
of impacts. An *averaged* one (``averaged``: the fourth-order second difference of the
recorded displacement, ``simulation.averaged_acceleration``) weighs every instant of the
motion and nulls what sits at multiples of the sampling rate.

This script measures both on the trajectory itself. Each run is integrated once, with
the channels' displacement and acceleration recorded at ``sample_rate x --reference``
(default 32); from those samples it makes the record that ``simulate`` would make at each
``--q`` (the same instants, every ``reference / q``-th sample), sampled and averaged,
and compares each with the averaged record at the reference rate: level difference in
bands (Welch PSD), of the shaft-rate line, and the kurtosis. Noise is off (the dynamics
only); ``sensor.*`` channels go through the sensor path at each record's rate.

    python scripts/aliasing.py CONFIG.yaml [...] [--runs 4] [--q 4,8,16] [--reference 32]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
from scipy import signal, stats

from bearing_cli.channels import DERIVATIVE, STATE, observable
from bearing_cli.sensor_path import NoiseFloorSpec, sensor_signal
from bearing_cli.simulation import (
    STENCIL_HALF_WIDTH,
    averaged_acceleration,
    build_model,
    decimate_record,
    integrate_model,
    recording_pad,
)
from bearing_cli.sweep import load_plan

BANDS_HZ = ((5, 200), (200, 1000), (1000, 3000), (3000, 5000))


def reference_record(scenario, q_ref: int):
    """Each acceleration channel's displacement and acceleration at ``sample_rate x q_ref``,
    with room for every tested rate's pads and stencil (one integration)."""
    model = build_model(scenario)
    fs = scenario.sensor.sample_rate_hz
    fs_int = fs * q_ref
    margin = recording_pad(2) * q_ref + STENCIL_HALF_WIDTH * q_ref  # covers every q >= 2
    n_out = int(round(scenario.simulation.duration_s * fs))
    n = n_out * q_ref + 2 * margin
    record_t0 = scenario.simulation.warmup_s - margin / fs_int
    names, kinds, indices = [], [], []
    for name in scenario.sensor.channels:
        kind, index, _ = observable(name, model.layout)
        if kind != DERIVATIVE:
            continue
        names.append(name)
        kinds += [STATE, DERIVATIVE]
        indices += [index - model.layout.n_dof, index]
    raw = integrate_model(
        model,
        record_t0 + (n - 1) / fs_int,
        record_t0,
        1.0 / fs_int,
        n,
        np.array(kinds),
        np.array(indices),
        t0=min(0.0, record_t0),
    )
    return names, raw.values, margin, n_out


def record_at(values, m, q_ref, margin, q, n_out, scenario, name, averaged):
    """The record oversampling ``q`` gives (sampled or averaged), from the reference-rate
    samples of channel ``m``."""
    step = q_ref // q
    pad = recording_pad(q) + (STENCIL_HALF_WIDTH if averaged else 0)
    first = margin - pad * step
    take = np.arange(first, first + (n_out * q + 2 * pad) * step, step)
    fs_int = scenario.sensor.sample_rate_hz * q
    if averaged:
        x = averaged_acceleration(values[take, 2 * m], 1.0 / fs_int)
    else:
        x = values[take, 2 * m + 1]
    if name.startswith("sensor."):
        quiet = np.random.default_rng(0)  # the floor is off: nothing is drawn
        x = sensor_signal(x, fs_int, scenario.sensor.path, NoiseFloorSpec(), quiet)
    return decimate_record(x, q, n_out)


def band_db(a: np.ndarray, b: np.ndarray, fs: float) -> list[float]:
    """Level of ``a`` over ``b`` in each band (Welch PSD), dB."""
    f, pa = signal.welch(a, fs, nperseg=2048)
    _, pb = signal.welch(b, fs, nperseg=2048)
    return [
        10 * math.log10(pa[(f >= lo) & (f < hi)].sum() / pb[(f >= lo) & (f < hi)].sum())
        for lo, hi in BANDS_HZ
    ]


def line_db(x: np.ndarray, fs: float, f0: float) -> float:
    """Least-squares amplitude of the sine at ``f0`` over the record, dB re 1 m/s^2."""
    t = np.arange(x.size) / fs
    basis = np.stack([np.sin(2 * np.pi * f0 * t), np.cos(2 * np.pi * f0 * t), np.ones_like(t)], 1)
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    return 20 * math.log10(math.hypot(coef[0], coef[1]) + 1e-300)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("configs", nargs="+", type=Path, help="sweep or scenario files")
    ap.add_argument("--runs", type=int, default=4, help="runs taken from each file")
    ap.add_argument("--q", default="4,8,16", help="oversamplings under test")
    ap.add_argument("--reference", type=int, default=32, help="reference oversampling")
    args = ap.parse_args()
    qs = [int(v) for v in args.q.split(",")]
    if any(args.reference % q for q in qs):
        raise SystemExit("--reference must be a multiple of every --q")
    print(
        f"against the averaged record at oversampling {args.reference}, same trajectory:"
        f" bands {', '.join(f'{lo}-{hi} Hz' for lo, hi in BANDS_HZ)}, the 1x line (dB),"
        " kurtosis"
    )
    for path in args.configs:
        for run in load_plan(path).runs[: args.runs]:
            sc = run.scenario()
            started = time.perf_counter()
            names, values, margin, n_out = reference_record(sc, args.reference)
            fs, shaft = sc.sensor.sample_rate_hz, sc.operating.shaft_speed_hz
            for m, name in enumerate(names):
                ref = record_at(
                    values, m, args.reference, margin, args.reference, n_out, sc, name, True
                )
                ref_1x = line_db(ref, fs, shaft)
                for averaged in (False, True):
                    for q in qs:
                        y = record_at(
                            values, m, args.reference, margin, q, n_out, sc, name, averaged
                        )
                        print(
                            f"{path.stem} {run.run_id[:8]} {fs / 1e3:g} kHz {name}"
                            f" {'averaged' if averaged else 'sampled '} q {q:2d}: "
                            + " ".join(f"{v:+6.2f}" for v in band_db(y, ref, fs))
                            + f"  1x {line_db(y, fs, shaft) - ref_1x:+6.1f} (ref {ref_1x:.1f})"
                            + f"  kurtosis {stats.kurtosis(y, fisher=False):.2f}"
                            f" / {stats.kurtosis(ref, fisher=False):.2f}",
                            flush=True,
                        )
            print(f"  ({time.perf_counter() - started:.1f} s)", flush=True)


if __name__ == "__main__":
    main()
