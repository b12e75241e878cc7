"""``bearing import cwru``, ``bearing train`` and ``bearing evaluate``: thin commands over
``bearing_cli.realdata`` and ``bearing_cli.learn``."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import typer

import_app = typer.Typer(
    no_args_is_help=True, help="Turn real recordings into a bearing dataset (test data only)."
)


def _fail(message: str) -> None:
    from .cli import fail

    fail(message)


@import_app.command("cwru")
def import_cwru(
    files: list[Path] = typer.Argument(..., help="CWRU .mat files (official or mirror names)"),
    output: Path = typer.Option(..., "-o", "--output", help="HDF5 dataset to write"),
    pins: Path = typer.Option(
        None, "--pins", help="extra pins (JSON sha256 -> {file: official name}) for excerpts"
    ),
    force: bool = typer.Option(False, "--force", help="overwrite an existing output file"),
):
    """CWRU .mat files -> a bearing dataset with bearing-datasets' labels and the real rate.

    Files are identified by content (the sha256 bearing-datasets pins), not by name.
    """
    from . import dataset
    from .realdata import CwruError, read_cwru, read_pins, write_dataset

    try:
        extra = read_pins(pins)
    except CwruError as exc:
        _fail(str(exc))
    try:
        dataset.check_writable(output, overwrite=force)
    except dataset.StoreError as exc:
        _fail(str(exc))
    recordings, seen = [], {}
    for f in files:
        try:
            rec = read_cwru(f, extra)
        except CwruError as exc:
            _fail(str(exc))
        if rec.recording_id in seen:
            _fail(
                f"{f}: the same CWRU file as {seen[rec.recording_id]} ({rec.extra['source_file']})"
            )
        seen[rec.recording_id] = f
        recordings.append(rec)
    write_dataset(output, recordings, "cwru", " ".join(["bearing", *sys.argv[1:]]))
    for r in recordings:
        typer.echo(
            f"  {r.recording_id}: {r.extra['source_file']} ({r.extra['source_name']}),"
            f" {r.fault_type}, {r.label['fault_size_mm']:g} mm, {r.load:g} hp,"
            f" {r.speed_rpm:g} rpm, {r.fs:g} Hz, {len(next(iter(r.signals.values())))} samples"
        )
    typer.echo(f"wrote {output}: {len(recordings)} real recording(s) (data_origin real)")


def train_cmd(
    tables: list[Path] = typer.Argument(..., help="feature tables of simulated runs (.parquet)"),
    output: Path = typer.Option(..., "-o", "--output", help="model file to write (.joblib)"),
    channel: str = typer.Option(None, "--channel", help="channel of the features (default: first)"),
    validate: bool = typer.Option(
        False, "--validate", help="also score it leaving one simulated condition out at a time"
    ),
):
    """Fit a scikit-learn pipeline on simulated feature tables; refuses real recordings."""
    import pandas as pd

    from .features import FeatureConfig
    from .features.table import FeatureError, read_table, read_table_config
    from .learn.model import ModelError, save_model, table_digest, train

    try:
        frames, configs = [], set()
        for t in tables:
            frames.append(read_table(t))
            cfg = read_table_config(t)
            configs.add(json.dumps(cfg, sort_keys=True) if cfg else "")
        if len(configs) > 1:
            _fail("the tables were computed with different feature configurations")
        stored = next(iter(configs))
        config = FeatureConfig()
        table = pd.concat(frames, ignore_index=True)
        from .learn.model import check_simulated

        check_simulated(table, ", ".join(map(str, tables)))
        model = train(table, config, table_digest(tables), channel)
        if stored:
            model.feature_config = json.loads(stored)
            model.config()  # it must rebuild
    except (FeatureError, ModelError) as exc:
        _fail(str(exc))
    save_model(model, output)
    if validate:
        from .learn.validation import leave_one_condition_out

        folds = leave_one_condition_out(model, table)
        for f in folds:
            typer.echo(
                f"  held out {f.condition}: {f.n} runs, accuracy {100 * f.accuracy:.1f} %,"
                f" balanced {100 * f.balanced_accuracy:.1f} %"
            )
        n = sum(f.n for f in folds)
        acc = sum(f.accuracy * f.n for f in folds) / max(n, 1)
        typer.echo(f"leave-one-condition-out (simulated): accuracy {100 * acc:.1f} % of {n} runs")
    counts = ", ".join(f"{k} {v}" for k, v in model.class_counts.items())
    typer.echo(
        f"wrote {output}: {len(model.features)} features of {model.channel} at {model.fs:g} Hz,"
        f" {model.n_train} runs ({counts}); training data sha256 {model.train_digest[:16]}"
    )


def evaluate_cmd(
    model_path: Path = typer.Argument(..., help="model written by `bearing train`"),
    data: Path = typer.Argument(
        ..., help="bearing dataset (.h5, simulated or imported) or a bearing-datasets folder"
    ),
    window_s: float = typer.Option(1.0, "--window-s", help="window length, s (no overlap)"),
    channel: str = typer.Option(None, "--channel", help="channel to classify"),
):
    """Classify every window of every recording; confusion matrix and accuracies."""
    from . import dataset
    from .features.table import FeatureError, open_checked
    from .learn.evaluate import evaluate_model, format_report
    from .learn.model import ModelError, load_model
    from .realdata.bdsets import is_built_dataset

    if not window_s > 0:
        _fail(f"--window-s must be > 0 s, got {window_s:g}")
    try:
        model = load_model(model_path)
        if not is_built_dataset(data):
            open_checked(data).close()
        evaluation = evaluate_model(model, data, window_s, channel)
    except (ModelError, FeatureError, dataset.StoreError) as exc:
        _fail(str(exc))
    except ValueError as exc:
        _fail(f"{data}: {exc}")
    for line in format_report(evaluation, model):
        typer.echo(line)


def register(app: typer.Typer) -> None:
    app.add_typer(import_app, name="import")
    app.command("train")(train_cmd)
    app.command("evaluate")(evaluate_cmd)
