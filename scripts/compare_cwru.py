"""Each real CWRU record beside its simulated counterpart (scripts/compare_cwru.py).

For every CWRU .mat file in ``--data`` (the 12 kHz drive-end fault records and the
48 kHz healthy baseline, decimated to 12 kHz as ``bearing evaluate`` does) the calibrated
rig (``configs/sim2real/cwru_rig.yaml``) is simulated with the record's fault (kind,
size, outer-race defect at 6:00 in the load zone) and measured speed, and both are
compared: RMS, kurtosis, the spectrum (Welch), the envelope spectrum of the 2-5 kHz band
with its fault lines (BPFO, BPFI, 2 BSF, FTF; the line SNR over the local floor of the
envelope spectrum, ``bearing_cli.features.envelope``). One PNG per record in ``--out`` and
a summary table (``summary.md`` there, and on stdout).

This is a comparison only: nothing here feeds back into calibration, training or the
sweep design. Usage:
    python scripts/compare_cwru.py --data CWRU_FOLDER --out compare/ [--duration-s 2]
"""

from __future__ import annotations

import argparse
import copy
import json
import time
from pathlib import Path

import numpy as np
import yaml
from scipy import signal

from bearing_cli.calibrate import kurtosis
from bearing_cli.features.envelope import envelope_features
from bearing_cli.geometry import kinematic_frequencies, lookup_bearing
from bearing_cli.learn.windows import resample
from bearing_cli.realdata import CwruError, read_cwru
from bearing_cli.scenario import scenario_from_dict
from bearing_cli.simulation import simulate

ROOT = Path(__file__).resolve().parents[1]
RIG = ROOT / "configs" / "sim2real" / "cwru_rig.yaml"
BAND_HZ = (2000.0, 5000.0)  # the demodulation band (the rig's casing resonances)
RATE_HZ = 12_000.0
SURFACE = {"inner": "inner_race", "outer": "outer_race", "rolling_element": "ball"}
LINE = {"inner": "bpfi", "outer": "bpfo", "rolling_element": "bsf2", "normal": None}


def fault_lines(shaft_hz: float) -> dict[str, float]:
    kin = kinematic_frequencies(lookup_bearing("6205-2RS"), shaft_hz)
    return {"bpfo": kin.bpfo, "bpfi": kin.bpfi, "bsf2": 2 * kin.bsf, "ftf": kin.ftf}


def simulated_counterpart(rig: dict, rec, duration_s: float) -> np.ndarray:
    """The calibrated rig with the record's fault and speed (seeded by the record id)."""
    sc = copy.deepcopy(rig)
    sc["operating"]["shaft_speed_hz"] = rec.speed_rpm / 60.0
    sc["sensor"]["sample_rate_hz"] = RATE_HZ
    sc["simulation"]["duration_s"] = duration_s
    sc["seed"] = int(rec.recording_id.split("_")[1])
    kind = rec.fault_type
    if kind in SURFACE:
        fault = {
            "kind": "local_defect",
            "surface": SURFACE[kind],
            "position_deg": 270.0,  # 6:00, centred in the load zone (load points down)
            "width_mm": rec.label["fault_size_mm"],
        }
        if kind == "rolling_element":
            fault.update(ball_index=0, position_deg=0.0)
        sc["faults"] = [fault]
    result = simulate(scenario_from_dict(sc, "compare_cwru"))
    return result.signals[sc["sensor"]["channels"][0]]


def measures(x: np.ndarray, shaft_hz: float) -> dict:
    lines = fault_lines(shaft_hz)
    env = envelope_features(x, RATE_HZ, lines, band_hz=BAND_HZ, harmonics=1)
    out = {"rms": float(np.std(x)), "kurtosis": kurtosis(x)}
    for name in lines:
        out[f"snr_{name}"] = env[f"env_{name}_h1_snr_db"]
    return out


def _envelope(x):
    from bearing_cli.features.envelope import complex_envelope, envelope_spectrum

    c, fs_env = complex_envelope(x, RATE_HZ, BAND_HZ, min_rate_hz=1200.0)
    return envelope_spectrum(np.abs(c), fs_env)


def plot(path: Path, title: str, real, sim, shaft_hz: float, label: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(3, 1, figsize=(11, 10))
    t = np.arange(int(0.1 * RATE_HZ)) / RATE_HZ
    ax[0].plot(t, real[: t.size], lw=0.6, label="real")
    ax[0].plot(t, sim[: t.size], lw=0.6, label="simulated", alpha=0.8)
    ax[0].set(xlabel="time (s)", ylabel="m/s^2", title=title)
    for x, name in ((real, "real"), (sim, "simulated")):
        f, p = signal.welch(x, RATE_HZ, nperseg=2048)
        ax[1].semilogy(f, p, lw=0.7, label=name)
        fe, ae = _envelope(x)
        ax[2].plot(fe, ae, lw=0.7, label=name)
    ax[1].axvspan(*BAND_HZ, color="0.9", zorder=-1)
    ax[1].set(xlabel="frequency (Hz)", ylabel="PSD (m/s^2)^2/Hz", xlim=(0, RATE_HZ / 2))
    lines = fault_lines(shaft_hz)
    for name, f in lines.items():
        style = "-" if name == LINE.get(label) else ":"
        ax[2].axvline(f, color="k", ls=style, lw=0.6)
        ax[2].text(f, 0.95, name, transform=ax[2].get_xaxis_transform(), fontsize=8)
    ax[2].set(xlabel="frequency (Hz)", ylabel="envelope amplitude (m/s^2)", xlim=(0, 600),
              title="envelope spectrum, 2-5 kHz band")  # fmt: skip
    for a in ax:
        a.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path, required=True, help="folder of CWRU .mat files")
    parser.add_argument("--out", type=Path, required=True, help="folder for PNGs and summary")
    parser.add_argument("--duration-s", type=float, default=2.0, help="seconds compared")
    parser.add_argument("--pins", type=Path, default=None, help="extra pins for excerpts")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rig = yaml.safe_load(RIG.read_text())
    pins = json.loads(args.pins.read_text()) if args.pins else None
    rows = []
    for path in sorted(args.data.glob("*.mat")):
        try:
            rec = read_cwru(path, pins)
        except CwruError as exc:
            print(f"skipped: {exc}")
            continue
        started = time.perf_counter()
        real = resample(rec.signals["drive_end.accel"], rec.fs, RATE_HZ)
        real = real[: int(args.duration_s * RATE_HZ)]
        sim = simulated_counterpart(rig, rec, args.duration_s)
        shaft = rec.speed_rpm / 60.0
        row = {"record": rec.extra["source_file"], "label": rec.fault_type,
               "size_mm": rec.label["fault_size_mm"], "load_hp": rec.load,
               "real": measures(real, shaft), "sim": measures(sim, shaft)}  # fmt: skip
        rows.append(row)
        title = (
            f"{rec.extra['source_name']}: {rec.fault_type} {row['size_mm']:g} mm, {rec.load:g} hp"
        )
        plot(args.out / f"{path.stem}.png", title, real, sim, shaft, rec.fault_type)
        print(f"{path.name}: {time.perf_counter() - started:.1f} s", flush=True)
    table = summary_table(rows)
    (args.out / "summary.md").write_text(table + "\n")
    (args.out / "summary.json").write_text(json.dumps(rows, indent=1))
    print(table)


def summary_table(rows: list[dict]) -> str:
    head = (
        "| record | label | mm | hp | RMS real / sim (m/s^2) | kurtosis real / sim |"
        " own line SNR real / sim (dB) | BPFO real / sim | BPFI real / sim |"
        " 2BSF real / sim |"
    )
    lines = [head, "|" + "---|" * 10]
    for r in rows:
        a, b = r["real"], r["sim"]
        own = LINE[r["label"]]
        own_txt = f"{a['snr_' + own]:.1f} / {b['snr_' + own]:.1f}" if own else "-"
        lines.append(
            f"| {r['record']} | {r['label']} | {r['size_mm']:g} | {r['load_hp']:g} |"
            f" {a['rms']:.3f} / {b['rms']:.3f} | {a['kurtosis']:.2f} / {b['kurtosis']:.2f} |"
            f" {own_txt} | {a['snr_bpfo']:.1f} / {b['snr_bpfo']:.1f} |"
            f" {a['snr_bpfi']:.1f} / {b['snr_bpfi']:.1f} |"
            f" {a['snr_bsf2']:.1f} / {b['snr_bsf2']:.1f} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
