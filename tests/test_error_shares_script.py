"""``scripts/error_shares.py``: its groups cover the state once, its scaled error is the
integrator's error norm, and its shares are fractions of one sum."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))

import error_shares as E  # noqa: E402

from bearing_cli.integrator import error_norm  # noqa: E402
from bearing_cli.layout import StateLayout  # noqa: E402
from bearing_cli.simulation import tolerances  # noqa: E402


@pytest.mark.parametrize("layout", [StateLayout(9), StateLayout(8, housing=True)])
def test_groups_cover_every_state_component_once(layout):
    groups = E.state_groups(layout)
    every = sorted(i for indices in groups.values() for i in indices)
    assert every == list(range(layout.n_state))
    assert ("housing.vx" in groups) == layout.housing
    assert len(groups["ball.qx"]) == layout.n_balls


def test_scaled_squares_are_the_integrators_error_norm():
    """The mean of the script's squares is the square of ``integrator.error_norm`` for the
    package's own tolerances (relative part on the velocities only), to rounding."""
    layout = StateLayout(9)
    atol, rel = tolerances(layout, 1e-4)
    rng = np.random.default_rng(7)
    y_old, y_new = rng.normal(size=(2, layout.n_state))
    err = 1e-6 * rng.normal(size=layout.n_state)
    squares = E.scaled_squares(y_old, y_new, err, atol, rel)
    assert np.sqrt(squares.mean()) == pytest.approx(error_norm(y_old, y_new, err, atol, rel), 1e-12)


def test_result_line_on_a_short_span(capsys):
    """On 0.5 ms of the paper case the shares are fractions of one sum, and the evaluations
    counted are 12 an accepted step of DOP853 and 6 of RK45 (first-same-as-last), plus
    those of rejected steps and the first step's choice."""
    share, largest, steps = E.error_shares("paper", 5e-4)
    assert sum(share.values()) == pytest.approx(1.0, 1e-12)
    assert sum(largest.values()) == pytest.approx(1.0, 1e-12) and steps > 10
    evals = E.evaluations("paper", 5e-4)
    for method, per_step in (("DOP853", 12), ("RK45", 6)):  # and rejected steps on top
        nfev, steps = evals[method][:2]
        assert per_step * steps <= nfev < (per_step + 2) * steps, (method, nfev, steps)
    line = E.main(["--cases", "paper", "--span", "5e-4", "--top", "2"])
    assert line.startswith("RESULT rings_velocity_share_paper=0.") and "dop853_over_rk45" in line
    assert line in capsys.readouterr().out
