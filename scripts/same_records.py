"""Are the records of two versions of the package bit-identical? (scripts/same_records.py)

A refactoring of the kernel, the model builder or the recording path must not change a
single stored number. ``write DIR`` runs a fixed set of cases through the CLI of the
installed package (``python -m bearing_cli``) into ``DIR``: every paper config, the
calibrated CWRU rig (housing and sensor path), two reduced sweeps (the demo sweep and the
CWRU conditions: healthy, inner, outer and ball defects) and one scenario that records
every channel kind with every fault mechanism at once (ball waviness, inner-race
roughness, an inner-race stiffness window, local defects on the inner race and on a ball,
gravity, unbalance and a speed ramp), so that neither the ``outer_only`` recording path
nor the full right-hand side goes unchecked; and that scenario once more with the implicit
``ros34pw2`` and ``ark436l2sa`` integrators (they read the contact geometry for their
Jacobians). The durations
are shortened to keep it to a few minutes on one core.

``compare A B`` then opens every HDF5 file of ``A`` and its namesake in ``B`` and
compares every dataset exactly (dtype, shape and ``np.array_equal``, NaNs equal) and
every attribute (JSON attributes parsed, so that only the fields that are volatile by
nature differ: wall times, creation times, versions, the command line and the paths
in it). It prints one line per difference
and ``RESULT identical=<n> different=<m>``; exit status 1 when anything differs.

    python scripts/same_records.py write /tmp/ref      # with the old version installed
    python scripts/same_records.py write /tmp/new      # with the new one
    python scripts/same_records.py compare /tmp/ref /tmp/new
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import yaml

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
# fields whose values differ between any two runs (how long, when, with what, where to)
VOLATILE = {"wall_time_s", "created", "updated", "versions", "command", "source"}
VOLATILE_SUFFIXES = ("_version", "_utc", "_at")

EVERY_CHANNEL = {
    "name": "every channel, every fault mechanism",
    "bearing": "6205-2RS",
    "operating": {
        "shaft_speed_hz": 30,
        "shaft_speed_end_hz": 34,
        "radial_load_n": 300,
        "unbalance_n": 20,
        "gravity": {"enabled": True},
    },
    "structure": {
        "housing": {
            "mass_kg": 4.0,
            "inertia_kg_m2": 0.02,
            "support": {
                "stiffness_x_n_per_m": 6.3e6,
                "stiffness_y_n_per_m": 6.3e6,
                "stiffness_rot_n_m_per_rad": 3200.0,
                "damping_x_n_s_per_m": 500.0,
                "damping_y_n_s_per_m": 500.0,
                "damping_rot_n_m_s_per_rad": 2.5,
            },
        }
    },
    "faults": [
        {"kind": "waviness", "surface": "ball", "amplitude_um": 0.2, "order": 3},
        {
            "kind": "roughness",
            "surface": "inner_race",
            "max_deviation_um": 0.3,
            "n_components": 5,
            "order_min": 2,
            "order_max": 20,
        },
        {
            "kind": "stiffness_window",
            "surface": "inner_race",
            "position_deg": 90,
            "window_deg": 20,
            "stiffness_factor": 0.7,
        },
        {"kind": "local_defect", "surface": "inner_race", "position_deg": 10, "width_mm": 0.3},
        {
            "kind": "local_defect",
            "surface": "ball",
            "ball_index": 2,
            "position_deg": 0,
            "width_mm": 0.3,
            "depth_um": 2.0,
            "edge_radius_mm": 0.001,
            "n_edge_elements": 2,
        },
        {"kind": "local_defect", "surface": "outer_race", "position_deg": 270, "width_mm": 0.4},
    ],
    "sensor": {
        "sample_rate_hz": 20000,
        "channels": [
            "outer_ring.accel_x",
            "inner_ring.accel_y",
            "inner_ring.disp_x",
            "housing.accel_y",
            "sensor.accel_y",
            "cage.speed_hz",
            "ball0.inner_force_n",
            "ball2.outer_force_n",
            "ball1.cage_force_n",
            "ball3.spin_hz",
        ],
        "noise": {"accel_rms_m_s2": 0.1},
    },
    "simulation": {"duration_s": 0.05, "warmup_s": 0.01},
    "seed": 7,
}


def _shortened(path: Path, duration_s: float, **changes) -> dict:
    config = yaml.safe_load(path.read_text())
    config["simulation"]["duration_s"] = duration_s
    for key, value in changes.items():
        config[key] = value
    return config


def cases() -> dict[str, tuple[str, dict]]:
    """``name -> (command, config)`` of every case."""
    out = {}
    for path in sorted(CONFIGS.glob("paper_*.yaml")):
        out[path.stem] = ("simulate", _shortened(path, 0.05))
    out["cwru_rig"] = ("simulate", _shortened(CONFIGS / "sim2real" / "cwru_rig.yaml", 0.1))
    out["every_channel"] = ("simulate", EVERY_CHANNEL)
    implicit = {**EVERY_CHANNEL, "name": "every channel, ros34pw2"}
    implicit["simulation"] = {"duration_s": 0.01, "warmup_s": 0.005, "method": "ros34pw2"}
    out["every_channel_ros34pw2"] = ("simulate", implicit)
    imex = {**EVERY_CHANNEL, "name": "every channel, ark436l2sa"}
    imex["simulation"] = {"duration_s": 0.01, "warmup_s": 0.005, "method": "ark436l2sa"}
    out["every_channel_ark436l2sa"] = ("simulate", imex)
    demo = _shortened(CONFIGS / "demo_sweep.yaml", 0.05)
    demo["sweep"]["grid"] = {"operating.shaft_speed_hz": {"start": 20, "stop": 40, "num": 2}}
    demo["sweep"]["repeats"] = 1
    out["demo_sweep"] = ("sweep", demo)
    cwru = _shortened(CONFIGS / "cwru_6205_1797rpm.yaml", 0.05)
    (rates,) = [z for z in cwru["sweep"]["zip"] if "sensor.sample_rate_hz" in z]
    at_48k = rates["sensor.sample_rate_hz"].index(48000)
    rates.update({path: [values[at_48k]] for path, values in rates.items()})
    out["cwru_sweep"] = ("sweep", cwru)
    return out


def write(directory: Path, only: str | None) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    for name, (command, config) in cases().items():
        if only and only not in name:
            continue
        yaml_path = directory / f"{name}.yaml"
        yaml_path.write_text(yaml.safe_dump(config, sort_keys=False))
        out = directory / f"{name}.h5"
        args = [sys.executable, "-m", "bearing_cli", command, str(yaml_path), "-o", str(out)]
        args += ["--force"] if command == "simulate" else ["-j", "1", "--recompute"]
        if command == "sweep":
            args.append("--no-progress")
        print("::", name, flush=True)
        subprocess.run(args, check=True)


def _volatile(key: str) -> bool:
    return key in VOLATILE or key.endswith(VOLATILE_SUFFIXES)


def _strip(value):
    if isinstance(value, dict):
        return {k: _strip(v) for k, v in value.items() if not _volatile(k)}
    if isinstance(value, list):
        return [_strip(v) for v in value]
    return value


def _attr(value):
    """An attribute as comparable data: JSON text parsed, volatile fields dropped."""
    if isinstance(value, bytes):
        value = value.decode()
    if isinstance(value, str):
        try:
            return _strip(json.loads(value))
        except ValueError:
            return value
    return value


def _same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.names:  # a table: column by column, the volatile ones left out
        return all(_same(a[n], b[n]) for n in a.dtype.names if not _volatile(n))
    if a.dtype.kind in "fc":
        return bool(np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a, b))


def _text(dataset: h5py.Dataset):
    """A scalar text dataset (JSON metadata, scenario YAML) as comparable data."""
    value = dataset[()]
    return _attr(value) if isinstance(value, bytes | str) else None


def compare_files(a: Path, b: Path) -> list[str]:
    diffs = []
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names_a, names_b = [], []
        fa.visit(names_a.append)
        fb.visit(names_b.append)
        if sorted(names_a) != sorted(names_b):
            diffs.append(f"{a.name}: objects differ: {sorted(set(names_a) ^ set(names_b))}")
        for name in ["/", *sorted(set(names_a) & set(names_b))]:
            oa, ob = fa[name], fb[name]
            keys = sorted(k for k in set(oa.attrs) | set(ob.attrs) if not _volatile(k))
            for key in keys:
                if key not in oa.attrs or key not in ob.attrs:
                    diffs.append(f"{a.name}:{name}@{key}: on one side only")
                    continue
                va, vb = _attr(oa.attrs[key]), _attr(ob.attrs[key])
                same = va == vb if isinstance(va, dict | list | str) else _same(va, vb)
                if not same:
                    diffs.append(f"{a.name}:{name}@{key}: {va!r} != {vb!r}"[:300])
            if isinstance(oa, h5py.Dataset):
                text = _text(oa) if oa.shape == () else None
                if text is not None:
                    if text != _text(ob):
                        diffs.append(f"{a.name}:{name}: text differs")
                elif not _same(oa[()], ob[()]):
                    diffs.append(f"{a.name}:{name}: values differ")
    return diffs


def compare(ref: Path, new: Path) -> int:
    files = sorted(ref.glob("**/*.h5"))
    identical, diffs = 0, []
    for a in files:
        b = new / a.relative_to(ref)
        if not b.exists():
            diffs.append(f"{b}: missing")
            continue
        found = compare_files(a, b)
        diffs += found
        identical += not found
    for line in diffs:
        print(line)
    print(f"RESULT identical={identical} different={len(files) - identical}")
    return 1 if diffs else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    w = sub.add_parser("write", help="run every case into DIR")
    w.add_argument("directory", type=Path)
    w.add_argument("-k", dest="only", help="only the cases whose name contains this")
    c = sub.add_parser("compare", help="compare the records of two directories")
    c.add_argument("ref", type=Path)
    c.add_argument("new", type=Path)
    args = parser.parse_args()
    if args.command == "write":
        write(args.directory, args.only)
        return 0
    return compare(args.ref, args.new)


if __name__ == "__main__":
    sys.exit(main())
