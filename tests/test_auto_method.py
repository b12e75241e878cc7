"""``simulation.method``, ``simulation.rtol`` and ``simulation.acceleration`` at ``auto``,
the defaults: the integrator, its tolerance and the acceleration recording measured best
for the band the sensor records (docs/integrators.md, "The default: by the recorded band"),
resolved run by run, and in a run's identity only where they change the run.

What the choice rests on is measured by scripts/method_agreement_cwru.py (two seed
families of 12 independent starts, docs/integrators.md) and tested elsewhere: ark436l2sa
with averaged accelerations agreeing with dopri5 on the CWRU rig at 12 kHz
(tests/test_method_agreement.py, tests/test_imex.py), averaged records counting every
impulse where sampled ones alias (tests/test_averaged_acceleration.py), dopri5 the
reference of every paper case. These tests hold the rule and the identities that datasets
rely on.
"""

from __future__ import annotations

import pytest

from bearing_cli.identity import run_id_of
from bearing_cli.scenario import Scenario, ScenarioError, scenario_from_dict
from bearing_cli.simulation import simulate
from bearing_cli.simulation_spec import (
    IMEX_AT_DEFAULT_RTOL_UP_TO_SAMPLE_RATE_HZ,
    IMEX_UP_TO_SAMPLE_RATE_HZ,
)
from bearing_cli.sweep import expand


def _scenario(rate_hz: float, **simulation) -> Scenario:
    return Scenario.model_validate(
        {
            "bearing": "6205-2RS",
            "operating": {"shaft_speed_hz": 29.95, "radial_load_n": 300},
            "sensor": {"sample_rate_hz": rate_hz},
            "simulation": {"duration_s": 0.1, **simulation},
        }
    )


ARK_DEFAULT_RTOL_UP_TO = IMEX_AT_DEFAULT_RTOL_UP_TO_SAMPLE_RATE_HZ


@pytest.mark.parametrize(
    ("rate_hz", "method", "rtol", "acceleration"),
    [
        (8_000, "ark436l2sa", 1e-4, "averaged"),
        (ARK_DEFAULT_RTOL_UP_TO, "ark436l2sa", 1e-4, "averaged"),
        (ARK_DEFAULT_RTOL_UP_TO + 1, "ark436l2sa", 1e-5, "averaged"),
        (24_000, "ark436l2sa", 1e-5, "averaged"),
        (IMEX_UP_TO_SAMPLE_RATE_HZ, "ark436l2sa", 1e-5, "averaged"),
        (IMEX_UP_TO_SAMPLE_RATE_HZ + 1, "dopri5", 1e-4, "averaged"),
        (100_000, "dopri5", 1e-4, "averaged"),
    ],
)
def test_auto_takes_the_measured_choice_for_the_sensor_rate(rate_hz, method, rtol, acceleration):
    sc = _scenario(rate_hz)
    assert (sc.simulation.method, sc.simulation.rtol, sc.simulation.acceleration) == ("auto",) * 3
    resolved = (sc.integrator_method, sc.integration_rtol, sc.acceleration_recording)
    assert resolved == (method, rtol, acceleration)


def test_a_method_or_recording_that_is_set_is_taken_as_set():
    sc = _scenario(12_000, method="dopri5", acceleration="sampled")
    assert (sc.integrator_method, sc.acceleration_recording) == ("dopri5", "sampled")
    sc = _scenario(100_000, method="ark436l2sa")
    assert (sc.integrator_method, sc.acceleration_recording) == ("ark436l2sa", "averaged")
    sc = _scenario(100_000, acceleration="sampled")
    assert (sc.integrator_method, sc.acceleration_recording) == ("dopri5", "sampled")
    sc = _scenario(12_000, method="ros34pw2")
    assert (sc.integrator_method, sc.acceleration_recording) == ("ros34pw2", "averaged")
    sc = _scenario(48_000, acceleration="sampled")
    assert (sc.integrator_method, sc.acceleration_recording) == ("ark436l2sa", "sampled")


def test_the_tolerance_auto_takes_follows_the_method():
    """ark436l2sa needs rtol 1e-5 above a 12 kHz sensor (at 1e-4 a defect's in-band RMS reads
    0.5-1 % high there, docs/integrators.md), wherever it is chosen; every other method and
    ark436l2sa at 12 kHz or below take 1e-4; a number that is set is taken as set."""
    assert _scenario(100_000, method="ark436l2sa").integration_rtol == 1e-5
    assert _scenario(24_000, method="dopri5").integration_rtol == 1e-4
    assert _scenario(24_000, method="ros34pw2").integration_rtol == 1e-4
    assert _scenario(12_000, method="ark436l2sa").integration_rtol == 1e-4
    assert _scenario(24_000, rtol=1e-4).integration_rtol == 1e-4
    assert _scenario(100_000, rtol=3e-6).integration_rtol == 3e-6


# Ids of runs ``auto`` leaves as they were: they must not move, or a resumed dataset would
# be simulated again. The 12 kHz ones since session 12 (main 68b2ebf; auto's tolerance there
# is 1e-4); those above 48 kHz since session 15, when ``auto`` began to average the
# accelerations there too (their ids before: ``IDS_SAMPLED_ABOVE_48K``).
PINNED_IDS = {
    (100_000, ()): "9387f2a9399d18ff",
    (100_000, (("method", "dopri5"),)): "9387f2a9399d18ff",
    (100_000, (("rtol", 1e-4),)): "9387f2a9399d18ff",
    (48_001, ()): "ab027583eab6466c",
    (100_000, (("method", "dopri5"), ("acceleration", "sampled"))): "1b4342c4946cf0f3",
    (12_000, ()): "027a4cda0f2c2e82",
    (12_000, (("rtol", 1e-4),)): "027a4cda0f2c2e82",
    (12_000, (("method", "ark436l2sa"),)): "b437c7dd87ee0c38",
}
# the same runs above 48 kHz by the code before session 15 (and before ``auto``, main
# 1cda21f): dopri5 at 1e-4, sampled
IDS_SAMPLED_ABOVE_48K = {"2da7fc5940f48446", "fec5b85ad22b993f"}


@pytest.mark.parametrize(("key", "run_id"), list(PINNED_IDS.items()))
def test_runs_that_auto_leaves_as_they_were_keep_their_ids(key, run_id):
    rate_hz, simulation = key
    assert run_id_of(_scenario(rate_hz, **dict(simulation)).model_dump(mode="json")) == run_id


def test_runs_that_auto_changes_get_new_ids():
    """A 12 kHz run left at the defaults used to be dopri5 with sampled accelerations
    (id 4e2a6ff13c0aa019); its records now differ, so its id must too. Spelling out the old
    choice at 12 kHz also gives a new id (the price of a dump that validates back to the
    same run: left out, it would read as ``auto``)."""
    variants = [{}, {"method": "dopri5"}, {"method": "dopri5", "acceleration": "sampled"}]
    variants.append({"method": "ark436l2sa"})
    ids = {run_id_of(_scenario(12_000, **v).model_dump(mode="json")) for v in variants}
    assert len(ids) == len(variants) and "4e2a6ff13c0aa019" not in ids


def test_runs_averaged_above_48_khz_get_new_ids():
    """Above 48 kHz a run left at the defaults recorded sampled accelerations until session
    15 and records averaged ones now: its records differ, so its id must. Spelling out
    ``acceleration: sampled`` keeps the records and also gets a new id (left out of the
    dump, it would read as ``auto``)."""
    for rate_hz in (48_001, 100_000):
        for variant in ({}, {"method": "dopri5"}, {"acceleration": "sampled"}, {"rtol": 1e-4}):
            run_id = run_id_of(_scenario(rate_hz, **variant).model_dump(mode="json"))
            assert run_id not in IDS_SAMPLED_ABOVE_48K


def test_runs_the_wide_band_rule_changes_get_new_ids():
    """At 24 and 48 kHz a run left at the defaults was dopri5 at rtol 1e-4 until session 13
    (ids 2290015f6613d34e, 68f71058ea157c7e at main 68b2ebf) and is now ark436l2sa at 1e-5;
    ark436l2sa named without a tolerance was 1e-4 and is now 1e-5 (447c40e6b8a77b0b,
    efa3fe4b6aa686c6): their records differ, so their ids must."""
    old = {"2290015f6613d34e", "68f71058ea157c7e", "447c40e6b8a77b0b", "efa3fe4b6aa686c6"}
    for rate_hz in (24_000, 48_000):
        for variant in ({}, {"method": "ark436l2sa"}, {"rtol": 1e-4}):
            assert run_id_of(_scenario(rate_hz, **variant).model_dump(mode="json")) not in old


@pytest.mark.parametrize("rate_hz", [8_000, 12_000, 24_000, 48_000, 48_001, 100_000])
@pytest.mark.parametrize(
    "simulation",
    [
        {},
        {"method": "dopri5"},
        {"acceleration": "sampled"},
        {"method": "ark436l2sa"},
        {"rtol": 1e-4},
        {"method": "dopri5", "rtol": 1e-5},
    ],
)
def test_the_dump_validates_back_to_the_same_run(rate_hz, simulation):
    """What a sweep carries to its workers is the dump: it must give the same integrator and
    recording, and the same dump, when validated again."""
    sc = _scenario(rate_hz, **simulation)
    again = Scenario.model_validate(sc.model_dump(mode="json"))
    assert (again.integrator_method, again.integration_rtol, again.acceleration_recording) == (
        sc.integrator_method,
        sc.integration_rtol,
        sc.acceleration_recording,
    )
    assert again.model_dump(mode="json") == sc.model_dump(mode="json")


def test_a_sweep_over_the_sensor_rate_resolves_auto_run_by_run():
    """The base scenario is resolved once and each run from it: ``auto`` must travel as
    ``auto``, not as the base's 12 kHz choice, so the 100 kHz run is the plain 100 kHz
    scenario, with its id."""
    base = {
        "bearing": "6205-2RS",
        "operating": {"shaft_speed_hz": 29.95, "radial_load_n": 300},
        "sensor": {"sample_rate_hz": 12_000},
        "simulation": {"duration_s": 0.1},
    }
    sweep = {"grid": {"sensor.sample_rate_hz": [12_000, 100_000]}}
    plan = expand({**base, "sweep": sweep}, "", "t")
    low, high = (Scenario.model_validate(r.resolved) for r in plan.runs)
    assert (low.integrator_method, low.acceleration_recording) == ("ark436l2sa", "averaged")
    assert (high.integrator_method, high.acceleration_recording) == ("dopri5", "averaged")
    plain = _scenario(100_000).model_dump(mode="json")
    assert plan.runs[1].run_id == run_id_of({**plain, "seed": plan.runs[1].seed})
    # a method the base names travels as named, also where it is the old default
    named = {**base, "simulation": {"duration_s": 0.1, "method": "dopri5"}}
    plan = expand({**named, "sweep": {"grid": {"seed": [1, 2]}}}, "", "t")
    assert {Scenario.model_validate(r.resolved).integrator_method for r in plan.runs} == {"dopri5"}


def test_what_the_base_sets_travels_as_set_where_the_sweep_changes_the_rate():
    """A base at 100 kHz that names dopri5 and rtol 1e-4, auto's choice there, swept to
    12 and 24 kHz: its runs take dopri5 at 1e-4, not auto's choice at their rate (the base
    travels with every field as set; a bug found in session 13, when it read as ``auto``)."""
    base = {
        "bearing": "6205-2RS",
        "operating": {"shaft_speed_hz": 29.95, "radial_load_n": 300},
        "sensor": {"sample_rate_hz": 100_000},
        "simulation": {"duration_s": 0.1, "method": "dopri5", "rtol": 1e-4},
        "sweep": {"grid": {"sensor.sample_rate_hz": [12_000, 24_000, 100_000]}},
    }
    runs = [Scenario.model_validate(r.resolved) for r in expand(base, "", "t").runs]
    assert [(r.integrator_method, r.integration_rtol) for r in runs] == [("dopri5", 1e-4)] * 3
    auto = {**base, "simulation": {"duration_s": 0.1}}
    runs = [Scenario.model_validate(r.resolved) for r in expand(auto, "", "t").runs]
    got = [(r.integrator_method, r.integration_rtol) for r in runs]
    assert got == [("ark436l2sa", 1e-4), ("ark436l2sa", 1e-5), ("dopri5", 1e-4)]


def test_the_record_names_the_integrator_it_took():
    sc = _scenario(12_000, duration_s=0.003, warmup_s=0.001)
    result = simulate(sc)
    assert result.parameters["integrator"] == "ark436l2sa"
    assert result.parameters["integrator_rtol"] == 1e-4
    assert result.parameters["acceleration_recording"] == "averaged"
    assert result.parameters["scenario"]["simulation"]["acceleration"] == "auto"


@pytest.mark.parametrize("rtol", [0.5, "fast", 0.0, True])
def test_a_bad_tolerance_is_one_line_naming_the_field_and_what_is_allowed(rtol):
    data = {
        "bearing": "6205-2RS",
        "operating": {"shaft_speed_hz": 29.95, "radial_load_n": 300},
        "simulation": {"duration_s": 0.1, "rtol": rtol},
    }
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict(data, "s.yaml")
    message = str(err.value)
    assert message.count("\n") == 0 and message.startswith("s.yaml: simulation.rtol: ")
    assert "must be auto or a number from 1e-10 to 0.01" in message and repr(rtol) in message
