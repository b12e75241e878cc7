"""Fault models in time integration: envelope lines, waviness selection rules, impact
scaling and the paper's two cases. Each run simulates 0.1 s or less of a 6003 at 530 Hz
under a fixed 200 N radial load (no unbalance, gravity off, noise free) unless it says
otherwise; the whole file takes about a minute on two cores.

Frequencies are judged against the *simulated* cage speed ``fc`` (``diagnostics``), as
ORACLES O2/O9 ask: Z fc for the outer race, Z (fs - fc) for the inner race. Ball spin
relative to the cage is taken as ``fc ro / rb`` (rolling without slip on the outer race,
which the traction law keeps to within its slip ratio of a few 1e-3 at these loads).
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


# --- local defects: impact rates (O9) --------------------------------------------------
def test_outer_race_defect_envelope_line_at_bpfo():
    """Envelope (4-20 kHz) line at Z x simulated cage speed within 1 % (O9), and 20 dB
    above the local envelope floor; its second harmonic too."""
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
    """A wider gap lets the ball fall further (O9: drop ~ w^2) and hit the far edge harder;
    a deeper (bottom-touching) gap likewise. Each step must raise the 4-20 kHz level by at
    least 20 % (the steps double the drop or the depth). The depths stay small: at 530 Hz
    the ball crosses a 1 mm gap in 44 us, too short to fall more than a few um under its
    ~100 N of centrifugal force and load, so depth stops mattering long before O9's 45 um
    static drop (measured: 1/2/4/12 um give 1.2/2.0/3.5/5.5 km/s^2)."""
    widths = [_impact_level(_run([_defect("outer_race", w)], 0.05)[0]) for w in (0.2, 0.5, 1.0)]
    assert widths[1] > 1.2 * widths[0] and widths[2] > 1.2 * widths[1]
    depths = [
        _impact_level(
            _run([_defect("outer_race", 1.0, depth_um=d, edge_radius_mm=0.0005)], 0.05)[0]
        )
        for d in (1, 2, 4)
    ]
    assert depths[1] > 1.2 * depths[0] and depths[2] > 1.2 * depths[1]


def test_zero_size_defect_is_the_healthy_signal(healthy):
    """Zero width (or depth) leaves the kernel arrays healthy, so the record is the healthy
    one to the last bit. (The limit w -> 0 with edge elements is *not* healthy: the Hertz
    constant of a small edge circle is well below the race's; README, Fault models.)"""
    x0, _ = _run([_defect("outer_race", 0.0)])
    np.testing.assert_array_equal(x0, healthy[0])
    x1, _ = _run([_defect("inner_race", 1.0, depth_um=0.0)])
    np.testing.assert_array_equal(x1, healthy[0])


# --- waviness selection rules (O6) ------------------------------------------------------
def _new_lines(x, healthy_x, factor, floor=1.0, top_hz=0.8 * FS / 2):
    """Spectral peaks (local maxima over +-2 bins) standing ``factor`` above the healthy
    spectrum (its largest value within +-2 bins) and above ``floor`` (m/s^2), below
    ``top_hz`` (default 40 kHz, the FIR's flat band): lines the fault adds."""
    f, s = amplitude_spectrum(x, FS)
    _, sh = amplitude_spectrum(healthy_x, FS)
    out = []
    top = int(np.searchsorted(f, top_hz))
    for i in range(2, min(len(s) - 2, top)):
        if s[i] == s[i - 2 : i + 3].max() and s[i] > factor * sh[i - 2 : i + 3].max():
            if s[i] > floor:
                out.append((f[i], s[i]))
    return f, out


def _off_lattice(lines, lattice, tol):
    lattice = np.asarray(lattice)
    return [(f, a) for f, a in lines if np.min(np.abs(lattice - f)) > tol]


def test_outer_race_waviness_of_order_z_plus_1_raises_the_z_fc_line(healthy):
    """O6: outer-race order k = Z + 1 = 11 gives radial vibration at Z fc. The line at Z x
    simulated fc (within 1.5 bins) must stand 5x above the healthy one (measured: 20 against
    1.3 m/s^2 at 2 um). The stricter "nothing else" does not hold for the outer race in
    this model above 12 kHz (README, Fault models); the lattice test below covers the band
    under it."""
    x, fc = _run([{"kind": "waviness", "surface": "outer_race", "amplitude_um": 2.0, "order": 11}])
    f, s = amplitude_spectrum(x, FS)
    _, sh = amplitude_spectrum(healthy[0], FS)
    i = int(np.argmin(np.abs(f - Z * fc)))
    assert s[i - 1 : i + 2].max() > 5 * sh[i - 2 : i + 3].max()


@pytest.mark.parametrize("order", [7, 11])
def test_inner_race_waviness_only_at_k_fs_minus_q_z_fc(order, healthy):
    """Rotating inner race of order k: lines only at |n k fs - q Z fc| (O6; n = 1 are the
    rule lines, |n| <= 6 the harmonics the Hertz nonlinearity makes), within 1.5 bins, for
    every line standing 10x (20 dB) over the healthy spectrum; the pockets' play (unequal
    ball spacing, O6's caveat) may add cage-rate sidebands (+-m fc, |m| <= 3) of those
    lines, at least 20 dB under the strongest. The O6 line (k = 11: k fs - Z fc = 3665 Hz;
    k = 7: k fs + Z fc = 5875 Hz) is among them."""
    x, fc = _run(
        [{"kind": "waviness", "surface": "inner_race", "amplitude_um": 0.5, "order": order}]
    )
    f, lines = _new_lines(x, healthy[0], 10.0)
    lattice = [abs(n * order * SHAFT - q * Z * fc) for n in range(-6, 7) for q in range(-30, 31)]
    assert lines, "the waviness adds no line"
    tol = 1.5 * f[1]
    off = _off_lattice(lines, lattice, tol)
    sidebands = [line + m * fc for line in lattice for m in (-3, -2, -1, 1, 2, 3)]
    assert _off_lattice(off, sidebands, tol) == []
    strongest = max(a for _, a in lines)
    assert all(a < 0.1 * strongest for _, a in off), off
    rule = order * SHAFT + (-1 if order == 11 else 1) * Z * fc  # 3665 / 5875 Hz (O6)
    assert min(abs(fl - rule) for fl, _ in lines) < tol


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
    (20 Hz), energy in 8-10 kHz (at least 10 % of the signal's power: the ring-on-support
    resonance at 8.5 kHz rings), and peaks of the order of 1e3 m/s^2 (between 300 and
    3e4: the paper's ~1500 m/s^2, within the factor of a few that its unknown support
    damping allows)."""
    sc, r = _paper("paper_unbalance_roughness", 0.05)
    assert r.label["fault_type"] == "outer+unbalance"
    assert r.label["fault_detail"] == "roughness+unbalance"
    x = r.signals["outer_ring.accel_y"]
    f, s = amplitude_spectrum(x, FS)
    f1, a1 = peak_near(f, s, 530, 40)
    assert abs(f1 - 530) < f[1]
    band = (f > 8000) & (f < 10000)
    assert np.sum(s[band] ** 2) > 0.1 * np.sum(s**2)
    assert 300 < np.abs(x).max() < 3e4


def test_paper_local_defect_case():
    """configs/paper_local_defect.yaml (50 ms): bursts every 1/BPFO = 0.43 ms that have not
    died out when the next arrives (the envelope's minimum between bursts stays above 10 %
    of its mean, the paper's Fig. 11), and an envelope line at Z x simulated cage speed
    within 1 % (2352 Hz less slip; the paper's 2384 Hz needs a contact angle, O2)."""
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


@pytest.mark.parametrize("order, amplitude_um", [(9, 2.0), (11, 2.0), (19, 0.2)])
def test_outer_race_waviness_lines_sit_on_the_cage_lattice(order, amplitude_um, healthy):
    """O6's exact statement for the fixed outer race: under a fixed load any order gives
    lines only at multiples of Z fc, and unequal ball spacing (the pockets' play) adds small
    sidebands at multiples of fc. Below 12 kHz, under the inner ring's resonance on the
    bearing (~13 kHz, O5) and the balls' radial modes (20-40 kHz), which every contact
    disturbance rings chaotically, every line the waviness adds (10x the healthy spectrum
    and > 1 m/s^2) must lie within 1.5 bins of a multiple of the simulated fc; the
    strongest on a multiple of Z fc, and those off the Z fc lattice at least 20 dB below
    it. (Orders away from qZ +- 1 at a large amplitude drive the ring resonances
    nonlinearly: hence 0.2 um for k = 19.)"""
    x, fc = _run(
        [
            {
                "kind": "waviness",
                "surface": "outer_race",
                "amplitude_um": amplitude_um,
                "order": order,
            }
        ]
    )
    f, lines = _new_lines(x, healthy[0], 10.0)
    lines = [(fl, a) for fl, a in lines if fl < 12_000]
    assert lines, "the waviness adds no line below 12 kHz"
    tol = 1.5 * f[1]
    cage_lattice = [m * fc for m in range(1, 80)]
    ball_pass = [q * Z * fc for q in range(1, 8)]
    assert _off_lattice(lines, cage_lattice, tol) == []
    main_f, main_a = max(lines, key=lambda line: line[1])
    assert min(abs(main_f - b) for b in ball_pass) <= tol
    for fl, a in _off_lattice(lines, ball_pass, tol):
        assert a < 0.1 * main_a, f"{fl:.0f} Hz at {a:.2f} against {main_a:.2f} m/s^2"


def _run_with_spin(faults):
    """Like ``_run``, also returning the simulated spin of ball 0 relative to the cage."""
    sc = scenario_from_dict(
        {
            "bearing": "6003",
            "operating": {
                "shaft_speed_hz": SHAFT,
                "radial_load_n": 200.0,
                "gravity": {"enabled": False},
            },
            "faults": faults,
            "sensor": {"sample_rate_hz": FS, "channels": ["outer_ring.accel_y", "ball0.spin_hz"]},
            "simulation": {"duration_s": 0.1, "warmup_s": 0.02},
        }
    )
    r = simulate(sc)
    fc = r.diagnostics.mean_cage_speed_hz
    # absolute spin runs against the orbit: relative to the cage it is |spin| + fc (O7)
    return r.signals["outer_ring.accel_y"], fc, abs(r.signals["ball0.spin_hz"].mean()) + fc


@pytest.mark.parametrize("order", [2, 4])
def test_ball_waviness_even_order_lines_at_k_fb_with_cage_sidebands(order, healthy):
    """O6, balls: an even order k on a ball changes its diameter k times per turn relative
    to the line of centres, so it excites k f_b (f_b: the simulated spin relative to the
    cage), with sidebands m f_c from its passage through the load zone once per cage turn
    (O6 lists k = 2: 2579.9 and 3012.8 Hz, k = 4: 5376.3 and 5809.2 Hz, i.e. k f_b -+ f_c;
    the exact statement is k f_b + m f_c for any m, as the load-zone passage is a sharp,
    harmonic-rich modulation). One wavy ball (0.2 um): every line it adds below 12 kHz (10x
    healthy, > 0.3 m/s^2) must lie within one bin of |n k f_b + m f_c| (n = 1, 2, |m| <=
    30: the lattice covers a fifth of the band, so 10-20 lines landing on it by chance is
    out of the question), and the strongest within one f_c of k f_b."""
    x, fc, fb = _run_with_spin(
        [
            {
                "kind": "waviness",
                "surface": "ball",
                "ball_index": 0,
                "amplitude_um": 0.2,
                "order": order,
            }
        ]
    )
    f, lines = _new_lines(x, healthy[0], 10.0, floor=0.3, top_hz=12_000)
    assert lines, "the waviness adds no line"
    lattice = [abs(n * order * fb + m * fc) for n in (1, 2) for m in range(-30, 31)]
    assert _off_lattice(lines, lattice, f[1]) == []
    main_f, _ = max(lines, key=lambda line: line[1])
    assert abs(main_f - order * fb) <= fc + 1.5 * f[1]


def test_ball_waviness_odd_order_adds_nothing(healthy):
    """O6: odd ball orders leave the ball's diameter constant, so they give no radial
    vibration. Order 3 at the amplitude that makes order 2 add a 1.7 m/s^2 line (0.2 um)
    must add no line 10x over healthy above 0.3 m/s^2 below 12 kHz."""
    x, _, _ = _run_with_spin(
        [{"kind": "waviness", "surface": "ball", "ball_index": 0, "amplitude_um": 0.2, "order": 3}]
    )
    _, added = _new_lines(x, healthy[0], 10.0, floor=0.3, top_hz=12_000)
    assert added == []
