"""``simulation.acceleration: averaged``: accelerations that count every impulse and do not
fold what lies above the integrator's output rate into the record.

A sampled acceleration (force over mass at each instant of ``oversampling x
sample_rate``) aliases the motion's content above half that rate: on the CWRU rig at
12 kHz (48 kHz before the FIR) the balls' contact modes and the edge impacts. The averaged
one is the fourth-order central second difference of the recorded displacement
(``simulation.averaged_acceleration``), i.e. the true acceleration averaged over +-2
instants. These tests check the stencil against closed forms and, on a simulated
trajectory, that the averaged record does not move with the recording rate where the
sampled one does.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import signal

from bearing_cli.channels import DERIVATIVE, STATE, observable
from bearing_cli.scenario import scenario_from_dict
from bearing_cli.simulation import (
    STENCIL_HALF_WIDTH,
    averaged_acceleration,
    build_model,
    decimate_record,
    integrate_model,
    recording_pad,
    simulate,
)

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


@pytest.mark.parametrize("theta", [0.05, 0.3, 1.0, 2.5, 2 * math.pi, 4 * math.pi - 0.01])
def test_stencil_gain_is_its_closed_form(theta):
    """A displacement tone ``sin(w t)`` gives ``-w^2 R sin(w t)`` with ``R(theta) = (30 - 32
    cos theta + 2 cos 2 theta) / (12 theta^2)``, ``theta = w dt`` (``1 - theta^4 / 90`` for
    small ``theta``, 0 at multiples of ``2 pi``, i.e. at multiples of the sampling rate, whose
    point samples would fold onto DC). Tolerance 1e-9 of the amplitude: rounding only."""
    dt = 1e-5
    w = theta / dt
    t = np.arange(64) * dt
    a = averaged_acceleration(np.sin(w * t), dt)
    gain = (30 - 32 * math.cos(theta) + 2 * math.cos(2 * theta)) / (12 * theta**2)
    np.testing.assert_allclose(a, -(w**2) * gain * np.sin(w * t[2:-2]), atol=1e-9 * w**2)
    if theta < 0.5:
        assert abs(gain - (1 - theta**4 / 90)) < theta**6 / 1000


@pytest.mark.parametrize("t_impulse", [0.0, 0.3e-5, 0.5e-5, 0.99e-5])
def test_an_impulse_is_counted_with_its_whole_area(t_impulse):
    """A velocity jump of 2 m/s (an impact shorter than any step) at any time between two
    instants: the averaged accelerations times ``dt`` add up to the jump (the stencil
    telescopes), to rounding; a point sample of the acceleration would see nothing."""
    dt = 1e-5
    t = (np.arange(40) - 20) * dt
    x = 2.0 * np.maximum(t - t_impulse, 0.0)
    a = averaged_acceleration(x, dt)
    assert abs(a.sum() * dt - 2.0) < 1e-9
    assert np.all(np.abs(a[:5]) < 1e-6) and np.all(np.abs(a[-5:]) < 1e-6)  # local: +-2 dt


def test_a_tone_just_below_the_integrator_rate_stays_out_of_the_record():
    """Oversampling 4 at 12 kHz: a displacement tone at 48 kHz - 30 Hz folds onto 30 Hz, the
    shaft line's place, at full amplitude when its acceleration is point-sampled; averaged,
    it arrives ``R = (30 / 48000)^2 = -124 dB`` down. Asserted: below -100 dB, against the
    sampled path's > -1 dB (the same FIR after both)."""
    fs, q = 12_000.0, 4
    fs_int = fs * q
    n_out = 6000
    pad = recording_pad(q) + STENCIL_HALF_WIDTH
    t = (np.arange(n_out * q + 2 * pad) - pad) / fs_int
    f = fs_int - 30.0
    w = 2 * np.pi * f
    x = np.sin(w * t) / w**2  # acceleration amplitude 1
    averaged = decimate_record(averaged_acceleration(x, 1 / fs_int), q, n_out)
    sampled = decimate_record(-np.sin(w * t[2:-2]), q, n_out)

    def at_30_hz(y):
        k = np.arange(n_out) / fs
        basis = np.stack([np.sin(2 * np.pi * 30 * k), np.cos(2 * np.pi * 30 * k)], 1)
        coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
        return 20 * math.log10(math.hypot(*coef) + 1e-300)

    assert at_30_hz(averaged) < -100
    assert at_30_hz(sampled) > -1


def _cwru_outer_defect(duration_s=0.5, acceleration="sampled"):
    data = yaml.safe_load((CONFIGS / "cwru_6205_1797rpm.yaml").read_text())
    data.pop("sweep")
    data["faults"] = [
        {"kind": "local_defect", "surface": "outer_race", "position_deg": 270, "width_mm": 0.1778}
    ]
    data["simulation"].update(duration_s=duration_s, acceleration=acceleration)
    data["sensor"]["noise"] = {"accel_rms_m_s2": 0.0}
    return scenario_from_dict(data, "cwru outer defect")


def _band_db(a, b, fs, lo, hi):
    f, pa = signal.welch(a, fs, nperseg=1024)
    _, pb = signal.welch(b, fs, nperseg=1024)
    band = (f >= lo) & (f < hi)
    return 10 * math.log10(pa[band].sum() / pb[band].sum())


def test_averaged_record_does_not_move_with_the_rate_where_the_sampled_one_aliases():
    """The CWRU rig at 12 kHz with the 0.18 mm outer-race defect, one trajectory recorded at
    16 x 12 kHz; from those samples, the records oversampling 4 makes (every 4th instant)
    and 16 makes, sampled and averaged. Averaged, 4 and 16 agree within 0.5 dB in the
    20-1000 Hz band and 0.1 dB at 1-5 kHz (scripts/aliasing.py measured <= 0.02 dB against
    32 on four runs of the config). Sampled at 4, the low band reads > 10 dB too high
    (measured +19 to +61 dB): the edge impacts and the balls' modes folded into it."""
    sc = _cwru_outer_defect()
    model = build_model(sc)
    fs, q_ref = sc.sensor.sample_rate_hz, 16
    fs_int = fs * q_ref
    kind, vel, _ = observable("outer_ring.accel_y", model.layout)
    assert kind == DERIVATIVE
    margin = (recording_pad(4) + STENCIL_HALF_WIDTH) * (q_ref // 4)
    n_out = int(round(sc.simulation.duration_s * fs))
    n = n_out * q_ref + 2 * margin
    t0 = sc.simulation.warmup_s - margin / fs_int
    raw = integrate_model(
        model,
        t0 + (n - 1) / fs_int,
        t0,
        1 / fs_int,
        n,
        np.array([STATE, DERIVATIVE]),
        np.array([vel - model.layout.n_dof, vel]),
    )

    def record(q, averaged):
        step = q_ref // q
        pad = recording_pad(q) + (STENCIL_HALF_WIDTH if averaged else 0)
        take = np.arange(margin - pad * step, margin + (n_out * q + pad) * step, step)
        if averaged:
            return decimate_record(
                averaged_acceleration(raw.values[take, 0], step / fs_int), q, n_out
            )
        return decimate_record(raw.values[take, 1], q, n_out)

    reference = record(16, True)
    averaged_4 = record(4, True)
    sampled_4 = record(4, False)
    assert abs(_band_db(averaged_4, reference, fs, 20, 1000)) < 0.5
    assert abs(_band_db(averaged_4, reference, fs, 1000, 5000)) < 0.1
    assert _band_db(sampled_4, reference, fs, 20, 1000) > 10


def test_simulate_averaged_needs_no_kernel_evaluation_at_the_recording_instants():
    """``acceleration: averaged`` records displacements only, so the integrator evaluates no
    right-hand side at the 4 x 12 kHz recording instants: the run takes at least 80 % of
    their number fewer evaluations than the sampled run (the two trajectories differ by
    the stencil's two extra instants at each end, which moves the step count by far less),
    and its record has the sampled one's length and time base."""
    a = simulate(_cwru_outer_defect(0.1, "sampled"))
    b = simulate(_cwru_outer_defect(0.1, "averaged"))
    instants = 4 * 12_000 * 0.1  # the record's instants at the integrator rate
    assert a.diagnostics.rhs_evaluations - b.diagnostics.rhs_evaluations > 0.8 * instants
    assert a.time_s.shape == b.time_s.shape and np.array_equal(a.time_s, b.time_s)
    for name in a.signals:
        assert np.isfinite(b.signals[name]).all()
        assert 0.5 < np.std(b.signals[name]) / np.std(a.signals[name]) < 2.0
