"""Plots of a study's results (its folder: results.parquet and points/<key>.json).

    from systems.studies import plots
    s = plots.load("runs/studies/seed003_speed")
    plots.metric_vs_parameter(s, "k1", "RI", group="gear", path="ri_k1.png", logx=True)
    plots.response_vs_speed(s, "speed_rpm", "rms_output_acceleration_m_s2", campbell=c, path="rms.png")
    plots.spectrum_map(s, "speed_rpm", "out.a", path="waterfall.png")       # needs [artefacts] spectra
    plots.state_map(s, "src.f1", "mesh.state", path="states.png")            # needs [artefacts] states

Each function draws with matplotlib (Agg) and returns the data it drew (numpy arrays), so a test
checks what is on the plot, not pixels.  Only points with status "ok" are drawn.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

STATE_LABELS = {"2": "double tooth, drive", "1": "single tooth, drive", "3": "three pairs, drive", "0": "separated",
                "-1": "single tooth, back", "-2": "double tooth, back", "-3": "three pairs, back", "9": "wedged"}


@dataclass
class StudyData:
    out: Path
    columns: dict      # column -> numpy array (ok rows only)
    records: dict      # key -> point record (its JSON), for the artefacts

    def col(self, name):
        if name not in self.columns:
            raise KeyError(f"{self.out}: no column {name!r}; columns: {', '.join(self.columns)}")
        return self.columns[name]


def load(out) -> StudyData:
    """A study folder's table (ok points) and point records."""
    import pyarrow.parquet as pq

    out = Path(out)
    table = pq.read_table(out / "results.parquet").to_pydict()
    ok = [i for i, s in enumerate(table["status"]) if s == "ok"]
    cols = {}
    for k, v in table.items():
        vals = [v[i] for i in ok]
        try:
            cols[k] = np.array(vals, dtype=float)
        except (TypeError, ValueError):
            cols[k] = np.array(vals, dtype=object)
    records = {}
    for p in (out / "points").glob("*.json"):
        try:
            rec = json.loads(p.read_text())
        except (OSError, ValueError):
            continue
        records[rec["key"]] = rec
    return StudyData(out, cols, records)


def _finish(fig, path):
    if path is not None:
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    plt.close(fig)


def unsettled_rows(s: StudyData, y):
    """The rows whose y the run flagged unsettled (its column y_settled False: metrics.settling),
    or none where the table has no such column."""
    flag = s.columns.get(f"{y}_settled")
    if flag is None:
        return np.zeros(len(s.col(y)), dtype=bool)
    return np.array([v is False or v == 0.0 for v in flag.tolist()], dtype=bool)


def metric_vs_parameter(s: StudyData, x, y, group=None, path=None, logx=False, logy=False, title=""):
    """y against x, one line per value of group (e.g. per gear).  Returns {group value: (x, y)}, x
    sorted, of the settled points: a point whose y is flagged unsettled (y_settled False) is drawn
    as a hollow grey marker, off the line, and is not a result."""
    X, Y = s.col(x), s.col(y)
    G = s.col(group) if group else np.zeros(len(X))
    bad = unsettled_rows(s, y)
    lines = {}
    fig, ax = plt.subplots(figsize=(8, 5))
    for g in sorted(set(G.tolist())):
        sel = (G == g) & ~bad
        order = np.argsort(X[sel])
        xs, ys = X[sel][order], Y[sel][order]
        lines[g] = (xs, ys)
        ax.plot(xs, ys, "o-", ms=3, label=f"{group} = {g:g}" if group else None)
    if bad.any():
        ax.plot(X[bad], Y[bad], "o", ms=5, mfc="none", mec="0.5", label=f"unsettled ({int(bad.sum())}): not a result")
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    if group or bad.any():
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.set_title(title or f"{y} against {x}")
    _finish(fig, path)
    return lines


def peaks(x, y):
    """Indices of the interior local maxima of y(x) (x sorted)."""
    y = np.asarray(y, float)
    return [i for i in range(1, len(y) - 1) if y[i] > y[i - 1] and y[i] >= y[i + 1]]


def response_vs_speed(s: StudyData, speed, y, campbell=None, group=None, path=None, tol=None, logy=True,
                      title=""):
    """A response against input speed [rpm], one line per group, its peaks marked, and the Campbell
    crossings (systems.analysis.campbell) drawn as ticks with those within tol rpm of a peak listed
    beside it (tol: default one speed step).  Returns {"lines": {g: (rpm, y)}, "peaks": [(g, rpm, y,
    [crossing, ...])], "crossings": rpm array}."""
    X, Y = s.col(speed), s.col(y)
    G = s.col(group) if group else np.zeros(len(X))
    fig, ax = plt.subplots(figsize=(10, 5.5))
    drawn = {"lines": {}, "peaks": [], "crossings": np.array([])}
    for g in sorted(set(G.tolist())):
        sel = G == g
        order = np.argsort(X[sel])
        xs, ys = X[sel][order], Y[sel][order]
        drawn["lines"][g] = (xs, ys)
        ax.plot(xs, ys, "-", lw=1.0, label=f"{group} = {g:g}" if group else y)
        step = tol if tol is not None else (float(np.min(np.diff(xs))) if len(xs) > 1 else 0.0)
        for i in peaks(xs, ys):
            near = campbell.near(xs[i], step) if campbell is not None else []
            drawn["peaks"].append((g, float(xs[i]), float(ys[i]), near))
            ax.plot(xs[i], ys[i], "rv", ms=6)
            if near:
                text = "\n".join(sorted({f"{c.order.split(' mesh')[0].split('/')[0]}.. x{c.order[-1]} / "
                                         f"{c.f_Hz:.0f} Hz" for c in near}))
                ax.annotate(text, (xs[i], ys[i]), textcoords="offset points", xytext=(4, 6), fontsize=6)
    if campbell is not None:
        lo, hi = ax.get_xlim()
        rpm = np.array([c.rpm for c in campbell.crossings if lo <= c.rpm <= hi])
        drawn["crossings"] = rpm
        for r in rpm:
            ax.axvline(r, color="0.6", lw=0.5, ls=":")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(f"{speed} [rpm]")
    ax.set_ylabel(y)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.set_title(title or f"{y}: peaks (red), Campbell crossings (dotted)")
    _finish(fig, path)
    return drawn


def spectrum_map(s: StudyData, x, signal, path=None, fmax=None, title=""):
    """Colour map of the per-point amplitude spectra of signal ([artefacts] spectra) against x.
    Returns (x sorted, f [Hz], amplitude matrix (len x, len f))."""
    X, K = s.col(x), s.col("key")
    rows = []
    for xv, key in zip(X, K):
        art = s.records.get(key, {}).get("artefacts", {}).get("spectra", {}).get(signal)
        if art is not None:
            rows.append((xv, np.array(art["f_Hz"]), np.array(art["amp"])))
    if not rows:
        raise KeyError(f"{s.out}: no point has a spectrum of {signal!r}; add [artefacts] spectra = [{signal!r}] "
                       f"to the study file")
    rows.sort(key=lambda r: r[0])
    f = rows[0][1]
    A = np.array([np.interp(f, r[1], r[2]) for r in rows])
    xs = np.array([r[0] for r in rows])
    if fmax is not None:
        keep = f <= fmax
        f, A = f[keep], A[:, keep]
    fig, ax = plt.subplots(figsize=(10, 5.5))
    mesh = ax.pcolormesh(xs, f, np.log10(A.T + 1e-30 + A.max() * 1e-8), shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=f"log10 amplitude of {signal}")
    ax.set_xlabel(x)
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(title or f"spectra of {signal} against {x}")
    _finish(fig, path)
    return xs, f, A


def state_map(s: StudyData, x, signal, path=None, title=""):
    """Seed 001's meshing-state map: the share of time in each state of signal ([artefacts] states,
    e.g. mesh.state) against x, stacked.  Returns (x sorted, {state: shares})."""
    X, K = s.col(x), s.col("key")
    rows = []
    for xv, key in zip(X, K):
        art = s.records.get(key, {}).get("artefacts", {}).get("states", {}).get(signal)
        if art is not None:
            rows.append((xv, art))
    if not rows:
        raise KeyError(f"{s.out}: no point has the states of {signal!r}; add [artefacts] states = [{signal!r}]")
    rows.sort(key=lambda r: r[0])
    states = sorted({k for _, a in rows for k in a}, key=lambda k: -float(k))
    xs = np.array([r[0] for r in rows])
    shares = {k: np.array([a.get(k, 0.0) for _, a in rows]) for k in states}
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.stackplot(xs, *[shares[k] for k in states], labels=[STATE_LABELS.get(k, k) for k in states])
    ax.set_xlim(xs[0], xs[-1])
    ax.set_ylim(0, 1)
    ax.set_xlabel(x)
    ax.set_ylabel("share of time")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax.set_title(title or f"meshing states ({signal}) against {x}")
    _finish(fig, path)
    return xs, shares


def main(argv) -> int:
    """study plot FOLDER KIND --x COLUMN [--y COLUMN] [--group COLUMN] [--signal NAME] [--out FILE.png]

    KIND: metric (y against x per group), speed (y against speed, peaks and, with --modes TOPOLOGY,
    the Campbell crossings of its default build at --speed-rpm), spectra (colour map of --signal),
    states (meshing-state shares of --signal)."""
    import argparse

    ap = argparse.ArgumentParser(prog="study plot", description=main.__doc__.split("\n\n")[0])
    ap.add_argument("folder", type=Path, help="the study folder (runs/studies/<name>)")
    ap.add_argument("kind", choices=("metric", "speed", "spectra", "states"))
    ap.add_argument("--x", required=True, help="the swept column")
    ap.add_argument("--y", help="the metric column (metric, speed)")
    ap.add_argument("--group", help="one line per value of this column")
    ap.add_argument("--signal", help="the signal of the artefact (spectra, states)")
    ap.add_argument("--logx", action="store_true")
    ap.add_argument("--modes", help="speed: overlay the Campbell crossings of this topology (its default build)")
    ap.add_argument("--input", help="speed: the input node of the Campbell diagram")
    ap.add_argument("--fmax", type=float)
    ap.add_argument("--out", type=Path, help="the PNG (default: FOLDER/<kind>_<y or signal>.png)")
    a = ap.parse_args(argv)
    try:
        s = load(a.folder)
        out = a.out or a.folder / f"{a.kind}_{(a.y or a.signal or 'plot').replace('.', '_')}.png"
        if a.kind in ("metric", "speed") and not a.y:
            raise KeyError(f"study plot {a.kind}: give --y COLUMN; columns: {', '.join(s.columns)}")
        if a.kind in ("spectra", "states") and not a.signal:
            raise KeyError(f"study plot {a.kind}: give --signal NAME (an [artefacts] signal)")
        if a.kind == "metric":
            metric_vs_parameter(s, a.x, a.y, group=a.group, path=out, logx=a.logx)
        elif a.kind == "speed":
            c = None
            if a.modes:
                from systems.analysis.campbell import campbell
                from systems.analysis.modes import modes
                from systems.topologies import get

                system = get(a.modes).build()
                xs = s.col(a.x)
                c = campbell(system, modes(system), (float(xs.min()), float(xs.max())), input=a.input)
            drawn = response_vs_speed(s, a.x, a.y, campbell=c, group=a.group, path=out)
            for g, rpm, y, near in drawn["peaks"]:
                print(f"peak {a.group or ''}{' = ' + format(g, 'g') if a.group else ''} at {rpm:.0f} rpm: {y:.4g}"
                      + (" | " + "; ".join(f"{c.order} meets {c.f_Hz:.1f} Hz at {c.rpm:.0f} rpm" for c in near)
                         if near else ""))
        elif a.kind == "spectra":
            spectrum_map(s, a.x, a.signal, path=out, fmax=a.fmax)
        else:
            state_map(s, a.x, a.signal, path=out)
    except (KeyError, FileNotFoundError, ValueError) as e:
        print(f"error: {e.args[0] if isinstance(e, KeyError) else e}", file=__import__("sys").stderr)
        return 2
    print(f"-> {out}")
    return 0
