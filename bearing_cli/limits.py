"""Every cap on input size in one place, with why it is where it is.

The caps protect the machine, not the physics: a config that passes them can still be
refused by the scenario's field ranges. They are documented in ``docs/input.md``.
"""

from __future__ import annotations

# --- config files (``yamlio``) ----------------------------------------------------------
# The largest shipped config is 3 kB; a sweep listing every value by hand stays far below.
MAX_CONFIG_BYTES = 1 << 20  # 1 MiB, checked before parsing
# Nesting of mappings and lists: a scenario is 5 levels deep, a sweep of fault lists ~10.
MAX_YAML_DEPTH = 32
# Values of the document with every alias expanded (what the validators will walk): a
# 1 MiB file of distinct values has at most ~500 k of them; alias bombs get far beyond.
MAX_YAML_VALUES = 200_000

# --- sweeps (``sweep``) ----------------------------------------------------------------
# Runs of one dataset. Counted from the axes' lengths before anything is expanded; the
# expanded plan holds each run's resolved scenario (a few kB), so the cap bounds memory
# (about 1 GB at the cap) and the time of a dry run (about 30 s).
MAX_RUNS = 100_000

# --- one run (``scenario``) ------------------------------------------------------------
# The recording in memory: output rate (sample rate x oversampling) x duration x
# (integrated state rows + recorded channels) float64 values, plus the samples.
MAX_RUN_MEMORY_BYTES = 8 << 30  # 8 GiB
# Samples of a record: fewer give no spectrum to speak of (and 0 gave a cage speed of
# NaN). The feature commands need 64 per channel and skip shorter channels.
MIN_RUN_SAMPLES = 32

# --- workers (``runner``, ``features``) -------------------------------------------------
# More workers than tasks or than cores only adds start-up time and memory.
# Processes beyond one per core only add start-up time and memory to CPU-bound work.
MAX_WORKERS_PER_CORE = 1


def worker_count(requested: int, n_tasks: int) -> int:
    """Workers for ``n_tasks`` when the user asked for ``requested`` (-1: all cores,
    -2: all but one, as in joblib): never more than the tasks or than the cores."""
    from joblib import cpu_count

    cores = cpu_count()
    wanted = requested if requested > 0 else max(1, cores + 1 + requested)
    return max(1, min(wanted, n_tasks, MAX_WORKERS_PER_CORE * cores))
