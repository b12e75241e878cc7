"""Fault-line evidence over a bank of demodulation bands, independent of the structure.

A local defect's impacts ring the structure's resonances, and which resonance carries
them depends on the rig (housing, mounting, sensor), not on the fault. Instead of one
band (the kurtogram's choice, which an unrelated impulsive source can capture), the
signal is demodulated in every band of a bank of overlapping bands (``width_hz`` wide,
every ``step_hz``, from ``step_hz / 2`` to 0.9 x Nyquist) and each feature keeps the band
where the evidence is strongest (Randall & Antoni, MSSP 25 (2011) 485-520, sec. 3 and 4:
envelope analysis in the band the impacts excite). Every feature is a ratio of envelope
lines to the local envelope floor, in dB: scale-free, so a transfer level or sensor gain
that the simulation gets wrong cannot move it.

Features (``mb_`` prefix; ``f_r`` shaft, ``f_c`` cage, lines searched within +- ``slip``):

* ``mb_<name>_snr_db``: the line at each fault frequency (``bpfo``, ``bpfi``, ``2bsf``,
  ``ftf`` and ``bsf``, the ball spin: a ball defect that strikes one race harder
  than the other repeats at BSF);
* ``mb_<name>_harm_snr_db``: mean over harmonics 1..3 (a periodic impact train has them
  all; a stray line only one);
* ``mb_bpfi_sb_snr_db``: sidebands ``BPFI +- f_r``: an inner-race defect turns with the
  shaft through the load zone, so its impacts are amplitude-modulated at ``f_r``;
* ``mb_2bsf_sb_snr_db``: sidebands ``2 BSF +- f_c``: a ball defect orbits with the cage
  through the load zone (modulation at ``f_c``);
* ``mb_bpfo_sb_snr_db``: ``BPFO +- f_r``, which a fixed outer-race defect lacks (a
  contrast feature for the two race faults).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .envelope import complex_envelope, envelope_spectrum
from .spectral import line_amplitude, noise_floor

HARMONICS = 3


def band_bank(
    fs: float, width_hz: float, step_hz: float, max_hz: float = 20000.0
) -> list[tuple[float, float]]:
    """Overlapping bands ``[lo, lo + width_hz]`` every ``step_hz`` below 0.9 x Nyquist and
    ``max_hz`` (accelerometers mounted on a housing rarely see above 20 kHz)."""
    top = min(0.45 * fs, max_hz)
    bands, lo = [], step_hz / 2
    while lo + width_hz <= top + 1e-9:
        bands.append((lo, lo + width_hz))
        lo += step_hz
    if not bands:
        bands.append((step_hz / 2, top))
    return bands


def _snr_db(freqs, amp, f0: float, slip: float) -> float:
    a, _ = line_amplitude(freqs, amp, f0, slip * f0)
    floor = noise_floor(freqs, amp, f0, slip * f0)
    if not (np.isfinite(a) and np.isfinite(floor) and a > 0 and floor > 0):
        return float("nan")
    return float(20.0 * np.log10(a / floor))


def _band_features(freqs, amp, lines: Mapping[str, float], shaft_hz: float, slip: float):
    out = {}
    for name, f in lines.items():
        out[f"mb_{name}_snr_db"] = _snr_db(freqs, amp, f, slip)
        harm = [_snr_db(freqs, amp, h * f, slip) for h in range(1, HARMONICS + 1)]
        out[f"mb_{name}_harm_snr_db"] = (
            float(np.nanmean(harm)) if np.isfinite(harm).any() else np.nan
        )
    sidebands = {
        "bpfi": (lines["bpfi"], shaft_hz),
        "bpfo": (lines["bpfo"], shaft_hz),
        "2bsf": (lines["2bsf"], lines["ftf"]),
    }
    for name, (f, fm) in sidebands.items():
        sb = [_snr_db(freqs, amp, f + s * fm, slip * f / (f + s * fm)) for s in (-1, 1)]
        out[f"mb_{name}_sb_snr_db"] = float(np.nanmean(sb)) if np.isfinite(sb).any() else np.nan
    return out


def multiband_features(
    x,
    fs: float,
    shaft_hz: float,
    fault_hz: Mapping[str, float],
    width_hz: float = 1500.0,
    step_hz: float = 1000.0,
    slip: float = 0.02,
    spectrum: np.ndarray | None = None,
    max_hz: float = 20000.0,
) -> dict[str, float]:
    """The ``mb_`` features of ``x`` (see the module docstring), each the maximum over the
    band bank. ``fault_hz`` holds ``bpfo``, ``bpfi``, ``2bsf`` and ``ftf`` in Hz."""
    lines = {k: float(fault_hz[k]) for k in ("bpfo", "bpfi", "2bsf", "ftf")}
    lines["bsf"] = lines["2bsf"] / 2
    f_top = HARMONICS * max(lines.values()) * (1 + 3 * slip) + shaft_hz
    best: dict[str, float] = {}
    for band in band_bank(fs, width_hz, step_hz, max_hz):
        try:
            c, fs_env = complex_envelope(x, fs, band, spectrum=spectrum, min_rate_hz=2.5 * f_top)
        except ValueError:
            continue
        freqs, amp = envelope_spectrum(np.abs(c), fs_env)
        for key, value in _band_features(freqs, amp, lines, shaft_hz, slip).items():
            if np.isfinite(value) and not value <= best.get(key, -np.inf):
                best[key] = value
            best.setdefault(key, float("nan"))
    return best
