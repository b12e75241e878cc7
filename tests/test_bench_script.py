"""scripts/bench.py: the cases it builds and the RESULT line other tools parse (no timing:
speed is measured by running the script, never by a test)."""

from __future__ import annotations

import re

import numpy as np
from conftest import load_script

from bearing_cli.simulation import build_model


def _script():
    return load_script("bench")


def test_cwru_cases_are_the_12khz_runs_of_the_config():
    """The CWRU cases come from configs/cwru_6205_1797rpm.yaml's sweep: 6205-2RS at
    29.95 Hz and 300 N recorded at 12 kHz, healthy and with the 0.007 in (0.1778 mm)
    outer-race defect at 270 deg (6 o'clock, in the load zone), recording what was asked."""
    bench = _script()
    healthy, defect = (bench.cwru_scenario(name, 0.25) for name in bench.CWRU_CASES.values())
    for scenario in (healthy, defect):
        assert scenario.bearing.catalog == "6205-2RS"
        assert scenario.operating.shaft_speed_hz == 29.95
        assert scenario.operating.radial_load_n == 300
        assert scenario.sensor.sample_rate_hz == 12_000
        assert scenario.simulation.duration_s == 0.25
        assert scenario.simulation.warmup_s == 0.05
    assert healthy.faults == []
    (fault,) = defect.faults
    assert (fault.kind, fault.surface) == ("local_defect", "outer_race")
    assert (fault.position_deg, fault.width_mm) == (270, 0.1778)


def test_result_line_keeps_the_old_keys_first():
    """The last line parses as ``RESULT key=value ...`` with the paper case's three keys
    first, as before, and the two 12 kHz keys after them."""
    bench = _script()
    cases = {label: {"rtf": 1.5, "ns_per_rhs": 400.0} for label in bench.PAPER_CASES}
    cases |= dict(zip(bench.CWRU_CASES, ({"rtf": 0.9}, {"rtf": 0.8}), strict=True))
    line = bench.result_line(cases, 700.0)
    assert re.fullmatch(r"RESULT( \w+=[0-9.]+)+", line), line
    pairs = [item.split("=") for item in line.split()[1:]]
    keys = [k for k, _ in pairs]
    assert keys == ["rtf", "speedup_vs_solve_ivp", "ns_per_rhs", "rtf_12k", "rtf_12k_defect"]
    assert [float(v) for _, v in pairs] == [1.5, 700.0, 400.0, 0.9, 0.8]


def _profile_script():
    return load_script("profile_run")


def test_profile_splits_the_fault_pass_of_the_current_kernel():
    """scripts/profile_run.py's A/B variants still fit the kernel's parameter groups: the
    fault groups it empties keep their arrays' dtypes and other dimensions, and the
    compiled loop evaluates all three variants of the CWRU outer-race defect (a few
    states; no timing is asserted)."""
    profile = _profile_script()
    bench = _script()
    scenario = bench.cwru_scenario(bench.CWRU_CASES["cwru 12 kHz outer race 0.007 in @ 6:00"], 0.1)
    model = build_model(scenario)
    gaps = model.params.faults.gaps
    emptied = profile._emptied(gaps)
    for before, after in zip(gaps, emptied, strict=True):
        assert after.shape == (0, *before.shape[1:]) and after.dtype == before.dtype
    states = np.tile(model.y0, (4, 1))
    parts = profile.fault_part_ns(model, np.zeros(4), states)
    assert set(parts) == {"angles", "gaps", "all"}
    assert all(np.isfinite(v) and v > 0 for v in parts.values())
