"""Fault models in time integration: envelope lines, impact scaling and the paper's two
cases (the waviness selection rules are in ``test_waviness``). Each run simulates 0.1 s or
less of a 6003 at 530 Hz under a fixed 200 N radial load (no unbalance, gravity off, noise
free) unless it says otherwise.

Frequencies are judged against the *simulated* cage speed ``fc`` (``diagnostics``), as the
kinematics ask (Randall & Antoni 2011, MSSP 25:485): Z fc for the outer race, Z (fs - fc)
for the inner race. Ball spin relative to the cage is taken as ``fc ro / rb`` (rolling
without slip on the outer race, which the traction law keeps to within its slip ratio of a
few 1e-3 at these loads).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from bearing_cli.geometry import lookup_bearing
from bearing_cli.scenario import load_scenario, scenario_from_dict
from bearing_cli.simulation import simulate
from bearing_cli.surfaces import amplitude_spectrum, envelope_spectrum, peak_near

G = lookup_bearing("6003")
FS = 100_000.0
SHAFT = 530.0
Z = G.n_balls


def _run(faults, duration=0.1, load=200.0, channel="outer_ring.accel_y"):
    sc = scenario_from_dict(
        {
            "bearing": "6003",
            "operating": {
                "shaft_speed_hz": SHAFT,
                "radial_load_n": load,
                "gravity": {"enabled": False},
            },
            "faults": faults,
            "sensor": {"sample_rate_hz": FS, "channels": [channel]},
            "simulation": {"duration_s": duration, "warmup_s": 0.02},
        }
    )
    r = simulate(sc)
    return r.signals[channel], r.diagnostics.mean_cage_speed_hz


@pytest.fixture(scope="module")
def healthy():
    return _run([])


def _defect(surface, width_mm=0.5, **extra):
    entry = {
        "kind": "local_defect",
        "surface": surface,
        "width_mm": width_mm,
        "position_deg": 270 if surface == "outer_race" else 0,
    }
    if surface == "ball":
        entry["ball_index"] = 0
    entry.update(extra)
    return entry


def _line(freqs, env, f0, bin_hz):
    """Interpolated peak within 3 bins of ``f0`` and its height over the median envelope
    level of the surrounding +-300 Hz (the local floor)."""
    f, a = peak_near(freqs, env, f0, 3 * bin_hz)
    near = np.abs(freqs - f0) < 300
    return f, a / np.median(env[near])


# --- local defects: impact rates (Randall & Antoni 2011) -------------------------------
def test_outer_race_defect_envelope_line_at_bpfo():
    """Envelope (4-20 kHz) line at Z x simulated cage speed within 1 % (docs/model.md §10),
    and 20 dB above the local envelope floor; its second harmonic too."""
    x, fc = _run([_defect("outer_race")])
    f, env = envelope_spectrum(x, FS, (4000, 20000))
    for q in (1, 2):
        f0, snr = _line(f, env, q * Z * fc, f[1])
        assert abs(f0 / (q * Z * fc) - 1) < 0.01
        assert snr > 10


def test_inner_race_defect_bpfi_with_shaft_sidebands():
    """Line at BPFI = Z (fs - fc) within 1 %, and sidebands at BPFI +- fs within one bin
    (10 Hz for 0.1 s): the defect turns through the fixed load zone once per revolution."""
    x, fc = _run([_defect("inner_race")])
    f, env = envelope_spectrum(x, FS, (4000, 20000))
    bpfi = Z * (SHAFT - fc)
    f0, snr = _line(f, env, bpfi, f[1])
    assert abs(f0 / bpfi - 1) < 0.01 and snr > 10
    for side in (-SHAFT, SHAFT):
        f1, snr1 = _line(f, env, bpfi + side, f[1])
        assert abs(f1 - (bpfi + side)) < f[1]
        assert snr1 > 10


def test_ball_defect_two_bsf_with_cage_sidebands():
    """Line at 2 x BSF (the defect meets both races once per ball revolution relative to the
    cage) within 1 %, with sidebands at +- fc within one bin: the ball carries its defect
    round the load zone at the cage rate."""
    x, fc = _run([_defect("ball")])
    f, env = envelope_spectrum(x, FS, (4000, 20000))
    bsf = fc * G.outer_race_radius_m / G.ball_radius_m
    f0, snr = _line(f, env, 2 * bsf, f[1])
    assert abs(f0 / (2 * bsf) - 1) < 0.01 and snr > 10
    for side in (-fc, fc):
        f1, snr1 = _line(f, env, 2 * bsf + side, f[1])
        assert abs(f1 - (2 * bsf + side)) < 1.5 * f[1]
        assert snr1 > 10


def _impact_level(x):
    """RMS of the 4-20 kHz band, where the impacts ring the outer ring and the balls."""
    sos = signal.butter(6, (4000, 20000), btype="bandpass", fs=FS, output="sos")
    return float(np.std(signal.sosfiltfilt(sos, x)))


def test_impacts_grow_with_width_and_depth():
    """A wider gap lets the ball fall further and hit the far edge harder; a deeper
    (bottom-touching) gap likewise. The 4-20 kHz level must grow at each step by the ratio
    the model shows, within 10 %: over 5 perturbed starts (warm-ups 0.7 ms apart) the
    ratios are 2.59 +- 0.01 (w 0.2 -> 0.5 mm), 1.95 +- 0.003 (0.5 -> 1 mm), 1.84 +- 0.002
    (depth 1 -> 2 um) and 1.85 +- 0.002 (2 -> 4 um): these are converged statistics, and
    10 % leaves room for the numerics while a change of the impact physics (a contact law
    or a geometry term off by a power) moves them more. Each must also stay below what the
    static geometry would give (docs/model.md §10: the drop grows as w^2, ratios 6.25 and
    4; a depth ratio of 2): at 530 Hz the ball crosses a 1 mm gap in 44 us, too short to
    fall the whole drop, so the level grows less than the geometry."""
    widths = [_impact_level(_run([_defect("outer_race", w)], 0.05)[0]) for w in (0.2, 0.5, 1.0)]
    depths = [
        _impact_level(
            _run([_defect("outer_race", 1.0, depth_um=d, edge_radius_mm=0.0005)], 0.05)[0]
        )
        for d in (1, 2, 4)
    ]
    ratios = [widths[1] / widths[0], widths[2] / widths[1], depths[1] / depths[0]]
    ratios.append(depths[2] / depths[1])
    print("level ratios", ", ".join(f"{r:.3f}" for r in ratios))
    for ratio, measured, ceiling in zip(
        ratios, (2.59, 1.95, 1.84, 1.85), (6.25, 4.0, 2.0, 2.0), strict=True
    ):
        assert ratio == pytest.approx(measured, rel=0.1)
        assert ratio < ceiling


def test_zero_size_defect_is_the_healthy_signal(healthy):
    """Zero width (or depth) leaves the kernel arrays healthy, so the record is the healthy
    one to the last bit. (The limit w -> 0 with edge elements is *not* healthy: the Hertz
    constant of a small edge circle is well below the race's; docs/validation.md, Known limits.)"""
    x0, _ = _run([_defect("outer_race", 0.0)])
    np.testing.assert_array_equal(x0, healthy[0])
    x1, _ = _run([_defect("inner_race", 1.0, depth_um=0.0)])
    np.testing.assert_array_equal(x1, healthy[0])


# --- the paper's two cases ------------------------------------------------------------
def _paper(name, duration):
    sc = load_scenario(f"configs/{name}.yaml")
    sc = sc.model_copy(
        update={"simulation": sc.simulation.model_copy(update={"duration_s": duration})}
    )
    r = simulate(sc)
    return sc, r


def test_paper_unbalance_roughness_case():
    """configs/paper_unbalance_roughness.yaml (50 ms): the 1x line at 530 Hz within one bin
    (20 Hz) at 18 m/s^2 within 10 % (5 seeds of the roughness: 17.8-18.1; the linear 2-DOF
    estimate of a 100 N unbalance on this support is 19.7 m/s^2, docs/model.md §9), energy
    in 8-10 kHz
    (at least 10 % of the signal's power: the ring-on-support resonance at 8.5 kHz rings;
    5 seeds: 15.5-21.9 %), and peaks between 3 and 20 km/s^2: half the smallest and twice
    the largest of 5 seeds (6.0-10.1 km/s^2, the roughness realisation sets them). The
    paper reports peaks of about 1500 m/s^2: this model's are 4-7 times higher
    (docs/validation.md), a known difference this test pins rather than hides."""
    sc, r = _paper("paper_unbalance_roughness", 0.05)
    assert r.label["fault_type"] == "outer+unbalance"
    assert r.label["fault_detail"] == "roughness+unbalance"
    x = r.signals["outer_ring.accel_y"]
    f, s = amplitude_spectrum(x, FS)
    f1, a1 = peak_near(f, s, 530, 40)
    print(f"1x {a1:.2f} m/s^2, peak {np.abs(x).max():.0f} m/s^2")
    assert abs(f1 - 530) < f[1]
    assert a1 == pytest.approx(18.0, rel=0.1)
    band = (f > 8000) & (f < 10000)
    assert np.sum(s[band] ** 2) > 0.1 * np.sum(s**2)
    assert 3e3 < np.abs(x).max() < 2e4


def test_paper_local_defect_case():
    """configs/paper_local_defect.yaml (50 ms): bursts every 1/BPFO = 0.43 ms that have not
    died out when the next arrives (the envelope's minimum between bursts stays above 10 %
    of its mean, the paper's Fig. 11), and an envelope line at Z x simulated cage speed
    within 1 % (2352 Hz less slip; the paper's 2384 Hz needs a contact angle, docs/model.md §2)."""
    sc, r = _paper("paper_local_defect", 0.05)
    assert r.label["fault_type"] == "outer+unbalance"
    x = r.signals["outer_ring.accel_y"]
    fc = r.diagnostics.mean_cage_speed_hz
    f, env = envelope_spectrum(x, FS, (4000, 20000))
    f0, snr = _line(f, env, Z * fc, f[1])
    assert abs(f0 / (Z * fc) - 1) < 0.01 and snr > 10
    assert 1 / (Z * fc) == pytest.approx(0.425e-3, rel=0.02)
    sos = signal.butter(6, (4000, 20000), btype="bandpass", fs=FS, output="sos")
    e = np.abs(signal.hilbert(signal.sosfiltfilt(sos, x)))
    period = int(round(FS / (Z * fc)))
    mins = [e[k : k + period].min() for k in range(0, e.size - period, period)]
    assert np.median(mins) > 0.1 * e.mean()
