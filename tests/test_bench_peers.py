"""scripts/bench_peers.py without EXUDYN (an optional extra): the parameter mappings it
relies on and its band statistic. Speed is measured by running the script."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import load_script


def _script():
    return load_script("bench_peers")


def test_restitution_gives_bearings_hunt_crossley_damping():
    """EXUDYN's Hunt-Crossley damping is 1.5 K (1 - e) / v_impact with v_impact floored
    (its documentation of ObjectContactSphereSphere); at the floor the mapping returns
    bearing's chi exactly, for the race (0.2 s/m) and pocket (5 s/m) defaults."""
    peers = _script()
    for chi in (0.2, 5.0):
        e = peers._restitution(chi)
        assert 0 < e < 1
        assert 1.5 * (1 - e) / peers.IMPACT_SPEED_FLOOR_M_S == pytest.approx(chi, rel=1e-12)


def test_band_rms_on_jittered_instants():
    """A 1 kHz sine of amplitude 2 plus an 8 kHz one, sampled at the first step end after
    each 1/48 kHz (instants jittered by up to 3 us, as EXUDYN writes them): the 0-5 kHz
    RMS is the 1 kHz sine's, 2 / sqrt(2), within 1 % (linear interpolation onto the grid
    attenuates 1 kHz by < 0.1 %)."""
    peers = _script()
    rng = np.random.default_rng(3)
    t = np.arange(4800) / 48_000 + rng.uniform(0, 3e-6, 4800)
    x = 2 * np.sin(2 * np.pi * 1000 * t) + np.sin(2 * np.pi * 8000 * t)
    assert peers.band_rms(t, x, 0.0) == pytest.approx(np.sqrt(2), rel=0.01)
    assert np.isnan(peers.band_rms(t, x, 1.0))  # nothing recorded after t = 1 s
