"""PNG plots of a run, as a rattle engineer reads them (matplotlib, Agg backend: no screen needed).

Every plot function draws from the Results it is given and returns what it drew,
{"path": file, "data": {label: arrays}}, so that tests check the data, not pixels.  The time
histories of a long run are drawn through their envelope (envelope(): each pixel column's
minimum and maximum, so no impact spike is lost); the metrics use every sample.
make_plots() chooses the data: the metrics' steady window by default, or the whole run with the
window shaded (window="all").

* DTE and phase plot relative to the flanks: x - b/2, so 0 is the drive flank, -b the back flank
  and the band between them the gap, whatever offset a loaded mesh carries;
* spectra: Welch-averaged power spectra in dB, the reference on the axis, with an axis of orders
  of the reference shaft where the system names one;
* a spectrogram where the reference speed changes over the window (a run-up);
* impacts: time, impact velocity and flank of each impact the samples show;
* load sharing, where a topology names the meshes that share a load (power split).
"""
from __future__ import annotations

import contextlib
import gc
import math
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
# figures made as Figure objects, not through pyplot: nothing here needs pyplot's figure
# manager, and importing it costs every run that plots a tenth of a second or more
from matplotlib.figure import Figure  # noqa: E402

from systems.analysis.meshes import mesh_impacts  # noqa: E402
from systems.analysis.metrics import db_reference, welch_db_of  # noqa: E402
from systems.analysis.sums import Sums  # noqa: E402
from systems.memory import trim  # noqa: E402

RUN_UP = 0.10  # a reference speed whose range over the window exceeds this fraction of its mean: a run-up


COLUMNS = 2400  # a plot is 810 px wide at 90 dpi: a minimum and a maximum per column is all the eye sees


def plain():
    """Tick labels as plain numbers.  A new formatter for each axis: a formatter keeps the axis it
    was last set on, so one shared by every figure kept the last figure it drew alive."""
    return matplotlib.ticker.FuncFormatter(lambda x, _: f"{x:g}")


def envelope(t, y, columns=None):
    """(t, y) thinned for drawing a long run: each pixel column's minimum and maximum kept, in
    their time order, so that no peak (an impact's spike) and no trough is lost, and the line drawn
    through them covers the same pixels.  At most 2 columns' worth of samples are drawn as they
    are.  For the eye only: every metric uses the full data."""
    from systems.results import Results

    tt, (yy,) = extremes_of(Results(t, {"y": y}, {}), ["y"], columns or COLUMNS)
    return tt, yy


def thin_curve(x, y, columns=None, log=False):
    """A curve over increasing x (a spectrum) thinned for drawing: each pixel column's minimum
    and maximum of y kept, the columns equal in x or, log=True, in log x (where a log axis puts
    them; there the sparse low frequencies keep every point).  Curves of at most 2 columns'
    worth of points are drawn as they are.  For the eye only: a spectrum's 32 768 points cost a
    figure 0.3 s of Agg's time and look the same as their 4 800 extremes."""
    x, y = np.asarray(x), np.asarray(y)
    columns = columns or COLUMNS
    if x.size <= 2 * columns:
        return x, y
    u = np.log(x) if log else x
    col = np.minimum(((u - u[0]) * (columns / (u[-1] - u[0]))).astype(np.int64), columns - 1)
    by = np.lexsort((y, col))  # by column, then by y within a column (nan last)
    first = np.flatnonzero(np.r_[True, col[by][1:] != col[by][:-1]])
    last = np.r_[first[1:] - 1, by.size - 1]
    keep = np.unique(np.concatenate([by[first], by[last]]))
    return x[keep], y[keep]


PHASE_COLUMNS = 20000  # a phase plot's loops overlap: its samples are thinned by time, keeping both coordinates' extremes


def extremes_of(results, names, columns):
    """The samples that keep each pixel column's minimum and maximum of every named column of a
    Results, read a block at a time (a long run's file is never held whole): the n samples cut
    into runs of n // columns samples (the last one shorter), and the first and last sample; all
    of them if n <= 2 columns.  Returns (time, [each column]) at the kept
    samples, in time order.  A run may span blocks (it is longer than a block in a very long run,
    or a block boundary falls in it): its extremes so far are carried to the next block, with the
    time and values at them, as numpy's argmin / argmax of the whole run would find them (the
    first of equal values)."""
    n = len(results.time)
    # at most every row, or the first and last rows and, per name, a minimum and a maximum of
    # each run (n // k of them, k = n // columns) and of the tail
    picked = _Picks(len(names), n if n <= 2 * columns else 2 + 2 * len(names) * (n // (n // columns) + 1))
    if n <= 2 * columns:
        for i, t, cols in results.chunks(names):
            picked.add(i, t, cols, np.arange(len(t)))
        return picked.result()
    # runs of k rows, then the tail [full, n), shorter than a run: cut into `columns` runs only, the
    # rest (up to columns - 1 runs of rows) was one run drawn as a straight line at the plot's end
    k = n // columns
    full = (n // k) * k
    run = None  # the run that goes on into the next block
    for i, t, cols in results.chunks(names):
        size = len(t)
        picked.add(i, t, cols, np.array([0] if i == 0 else [], int))
        if i + size == n:
            picked.add(i, t, cols, np.array([size - 1]))
        j = 0
        while j < size:
            if run is None:  # a run begins at row i + j
                g = i + j
                whole = (max(0, min(size, full - i) - j) // k) * k if g % k == 0 and g < full else 0
                if whole:  # whole runs inside the block at once
                    base = j + np.arange(whole // k) * k
                    for y in cols:
                        body = y[j:j + whole].reshape(whole // k, k)
                        picked.add(i, t, cols, base + np.argmin(body, axis=1))
                        picked.add(i, t, cols, base + np.argmax(body, axis=1))
                    j += whole
                    continue
                run = _Run(g // k * k + k if g < full else n, len(names))
            end = min(run.end - i, size)
            run.merge(i, t, cols, j, end)
            j = end
            if run.end <= i + size:
                picked.extend(run.picks)
                run = None
    return picked.result()


class _Picks:
    """Kept samples: their row, time and values, in one table of the most there can be, sorted
    once.  (A list of each block's few picks had cost a long run's phase plot 10 MB, the
    plots' peak of memory.)"""

    def __init__(self, n_names, most):
        self.table = np.empty((most, 2 + n_names))  # row, time, each name's value
        self.n = 0

    def add(self, i, t, cols, sel):
        """The block's rows sel (its first row is row i of the run)."""
        part = self.table[self.n:self.n + len(sel)]
        part[:, 0] = i + sel  # rows are below 2**53: exact as floats
        part[:, 1] = np.asarray(t)[sel]
        for c, y in enumerate(cols):
            part[:, 2 + c] = np.asarray(y)[sel]
        self.n += len(sel)

    def extend(self, picks):
        """(row, time, [values]) found across blocks."""
        for row, time, values in picks:
            self.table[self.n] = (row, time, *values)
            self.n += 1

    def result(self):
        names = self.table.shape[1] - 2
        if not self.n:
            return np.zeros(0), [np.zeros(0) for _ in range(names)]
        _, first = np.unique(self.table[:self.n, 0], return_index=True)
        kept = self.table[first]
        return kept[:, 1].copy(), [kept[:, 2 + c].copy() for c in range(names)]


class _Run:
    """A run that spans blocks: per name its minimum and maximum so far, with the row, the time
    and every name's value at each."""

    def __init__(self, end, n_names):
        self.end = end  # its first row after it
        self.best = [[None, None] for _ in range(n_names)]  # per name: [(value, row, time, values)] x (min, max)

    def merge(self, i, t, cols, a, b):
        for name, y in enumerate(cols):
            part = y[a:b]
            for side, at in ((0, a + int(np.argmin(part))), (1, a + int(np.argmax(part)))):
                old = self.best[name][side]
                v = float(y[at])
                better = old is None or (v < old[0] if side == 0 else v > old[0])
                if better or (math.isnan(v) and not math.isnan(old[0])):  # numpy's argmin: the first nan
                    self.best[name][side] = (v, i + at, float(t[at]), [float(c[at]) for c in cols])

    @property
    def picks(self):
        return [(row, time, values) for sides in self.best for (_, row, time, values) in sides]


def envelope_of(results, name, columns=None):
    """envelope() of one column of a Results, read a block at a time."""
    t, (y,) = extremes_of(results, [name], columns or COLUMNS)
    return t, y


LEFT_IN, RIGHT_IN = 1.0, 0.2  # figure margins [in]: the left one holds tick labels and the y label
PATH_CHUNK = 500  # vertices per piece Agg rasterizes: a path drawn whole holds a cell per pixel it crosses
#                    until the end, 300 MB for a long run's phase plot, 10 MB in pieces


def _subplots(nrows=1, ncols=1, figsize=None, **kw):
    """(figure, axes) as pyplot.subplots gives them."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kw)


def _save(fig, path, data, margins=None):
    """margins: (top, bottom, gap between rows) in inches, for a figure whose labels are known
    (the left margin holds tick labels and a y label at any length matplotlib's formatters give);
    None: matplotlib's tight layout.  Fixed margins cost nothing, where the tight layout is an
    extra pass of every tick and label, a tenth to a fifth of a second per figure."""
    if margins is None:
        fig.tight_layout()
    else:
        top, bottom, gap = margins
        w, h = fig.get_size_inches()
        rows = max((ax.get_subplotspec().get_gridspec().nrows for ax in fig.axes if ax.get_subplotspec()), default=1)
        height = (h - top - bottom - (rows - 1) * gap) / rows
        fig.subplots_adjust(left=LEFT_IN / w, right=1.0 - RIGHT_IN / w, bottom=bottom / h, top=1.0 - top / h,
                            hspace=gap / height)
    with matplotlib.rc_context({"agg.path.chunksize": PATH_CHUNK}):
        # zlib level 3, not 6: a fifth less of savefig's CPU for PNGs about 12 % larger
        fig.savefig(path, dpi=90, pil_kwargs={"compress_level": 3})
    return {"path": Path(path), "data": data}


def _label(results, name):
    u = results.units.get(name, "")
    return f"{name} [{u}]" if u else name


def _shade(ax, shade):
    """The metrics' window on a plot of the whole run."""
    if shade:
        ax.axvspan(shade[0], shade[1], color="tab:green", alpha=0.08, lw=0)


def time_histories(results, names, path, title="", shade=None):
    fig, axes = _subplots(len(names), 1, figsize=(9, 1.6 * len(names) + 0.6), sharex=True, squeeze=False)
    data = {}
    for ax, n in zip(axes[:, 0], names):
        tt, y = envelope_of(results, n)
        ax.plot(tt, y, lw=0.7)
        _shade(ax, shade)
        ax.set_ylabel(_label(results, n), fontsize=8)
        ax.grid(alpha=0.3)
        data[n] = (tt, y)
    axes[-1, 0].set_xlabel("time [s]" + ("  (shaded: the metrics' window)" if shade else ""))
    fig.suptitle(title)
    return _save(fig, path, data, (0.5, 0.55, 0.22))


def dte(results, meshes, path, others=(), shade=None, title="Dynamic transmission error from the drive flank"):
    """meshes: [(DTE output, total backlash b)], drawn as x - b/2 in um: > 0 the drive flank
    loaded (tooth deflection), < -b the back flank, between them the teeth apart.  others: further
    outputs in m drawn as they are (e.g. the scissor spring's x_tor)."""
    rows = list(meshes) + [(n, None) for n in others]
    fig, axes = _subplots(len(rows), 1, figsize=(9, 1.9 * len(rows) + 0.8), sharex=True, squeeze=False)
    data = {}
    for ax, (n, b) in zip(axes[:, 0], rows):
        tt, x = envelope_of(results, n)  # x - b/2 is increasing in x: the same samples are its extremes
        if b is None:
            y = 1e6 * x
            ax.set_ylabel(f"{n} [um]", fontsize=8)
        else:
            y = 1e6 * (x - 0.5 * b)
            ax.axhspan(-1e6 * b, 0.0, color="0.85", alpha=0.6, lw=0)  # the gap
            ax.axhline(0.0, color="tab:red", lw=0.8)
            ax.axhline(-1e6 * b, color="tab:blue", lw=0.8)
            ax.set_ylabel(f"{n} - b/2 [um]", fontsize=8)
            if y.size and y.min() > -0.5e6 * b:  # never near the back flank: zoom to the drive flank
                lo, hi = min(float(y.min()), 0.0), max(float(y.max()), 0.0)
                pad = 0.1 * (hi - lo) or 1e-3
                ax.set_ylim(lo - pad, hi + pad)
                ax.text(0.99, 0.04, f"back flank at {-1e6 * b:.4g} um, out of view", transform=ax.transAxes,
                        ha="right", fontsize=7, color="tab:blue")
        ax.plot(tt, y, lw=0.7, color="k")
        _shade(ax, shade)
        ax.grid(alpha=0.3)
        data[n] = (tt, y)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title + "\n(red: drive flank, blue: back flank at -b, grey: the gap)", fontsize=10)
    return _save(fig, path, data, (0.62, 0.55, 0.22))


def phase(results, x, v, path, b=None, title="Phase plot"):
    """x_dot against the DTE from the drive flank, x - b/2 (b None: x as it is)."""
    fig, ax = _subplots(figsize=(6, 5))
    _, (xs, vs) = extremes_of(results, [x, v], PHASE_COLUMNS)  # real samples, each column's extremes of both
    xs = 1e6 * (xs - (0.5 * b if b is not None else 0.0))
    ax.plot(xs, vs, lw=0.4)
    if b is not None:
        ax.axvspan(-1e6 * b, 0.0, color="0.85", alpha=0.6, lw=0)
        ax.axvline(0.0, color="tab:red", lw=0.8)
        ax.axvline(-1e6 * b, color="tab:blue", lw=0.8)
    ax.set_xlabel(f"{x}{' - b/2' if b is not None else ''} [um]")
    ax.set_ylabel(_label(results, v))
    ax.grid(alpha=0.3)
    ax.set_title(title + ("  (red: drive flank, blue: back flank)" if b is not None else ""), fontsize=10)
    return _save(fig, path, {x: (xs, vs)}, (0.4, 0.6, 0.0))


def spectra(results, names, path, fmax=None, f_ref=None, log=False, title="Power spectrum (Welch, Hann, half overlap)"):
    """Each output's averaged power spectrum in dB re its unit's reference (metrics.db_reference);
    f_ref [Hz]: the reference shaft's rotation frequency, for a top axis in orders; log: a
    logarithmic frequency axis (impacts spread over every frequency; the engine orders and the
    modes sit low)."""
    fig, axes = _subplots(len(names), 1, figsize=(9, 2.1 * len(names) + 0.9), squeeze=False)
    data, resolution = {}, ""
    for i, (ax, n) in enumerate(zip(axes[:, 0], names)):
        ref, ref_text = db_reference(results.units.get(n, ""))
        f, level, nperseg = welch_db_of(results, n, ref)
        if f.size > 1:
            resolution = f"   (resolution {f[1] - f[0]:.3g} Hz, segments of {nperseg} samples)"
        keep = (f <= fmax if fmax else np.ones(f.size, bool)) & ((f > 0.0) if log else True)
        fk, lk = thin_curve(f[keep], level[keep], log=log)
        ax.plot(fk, lk, lw=0.7)
        if log:
            ax.set_xscale("log")
            # minor ticks (and grid lines) at 2 and 5 of each decade, not 2...9: Agg spent half a
            # second of every run on the 200 tick objects of 2...9, for lines the eye cannot count
            ax.xaxis.set_minor_locator(matplotlib.ticker.LogLocator(subs=(2.0, 5.0)))
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            # decades as plain numbers (10, 100, 1000 Hz): the default 10^n labels are mathtext,
            # whose parser costs a quarter second of CPU to build in every run that plots
            ax.xaxis.set_major_formatter(plain())
        ax.set_ylabel(f"{n}\n[dB re {ref_text}]", fontsize=8)
        ax.grid(alpha=0.3, which="both" if log else "major")
        if f_ref and i == 0:
            top = ax.secondary_xaxis("top", functions=(lambda x: x / f_ref, lambda o: o * f_ref))
            if log:
                top.xaxis.set_major_formatter(plain())
                top.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            top.set_xlabel(f"order of the reference shaft ({f_ref:.4g} Hz = {60 * f_ref:.4g} rpm)", fontsize=8)
        data[n] = (fk, lk)
    axes[-1, 0].set_xlabel("frequency [Hz]" + resolution)
    fig.suptitle(title, fontsize=10)
    return _save(fig, path, data, (1.0 if f_ref else 0.45, 0.6, 0.45))


def spectrogram(results, name, path, speed=None, orders=(), fmax=None, title="Spectrogram"):
    """Power spectrogram of one output in dB re its unit's reference; speed: a recorded shaft
    speed [rad/s] whose orders (e.g. the mesh order) are drawn over it, where the speed changes."""
    from scipy.signal import spectrogram as stft

    t, x = results.time, results[name]
    fs = 1.0 / float(np.mean(np.diff(t)))
    nperseg = int(2 ** np.floor(np.log2(max(16, x.size // 24))))
    f, tt, S = stft(x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant",
                    scaling="spectrum")
    ref, ref_text = db_reference(results.units.get(name, ""))
    level = 10.0 * np.log10(np.maximum(S, 1e-300) / ref ** 2)
    keep = f <= fmax if fmax else np.ones(f.size, bool)
    tt = tt + t[0]
    fig, ax = _subplots(figsize=(9, 4.5))
    mesh = ax.pcolormesh(tt, f[keep], level[keep], shading="auto", cmap="magma")
    fig.colorbar(mesh, ax=ax, label=f"{name} [dB re {ref_text}]")
    data = {name: (tt, f[keep], level[keep])}
    if speed is not None:
        f_rot = np.abs(results[speed]) / (2 * math.pi)
        for k in orders:
            ax.plot(t, k * f_rot, lw=0.8, ls="--", color="c")
            data[f"order {k:g}"] = (t, k * f_rot)
    ax.set_ylim(f[keep][0], f[keep][-1])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(title + (f" (dashed: orders {', '.join(f'{k:g}' for k in orders)} of {speed})" if orders else ""),
                 fontsize=10)
    return _save(fig, path, data)


def impact_plot(results, meshes, path, title="Impacts: when, how hard, on which flank"):
    """meshes: [(mesh name, total backlash b)] with its x and x_dot recorded; one marker per impact
    the samples show (metrics.impacts), at its time and impact velocity."""
    fig, ax = _subplots(figsize=(9, 3.8))
    data = {}
    markers = iter("o^sDv<>p*h" * 4)
    for name, b in meshes:
        hits = mesh_impacts(results, name, b).impacts()
        m = next(markers)
        for flank, color in (("drive", "tab:red"), ("back", "tab:blue")):
            times, speeds = hits[flank]
            ax.plot(times, 1e3 * speeds, m, ls="none", ms=4, color=color, label=f"{name} {flank} flank ({times.size})")
            data[f"{name}.{flank}"] = (times, speeds)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("impact velocity [mm/s]")
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title(title, fontsize=10)
    return _save(fig, path, data, (0.4, 0.6, 0.0))


def load_sharing(results, groups, path, title="Load sharing between the branches"):
    """groups: {stage label: [mesh force outputs sharing one load]}; each force over the group's
    sum, so equal sharing reads 1 / n."""
    fig, axes = _subplots(len(groups), 1, figsize=(9, 2.4 * len(groups) + 0.6), sharex=True, squeeze=False)
    data = {}
    for ax, (label, names) in zip(axes[:, 0], groups.items()):
        total = sum(results[n] for n in names)
        with np.errstate(divide="ignore", invalid="ignore"):
            for n in names:
                tt, share = envelope(results.time, np.where(total != 0.0, results[n] / total, np.nan))
                ax.plot(tt, share, lw=0.7, label=n)
                data[n] = (tt, share)
        ax.axhline(1.0 / len(names), color="k", ls="--", lw=0.8)
        ax.set_ylabel(f"{label}\nshare of the load", fontsize=8)
        ax.legend(fontsize=7, ncol=len(names))
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]   (dashed: equal sharing)")
    fig.suptitle(title, fontsize=10)
    return _save(fig, path, data, (0.45, 0.55, 0.25))


# -- what a run folder gets ------------------------------------------------------------------------
def gear_meshes(system, names):
    """[(output, total backlash b)] of the GearMesh DTE outputs among names."""
    out = []
    for n in names:
        block, port = n.split(".", 1)
        if system.blocks[block].type == "GearMesh" and port == "x":
            out.append((n, system.param(block, "b")))
    return out


def reference_frequency(results, system, spec):
    """(mean rotation frequency of the reference shaft over results [Hz] or None, its speed output or None,
    whether it is a run-up)."""
    speed = spec.get("order_speed")
    if speed and speed in results:
        sums = Sums(len(results.time), batches=0)
        for i, _, (w,) in results.chunks([speed]):
            sums.add(i, w=np.abs(w))
        mean = sums.mean("w") if sums.n else 0.0
        run_up = mean > 0.0 and sums.max["w"] - sums.min["w"] > RUN_UP * mean
        return mean / (2 * math.pi) or None, speed, run_up
    return system.info.get("f_ref"), None, False


@contextlib.contextmanager
def _figures_freed():
    """Yields free(): what a drawn figure held goes back to the system before the next is drawn.
    A matplotlib Figure is a web of reference cycles, so only the cycle collector frees it, and
    it had run rarely enough that a run's figures piled up (the 600 s run's plots held 40 MB more
    at their end).  A full collection costs ~55 ms in a run's process (157 000 objects, mostly
    the imported modules'): those are frozen while the figures are drawn, so each collection
    looks at what was made since (gc.freeze), and handed back to the collector after."""
    gc.freeze()
    try:
        def free():
            gc.collect()
            trim()
        yield free
    finally:
        gc.unfreeze()


def make_plots(results, system, out: Path, window="steady", spec=None, derived=None) -> dict:
    """The run folder's PNGs from the steady window (window="steady") or from the whole run with the
    window shaded ("all").  spec: the topology's PLOTS; derived(results, system) -> Results with
    the columns a topology plots beside its outputs (e.g. the power split's output acceleration on
    the line of action).  Returns {plot: what it drew}."""
    drawn = {}
    with _figures_freed() as free:
        for plot, what in _draw(results, system, Path(out), window, spec, derived):
            drawn[plot] = what
            free()  # the figure that drew it is unreachable by now
    return drawn


def _draw(results, system, out, window, spec, derived):
    """(plot, what it drew) for each PNG of the run folder, one at a time."""
    from systems.results import steady

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    spec = spec or {}
    if derived is not None:
        results = derived(results, system)
    win = steady(results, system)
    shown, shade = (win, None) if window == "steady" else (results, (float(win.time[0]), float(win.time[-1])))
    title = f"{system.name}: {'the metrics window' if shade is None else 'the whole run'}"
    yield "time_histories", time_histories(shown, spec.get("time", shown.names[:6]), out / "time_histories.png",
                                           title, shade)
    if spec.get("dte"):
        meshes = gear_meshes(system, spec["dte"])
        others = [n for n in spec["dte"] if n not in dict(meshes)]
        yield "dte", dte(shown, meshes, out / "dte.png", others, shade)
    if spec.get("phase"):
        x, v = spec["phase"]
        b = dict(gear_meshes(system, [x])).get(x)
        yield "phase", phase(shown, x, v, out / "phase.png", b)
    f_ref, speed, run_up = reference_frequency(win, system, spec)
    if spec.get("spectrum"):
        yield "spectrum", spectra(win, spec["spectrum"], out / "spectrum.png", fmax=spec.get("fmax"),
                                  f_ref=None if run_up else f_ref, log=spec.get("log_frequency", False))
        if run_up:
            yield "spectrogram", spectrogram(win, spec["spectrum"][0], out / "spectrogram.png", speed,
                                             spec.get("orders", ()), fmax=spec.get("fmax"))
    meshes = [(n[:-2], b) for n, b in gear_meshes(system, [r for r in results.names if r.endswith(".x")])
              if f"{n[:-2]}.x_dot" in results]
    if meshes:
        yield "impacts", impact_plot(shown, meshes, out / "impacts.png")
    if spec.get("sharing"):
        yield "load_sharing", load_sharing(shown, spec["sharing"], out / "load_sharing.png")
