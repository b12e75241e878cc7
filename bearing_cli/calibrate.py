"""Calibration of the measurement path from a healthy record only.

The industrial case: a machine's healthy vibration has been recorded, its fault
vibration has not. What a healthy record shows about the path from bearing to sensor is
its spectrum and level: the structure's resonances (excited by the machine's broadband
background), the narrow lines of motor and fan, and the floor. ``calibrate_rig`` fits
these to the model of ``bearing_cli.sensor_path``:

1. Welch PSD of the record (``psd_resolution_hz``, Hann window).
2. Lines and broadband are separated by a running median over ``line_window_hz``: a
   bin more than ``line_threshold_db`` above it belongs to a line; each line's power is
   its excess over the median, and the strongest ``max_tones`` become ``tones``.
3. The broadband part is fitted, in dB on a log-spaced frequency grid over
   ``band_hz``, by ``S_a |d + sum_i H_i|^2 + S_w + S_p 1000/f`` with ``n_modes`` modes
   started at the most prominent peaks of the smoothed spectrum
   (``scipy.optimize.least_squares``, bounded). The sensor gain and the direct term are
   not identifiable apart from the ambient level (only their product shows) and stay 1;
   the electronic white floor is fixed at a typical ICP accelerometer's 10 ug/sqrt(Hz).
4. The healthy bearing itself vibrates: its housing acceleration is simulated first
   (the priors' scenario, healthy) and its PSD ``S_hb`` enters the fit beside the
   ambient level, ``(S_a + S_hb) |path|^2 + ...``, so the simulated healthy rig
   (bearing + floor) has the record's spectrum and level.

Fault records never enter: ``bearing calibrate`` refuses anything not labelled healthy.
The residual is the RMS difference in dB between the fitted model's PSD and the
record's broadband PSD over the band.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage, optimize, signal

from .sensor_path import ModeSpec, NoiseFloorSpec, SensorPathSpec, ToneSpec, path_response

# Electronic noise of an ICP accelerometer, about 10 ug/sqrt(Hz) broadband (PCB and
# Wilcoxon data sheets give 5-30 ug/sqrt(Hz) for general-purpose 100 mV/g sensors).
ELECTRONIC_WHITE_PSD = (10e-6 * 9.80665) ** 2
DAMPING_BOUNDS = (0.003, 0.15)  # casings: 0.5-5 %, bolted joints and feet up to ~15 %
GAIN_BOUNDS = (0.0, 50.0)
FREQUENCY_SPAN = 0.15  # a mode may move +-15 % from the peak it started at
# ... and never above the band's top by more than that: a mode far above the band shows in
# the record only by its skirt (one at 92 kHz fitted the rising top of the fan-end channel's
# 19 kHz band, beyond the record's 24 kHz Nyquist frequency), and the rig must still be
# simulated at 12 kHz (modes below 24 kHz)
LEVEL_BOUNDS = (1e-14, 1e-1)


@dataclass
class FitSettings:
    """How the record is read; the defaults are those of the shipped CWRU rig."""

    band_hz: tuple[float, float] = (150.0, 19_000.0)
    dense_below_hz: float = 6000.0
    psd_resolution_hz: float = 3.0
    line_window_hz: float = 60.0
    line_threshold_db: float = 10.0
    max_tones: int = 24
    n_modes: int = 14
    grid_points: int = 400
    max_evaluations: int = 400  # least-squares iterations (each a Jacobian by differences)


@dataclass
class FloorFit:
    """Fitted path and floor with the spectra they came from."""

    path: SensorPathSpec
    floor: NoiseFloorSpec
    residual_db: float  # RMS of 10 log10(model / record broadband) over the band
    freq_hz: np.ndarray
    record_psd: np.ndarray  # the record's Welch PSD
    broadband_psd: np.ndarray  # the same with the lines taken out (running median)
    model_psd: np.ndarray  # the fitted floor's PSD (no lines)


@dataclass
class Calibration:
    """``calibrate_rig``'s result: the scenario and the figures that justify it."""

    scenario: dict
    fit: FloorFit
    record_rms_m_s2: float
    simulated_rms_m_s2: float
    simulated_kurtosis: float
    record_kurtosis: float
    residual_12k_db: float | None = None
    notes: list[str] = field(default_factory=list)


def welch_psd(x: np.ndarray, rate_hz: float, resolution_hz: float):
    """One-sided Welch PSD with segments of about ``rate / resolution`` samples."""
    nperseg = int(2 ** np.round(np.log2(rate_hz / resolution_hz)))
    nperseg = min(nperseg, x.shape[0])
    return signal.welch(np.asarray(x, dtype=float), rate_hz, nperseg=nperseg)


def split_lines(freq, psd, settings: FitSettings):
    """``(broadband, tones)``: a running median of the PSD and the lines above it."""
    df = freq[1] - freq[0]
    width = max(3, int(settings.line_window_hz / df) | 1)
    broadband = ndimage.median_filter(psd, size=width, mode="nearest")
    excess = psd > broadband * 10 ** (settings.line_threshold_db / 10)
    labels, n = ndimage.label(excess)
    tones = []
    for k in range(1, n + 1):
        idx = np.flatnonzero(labels == k)
        lo, hi = max(idx[0] - 2, 1), min(idx[-1] + 3, psd.shape[0])  # Hann leakage
        power = float(np.sum(psd[lo:hi] - broadband[lo:hi]) * df)
        if power > 0:
            f0 = float(np.sum(freq[lo:hi] * (psd[lo:hi] - broadband[lo:hi])) * df / power)
            tones.append(ToneSpec(frequency_hz=round(f0, 2), rms_m_s2=float(np.sqrt(power))))
    tones.sort(key=lambda t: -t.rms_m_s2)
    return broadband, tones[: settings.max_tones]


def _peak_start(freq, broadband, band, n_modes: int) -> list[list[float]]:
    """Mode parameters (log f, log zeta, gain) started at the most prominent peaks of the
    60 Hz-smoothed log spectrum: zeta from the peak's half-prominence width, the gain from
    its prominence."""
    inside = (freq >= band[0]) & (freq <= band[1])
    f, level = freq[inside], 10 * np.log10(broadband[inside])
    df = f[1] - f[0]
    smooth = ndimage.uniform_filter1d(level, size=max(3, int(60.0 / df)))
    peaks, props = signal.find_peaks(smooth, prominence=1.0, width=1)
    order = np.argsort(props["prominences"])[::-1][:n_modes]
    start = []
    for i in sorted(order):
        f0 = float(f[peaks[i]])
        zeta = float(np.clip(props["widths"][i] * df / (2 * f0), *DAMPING_BOUNDS))
        gain = float(np.clip(10 ** (props["prominences"][i] / 20) - 1, 0.05, GAIN_BOUNDS[1]))
        start.append([np.log(f0), np.log(zeta), gain])
    return start


def fit_grid(band, settings: FitSettings) -> np.ndarray:
    """Frequencies the fit weighs equally: ``grid_points`` spread linearly up to
    ``dense_below_hz`` (three quarters of them: the band a 12 kHz record sees) and
    log-spaced above."""
    split = min(settings.dense_below_hz, band[1])
    n_dense = int(0.75 * settings.grid_points) if split < band[1] else settings.grid_points
    dense = np.linspace(band[0], split, n_dense)
    if split >= band[1]:
        return dense
    return np.concatenate(
        [dense, np.geomspace(split, band[1], settings.grid_points - n_dense + 1)[1:]]
    )


def _path_power(freq, cutoff, f0, zeta, gain) -> np.ndarray:
    """``|L + sum_i H_i|^2`` (``d = 1``) for arrays of mode parameters: the formula of
    ``sensor_path.path_response``, vectorised over the modes for the fit."""
    s = 2j * np.pi * freq[:, None]
    w = 2 * np.pi * f0[None, :]
    two_zeta_w = 2 * zeta[None, :] * w
    h = gain[None, :] * two_zeta_w * s / (s * s + two_zeta_w * s + w * w)
    wc = 2 * np.pi * cutoff
    s1 = s[:, 0]
    direct = wc * wc / (s1 * s1 + np.sqrt(2.0) * wc * s1 + wc * wc)
    return np.abs(direct + h.sum(axis=1)) ** 2


class _ModalFit:
    """The least-squares problem of ``fit_floor``: parameters ``theta`` = log ambient level,
    log direct corner, then per mode log f, log zeta, gain; residuals in dB on ``grid``."""

    def __init__(self, grid, target, housing, band):
        self.grid, self.target, self.housing, self.band = grid, target, housing, band

    def residual(self, theta):
        t = theta[2:].reshape(-1, 3)
        power = _path_power(self.grid, np.exp(theta[1]), np.exp(t[:, 0]), np.exp(t[:, 1]), t[:, 2])
        model = (np.exp(theta[0]) + self.housing) * power + ELECTRONIC_WHITE_PSD
        return 10 * np.log10(model) - self.target

    def bounds(self, theta):
        lo = [np.log(LEVEL_BOUNDS[0]), np.log(self.band[0])]
        hi = [np.log(LEVEL_BOUNDS[1]), np.log(self.band[1])]
        top = np.log(self.band[1] * (1 + FREQUENCY_SPAN))  # FREQUENCY_SPAN's comment
        for log_f in theta[2::3]:
            f_hi = min(log_f + np.log(1 + FREQUENCY_SPAN), top)
            lo += [log_f + np.log(1 - FREQUENCY_SPAN), np.log(DAMPING_BOUNDS[0]), 0.0]
            hi += [f_hi, np.log(DAMPING_BOUNDS[1]), GAIN_BOUNDS[1]]
        return np.array(lo), np.array(hi)

    def solve(self, theta, max_nfev):
        lo, hi = self.bounds(theta)
        theta = np.clip(theta, lo + 1e-9, hi - 1e-9)
        best = optimize.least_squares(
            self.residual, theta, bounds=(lo, hi), x_scale="jac", max_nfev=max_nfev
        )
        return best.x, best.fun

    def next_mode(self, theta, fun):
        """A mode at the largest excess of the record over the model (60 Hz average),
        or None when no excess reaches 1 dB."""
        df = np.gradient(self.grid)
        excess = -ndimage.uniform_filter1d(fun, size=max(3, int(60.0 / np.median(df))))
        k = int(np.argmax(excess))
        if excess[k] < 1.0:
            return None
        gain = max(10 ** (excess[k] / 20) - 1.0, 0.1)
        return [np.log(self.grid[k]), np.log(0.02), gain]


def fit_floor(freq, broadband, settings: FitSettings, housing_psd=None):
    """The ambient level, the direct term's corner and the modes (frequency, damping,
    gain), by least squares in dB over the band's grid (``fit_grid``), from two starts:
    modes added one at a time where the record exceeds the model most, everything refitted
    after each, and all prominent peaks at once (peak picking with global refinement,
    Ewins ch. 4); the lower residual is kept. The 1/f part is zero (a record
    with a rising low end would need it) and the electronic white floor is fixed. With
    ``d = 1`` the path tends to 1 below the modes and the corner (the casing moves with
    the housing), which ties the ambient level to the record's low end and makes the modal
    gains identifiable. ``housing_psd`` (on ``freq``): the simulated healthy bearing's
    housing acceleration, which goes through the path with the ambient level.
    Returns ``(path, floor, residual_db)``."""
    from threadpoolctl import threadpool_limits

    band = (settings.band_hz[0], min(settings.band_hz[1], 0.84 * freq[-1]))
    grid = fit_grid(band, settings)
    target = 10 * np.log10(np.interp(grid, freq, broadband))
    housing = np.zeros_like(grid) if housing_psd is None else np.interp(grid, freq, housing_psd)
    problem = _ModalFit(grid, target, housing, band)
    low = float(np.median(broadband[(freq >= band[0]) & (freq <= 2 * band[0])]))
    theta = np.array([np.log(low), np.log(0.5 * band[1])])
    peaks = _peak_start(freq, broadband, band, settings.n_modes)
    with threadpool_limits(1):  # a small problem: threads only fight over the cores
        greedy, fun = problem.solve(theta, settings.max_evaluations)
        for _ in range(settings.n_modes):
            mode = problem.next_mode(greedy, fun)
            if mode is None:
                break
            greedy, fun = problem.solve(np.concatenate([greedy, mode]), settings.max_evaluations)
        # a second start from all peaks at once; the lower residual is kept
        picked, fun_picked = problem.solve(
            np.concatenate([theta, np.ravel(peaks)]), settings.max_evaluations
        )
    theta = greedy
    if peaks and np.mean(fun_picked**2) < np.mean(fun**2):
        theta, fun = picked, fun_picked
    t = theta[2:].reshape(-1, 3)
    modes = [
        ModeSpec(frequency_hz=float(np.exp(a)), damping_ratio=float(np.exp(b)), gain=float(c))
        for a, b, c in t
        if c > 1e-3  # a mode the fit switched off
    ]
    modes.sort(key=lambda m: m.frequency_hz)
    path = SensorPathSpec(modes=modes, direct_cutoff_hz=float(np.exp(theta[1])))
    floor = NoiseFloorSpec(
        ambient_psd_m2_s4_per_hz=float(np.exp(theta[0])),
        white_psd_m2_s4_per_hz=ELECTRONIC_WHITE_PSD,
    )
    return path, floor, float(np.sqrt(np.mean(fun**2)))


def _model_psd(freq, path: SensorPathSpec, floor: NoiseFloorSpec) -> np.ndarray:
    ambient = floor.ambient_psd_m2_s4_per_hz * np.abs(path_response(path, freq)) ** 2
    pink = floor.pink_psd_at_1khz_m2_s4_per_hz * 1000.0 / np.maximum(freq, floor.pink_low_hz)
    return ambient + floor.white_psd_m2_s4_per_hz + pink


def fit_record(x: np.ndarray, rate_hz: float, settings: FitSettings, housing=None) -> FloorFit:
    """Steps 1-3 of the module docstring on one record; ``housing`` (the simulated
    healthy bearing's housing acceleration at ``rate_hz``) enters the fit through the path."""
    freq, psd = welch_psd(x, rate_hz, settings.psd_resolution_hz)
    broadband, tones = split_lines(freq, psd, settings)
    housing_psd = None
    if housing is not None:
        fh, hb = _broadband_of(housing, rate_hz, settings)
        housing_psd = np.interp(freq, fh, hb)[1:]
    path, floor, res = fit_floor(freq[1:], broadband[1:], settings, housing_psd)
    floor = floor.model_copy(update={"tones": tones})
    model = _model_psd(freq[1:], path, floor)
    if housing_psd is not None:
        model = model + housing_psd * np.abs(path_response(path, freq[1:])) ** 2
    return FloorFit(path, floor, res, freq, psd, broadband, np.concatenate([[np.nan], model]))


def band_residual_db(freq, broadband, model, band) -> float:
    """RMS of 10 log10(model / broadband) over ``band`` (log-spaced points)."""
    grid = np.geomspace(band[0], band[1], 400)
    return float(
        np.sqrt(np.mean((10 * np.log10(np.interp(grid, freq[1:], model[1:] / broadband[1:]))) ** 2))
    )


def rig_scenario(priors: dict, fit: FloorFit, shaft_speed_hz: float) -> dict:
    """The rig scenario: ``priors`` (bearing, housing, load, record settings) with the
    fitted path and floor and the record's shaft speed."""
    sc = copy.deepcopy(priors)
    sc.setdefault("operating", {})["shaft_speed_hz"] = round(shaft_speed_hz, 4)
    sensor = sc.setdefault("sensor", {})
    sensor["path"] = _rounded(fit.path.model_dump(mode="json"))
    sensor["noise_floor"] = _rounded(fit.floor.model_dump(mode="json"))
    return sc


def _rounded(value):
    """Five significant digits (a readable YAML that still reproduces the fit)."""
    if isinstance(value, float):
        return float(f"{value:.5g}")
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    return value


def kurtosis(x: np.ndarray) -> float:
    """Pearson kurtosis (3 for a Gaussian)."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    return float(np.mean(x**4) / np.mean(x**2) ** 2)


def _broadband_of(x, rate_hz, settings: FitSettings):
    freq, psd = welch_psd(x, rate_hz, settings.psd_resolution_hz)
    broadband, _ = split_lines(freq, psd, settings)
    return freq, broadband


def _simulated(scenario: dict, rate_hz: float, seconds: float, floor: bool = True):
    """The rig scenario's sensor record at ``rate_hz`` (healthy: no faults)."""
    from .scenario import scenario_from_dict
    from .simulation import simulate

    sc = copy.deepcopy(scenario)
    sc["faults"] = []
    sc["sensor"]["sample_rate_hz"] = rate_hz
    sc["simulation"]["duration_s"] = seconds
    if not floor:
        sc["sensor"]["noise_floor"] = {}
    result = simulate(scenario_from_dict(sc, "calibration scenario"))
    return result.signals[sc["sensor"]["channels"][0]]


def calibrate_rig(
    x: np.ndarray,
    rate_hz: float,
    shaft_speed_hz: float,
    priors: dict,
    settings: FitSettings | None = None,
    simulate_s: float = 1.0,
) -> Calibration:
    """Steps 1-4 of the module docstring on the healthy record ``x`` (m/s^2 at
    ``rate_hz``), then the calibrated rig simulated beside it (RMS, kurtosis, and the
    residual of its 12 kHz form, decimated as ``bearing evaluate`` does, over 150 Hz -
    5 kHz)."""
    from .learn.windows import resample

    settings = settings or FitSettings()
    housing_only = copy.deepcopy(priors)
    housing_only.setdefault("operating", {})["shaft_speed_hz"] = shaft_speed_hz
    housing_only["sensor"]["channels"] = ["housing.accel_y"]
    housing = _simulated(housing_only, rate_hz, simulate_s, floor=False)
    fit = fit_record(x, rate_hz, settings, housing)
    scenario = rig_scenario(priors, fit, shaft_speed_hz)
    simulated = _simulated(scenario, rate_hz, simulate_s)
    notes = []
    residual_12k = None
    if rate_hz > 12_000:
        real12 = resample(x, rate_hz, 12_000.0)
        sim12 = _simulated(scenario, 12_000.0, simulate_s)
        f12, real_bb = _broadband_of(real12, 12_000.0, settings)
        f_sim, sim_bb = _broadband_of(sim12, 12_000.0, settings)
        sim_bb = np.interp(f12, f_sim, sim_bb)
        residual_12k = band_residual_db(f12, real_bb, sim_bb, (150.0, 5000.0))
        notes.append("12 kHz form: the record decimated by 4 (polyphase FIR, Kaiser beta 8)")
    return Calibration(
        scenario=scenario,
        fit=fit,
        record_rms_m_s2=float(np.std(x)),
        simulated_rms_m_s2=float(np.std(simulated)),
        simulated_kurtosis=kurtosis(simulated),
        record_kurtosis=kurtosis(x),
        residual_12k_db=residual_12k,
        notes=notes,
    )


def summary_lines(cal: Calibration) -> list[str]:
    """The fitted values and the residuals, one statement a line (YAML header, report)."""
    f = cal.fit
    lines = [
        f"fit residual (model vs record broadband PSD, {len(f.path.modes)} modes):"
        f" {f.residual_db:.2f} dB RMS",
        f"direct term corner: {f.path.direct_cutoff_hz:.0f} Hz; ambient PSD"
        f" {f.floor.ambient_psd_m2_s4_per_hz:.3g} (m/s^2)^2/Hz; electronic white"
        f" {f.floor.white_psd_m2_s4_per_hz:.3g} (m/s^2)^2/Hz",
    ]
    for m in f.path.modes:
        lines.append(
            f"mode {m.frequency_hz:8.1f} Hz  zeta {m.damping_ratio:.4f}  gain {m.gain:.3f}"
        )
    tones = ", ".join(f"{t.frequency_hz:.0f} Hz {t.rms_m_s2:.3f}" for t in f.floor.tones[:6])
    lines.append(f"strongest tones (m/s^2 RMS): {tones}")
    lines.append(
        f"RMS: record {cal.record_rms_m_s2:.4f} m/s^2, simulated healthy rig"
        f" {cal.simulated_rms_m_s2:.4f} m/s^2; kurtosis {cal.record_kurtosis:.3f} /"
        f" {cal.simulated_kurtosis:.3f}"
    )
    if cal.residual_12k_db is not None:
        lines.append(
            f"12 kHz residual (simulated healthy rig vs record, broadband PSD 150 Hz - 5 kHz):"
            f" {cal.residual_12k_db:.2f} dB RMS"
        )
    return lines


def rig_file_text(cal: Calibration, record, priors: str, channel: str = "drive_end.accel") -> str:
    """The rig scenario file ``bearing calibrate`` writes: a comment header naming the
    healthy ``record`` (a ``realdata.Recording``), the ``priors`` file and the fit, then
    the calibrated scenario as YAML, named ``cwru rig (calibrated)``. A ``channel`` other
    than the drive end's (the one the header has always implied) is named in it."""
    import yaml

    source = record.extra
    read = "" if channel == "drive_end.accel" else f", channel {channel}"
    header = [
        "The CWRU rig, calibrated by `bearing calibrate` on a healthy record only:",
        f"  source {source['source_file']} ({source['source_name']}),"
        f" sha256 {source['source_sha256']}, {record.speed_rpm:g} rpm, {record.fs:g} Hz{read}",
        f"  priors {priors}",
        *("  " + line for line in summary_lines(cal)),
        "Fault records were never used. See docs/sim2real.md.",
    ]
    scenario = {**cal.scenario, "name": "cwru rig (calibrated)"}
    text = "".join(f"# {line}\n" for line in header)
    return text + yaml.safe_dump(scenario, sort_keys=False, width=100)
