"""Test helper, imported by the Dask workers of tests/test_dask_backend.py (never by the
package): a ``task`` for ``run_sweep`` that kills its worker process with SIGSEGV when the
run's name is ``CRASHING_NAME``, as a run that segfaults in native code would, gives
``simulate_run`` a scenario it cannot read when the name is ``RAISING_NAME``, and
simulates every other run as the product does (``runner.simulate_run``)."""

from __future__ import annotations

import os
import signal

from bearing_cli.runner import simulate_run

CRASHING_NAME = "segfault"
RAISING_NAME = "raises"


def simulate_or_crash(run_id: str, resolved: dict):
    if resolved.get("name") == CRASHING_NAME:
        os.kill(os.getpid(), signal.SIGSEGV)
    if resolved.get("name") == RAISING_NAME:  # an unexpected exception: caught, "error"
        return simulate_run(run_id, {**resolved, "bearing": {"designation": "no such"}})
    return simulate_run(run_id, resolved)
