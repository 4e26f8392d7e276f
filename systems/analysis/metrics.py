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


def rattle_index_interval(a_gear, a_flywheel, batches=10, level=0.95):
    """A confidence interval of RI by batch means.  RI^2 = mean(a_gear^2) / mean(a_flywheel^2):
    the window is cut into `batches` equal parts, the gear's mean square in each is taken over
    the flywheel's of the whole window (so the batches average to RI^2 exactly), and
    mean +- t(level, batches - 1) sd / sqrt(batches) bounds RI^2; its square roots bound RI.
    It says how far the window pins RI when the rattle is intermittent; the batches must be long
    against the rattle's correlation time (a few engine periods).  Returns (low, high, the
    batches' RI)."""
    from scipy.stats import t as student

    g, f = np.asarray(a_gear, float), np.asarray(a_flywheel, float)
    n = len(g) // batches
    if batches < 2 or n < 2:
        return float("nan"), float("nan"), []
    g, f = g[:n * batches], f[:n * batches]
    ri2 = (g * g).reshape(batches, n).mean(axis=1) / np.mean(f * f)
    half = student.ppf(0.5 + level / 2, batches - 1) * ri2.std(ddof=1) / np.sqrt(batches)
    return (float(np.sqrt(max(ri2.mean() - half, 0.0))), float(np.sqrt(ri2.mean() + half)),
            [float(x) for x in np.sqrt(ri2)])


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
