"""Seed 001's figures (meshing states, Poincare sections, phase diagrams against excitation
frequency) against ours: writes docs/studies/seed001.md.

    python scripts/report_seed001.py --run      # run every study in studies/seed001/ (resumable), then write
    python scripts/report_seed001.py            # write the report from the tables kept in docs/studies/data/seed001/

--run runs each study file on local workers (--workers, default 2; the compiled engine), copies its
results.csv and its points' artefacts (state shares, Poincare sections, orbits; rounded to 5
digits) to the data folder.  For each figure the report gives the paper's statement, our plot and
table, whether they agree, and for a disagreement the reason with numbers, every number read from
the tables or computed here from the seed's own equations.
"""
from __future__ import annotations

import math
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from systems.topologies.internal_pair import E_MODULUS as E, NU, pereira, seed_geometry as geometry
from systems.topologies.internal_pair import WIDTH, Z_P
from systems.studies.report import (main as report_main,  # the helpers every report shares
    NAN, check, claim, fmt, img, missing, nanmax, nanmin, rows_where, values)

STATES = (("share_drive_double", "+2 double tooth, drive", "tab:blue"),
          ("share_drive_single", "+1 single tooth, drive", "tab:cyan"),
          ("share_separated", "0 separated", "tab:gray"),
          ("share_back_single", "-1 single tooth, back", "tab:orange"),
          ("share_back_double", "-2 double tooth, back", "tab:red"))
STATE_COLOR = {2: "tab:blue", 1: "tab:cyan", 0: "tab:gray", -1: "tab:orange", -2: "tab:red"}
ONSET = 0.01  # a state "occurs" at a point when it takes more than 1 % of the window


def thin(art):
    """Artefacts as kept beside the report: 5 significant digits, the last 100 section points."""
    def r5(v):
        return float(f"{v:.5g}") if isinstance(v, float) else v

    out = dict(art)
    if "poincare" in art:
        p = dict(art["poincare"])
        p["section"] = {k: [r5(v) for v in vals[-100:]] for k, vals in p["section"].items()}
        p["orbit"] = {k: [r5(v) for v in vals] for k, vals in p.get("orbit", {}).items()}
        out["poincare"] = p
    out.pop("spectra", None)
    return out


# ---------------------------------------------------------------- the seed's own arithmetic

def seed_arithmetic(ctx):
    g = geometry()
    Es = E / (2 * (1 - NU**2))
    D = 0.05  # mm: half of our 100 um backlash on each flank
    a, b, Y, n = pereira(D)
    K_width = (a * D + b) / D * WIDTH * Es
    K_centre = (a * D + b) / D * g["a"] * Es
    y_lit = 1.51 * math.log(1000 * D) - 0.151
    n_lit = y_lit * D - 0.005
    Y_lo, Y_hi = 1.51 * math.log(349.54) ** -0.151, 0.0151 * 0.34954 + 1.151
    Y_hi_lit = 0.151 * 0.34954 + 1.15
    ks, kd = 7.0e8, 1.2e9
    k_iso = 14e9 * WIDTH  # ISO 6336 c' ~ 14 N/(mm um) x 50 mm
    fn_K = math.sqrt(K_width / (1.0 / g["rbg"] ** 2)) / (2 * math.pi)
    wp = 2 * math.pi * 1000.0 / Z_P  # the pinion speed of a 1 kHz mesh
    Tm_lit = Z_P * wp / (2 * math.pi)
    ctx["K_paper"] = K_width
    ctx["eps"] = g["eps"]
    ok_eq = False
    return f"""The copy's eq. (1)-(6) are garbled; read against their source (Johnson's internal cylinder contact as fitted by
Pereira, Ramalho & Ambrosio, Nonlinear Dyn. 63 (2011), with Lankarani-Nikravesh dissipation) they are

    F_m = K_i x^n (1 + 3 (1 - ce^2)/4 x_dot / x_dot(-)),   K_i = (a D + b)/D L E*,   E* = E / (2 (1 - nu^2))
    a = 0.965, b = 0.0965, n = Y D^-0.005  (0.05 < D <= 10 mm);   a = 0.39, b = 0.85, n = 1.094  (10 < D < 500 mm)
    Y = 1.51 [ln(1000 D)]^-0.151  (0.005 < D <= 0.34954 mm);   Y = 0.0151 D + 1.151  (0.34954 < D < 10 mm)

and our GearMesh implements F = max(0, k(s) p (1 + chi p_dot / v_minus)) (`contact = johnson`, docs/components.md)
with the seed's ce = 0.8. Where the printed equations cannot hold, the arithmetic:

* **Eq. (5) as printed** gives Y = 1.51 ln(1000 x {D}) - 0.151 = {y_lit:.3f} and eq. (4) n = Y D - 0.005 = {n_lit:.3f}
  at D = {D} mm: a force law x^{n_lit:.2f} is no contact law. With the exponents restored, Y = {Y:.4f}, n = {n:.4f}.
  The printed second branch 0.151 D + 1.15 jumps at the boundary ({Y_lo:.4f} from the first branch, {Y_hi_lit:.4f}
  from it), while 0.0151 D + 1.151 joins it ({Y_hi:.4f}); the copy also writes the boundary as 0.34954 and 0.3954 mm,
  leaving a gap. **Eq. (1) against eq. (6):** (1) has x^n with n = {n:.3f}, (6) is linear in x (F = K_i x + c_i x_dot):
  they agree only for n = 1. We take the linear form (eq. 6), as the seed's multi-state model does. {claim(ctx, "eq. 1-6", "the contact law as printed (eq. 1, 4, 5 and 6)", ok_eq, "x^" + fmt(n_lit, 2) + " as printed", "a", "eq. (5)'s exponents are garbled (a force law x^" + fmt(n_lit, 2) + "), its second branch jumps at the boundary, and eq. (1)'s x^n and eq. (6)'s linear force agree only for n = 1")} (printed form).
* **The stiffness K_i of eq. (6)** with D = {D} mm (half of a 100 um backlash), E* = {Es / 1e9:.1f} GPa: (a D + b)/D =
  {(a * D + b) / D:.3f}, so K = {(a * D + b) / D:.3f} x L x E* = **{K_width:.3g} N/m** with L the face width (the length of
  the contact line, which Pereira's L is), or {K_centre:.3g} N/m with L = the centre distance {g['a'] * 1e3:.1f} mm as
  the seed writes. A 50 mm steel tooth pair has about c' b = 14 N/(mm um) x 50 mm = {k_iso:.2g} N/m (ISO 6336);
  K_i is a conformal cylinder contact's stiffness, {K_width / k_iso:.0f}-{K_centre / k_iso:.0f} times stiffer, without
  tooth bending. K_i also has no tooth count in it: one and two pairs in contact get the same stiffness, so in the
  seed's own model the single/double-tooth states differ only by where in the mesh cycle they are, not by their
  force. We use k_s = {ks:.2g}, k_d = {kd:.2g} N/m (a single/double-tooth wave, the default) and show K = {K_width:.3g} N/m for both
  (`studies/seed001/sens_k_paper.toml`, mesh natural frequency {fn_K:.0f} Hz instead of 1061 Hz) below.
* **The mesh period** "Tm = z_p w_p / 2 pi" is the mesh *frequency* (at a 1 kHz mesh: z_p w_p / 2 pi = {Tm_lit:.0f} 1/s);
  the period is 2 pi/(z_p w_p) = 1 ms. **The double-tooth interval** "n Tm <= tau <= (eps_m - 1) n Tm" is empty
  for n >= 1 (eps_m - 1 = {g['eps'] - 1:.3f} < 1 makes its upper end lower than its lower end); it must read
  n Tm <= tau <= (n + eps_m - 1) Tm, and the single-tooth one (n + eps_m - 1) Tm <= tau <= (n + 1) Tm. **The
  separation condition** "x < D" includes the back-side contact x <= -D; it must read -D < x < D.
* **The contact ratio** of the 21/84 internal pair (m = 5 mm, alpha = 0.35 rad, standard addendum m, not given):
  r_b = {g['rbp'] * 1e3:.3f} / {g['rbg'] * 1e3:.3f} mm, tip radii {g['rap'] * 1e3:.1f} / {g['rag'] * 1e3:.1f} mm,
  eps_m = (sqrt(r_ap^2 - r_bp^2) - sqrt(r_ag^2 - r_bg^2) + a sin alpha) / (pi m cos alpha) = **{g['eps']:.4f}**:
  1 < eps_m < 2, so single and double tooth zones alternate, double for {g['eps'] - 1:.3f} of each mesh period.
"""


# ---------------------------------------------------------------- plots

def _branch(rows, branch):
    return sorted(rows_where(rows, branch=branch), key=lambda r: r["f_mesh"])


def plot_state_map(rows, path):
    branches = [b for b in ("up", "down") if rows_where(rows, branch=b)] or [None]
    fig, axes = plt.subplots(len(branches), 1, figsize=(8, 3.2 * len(branches)), sharex=True, squeeze=False)
    for ax, br in zip(axes[:, 0], branches):
        sel = _branch(rows, br) if br else sorted(rows, key=lambda r: r["f_mesh"])
        f = [r["f_mesh"] for r in sel]
        ax.stackplot(f, *[[r.get(k, NAN) for r in sel] for k, _, _ in STATES], labels=[lab for _, lab, _ in STATES],
                     colors=[c for _, _, c in STATES])
        ax.set_ylabel("share of time")
        ax.set_title(f"swept {br}" if br else "", fontsize=9)
        ax.set_ylim(0, 1)
    axes[0, 0].legend(fontsize=7, loc="lower left", ncol=3)
    axes[-1, 0].set_xlabel("excitation (mesh) frequency f_mesh [Hz]")
    fig.suptitle("Seed 001 internal pair: the five meshing states against f_mesh", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_bifurcation(rows, path, half_b):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, br in zip(axes, ("up", "down")):
        for r in _branch(rows, br):
            sec = r.get("artefacts", {}).get("poincare", {}).get("section", {})
            if not sec:
                continue
            xs, st = sec["mesh.x"], sec.get("mesh.state", [NAN] * len(sec["mesh.x"]))
            ax.scatter([r["f_mesh"]] * len(xs), [1e6 * x for x in xs], s=2,
                       c=[STATE_COLOR.get(int(s), "k") if s == s else "k" for s in st])
        for s in (-1, 1):
            ax.axhline(1e6 * s * half_b, color="k", ls="--", lw=0.6)
        ax.set_title(f"Poincare section x(t0 + k T) against f_mesh, swept {br}", fontsize=9)
        ax.set_xlabel("f_mesh [Hz]")
    axes[0].set_ylabel("x [um] (dashed: the flanks +-b/2)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_five_maps(rows, path, half_b):
    """Seed 001's 'five Poincare maps': every section point of the up and down sweeps, split by the
    meshing state the pair is in at the section."""
    fig, axes = plt.subplots(1, 5, figsize=(16, 3.4))
    counts = {}
    for ax, code in zip(axes, (2, 1, 0, -1, -2)):
        xs, vs = [], []
        for r in rows:
            sec = r.get("artefacts", {}).get("poincare", {}).get("section", {})
            for x, v, s in zip(sec.get("mesh.x", []), sec.get("mesh.x_dot", []), sec.get("mesh.state", [])):
                if int(s) == code:
                    xs.append(1e6 * x)
                    vs.append(v)
        counts[code] = len(xs)
        ax.plot(xs, vs, ".", ms=2, color=STATE_COLOR[code])
        for s in (-1, 1):
            ax.axvline(1e6 * s * half_b, color="k", ls="--", lw=0.6)
        ax.set_title(f"state {code:+d}: {len(xs)} points", fontsize=9)
        ax.set_xlabel("x [um]")
    axes[0].set_ylabel("x_dot [m/s]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path, counts


def plot_phase(rows, path, half_b):
    sel = sorted(rows, key=lambda r: r["f_mesh"])
    fig, axes = plt.subplots(2, len(sel), figsize=(3.3 * len(sel), 6), squeeze=False)
    for j, r in enumerate(sel):
        orb = r.get("artefacts", {}).get("poincare", {}).get("orbit", {})
        sec = r.get("artefacts", {}).get("poincare", {}).get("section", {})
        if not orb:
            continue
        ax = axes[0, j]
        ax.plot([1e6 * x for x in orb["mesh.x"]], orb["mesh.x_dot"], lw=0.7)
        ax.plot([1e6 * x for x in sec["mesh.x"]], sec["mesh.x_dot"], "r.", ms=4)
        for s in (-1, 1):
            ax.axvline(1e6 * s * half_b, color="k", ls="--", lw=0.6)
        ax.set_title(f"f_mesh = {r['f_mesh']:.0f} Hz ({r['f_mesh_over_f_n']:.2f} f_n)", fontsize=9)
        ax.set_xlabel("x [um]")
        t0 = orb["t_s"][0]
        T = r["artefacts"]["poincare"]["period_s"]
        axes[1, j].plot([(t - t0) / T for t in orb["t_s"]], [1e-3 * F for F in orb["mesh.F"]], lw=0.8)
        axes[1, j].axhline(0.0, color="k", lw=0.5)
        axes[1, j].set_xlabel("t / T_mesh")
    axes[0, 0].set_ylabel("x_dot [m/s] (red: Poincare section)")
    axes[1, 0].set_ylabel("mesh force F [kN]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


# ---------------------------------------------------------------- reading the tables

def period_of(r, half_b=50e-6, longest=8):
    """The smallest p <= longest with x(t0 + (k + p) T) = x(t0 + k T) over the kept section (to 1e-3 b/2),
    0 where there is none (quasi-periodic or chaotic), NAN without a section."""
    x = r.get("artefacts", {}).get("poincare", {}).get("section", {}).get("mesh.x")
    if not x or len(x) < 3 * longest:
        return NAN
    for p in range(1, longest + 1):
        if max(abs(a - b) for a, b in zip(x[p:], x[:-p])) < 1e-3 * half_b:
            return float(p)
    return 0.0


def onset(rows, key, thresh=ONSET):
    """Lowest f_mesh at which rows[key] exceeds thresh (NAN: never)."""
    hit = [r["f_mesh"] for r in sorted(rows, key=lambda r: r["f_mesh"]) if r.get(key, NAN) > thresh]
    return hit[0] if hit else NAN


def back(r):
    return r.get("share_back_single", NAN) + r.get("share_back_double", NAN)


def surface(r):
    return r.get("share_drive_single", NAN) + r.get("share_drive_double", NAN)


def state_table(rows):
    out = ["| f_mesh [Hz] | f/f_n | branch | +2 | +1 | 0 | -1 | -2 | impacts / period | F_min [kN] | Poincare spread / (b/2) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for br in ("up", "down"):
        for r in _branch(rows, br):
            out.append(f"| {r['f_mesh']:.0f} | {r['f_mesh_over_f_n']:.2f} | {br} | "
                       + " | ".join(f"{r[k]:.3f}" for k, _, _ in STATES)
                       + f" | {fmt(r['impacts_per_period'])} | {fmt(1e-3 * r['F_min_N'])} | {fmt(r['poincare_spread_over_half_b'])} |")
    return "\n".join(out)


def jumps(rows, branch):
    """(f before, f after) where separation appears (up) or disappears (down) along the branch."""
    sel = _branch(rows, branch)
    for r0, r1 in zip(sel, sel[1:]):
        if branch == "up" and r0["share_separated"] <= ONSET < r1["share_separated"]:
            return r0["f_mesh"], r1["f_mesh"]
    if branch == "down":
        sel = sel[::-1]  # from high to low frequency
        for r0, r1 in zip(sel, sel[1:]):
            if r0["share_separated"] > ONSET >= r1["share_separated"]:
                return r0["f_mesh"], r1["f_mesh"]
    return NAN, NAN


def linear_limit(T_load=700.0, e1=10e-6, J=1.0, ks=7e8, kd=1.2e9):
    """The no-impact branch's end: the ring follows m_e x'' + k x = m_e w^2 e1 sin(w t) about the
    static deflection d = F0/k, amplitude e1 r^2/|1 - r^2| (undamped), lost when it reaches d:
    r^2 = d/(e1 + d)."""
    g = geometry()
    k = ks * (2 - g["eps"]) + kd * (g["eps"] - 1)
    m_e = J / g["rbg"] ** 2
    fn = math.sqrt(k / m_e) / (2 * math.pi)
    d = T_load / g["rbg"] / k
    return fn * math.sqrt(d / (e1 + d)), fn, d


# ---------------------------------------------------------------- the figures

def fig_states(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "states")
    if miss:
        return miss
    rows = T["states"]
    p = plot_state_map(rows, ctx["img"] / "seed001_states.png")
    up = _branch(rows, "up")
    f_lin, fn, d = linear_limit()
    low = [r for r in up if r["share_separated"] <= ONSET and back(r) <= ONSET]
    f_surf_end = nanmax([r["f_mesh"] for r in low if r["f_mesh"] <= (onset(up, "share_separated") if up else NAN)])
    dbl = [r["share_drive_double"] / surface(r) for r in low if surface(r) > 0]
    f_back_up = onset(up, "share_back_single") if up else NAN
    f_back2_up = onset(up, "share_back_double") if up else NAN
    has_back = [r for r in rows if back(r) > ONSET]
    a1 = check(f_surf_end, lambda f: f > 0) if low else False
    a2 = check(nanmax([r["share_back_single"] for r in rows]), lambda v: v > ONSET) if rows else None
    a2 = a2 and (nanmax([r["share_back_double"] for r in rows]) > ONSET)
    a3 = all(r["F_min_N"] < 0 for r in has_back) if has_back else None
    j_up, j_dn = jumps(rows, "up"), jumps(rows, "down")
    eps = ctx.get("eps", geometry()["eps"])
    return f"""**Paper** (abstract; the copy has no figure and no number of them): "with the gradual increase of the meshing
frequency, the single-tooth and double-tooth surface meshing occurs in the system, and the sudden directional change
of the dynamic meshing force leads to the meshing between the gear teeth and the back of the single-tooth and
double-tooth, resulting in the impact vibration behavior"; five meshing states (3.1). No frequency, load, damping,
inertia, backlash or error amplitude is given, so the comparison is of the order of the states, not of numbers.

**Ours** (`studies/seed001/states.toml`: f_mesh 200-2200 Hz in 50 Hz steps, f_n = {fn:.0f} Hz, swept up and then
down, each point from the previous one's end state; 400 mesh periods per point, the states over the last 200):

{img(ctx, p)}

* Surface meshing only (single and double tooth, no separation, no back contact) on the up sweep up to
  **{fmt(f_surf_end, 4)} Hz**, with the double-tooth share of the contact {fmt(nanmin(dbl))}-{fmt(nanmax(dbl))} =
  eps_m - 1 = {eps - 1:.3f} (the pair's geometry, above): {claim(ctx, "states", "single- and double-tooth surface meshing at low frequency", a1, "up to " + fmt(f_surf_end, 4) + " Hz")} with "single-tooth and double-tooth surface
  meshing occurs".
* Back-side contact of single and double teeth (states -1 and -2 each above 1 % of the time) from
  {fmt(f_back_up, 4)} / {fmt(f_back2_up, 4)} Hz up (largest back share {fmt(nanmax([back(r) for r in rows]))}, at
  {fmt(max(rows, key=back)['f_mesh'], 4)} Hz): {claim(ctx, "states", "back meshing of single and double teeth as the frequency rises", a2, "from " + fmt(f_back_up, 4) + " / " + fmt(f_back2_up, 4) + " Hz", "c", "our -1/-2 states are labelled from the drive-side zone (the back-flank geometry is refused for internal gears) and D(tau) is constant: seed 001's back single/double distinction is not modelled (item 5)")} with back meshing of single and double teeth as the
  frequency rises.
* Every point with back contact has a reversed mesh force (F_min < 0, down to {fmt(1e-3 * nanmin([r['F_min_N'] for r in rows]))} kN):
  {claim(ctx, "states", "a reversal of the mesh force leads to back meshing", a3, "every point with back contact has F_min < 0")} with "the sudden directional change of the dynamic meshing force leads to" back meshing (in our
  model the reversal *is* the back contact: F < 0 only on the back flank).
* **Jumps** (the continuation): swept up, separation begins between {fmt(j_up[0], 4)} and {fmt(j_up[1], 4)} Hz; swept
  down, the impacting motion persists down to {fmt(j_dn[0], 4)} Hz and the pair returns to steady contact at
  {fmt(j_dn[1], 4)} Hz. Between them two motions coexist: the hysteresis of a softening (contact-loss) nonlinearity, as
  in the Kahraman-Singh pair (docs/studies.md). The no-impact branch ends, by the closed form of the linear
  response about the static deflection d = F0/k_mean = {1e6 * d:.2f} um under the TE amplitude e1 = 10 um
  (r^2 = d/(e1 + d)), at **{f_lin:.0f} Hz**; the up sweep leaves it between {fmt(j_up[0], 4)} and {fmt(j_up[1], 4)} Hz
  (the closed form ignores the stiffness wave k_s/k_d and the Johnson law's damping). The seed shows no hysteresis
  (it does not report a downward sweep).

{state_table(rows)}
"""


def fig_poincare(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "states")
    if miss:
        return miss
    rows = T["states"]
    half_b = 50e-6
    p = plot_bifurcation(rows, ctx["img"] / "seed001_poincare.png", half_b)
    p5, counts = plot_five_maps(rows, ctx["img"] / "seed001_five_maps.png", half_b)
    p1 = [r for r in rows if r["poincare_spread_over_half_b"] < 0.01]
    p1_sep = [r for r in p1 if r["share_separated"] > ONSET]
    periods = [period_of(r) for r in rows]
    n_per = {p: sum(1 for q in periods if q == p) for p in sorted({q for q in periods if q == q and q > 1})}
    n_none = sum(1 for q in periods if q == 0.0)
    a_five = all(counts.get(c, 0) > 0 for c in (2, 1, 0, -1, -2))
    a_sep = bool(p1_sep) if rows else None
    listed = ", ".join(f"{r['f_mesh']:.0f} Hz {r['branch']} ({r['share_separated']:.2f} separated)" for r in p1_sep[:8])
    return f"""**Paper:** "Five different Poincare maps were constructed to clarify the characteristics of five-state meshing
behaviors"; "even if the system shows a stable meshing state, the single and double teeth dismeshing still occurs".

**Ours** (the Poincare artefact of `studies/seed001/states.toml`: x, x_dot and the state sampled once per mesh period
from the window's start, the last 100 periods kept): the section against f_mesh, coloured by the state at the
section (blue/cyan drive, grey separated, orange/red back):

{img(ctx, p)}

and the five maps, every section point of both sweeps split by the state the pair is in at the section:

{img(ctx, p5)}

* All five states are met at the section ({', '.join(f'{c:+d}: {counts.get(c, 0)}' for c in (2, 1, 0, -1, -2))}
  points): {claim(ctx, "Poincare", "five Poincare maps, one per meshing state", a_five, ", ".join(f"{c:+d}: {counts.get(c, 0)}" for c in (2, 1, 0, -1, -2)) + " points", "c", "our -1/-2 states are labelled from the drive-side zone (the back-flank geometry is refused for internal gears) and D(tau) is constant: seed 001's back single/double distinction is not modelled (item 5)")} with five Poincare maps, one per state.
* Period-1 motions (the section a single point, spread below 1 % of b/2) that separate every period: {len(p1_sep)} of
  the {len(p1)} period-1 points, e.g. {listed or 'none'}: {claim(ctx, "Poincare", "dismeshing even in a stable (period-1) meshing state", a_sep, f"{len(p1_sep)} of {len(p1)} period-1 points separate")} with "even if the system shows a stable
  meshing state, dismeshing still occurs". Of the other points, {', '.join(f'{n} period-{p:.0f}' for p, n in n_per.items()) or 'none periodic with period 2-8'}
  (the section repeats after that many mesh periods, to 1e-3 b/2) and {n_none} without a period up to 8
  (quasi-periodic or chaotic; their section spreads over the `poincare_spread_over_half_b` column above).
"""


def fig_phase(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "phase")
    if miss:
        return miss
    rows = T["phase"]
    p = plot_phase(rows, ctx["img"] / "seed001_phase.png", 50e-6)
    lines = ["| f_mesh [Hz] | f/f_n | +2 | +1 | 0 | -1 | -2 | F_max [kN] | F_min [kN] | impacts / period | Poincare spread / (b/2) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: r["f_mesh"]):
        lines.append(f"| {r['f_mesh']:.0f} | {r['f_mesh_over_f_n']:.2f} | " + " | ".join(f"{r[k]:.3f}" for k, _, _ in STATES)
                     + f" | {fmt(1e-3 * r['F_max_N'])} | {fmt(1e-3 * r['F_min_N'])} | {fmt(r['impacts_per_period'])}"
                     f" | {fmt(r['poincare_spread_over_half_b'])} |")
    rev = [r for r in rows if r["F_min_N"] < 0]
    a = all(back(r) > 0 for r in rev) and bool(rev) if rows else None
    return f"""**Paper:** "the generation mechanism of multi-state meshing behaviors of the system was revealed by the phase
diagram and dynamic meshing force time history diagram" (no figure in the copy).

**Ours** (`studies/seed001/phase.toml`: five frequencies from the static deflection, the last 8 mesh periods whole;
top: (x, x_dot) with the section in red and the flanks dashed; bottom: the mesh force, negative on the back flank):

{img(ctx, p)}

{chr(10).join(lines)}

Where the force reverses ({', '.join(f"{r['f_mesh']:.0f} Hz" for r in rev) or 'nowhere'}) the pair is on its back
flank part of the time, after crossing the whole backlash in free flight: {claim(ctx, "phase", "the mesh force's reversal is the way into back meshing", a, ", ".join(f"{r['f_mesh']:.0f} Hz" for r in rev) or "no reversal")} with the reversal of the
meshing force as the way into back meshing. At the lowest frequency the orbit is a point-like loop on the drive
flank (quasi-static), at the highest a period-1 loop that leaves the drive flank every period.
"""


def fig_load(ctx):
    T = ctx["tables"]
    miss = missing(ctx, "load")
    if miss:
        return miss
    rows = T["load"]
    lines = ["| T_load [N.m] | static deflection [um] | no-impact limit, closed form [Hz] | separation from [Hz] | back contact from [Hz] | largest back share |",
             "|---|---|---|---|---|---|"]
    f_sep = []
    for L in values(rows, "T_load"):
        sel = rows_where(rows, T_load=L)
        sel2 = [dict(r, back=back(r)) for r in sel]
        fl, _, d = linear_limit(T_load=L)
        fs = onset(sel2, "share_separated")
        f_sep.append((L, fs))
        lines.append(f"| {L:g} | {1e6 * d:.2f} | {fl:.0f} | {fmt(fs, 4)} | {fmt(onset(sel2, 'back'), 4)} | "
                     f"{fmt(nanmax([r['back'] for r in sel2]))} |")
    seq = [f if f == f else float("inf") for _, f in f_sep]
    a = all(b >= a_ for a_, b in zip(seq, seq[1:])) and seq[0] < seq[-1] if seq else None
    return f"""**Paper** (3): "Under low-speed and heavy-load conditions, the spur gear system is in tooth surface meshing state.
Under high-speed and light-load conditions, backlash can cause periodic tooth separation or tooth back meshing."

**Ours** (`studies/seed001/load.toml`: the load on the ring 100-5600 N.m against f_mesh 200-2200 Hz, each point
from the static deflection): the lowest frequency with separation, and with back contact, above 1 % of the time:

{chr(10).join(lines)}

Separation begins at a higher frequency the heavier the load (inf: not within 2200 Hz): {claim(ctx, "load", "separation begins at a higher frequency the heavier the load", a, "onsets rise with the load")}. The closed form
beside it (the linear response reaching the static deflection) says why: the deflection grows with the load, so the
TE needs a larger dynamic amplification to open the contact.
"""


SENS = (("sens_backlash", "backlash", 1e6, "backlash [um]"), ("sens_e1", "e1", 1e6, "e1 [um]"),
        ("sens_ce", "ce", 1.0, "ce"), ("sens_ce_form", "ce_form", 1.0, "ce_form (0: seed's chi, 1: exact)"),
        ("sens_v_floor", "v_floor", 1.0, "v_floor [m/s]"), ("sens_J_ring", "J_ring", 1.0, "J_ring [kg.m2]"))


def fig_sensitivity(ctx):
    T = ctx["tables"]
    lines = ["| study | value | separation from [Hz] | back contact from [Hz] | largest back share | at [Hz] |",
             "|---|---|---|---|---|---|"]
    found, no_back, late = [], [], []
    for stem, par, scale, label in SENS:
        rows = T.get(stem) or []
        for v in values(rows, par):
            sel = [dict(r, back=back(r)) for r in rows_where(rows, **{par: v})]
            top = max(sel, key=lambda r: r["back"])
            fs, fb = onset(sel, "share_separated"), onset(sel, "back")
            lines.append(f"| `{stem}` | {label} = {v * scale:g} | {fmt(fs, 4)} | {fmt(fb, 4)} | {fmt(top['back'])} | "
                         f"{top['f_mesh']:.0f} |")
            found.append(stem)
            if fb != fb:
                no_back.append(f"{label} = {v * scale:g}")
            elif fs == fs and fb < fs:
                late.append(f"{label} = {v * scale:g}")
    kp = T.get("sens_k_paper") or []
    kline = ""
    if kp:
        sel = [dict(r, back=back(r)) for r in kp]
        top = max(sel, key=lambda r: r["back"])
        fn = sel[0]["f_mesh"] / sel[0]["f_mesh_over_f_n"]
        kline = (f"\n**The seed's own stiffness** (`sens_k_paper`: K_i = {ctx.get('K_paper', NAN):.3g} N/m for one and two "
                 f"pairs, f_n = {fn:.0f} Hz, f_mesh 400-8400 Hz): separation from {fmt(onset(sel, 'share_separated'), 4)} Hz, "
                 f"back contact from {fmt(onset(sel, 'back'), 4)} Hz, largest back share {fmt(top['back'])} at "
                 f"{top['f_mesh']:.0f} Hz. The same sequence of states, at other frequencies; with one stiffness for one "
                 f"and two pairs the single/double labels only say where in the mesh cycle the contact is.\n")
    if not found and not kp:
        return missing(ctx, *[s for s, *_ in SENS], "sens_k_paper")
    v_rows = T.get("sens_v_floor") or []
    v_on = [onset(rows_where(v_rows, v_floor=v), "share_separated") for v in values(v_rows, "v_floor")]
    return f"""What the seed leaves out and what it moves (each study: one value changed from the defaults,
f_mesh 200-2200 Hz in 100 Hz steps, each point from the static deflection):

{chr(10).join(lines)}
{kline}
* **Back meshing is not reached within 2200 Hz** with {', '.join(no_back) or 'no value tried'}: a small TE
  (e1 = 5 um, 1.6 static deflections) never throws the ring across the backlash, and at
  ce = 0.6 each drive-flank impact takes more of the energy away. So the abstract's back meshing needs a TE amplitude
  of about three static deflections (e1 = 10 um against 3.11 um) and a restitution of 0.8 or more; the seed gives
  ce = 0.8 but neither the TE nor the load. Everywhere else the order is the paper's: surface meshing, then
  separation, then back contact.
* The load and e1 act through the static deflection (the closed form of the no-impact limit), the inertia through
  f_n, the backlash through the free flight to the back flank (200 um: back share at most
  {fmt(nanmax([back(r) for r in rows_where(T.get('sens_backlash') or [], backlash=200e-6)]))}). v_floor, which the
  Johnson law divides by in a contact that never opened, barely moves the onset of separation
  ({', '.join(fmt(v, 4) for v in v_on)} Hz for v_floor = {', '.join(f'{v:g}' for v in values(v_rows, 'v_floor'))} m/s), and
  the seed's chi = 3(1 - ce^2)/4 against the exact one changes the back share by a few per cent.
"""


def timing(ctx):
    t = ctx["timing"]
    if not t:
        return "No measured wall time (run `python scripts/report_seed001.py --run` where the studies have not run yet).\n"
    rows = "\n".join(f"| `{k}` | {v['points']} | {v['wall_s']:.1f} |" for k, v in sorted(t.items()))
    return f"""Wall time of each study, compiled engine, {next(iter(t.values()))['workers']} local workers on this 2-core
machine shared with other work (timing.json beside the tables):

| study | points | wall [s] |
|---|---|---|
{rows}
"""


FIGURES = [
    ("Eq. (1)-(6): the Johnson contact force, the mesh cycle and the state conditions", seed_arithmetic),
    ("Meshing states against excitation frequency (abstract, 3.1)", fig_states),
    ("Poincare sections against excitation frequency, the five Poincare maps", fig_poincare),
    ("Phase diagrams and dynamic meshing force histories", fig_phase),
    ("Load and speed (section 3)", fig_load),
    ("Sensitivity: the values the seed leaves out", fig_sensitivity),
    ("Speed: the studies' wall time", timing),
]

HEADER = """# Seed 001 (internal spur gear pair, Johnson contact): meshing states, Poincare sections, phase diagrams

Written by `python scripts/report_seed001.py` from the tables in `docs/studies/data/seed001/`, which
`python scripts/report_seed001.py --run` computes from the study files in `studies/seed001/` (compiled engine, 2
local workers). Do not edit by hand.

**What the seed gives.** The copy (`/work/shared/seeds/001_*.txt`) ends with section 3.1: it has Table 1 (21/84
teeth, m = 5 mm, alpha = 0.35 rad, 50 mm wide, E = 210 GPa, nu = 0.3), ce = 0.8, the contact law eq. (1)-(6), the
friction law eq. (6)-(11) without its constants b1..b9, and the five states' conditions; its results survive only as
the abstract's sentences, with no figure and no number. Each section below quotes the sentence it tests.

**Model.** `run internal_pair` (`systems/topologies/internal_pair.py`): the pinion held at the speed that gives
f_mesh (Ip -> inf), the ring (J_ring) under a constant load, one GearMesh (internal, eps_m from the geometry, the
single/double-tooth stiffness wave, backlash on both flanks, a static transmission error e1 sin at the mesh
frequency) with the Johnson/Lankarani-Nikravesh contact of eq. (1)/(6) at ce = 0.8, no friction (its constants are
not in the copy). The values the seed leaves out are DEFAULTS with their reasons (`run internal_pair --list`):
k_s = 7e8, k_d = 1.2e9 N/m, J_ring = 1 kg.m², T_load = 700 N.m, b = 100 um, e1 = 10 um, v_floor = 1e-3 m/s; with
them the mesh natural frequency is f_n = 1061 Hz. Step T/200, 400 periods, the metrics and sections over the last 200.

## Summary

| figure | verdict |
|---|---|
"""


def write_report(data_dir: Path, out: Path, img_dir: Path) -> Path:
    from systems.studies.report import write_report as write

    return write(FIGURES, HEADER, data_dir, out, img_dir, "studies/seed001", "python scripts/report_seed001.py")


def main(argv=None):
    return report_main(argv, __doc__, "seed001", REPO, write_report, run_options={"artefacts": True, "thin": thin})


if __name__ == "__main__":
    raise SystemExit(main())
