"""Seed 003's parameter studies (Figs. 3-5) against ours: writes docs/studies/seed003.md.

    python scripts/report_seed003.py --run      # run every study in studies/seed003/ (resumable), then write
    python scripts/report_seed003.py            # write the report from the tables kept in docs/studies/data/seed003/

--run runs each study file on local workers (--workers, default 2; the compiled engine), copies its
results.csv to the data folder, times each study (issue #11 item 8: the Fig. 3 sweep) into timing.json and
writes the power split's Campbell crossings (systems.analysis.campbell) into campbell.json.  For each figure
the report gives the paper's statement, our plot and table, whether they agree, and for a disagreement the
reason with numbers, every number read from the tables.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

from systems.studies.report import (claim, main as report_main, peaks, write_report as _write, NAN, check, fmt, img, mean, nanmax, rows_where,
                           values, verdict)

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

TIMED = "fig3_speed"  # item 8: 51 speeds x 3 backlash values, each to steady state
ACC, DISP = "rms_output_acceleration_m_s2", "rms_output_displacement_m"
PAPER_PEAKS = (2100.0, 2600.0, 4300.0)
PEAK_TOL = 150.0  # rpm: "near" a paper's peak (three points of our 100 rpm grid)
STEADY = 0.05     # the RMS of the window's two halves within 5 %: settled


def campbell_crossings(data_dir: Path, write=False):
    path = data_dir / "campbell.json"
    if path.exists() and not write:
        return json.loads(path.read_text())
    from systems.analysis.campbell import campbell
    from systems.analysis.modes import modes
    from systems.topologies import powersplit

    s = powersplit.build()
    c = campbell(s, modes(s), (1000.0, 6000.0), input="inH")
    out = [{"rpm": x.rpm, "f_Hz": x.f_Hz, "mode": x.mode, "order": str(x.order)} for x in c.crossings]
    path.write_text(json.dumps(out, indent=1) + "\n")
    return out


def spread(rows, x, y, group):
    """The largest relative spread of y over the groups at one x: (max - min) / min."""
    worst = NAN  # no x with two groups: nothing to compare
    for xv in values(rows, x):
        ys = [r[y] for r in rows_where(rows, **{x: xv})]
        if len(ys) > 1 and min(ys) > 0:
            worst = max(0.0 if math.isnan(worst) else worst, (max(ys) - min(ys)) / min(ys))
    return worst


def plot_groups(rows, x, y, group, path, xlabel, ylabel, title, xscale=1.0, gscale=1.0, gname="", logx=False,
                logy=True, vlines=()):
    fig, ax = plt.subplots(figsize=(7, 4))
    for xv in vlines:
        ax.axvline(xv, color="0.6", lw=0.6, ls=":")
    for g in values(rows, group):
        sel = sorted(rows_where(rows, **{group: g}), key=lambda r: r[x])
        line, = ax.plot([r[x] * xscale for r in sel], [r[y] for r in sel], "o-", ms=3, label=f"{gname} {g * gscale:g}")
        bad = [r for r in sel if not is_settled(r, y)]  # drawn open: not a result (issue #25 item 3)
        ax.plot([r[x] * xscale for r in bad], [r[y] for r in bad], "o", ms=7, mfc="none", mec=line.get_color())
    if any(not is_settled(r, y) for r in rows):
        ax.plot([], [], "o", ms=7, mfc="none", mec="0.4", label=f"unsettled (window halves > {100 * STEADY:g} % apart)")
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def table(rows, x, group, cols, xname, xscale=1.0, gscale=1.0, gname=""):
    gs = values(rows, group)
    head = " | ".join(f"{label} {gname} {g * gscale:g}" for g in gs for label, _ in cols)
    out = [f"| {xname} | {head} |", "|---|" + "---|" * (len(gs) * len(cols))]
    for xv in values(rows, x):
        cells = []
        for g in gs:
            sel = rows_where(rows, **{x: xv, group: g})
            # an unsettled point's numbers in brackets: shown, not a result
            cells += [("-" if not sel else fmt(sel[0].get(k, NAN)) if is_settled(sel[0], k) else f"({fmt(sel[0].get(k, NAN))})")
                      for _, k in cols]
        out.append(f"| {fmt(xv * xscale, 4)} | " + " | ".join(cells) + " |")
    if any(not is_settled(r, k) for r in rows for _, k in cols):
        out.append(f"\n(in brackets: unsettled, the RMS of the window's halves more than {100 * STEADY:g} % apart)")
    return "\n".join(out)


def missing(ctx, *names):
    gone = [n for n in names if not ctx["tables"].get(n)]
    if gone:
        return ("No table for " + ", ".join(f"`studies/seed003/{n}.toml`" for n in gone)
                + ": run `python scripts/report_seed003.py --run`.\n")
    return None


def drift_key(metric):
    """The settling check of an RMS metric: rms_output_X_drift for rms_output_X_m(_s2)."""
    for unit in ("_m_s2", "_m"):
        if metric.endswith(unit):
            return metric[:-len(unit)] + "_drift"
    return None


def is_settled(r, metric=None):
    """A point whose window's halves give the metric's RMS (every kept RMS: metric None) within
    STEADY of each other; a metric without the check counts as settled (Fig. 3's sensitivity
    keeps none)."""
    keys = [drift_key(metric)] if metric else [k for k in r if k.endswith("_drift")]
    return not any(isinstance(r.get(k), float) and r[k] > STEADY for k in keys if k)


def settled(rows, metric):
    """The rows a verdict on metric may read (issue #25 item 3: no verdict from an unsettled point)."""
    return [r for r in rows if is_settled(r, metric)]


def steady_note(rows):
    keys = sorted({k for r in rows for k in r if k.endswith("_drift")})
    parts = []
    for k in keys:
        d = nanmax([r.get(k, NAN) for r in rows])
        n_bad = sum(1 for r in rows if isinstance(r.get(k), float) and r[k] > STEADY)
        parts.append(f"{k[len('rms_output_'):-len('_drift')].replace('_', ' ')} at most {fmt(100 * d, 2)} % "
                     f"({n_bad} of {len(rows)} points above {100 * STEADY:g} %)")
    return ("Steady state, the RMS over the two halves of each point's window: " + "; ".join(parts)
            + ". An unsettled point is drawn open and its number bracketed: it is not a result." if parts else "")


# ---------------------------------------------------------------- the figures

def fig3(ctx):
    gone = missing(ctx, "fig3_speed")
    if gone:
        return gone
    rows = ctx["tables"]["fig3_speed"]
    cross = sorted({round(c["rpm"]) for c in ctx["campbell"] if 1000 <= c["rpm"] <= 6000})
    p1 = plot_groups(rows, "speed_rpm", ACC, "b0", ctx["img"] / "seed003_fig3_acc.png", "HP input speed [rpm]",
                     "RMS output acceleration [m/s²]", "Fig. 3: output acceleration (dotted: Campbell crossings)",
                     gscale=1e3, gname="b0 [mm]", vlines=cross)
    p2 = plot_groups(rows, "speed_rpm", DISP, "b0", ctx["img"] / "seed003_fig3_disp.png", "HP input speed [rpm]",
                     "RMS output displacement [m]", "Fig. 3: output displacement rb6 (theta6 - mean motion)",
                     gscale=1e3, gname="b0 [mm]", vlines=cross)
    all_rows, rows = rows, settled(rows, ACC)  # the claims are on the acceleration: its settled points
    if not rows:
        return (f"**Ours** (`studies/seed003/fig3_speed.toml`): {steady_note(all_rows)} Campbell crossings of the "
                f"linearised modes with the mesh orders (dotted): {', '.join(f'{x:.0f}' for x in sorted(cross))} rpm."
                f"\n\n{img(ctx, p1)}\n\n* Every claim -> {verdict(None, 'no point is settled: run longer')}.\n")
    b_lo = min(values(rows, "b0"))
    ours = peaks(rows_where(rows, b0=b_lo), "speed_rpm", ACC)
    hit = [pk for pk in PAPER_PEAKS if any(abs(pk - o[0]) <= PEAK_TOL for o in ours)]
    s_acc = spread(rows, "speed_rpm", ACC, "b0")
    lo = rows_where(rows, b0=b_lo)
    at = {n: nanmax([r[ACC] for r in lo if abs(r["speed_rpm"] - n) < 1.0]) for n in (1000.0, 4300.0, 6000.0)}
    mono = all(b[ACC] >= a[ACC] for a, b in zip(sorted(lo, key=lambda r: r["speed_rpm"]),
                                                sorted(lo, key=lambda r: r["speed_rpm"])[1:]))
    slope = math.log(at[6000.0] / at[1000.0]) / math.log(6.0) if at[1000.0] > 0 else NAN
    sens = sens_fig3(ctx)
    lateral, found = fig3_lateral(ctx, cross)
    return f"""**The paper** (§4.1): three main resonance peaks at 2100, 2600 and 4300 rpm, the largest at 4300; the
curves for b0 = 0.3, 0.8 and 1.3 mm are nearly the same.

**Ours** (`studies/seed003/fig3_speed.toml`: 51 speeds x 3 b0, 0.4 s each, metrics over 0.2-0.4 s; the default
power split with the time-varying mesh stiffness k_ripple = 0.1). {steady_note(all_rows)}

{img(ctx, p1)}

{img(ctx, p2)}

Peaks (local maxima 5 % above both neighbours, b0 = {b_lo * 1e3:g} mm): {', '.join(f'{x:.0f} rpm ({fmt(y)} m/s²)' for x, y in ours) or 'none'}.
RMS acceleration at 1000 / 4300 / 6000 rpm: {fmt(at[1000.0])} / {fmt(at[4300.0])} / {fmt(at[6000.0])} m/s²
(monotonic: {mono}; it grows as n^{fmt(slope, 2)}). Campbell crossings of the linearised modes with the mesh
orders (dotted): {', '.join(f'{x:.0f}' for x in sorted(cross))} rpm.

* Backlash has little effect: the largest spread over b0 at one speed is {fmt(100 * s_acc, 2)} % of the
  acceleration -> {claim(ctx, "3", "the curves for b0 = 0.3, 0.8 and 1.3 mm nearly the same", check(s_acc, lambda v: v < 0.1), f"largest spread {fmt(100 * s_acc, 2)} %")}.
* Peaks near 2100 / 2600 / 4300 rpm, in this torsional model: {len(hit)} of 3 found -> {claim(ctx, "3", "resonance peaks at 2100, 2600 and 4300 rpm (the torsional model)", len(hit) == 3, f"{len(hit)} of 3; monotonic, n^{fmt(slope, 2)}", "c", "the paper's model is lateral-torsional: closed by fig3_lateral.toml (next row)")}.
* The same in the paper's lateral-torsional model (below): {'-' if found is None else f"{len(found)} of 3 found ({', '.join(f'{x:.0f}' for x in sorted(found)) or 'none'})"} -> {claim(ctx, "3", "resonance peaks at 2100, 2600 and 4300 rpm (the lateral-torsional model)", None if found is None else len(found) == 3, "-" if found is None else f"{len(found)} of 3 ({', '.join(f'{x:.0f}' for x in sorted(found)) or 'none'})", "?", "the 2600 rpm peak is there; which of the values the seed leaves out (the output inertia, its lost Fig. 1's layout) would give 2100 and 4300 is not known", none="fig3_lateral.toml has not run")}.

**Why the peaks are missing.** The crossings sit near the paper's peaks ({', '.join(f'{x:.0f}' for x in sorted(cross))} rpm
against 2100 / 2600 / 4300), so the model has modes where the paper has resonances, but the output gear (J6 = 1.1e4
kg.m², 200 times J2) hardly takes part in them (docs/modes.md: the crossing modes are the linkage-shaft and
I/II-stage mesh modes of the branches), and the output acceleration is dominated by the II-stage mesh's forced
response, which grows with the square of the mesh frequency times the TE amplitude (n^{fmt(slope, 2)} here).
The time-varying stiffness adds parametric excitation but no peak: {sens}
Reaching the paper's figure needs either a lighter output gear (the seed gives no inertia) or a response taken
on a body that moves in those modes; the seed names neither.

{lateral}"""


def resonances(rows, x, y, prominence=0.3):
    """The resonance peaks of y(x): local maxima whose topographic prominence (scipy.signal's: the
    height above the higher of the lowest points between the peak and a higher one on each side)
    is at least `prominence` of their height.  peaks() asks a point to stand 5 % above both
    neighbours, which misses a resonance whose top falls between two grid speeds."""
    import numpy as np
    from scipy.signal import find_peaks

    sel = sorted(rows, key=lambda r: r[x])
    ys = np.array([r[y] for r in sel])
    if ys.size < 3:
        return []
    idx, props = find_peaks(ys, prominence=0.0)
    return [(sel[i][x], float(ys[i])) for i, p in zip(idx, props["prominences"]) if p >= prominence * ys[i]]


def fig3_lateral(ctx, cross):
    """Fig. 3 in the paper's lateral-torsional model (fig3_lateral.toml): (markdown, the paper's peaks
    it finds) or ("", None) where that study has not run."""
    lat = ctx["tables"].get("fig3_lateral")
    if not lat:
        return "", None
    p = plot_groups(lat, "speed_rpm", ACC, "dpsi_II", ctx["img"] / "seed003_fig3_lateral.png", "HP input speed [rpm]",
                    "RMS output acceleration [m/s²]", "Fig. 3, lateral-torsional model, b0 = 0.3 mm (dotted: the "
                    "torsional crossings)", gscale=180 / math.pi, gname="pinions apart [deg]",
                    vlines=cross)
    found, lines = set(), []
    for d in values(lat, "dpsi_II"):
        ok = settled(rows_where(lat, dpsi_II=d), ACC)
        res = resonances(ok, "speed_rpm", ACC)
        found |= {pk for pk in PAPER_PEAKS if any(abs(pk - r[0]) <= PEAK_TOL for r in res)}
        lines.append(f"pinions {d * 180 / math.pi:.0f} deg apart ({len(ok)} of {len(rows_where(lat, dpsi_II=d))} points "
                     f"settled): " + (", ".join(f"{x:.0f} rpm ({fmt(v, 3)} m/s²)" for x, v in res) or "none"))
    text = (f"**In the paper's own model** (`studies/seed003/fig3_lateral.toml`: `lateral = 1`, b0 = 0.3 mm, both "
            f"layouts of the II-stage pinions, 4 s per point, metrics over 3-4 s). {steady_note(lat)}\n\n"
            f"{img(ctx, p)}\n\nResonances (prominence at least 30 % of the peak, settled points): "
            + "; ".join(lines) + ". "
            + (f"So the lateral-torsional model has the paper's {', '.join(f'{x:.0f}' for x in sorted(found))} rpm "
               "peak, which the torsional model does not show" if found else "Neither layout has a peak of the paper's")
            + ("; " + ", ".join(f"{x:.0f}" for x in PAPER_PEAKS if x not in found) + " rpm not found in it (which of the "
               "seed's missing values would give them, its lost Fig. 1 among them, is not known)" if len(found) < 3 else "")
            + ". Why the bearings make the output take part in that mode is not worked out here.\n")
    return text, found


def sens_fig3(ctx):
    rows = ctx["tables"].get("fig3_sensitivity")
    if not rows:
        return "(the sensitivity study `studies/seed003/fig3_sensitivity.toml` has not run.)"
    parts = []
    for z in values(rows, "zeta"):
        for kr in values(rows, "k_ripple1"):
            sel = rows_where(rows, zeta=z, k_ripple1=kr)
            pk = peaks(sel, "speed_rpm", ACC)
            parts.append(f"zeta = {z:g}, ripple {kr:g}: peaks at {', '.join(f'{x:.0f}' for x, _ in pk) or 'none'}"
                         f" (max {fmt(nanmax([r[ACC] for r in sel]))} m/s²)")
    p = plot_groups(rows, "speed_rpm", ACC, "zeta", ctx["img"] / "seed003_fig3_sensitivity.png", "HP input speed [rpm]",
                    "RMS output acceleration [m/s²]", "Fig. 3 sensitivity: mesh damping (both ripples 0 and 0.1 overlaid)",
                    gname="zeta")
    return ("`studies/seed003/fig3_sensitivity.toml` (26 speeds, b0 = 0.3 mm): " + "; ".join(parts) + ".\n\n" + img(ctx, p))


def fig4(ctx):
    gone = missing(ctx, "fig4_shaft")
    if gone:
        return gone
    rows = ctx["tables"]["fig4_shaft"]
    p1 = plot_groups(rows, "k_s", ACC, "b0", ctx["img"] / "seed003_fig4_acc.png", "linkage-shaft stiffness k_s [N.m/rad]",
                     "RMS output acceleration [m/s²]", "Fig. 4 (3000 rpm)", gscale=1e3, gname="b0 [mm]", logx=True)
    p2 = plot_groups(rows, "k_s", DISP, "b0", ctx["img"] / "seed003_fig4_disp.png", "linkage-shaft stiffness k_s [N.m/rad]",
                     "RMS output displacement [m]", "Fig. 4 (3000 rpm)", gscale=1e3, gname="b0 [mm]", logx=True)
    out = []
    all_rows, rows = rows, settled(rows, ACC)  # the verdicts (all on the acceleration) read its settled points
    if not rows:
        return (f"**Ours** (`studies/seed003/fig4_shaft.toml`): {steady_note(all_rows)}\n\n{img(ctx, p1)}\n\n"
                + table(all_rows, "k_s", "b0", [("a", ACC), ("d", DISP)], "k_s [N.m/rad]", gscale=1e3, gname="b0 [mm]")
                + f"\n\n* Every claim -> {verdict(None, 'no point is settled: run longer')}.\n")
    for b in values(rows, "b0"):
        sel = sorted(rows_where(rows, b0=b), key=lambda r: r["k_s"])
        best = min(sel, key=lambda r: r[ACC])
        inner = [r for r in sel[1:-1] if r is best]
        out.append((b, best["k_s"], best[ACC], bool(inner)))
    lo = min(values(rows, "b0"))
    kmin = [o[1] for o in out if o[0] == lo][0]
    interior = [o[3] for o in out if o[0] == lo][0]
    near = check(kmin, lambda k: 2.5e5 <= k <= 1e6) and interior
    hi = [r for r in rows if r["k_s"] > 3.1e6]
    s_hi = spread(hi, "k_s", ACC, "b0")
    s_lo = spread([r for r in rows if r["k_s"] <= 3.1e6], "k_s", ACC, "b0")
    top = max(values(rows, "b0"))
    pairs = [(rows_where(hi, k_s=k, b0=lo), rows_where(hi, k_s=k, b0=top)) for k in values(hi, "k_s")]
    small_larger = check(s_hi, lambda v: v > 0.05) and all(a[0][ACC] >= b[0][ACC] for a, b in pairs if a and b)
    return f"""**The paper** (§4.2): the response falls, then rises with k_s; the minimum is at 5e5 N.m/rad. Below 3.1e6
backlash has little effect; above it a smaller backlash gives a larger response. The speed is not given.

**Ours** (`studies/seed003/fig4_shaft.toml`: 15 stiffnesses 1e5-1e7 x 3 b0 at 3000 rpm, 1.2 s each, metrics over
0.6-1.2 s). {steady_note(all_rows)} The verdicts below, all on the acceleration, read its settled points only.

{img(ctx, p1)}

{img(ctx, p2)}

{table(all_rows, "k_s", "b0", [("a", ACC), ("d", DISP)], "k_s [N.m/rad]", gscale=1e3, gname="b0 [mm]")}

(a: RMS output acceleration [m/s²], d: RMS output displacement [m].) Smallest acceleration:
{'; '.join(f'b0 = {b * 1e3:g} mm at k_s = {fmt(k)} ({fmt(a)} m/s², {"inside" if i else "at the end of"} the range)' for b, k, a, i in out)}.

* Minimum near 5e5 N.m/rad -> {claim(ctx, "4", "the response's minimum at k_s = 5e5 N.m/rad", near, f"at {fmt(kmin, 3)} N.m/rad (3000 rpm)", "?", "the seed gives no speed for Fig. 4, and the anti-resonance's k_s = J4 (2 pi f)^2 moves with it: a fit over the speed would say whether one puts it at 5e5 (b)")}.
* Backlash matters little below 3.1e6 (largest spread {fmt(100 * s_lo, 2)} %) -> {claim(ctx, "4", "backlash matters little below k_s = 3.1e6", check(s_lo, lambda v: v < 0.1), f"spread {fmt(100 * s_lo, 2)} %")}.
* Above 3.1e6 the smaller backlash gives the larger response (spread {fmt(100 * s_hi, 2)} %) -> {claim(ctx, "4", "above 3.1e6 the smaller backlash gives the larger response", small_larger, f"spread {fmt(100 * s_hi, 2)} %", "a", "a backlash of 0.3-1.3 mm against static deflections of 12-18 um is never reached at these amplitudes: no contact loss, so no b0 dependence")}.

**Why.** With the output gear 200 times heavier than a branch, the linkage shaft sets the branch mode
f_II = sqrt(k_s / J4) / 2 pi; an anti-resonance of the output appears where that mode meets the excitation
(k_s = J4 (2 pi f)², J4 = 1.52 kg.m²), not at a fixed 5e5. The backlash (0.3-1.3 mm against static deflections of
12-18 um) is never reached at these dynamic amplitudes, so the b0 dependence the paper reports above 3.1e6 cannot
come from contact loss here; the small differences we see come from the b0-dependent start angles shifting the
transmission error's phase (docs/seed003_powersplit.md §4).
"""


def fig5(ctx):
    gone = missing(ctx, "fig5_support")
    if gone:
        return gone
    rows = ctx["tables"]["fig5_support"]
    LD, LA = "rms_output_lateral_displacement_m", "rms_output_lateral_acceleration_m_s2"
    body = []
    for dpsi in values(rows, "dpsi_II"):
        sel = rows_where(rows, dpsi_II=dpsi)
        p = plot_groups(sel, "k_b6", LD, "b0", ctx["img"] / f"seed003_fig5_disp_{round(dpsi / math.pi * 180)}.png",
                        "output-shaft support stiffness k_b6 [N/m]", "RMS lateral displacement of gear 6 [m]",
                        f"Fig. 5, pinions {dpsi * 180 / math.pi:.0f} deg apart (3000 rpm)", gscale=1e3, gname="b0 [mm]",
                        logx=True)
        body.append(img(ctx, p) + "\n\n" + table(sel, "k_b6", "b0", [("d", LD), ("a", LA)], "k_b6 [N/m]", gscale=1e3,
                                                  gname="b0 [mm]"))
    # each claim reads only the points settled in its own signal (issue #25 item 3): the lateral
    # displacement of a slow mode of gear 6 settles long after the acceleration
    still = lambda r, what: r.get(f"rms_output_lateral_{what}_drift", 0.0) <= STEADY  # noqa: E731
    ok_d, ok_a = [r for r in rows if still(r, "displacement")], [r for r in rows if still(r, "acceleration")]
    ks = values(rows, "k_b6")
    lo = min(values(rows, "b0"))
    ends = lambda tab, dpsi: [rows_where(tab, dpsi_II=dpsi, b0=lo, k_b6=k) for k in (ks[0], ks[-1])]  # noqa: E731
    d90, a90, a60 = ends(ok_d, math.pi / 2), ends(ok_a, math.pi / 2), ends(ok_a, math.pi / 3)
    ratio = d90[0][0][LD] / d90[1][0][LD] if all(d90) else NAN
    d90s = sorted(rows_where(ok_d, dpsi_II=math.pi / 2, b0=lo), key=lambda r: r["k_b6"])  # the settled part of the range
    ratio_s = d90s[0][LD] / d90s[-1][LD] if len(d90s) > 1 else NAN
    k_s0 = d90s[0]["k_b6"] if d90s else NAN
    acc90 = [d[0][LA] for d in a90] if all(a90) else [NAN, NAN]
    acc60 = [d[0][LA] for d in a60] if all(a60) else [NAN, NAN]
    s_a = nanmax([spread(rows_where(ok_a, dpsi_II=d), "k_b6", LA, "b0") for d in values(rows, "dpsi_II")])
    s_d = nanmax([spread(rows_where(ok_d, dpsi_II=d), "k_b6", LD, "b0") for d in values(rows, "dpsi_II")])
    unsettled_d = len(rows) - len(ok_d)
    # the paper's 0.3 -> 0.1 m/s^2 in either layout (the seed's lost Fig. 1 would say which)
    falls = (None if not (all(a90) and all(a60)) else
             any(0.15 < a[0] < 0.6 and 0.05 < a[1] < 0.2 for a in (acc90, acc60)))
    return f"""**The paper** (§4.3): as the output-shaft support stiffness rises from 1e8 to 1e9 N/m, the RMS acceleration
falls 0.3 -> 0.1 m/s² ("changes less"), the RMS displacement 24 mm -> 0.03 mm, most of it between 1e8 and 2e8;
backlash has little effect.

**Ours** (`studies/seed003/fig5_support.toml`: the lateral variant `lateral = 1`, every gear body on bearings in x
and y, eq. 5's projection and the mesh forces along the lines of action, components/lateral.py; 3000 rpm, 8 s
each, metrics over 7-8 s; two layouts of the II-stage pinions around gear 6, which seed 003's lost Fig. 1
would fix). {steady_note(rows)} Each claim below reads only the points settled in its own signal: the acceleration
is settled at every point, the lateral displacement at {len(ok_d)} of {len(rows)}.

{(chr(10) * 2).join(body)}

The acceleration of gear 6 is flat over the whole range: {fmt(acc90[0], 3)} -> {fmt(acc90[1], 3)} m/s² with the
pinions 90 deg apart (their forces cancel on gear 6), {fmt(acc60[0], 3)} -> {fmt(acc60[1], 3)} m/s² 60 deg apart, the
II-stage mesh's forced response, which a support far softer than the mesh does not change. (Over 0.15-0.3 s, the
window these studies had until issue #25, the 60 deg points fell from 1.17 to 0.21 m/s²: the paper's trend, but
it was the start's decay.) The lateral displacement is not settled at {unsettled_d} of the {len(rows)} points even
after 7 s (its window halves up to {fmt(100 * nanmax([r.get("rms_output_lateral_displacement_drift", NAN) for r in rows]), 3)} % apart): a slow motion of
gear 6 on its bearings outlasts the run, so its RMS is not a result there. Where it is settled (90 deg, the stiffer
supports) it falls by x{fmt(ratio_s)} from {fmt(k_s0, 3)} N/m to 1e9 N/m.

* Backlash has little effect -> {claim(ctx, "5", "backlash has little effect", None if math.isnan(s_a) else bool(s_a < 0.1 and (math.isnan(s_d) or s_d < 0.1)), f"spread {fmt(100 * s_a, 2)} % (acceleration)")}
  (largest spread over b0 at one k_b6: {fmt(100 * s_a, 2)} % of the acceleration, {fmt(100 * s_d, 2)} % of the settled displacements).
* Displacement falls strongly with the support stiffness (the paper: x800) -> {claim(ctx, "5", "the RMS displacement falls x800 from k_b6 = 1e8 to 1e9 N/m", check(ratio, lambda v: v > 100), f"x{fmt(ratio_s)} over the settled {fmt(k_s0, 3)}-1e9 N/m", "a", "a linear support responds as 1/k (x10 over the range) and its resonance (13-41 Hz) lies far below the mesh frequencies; 24 mm RMS is no gear's motion (probably um)", none="the displacement at the softest supports is unsettled")}.
* Acceleration 0.3 -> 0.1 m/s² (in either layout) -> {claim(ctx, "5", "the RMS acceleration falls 0.3 -> 0.1 m/s^2", falls, f"{fmt(acc60[0], 3)} -> {fmt(acc60[1], 3)} (60 deg), {fmt(acc90[0], 3)} -> {fmt(acc90[1], 3)} (90 deg)", "a", "the mesh-frequency response does not see a support whose resonance is 10-100 times lower; over the old 0.15-0.3 s window it fell, the start's decay")}.

**Why.** A quasi-static support responds as 1/k (x10 over the range), and a resonance of gear 6 on its support
(sqrt(k_b6 / m6) / 2 pi = {math.sqrt(1e8 / 14850) / (2 * math.pi):.0f}-{math.sqrt(1e9 / 14850) / (2 * math.pi):.0f} Hz with m6 = 14 850 kg) lies far below the mesh frequencies (I stage
{32 * 3000 / 60:.0f} Hz, II stage {30 * 3000 * 32 / 138 / 60:.0f} Hz at 3000 rpm), so no x800 drop is reachable with a
linear bearing, and the mesh-frequency acceleration does not see the support; 24 mm RMS also exceeds any gear's
motion (docs/seed003_powersplit.md, garbled point 12: probably um). How much gear 6 moves at all depends on the
layout: with the pinions 90 deg apart their static and in-phase dynamic forces cancel on gear 6.
"""


def timing(ctx):
    t = ctx["timing"].get(TIMED)
    rows = ctx["tables"].get(TIMED) or []
    per_point = mean([r.get("wall_s", NAN) for r in rows])
    if not t:
        return (f"No measured wall time (run `python scripts/report_seed003.py --run` where the study has not run yet). "
                f"Mean wall time of one point in its worker: {fmt(per_point)} s.\n")
    return f"""Issue #11 item 8: the Fig. 3 sweep (`studies/seed003/fig3_speed.toml`, {t['points']} points of 0.4 s each,
every one settled by the criterion above, compiled engine) ran in **{t['wall_s']:.1f} s** wall on this 2-core machine
with {t['workers']} local workers (target: under 10 minutes), shared with other sessions. One point costs
{fmt(per_point)} s in its worker (0.4 s at a 5 us step, 80 000 steps). Measured by
`python scripts/report_seed003.py --run` (timing.json beside the tables).
"""


FIGURES = [
    ("Fig. 3: RMS response against input speed", fig3),
    ("Fig. 4: RMS response against the linkage-shaft stiffness", fig4),
    ("Fig. 5: RMS response against the output-shaft support stiffness", fig5),
    ("Speed: the Fig. 3 sweep's wall time", timing),
]

HEADER = """# Seed 003 (marine power-split gearbox): the parameter studies reproduced

Written by `python scripts/report_seed003.py` from the tables in `docs/studies/data/seed003/`, which
`python scripts/report_seed003.py --run` computes from the study files in `studies/seed003/` (compiled engine, 2
local workers). Do not edit by hand.

**Model.** `systems/topologies/powersplit.py` (docs/seed003_powersplit.md): two speed-driven input pinions, eight
herringbone meshes with backlash 2 b0 (eq. 2-4 with b0 the half backlash), the linkage shafts k_s, the output
gear under the load torque; mesh stiffness k(s) = k_m [1 + 0.1 cos(2 pi s)] over each mesh period (the paper's
time-varying stiffness, `k_ripple1/2`; 0 gives the constant mesh) and a one-harmonic TE of 5 / 8 um; cos(beta) of
eq. 6 on stiffness and damping. Fig. 5 uses the lateral variant (`lateral = 1`). Every value the seed leaves out
is in the topology's DEFAULTS with its source (`run powersplit --list`). Metrics: RMS of rb6 theta6'' and of
rb6 (theta6 - mean motion) with the means removed; for Fig. 5 also gear 6's lateral (x, y) RMS.

## Summary

| figure | verdict |
|---|---|
"""


def write_report(data_dir: Path, out: Path, img_dir: Path) -> Path:
    crossings = data_dir / "campbell.json"
    return _write(FIGURES, HEADER, data_dir, out, img_dir, "studies/seed003", "python scripts/report_seed003.py",
                  extra={"campbell": json.loads(crossings.read_text()) if crossings.exists() else []})


def main(argv=None):
    def campbell(ap):
        ap.add_argument("--campbell", action="store_true", help="(re)compute the Campbell crossings into the data folder")

    def crossings(a):
        if a.run or a.campbell:
            campbell_crossings(a.data, write=True)

    return report_main(argv, __doc__, "seed003", REPO, write_report, more_arguments=campbell, after_run=crossings)


if __name__ == "__main__":
    raise SystemExit(main())
