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


def t_quantile(n, level=0.95) -> float:
    """Student's t quantile of a two-sided interval at `level` from n samples (n - 1 degrees of
    freedom).  From scipy.special: scipy.stats costs a run seconds of import for this one number,
    and stdtrit gives the same bits."""
    from scipy.special import stdtrit

    return float(stdtrit(n - 1, 0.5 + level / 2))


def mean_interval(values, level=0.95):
    """(mean, half width of its interval at `level`) of independent values (runs of an ensemble,
    windows far enough apart); nan half width for fewer than two."""
    v = np.asarray(values, float)
    if len(v) < 2:
        return float(v.mean()) if len(v) else float("nan"), float("nan")
    return float(v.mean()), t_quantile(len(v), level) * float(v.std(ddof=1)) / float(np.sqrt(len(v)))


def ms_ratio_interval(ms_gear, ms_flywheel, batches=10, level=0.95):
    """rattle_index_interval from the signals' mean squares per sample (squared samples, or the
    every-step mean squares of the compiled engine's output intervals)."""
    g, f = np.asarray(ms_gear, float), np.asarray(ms_flywheel, float)
    n = len(g) // batches
    if batches < 2 or n < 2:
        return float("nan"), float("nan"), []
    g, f = g[:n * batches], f[:n * batches]
    ri2 = g.reshape(batches, n).mean(axis=1) / np.mean(f)
    half = t_quantile(batches, level) * ri2.std(ddof=1) / np.sqrt(batches)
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


# -- spectra -----------------------------------------------------------------------------------
def welch_db(t, x, ref=1.0, segments=8):
    """Averaged power spectrum (Welch: Hann segments, half overlap, mean removed per segment) in
    dB re ref: (frequencies Hz, levels dB, segment length).  scaling='spectrum' gives each bin the
    mean square of the component it holds, so a sine of amplitude A on a bin reads
    10 log10(A^2 / 2 / ref^2) = 20 log10(A_rms / ref): the level of its RMS.  About `segments`
    segments of a power-of-two length; their average trades frequency resolution (fs / nperseg)
    for a spread of the estimate about 1 / sqrt(2 segments - 1) of what one FFT gives."""
    from scipy.signal import welch

    t, x = np.asarray(t, float), np.asarray(x, float)
    if x.size < 16:
        return np.zeros(0), np.zeros(0), 0
    fs = 1.0 / float(np.mean(np.diff(t)))
    nperseg = int(2 ** np.floor(np.log2(max(16, 2 * x.size // (segments + 1)))))
    f, p = welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant",
                 scaling="spectrum")
    return f, 10.0 * np.log10(np.maximum(p, 1e-300) / ref ** 2), nperseg


# dB references: 1 of the signal's SI unit, except lengths on the line of action, read in um
DB_REF = {"m": (1e-6, "1 um")}


def db_reference(unit):
    """(reference value in the signal's SI unit, its text) for a level in dB."""
    return DB_REF.get(unit, (1.0, f"1 {unit}" if unit and unit != "1" else "1"))


# -- impacts and meshing states ----------------------------------------------------------------
STATE_NAMES = {0: "separated", 1: "drive_single", 2: "drive_double", 3: "drive_triple", -1: "back_single",
               -2: "back_double", -3: "back_triple", 9: "wedged"}


def impacts(t, x, x_dot, b):
    """The impacts seen in a recorded DTE x(t) of a mesh with total backlash b: every sample
    pair where x enters a flank (drive: x > b/2; back: x < -b/2) from outside it.  Time: where
    the straight line between the two samples crosses the flank; impact velocity: the approach
    speed at the last sample before the flank, x_dot on the drive flank and -x_dot on the back
    (in free flight the speed barely changes, while the sample inside the flank may already be
    rebounding).  Returns {'drive': (times, speeds), 'back': (times, speeds)}.  A contact that
    begins and ends between two samples is not seen: metrics() sets the count against the
    mesh's own impact counter, which counts at every step."""
    t, x, v = (np.asarray(a, float) for a in (t, x, x_dot))
    out = {}
    for flank, sign in (("drive", 1.0), ("back", -1.0)):
        p = sign * x - 0.5 * b  # penetration of this flank
        i = np.nonzero((p[1:] > 0.0) & (p[:-1] <= 0.0))[0]
        frac = -p[i] / (p[i + 1] - p[i])
        out[flank] = (t[i] + frac * (t[i + 1] - t[i]), sign * v[i])
    return out


def impact_statistics(t, x, x_dot, b, state=None, counter=None) -> dict:
    """Impact statistics of one mesh over the recorded window (SI units): impacts per second and
    mean / max impact velocity on each flank, the fraction of time in each meshing state (from
    the recorded `state` output where given, else from x: separated, drive, back), and the
    impacts the mesh counted itself (`counter`, its `impacts` output) against those the samples
    show."""
    t = np.asarray(t, float)
    duration = float(t[-1] - t[0]) if t.size > 1 else 0.0
    hits = impacts(t, x, x_dot, b)
    out = {"duration_s": duration}
    for flank, (times, speeds) in hits.items():
        out[f"{flank}_impacts"] = int(times.size)
        out[f"{flank}_impacts_per_s"] = times.size / duration if duration else float("nan")
        out[f"{flank}_v_impact_mean_m_s"] = float(speeds.mean()) if speeds.size else 0.0
        out[f"{flank}_v_impact_max_m_s"] = float(speeds.max()) if speeds.size else 0.0
    if state is not None:
        s = np.rint(np.asarray(state, float)).astype(int)
    else:
        x = np.asarray(x, float)
        s = np.where(x > 0.5 * b, 1, np.where(x < -0.5 * b, -1, 0))
    codes, counts = np.unique(s, return_counts=True)
    names = STATE_NAMES if state is not None else {0: "separated", 1: "drive", -1: "back"}
    out["time_fraction"] = {names.get(int(c), str(int(c))): float(n) / s.size for c, n in zip(codes, counts)}
    if counter is not None and len(counter) > 1:
        counted = float(counter[-1] - counter[0])
        seen = out["drive_impacts"] + out["back_impacts"]
        out["impacts_counted_by_mesh"] = int(counted)
        out["impacts_between_samples"] = int(max(counted - seen, 0))
    return out
