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
    g, f = np.asarray(a_gear, float), np.asarray(a_flywheel, float)
    return ms_ratio_interval(g * g, f * f, batches, level)


def ms_ratio_interval(ms_gear, ms_flywheel, batches=10, level=0.95):
    """rattle_index_interval from the signals' mean squares per sample (squared samples, or the
    every-step mean squares of the compiled engine's output intervals)."""
    from scipy.stats import t as student

    g, f = np.asarray(ms_gear, float), np.asarray(ms_flywheel, float)
    n = len(g) // batches
    if batches < 2 or n < 2:
        return float("nan"), float("nan"), []
    g, f = g[:n * batches], f[:n * batches]
    ri2 = g.reshape(batches, n).mean(axis=1) / np.mean(f)
    half = student.ppf(0.5 + level / 2, batches - 1) * ri2.std(ddof=1) / np.sqrt(batches)
    return (float(np.sqrt(max(ri2.mean() - half, 0.0))), float(np.sqrt(ri2.mean() + half)),
            [float(x) for x in np.sqrt(ri2)])


def every_step_ms(results, name, t0):
    """The compiled engine's mean square of `name` over every step of (t0, end] per output
    interval (None when the run did not keep it): row k holds the steps of (t_{k-1}, t_k]."""
    ms = results.meta.get("every_step_ms", {}).get(name)
    if ms is None or len(ms) != len(results.time) or len(results.time) < 2:
        return None
    return np.asarray(ms)[results.time > t0 + 0.5 * (results.time[1] - results.time[0])]


def on_grid(t, interval):
    """Mask of the samples that fall on a grid of `interval` (the paper's 0.1 ms sampling from a
    finer record), or None when the record is coarser than the grid or not a divisor of it."""
    t = np.asarray(t, float)
    if len(t) < 2:
        return None
    dt = float(t[1] - t[0])
    ratio = interval / dt
    if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
        return None
    q = t / interval
    return np.abs(q - np.round(q)) < 1e-6 * max(1.0, float(round(ratio)))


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
