"""``bearing import cwru``, ``bearing train`` and ``bearing evaluate``: thin commands over
``bearing_cli.realdata`` and ``bearing_cli.learn``."""

from __future__ import annotations

from pathlib import Path

import typer

from .common import app, command_line, fail, refused

import_app = typer.Typer(
    no_args_is_help=True, help="Turn real recordings into a bearing dataset (test data only)."
)
app.add_typer(import_app, name="import")


@import_app.command("cwru")
def import_cwru(
    files: list[Path] = typer.Argument(..., help="CWRU .mat files (official or mirror names)"),
    output: Path = typer.Option(..., "-o", "--output", help="HDF5 dataset to write"),
    pins: Path = typer.Option(
        None, "--pins", help="extra pins (JSON sha256 -> {file: official name}) for excerpts"
    ),
    channel: str = typer.Option(
        None,
        "--channel",
        help="keep only this channel (drive_end.accel, fan_end.accel, base.accel), with the"
        " fault orders of the bearing it reads; default: every channel",
    ),
    force: bool = typer.Option(False, "--force", help="overwrite an existing output file"),
):
    """CWRU .mat files -> a bearing dataset with bearing-datasets' labels and the real rate.

    Files are identified by content (the sha256 bearing-datasets pins), not by name.
    """
    from .. import dataset
    from ..realdata import CwruError, check_channel, read_cwru_files, read_pins, write_dataset

    with refused(CwruError):
        check_channel(channel)
        extra = read_pins(pins)
    with refused(dataset.StoreError):
        dataset.check_writable(output, overwrite=force)
    with refused(CwruError):
        recordings = read_cwru_files(files, extra, channel)
    write_dataset(output, recordings, "cwru", command_line(quote=False))
    for r in recordings:
        typer.echo(
            f"  {r.recording_id}: {r.extra['source_file']} ({r.extra['source_name']}),"
            f" {r.fault_type}, {r.label['fault_size_mm']:g} mm, {r.load:g} hp,"
            f" {r.speed_rpm:g} rpm, {r.fs:g} Hz, {len(next(iter(r.signals.values())))} samples"
        )
    typer.echo(f"wrote {output}: {len(recordings)} real recording(s) (data_origin real)")


@app.command("train")
def train(
    tables: list[Path] = typer.Argument(..., help="feature tables of simulated runs (.parquet)"),
    output: Path = typer.Option(..., "-o", "--output", help="model file to write (.joblib)"),
    channel: str = typer.Option(None, "--channel", help="channel of the features (default: first)"),
    validate: bool = typer.Option(
        False, "--validate", help="also score it leaving one simulated condition out at a time"
    ),
):
    """Fit a scikit-learn pipeline on simulated feature tables; refuses real recordings."""
    from ..features.table import FeatureError
    from ..learn.model import ModelError, save_model, train_on_tables

    with refused(FeatureError, ModelError):
        model, table = train_on_tables(tables, channel)
    save_model(model, output)
    if validate:
        from ..learn.validation import leave_one_condition_out, pooled_accuracy

        folds = leave_one_condition_out(model, table)
        for f in folds:
            typer.echo(
                f"  held out {f.condition}: {f.n} runs, accuracy {100 * f.accuracy:.1f} %,"
                f" balanced {100 * f.balanced_accuracy:.1f} %"
            )
        accuracy, n = pooled_accuracy(folds)
        typer.echo(
            f"leave-one-condition-out (simulated): accuracy {100 * accuracy:.1f} % of {n} runs"
        )
    counts = ", ".join(f"{k} {v}" for k, v in model.class_counts.items())
    typer.echo(
        f"wrote {output}: {len(model.features)} features of {model.channel} at {model.fs:g} Hz,"
        f" {model.n_train} runs ({counts}); training data sha256 {model.train_digest[:16]}"
    )


@app.command("evaluate")
def evaluate(
    model_path: Path = typer.Argument(..., help="model written by `bearing train`"),
    data: Path = typer.Argument(
        ..., help="bearing dataset (.h5, simulated or imported) or a bearing-datasets folder"
    ),
    window_s: float = typer.Option(1.0, "--window-s", help="window length, s (no overlap)"),
    channel: str = typer.Option(None, "--channel", help="channel to classify"),
):
    """Classify every window of every recording; confusion matrix and accuracies."""
    from .. import dataset
    from ..features.table import FeatureError, open_checked
    from ..learn.evaluate import evaluate_model, format_report
    from ..learn.model import ModelError, load_model
    from ..realdata.bdsets import is_built_dataset

    if not window_s > 0:
        fail(f"--window-s must be > 0 s, got {window_s:g}")
    with (
        refused(ValueError, prefix=f"{data}: "),
        refused(ModelError, FeatureError, dataset.StoreError),
    ):
        model = load_model(model_path)
        if not is_built_dataset(data):
            open_checked(data).close()
        evaluation = evaluate_model(model, data, window_s, channel)
    for line in format_report(evaluation, model):
        typer.echo(line)
