"""The housing body (outer ring -> housing -> ground) and the sensor channels on it."""

from __future__ import annotations

import copy
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import find_peaks

from bearing_cli.channels import DERIVATIVE, STATE
from bearing_cli.housing import chain_frequencies_hz
from bearing_cli.scenario import ScenarioError, scenario_from_dict
from bearing_cli.simulation import (
    build_model,
    integrate_model,
    rhs_python,
    simulate,
    simulate_model,
)

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

import paper_records  # noqa: E402

HOUSING = {
    "mass_kg": 2.0,
    "inertia_kg_m2": 0.01,
    "support": {
        "stiffness_x_n_per_m": 2e7,
        "stiffness_y_n_per_m": 2e7,
        "stiffness_rot_n_m_per_rad": 1e4,
        "damping_x_n_s_per_m": 200.0,
        "damping_y_n_s_per_m": 200.0,
        "damping_rot_n_m_s_per_rad": 1.0,
    },
}
BASE = {
    "bearing": "6205-2RS",
    "operating": {"shaft_speed_hz": 29.95, "radial_load_n": 300},
    "structure": {"housing": HOUSING},
    "sensor": {"sample_rate_hz": 12000, "channels": ["housing.accel_y", "sensor.accel_y"]},
    "simulation": {"duration_s": 0.02, "warmup_s": 0.01},
}


def _scenario(**changes):
    data = copy.deepcopy(BASE)
    for path, value in changes.items():
        node = data
        keys = path.split(".")
        for key in keys[:-1]:
            node = node.setdefault(key, {})
        node[keys[-1]] = value
    return scenario_from_dict(data)


def test_static_start_is_an_equilibrium_of_ring_and_housing():
    """Series springs: with the ring on k_o to the housing and the housing on k_h to
    ground, the quasi-static start must leave both at rest under 300 N and gravity
    (residual forces below 1e-3 N on a 2 kg housing: 5e-4 m/s^2)."""
    model = build_model(_scenario())
    dydt = rhs_python(model)(0.0, model.y0)
    lay = model.layout
    for k in range(2):
        h = lay.vel(lay.housing_body, k)
        assert abs(dydt[h]) < 5e-4
    assert model.y0[lay.pos(lay.housing_body, 1)] < 0  # sags under the load, downwards


def _free_decay(model, rate_hz=20_000.0, n=2000):
    """The housing's x, 0.1 s of free vibration from ``model``'s start displaced 2 um in x
    together with the outer ring."""
    lay = model.layout
    for body in (lay.housing_body, 1):
        model.y0[lay.pos(body, 0)] += 2e-6
    raw = integrate_model(
        model,
        (n - 1) / rate_hz,
        0.0,
        1.0 / rate_hz,
        n,
        np.array([STATE]),
        np.array([lay.pos(lay.housing_body, 0)]),
    )
    return raw.values[:, 0]


def test_housing_on_its_support_rings_at_the_chain_frequency():
    """Free vibration of the housing, displaced 2 um together with the outer ring, no load
    or gravity, from twelve independent starts (``tests/starts.py``): the lower natural
    frequency of ring (m_o on k_o) -> housing (m_h on k_h) -> ground, det(K - w^2 M) = 0,
    within 1 % in every start: the balls, loose in the clearance, may drag at most their
    18 g along (0.45 % in frequency on 2.06 kg) and the FFT peak is interpolated to 0.1 %
    over 0.1 s. The decay of the peaks between 20 and 100 ms gives c_h / (2 sqrt(k_h m))
    within 10 % on the mean over the starts: before 20 ms the ring, displaced with the
    housing, settles on the balls (a 2.7x faster decay), after 100 ms the amplitude
    (~5 nm) nears the floor the rattling balls leave (~1 nm); in between one start's
    estimate scatters by 10 % (12 starts measured, mean 1.001 of the closed form), so the
    mean of twelve has a standard error of ~3 % and the bound is 3.4 of them."""
    from starts import independent_start

    sc = _scenario(
        **{
            "operating.radial_load_n": 0.0,
            "operating.gravity": {"enabled": False},
            "operating.shaft_speed_hz": 5.0,
        }
    )
    rate = 20_000.0
    model = build_model(sc)
    lay = model.layout
    k_h = HOUSING["support"]["stiffness_x_n_per_m"]
    m_ring = model.params.bodies.mass[lay.pos(1, 0)]
    k_ring = model.params.bodies.support_stiffness[lay.pos(1, 0)]
    f_low = chain_frequencies_hz(m_ring, k_ring, HOUSING["mass_kg"], k_h)[0]
    m_total = HOUSING["mass_kg"] + m_ring
    zeta = HOUSING["support"]["damping_x_n_s_per_m"] / (2 * np.sqrt(k_h * m_total))
    ratios = []
    for start in range(12):
        x = _free_decay(independent_start(build_model(sc), (7, start)), rate)
        n = x.size
        spectrum = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(n), 32 * n))
        freq = np.fft.rfftfreq(32 * n, 1.0 / rate)
        assert freq[np.argmax(spectrum)] == pytest.approx(f_low, rel=0.01)
        peaks, _ = find_peaks(x, distance=int(0.8 * rate / f_low))
        peaks = peaks[peaks >= 0.02 * rate]
        slope = np.polyfit(peaks / rate, np.log(x[peaks]), 1)[0]
        ratios.append(-slope / (2 * np.pi * f_low) / zeta)
    assert np.mean(ratios) == pytest.approx(1.0, rel=0.1)


def test_sensor_channel_is_the_housing_acceleration_times_the_gain():
    """No modes, no noise: sensor = G d a_h exactly (the same FIR acts on both)."""
    sc = _scenario(**{"sensor.path": {"gain": 2.5, "direct_gain": 0.8}})
    result = simulate(sc)
    housing = result.signals["housing.accel_y"]
    np.testing.assert_allclose(result.signals["sensor.accel_y"], 2.0 * housing, rtol=1e-12)
    assert np.std(housing) > 0


def test_housing_channels_record_in_outer_only_mode():
    """The recording evaluates only the outer ring's forces when it can; the housing's
    acceleration must then be exact too: compare with a record that also asks for the
    inner ring (full evaluation), 1e-9 relative."""
    only = simulate(_scenario()).signals["housing.accel_y"]
    full = simulate(
        _scenario(**{"sensor.channels": ["housing.accel_y", "inner_ring.accel_y"]})
    ).signals["housing.accel_y"]
    np.testing.assert_allclose(only, full, rtol=1e-9, atol=1e-9 * np.abs(full).max())


def test_old_configs_keep_their_records():
    """The paper cases, 1 ms each from their pinned starts, against the records in
    tests/data (scripts/paper_records.py; tests/data/README.md says when they were made and
    why). A change of the model, the integrator or the recording path shows at once in the
    accelerations. The start is pinned so that the quasi-static solver's last bits (scipy,
    BLAS) cannot differ, and 1 ms is short of the chaos (an e-fold every ~0.3 ms). What
    another CPU's or libm's rounding can do was measured by moving the start by 1e-15
    relative: the healthy and roughness records move by ~1e-10 of their peak (allowed:
    1e-7), the local defect's, at rtol 1e-9, by ~5e-5 (allowed: 1e-3; a defect crossed in
    other steps), far below what any change of the model moves them by."""
    reference = np.load(ROOT / "tests" / "data" / "paper_cases_1ms.npz")
    for case in paper_records.CASES:
        model = build_model(paper_records.short_scenario(case))
        model.y0[:] = reference[f"{case}/y0"]
        result = simulate_model(model)
        tolerance = 1e-3 if case == "paper_local_defect" else 1e-7
        for name, values in result.signals.items():
            ref = reference[f"{case}/{name}"]
            np.testing.assert_allclose(values, ref, rtol=0.0, atol=tolerance * np.abs(ref).max())


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"structure": {}}, "need a housing"),
        (
            {"sensor.path": {"modes": [{"frequency_hz": 30000, "damping_ratio": 0.05, "gain": 1}]}},
            "modes.0.frequency_hz",
        ),
        (
            {"structure.housing.support": {"stiffness_x_n_per_m": 0.0, "stiffness_y_n_per_m": 1e7}},
            "stiffness_x_n_per_m",
        ),
        (
            {"sensor.path": {"modes": [{"frequency_hz": 3000, "damping_ratio": 1.5, "gain": 1}]}},
            "damping_ratio",
        ),
    ],
)
def test_bad_housing_or_path_is_refused_naming_the_field(changes, field):
    with pytest.raises(ScenarioError, match=field):
        _scenario(**changes)


def test_housing_observables_are_derivatives_and_states():
    from bearing_cli.channels import observable

    lay = build_model(_scenario()).layout
    assert observable("housing.accel_x", lay) == (DERIVATIVE, lay.vel(lay.housing_body, 0), 1.0)
    assert observable("housing.disp_y", lay) == (STATE, lay.pos(lay.housing_body, 1), 1.0)
    assert observable("sensor.accel_y", lay) == observable("housing.accel_y", lay)


def test_chain_frequencies_are_the_roots_of_the_two_mass_determinant():
    """Ring (m_o on k_o) -> housing (m_h on k_h) -> ground: ``det(K - w^2 M) = 0`` is
    ``m_o m_h w^4 - (k_o m_h + (k_o + k_h) m_o) w^2 + k_o k_h = 0``, solved in closed form;
    a housing far stiffer than the ring's support leaves the ring alone on ``k_o``."""
    m_o, k_o, m_h, k_h = 0.13, 2.0e8, 2.06, 5.0e7
    b = k_o * m_h + (k_o + k_h) * m_o
    disc = math.sqrt(b * b - 4 * m_o * m_h * k_o * k_h)
    w2 = np.array([(b - disc), (b + disc)]) / (2 * m_o * m_h)
    expected = np.sqrt(w2) / (2 * np.pi)
    assert chain_frequencies_hz(m_o, k_o, m_h, k_h) == pytest.approx(expected, rel=1e-12)
    stiff = chain_frequencies_hz(m_o, k_o, m_h, 1e6 * k_o)[0]
    assert stiff == pytest.approx(math.sqrt(k_o / m_o) / (2 * np.pi), rel=1e-5)
