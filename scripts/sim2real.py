"""The sim-to-real chain on the CWRU rig: calibrate -> sweep -> features -> train -> evaluate.

    python scripts/sim2real.py --out runs/sim2real [--data CWRU_DIR] [-j 2]

1. calibrate: the rig (structure, sensor, noise floor) from the healthy record only
   (``bearing calibrate``); without that command, ``configs/sim2real/cwru_rig.yaml``, else
   the ``base`` scenario of the domain file;
2. sweep: one sweep per class written from the rig and ``configs/sim2real/domain.yaml``
   (domain randomisation through ``sample:``), ``bearing sweep``;
3. features: ``bearing features`` of each simulated dataset;
4. train: ``bearing train`` on the simulated tables only (leaves ``OUT/model.joblib``),
   with a leave-one-condition-out check on held-out simulated runs;
5. evaluate: ``bearing import cwru`` of every ``.mat`` file of the data folder, then
   ``bearing evaluate``.

Each stage's wall time and the total are printed. Real fault recordings are only read in
stage 5; the healthy one also in stage 1. Stages whose outputs exist are resumed by the
commands themselves (``bearing sweep`` simulates only what is missing).
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import io
import json
import math
import sys
import time
from pathlib import Path

import typer
import yaml

REPO = Path(__file__).resolve().parent.parent
CALIBRATION_CHECK_S = 1.0  # seconds of healthy rig simulated by `bearing calibrate`
DOMAIN = REPO / "configs" / "sim2real" / "domain.yaml"
RIG = REPO / "configs" / "sim2real" / "cwru_rig.yaml"


def bearing(*args: object, capture: bool = False) -> str:
    """Run a ``bearing`` command in this process (kernels compile and load once)."""
    from bearing_cli.cli import app

    print("$ bearing " + " ".join(map(str, args)), flush=True)
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer) if capture else contextlib.nullcontext():
        try:
            # standalone_mode=False: a command's exit code is returned, not raised
            returned = app([str(a) for a in args], standalone_mode=False)
            code = returned if isinstance(returned, int) else 0
        except SystemExit as exc:
            code = exc.code or 0
        except typer.Exit as exc:  # typer's own exit (it vendors click)
            code = exc.exit_code
    if code != 0:
        print(buffer.getvalue(), end="")
        raise SystemExit(f"stage failed: bearing {args[0]} exited {code}")
    return buffer.getvalue()


def has_command(name: str) -> bool:
    from bearing_cli.cli import app

    return any(c.name == name for c in app.registered_commands)


def healthy_record(files: list[Path], pins: dict | None) -> Path:
    """The healthy record among ``files``, identified by content (bearing-datasets' pins)."""
    from bearing_cli.realdata.cwru import CwruError, identify_cwru

    for f in files:
        try:
            if identify_cwru(f, pins).fault_end == "":
                return f
        except CwruError:
            continue
    raise SystemExit("no healthy CWRU record in the data folder: nothing to calibrate from")


def calibrate(
    files: list[Path], pins: dict | None, pins_path: Path | None, out: Path, check_s: float
) -> dict:
    """The calibrated rig scenario (a mapping), from the healthy record only."""
    target = out / "cwru_rig.yaml"
    if has_command("calibrate"):
        extra = ["--pins", pins_path] if pins_path else []
        priors = REPO / "configs" / "sim2real" / "cwru_rig_priors.yaml"
        healthy = healthy_record(files, pins)
        check = ["--simulate-s", check_s]
        bearing("calibrate", healthy, "-o", target, "--priors", priors, "--force", *check, *extra)
    elif RIG.is_file():
        print(f"no `bearing calibrate`: using {RIG.relative_to(REPO)}")
        target.write_text(RIG.read_text())
    else:
        print("no calibrated rig: using the domain file's base scenario (sensor on the ring)")
        target.write_text(yaml.safe_dump(yaml.safe_load(DOMAIN.read_text())["base"]))
    return yaml.safe_load(target.read_text())


def resolved_value(scenario: dict, path: str):
    from bearing_cli.scenario import Scenario
    from bearing_cli.sweep import get_path

    resolved = Scenario.model_validate(scenario).model_dump(mode="json")
    try:
        return get_path(resolved, path)
    except (KeyError, IndexError, TypeError):
        return None


def class_sweeps(rig: dict, domain: dict) -> dict[str, dict]:
    """One sweep file (a mapping) per class: the rig, the class's fault, ``sample:``."""
    base = {k: v for k, v in rig.items() if k != "sweep"}
    base.setdefault("simulation", {})
    base["simulation"]["duration_s"] = domain["duration_s"]
    base["simulation"]["warmup_s"] = domain["warmup_s"]
    params = dict(domain["common"])
    relative = dict(domain["relative"])
    modes = resolved_value(base, "sensor.path.modes") or []
    for i in range(len(modes)):
        for key, factor in domain.get("each_mode", {}).items():
            relative[f"sensor.path.modes.{i}.{key}"] = factor
    for path, factor in relative.items():
        value = resolved_value(base, path)
        if not isinstance(value, (int, float)) or value <= 0:
            print(f"  relative spread of {path}: no positive calibrated value, left out")
            continue
        lo, hi = value / factor, value * factor
        params[path] = {"dist": "loguniform", "low": float(lo), "high": float(hi)}
    sweeps = {}
    for k, (label, spec) in enumerate(domain["classes"].items()):
        sweep = copy.deepcopy(base)
        sweep["name"] = f"sim2real {label}"
        sweep["faults"] = copy.deepcopy(spec["faults"])
        sweep["sweep"] = {
            "sample": {
                "n": domain["runs_per_class"],
                "method": domain["method"],
                "seed": domain["seed"] + k,
                "params": {**params, **spec["params"]},
            }
        }
        sweeps[label] = sweep
    return sweeps


def stage(name: str, times: dict, func, *args):
    started = time.perf_counter()
    print(f"\n== {name}", flush=True)
    result = func(*args)
    times[name] = time.perf_counter() - started
    print(f"== {name}: {times[name]:.1f} s", flush=True)
    return result


def run_sweeps(sweeps: dict[str, dict], out: Path, jobs: int) -> list[Path]:
    datasets = []
    for label, sweep in sweeps.items():
        cfg = out / "sweeps" / f"{label}.yaml"
        cfg.parent.mkdir(parents=True, exist_ok=True)
        cfg.write_text(yaml.safe_dump(sweep, sort_keys=False))
        h5 = out / f"sim_{label}.h5"
        bearing("sweep", cfg, "-o", h5, "-j", jobs, "--no-progress")
        datasets.append(h5)
    return datasets


def run_features(datasets: list[Path], jobs: int) -> list[Path]:
    tables = []
    for h5 in datasets:
        table = h5.with_suffix(".parquet")
        bearing("features", h5, "-o", table, "-j", jobs)
        tables.append(table)
    return tables


def run_train(tables: list[Path], out: Path) -> Path:
    model = out / "model.joblib"
    bearing("train", *tables, "-o", model, "--validate")
    return model


def run_evaluate(model: Path, files: list[Path], pins: Path | None, out: Path, window_s) -> str:
    real = out / "real.h5"
    extra = ["--pins", pins] if pins else []
    bearing("import", "cwru", *files, *extra, "-o", real, "--force")
    report = bearing("evaluate", model, real, "--window-s", window_s, capture=True)
    print(report, end="")
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument(
        "--data", type=Path, default=REPO.parent / "shared" / "data" / "cwru",
        help="folder of the CWRU Bearing Data Center .mat files (default: ../shared/data/cwru)",
    )  # fmt: skip
    parser.add_argument("-j", "--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--domain", type=Path, default=DOMAIN, help="domain randomisation file")
    parser.add_argument("--runs-per-class", type=int, help="override the domain file's count")
    parser.add_argument("--duration-s", type=float, help="override the run (= window) length")
    parser.add_argument("--pins", type=Path, help="extra CWRU pins (excerpts), see bearing import")
    parser.add_argument(
        "--calibration-check-s", type=float, default=CALIBRATION_CHECK_S,
        help="seconds of healthy rig `bearing calibrate` simulates to check its fit",
    )  # fmt: skip
    parser.add_argument(
        "--no-real", action="store_true",
        help="stop after training (held-out simulated check only; no real fault record read)",
    )  # fmt: skip
    args = parser.parse_args(argv)
    if not args.data.is_dir():
        parser.error(f"--data {args.data}: no such folder")
    args.out.mkdir(parents=True, exist_ok=True)
    domain = yaml.safe_load(args.domain.read_text())
    if args.runs_per_class:
        domain["runs_per_class"] = args.runs_per_class
    if args.duration_s:
        domain["duration_s"] = args.duration_s
    files = sorted(args.data.glob("*.mat"))
    pins = json.loads(args.pins.read_text()) if args.pins else None
    times: dict[str, float] = {}
    started = time.perf_counter()
    rig = stage(
        "calibrate", times, calibrate, files, pins, args.pins, args.out, args.calibration_check_s
    )
    sweeps = class_sweeps(rig, domain)
    datasets = stage("sweep", times, run_sweeps, sweeps, args.out, args.jobs)
    tables = stage("features", times, run_features, datasets, args.jobs)
    model = stage("train", times, run_train, tables, args.out)
    window_s = domain["duration_s"]
    if not args.no_real:
        stage("evaluate", times, run_evaluate, model, files, args.pins, args.out, window_s)
    total = time.perf_counter() - started
    print("\nstage times (wall):")
    for name, seconds in times.items():
        print(f"  {name:10s} {seconds:8.1f} s")
    print(f"  {'total':10s} {total:8.1f} s ({total / 60:.1f} min)")
    print(f"model: {args.out / 'model.joblib'}")
    return 0 if math.isfinite(total) else 1


if __name__ == "__main__":
    sys.exit(main())
