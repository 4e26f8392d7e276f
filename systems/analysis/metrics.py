"""Metrics the papers report, computed from recorded time series (numpy)."""
from __future__ import annotations

import math

import numpy as np

from systems.analysis.sums import Sums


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


# Student's t at 0.975 (a two-sided 95 % interval) for 1 to 30 degrees of freedom: the values
# scipy.special.stdtrit(dof, 0.975) gives (tests/systems/test_streamed_results.py holds them to
# scipy.stats.t.ppf), so that a run's metrics need not import scipy.special (13 MB) for one number
T_975 = (12.706204736174694, 4.302652729749462, 3.1824463052837078, 2.7764451051977934, 2.5705818356363146,
         2.4469118511449786, 2.364624251592784, 2.306004135204166, 2.262157162798205, 2.228138851986274,
         2.200985160091639, 2.1788128296672284, 2.1603686564627913, 2.144786687917804, 2.131449545559776,
         2.1199052992212546, 2.1098155778333156, 2.1009220402410382, 2.0930240544083087, 2.085963447265864,
         2.0796138447276795, 2.0738730679040254, 2.0686576104190486, 2.0638985616280245, 2.0595385527532972,
         2.0555294386428735, 2.0518305164802846, 2.0484071417952454, 2.045229642132703, 2.0422724563012378)


def t_quantile(n, level=0.95) -> float:
    """Student's t quantile of a two-sided interval at `level` from n samples (n - 1 degrees of
    freedom): from the table T_975 for a 95 % interval of up to 31 samples, else from
    scipy.special (scipy.stats costs a run seconds of import for this one number)."""
    if level == 0.95 and 1 <= n - 1 <= len(T_975):
        return T_975[n - 2]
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
    sums = Sums(len(g), batches)
    sums.add(0, g=g, f=f)
    return ratio_interval(sums, "g", "f", level)


def batch_ratios(sums: Sums, num, den):
    """The squared ratio of each batch: its mean of num over the window's mean of den (the ratio's
    scatter is the numerator's: a window's batches share one denominator)."""
    return sums.batch_means(num) / sums.head_mean(den)


def ratio_interval(sums: Sums, gear, flywheel, level=0.95):
    """ms_ratio_interval from the Sums of the two mean squares (named gear and flywheel) over a
    window, however it was read."""
    if sums.batches < 2 or sums.per < 2:
        return float("nan"), float("nan"), []
    ri2 = batch_ratios(sums, gear, flywheel)
    half = t_quantile(sums.batches, level) * ri2.std(ddof=1) / np.sqrt(sums.batches)
    return (float(np.sqrt(max(ri2.mean() - half, 0.0))), float(np.sqrt(ri2.mean() + half)),
            [float(x) for x in np.sqrt(ri2)])


def settling(sums: Sums, num, den, level=0.95):
    """Has the ratio sqrt(num / den) over a window (RI from the Sums of its mean squares) settled?
    The window's first and last batches // 2 batches (its halves) give each half's ratio, and
    the difference of the halves' batch ratios (those of ratio_interval) its interval by Welch's
    t: a start that has not decayed, or a drift, shows as halves that differ beyond their scatter.
    {"halves": [first, second], "drift_ci95": [lo, hi] of second^2 - first^2 over the batches,
    "settled": the interval holds 0}, or None for fewer than 4 batches.  A transient that dies
    within the first batch alone inflates that half's scatter and can pass: the window law of
    docs/convergence.md (t_settle, the window's length) is the guard for that one."""
    if sums.batches < 4 or sums.per < 2 or not sums.head_mean(den) > 0.0:
        return None
    k = sums.batches // 2
    ri2 = batch_ratios(sums, num, den)
    a, b = ri2[:k], ri2[-k:]
    va, vb = a.var(ddof=1) / k, b.var(ddof=1) / k
    d = float(b.mean() - a.mean())
    if va + vb > 0.0:
        df = (va + vb) ** 2 / ((va * va + vb * vb) / (k - 1))  # Welch-Satterthwaite
        half = t_quantile(int(max(1.0, math.floor(df))) + 1, level) * math.sqrt(va + vb)
    else:
        half = 0.0
    halves = [float(np.sqrt(sums.batch[num][sl].sum() / sums.batch[den][sl].sum())) if sums.batch[den][sl].sum() > 0
              else float("nan") for sl in (slice(0, k), slice(sums.batches - k, sums.batches))]
    return {"halves": halves, "drift_ci95": [d - half, d + half], "settled": bool(abs(d) <= half)}


def unsettled(metrics: dict) -> list:
    """A warning for each metric NAME whose NAME_settled is False (settling), with its halves: a
    number a user would quote from a window its start still shapes."""
    out = []
    for key, ok in metrics.items():
        if key.endswith("_settled") and ok is False:
            name = key[: -len("_settled")]
            first, second = (metrics.get(f"{name}_halves") or [float("nan")] * 2)[:2]
            out.append(f"unsettled: {name} is {first:.4g} over the metrics' window's first half and {second:.4g} over "
                       f"its second, apart beyond their scatter (batch means, 95 %): the start has not decayed or the "
                       f"run drifts; start the window later (t_settle), run longer, or start = 'operating'")
    return out


def every_step_ms(results, name, t0):
    """The compiled engine's mean square of `name` over every step of (t0, end] per output
    interval (None when the run did not keep it): row k holds the steps of (t_{k-1}, t_k]."""
    window = every_step_window(results, t0)
    return None if window is None or name not in window else np.asarray(window[name])


def every_step_window(results, t0):
    """The rows of the compiled engine's every-step mean squares (Results, one column per signal)
    over (t0, end], or None when the run did not keep them."""
    ms = results.meta.get("every_step")
    if ms is None or len(ms.time) != len(results.time) or len(results.time) < 2:
        return None
    return ms.after(t0 + 0.5 * (results.time[1] - results.time[0]))


def on_grid(t, interval, dt=None):
    """Mask of the samples that fall on a grid of `interval` (the paper's 0.1 ms sampling from a
    finer record), or None when the record is coarser than the grid or not a divisor of it.  dt:
    the record's interval, where t is one block of a longer record (else from t's first two)."""
    t = np.asarray(t, float)
    if dt is None:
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
MAX_SEGMENT = 2 ** 16  # samples: 0.15 Hz at the default 10 kHz; a longer window averages more segments


def welch_db(t, x, ref=1.0, segments=8):
    """Averaged power spectrum (Welch: Hann segments, half overlap, mean removed per segment) in
    dB re ref: (frequencies Hz, levels dB, segment length).  scaling='spectrum' gives each bin the
    mean square of the component it holds, so a sine of amplitude A on a bin reads
    10 log10(A^2 / 2 / ref^2) = 20 log10(A_rms / ref): the level of its RMS.  About `segments`
    segments of a power-of-two length, at most MAX_SEGMENT; their average trades frequency
    resolution (fs / nperseg) for a spread of the estimate about 1 / sqrt(2 segments - 1) of
    what one FFT gives."""
    from systems.results import Results

    return welch_db_of(Results(t, {"x": x}, {}), "x", ref, segments)


def welch_db_of(results, name, ref=1.0, segments=8):
    """welch_db of one column of a Results, read a block at a time: the segments are those of one
    Welch average over the whole column (each block carries the part of a segment that runs on
    into the next).  Written with numpy's FFT: scipy.signal costs a run 1.5 s of import and 50 MB
    for this one average; tests/systems/test_streamed_results.py holds it to scipy.signal.welch."""
    n = len(results.time)
    if n < 16:
        return np.zeros(0), np.zeros(0), 0
    fs = (n - 1) / float(results.time[-1] - results.time[0])
    nperseg = min(int(2 ** np.floor(np.log2(max(16, 2 * n // (segments + 1))))), MAX_SEGMENT)
    hop = nperseg // 2
    window = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(nperseg) / nperseg)  # Hann, periodic (scipy's 'hann')
    total, count, rest = np.zeros(nperseg // 2 + 1), 0, np.zeros(0)
    for _, _, (x,) in results.chunks([name], multiple=hop):
        buf = np.concatenate([rest, x]) if rest.size else x
        m = (len(buf) - nperseg) // hop + 1 if len(buf) >= nperseg else 0  # the whole segments in buf
        for j in range(m):  # a segment at a time: four had cost a long run's plots 8 MB of their peak
            seg = buf[j * hop:j * hop + nperseg]
            total += np.abs(np.fft.rfft((seg - seg.mean()) * window)) ** 2  # detrend 'constant'
        count += m
        rest = buf[m * hop:].copy()  # a copy: the block's buffer is reused
    # scaling 'spectrum': the mean square of each bin's component; one-sided: the negative
    # frequencies folded onto the positive ones (not the DC bin, nor Nyquist's for an even length)
    p = total / count / window.sum() ** 2
    p[1:-1 if nperseg % 2 == 0 else None] *= 2.0
    return np.fft.rfftfreq(nperseg, 1.0 / fs), 10.0 * np.log10(np.maximum(p, 1e-300) / ref ** 2), nperseg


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


class ImpactTally:
    """The impacts and meshing states of one mesh with total backlash b, its recorded x, x_dot
    (and state) handed in a block at a time (impacts() on each; a block starts with the last
    sample of the block before, so a flank entered between two blocks is seen once)."""

    def __init__(self, b, states=False):
        self.b, self.states = b, states
        self.hits = {"drive": ([], []), "back": ([], [])}
        self.counts = {}

    def add(self, t, x, x_dot, pre=0, state=None):
        """pre: how many of the leading samples belong to the block before (0 or 1)."""
        for flank, (times, speeds) in impacts(t, x, x_dot, self.b).items():
            self.hits[flank][0].append(times)
            self.hits[flank][1].append(speeds)
        if state is not None:
            s = np.rint(np.asarray(state, float)[pre:]).astype(int)
        else:
            xs = np.asarray(x, float)[pre:]
            s = np.where(xs > 0.5 * self.b, 1, np.where(xs < -0.5 * self.b, -1, 0))
        for c, n in zip(*np.unique(s, return_counts=True)):
            self.counts[int(c)] = self.counts.get(int(c), 0) + int(n)

    def impacts(self) -> dict:
        """{'drive': (times, speeds), 'back': (times, speeds)} over every block."""
        return {flank: (np.concatenate(ts) if ts else np.zeros(0), np.concatenate(vs) if vs else np.zeros(0))
                for flank, (ts, vs) in self.hits.items()}

    def statistics(self, duration, counter=None) -> dict:
        """impact_statistics' dict; counter: the mesh's `impacts` output at the window's first and
        last sample."""
        out = {"duration_s": duration}
        for flank, (times, speeds) in self.impacts().items():
            out[f"{flank}_impacts"] = int(times.size)
            out[f"{flank}_impacts_per_s"] = times.size / duration if duration else float("nan")
            out[f"{flank}_v_impact_mean_m_s"] = float(speeds.mean()) if speeds.size else 0.0
            out[f"{flank}_v_impact_max_m_s"] = float(speeds.max()) if speeds.size else 0.0
        names = STATE_NAMES if self.states else {0: "separated", 1: "drive", -1: "back"}
        total = sum(self.counts.values())
        out["time_fraction"] = {names.get(c, str(c)): float(n) / total for c, n in sorted(self.counts.items())}
        if counter is not None:
            counted = float(counter[-1] - counter[0])
            seen = out["drive_impacts"] + out["back_impacts"]
            out["impacts_counted_by_mesh"] = int(counted)
            out["impacts_between_samples"] = int(max(counted - seen, 0))
        return out


def impact_statistics(t, x, x_dot, b, state=None, counter=None) -> dict:
    """Impact statistics of one mesh over the recorded window (SI units): impacts per second and
    mean / max impact velocity on each flank, the fraction of time in each meshing state (from
    the recorded `state` output where given, else from x: separated, drive, back), and the
    impacts the mesh counted itself (`counter`, its `impacts` output) against those the samples
    show."""
    t = np.asarray(t, float)
    tally = ImpactTally(b, states=state is not None)
    tally.add(t, x, x_dot, state=state)
    counter = (counter[0], counter[-1]) if counter is not None and len(counter) > 1 else None
    return tally.statistics(float(t[-1] - t[0]) if t.size > 1 else 0.0, counter)
