"""The status of a run, as stored in a dataset and reported by a sweep.

Imported by the sweep's workers (``runner.simulate_run``), so it imports nothing: no
numba, no h5py, no pandas.
"""

DONE = "done"
# the simulation diverged, or the model refused the inputs: deterministic, so the run is
# kept and not recomputed (``--retry-failed`` forces it)
FAILED = "failed"
# an unexpected exception or a dead worker: stored, and recomputed by the next invocation
ERROR = "error"
STATUSES = (DONE, FAILED, ERROR)
