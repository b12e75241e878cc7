"""Figures of one run as in the paper's figures 5-11: time signal, a zoom on a few
revolutions, amplitude spectrum, envelope spectrum with fault-frequency markers, and the
fast kurtogram. Matplotlib with the Agg canvas (no display needed, no pyplot state).

``plot_signal`` draws from arrays; ``plot_run`` reads a run of a dataset and saves the
figure (format from the file suffix: png, pdf, svg).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .features.envelope import complex_envelope, envelope_spectrum
from .features.extract import fault_frequencies_hz
from .features.kurtogram import Kurtogram, fast_kurtogram
from .features.spectral import amplitude_spectrum

KINDS = ("all", "time", "zoom", "spectrum", "envelope", "kurtogram")
PANELS = KINDS[1:]
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
FAULT_STYLE = {  # name -> (label, colour)
    "ftf": ("FTF", "tab:green"),
    "bpfo": ("BPFO", "tab:red"),
    "bpfi": ("BPFI", "tab:purple"),
    "2bsf": ("2xBSF", "tab:orange"),
}


def _time_panel(ax, x, fs, unit, t_max=None):
    n = x.shape[0] if t_max is None else min(x.shape[0], int(np.ceil(t_max * fs)) + 1)
    t = np.arange(n) / fs
    scale, t_unit = (1e3, "ms") if t[-1] < 0.5 else (1.0, "s")
    ax.plot(t * scale, x[:n], lw=0.6, color="tab:blue")
    ax.set_xlabel(f"time ({t_unit})")
    ax.set_ylabel(f"amplitude ({unit})")
    ax.set_xlim(0, t[-1] * scale)
    ax.grid(alpha=0.3)


def _spectrum_panel(ax, x, fs, unit, band_hz=None):
    freqs, amp = amplitude_spectrum(x - x.mean(), fs)
    ax.semilogy(freqs / 1e3, np.maximum(amp, 1e-300), lw=0.6, color="tab:blue")
    if band_hz is not None:
        ax.axvspan(
            band_hz[0] / 1e3,
            band_hz[1] / 1e3,
            color="tab:orange",
            alpha=0.2,
            label=f"demodulation band {band_hz[0] / 1e3:.1f}-{band_hz[1] / 1e3:.1f} kHz",
        )
        ax.legend(loc="upper right", fontsize=8)
    positive = amp[1:][amp[1:] > 0]
    if positive.size:
        ax.set_ylim(max(positive.min(), positive.max() * 1e-6), positive.max() * 3)
    ax.set_xlim(0, fs / 2e3)
    ax.set_xlabel("frequency (kHz)")
    ax.set_ylabel(f"amplitude ({unit})")
    ax.grid(alpha=0.3)


def _envelope_panel(ax, x, fs, unit, band_hz, fault_hz, harmonics, f_max=None):
    top = max(fault_hz.values()) if fault_hz else 1000.0
    f_max = f_max or (harmonics + 0.5) * top
    c, fs_env = complex_envelope(x - x.mean(), fs, band_hz, min_rate_hz=2.2 * f_max)
    freqs, amp = envelope_spectrum(np.abs(c), fs_env)
    keep = freqs <= f_max
    ax.plot(freqs[keep], amp[keep], lw=0.7, color="tab:blue")
    for name, f in fault_hz.items():
        label, colour = FAULT_STYLE.get(name, (name, "grey"))
        for h in range(1, harmonics + 1):
            if h * f <= f_max:
                ax.axvline(
                    h * f,
                    color=colour,
                    ls="--",
                    lw=0.9,
                    alpha=0.8,
                    label=f"{label} {f:.1f} Hz" if h == 1 else None,
                )
    ax.set_xlim(0, f_max)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"envelope amplitude ({unit})")
    ax.set_title(
        f"envelope spectrum, band {band_hz[0] / 1e3:.1f}-{band_hz[1] / 1e3:.1f} kHz", fontsize=10
    )
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)


def _kurtogram_panel(fig, ax, kg: Kurtogram):
    image = kg.as_map()
    n_levels = image.shape[0]
    mesh = ax.imshow(
        image,
        aspect="auto",
        origin="upper",
        cmap="magma_r",
        interpolation="none",
        extent=(0, kg.fs / 2e3, n_levels - 0.5, -0.5),
    )
    ax.set_yticks(range(n_levels))
    ax.set_yticklabels([f"{lv:.1f}" for lv in kg.levels])
    ax.set_xlabel("frequency (kHz)")
    ax.set_ylabel("level k (bandwidth fs/2^(k+1))")
    row = kg.levels.index(kg.level)
    ax.plot(kg.fc_hz / 1e3, row, marker="o", ms=8, mfc="none", mec="tab:cyan", mew=2)
    ax.set_title(
        f"fast kurtogram: max SK {kg.kurtosis_max:.2f} at {kg.fc_hz / 1e3:.2f} kHz,"
        f" bandwidth {kg.bandwidth_hz / 1e3:.2f} kHz",
        fontsize=10,
    )
    fig.colorbar(mesh, ax=ax, label="spectral kurtosis (-)")


def plot_signal(
    x,
    fs: float,
    shaft_hz: float,
    fault_hz: Mapping[str, float],
    kind: str = "all",
    unit: str = "m/s^2",
    title: str = "",
    band_hz: tuple[float, float] | None = None,
    nlevel: int = 6,
    revolutions: float = 3.0,
    harmonics: int = 3,
    envelope_max_hz: float | None = None,
) -> Figure:
    """A figure of one channel ``x`` at ``fs`` Hz: every panel (``kind='all'``) or one.

    ``band_hz=None`` demodulates in the band the fast kurtogram picks; ``revolutions``
    sets the zoom (at ``shaft_hz``); fault-frequency markers show ``harmonics`` harmonics
    of each entry of ``fault_hz`` (Hz).
    """
    if kind not in KINDS:
        raise ValueError(f"unknown plot kind {kind!r}; use one of {', '.join(KINDS)}")
    x = np.asarray(x, dtype=float)
    kg = None
    if kind in ("all", "kurtogram") or (band_hz is None and kind in ("spectrum", "envelope")):
        kg = fast_kurtogram(x, fs, nlevel=nlevel)
    band = band_hz if band_hz is not None else (kg.band_hz if kg is not None else None)
    zoom_s = revolutions / shaft_hz if shaft_hz > 0 else 0.01
    if kind == "all":
        fig = Figure(figsize=(13, 11), layout="constrained")
        grid = fig.add_gridspec(3, 2)
        axes = {
            "time": fig.add_subplot(grid[0, :]),
            "zoom": fig.add_subplot(grid[1, 0]),
            "spectrum": fig.add_subplot(grid[1, 1]),
            "envelope": fig.add_subplot(grid[2, 0]),
            "kurtogram": fig.add_subplot(grid[2, 1]),
        }
    else:
        fig = Figure(figsize=(9, 4.8), layout="constrained")
        axes = {kind: fig.add_subplot()}
    FigureCanvasAgg(fig)
    if "time" in axes:
        _time_panel(axes["time"], x, fs, unit)
        axes["time"].set_title(
            f"time signal, {x.shape[0] / fs:g} s at {fs / 1e3:g} kHz", fontsize=10
        )
    if "zoom" in axes:
        _time_panel(axes["zoom"], x, fs, unit, t_max=zoom_s)
        axes["zoom"].set_title(f"zoom: {revolutions:g} revolutions at {shaft_hz:g} Hz", fontsize=10)
    if "spectrum" in axes:
        _spectrum_panel(axes["spectrum"], x, fs, unit, band)
        axes["spectrum"].set_title(
            "amplitude spectrum (Hann; a sine of amplitude A shows A)", fontsize=10
        )
    if "envelope" in axes:
        _envelope_panel(
            axes["envelope"], x, fs, unit, band, dict(fault_hz), harmonics, envelope_max_hz
        )
    if "kurtogram" in axes:
        _kurtogram_panel(fig, axes["kurtogram"], kg)
    if title:
        fig.suptitle(title, fontsize=12)
    return fig


def save_figure(fig: Figure, path: str | Path, dpi: int = 120) -> Path:
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    return path


def resolve_run(run_ids: Sequence[str], wanted: str) -> str:
    """The run id equal to ``wanted`` or the only one starting with it (>= 4 characters)."""
    ids = list(run_ids)
    if wanted in ids:
        return wanted
    matches = [r for r in ids if len(wanted) >= 4 and r.startswith(wanted)]
    if len(matches) == 1:
        return matches[0]
    from .features.table import FeatureError

    if len(matches) > 1:
        raise FeatureError(f"run id {wanted!r} is ambiguous: {', '.join(matches[:5])} ...")
    shown = ", ".join(ids[:5]) + (" ..." if len(ids) > 5 else "")
    raise FeatureError(
        f"no run {wanted!r} with samples in the dataset ({len(ids)} run(s): {shown or 'none'})"
    )


def plot_run(
    path: str | Path,
    run_id: str,
    output: str | Path,
    kind: str = "all",
    channel: str | None = None,
    band_hz: tuple[float, float] | None = None,
    nlevel: int = 6,
    revolutions: float = 3.0,
    dpi: int = 120,
) -> Path:
    """Read run ``run_id`` (or a unique prefix) of the dataset ``path`` and save a figure.

    ``channel`` defaults to the run's first channel. Raises ``FeatureError`` for bad input.
    """
    from .features.table import (
        DamagedRunError,
        FeatureError,
        check_output,
        open_checked,
        run_shaft_hz,
    )

    output = check_output(output, FIGURE_SUFFIXES)
    if kind not in KINDS:
        raise FeatureError(f"unknown --kind {kind!r}; use one of {', '.join(KINDS)}")
    dataset = open_checked(path)
    try:
        signals = dataset.signals
        rid = resolve_run(signals.keys(), run_id)
        names = signals.channels(rid)
        if channel is None:
            channel = names[0]
        elif channel not in names:
            raise FeatureError(
                f"run {rid} has no channel {channel!r}; channels: " + ", ".join(names)
            )
        try:
            x = signals[rid, channel]
        except OSError as exc:  # e.g. a checksum mismatch in a damaged chunk
            raise DamagedRunError(
                f"{path}: run {rid} channel {channel}: cannot be read ({str(exc).splitlines()[0]})"
            ) from None
        bad = int(x.shape[0] - np.count_nonzero(np.isfinite(x)))
        if bad:
            raise DamagedRunError(
                f"{path}: run {rid} channel {channel}: {bad} of {x.shape[0]} samples are not"
                " finite (NaN or inf); nothing to plot"
            )
        meta = signals.meta(rid)
        unit = str(signals.attrs(rid, channel).get("unit", ""))
        fs = float(signals.attrs(rid)["fs"])
    finally:
        dataset.close()
    row = dataset.runs.set_index("recording_id").loc[rid]
    shaft_hz = run_shaft_hz(row, meta.get("parameters"))
    fault_hz = fault_frequencies_hz(
        shaft_hz, {k: float(row[k]) for k in ("ftf", "bpfo", "bpfi", "bsf")}
    )
    if x.shape[0] < 64:
        raise FeatureError(f"run {rid} channel {channel}: {x.shape[0]} samples, too short")
    title = (
        f"run {rid}: {row['fault_type']} ({row['fault_detail']}), {row['bearing_model']}"
        f" at {shaft_hz:g} Hz, {channel}"
    )
    fig = plot_signal(
        x,
        fs,
        shaft_hz,
        fault_hz,
        kind=kind,
        unit=unit or "-",
        title=title,
        band_hz=band_hz,
        nlevel=nlevel,
        revolutions=revolutions,
    )
    return save_figure(fig, output, dpi=dpi)
