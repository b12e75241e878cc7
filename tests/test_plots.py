"""Figures of one run: panels, axis labels with units, fault-frequency markers."""

import numpy as np
import pytest

from bearing_cli.features.table import FeatureError
from bearing_cli.plots import KINDS, PANELS, plot_signal, resolve_run, save_figure

FS = 50_000.0


@pytest.fixture(scope="module")
def signal():
    """0.2 s of impulses at 87 Hz through a 9 kHz resonance, plus noise."""
    n = int(0.2 * FS)
    t = np.arange(n) / FS
    x = np.zeros(n)
    x[(np.arange(0, 0.2, 1 / 87.0) * FS).astype(int)] = 1.0
    w = 2 * np.pi * 9000.0
    h = np.exp(-0.05 * w * t[:500]) * np.sin(w * t[:500])
    return np.convolve(x, h)[:n] + 0.05 * np.random.default_rng(0).standard_normal(n)


FAULTS = {"ftf": 10.0, "bpfo": 87.0, "bpfi": 130.0, "2bsf": 110.0}


def labels(ax):
    return ax.get_xlabel(), ax.get_ylabel()


def test_all_panels(signal, tmp_path):
    fig = plot_signal(signal, FS, 25.0, FAULTS, unit="m/s^2", title="run x")
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(axes) == 5
    assert fig.get_suptitle() == "run x"
    time_ax, zoom_ax, spec_ax, env_ax, kg_ax = axes
    assert labels(time_ax) == ("time (ms)", "amplitude (m/s^2)")
    assert zoom_ax.get_xlim()[1] == pytest.approx(3 / 25.0 * 1e3, rel=1e-3)  # 3 revolutions
    assert labels(spec_ax) == ("frequency (kHz)", "amplitude (m/s^2)")
    assert labels(env_ax) == ("frequency (Hz)", "envelope amplitude (m/s^2)")
    assert kg_ax.get_xlabel() == "frequency (kHz)" and "level" in kg_ax.get_ylabel()
    legend = [t.get_text() for t in env_ax.get_legend().get_texts()]
    assert legend == ["FTF 10.0 Hz", "BPFO 87.0 Hz", "BPFI 130.0 Hz", "2xBSF 110.0 Hz"]
    # three harmonics of each fault frequency are marked (all below the x limit here)
    assert len(env_ax.lines) == 1 + 4 * 3
    assert "kHz" in kg_ax.get_title() and "max SK" in kg_ax.get_title()
    out = save_figure(fig, tmp_path / "all.png", dpi=60)
    assert out.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("kind", PANELS)
def test_single_panels(signal, kind, tmp_path):
    fig = plot_signal(signal, FS, 25.0, FAULTS, kind=kind, band_hz=(7000.0, 11000.0))
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(axes) == 1
    xlabel, ylabel = labels(axes[0])
    assert "(" in xlabel and "(" in ylabel  # units on both axes
    save_figure(fig, tmp_path / f"{kind}.svg")
    assert (tmp_path / f"{kind}.svg").stat().st_size > 1000


def test_envelope_band_shown_on_spectrum(signal):
    fig = plot_signal(signal, FS, 25.0, FAULTS, kind="spectrum", band_hz=(7000.0, 11000.0))
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend == ["demodulation band 7.0-11.0 kHz"]


def test_unknown_kind(signal):
    assert "all" in KINDS
    with pytest.raises(ValueError, match="unknown plot kind"):
        plot_signal(signal, FS, 25.0, FAULTS, kind="waterfall")


def test_resolve_run():
    ids = ["0123456789abcdef", "0123ffffffffffff", "aaaa000000000000"]
    assert resolve_run(ids, "aaaa") == ids[2]
    assert resolve_run(ids, ids[1]) == ids[1]
    with pytest.raises(FeatureError, match="ambiguous"):
        resolve_run(ids, "0123")
    with pytest.raises(FeatureError, match="no run"):
        resolve_run(ids, "bbbb")
    with pytest.raises(FeatureError, match="no run"):
        resolve_run(ids, "aa")  # prefixes need 4 characters


def test_panels_show_the_signal_and_its_fault_lines(signal):
    """What the panels plot, not only their labels, for 0.2 s of 87 Hz impulses ringing a
    9 kHz resonance: the time panel's line is the signal against time in ms over the
    whole record; the spectrum's highest point lies on the resonance (8-10 kHz); the
    envelope spectrum's highest point is a harmonic of the impulse rate (87 Hz) within one
    bin (5 Hz), its first three harmonics stand 10x over the envelope's median, and every
    fault marker sits at exactly h x its fault frequency; the kurtogram picks a band
    holding 9 kHz."""
    fig = plot_signal(signal, FS, 25.0, FAULTS, unit="m/s^2")
    time_ax, _, spec_ax, env_ax, kg_ax = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    line = time_ax.lines[0]
    np.testing.assert_allclose(line.get_xdata(), np.arange(signal.size) / FS * 1e3)
    np.testing.assert_array_equal(line.get_ydata(), signal)
    assert time_ax.get_xlim() == pytest.approx((0.0, (signal.size - 1) / FS * 1e3))
    f_khz, amp = spec_ax.lines[0].get_xdata(), spec_ax.lines[0].get_ydata()
    assert 8.0 < f_khz[np.argmax(amp)] < 10.0
    assert spec_ax.get_xlim() == pytest.approx((0.0, FS / 2e3))
    env_f, env_a = env_ax.lines[0].get_xdata(), env_ax.lines[0].get_ydata()
    above_dc = env_f > 20.0
    top = env_f[above_dc][np.argmax(env_a[above_dc])]
    assert abs(top - 87.0 * round(top / 87.0)) <= 1 / 0.2  # a harmonic of the impulse rate
    for h in (1, 2, 3):
        near = np.abs(env_f - h * 87.0) <= 1 / 0.2
        assert env_a[near].max() > 10 * np.median(env_a[above_dc])
    markers = sorted(float(ln.get_xdata()[0]) for ln in env_ax.lines[1:])
    expected = sorted(h * f for f in FAULTS.values() for h in (1, 2, 3))
    np.testing.assert_allclose(markers, expected, rtol=1e-12)
    kg = [t for t in kg_ax.get_title().split() if t.replace(".", "", 1).isdigit()]
    centre_khz = float(kg[1])
    bandwidth_khz = float(kg[2])
    assert abs(centre_khz - 9.0) <= bandwidth_khz / 2 + 1e-9
