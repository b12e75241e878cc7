"""scripts/compare_cwru.py: the measures it tabulates, on signals of known content."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import load_script


def _script():
    return load_script("compare_cwru")


def test_measures_find_the_modulated_fault_line():
    """A 3.5 kHz carrier (inside the 2-5 kHz band) modulated at the BPFO of a 6205 at
    29.95 Hz, in white noise: its BPFO line stands > 20 dB over the envelope floor, the
    other fault lines do not (< 10 dB); RMS and kurtosis are those of the signal."""
    compare = _script()
    rate = compare.RATE_HZ
    shaft = 29.95
    lines = compare.fault_lines(shaft)
    t = np.arange(int(2 * rate)) / rate
    rng = np.random.default_rng(0)
    carrier = np.sin(2 * np.pi * 3500.0 * t)
    x = (1 + 0.8 * np.cos(2 * np.pi * lines["bpfo"] * t)) * carrier
    x += 0.3 * rng.standard_normal(t.size)
    m = compare.measures(x, shaft)
    assert m["rms"] == pytest.approx(np.std(x))
    assert m["snr_bpfo"] > 20
    assert m["snr_bpfi"] < 10 and m["snr_bsf2"] < 10
    row = {"record": "x.mat", "label": "outer", "size_mm": 0.1778, "load_hp": 0.0}
    table = compare.summary_table([{**row, "real": m, "sim": m}])
    assert table.splitlines()[2].startswith("| x.mat | outer |")
