"""``bearing calibrate``: fit the rig's sensor path and noise floor to a healthy record
and write the rig scenario (a thin command over ``bearing_cli.calibrate``)."""

from __future__ import annotations

import os
from pathlib import Path

import typer

from ..dataset.safety import staged
from .common import app, fail, refused

# the shipped priors, found beside the package (a checkout or an editable install)
DEFAULT_PRIORS = (
    Path(__file__).resolve().parents[2] / "configs" / "sim2real" / "cwru_rig_priors.yaml"
)


def _check_writable(output: Path) -> None:
    """Refuse before the fit an output that cannot be written (exit 2, nothing made)."""
    if output.is_dir():
        fail(f"{output}: is a directory; give a file name such as cwru_rig.yaml")
    existing = next(p for p in [output.parent, *output.parent.parents] if p.exists())
    if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
        fail(f"{output}: cannot write: no permission to create files in {existing}")


def _shown(path: Path) -> str:
    """``path`` relative to the checkout when it lies inside (a portable header)."""
    try:
        return str(path.resolve().relative_to(DEFAULT_PRIORS.parents[2]))
    except ValueError:
        return str(path)


@app.command("calibrate")
def calibrate(
    record: Path = typer.Argument(..., help="a HEALTHY CWRU .mat record (e.g. normal_0_97.mat)"),
    output: Path = typer.Option(..., "-o", "--output", help="rig scenario YAML to write"),
    priors: Path = typer.Option(
        DEFAULT_PRIORS, "--priors", help="scenario of what is known about the rig (not fitted)"
    ),
    pins: Path = typer.Option(
        None, "--pins", help="extra pins (JSON sha256 -> {file: official name}) for excerpts"
    ),
    simulate_s: float = typer.Option(
        1.0,
        "--simulate-s",
        min=0.1,
        max=10.0,
        help="seconds of the healthy rig simulated to check the fit",
    ),  # fmt: skip
    channel: str = typer.Option(
        "drive_end.accel",
        "--channel",
        help="the record's channel to fit (drive_end.accel, fan_end.accel, base.accel)",
    ),
    force: bool = typer.Option(False, "--force", help="overwrite an existing output file"),
):
    """Fit resonances, damping, gains and noise floor to a healthy record's spectrum and
    level; write the full rig scenario. Fault records are refused: calibration uses
    healthy data only."""
    from ..calibrate import calibrate_rig, rig_file_text, summary_lines
    from ..realdata import CwruError, check_channel, read_cwru, read_pins
    from ..scenario import ScenarioError, read_yaml, scenario_from_dict

    with refused(CwruError):
        check_channel(channel)
    _check_writable(output)
    if output.exists() and not force:
        fail(f"{output}: exists (use --force to overwrite)")
    with refused(CwruError):
        rec = read_cwru(record, read_pins(pins), channel)
    if rec.fault_type != "normal":
        fail(
            f"{record}: is a {rec.fault_type} fault record ({rec.extra['source_file']});"
            " calibration uses healthy records only (normal_*.mat)"
        )
    with refused(ScenarioError):
        prior_data, _ = read_yaml(priors)
        scenario_from_dict(prior_data, str(priors))
    x = rec.signals[channel]
    typer.echo(
        f"calibrating on {rec.extra['source_file']} ({channel}): {x.size / rec.fs:.2f} s"
        f" at {rec.fs:g} Hz"
    )
    cal = calibrate_rig(x, rec.fs, rec.speed_rpm / 60.0, prior_data, simulate_s=simulate_s)
    with refused(ScenarioError, prefix="the calibrated scenario is not valid: "):
        scenario_from_dict(cal.scenario, "calibrated rig")
    output.parent.mkdir(parents=True, exist_ok=True)
    with staged(output) as tmp:  # a kill or a full disk never leaves half a rig file
        tmp.write_text(rig_file_text(cal, rec, _shown(priors), channel))
    for line in summary_lines(cal):
        typer.echo(f"  {line}")
    typer.echo(f"wrote {output}")
