"""Envelope lines over the band bank (``features.multiband``): a fault's line is found in
whichever band its impacts ring, modulation shows as sidebands, and nothing depends on
the signal's scale."""

from __future__ import annotations

import numpy as np
import pytest

from bearing_cli.features.multiband import band_bank, multiband_features

FS = 12000.0
SHAFT = 29.0
FAULTS = {"bpfo": 3.5848 * SHAFT, "bpfi": 5.4152 * SHAFT, "2bsf": 4.7135 * SHAFT,
          "ftf": 0.39828 * SHAFT}  # fmt: skip


def impacts(rate_hz: float, resonance_hz: float, modulation_hz: float = 0.0, seed: int = 0):
    """1 s of decaying bursts at ``rate_hz`` ringing at ``resonance_hz`` (damping 5 %),
    amplitude modulated at ``modulation_hz`` (100 %), in white noise of the same RMS."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(FS)) / FS
    x = np.zeros_like(t)
    ring = np.exp(-0.05 * 2 * np.pi * resonance_hz * t[:200]) * np.sin(
        2 * np.pi * resonance_hz * t[:200]
    )
    for t0 in np.arange(0.0, 1.0 - 0.02, 1.0 / rate_hz):
        k = int(round(t0 * FS))
        gain = 1.0 + np.cos(2 * np.pi * modulation_hz * t0) if modulation_hz else 1.0
        x[k : k + 200] += gain * ring[: len(x) - k]
    return x + np.std(x) * rng.standard_normal(len(x))


def test_band_bank_covers_the_band_below_nyquist():
    bands = band_bank(FS, 1500.0, 1000.0)
    assert bands[0] == (500.0, 2000.0) and bands[-1][1] <= 0.45 * FS
    assert len(band_bank(100e3, 1500.0, 1000.0)) == 19  # capped at 20 kHz


@pytest.mark.parametrize("resonance", [1500.0, 3000.0, 4800.0])
def test_the_fault_line_is_found_whichever_resonance_carries_it(resonance):
    f = multiband_features(impacts(FAULTS["bpfo"], resonance), FS, SHAFT, FAULTS)
    assert f["mb_bpfo_snr_db"] > 15 and f["mb_bpfo_harm_snr_db"] > 10
    # lines of the other faults sit on the floor (max over ~5 bands of ~0 dB noise)
    assert f["mb_bpfi_snr_db"] < 9 and f["mb_2bsf_snr_db"] < 9


def test_scale_free():
    x = impacts(FAULTS["bpfi"], 3000.0, SHAFT)
    a = multiband_features(x, FS, SHAFT, FAULTS)
    b = multiband_features(1e3 * x, FS, SHAFT, FAULTS)
    assert a.keys() == b.keys()
    for k in a:
        assert a[k] == pytest.approx(b[k], abs=1e-9)


def test_modulation_shows_as_sidebands():
    """Inner-race impacts modulated by the shaft rotation carry BPFI +- f_r sidebands; the
    same impacts unmodulated do not (at least 10 dB apart)."""
    modulated = multiband_features(impacts(FAULTS["bpfi"], 3000.0, SHAFT), FS, SHAFT, FAULTS)
    steady = multiband_features(impacts(FAULTS["bpfi"], 3000.0), FS, SHAFT, FAULTS)
    assert modulated["mb_bpfi_sb_snr_db"] > steady["mb_bpfi_sb_snr_db"] + 10
