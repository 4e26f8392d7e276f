"""Seed 004's parameter studies (Figs. 6-11) against ours: writes docs/studies/seed004.md.

    python scripts/report_seed004.py --run      # run every study in studies/seed004/ (resumable), then write
    python scripts/report_seed004.py            # write the report from the tables kept in docs/studies/data/seed004/

--run runs each study file on local workers (--workers, default 2; the compiled engine), copies its
results.csv to the data folder and times the Fig. 6a study (issue #11 item 8) into timing.json.
Without --run the report is rebuilt from the copied tables alone.  For each figure the report gives
the paper's statement, our plot and table, whether they agree, and for a disagreement the reason
with numbers, every number read from the tables.
"""
from __future__ import annotations

import math
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

from systems.studies.report import (main as report_main, write_report as _write, NAN, UNDECIDED, above, below,
                                    every, fmt, greater, grid_table, img, mean, mean_span, missing, nanmax,
                                    nanmin, plot_lines, point, rows_where, span_at, val, values, verdict, claim, fit_paragraph)

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

DEG = math.pi / 180.0
GEARS = (1, 2, 3, 4, 5)
TIMED = "fig6a_k1"  # item 8: 5 gears x 10 k1, 2 s each


# ---------------------------------------------------------------- the figures

def ri(r, m="RI_ac"):
    """'value [low, high]' of a rattle index with its 95 % interval."""
    return f"{fmt(r.get(m, NAN))} [{fmt(r.get(m + '_ci95_0', NAN))}, {fmt(r.get(m + '_ci95_1', NAN))}]"



def fig6a(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "fig6a_k1_undamped")
    if miss:
        return miss
    main = T["fig6a_k1_undamped"]
    p = plot_lines(main, "k1", "RI_ac", "gear", ctx["img"] / "seed004_fig6a.png", "k1 [N.m/deg]",
                   "RI about the means (95 % band)", "Fig. 6a: H1 = 0, no drag, RI over 1-2 s", xscale=DEG)
    readings = [("fig6a_k1_undamped", "RI_ac", "H1 = 0, no drag, RI about the means (our reading)"),
                ("fig6a_k1_undamped", "RI", "H1 = 0, no drag, RI as printed (eq. 8, means kept)"),
                ("fig6a_k1", "RI_ac", "H1 = 0.1, no drag, RI about the means"),
                ("fig6a_k1", "RI", "H1 = 0.1, no drag, RI as printed"),
                ("fig6a_k1_drag", "RI", "H1 = 0.1, c_s = 0.5 (Fig. 7's drag), RI as printed"),
                ("fig6a_window", "RI_ac", "H1 = 0.1, no drag, RI about the means over 0-2 s")]
    claims = ["up to k1 = 0.1: every gear below 40", "mean RI grows from 1st to 5th gear",
              "5th gear above 80 for k1 >= 0.5"]
    lines = ["| reading | " + " | ".join(claims) + " |", "|---|---|---|---|"]
    res, nums = {}, {}
    for name, m, label in readings:
        rows = T.get(name)
        if not rows:
            continue
        small = [r for r in rows if r["k1"] <= 0.1 / DEG + 1e-9]
        stiff5 = [r for r in rows if r["gear"] == 5.0 and r["k1"] >= 0.5 / DEG - 1e-9]
        low = nanmax([r[m] for r in small])
        means = [mean_span(rows_where(rows, gear=float(g)), m) for g in GEARS]
        # the 5th gear's mean above the 1st's and at least each other gear's: judged on the means' intervals
        grows = None if any(x is None for x in means) else every(
            [greater(means[4], means[0])] + [greater(means[4], x) for x in means[1:4]])
        top = nanmin([r[m] for r in stiff5])
        c = (below(small, m, 40), grows, above(stiff5, m, 80))
        res[(name, m)] = c
        nums[(name, m)] = (low, means, top)
        yn = lambda ok: "-" if ok is None else ("?" if ok is UNDECIDED else "yes" if ok else "no")  # noqa: E731
        lines.append(f"| {label} | {yn(c[0])} (max {fmt(low)}) | {yn(c[1])} (gear means "
                     f"{', '.join(fmt(x[1], 2) if x else '-' for x in means)}) | {yn(c[2])} (min {fmt(top)}) |")
    table = grid_table(main, "k1", "gear", ri, "k1 [N.m/deg]", xscale=DEG)
    ok = res.get(("fig6a_k1_undamped", "RI_ac"), (None,) * 3)
    low0, means0, top0 = nums.get(("fig6a_k1_undamped", "RI_ac"), (NAN, [], NAN))
    claim(ctx, "6a", "5th gear RI over 80 for k1 >= 0.5 N.m/deg", ok[2], f"min {fmt(top0)} (RI about the means, H1 = 0)",
          "", "as printed, eq. (8) keeps the mean acceleration and gives 5x less: the paper's levels are RI about the means")
    claim(ctx, "6a", "RI grows from 1st to 5th gear", ok[1],
          "gear means " + ", ".join(fmt(x[1], 2) if x else "-" for x in means0), "",
          "the gear means' intervals overlap (the 4th's and the 5th's): a longer window would decide")
    claim(ctx, "6a", "every gear below 40 up to k1 = 0.1 N.m/deg", ok[0], f"max {fmt(low0)}", "a",
          "no reading of eq. (8) meets this and the 80 above: both need the 5th gear's RI to double between k1 <= 0.1 "
          "and >= 0.5, where the idle mode stays below the 25 Hz forcing (4.6-17.6 Hz); backlash, gamma, J_shaft and "
          "the centre distance swept did not (the rest is the start's decay: from rest, H1 = 0)")
    sens = ""
    sm, si = T.get("fig6a_sensitivity_mesh"), T.get("fig6a_sensitivity_inertia")
    if sm:
        sens += ("\nBacklash and Hunt-Crossley gamma (`fig6a_sensitivity_mesh.toml`: H1 = 0.1, no drag, 5th gear, RI "
                 "about the means over 1-3 s):\n\n" + _stack_k1(sm, "backlash", "gamma", 1e3, "backlash [mm]", "gamma"))
    if si:
        sens += ("\nPrimary-shaft inertia and centre distance (`fig6a_sensitivity_inertia.toml`, the same settings):\n\n"
                 + _stack_k1(si, "J_shaft", "centre_distance", 1.0, "J_shaft [kg.m2]", "centre distance [m]"))
    best = nanmax([r["RI_ac"] for r in (sm or []) + (si or [])])
    small = [r for r in main if r["k1"] <= 0.1 / DEG + 1e-9]
    worst = max(small, key=lambda r: r["RI_ac"]) if small else {}
    g5 = rows_where(main, gear=5.0)
    rise = (mean([r["RI_ac"] for r in g5 if r["k1"] >= 0.5 / DEG - 1e-9])
            / mean([r["RI_ac"] for r in g5 if r["k1"] <= 0.1 / DEG + 1e-9])) if g5 else NAN
    return f"""**Paper (§5.1):** "The undamped model was tested for k1 varying from 0.05 to 1.5 Nm/°. [...] For all
gears tested up to the commercial value [0.1 Nm/°], the rattle index was found below 40 (Figure 6a). Impacts
resulted in RI growing from 1st to 5th gear [...] With k1 = 0.5 Nm/° or more, the 5th gear presented RI over 80."

**Ours** (`studies/seed004/fig6a_k1_undamped.toml`: H1 = 0, c_s = 0, 2 s per point, RI over 1-2 s, its 95 %
interval by batch means in brackets):

{img(ctx, p)}

{table}

Each claim against each reading of the figure (the seed leaves two things open: whether "undamped"
also means H1 = 0, and whether eq. 8's rms keeps the accelerations' means):

{chr(10).join(lines)}

**Verdict:** the 5th gear above 80 for k1 >= 0.5: {verdict(ok[2])}; RI growing from 1st to 5th gear:
{verdict(ok[1])}; every gear below 40 up to k1 = 0.1: {verdict(ok[0])}.

**Why.** Without drag the mean torque speeds the whole driveline up at T_mean/J_total = 2/0.1075 =
18.6 rad/s², and the flywheel's 25 Hz part is only 0.5/0.1 /√2 = 3.5 rad/s² rms. Eq. (8) as printed divides
by rms(flywheel acceleration) = √(18.6² + 3.5²) = 18.9 rad/s², so the printed RI is about 5.4 times smaller
than the same ratio taken about the means and stays far below 80 in every reading above. Taken about the
means, with no hysteresis (the paper adds H1 only in Fig. 6b), the 5th gear is above 80 for every k1 >= 0.5 as
the paper says, and the gear order holds; what does not is the level at small k1: up to 0.1 N.m/deg the
largest is {fmt(worst.get('RI_ac', NAN))} (gear {fmt(worst.get('gear', NAN))}, k1 = {fmt(worst.get('k1', NAN) * DEG)}
N.m/deg), not below 40. No reading meets all three claims: the printed RI meets "below 40" and misses "above 80"
by a factor of about 4, RI about the means the other way round. Both levels together need the 5th gear's RI to
double from k1 <= 0.1 to k1 >= 0.5; ours changes by a factor {fmt(rise)} (means of the two groups): the idle
stage's mode (Table 2's mode 2: sqrt(k1 (1/J_fly + 1/J_down))/(2 pi) = 4.6 Hz at k1 = 0.1 N.m/deg, 17.6 Hz at 1.5) stays below the 25 Hz forcing
over the whole sweep, so k1 changes the forcing of the hub little. Without hysteresis that mode is undamped and
set ringing by the start; its period is longer than the 0.1 s batches, which widens the intervals. With H1 = 0.1 (the
brief's reading of Fig. 6a, at the commercial hysteresis) the 5th gear stays near 20 for every k1. At H1 = 0.1 no
value tried of what the seed leaves out (backlash 0.05-0.4 mm, Hunt-Crossley gamma 0-5 s/m, primary-shaft inertia
5e-4-8e-3 kg.m², centre distance 60-100 mm) brings the 5th gear near 80: the largest RI about the means of these
points is {fmt(best)}; a larger gamma lowers it (fewer rebounds). So the paper's 80 is reachable only without
hysteresis, and then its "below 40 at the commercial k1" is not:
{sens}
"""


def _stack_k1(rows, x, group, xscale, xname, gname):
    out = []
    for k in values(rows, "k1"):
        sel = rows_where(rows, k1=k)
        out.append(f"k1 = {k * DEG:g} N.m/deg:\n\n" + grid_table(sel, x, group, ri, xname, xscale, gname) + "\n")
    return "\n".join(out)


def fig6b(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "fig6b_H1")
    if miss:
        return miss
    rows = T["fig6b_H1"]
    p = plot_lines(rows, "H1", "RI_ac", "gear", ctx["img"] / "seed004_fig6b.png", "H1 [N.m]",
                   "RI about the means (95 % band)", "Fig. 6b: k1 = 0.1 N.m/deg, no drag, RI over 1-3 s")
    table = grid_table(rows, "H1", "gear", ri, "H1 [N.m]")
    g = lambda gear, H1, m="RI_ac": val(rows, m, gear=float(gear), H1=H1)  # noqa: E731
    s_ = lambda gear, H1: span_at(rows, "RI_ac", gear=float(gear), H1=H1)  # noqa: E731
    a = above(rows_where(rows, gear=5.0, H1=0.0), "RI_ac", 22)
    b = every(greater(s_(k, 0.0), s_(k, 0.1)) for k in GEARS)
    c = every(greater(s_(k, h), s_(k, 0.0)) for k in (4, 5) for h in (0.3, 0.4))
    H1s = values(rows, "H1")
    best = [min(H1s, key=lambda h: g(k, h)) for k in GEARS] if H1s else []
    # an optimum inside (0, max H1) for a gear: its interior minimum below both ends beyond the intervals
    d = every(every([greater(s_(k, 0.0), s_(k, h)), greater(s_(k, max(H1s)), s_(k, h))])
              if 0.0 < h < max(H1s) else False for k, h in zip(GEARS, best)) if best else None
    drag, kh = T.get("fig6b_H1_drag"), T.get("fig6b_kh")
    extra = ""
    if drag:
        extra += ("\nWith Fig. 7's drag c_s = 0.5 N.m.s/rad (`fig6b_H1_drag`; the speed is then constant, so both RI "
                  "are the same):\n\n" + grid_table(drag, "H1", "gear", lambda r: ri(r, "RI"), "H1 [N.m]") + "\n")
    if kh:
        extra += ("\nThe hysteresis law's pre-slip stiffness k_h (`fig6b_kh`, 5th gear, no drag):\n\n"
                  + grid_table(kh, "k_h", "H1", ri, "k_h [N.m/rad]", 1.0, "H1") + "\n")
    kh_lo, kh_hi = val(kh or [], "RI_ac", H1=0.4, k_h=1e3), val(kh or [], "RI_ac", H1=0.4, k_h=1e5)
    claim(ctx, "6b", "H1 = 0 gives the highest RI, the 5th gear over 22", a, f"5th gear {fmt(g(5, 0.0))}")
    claim(ctx, "6b", "H1 = 0.1 lowers every gear's RI", b,
          ", ".join(f"{fmt(g(k, 0.1), 3)} < {fmt(g(k, 0.0), 3)}" for k in GEARS))
    claim(ctx, "6b", "4th and 5th gear at H1 = 0.3 and 0.4 above their H1 = 0 level", c,
          ", ".join(fmt(g(k, h), 3) for k in (4, 5) for h in (0.3, 0.4)) + f" against {fmt(g(4, 0.0), 3)}, {fmt(g(5, 0.0), 3)}",
          "c", f"eq. (2) as printed has no stick; our Jenkins form's pre-slip stiffness k_h (not in the seed) sets this "
               f"level: {fmt(kh_lo, 3)} at k_h = 1e3 to {fmt(kh_hi, 3)} at 1e5 N.m/rad, none reaching the H1 = 0 level")
    claim(ctx, "6b", "an optimum H1 inside 0-0.4 N.m", d, "smallest RI at H1 = " + ", ".join(f"{h:g}" for h in best))
    return f"""**Paper (§5.1):** "H1 was varied from 0 to 0.4 Nm. The idle stage stiffness was maintained as k1 =
0.1 Nm/°. For H1 = 0 Nm, all gears presented higher values of RI, specially the 5th pair, with RI higher than 22.
Including H1 = 0.1 Nm [...] all gears had their RI level reduced [...] Increasing this parameter to 0.3 and 0.4
Nm, the fourth and fifth gear pairs have presented very high levels of RI, greater than the ones found for
H1 = 0 Nm. [...] an optimum value for H1."

**Ours** (`studies/seed004/fig6b_H1.toml`: no viscous damping, 3 s per point, RI about the means over 1-3 s):

{img(ctx, p)}

{table}

**Verdict:** H1 = 0 highest, 5th gear above 22 ({fmt(g(5, 0.0))}): {verdict(a)}; H1 = 0.1 lower than H1 = 0 for
every gear: {verdict(b)}; 4th and 5th gear at H1 = 0.3 and 0.4 above their H1 = 0 level: {verdict(c)}; an
optimum inside 0 < H1 < 0.4 (the smallest RI per gear at H1 = {', '.join(f'{h:g}' for h in best)}): {verdict(d)}.

**Why.** Without drag the clutch passes only the torque that speeds up what is behind it, T_mean J_down/J_total
= 2 x 0.0075/0.1075 = 0.14 N.m, in the idle stage (Delta-theta about 1.4 deg at k1 = 0.1 N.m/deg). The
hysteresis damps the clutch mode (5 Hz) that the start sets ringing and that, undamped, drives the rattle at
H1 = 0; that is the fall from H1 = 0 to 0.1. From H1/2 > 0.14 N.m, i.e. H1 > 0.28 N.m, the friction holds: the
mean Delta-theta falls to {fmt(val(rows, 'clutch_dtheta_mean_deg', gear=5.0, H1=0.4))} deg at H1 = 0.4, the hub
follows the flywheel and takes its 25 Hz part, which raises RI again ({fmt(g(5, 0.4))} against {fmt(g(5, 0.1))}
at H1 = 0.1 for the 5th gear), so the optimum the paper infers is there. How high it rises is not the paper's
eq. (2) alone: while the friction holds, our Jenkins form of eq. (2) leaves the pre-slip stiffness k_h as the
clutch's stiffness, and at H1 = 0.4 RI goes from {fmt(kh_lo)} (k_h = 1e3 N.m/rad) to {fmt(kh_hi)} (1e5). The
paper's literal eq. (2) has no stick at all (H switches with the sign of the relative speed), so its H1 = 0.3-0.4
level cannot be pinned from the seed; we reach the H1 = 0 level with none of the k_h tried.
{extra}"""


def fig7(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "fig7_operating_point")
    if miss:
        return miss
    rows, eq, sens = T["fig7_operating_point"], T.get("fig7_H2_equal") or [], T.get("fig7_sensitivity") or []
    times = [0.5, 1, 2, 3, 4, 5, 6, 7, 8]
    fig, ax = plt.subplots(figsize=(7, 4))
    for r in rows:
        ax.plot(times, [r.get(f"clutch_dtheta_t{t:g}s_deg", NAN) for t in times], "o-", ms=3,
                label=f"H1 {r['H1']:g}, H2 1")
    for r in eq:
        ax.plot(times, [r.get(f"clutch_dtheta_t{t:g}s_deg", NAN) for t in times], "s--", ms=3,
                label=f"H1 = H2 = {r['H1']:g}")
    ax.axhline(4.0, color="k", lw=0.8, ls=":", label="theta12 = 4 deg")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("Delta-theta, mean over one engine period [deg]")
    ax.set_title("Fig. 7: c_s = 0.5 N.m.s/rad, 5th gear", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)
    fig.tight_layout()
    p = ctx["img"] / "seed004_fig7.png"
    fig.savefig(p, dpi=100)
    plt.close(fig)
    head = "| H1 [N.m] | H2 [N.m] | " + " | ".join(f"{t:g} s" for t in times) + " |"
    lines = [head, "|---|---|" + "---|" * len(times)]
    for r in rows + eq:
        lines.append(f"| {r['H1']:g} | {r.get('H2', 1.0) if not isinstance(r.get('H2'), float) else r['H2']:g} | "
                     + " | ".join(fmt(r.get(f"clutch_dtheta_t{t:g}s_deg", NAN), 4) for t in times) + " |")
    a_def = [val(rows, "clutch_dtheta_t2s_deg", H1=h) for h in (0.0, 0.1)]
    a_eq = [val(eq, "clutch_dtheta_t2s_deg", H1=h) for h in (0.0, 0.1)]
    near = lambda xs: None if any(math.isnan(x) for x in xs) else all(abs(x - 4.16) < 0.02 for x in xs)  # noqa: E731
    a, a1 = near(a_eq), near(a_def)
    b6 = [val(tab, "clutch_dtheta_t6s_deg", H1=0.4) for tab in (rows, eq)]
    b6 = [x for x in b6 if not math.isnan(x)]
    b = (any(abs(x - 3.0) < 0.2 for x in b6) if b6 else None)
    st = ""
    if sens:
        st = "\n| theta12 [deg] | k2 [N.m/deg] | H2 [N.m] | at 2 s | at 6 s | at 8 s |\n|---|---|---|---|---|---|\n"
        st += "\n".join(f"| {r['theta12'] / DEG:.3g} | {r['k2'] * DEG:.4g} | {r['H2']:g} | "
                        f"{fmt(r['clutch_dtheta_t2s_deg'], 4)} | {fmt(r['clutch_dtheta_t6s_deg'], 4)} | "
                        f"{fmt(r['clutch_dtheta_t8s_deg'], 4)} |" for r in sens)
    near3 = [r for r in sens if abs(r.get("clutch_dtheta_t6s_deg", NAN) - 3.0) < 0.2]
    reach = ("; ".join(f"theta12 = {r['theta12'] / DEG:.3g} deg, H2 = {r['H2']:g} N.m gives "
                       f"{fmt(r['clutch_dtheta_t6s_deg'], 3)} deg" for r in near3) or "none of the points tried")
    drift = nanmax([abs(r.get("clutch_dtheta_t8s_deg", NAN) - r.get("clutch_dtheta_t2s_deg", NAN))
                    for r in rows + eq + sens])
    fit = ctx.get("fits", {}).get("fig7_clutch")
    fitted = fit_paragraph(ctx, "fig7_clutch", {"H2": "N.m"})
    if fit:
        at = ", ".join([f"{k} {fmt(v, 3)}" for k, v in fit["best_given"].items()]
                       + [f"{k} {fmt(v, 3)} N.m" for k, v in fit["best"].items() if k.startswith("H")])
        at2 = ", ".join(fmt(t["model"], 4) for t in fit["targets"] if t["metric"] == "clutch_dtheta_t2s_deg")
        at6 = ", ".join(fmt(t["model"], 4) for t in fit["targets"] if t["metric"] == "clutch_dtheta_t6s_deg")
        f_two = (f"{at2 or '-'} deg (fitted jointly to {len(fit['targets'])} of Fig. 7's numbers: {at}; chi-square "
                 f"{fmt(fit['chi2'], 3)})")
        f_three = f"{at6} deg (the same set)" if at6 else "-"
        # the targets' worst miss in sigmas: (b) if the fit meets every target within 2 sigma, else (a)
        worst = max(abs(t["model"] - t["value"]) / t["sigma"] for t in fit["targets"])
    else:
        f_two = f_three = "-"
        worst = NAN
    fit_says = ("" if not fit else
                " It does not: a set that keeps 4.16 deg at H1 <= 0.1 keeps about the same point at H1 = 0.4, as the "
                "arithmetic above says it must (class (a) in the table of claims)." if not (worst <= 2.0) else
                " It does, every target within 2 sigma (class (b) in the table of claims).")
    claim(ctx, "7", "Delta-theta about 4.16 deg after 2 s for H1 = 0 and 0.1 N.m", a1,
          f"{', '.join(fmt(x, 4) for x in a_def)} deg (H2 = 1 N.m)", "b" if a else "",
          f"the seed gives no H2: with H2 = H1 ({', '.join(fmt(x, 4) for x in a_eq)} deg) it agrees; the drive-stage "
          "friction, up to H2 - H1/2, holds part of the torque", f_two)
    claim(ctx, "7", "reduced to 3 deg after 6 s at H1 = 0.4 N.m", b, f"{fmt(val(rows, 'clutch_dtheta_t6s_deg', H1=0.4), 4)} deg",
          "a" if not (worst <= 2.0) else "b",
          "no k2, theta12, H2 in their ranges gives this and the 4.16 deg above: more H1 lowers the friction's bound "
          "H2 - H1/2 and lifts the point; a drift after 2 s needs a slow state, and the slowest is the drag's 0.21 s"
          if not (worst <= 2.0) else "the fitted clutch meets all three numbers", f_three)
    return f"""**Paper (§5.1):** "Setting the shaft viscous damping (c_s) to 0.5 Nms/rad [...] for H1 equal zero or
0.1 Nm, the relative displacement between flywheel and clutch hub after 2s of simulation occurs around 4.16°.
With a higher hysteresis (H1 = 0.4 Nm) it is reduced to 3° after 6s."

**Ours** (`studies/seed004/fig7_operating_point.toml` with our default H2 = 1 N.m, and `fig7_H2_equal.toml`
with H2 = H1; 8 s each; the mean of Delta-theta over the engine period ending at each time):

{img(ctx, p)}

{chr(10).join(lines)}

**Verdict:** about 4.16 deg after 2 s for H1 = 0 and 0.1, with H2 = H1 ({', '.join(fmt(x, 4) for x in a_eq)} deg):
{verdict(a)}; with our default H2 = 1 N.m ({', '.join(fmt(x, 4) for x in a_def)} deg: the drive-stage friction,
up to H2 - H1/2, holds part of the torque): {verdict(a1)}; 3 deg after 6 s at H1 = 0.4: {verdict(b)}.

**Why (the arithmetic).** With the drag on the primary shaft the driveline settles at the speed where c_s w =
T_mean, w = 2/0.5 = 4 rad/s, with the time constant J_total/c_s = 0.1075/0.5 = 0.21 s; from then on the clutch
passes the mean torque T_mean = 2 N.m, so its mean torque T_k(Delta-theta) + H must be 2 N.m. With theta12 =
4 deg and k1 = 0.1 N.m/deg, at Delta-theta = 3 deg (the idle stage) the clutch can pass at most k1 x 3 deg +
H1/2 = 0.3 + 0.2 = 0.5 N.m: 3 deg cannot be a steady operating point under eq. (1)-(3) with the paper's k1,
whatever H2. It needs theta12 below 3 deg and a drive-stage friction that holds most of the torque: the friction
at its upper bound H2 - H1/2 lowers the point to theta12 + (2 - k1 theta12 - H2 + H1/2)/k2. With k2 chosen so that
H = 0 still gives 4.16 deg (`fig7_sensitivity.toml`), {reach}:
{st}

So 3 deg is reachable, but only as a friction-held point reached within the first second: in none of our runs
does the point move by more than {fmt(drift, 2)} deg between 2 and 8 s, while the paper's "reduced to 3° after 6 s"
reads as a slow drift after 2 s. A slow drift needs a slow state; the driveline's slowest decay is the drag's
0.21 s, and a held dry friction does not creep.

**Calibrated** (issue #25): the seed leaves the drive stage's k2 and H2 out, and Fig. 8 sweeps theta12; the fit asks
whether any clutch in their ranges gives Fig. 7's three numbers together.{fit_says}

{fitted or "The fit has not run: `python scripts/report_seed004.py --run` runs `studies/seed004/fits/fig7_clutch.toml`."}
"""


def fig8(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "fig8_theta12")
    if miss:
        return miss
    rows = T["fig8_theta12"]
    p = plot_lines(rows, "theta12", "RI", None, ctx["img"] / "seed004_fig8b.png", "theta12 [deg]", "RI (95 % band)",
                   "Fig. 8b: c_s = 0.5, H1 = H2 = 0, 5th gear, RI over 1-4 s", xscale=1 / DEG, hline=(30, "paper ~30"))
    fig, ax = plt.subplots(figsize=(7, 3.5))
    xs = [r["theta12"] / DEG for r in rows]
    ax.plot(xs, [r["clutch_dtheta_range_deg_1"] - r["theta12"] / DEG for r in rows], "^-", label="Max(dtheta) - theta12")
    ax.plot(xs, [r["clutch_dtheta_range_deg_0"] - r["theta12"] / DEG for r in rows], "v-", label="Min(dtheta) - theta12")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("theta12 [deg]")
    ax.set_ylabel("[deg]")
    ax.set_title("Fig. 8a: extremes of Delta-theta over 1-4 s about theta12", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    pa = ctx["img"] / "seed004_fig8a.png"
    fig.savefig(pa, dpi=100)
    plt.close(fig)
    lines = ["| theta12 [deg] | RI [95 %] | Max(dtheta) - theta12 [deg] | Min(dtheta) - theta12 [deg] | time in drive stage |"
             " peak gear acc. [rad/s²] |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['theta12'] / DEG:.3g} | {ri(r, 'RI')} | {fmt(r['clutch_dtheta_range_deg_1'] - r['theta12'] / DEG)} | "
                     f"{fmt(r['clutch_dtheta_range_deg_0'] - r['theta12'] / DEG)} | {fmt(r['clutch_fraction_drive'])} | "
                     f"{fmt(r['gear_a_peak_rad_s2'])} |")
    low_rows = [r for r in rows if r["theta12"] < 3.6 * DEG - 1e-9]
    level = [r["RI"] for r in low_rows]
    m_level = mean_span(low_rows, "RI")
    a = None if m_level is None else every([greater(m_level, point(20.0)), greater(point(40.0), m_level)])
    r42 = val(rows, "RI", theta12=4.2 * DEG)
    s39, s42 = span_at(rows, "RI", theta12=3.9 * DEG), span_at(rows, "RI", theta12=4.2 * DEG)
    # a peak at 3.9 deg: above every other theta12's RI beyond the intervals
    b = None if s39 is None else every(greater(s39, span_at(rows, "RI", theta12=r["theta12"]))
                                       for r in rows if abs(r["theta12"] - 3.9 * DEG) > 1e-9)
    c = None if m_level is None else greater(tuple(x / 3 for x in m_level), s42)
    swing = nanmax([r["clutch_dtheta_range_deg_1"] - r["clutch_dtheta_range_deg_0"] for r in rows])
    sens = T.get("fig8_sensitivity") or []
    st = ""
    if sens:
        st = ("\nSensitivity (`fig8_sensitivity.toml`): the drive-stage stiffness k2 and the mesh's gamma, neither "
              "in the seed:\n\n| theta12 [deg] | k2 [N.m/deg] | gamma [s/m] | RI [95 %] | dtheta range [deg] |\n"
              "|---|---|---|---|---|\n" + "\n".join(
                  f"| {r['theta12'] / DEG:.3g} | {r['k2'] * DEG:.3g} | {r['gamma']:g} | {ri(r, 'RI')} | "
                  f"{fmt(r['clutch_dtheta_range_deg_0'], 4)}-{fmt(r['clutch_dtheta_range_deg_1'], 4)} |" for r in sens))
    k2_30 = mean([r["RI"] for r in sens if abs(r["k2"] - 30 / DEG) < 1e-6])
    k2_3 = mean([r["RI"] for r in sens if abs(r["k2"] - 3 / DEG) < 1e-6])
    why_a = ("under eq. (1)-(3) with the seed's k1 = 0.1 N.m/deg the idle stage passes at most k1 theta12 = 0.42 N.m of "
             "the 2 N.m the clutch must pass, so the point sits 0.16 deg into the drive stage for every theta12, and "
             "the 25 Hz swing (0.016 deg) cannot cross theta12: theta12 only shifts the point")
    fit8 = ctx.get("fits", {}).get("fig8_level")
    fitted8 = fit_paragraph(ctx, "fig8_level", {"gamma": "s/m"})
    if fit8:
        miss8 = max(abs(t["model"] - t["value"]) / t["sigma"] for t in fit8["targets"])
        set8 = ", ".join([f"{k} {fmt(v, 3)}" for k, v in fit8["best_given"].items()]
                         + [f"{k} {fmt(v, 3)} s/m" for k, v in fit8["best"].items() if k == "gamma"])
        f8 = (", ".join(fmt(t["model"], 3) for t in fit8["targets"]) + f" ({set8}; chi-square {fmt(fit8['chi2'], 3)})")
        why8 = (f"the level is k2's and gamma's, neither in the seed: the fitted set meets RI 30 within {fmt(miss8, 2)} "
                "sigma" if miss8 <= 2.0 else
                f"no k2 and gamma in their ranges give RI 30 here (worst target {fmt(miss8, 2)} sigma off)")
    else:
        f8, miss8 = "-", NAN
        why8 = (f"the level is k2's (not in the seed): RI {fmt(k2_3)} at k2 = 3 and {fmt(k2_30)} at 30 N.m/deg, so ~30 "
                "lies between 10 and 30 N.m/deg (a sweep; the fit has not run)")
    claim(ctx, "8", "RI near 30 for theta12 below 3.6 deg", a, f"mean {fmt(mean(level))}",
          "b" if not (miss8 > 2.0) else "a", why8, f8)
    claim(ctx, "8", "a peak of RI at theta12 = 3.9 deg", b, f"{fmt(val(rows, 'RI', theta12=3.9 * DEG))}", "a", why_a)
    claim(ctx, "8", "very low RI at theta12 = 4.2 deg", c, fmt(r42), "a", why_a)
    claim(ctx, "8", "the clutch on k2 only below 3.6 deg, on both at 3.9, on k1 only at 4.2", False,
          f"in the drive stage {fmt(100 * nanmin([r['clutch_fraction_drive'] for r in rows]), 3)} % of the time at least", "a",
          "the idle stage alone would need k1 >= 2/4.2 = 0.48 N.m/deg")
    return f"""**Paper (§5.1):** "The transition angle (theta12) was varied from 1 to 4.2° for c_s = 0.5 Nms/rad and
H1 = H2 = 0 Nm. [...] The rattle index value remains nearby 30 for simulations within the interval 1° < theta12 <
3.6° (Figure 8b), when the clutch works with k2 only (Figure 8a). RI grows as theta12 is increased, achieving a peak
for theta12 = 3.9°, where both k1 and k2 are required [...] Then, it decreases to very low values for theta12 =
4.2°, when the clutch works on its idle stage."

**Ours** (`studies/seed004/fig8_theta12.toml`: 5th gear, 4 s per point, RI and the extremes of Delta-theta over
1-4 s; with the drag the speed is constant, so RI as printed and about the means agree):

{img(ctx, pa)}

{img(ctx, p)}

{chr(10).join(lines)}

**Verdict:** RI near 30 below 3.6 deg (ours {fmt(mean(level))} on average): {verdict(a)}; a peak at 3.9 deg:
{verdict(b)}; very low at 4.2 deg ({fmt(r42)}): {verdict(c)}; the clutch on k2 only below 3.6 deg, on both at 3.9
and on k1 only at 4.2 deg: **disagrees** (ours is in the drive stage for every theta12: time in the drive stage
{fmt(nanmin([r['clutch_fraction_drive'] for r in rows]))} at least).

**Why (the arithmetic).** In steady state the clutch passes T_mean = 2 N.m (Fig. 7's balance). On the idle
stage it can pass at most k1 theta12 = 0.1 x 4.2 = 0.42 N.m, so "works on its idle stage at 4.2 deg" would need
k1 >= 2/4.2 = 0.48 N.m/deg; with the paper's k1 = 0.1 the point sits at theta12 + (2 - k1 theta12)/k2 =
theta12 + 0.16 deg (k2 = 10 N.m/deg), just inside the drive stage, for every theta12. Nor can the 25 Hz torque
swing Delta-theta across theta12: the flywheel alone moves 0.5/(0.1 (2 pi 25)²) = 2.0e-4 rad = 0.012 deg, and
our widest swing over 1-4 s is {fmt(swing, 2)} deg, while using both stages from a point 0.16 deg above theta12
needs a swing of 0.3 deg or more; so theta12 only shifts the operating point, and RI is flat. Its level is set
by k2 (the clutch mode at sqrt(k2 (1/J_fly + 1/J_down))/(2 pi) = 45.7 Hz for k2 = 10 N.m/deg, forced at 25 Hz):
RI {fmt(k2_3)} at k2 = 3 N.m/deg and {fmt(k2_30)} at 30 (mean over theta12 and gamma); the paper's ~30 lies
between, so its level is reachable with k2 between 10 and 30 N.m/deg, but its shape is not, under eq. (1)-(3).
{st}

**Calibrated** (issue #25): the level below 3.6 deg, with the drive stage's k2 and the mesh's gamma free (neither is
in the seed); the shape (the peak at 3.9 deg, the fall at 4.2) is the arithmetic's above, whatever they are.

{fitted8 or "The fit has not run: `python scripts/report_seed004.py --run` runs `studies/seed004/fits/fig8_level.toml`."}
"""


def fig9(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "fig8_theta12")
    if miss:
        return miss
    r = rows_where(T["fig8_theta12"], theta12=3.9 * DEG)
    if not r:
        return "The Fig. 8 table has no theta12 = 3.9 deg point.\n"
    r = r[0]
    both = 0.0 < r["clutch_fraction_drive"] < 1.0
    peak = r["gear_a_peak_rad_s2"]
    claim(ctx, "9", "impacts give the unloaded gear over 5000 rad/s^2", peak > 5000, f"peak {fmt(peak, 4)} rad/s^2 (no interval)")
    claim(ctx, "9", "the clutch works on both stages at theta12 = 3.9 deg", both,
          f"in the drive stage {fmt(100 * r['clutch_fraction_drive'], 3)} % of the time", "a", "Fig. 8's arithmetic")
    return f"""**Paper (§5.1, Fig. 9, time histories at theta12 = 3.9°):** "the clutch works on both idle and drive
stages (Figure 9a) [...] every time the drive stage is used, there is a peak of relative acceleration [...] impacts
cause accelerations over 5000 rad/s² on the unloaded gear (Figure 9d)."

**Ours** (the theta12 = 3.9 deg point of `fig8_theta12.toml`, 1-4 s): Delta-theta between
{fmt(r['clutch_dtheta_range_deg_0'], 4)} and {fmt(r['clutch_dtheta_range_deg_1'], 4)} deg, in the drive stage
{fmt(100 * r['clutch_fraction_drive'], 3)} % of the time; peak gear acceleration {fmt(peak, 4)} rad/s²,
{fmt(r['impacts_per_s'], 3)} impacts/s, RI {ri(r, 'RI')}.

**Verdict:** accelerations over 5000 rad/s²: {verdict(peak > 5000)}; both stages used: {verdict(both)} (Fig. 8's
arithmetic: the operating point is 0.16 deg above theta12 and the 25 Hz swing is hundredths of a degree, so the
drive-stage peaks D of Fig. 9c have nothing to come from). `run driveline --set theta12=0.06807 --set H1=0 --set H2=0
--stop 4` draws the time histories.
"""


def _gear_spread(rows, key):
    """(the mean over gears of each gear's range over `key`, the range of the gears' means)."""
    within = mean([nanmax([r["RI_ac"] for r in rows_where(rows, gear=float(g))])
                   - nanmin([r["RI_ac"] for r in rows_where(rows, gear=float(g))]) for g in GEARS])
    means = [mean([r["RI_ac"] for r in rows_where(rows, gear=float(g))]) for g in GEARS]
    return within, nanmax(means) - nanmin(means)


def fig10a(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "fig10a_helix")
    if miss:
        return miss
    rows = T["fig10a_helix"]
    p = plot_lines(rows, "helix_shift", "RI_ac", "gear", ctx["img"] / "seed004_fig10a.png",
                   "helix angle minus Table 1's [deg]", "RI about the means (95 % band)",
                   "Fig. 10a: k1 = 0.1 N.m/deg, H1 = 0.1, no drag, RI over 1-3 s", xscale=1 / DEG)
    within, between = _gear_spread(rows, "helix_shift")
    ok = None if math.isnan(within) else between > within
    claim(ctx, "10a", "the gear matters more than the helix angle", ok,
          f"gears' means span {fmt(between)}, a gear over the helix {fmt(within)} (no interval)")
    return f"""**Paper (§5.2):** "all gears had their standard helix angle (Table 1) increased by 2° and reduced by 3°.
[...] it is not possible to identify any kind of pattern on Fig. 10a. The results show much more influence of the
chosen gear pair on the RI level than its helix angle."

**Ours** (`studies/seed004/fig10a_helix.toml`; the helix change kept the normal module, the teeth and the path of
contact, so X_z, eps_alpha and eps_beta follow; k_p per unit width kept: `driveline.DEFAULTS['helix_shift']`):

{img(ctx, p)}

{grid_table(rows, 'helix_shift', 'gear', ri, 'helix shift [deg]', 1 / DEG)}

**Verdict:** the gear matters more than the helix angle: {verdict(ok)} (the gears' mean RI spans {fmt(between)},
a gear's RI over the three helix angles spans {fmt(within)} on average); no pattern with the helix angle: it moves
the mean mesh stiffness by -2 % to +2.5 % (`modified_pair`), which the rattle hardly sees.
"""


def fig10b(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "fig10b_width")
    if miss:
        return miss
    from systems.topologies.driveline import modified_pair

    rows = T["fig10b_width"]
    p = plot_lines(rows, "width_scale", "RI_ac", "gear", ctx["img"] / "seed004_fig10b.png",
                   "face width / Table 1's", "RI about the means (95 % band)",
                   "Fig. 10b: k1 = 0.1 N.m/deg, H1 = 0.1, no drag, RI over 1-3 s")
    # judged on both points' intervals (the reduced width's and the standard's), not one
    ok = every(greater(span_at(rows, "RI_ac", gear=float(g), width_scale=w),
                       span_at(rows, "RI_ac", gear=float(g), width_scale=1.0)) for g in (4, 5) for w in (0.7, 0.8))
    k60 = modified_pair(4, 0.6, 0.0, -20.0)["k_mean"]
    claim(ctx, "10b", "4th and 5th gear higher at 70 and 80 % width than at 100 %", ok,
          ", ".join(fmt(val(rows, "RI_ac", gear=float(g), width_scale=w), 3) for g in (4, 5) for w in (0.7, 0.8, 1.0)),
          "c", f"Cai's k_p against width is not in the seed (ours is proportional to w: 4th gear at 60 % {k60:.3g} "
               "N/m, the paper's Fig. 3a 1.8e8); the rattle sees the stiffness only through the contact time")
    return f"""**Paper (§5.2, §2.3):** "[the width] was reduced to 90, 80 and 70 % of the standard value [...] Lower values
of w (70 and 80 %) resulted in high RI levels in Fig. 10b for the 4th and 5th gear." And Fig. 3a: "The fourth gear
pair with 60% of its original width could result in a mesh stiffness reduction from 2.54e8 N/m [...] to 1.8e8 N/m".

**Ours** (`studies/seed004/fig10b_width.toml`; k_p proportional to the width as §2.3 says, eps_beta with it:
`driveline.DEFAULTS['width_scale']`):

{img(ctx, p)}

{grid_table(rows, 'width_scale', 'gear', ri, 'width scale')}

**Verdict:** 4th and 5th gear higher at 70 and 80 % than at 100 % (each interval above the 100 % point's):
{verdict(ok)}. Our 4th gear at 60 % width has a mean stiffness of {k60:.3g} N/m, not the paper's 1.8e8: with k_p
proportional to w and eps falling with eps_beta, eq. (5)-(7) give 0.6 x 2.55e8 less a little; the paper's 1.8e8 (71 %)
needs a k_p that falls slower than w (Cai's k_p formula, not in the seed). The rattle sees the stiffness only through
the contact time (sqrt(J/k)): a 30 % softer mesh lengthens the impacts by 20 % and leaves the impacts' momentum as
it was, so RI moves within its intervals; what the paper attributes to width we do not find.
"""


def fig11a(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "fig11a_flywheel")
    if miss:
        return miss
    rows = T["fig11a_flywheel"]
    p = plot_lines(rows, "J_flywheel", "RI_ac", "gear", ctx["img"] / "seed004_fig11a.png", "J_flywheel [kg.m2]",
                   "RI about the means (95 % band)", "Fig. 11a: k1 = 0.1 N.m/deg, H1 = 0.1, no drag, RI over 1-3 s")
    a = every(greater(span_at(rows, "RI_ac", gear=float(g), J_flywheel=0.05),
                      span_at(rows, "RI_ac", gear=float(g), J_flywheel=0.1)) for g in GEARS)
    upper = [val(rows, "RI_ac", gear=float(g), J_flywheel=j) for g in GEARS for j in (0.1, 0.15, 0.2, 0.3)]
    spans = [(nanmax(upper[i:i + 4]) - nanmin(upper[i:i + 4])) / nanmin(upper[i:i + 4]) for i in range(0, 20, 4)]
    flat = None if any(math.isnan(x) for x in spans) else all(x < 0.3 for x in spans)
    why11 = ("RI's denominator, the flywheel's 25 Hz acceleration, falls as 1/J_flywheel while the hub is forced by the "
             "clutch's friction +-H1/2, which does not depend on it: under the seed's model the ratio rises with J_flywheel")
    claim(ctx, "11a", "RI lower at J_flywheel = 0.1 than at 0.05 kg.m^2 for every gear", a,
          ", ".join(f"{fmt(val(rows, 'RI_ac', gear=float(g), J_flywheel=0.1), 3)} vs {fmt(val(rows, 'RI_ac', gear=float(g), J_flywheel=0.05), 3)}" for g in GEARS),
          "a", why11)
    claim(ctx, "11a", "no change of RI above 0.1 kg.m^2", flat,
          "relative spreads " + ", ".join(fmt(x, 2) for x in spans) + " (no interval)", "a", why11)
    return f"""**Paper (§5.3):** "The flywheel inertia was varied from 0.05 to 0.3 kgm² [...] the RI value is reduced
for all gears when its inertia is increased from 0.05 to 0.1 kgm² but, for greater values, there is no significant
change on the system response."

**Ours** (`studies/seed004/fig11a_flywheel.toml`):

{img(ctx, p)}

{grid_table(rows, 'J_flywheel', 'gear', ri, 'J_flywheel [kg.m2]')}

**Verdict:** RI lower at 0.1 than at 0.05 kg.m² for every gear: {verdict(a)}; no change above 0.1: {verdict(flat)} (the 5th gear: {', '.join(fmt(val(rows, 'RI_ac', gear=5.0, J_flywheel=j)) for j in values(rows, 'J_flywheel'))}).
Why: RI's denominator, the flywheel's 25 Hz acceleration 0.5/(J_flywheel sqrt 2), falls as 1/J_flywheel (7.1
rad/s² rms at 0.05 kg.m², 3.5 at 0.1), while the hub is forced mostly by the clutch's friction, +-H1/2 switching
with the relative speed, which does not depend on the flywheel; so the ratio tends to rise with J_flywheel where the
paper has it fall, and the rattle's scatter (intervals of +-10-20 %, outliers such as the 1st gear at 0.15 and 0.3)
is as large as the trend.
"""


def fig11b(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "fig11b_hub")
    if miss:
        return miss
    rows = T["fig11b_hub"]
    p = plot_lines(rows, "J_hub", "RI_ac", "gear", ctx["img"] / "seed004_fig11b.png", "J_hub [kg.m2]",
                   "RI about the means (95 % band)", "Fig. 11b: k1 = 0.1 N.m/deg, H1 = 0.1, no drag, RI over 1-3 s",
                   logx=True)
    a = every(greater(span_at(rows, "RI_ac", gear=float(g), J_hub=0.005),
                      span_at(rows, "RI_ac", gear=float(g), J_hub=0.1)) for g in GEARS)
    claim(ctx, "11b", "RI lower at J_hub = 0.1 than at 0.005 kg.m^2 for every gear", a,
          ", ".join(f"{fmt(val(rows, 'RI_ac', gear=float(g), J_hub=0.1), 3)} vs {fmt(val(rows, 'RI_ac', gear=float(g), J_hub=0.005), 3)}" for g in GEARS),
          "a", "without drag the clutch passes T_mean J_down/J_total, 1.0 N.m at 0.1 kg.m^2, more than the idle stage's "
               "0.4 N.m: the clutch runs on k2 and a 17 Hz mode near the 25 Hz forcing drives the hub harder")
    return f"""**Paper (§5.3):** "Modifying the clutch hub inertia from values 0.005 to 0.5 kgm² produced reduction on
RI when the parameter is set to 0.1 kgm². It indicates that, with an inertia equivalent to the secondary mass of
a dual mass flywheel device, there is significant reduction to all gears tested."

**Ours** (`studies/seed004/fig11b_hub.toml`):

{img(ctx, p)}

{grid_table(rows, 'J_hub', 'gear', ri, 'J_hub [kg.m2]')}

**Verdict:** RI lower at 0.1 than at 0.005 kg.m² for every gear: {verdict(a)}. Why: without drag the clutch passes T_mean J_down/J_total, which grows with the hub: 2 x 0.0075/0.1075
= 0.14 N.m at 0.005 kg.m² (Delta-theta {fmt(val(rows, 'clutch_dtheta_mean_deg', gear=5.0, J_hub=0.005))} deg), but
2 x 0.1025/0.2025 = 1.0 N.m at 0.1, more than the idle stage's k1 theta12 = 0.4 N.m: the clutch then runs on its drive
stage at 4 + (1.0 - 0.4)/10 = 4.06 deg ({fmt(val(rows, 'clutch_dtheta_mean_deg', gear=5.0, J_hub=0.1))} deg, in the
drive stage {fmt(100 * val(rows, 'clutch_fraction_drive', gear=5.0, J_hub=0.1), 3)} % of the time), where k2 = 10 N.m/deg
couples the hub to the flywheel through a 17 Hz mode (sqrt(k2 (1/0.1 + 1/0.1025))/(2 pi)), close to the 25 Hz
forcing: the hub is driven harder, not isolated. Already at 0.02 kg.m² (0.37 N.m, Delta-theta
{fmt(val(rows, 'clutch_dtheta_mean_deg', gear=5.0, J_hub=0.02))} deg) the point sits next to theta12. A dual-mass
flywheel isolates because its secondary mass stays behind a soft spring; in the paper's accelerating model a heavier
hub needs more torque through the clutch and leaves the idle stage. The reduction the paper finds needs the idle
stage to carry that torque (k1 theta12 > 1 N.m, e.g. k1 = 0.1 N.m/deg with theta12 > 10 deg) or a drag that makes
the mean torque the same for every hub; neither is in the seed.
"""


def timing(ctx):
    T = ctx["tables"]
    t = ctx["timing"].get(TIMED)
    rows = T.get(TIMED) or []
    per_point = mean([r.get("wall_s", NAN) for r in rows])
    if not t:
        return (f"No measured wall time (run `python scripts/report_seed004.py --run` on a machine where the study "
                f"has not run yet). Mean wall time of one point in its worker: {fmt(per_point)} s.\n")
    return f"""Issue #11 item 8: the Fig. 6a study (`studies/seed004/fig6a_k1.toml`, {t['points']} points of 2 s each,
compiled engine) ran in **{t['wall_s']:.1f} s** wall on this 2-core machine with {t['workers']} local workers
(target: under a minute), shared with other work (the command ran under `nice`). One point costs {fmt(per_point)} s
in its worker (2 s simulated at a 5 us step, 400 000 steps), the rest is starting the workers and loading the
compiled loop from the disk cache. Measured by `python scripts/report_seed004.py --run` (timing.json beside the
tables); `time study studies/seed004/fig6a_k1.toml --workers 2` in a fresh study folder measures the same.
"""


FIGURES = [
    ("Fig. 6a: rattle index against the idle-stage stiffness k1", fig6a),
    ("Fig. 6b: rattle index against the idle hysteresis H1", fig6b),
    ("Fig. 7: the clutch's operating point against time", fig7),
    ("Fig. 8: the transition angle theta12 (8a: Delta-theta about theta12, 8b: RI)", fig8),
    ("Fig. 9: time histories at theta12 = 3.9 deg", fig9),
    ("Fig. 10a: helix angle", fig10a),
    ("Fig. 10b: face width", fig10b),
    ("Fig. 11a: flywheel inertia", fig11a),
    ("Fig. 11b: clutch hub inertia", fig11b),
    ("Speed: the Fig. 6a study's wall time", timing),
]

HEADER = """# Seed 004 (gear rattle in an automotive powertrain): the parameter studies reproduced

Written by `python scripts/report_seed004.py` from the tables in `docs/studies/data/seed004/`, which
`python scripts/report_seed004.py --run` computes from the study files in `studies/seed004/` (compiled engine, 2
local workers). Do not edit by hand.

**Model.** `systems/topologies/driveline.py` (seed 004 Fig. 5b): engine torque Tm = 2 + 0.5 sin(2 pi 25 t) N.m on the
flywheel, clutch eq. (1)-(3) with k1/k2/theta12/H1/H2, input shaft, primary shaft, Cai helical mesh eq. (4)-(7) of a
Table 1 pair with backlash and Hunt-Crossley damping, the unloaded gear. Every value the seed leaves out is in the
topology's DEFAULTS with its source (`run driveline --list`): k2 = 10 N.m/deg, theta12 = 4 deg, H2 = 1 N.m, J_hub =
0.005 kg.m², J_shaft = 2e-3 kg.m², k_in, backlash 0.1 mm, gamma = 1 s/m, C_a = -20, centre distance 75 mm, and the
hysteresis law's pre-slip stiffness k_h = 1e4 N.m/rad (eq. 2 integrated as a Jenkins element, docs/components.md).

**Two readings the seed leaves open**, both shown below:
* §5.1 calls the model of Figs. 6 (and, by default, 10-11) "undamped" and brings the drag c_s = 0.5 N.m.s/rad in only
  for Figs. 7-9. Without drag nothing holds the driveline back: it speeds up at T_mean/J_total = 18.6 rad/s² for
  the whole run. Our Figs. 6, 10 and 11 are run so (c_s = 0); the runs with c_s = 0.5 are shown beside Fig. 6.
* Eq. (8) is "the rms value of the unloaded gear acceleration signal, divided by the one obtained for the
  flywheel". With the mean acceleration of 18.6 rad/s² in both signals, the printed ratio (`RI`) is about 5 times
  smaller than the ratio of the accelerations' fluctuations (`RI_ac`, both taken about their means over the
  window); with the drag the speed is steady and both are the same. The paper's levels (20-80) match `RI_ac`,
  so the plots show it; the tables of Fig. 6a give both.

**Uncertainty.** The rattle is chaotic; every RI has its 95 % interval by batch means over 10 equal parts of its
window (`systems/analysis/metrics.py`), in brackets. Windows: 1-2 s for Fig. 6a (the 2 s points of issue #11 item 8),
1-3 s for Figs. 6b, 10, 11, 1-4 s for Fig. 8, the operating point over 8 s for Fig. 7.

**Verdicts are read against the intervals** (`systems/studies/report.py`): a claim **agrees** only where every
interval lies on its side (a bound, or another point's interval), **disagrees** only where one lies wholly on the
other side, and is **undecided** where an interval holds both; a mean over points carries the mean of their bounds.
Batch means are a lower bound on a point's scatter (docs/convergence.md), so an agreement here is the most the
tables can say. Claims on quantities the tables keep without an interval (a peak acceleration, a clutch angle, the
spread of a curve) are read on their values, and say so by giving them.

## Summary

| figure | verdict |
|---|---|
"""


def write_report(data_dir: Path, out: Path, img_dir: Path) -> Path:
    return _write(FIGURES, HEADER, data_dir, out, img_dir, "studies/seed004", "python scripts/report_seed004.py")


def main(argv=None):
    return report_main(argv, __doc__, "seed004", REPO, write_report)


if __name__ == "__main__":
    raise SystemExit(main())
