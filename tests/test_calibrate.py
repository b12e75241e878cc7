"""Calibration of the sensor path from healthy records only."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from bearing_cli.calibrate import FitSettings, fit_record
from bearing_cli.cli import app
from bearing_cli.scenario import load_scenario
from bearing_cli.sensor_path import (
    ModeSpec,
    NoiseFloorSpec,
    SensorPathSpec,
    ToneSpec,
    sensor_signal,
)

DATA = Path(__file__).resolve().parent / "data"
ROOT = DATA.parents[1]
PINS = DATA / "cwru_excerpts.json"


def test_fit_recovers_a_known_path_and_floor():
    """A record made by the model itself (white ambient vibration through a low-passed
    direct term and two modes, plus a tone; generated at 4x the rate and decimated, as a
    simulation records): the fit finds the modes' frequencies within 2 %, their damping
    and gains within 25 % (the 60 Hz running median widens a 48 Hz wide mode: zeta comes
    out ~18 % high, the gain as much low) and the levels within 20 % (8 s at 24 kHz:
    Welch with ~60 segments, +-0.6 dB per bin before the median)."""
    from bearing_cli.learn.windows import resample

    rate = 24_000.0
    true = SensorPathSpec(
        direct_cutoff_hz=3000.0,
        modes=[
            ModeSpec(frequency_hz=1200.0, damping_ratio=0.02, gain=3.0),
            ModeSpec(frequency_hz=3500.0, damping_ratio=0.03, gain=2.0),
        ],
    )
    floor = NoiseFloorSpec(
        ambient_psd_m2_s4_per_hz=1e-5, tones=[ToneSpec(frequency_hz=2222.0, rms_m_s2=0.2)]
    )
    x = sensor_signal(np.zeros(int(32 * rate)), 4 * rate, true, floor, np.random.default_rng(7))
    x = resample(x, 4 * rate, rate)
    fit = fit_record(x, rate, FitSettings(band_hz=(150.0, 9000.0), n_modes=4))
    strong = [m for m in fit.path.modes if m.gain > 0.5]
    assert len(strong) == 2
    for found, want in zip(strong, true.modes, strict=True):
        assert found.frequency_hz == pytest.approx(want.frequency_hz, rel=0.02)
        assert found.damping_ratio == pytest.approx(want.damping_ratio, rel=0.25)
        assert found.gain == pytest.approx(want.gain, rel=0.25)
    assert fit.path.direct_cutoff_hz == pytest.approx(3000.0, rel=0.2)
    assert fit.floor.ambient_psd_m2_s4_per_hz == pytest.approx(1e-5, rel=0.2)
    tone = fit.floor.tones[0]
    assert tone.frequency_hz == pytest.approx(2222.0, abs=1.0)
    assert tone.rms_m_s2 == pytest.approx(0.2, rel=0.05)
    assert fit.residual_db < 1.0
    again = fit_record(x, rate, FitSettings(band_hz=(150.0, 9000.0), n_modes=4))
    assert again.path == fit.path and again.floor == fit.floor  # repeatable


def test_no_mode_is_fitted_far_above_the_band():
    """A strong mode at 11 kHz, above a 9 kHz fit band (the fan-end channel of the healthy
    CWRU record rises so at its band's top): only its skirt is in the band, so the fit may
    not follow it beyond 15 % above the band's top (10.35 kHz). Without that bound, the
    15 % a mode may move at each refit let it reach 13.7 kHz, above the record's own
    12 kHz Nyquist frequency."""
    from bearing_cli.calibrate import FREQUENCY_SPAN
    from bearing_cli.learn.windows import resample

    rate = 24_000.0
    true = SensorPathSpec(
        direct_cutoff_hz=3000.0,
        modes=[
            ModeSpec(frequency_hz=1200.0, damping_ratio=0.02, gain=3.0),
            ModeSpec(frequency_hz=11_000.0, damping_ratio=0.05, gain=10.0),
        ],
    )
    floor = NoiseFloorSpec(ambient_psd_m2_s4_per_hz=1e-5)
    x = sensor_signal(np.zeros(int(32 * rate)), 4 * rate, true, floor, np.random.default_rng(7))
    settings = FitSettings(band_hz=(150.0, 9000.0), n_modes=4)
    fit = fit_record(resample(x, 4 * rate, rate), rate, settings)
    top = max(m.frequency_hz for m in fit.path.modes)
    assert 9000.0 < top <= 9000.0 * (1 + FREQUENCY_SPAN) * (1 + 1e-9)


def test_calibrate_writes_a_rig_that_matches_the_healthy_excerpt(tmp_path):
    """`bearing calibrate` on 2 s of the healthy 48 kHz record: a valid scenario whose
    simulated healthy rig has the record's RMS within 20 % and its broadband spectrum
    within 4 dB RMS (the full 5 s record gives 3.1 dB, docs/sim2real.md)."""
    out = [tmp_path / "rig.yaml"]
    for path in out:
        result = CliRunner().invoke(
            app,
            ["calibrate", str(DATA / "cwru_097_de_excerpt.mat"), "--pins", str(PINS), "-o",
             str(path), "--priors", str(ROOT / "configs/sim2real/cwru_rig_priors.yaml"),
             "--simulate-s", "0.3"],
        )  # fmt: skip
        assert result.exit_code == 0, result.output
    scenario = load_scenario(out[0])
    assert scenario.sensor.channels == ["sensor.accel_y"]
    assert len(scenario.sensor.path.modes) >= 4
    text = result.output
    residual = float(text.split("fit residual")[1].split(":")[1].split("dB")[0])
    assert residual < 4.0
    rms = text.split("RMS: record ")[1]
    real, sim = float(rms.split(" ")[0]), float(rms.split("rig ")[1].split(" ")[0])
    assert sim == pytest.approx(real, rel=0.2)


def test_calibrate_refuses_a_fault_record(tmp_path):
    out = tmp_path / "rig.yaml"
    result = CliRunner().invoke(
        app,
        ["calibrate", str(DATA / "cwru_105_de_excerpt.mat"), "--pins", str(PINS), "-o", str(out)],
    )
    assert result.exit_code == 2
    assert "healthy records only" in result.output
    assert not out.exists()


def test_calibrate_refuses_an_output_it_cannot_write_before_fitting(tmp_path):
    """A directory as the output: one line, exit 2, before the record is even read (a
    fit takes tens of seconds; it used to fail only when writing)."""
    result = CliRunner().invoke(
        app,
        ["calibrate", str(DATA / "cwru_097_de_excerpt.mat"), "--pins", str(PINS), "-o",
         str(tmp_path)],
    )  # fmt: skip
    assert result.exit_code == 2, result.output
    assert "is a directory" in result.output and "calibrating" not in result.output
    assert list(tmp_path.iterdir()) == []
