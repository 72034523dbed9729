"""The dominant frequency of a time history is the located maximum of its windowed DTFT.

Reference: a brute-force evaluation of the same DTFT magnitude on 20 001 frequencies
across the two bins around the peak (an independent sampling of the same function), and
a pure sinusoid, whose Hann-windowed DTFT peaks at its frequency up to the tiny pull of
the negative-frequency image.
"""

from __future__ import annotations

import numpy as np

from flexpkm.dynamics.thesis import dominant_frequency


def _dtft_mag(x: np.ndarray, dt: float, f: np.ndarray) -> np.ndarray:
    xw = (x - x.mean()) * np.hanning(x.size)
    n = np.arange(x.size)
    return np.abs(np.exp(-2j * np.pi * dt * np.outer(f, n)) @ xw)


def test_located_between_the_padded_bins() -> None:
    dt, n = 1e-4, 1000  # 0.1 s: the padded bins are 0.625 Hz apart
    t = dt * np.arange(n)
    x = np.sin(2 * np.pi * 283.37 * t) + 0.3 * np.sin(2 * np.pi * 611.1 * t + 0.4)
    f = dominant_frequency(t, x)
    df = 1.0 / (16 * n * dt)
    dense = np.linspace(f - 2 * df, f + 2 * df, 20_001)
    mag = _dtft_mag(x, dt, dense)
    f_ref = dense[int(np.argmax(mag))]
    assert abs(f - f_ref) <= (dense[1] - dense[0])
    assert _dtft_mag(x, dt, np.array([f]))[0] >= mag.max() * (1 - 1e-12)
    # a pure sinusoid of 28 cycles: the peak sits at its frequency (image pull < 1e-3 Hz)
    assert abs(f - 283.37) < 1e-2


def test_does_not_depend_on_the_record_phase() -> None:
    dt, n = 2e-4, 800
    t = dt * np.arange(n)
    fs = [dominant_frequency(t, np.cos(2 * np.pi * 97.3 * t + p)) for p in (0.0, 1.0, 2.0)]
    assert max(fs) - min(fs) < 0.05
