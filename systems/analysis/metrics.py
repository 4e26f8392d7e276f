"""Metrics the papers report, computed from recorded time series (numpy)."""
from __future__ import annotations

import numpy as np


def rms(x) -> float:
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else float("nan")


def rattle_index(a_gear, a_flywheel) -> float:
    """Seed 004 eq. (8), after Padmanabhan et al.: rms of the unloaded gear's angular
    acceleration over that of the flywheel."""
    return rms(a_gear) / rms(a_flywheel)


def rdte(x) -> float:
    """Seed 000 §5.3: RMS of the dynamic transmission error."""
    return rms(x)


def odte(x) -> float:
    """Seed 000 §5.3: the oscillating component of the DTE, its RMS about the mean."""
    x = np.asarray(x, dtype=float)
    return rms(x - x.mean())


def spectrum(t, x):
    """One-sided amplitude spectrum with a Hann window: (frequencies Hz, amplitudes)."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    if x.size < 4:
        return np.zeros(0), np.zeros(0)
    dt = float(np.mean(np.diff(t)))
    w = np.hanning(x.size)
    X = np.fft.rfft((x - x.mean()) * w)
    amp = 2.0 * np.abs(X) / w.sum()
    return np.fft.rfftfreq(x.size, dt), amp
