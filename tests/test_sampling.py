"""The ``sample:`` section of sweeps: reproducible random designs, ranges respected, the
grid's run ids / resume / cron behaviour, and one clear line for bad input."""

from __future__ import annotations

import math
import textwrap

import h5py
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from bearing_cli.cli import app
from bearing_cli.dataset import (
    FORMAT_VERSION,
    load,
    open_dataset,
    parts_dir,
    read_existing,
    signals_equal,
)
from bearing_cli.runner import run_sweep
from bearing_cli.sampling import SampleSpec
from bearing_cli.scenario import ScenarioError
from bearing_cli.sweep import expand

BASE = """
name: tiny
bearing: "6003"
operating: {shaft_speed_hz: 100, radial_load_n: 100}
sensor: {sample_rate_hz: 20000}
simulation: {duration_s: 0.005, warmup_s: 0.002}
seed: 1
"""

SAMPLE = """
sweep:
  sample:
    n: N
    method: METHOD
    params:
      operating.shaft_speed_hz: {dist: uniform, low: 90, high: 110}
      operating.radial_load_n: {dist: loguniform, low: 100, high: 10000}
      sensor.noise.accel_rms_m_s2: {dist: normal, mean: 0.2, std: 0.1, low: 0.1, high: 0.25}
      structure.contact.cage_pocket_clearance_mm: {dist: choice, values: [0.05, 0.1, 0.2]}
      operating.unbalance_phase_deg: {dist: integer, low: 0, high: 3}
"""


def text_of(n: int = 16, method: str = "random", extra: str = "") -> str:
    return BASE + textwrap.dedent(SAMPLE).replace("N", str(n)).replace("METHOD", method) + extra


def plan_of(text: str):
    return expand(yaml.safe_load(text), text, "cfg.yaml")


def values(plan, path: str) -> np.ndarray:
    section, key = path.rsplit(".", 1)
    out = []
    for run in plan.runs:
        node = run.resolved
        for part in section.split("."):
            node = node[part]
        out.append(node[key])
    return np.array(out)


@pytest.mark.parametrize("method", ["random", "sobol", "lhs"])
def test_draws_are_reproducible_and_respect_the_ranges(method):
    a, b = plan_of(text_of(64, method)), plan_of(text_of(64, method))
    assert a.run_ids == b.run_ids and len(set(a.run_ids)) == 64
    speed = values(a, "operating.shaft_speed_hz")
    load = values(a, "operating.radial_load_n")
    noise = values(a, "sensor.noise.accel_rms_m_s2")
    assert speed.min() >= 90 and speed.max() <= 110
    assert load.min() >= 100 and load.max() <= 10000
    assert noise.min() >= 0.1 and noise.max() <= 0.25
    assert set(values(a, "structure.contact.cage_pocket_clearance_mm")) <= {0.05, 0.1, 0.2}
    assert set(values(a, "operating.unbalance_phase_deg")) <= {0, 1, 2, 3}
    # log-uniform: about half the draws below the geometric mean (1000 N); 64 draws
    assert 20 <= int((load < 1000).sum()) <= 44
    # another seed, another design
    other = plan_of(text_of(64, method).replace("seed: 1", "seed: 2"))
    assert not set(other.run_ids) & set(a.run_ids)


def test_quasi_random_designs_fill_the_cube_evenly():
    """Latin hypercube: each of the n strata of every parameter holds exactly one point;
    Sobol (n = 2^k): each half of every parameter holds n/2 points (balance property)."""
    lhs = SampleSpec.model_validate(
        {"n": 32, "method": "lhs", "params": {"a": {"dist": "uniform", "low": 0, "high": 1}}}
    ).unit_design(0)
    assert sorted(np.floor(lhs[:, 0] * 32).astype(int)) == list(range(32))
    params = {k: {"dist": "uniform", "low": 0, "high": 1} for k in "abc"}
    sobol = SampleSpec.model_validate({"n": 64, "method": "sobol", "params": params})
    u = sobol.unit_design(3)
    assert ((u < 0.5).sum(axis=0) == 32).all()


def test_uniform_draws_have_the_uniform_moments():
    """Mean 1/2, variance 1/12 of U(0, 1): 4000 i.i.d. draws, 5 standard errors."""
    spec = SampleSpec.model_validate(
        {"n": 4000, "params": {"x": {"dist": "uniform", "low": 0, "high": 1}}}
    )
    x = np.array([row[0] for row in spec.draws(7)])
    assert abs(x.mean() - 0.5) < 5 * math.sqrt(1 / 12 / 4000)
    assert abs(x.var() - 1 / 12) < 5 * math.sqrt(1 / 180 / 4000)


def test_a_larger_random_design_keeps_every_earlier_run():
    small, large = plan_of(text_of(8)), plan_of(text_of(12))
    assert large.run_ids[:8] == small.run_ids


def test_sample_combines_with_zip_and_repeats():
    plan = plan_of(
        text_of(
            4,
            extra="  zip:\n    - {name: [a, b, c]}\n  repeats: 2\n",
        )
    )
    assert len(plan.runs) == 3 * 4 * 2 and len(set(plan.run_ids)) == 24
    assert {r.resolved["name"] for r in plan.runs} == {"a", "b", "c"}


BAD = [
    ("{dist: gauss, low: 0, high: 1}", "unknown distribution 'gauss'"),
    ("{low: 0, high: 1}", "no `dist` key"),
    ("{dist: uniform, low: 2, high: 1}", "bounds inverted"),
    ("{dist: loguniform, low: 0, high: 1}", "greater than 0"),
    ("{dist: normal, mean: 1, std: -1}", "greater than 0"),
    ("{dist: uniform, low: 0, high: 1, width: 3}", "unknown key"),
]


@pytest.mark.parametrize(("dist", "message"), BAD)
def test_bad_distributions_exit_2_with_one_line(tmp_path, dist, message):
    text = (
        BASE + f"sweep:\n  sample:\n    n: 3\n    params:\n      operating.radial_load_n: {dist}\n"
    )
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(text)
    result = CliRunner().invoke(app, ["validate", str(cfg)])
    assert result.exit_code == 2
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0] and "operating.radial_load_n" in lines[0]


def test_bad_design_sizes_and_paths_are_refused():
    with pytest.raises(ScenarioError, match="sample.n"):
        plan_of(text_of(0))
    with pytest.raises(ScenarioError, match="method"):
        plan_of(text_of(4, "halton"))
    text = (
        BASE
        + "sweep:\n  sample:\n    n: 2\n    params:\n"
        + "      operating.nope: {dist: uniform, low: 0, high: 1}\n"
    )
    with pytest.raises(ScenarioError, match="does not exist"):
        plan_of(text)


def test_sampled_sweep_runs_resumes_and_is_up_to_date_for_cron(tmp_path):
    cfg, out = tmp_path / "cfg.yaml", tmp_path / "out.h5"
    cfg.write_text(text_of(3))
    invoke = ["sweep", str(cfg), "-o", str(out), "-j", "1", "--no-progress"]
    result = CliRunner().invoke(app, invoke)
    assert result.exit_code == 0, result.output
    runs = load(out).runs
    assert sorted(runs["recording_id"]) == sorted(plan_of(text_of(3)).run_ids)
    assert runs["operating__shaft_speed_hz"].between(90, 110).all()
    again = CliRunner().invoke(app, invoke)
    assert again.exit_code == 0 and "up to date" in again.output
    # a larger design: the three runs are kept, two are simulated (cron after an edit)
    cfg.write_text(text_of(5))
    grown = CliRunner().invoke(app, invoke)
    assert grown.exit_code == 0 and "2 simulated, 3 kept" in grown.output, grown.output


def test_sampled_sweep_resumes_from_finished_parts(tmp_path):
    """A killed sweep leaves finished runs in ``<out>.parts``; the next one reuses them."""
    text = text_of(3)
    plan = plan_of(text)
    out = tmp_path / "out.h5"
    first = plan_of(text_of(1))  # the first draw alone: its part stays, as after a kill
    run_sweep(first, tmp_path / "one.h5", n_jobs=1, echo=lambda m: None)
    parts = parts_dir(out)
    parts.mkdir()
    with open_dataset(tmp_path / "one.h5") as ds:
        rid = ds.runs["recording_id"].iloc[0]
    src = read_existing(tmp_path / "one.h5")[rid]

    with h5py.File(src.path, "r") as f, h5py.File(parts / f"{rid}.h5", "w") as g:
        g.attrs["bearing_part"] = FORMAT_VERSION
        f.copy(f[src.group], g, name="run")
    lines: list[str] = []
    run_sweep(plan, out, n_jobs=1, echo=lines.append)
    assert "3 run(s): 1 stored, 2 to simulate" in lines[0], lines
    assert signals_equal(tmp_path / "one.h5", out, rid)


def test_integer_and_choice_draws_take_every_value_equally_often():
    """``integer`` includes both ends and ``choice`` every value, each with probability
    1/k: 6000 i.i.d. draws, every count within 5 binomial standard errors of n/k."""
    spec = SampleSpec.model_validate(
        {
            "n": 6000,
            "params": {
                "i": {"dist": "integer", "low": -1, "high": 2},
                "c": {"dist": "choice", "values": ["a", "b", "c"]},
            },
        }
    )
    rows = spec.draws(11)
    for column, allowed in ((0, [-1, 0, 1, 2]), (1, ["a", "b", "c"])):
        drawn = [row[column] for row in rows]
        assert set(drawn) == set(allowed)
        p = 1 / len(allowed)
        se = math.sqrt(len(rows) * p * (1 - p))
        for value in allowed:
            assert abs(drawn.count(value) - len(rows) * p) < 5 * se
