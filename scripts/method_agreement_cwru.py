"""A method against the dopri5 reference on the CWRU rig, in statistics over independent starts.

Issue 13 for the cases where ``ark436l2sa`` is the faster method: the runs of
configs/cwru_6205_1797rpm.yaml's sweep (healthy and the 0.007 in outer-race, inner-race and
ball defects, at 12 kHz and 48 kHz) and the calibrated rig with its housing
(``scripts/bench_methods.py``'s cases, noise off). Each start is an independent piece of
the attractor (``tests/starts.py``: the cage and every ball turned by independent random
angles of 1e-6 rad); the reference is dopri5 at rtol 1e-6, the method runs at the config's
rtol (1e-5 on the CWRU rig) unless ``--rtol`` is given. Both see the same starts. Per case
it prints, as mean +- standard error over the starts, and the method's difference from the
reference with its standard error:

- the in-band RMS of each channel (below 0.84 x Nyquist);
- the RMS of each channel between 10 and 500 Hz (Welch, 8 Hz bins), in dB re 1 m/s^2: the
  shaft-rate region, where the records' content is 40-80 dB below the in-band level;
- the 1x (shaft) line of each channel's amplitude spectrum, in dB (session 6 found it no
  statistic at 12 kHz, 1-3 dB between starts; printed, not judged);
- for a local defect, the envelope spectrum's fault lines of the y channel, frequency and
  level, in the band 1-5 kHz (and 5-20 kHz at 48 kHz), each predicted from the simulated
  cage speed ``fc`` and the shaft rate ``fr`` (Randall & Antoni 2011, MSSP 25:485): outer
  race ``BPFO = Z fc`` and 2 BPFO; inner race ``BPFI = Z (fr - fc)``, 2 BPFI and the shaft
  sidebands BPFI +- fr; ball ``BSF = fc r_o / r_b`` (spin relative to the cage, rolling on
  the fixed outer race), 2 BSF, the cage sidebands 2 BSF +- fc and the cage line fc. Each
  line also gets its height over the local floor (the median envelope within +-50 Hz), the
  smallest over the reference's starts.

The verdict per row (criterion stated in docs/integrators.md before the measurement):
``agrees`` if the difference is within 3 standard errors and, for a line, within 1 % in
frequency and 0.5 dB in level; ``not a line`` if the line stands less than 12 dB over the
floor in some reference start (the peak found may be the floor: not a statistic);
``DIFFERS`` otherwise. The in-band and low-band RMS are judged on the 3 standard errors
alone (a 0.5 s record's in-band RMS scatters by 3-7 % between starts, the issue's 1 % would
need ~100 starts; the low band was added after the 1x line at 48 kHz, docs/integrators.md).
Each method's mean accepted and rejected steps and RHS evaluations per start (deterministic)
and the wall time of all its starts (noisy) follow.

    nice python scripts/method_agreement_cwru.py [--method ark436l2sa] [--starts 6] \\
        [--duration 0.5] [--cases 12k,12k_defect,12k_inner,12k_ball,48k,12k_rig] [--family 0] \\
        [--max-step 5e-6] [--rate 24000] [--families 0,1]

``--families 0,1`` runs each seed family in turn (each printed as above) and then compares
all their starts together, the families being more independent starts of the same
attractor. A bias that stays below 3 standard errors in each family can exceed it in
the pooled starts (session 15: rtol 3e-4 at 12 kHz read the outer-race defect's in-band x
acceleration -4.4 +- 1.2 % and -3.3 +- 1.6 % low in families 0 and 1, and -3.9 +- 1.0 %
over their 24 starts), so the pooled lines are the verdict docs/integrators.md takes.

``--rate HZ`` runs the CWRU config's sweep cases at that sensor rate instead (the runs of
another rate, for the default's threshold: docs/integrators.md, "The default: by the
recorded band"); the calibrated rig and the paper cases keep theirs.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

import numpy as np
from scipy import signal

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

from bench_methods import CASES, Case, case_faults, in_band_rms, scenario  # noqa: E402
from starts import independent_start  # noqa: E402

from bearing_cli.simulation import build_model, simulate_model  # noqa: E402
from bearing_cli.surfaces import amplitude_spectrum, envelope_spectrum, peak_near  # noqa: E402

REFERENCE_RTOL = 1e-6
LOW_BAND_HZ = (1e3, 5e3)  # envelope bands
HIGH_BAND_HZ = (5e3, 20e3)  # only where the sensor keeps it (48 kHz)
SHAFT_REGION_HZ = (10.0, 500.0)
FLOOR_HALF_WIDTH_HZ = 50.0
MIN_LINE_OVER_FLOOR_DB = 12.0
LINE_FREQUENCY_TOL = 0.01  # relative (the 1 %)
LINE_LEVEL_TOL_DB = 0.5
N_SE = 3.0


def band_rms(x: np.ndarray, fs: float, band_hz: tuple[float, float]) -> float:
    """RMS of ``x`` in ``band_hz`` (Welch PSD, Hann segments of 1/8 s: 8 Hz bins)."""
    f, p = signal.welch(x, fs, nperseg=min(int(fs / 8), len(x)))
    sel = (f >= band_hz[0]) & (f <= band_hz[1])
    return float(np.sqrt(p[sel].sum() * (f[1] - f[0])))


def fault_lines(surface: str, geometry, shaft_hz: float, cage_hz: float) -> dict[str, float]:
    """The envelope lines a local defect on ``surface`` makes, name -> frequency (Hz)."""
    z = geometry.n_balls
    if surface == "outer_race":
        return {"BPFO": z * cage_hz, "2xBPFO": 2 * z * cage_hz}
    if surface == "inner_race":
        bpfi = z * (shaft_hz - cage_hz)
        return {
            "BPFI": bpfi,
            "2xBPFI": 2 * bpfi,
            "BPFI-fr": bpfi - shaft_hz,
            "BPFI+fr": bpfi + shaft_hz,
        }
    if surface == "ball":
        bsf = cage_hz * geometry.outer_race_radius_m / geometry.ball_radius_m
        return {
            "fc": cage_hz,
            "BSF": bsf,
            "2xBSF": 2 * bsf,
            "2xBSF-fc": 2 * bsf - cage_hz,
            "2xBSF+fc": 2 * bsf + cage_hz,
        }
    raise ValueError(f"no fault lines for a defect on {surface!r}")


def statistics(result, geometry, surface: str | None) -> dict[str, float]:
    """The statistics of one record (see the module docstring); keys end in their unit, and
    the line heights over the floor in ``(dB over floor)``."""
    fs = result.sample_rate_hz
    shaft = result.parameters["shaft_speed_hz"]
    out = {}
    for name, x in result.signals.items():
        out[f"in-band RMS {name} (m/s^2)"] = in_band_rms(x, fs)
        out[f"10-500 Hz RMS {name} (dB)"] = 20 * np.log10(band_rms(x, fs, SHAFT_REGION_HZ))
        f, spec = amplitude_spectrum(x, fs)
        out[f"1x line {name} (dB)"] = 20 * np.log10(peak_near(f, spec, shaft, 3 * f[1])[1])
    if surface is None:
        return out
    y = next(v for k, v in result.signals.items() if k.endswith("accel_y"))
    lines = fault_lines(surface, geometry, shaft, result.diagnostics.mean_cage_speed_hz)
    bands = [LOW_BAND_HZ] + ([HIGH_BAND_HZ] if HIGH_BAND_HZ[1] < 0.84 * fs / 2 else [])
    for band in bands:
        f, env = envelope_spectrum(y, fs, band)
        tag = f"envelope {band[0] / 1e3:g}-{band[1] / 1e3:g} kHz"
        for line, f0 in lines.items():
            f_line, a_line = peak_near(f, env, f0, 3 * f[1])
            floor = np.median(env[np.abs(f - f0) <= FLOOR_HALF_WIDTH_HZ])
            out[f"{tag} {line} frequency (Hz)"] = f_line
            out[f"{tag} {line} level (dB)"] = 20 * np.log10(a_line)
            out[f"{tag} {line} (dB over floor)"] = 20 * np.log10(a_line / floor)
    return out


def defect_surface(key: str) -> str | None:
    """The surface of the case's local defect, None if healthy."""
    faults = [f for f in case_faults(key) if f["kind"] == "local_defect"]
    return faults[0]["surface"] if faults else None


def over_starts(key, method, rtol, duration, starts, family, max_step=None):
    """Each statistic over ``starts`` independent starts of ``family`` (arrays), and the
    run counts: mean accepted / rejected steps and RHS evaluations, summed wall time;
    ``max_step``: the method's largest step (s), else the config's."""
    sc = scenario(key, method, duration, rtol, max_step)
    surface = defect_surface(key)
    rows, counts, wall = [], [], 0.0
    for k in range(starts):
        model = independent_start(build_model(sc), (family, k))
        t0 = time.perf_counter()
        r = simulate_model(model)
        wall += time.perf_counter() - t0
        rows.append(statistics(r, model.geometry, surface))
        d = r.diagnostics
        counts.append((d.accepted_steps, d.rejected_steps, d.rhs_evaluations))
    stats = {name: np.array([r[name] for r in rows]) for name in rows[0]}
    return stats, np.mean(counts, axis=0), wall


def verdict(name: str, diff: float, se_diff: float, ref_floor_db: float | None) -> str:
    """The row's verdict by the criterion of the module docstring."""
    if name.startswith("1x line"):
        return "not judged"
    if ref_floor_db is not None and ref_floor_db < MIN_LINE_OVER_FLOOR_DB:
        return "not a line"
    within = abs(diff) < N_SE * se_diff
    if name.endswith("frequency (Hz)"):
        within &= abs(diff) < 100 * LINE_FREQUENCY_TOL
    elif name.endswith("level (dB)") and name.startswith("envelope"):
        within &= abs(diff) < LINE_LEVEL_TOL_DB
    return "agrees" if within else "DIFFERS"


def compare(ref: dict, got: dict, method: str) -> list[str]:
    """One line per statistic: reference mean +- se, the method's, the difference +- se and
    the verdict (frequencies as relative differences in %)."""
    out = []
    for name in ref:
        if name.endswith("(dB over floor)"):
            continue
        r, g = ref[name], got[name]
        se_r, se_g = r.std(ddof=1) / np.sqrt(r.size), g.std(ddof=1) / np.sqrt(g.size)
        in_db = name.endswith("(dB)")
        diff = g.mean() - r.mean() if in_db else 100 * (g.mean() / r.mean() - 1)
        se_diff = np.hypot(se_r, se_g) * (1 if in_db else 100 / r.mean())
        unit = "dB" if in_db else "%"
        floor_key = name.replace(" frequency (Hz)", " (dB over floor)").replace(
            " level (dB)", " (dB over floor)"
        )
        floor = ref[floor_key].min() if floor_key in ref and floor_key != name else None
        floor_txt = f"  floor +{floor:.0f} dB" if floor is not None else ""
        out.append(
            f"  {name:46s} reference {r.mean():9.4g} +- {se_r:.2g}  {method} {g.mean():9.4g}"
            f" +- {se_g:.2g}  difference {diff:+.2f} +- {se_diff:.2f} {unit}"
            f"  {verdict(name, diff, se_diff, floor)}{floor_txt}"
        )
    return out


def pooled(families: list[dict]) -> dict:
    """The statistics of several families' starts as one set: each row's starts of every
    family, in family order."""
    return {name: np.concatenate([f[name] for f in families]) for name in families[0]}


def _compare_family(key: str, family: int, args) -> tuple[dict, dict]:
    """Run case ``key``'s starts of ``family`` with the reference and the method, print
    the comparison and the run counts, and return both sets of statistics."""
    ref, ref_counts, ref_wall = over_starts(
        key, "dopri5", REFERENCE_RTOL, args.duration, args.starts, family
    )
    got, got_counts, got_wall = over_starts(
        key, args.method, args.rtol, args.duration, args.starts, family, args.max_step
    )
    cap = f", max step {args.max_step:g} s" if args.max_step else ""
    print(f"{CASES[key].label}: {args.starts} starts of {args.duration} s{cap},", end=" ")
    print(f"family {family}")
    print("\n".join(compare(ref, got, args.method)))
    for label, (acc, rej, rhs), wall in (
        (f"dopri5 rtol {REFERENCE_RTOL:g}", ref_counts, ref_wall),
        (args.method, got_counts, got_wall),
    ):
        print(
            f"  {label:18s} per start: {acc:.0f} steps, {rej:.0f} rejected, {rhs:.0f} rhs;"
            f" wall {wall:.1f} s for {args.starts} starts"
        )
    sys.stdout.flush()
    return ref, got


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--method", default="ark436l2sa")
    ap.add_argument("--rtol", type=float, default=None, help="the method's (config's)")
    ap.add_argument("--max-step", type=float, default=None, help="the method's, s")
    ap.add_argument("--starts", type=int, default=6)
    ap.add_argument("--duration", type=float, default=0.5, help="record length, s")
    ap.add_argument("--cases", default="12k,12k_defect,12k_inner,12k_ball,48k,12k_rig")
    ap.add_argument("--family", type=int, default=0, help="seed family of the starts")
    ap.add_argument(
        "--families",
        default=None,
        help="comma-separated seed families, each printed and then all starts together",
    )
    ap.add_argument("--rate", type=int, default=None, help="sensor rate of the sweep cases, Hz")
    args = ap.parse_args(argv)
    if args.rate is not None:
        for key in args.cases.split(","):
            case = CASES[key]
            if case.sweep_run is not None:
                name = case.sweep_run[0]
                label = re.sub(r"\d+ kHz", f"{args.rate / 1000:g} kHz", case.label, count=1)
                CASES[key] = Case(case.config, label, (name, args.rate))
    families = [int(f) for f in args.families.split(",")] if args.families else [args.family]
    for key in args.cases.split(","):
        pooled_ref, pooled_got = [], []
        for family in families:
            ref, got = _compare_family(key, family, args)
            pooled_ref.append(ref)
            pooled_got.append(got)
        if len(families) > 1:
            ref, got = pooled(pooled_ref), pooled(pooled_got)
            print(f"{CASES[key].label}: families {args.families} together,", end=" ")
            print(f"{len(families) * args.starts} starts")
            print("\n".join(compare(ref, got, args.method)))
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
