"""Sweep size: the runs are counted from the axes before anything is expanded and refused
above ``limits.MAX_RUNS`` (a 10^9-run grid took minutes and gigabytes before); the plan
shares what its runs have in common; the fast seeds and ids are the reference ones."""

from __future__ import annotations

import pytest
import yaml
from typer.testing import CliRunner

from bearing_cli.cli import app
from bearing_cli.limits import MAX_RUNS
from bearing_cli.scenario import ScenarioError
from bearing_cli.sweep import derive_seed, expand, run_id_of

runner = CliRunner()

BASE = """\
bearing: "6003"
operating: {shaft_speed_hz: 100, radial_load_n: 100}
sensor: {sample_rate_hz: 20000}
simulation: {duration_s: 0.01, warmup_s: 0.002}
seed: 1
"""

HUGE = {
    "grid of 10^9": (
        "sweep:\n  grid:\n"
        "    operating.shaft_speed_hz: {start: 10, stop: 1000, num: 1000}\n"
        "    operating.radial_load_n: {start: 10, stop: 1000, num: 1000}\n"
        "    operating.unbalance_n: {start: 0, stop: 10, num: 1000}\n",
        "1,000,000,000 runs (1,000 x 1,000 x 1,000 x 1 repeat(s))",
    ),
    "repeats": (
        "sweep:\n  grid: {operating.shaft_speed_hz: [10, 20, 30]}\n  repeats: 50000\n",
        "150,000 runs (3 x 50,000 repeat(s))",
    ),
    "zip and sample": (
        "sweep:\n  zip:\n    - {operating.radial_load_n: [10, 20, 30, 40]}\n"
        "  sample:\n    n: 30000\n"
        "    params: {operating.shaft_speed_hz: {dist: uniform, low: 10, high: 100}}\n",
        "120,000 runs (4 x 30,000 x 1 repeat(s))",
    ),
}


@pytest.mark.parametrize("case", list(HUGE))
def test_a_sweep_above_the_cap_is_refused_before_it_is_expanded(tmp_path, case):
    sweep, expected = HUGE[case]
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(BASE + sweep)
    for command in (["validate", cfg], ["sweep", cfg, "--dry-run"], ["sweep", cfg, "-o", "x.h5"]):
        result = runner.invoke(app, [str(c) for c in command])
        assert result.exit_code == 2, result.output
        assert expected in result.stderr and f"more than the {MAX_RUNS:,} runs" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cfg.yaml"]


def test_a_range_longer_than_the_cap_is_refused():
    text = BASE + "sweep: {grid: {operating.shaft_speed_hz: {start: 1, stop: 9, num: 1000000}}}"
    with pytest.raises(
        ScenarioError,
        match=r"shaft_speed_hz: bad range \(num: Input should be less than or equal to 100000",
    ):
        expand(yaml.safe_load(text), text, "cfg.yaml")


def test_seeds_and_ids_are_the_reference_ones_and_sections_are_shared():
    """The plan serialises each point once and shares unchanged sections between runs; the
    seeds and ids are still ``derive_seed`` and ``run_id_of`` of the resolved run (names
    with non-ASCII text and fault lists included)."""
    text = BASE + (
        "sweep:\n  zip:\n    - name: [Müller ✓, 'b \"quoted\"']\n"
        "      faults: [[], [{kind: local_defect, surface: outer_race, width_mm: 0.5}]]\n"
        "  grid: {operating.shaft_speed_hz: [50, 75.5]}\n  repeats: 3\n"
    )
    plan = expand(yaml.safe_load(text), text, "cfg.yaml")
    assert len(plan.runs) == 12
    for run in plan.runs:
        assert run.seed == derive_seed({**run.resolved, "seed": 1}, run.repeat)
        assert run.run_id == run_id_of(run.resolved)
    first, other = plan.runs[0], plan.runs[-1]
    assert first.resolved["bearing"] is other.resolved["bearing"]  # shared, read-only
    assert first.resolved["operating"] is not other.resolved["operating"]
