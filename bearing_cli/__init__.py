"""bearing: synthetic, labelled vibration datasets of ball bearings from a planar
multibody simulation (Strackeljan, Goreczka & Doguer, high-speed bearing faults).

Library API::

    import bearing_cli
    scenario = bearing_cli.load_scenario("configs/paper_6003_healthy.yaml")
    result = bearing_cli.simulate(scenario)      # signals, diagnostics, label
    runs, signals = bearing_cli.load("data.h5")  # a dataset written by the CLI

Names are imported lazily so that ``bearing --help`` does not load numba.
"""

from __future__ import annotations

import importlib

__version__ = "0.3.2"

_API = {
    "load_scenario": "bearing_cli.scenario",
    "Scenario": "bearing_cli.scenario",
    "ScenarioError": "bearing_cli.scenario",
    "simulate": "bearing_cli.simulation",
    "build_model": "bearing_cli.simulation",
    "SimulationResult": "bearing_cli.result",
    "SimulationError": "bearing_cli.result",
    "load": "bearing_cli.dataset.reader",
    "open_dataset": "bearing_cli.dataset.reader",
    "kinematic_frequencies": "bearing_cli.geometry",
    "lookup_bearing": "bearing_cli.geometry",
}

__all__ = sorted(_API)


def __getattr__(name: str):
    if name in _API:
        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'bearing_cli' has no attribute {name!r}")
