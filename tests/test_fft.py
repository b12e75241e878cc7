"""bearing_cli/fft.py: the radix-2 DFT of the noise path is numpy's DFT (to rounding),
inverts itself, and refuses lengths it does not cover."""

from __future__ import annotations

import numpy as np
import pytest

from bearing_cli import fft


@pytest.mark.parametrize("n", [1, 2, 4, 64, 4096])
def test_the_transform_is_numpys_dft(n):
    """Against ``numpy.fft`` on complex Gaussian data: rounding of ``log2 n`` butterflies,
    below 1e-14 of the largest coefficient; the inverse returns the data."""
    rng = np.random.default_rng(n)
    x = rng.standard_normal(n) + 1j * rng.standard_normal(n)
    spectrum = fft.fft(x)
    scale = np.abs(spectrum).max()
    np.testing.assert_allclose(spectrum, np.fft.fft(x), rtol=0, atol=1e-14 * scale)
    np.testing.assert_allclose(fft.ifft(spectrum), x, rtol=0, atol=1e-14 * np.abs(x).max())


def test_next_power_of_two():
    assert [fft.next_power_of_two(n) for n in (0, 1, 2, 3, 1000, 1024, 1025)] == [
        1, 1, 2, 4, 1024, 1024, 2048,
    ]  # fmt: skip


def test_other_lengths_are_refused():
    with pytest.raises(ValueError, match="power-of-two length, got 12"):
        fft.fft(np.zeros(12))
