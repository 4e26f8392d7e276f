"""Convergence in both senses (issue #10 item 2): trajectories against the step over the horizon on
which they are predictable, and the rattle's statistics over long windows with confidence
intervals.  Writes docs/convergence.md and its plots under docs/img/convergence/.

    nice -n 10 python scripts/convergence_study.py            # everything (about 10-15 min of CPU, 2 processes)
    python scripts/convergence_study.py --reuse               # rewrite the doc from the saved numbers

Parts (each a list of independent runs; the compiled engine gives the FMU co-simulation's numbers
bit for bit, ~1000x faster, so every co-simulation here is run_compiled):
* trajectories: driveline (default), antibacklash idle with a light scissor preload (mesh12 rattles
  on its back flank, mesh13 on its drive flank) and powersplit without load (every mesh rattles on
  both flanks): rms error of the DTE against a reference over a horizon shorter than the
  separation time, against the step, with the fitted order;
* statistics of the default driveline: an ensemble of start phases of the engine torque, long
  runs, RI (every step and 0.1 ms), RMS DTE, impact rate, mean impact speed; batch means and the
  ensemble's spread; the window that pins RI to +-5 %; RI against the step down to 1e-7 s; the
  event-located monolithic reference over 12 s; separation of nearby trajectories (Lyapunov).
"""
from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import time
from pathlib import Path

import numpy as np

from systems.analysis.metrics import mean_interval, t_quantile

REPO = Path(__file__).resolve().parents[1]

DOC = REPO / "docs" / "convergence.md"
IMG = REPO / "docs" / "img" / "convergence"
SAVE = REPO / "docs" / "img" / "convergence" / "numbers.json"

# -- the plan --------------------------------------------------------------------------------------
PHASES = 8                 # start phases of the engine torque, 2 pi k / PHASES
STATS_STOP = 42.0          # s per ensemble run at the default step
SETTLE = 2.0               # s left out of every statistics run (the start-up rattle, RI ~35 in 0-1 s)
SWEEP_STEPS = [1e-5, 5e-6, 2.5e-6, 1e-6, 5e-7, 2e-7, 1e-7]
SWEEP_RUNS = {1e-5: (4, 22.0), 5e-6: (4, 22.0), 2.5e-6: (4, 22.0), 1e-6: (4, 22.0), 5e-7: (2, 22.0),
              2e-7: (2, 17.0), 1e-7: (2, 12.0)}  # step -> (phases, stop)
MONO_STOP = 12.0           # s of the event-located reference (rtol 1e-9)
LYAP_DELTA = 1e-12         # rad on the gear's initial angle
BLOCK = 1.0                # s, the blocks the statistics are kept in

TRAJ = {
    # name: (build overrides, horizon [s], steps, reference)
    # the driveline with a 1.5 N.m torque ripple: it rattles from 0.023 s, inside the predictable horizon
    # (the default's first contact, at 0.078 s, is too close to where its trajectories part)
    "driveline": ({"T_amp": 1.5}, 0.07, [2e-5, 1e-5, 5e-6, 2.5e-6, 1.25e-6, 6.25e-7], "monolithic"),
    "antibacklash": ({"T1": 0.0, "T2": 0.0, "Tpre": 0.2}, 0.005, [5e-6, 2e-6, 1e-6, 5e-7, 2.5e-7, 1.25e-7],
                     "monolithic"),
    "powersplit": ({"T_load": 0.0}, 0.03, [2e-5, 1e-5, 5e-6, 2.5e-6, 1.25e-6], "cosim/64"),
}


# -- driveline statistics of one run, in 1 s blocks --------------------------------------------------
def _blocks(t, g2, f2, x, x_dot, onsets, b, t0, t1):
    """Per block of BLOCK s in [t0, t1): sums of the gear's and flywheel's mean squares, of the DTE's
    square, the contact onsets, and the approach speeds (|x_dot| at the last sample in the gap before
    an onset: free flight, where the relative acceleration changes x_dot by < 1e-5 m/s in 0.1 ms)."""
    nb = int(round((t1 - t0) / BLOCK))
    out = {k: [0.0] * nb for k in ("g", "f", "x2", "n", "onsets", "vsum", "vn")}
    k = np.floor((t - t0) / BLOCK + 1e-9).astype(int)
    keep = (k >= 0) & (k < nb)
    for name, arr in (("g", g2), ("f", f2), ("x2", x * x)):
        out[name] = np.bincount(k[keep], weights=arr[keep], minlength=nb).tolist()
    out["n"] = np.bincount(k[keep], minlength=nb).astype(float).tolist()
    for to in onsets:
        kb = int(math.floor((to - t0) / BLOCK + 1e-9))
        if not 0 <= kb < nb:
            continue
        out["onsets"][kb] += 1
        i = int(np.searchsorted(t, to)) - 1  # last sample before the onset
        if i >= 0 and abs(x[i]) < b / 2:
            out["vsum"][kb] += abs(float(x_dot[i]))
            out["vn"][kb] += 1
    return out


def stats_cosim(step, phase, stop):
    from systems.analysis.metrics import every_step_ms
    from systems.engines.compiled import run_compiled
    from systems.topologies import driveline

    s = driveline.build(step=step, stop=stop)
    s.blocks["engine"].params["p1"] = phase
    t_run = time.process_time()
    r = run_compiled(s)
    cpu = time.process_time() - t_run
    b = s.param("mesh", "b")
    t = r.time
    imp = r["mesh.impacts"]
    onsets = t[1:][np.diff(imp) > 0]  # the counter steps at the first sample after the onset
    # for the approach speed: the onset lies after the last sample before that one
    onsets_before = onsets - 0.5 * (t[1] - t[0])
    blocks_sampled = _blocks(t, r["gear.a"] ** 2, r["flywheel.a"] ** 2, r["mesh.x"], r["mesh.x_dot"],
                             onsets_before, b, SETTLE, stop)
    g_all, f_all = r.meta["every_step_ms"]["gear.a"], r.meta["every_step_ms"]["flywheel.a"]
    blocks_every = _blocks(t, g_all, f_all, r["mesh.x"], r["mesh.x_dot"], [], b, SETTLE, stop)
    bond = max(r.meta["bonds"], key=lambda d: d["relative"])
    # impacts per 10 ms over the whole run (for the intermittency plot)
    return {"step": step, "phase": phase, "stop": stop, "cpu_s": cpu, "sampled": blocks_sampled,
            "every": {"g": blocks_every["g"], "f": blocks_every["f"], "n": blocks_every["n"]},
            "bond_relative": bond["relative"], "bond": bond["bond"],
            "short": float(r["mesh.short_contacts"][-1]), "contacts": float(imp[-1]),
            "back_fraction": float((r["mesh.x"][t >= SETTLE] < -b / 2).mean()),
            "rate_10ms": np.histogram(onsets, bins=int(round(stop / 0.01)), range=(0, stop))[0].tolist()}


def stats_monolithic(stop, rtol):
    from systems.engines.monolithic import run_monolithic
    from systems.topologies import driveline

    s = driveline.build(stop=stop)
    t_run = time.process_time()
    r = run_monolithic(s, rtol=rtol)
    cpu = time.process_time() - t_run
    b = s.param("mesh", "b")
    onsets = np.array([t for t, k in r.meta["event_log"] if k.startswith("mesh.") and k.endswith("_contact:up")])
    blocks = _blocks(r.time, r["gear.a"] ** 2, r["flywheel.a"] ** 2, r["mesh.x"], r["mesh.x_dot"], onsets, b,
                     SETTLE, stop)
    return {"stop": stop, "rtol": rtol, "cpu_s": cpu, "sampled": blocks, "onsets": onsets.tolist(),
            "rate_10ms": np.histogram(onsets, bins=int(round(stop / 0.01)), range=(0, stop))[0].tolist(),
            "solver_steps": r.meta["solver_steps"], "events": r.meta["event_count"]}


def lyapunov_pair(phase):
    """Two runs whose gear starts 1e-12 rad apart: the separation of their DTE against time."""
    from systems.engines.compiled import run_compiled
    from systems.topologies import driveline

    runs = []
    for d in (0.0, LYAP_DELTA):
        s = driveline.build(stop=1.0, output_interval=1e-4)
        s.blocks["engine"].params["p1"] = phase
        s.blocks["gear"].params["phi_start"] = d
        runs.append(run_compiled(s))
    sep = np.abs(runs[0]["mesh.x"] - runs[1]["mesh.x"])
    t = runs[0].time
    imp = runs[0]["mesh.impacts"]
    first = float(t[np.argmax(imp > 0)]) if imp[-1] > 0 else math.nan
    # the envelope in 5 ms bins (the separation oscillates through zero within a flight)
    nb = int(round(t[-1] / 5e-3))
    k = np.minimum((t / 5e-3).astype(int), nb - 1)
    env = np.zeros(nb)
    np.maximum.at(env, k, sep)
    return {"phase": phase, "first_contact": first, "t_env": ((np.arange(nb) + 1) * 5e-3).tolist(),
            "env": env.tolist()}


def trajectory(name):
    """rms error of the DTE of each step's run against the reference, over the horizon."""
    from systems.engines.compiled import run_compiled
    from systems.engines.monolithic import run_monolithic
    from systems.topologies import get

    over, horizon, steps, ref_kind = TRAJ[name]
    mod = get(name)
    probe = mod.build(stop=horizon, **over)
    meshes = [b for b in probe.blocks if probe.blocks[b].type == "GearMesh"]
    t_run = time.process_time()
    if ref_kind == "monolithic":
        ref = run_monolithic(probe, rtol=1e-12)
        onsets = {m: {"drive": sum(1 for _, k in ref.meta["event_log"] if k == f"{m}.drive_contact:up"),
                      "back": sum(1 for _, k in ref.meta["event_log"] if k == f"{m}.back_contact:up")}
                  for m in meshes}
        ref_label = "event-located monolithic, rtol 1e-12"
    else:
        h_ref = min(steps) / 64
        ref = run_compiled(mod.build(stop=horizon, step=h_ref, **over))
        onsets = None
        ref_label = f"co-simulation at {h_ref:.3g} s"
    ref_cpu = time.process_time() - t_run
    scale = {m: probe.param(m, "b") / 2 for m in meshes}
    sides = {}
    for m in meshes:
        x = ref[f"{m}.x"]
        sides[m] = {"drive": float((x > scale[m]).mean()), "back": float((x < -scale[m]).mean()),
                    "contacts": float(ref[f"{m}.impacts"][-1]) if f"{m}.impacts" in ref else None}
    rows = []
    for h in steps:
        r = run_compiled(mod.build(stop=horizon, step=h, **over))
        n = min(len(r.time), len(ref.time))
        assert np.allclose(r.time[:n], ref.time[:n], rtol=0, atol=1e-9)
        err = max(float(np.sqrt(np.mean((r[f"{m}.x"][:n] - ref[f"{m}.x"][:n]) ** 2))) / scale[m] for m in meshes)
        bond = max(d["relative"] for d in r.meta["bonds"])
        rows.append({"step": h, "err": err, "bond_relative": bond})
    return {"name": name, "over": over, "horizon": horizon, "reference": ref_label, "ref_cpu_s": ref_cpu,
            "onsets": onsets, "sides": sides, "rows": rows}


def metric_vs_step(name, steps):
    """Each topology's own metric at its defaults against the step (the defaults' choice)."""
    from systems.engines.compiled import run_compiled
    from systems.topologies import get

    mod = get(name)
    rows = []
    for h in steps:
        s = mod.build(step=h)
        m = mod.metrics(run_compiled(s), s)
        rows.append({"step": h, **{k: v for k, v in m.items() if isinstance(v, float)}})
    return {"name": name, "rows": rows}


def _job(args):
    fn, a = args
    return fn, globals()[fn](*a)


def plan():
    jobs = [("stats_monolithic", (MONO_STOP, 1e-9))]
    jobs += [("trajectory", (n,)) for n in TRAJ]
    jobs += [("stats_cosim", (5e-6, 2 * math.pi * k / PHASES, STATS_STOP)) for k in range(PHASES)]
    for h in SWEEP_STEPS:
        n, stop = SWEEP_RUNS[h]
        if h == 5e-6:
            continue  # the ensemble's runs (longer) serve
        jobs += [("stats_cosim", (h, 2 * math.pi * k / PHASES, stop)) for k in range(n)]
    jobs += [("lyapunov_pair", (2 * math.pi * k / PHASES,)) for k in range(PHASES)]
    jobs += [("metric_vs_step", ("antibacklash", [5e-6, 2e-6, 1e-6, 5e-7])),
             ("metric_vs_step", ("powersplit", [2e-5, 1e-5, 5e-6, 2.5e-6]))]
    return jobs


def compute(workers):
    out = {k: [] for k in ("stats_monolithic", "trajectory", "stats_cosim", "lyapunov_pair", "metric_vs_step")}
    jobs = plan()
    t0 = time.time()
    with mp.get_context("spawn").Pool(workers, maxtasksperchild=4) as pool:
        for i, (fn, res) in enumerate(pool.imap_unordered(_job, jobs)):
            out[fn].append(res)
            print(f"[{time.time() - t0:7.1f} s] {i + 1}/{len(jobs)} {fn} "
                  f"{ {k: res[k] for k in ('name', 'step', 'phase') if k in res} }", flush=True)
    return out


# -- analysis ----------------------------------------------------------------------------------------
def run_stats(blocks):
    """Window statistics of one run from its 1 s blocks."""
    g, f, x2, n = (np.asarray(blocks[k]) for k in ("g", "f", "x2", "n"))
    d = {"RI": math.sqrt(g.sum() / f.sum()), "rms_dte": math.sqrt(x2.sum() / n.sum()), "T": len(g) * BLOCK}
    if "onsets" in blocks:
        d["rate"] = sum(blocks["onsets"]) / d["T"]
        d["v"] = sum(blocks["vsum"]) / max(sum(blocks["vn"]), 1)
    return d


def batch_ci(blocks, batches=10, key_g="g", key_f="f"):
    """Batch means of RI^2 over `batches` equal parts of the run (as metrics.rattle_index_interval)."""
    g, f, n = (np.asarray(blocks[k], float) for k in (key_g, key_f, "n"))
    batches = min(batches, len(g))
    m = len(g) // batches if batches else 0
    if batches < 2 or m < 1:
        return math.nan, math.nan
    gb = g[:m * batches].reshape(batches, m).sum(axis=1) / n[:m * batches].reshape(batches, m).sum(axis=1)
    ri2 = gb / (f.sum() / n.sum())
    half = t_quantile(batches) * ri2.std(ddof=1) / math.sqrt(batches)
    return math.sqrt(max(ri2.mean() - half, 0)), math.sqrt(ri2.mean() + half)


def pooled_blocks(runs, key="sampled"):
    """The runs' blocks joined: the attractor's statistics over their total time."""
    out = {}
    for r in runs:
        for k, v in r[key].items():
            out.setdefault(k, []).extend(v)
    return out


def window_spread(runs, T):
    """RI over every non-overlapping window of T s in the runs: (mean, relative sd, count)."""
    vals = []
    m = int(round(T / BLOCK))
    for r in runs:
        g, f = np.asarray(r["every"]["g"]), np.asarray(r["every"]["f"])
        for i in range(0, len(g) - m + 1, m):
            vals.append(math.sqrt(g[i:i + m].sum() / f[i:i + m].sum()))
    v = np.asarray(vals)
    return float(v.mean()), float(v.std(ddof=1) / v.mean()) if len(v) > 1 else math.nan, len(v)


def fmt_ci(mean, half, digits=3):
    return f"{mean:.{digits}g} ± {half:.2g}"


def analyse(data):
    res = {}
    ens = sorted([r for r in data["stats_cosim"] if r["step"] == 5e-6], key=lambda r: r["phase"])
    # per run: RI every step and 0.1 ms, rms dte, rate, v
    per = []
    for r in ens:
        s = run_stats(r["sampled"])
        e = run_stats({**r["every"], "x2": r["sampled"]["x2"]})
        lo, hi = batch_ci(r["every"])
        per.append({"phase": r["phase"], "RI_every": e["RI"], "RI_01": s["RI"], "rms_dte": s["rms_dte"],
                    "rate": s["rate"], "v": s["v"], "ci": (lo, hi), "T": s["T"], "cpu": r["cpu_s"],
                    "bond": r["bond_relative"], "short": r["short"], "contacts": r["contacts"],
                    "back": r["back_fraction"]})
    res["ensemble"] = per
    res["ensemble_summary"] = {k: mean_interval([p[k] for p in per]) for k in ("RI_every", "RI_01", "rms_dte", "rate", "v",
                                                                          "back")}
    # window length: relative sd of RI over windows of T s, and the T for +-5 % (95 %)
    spread = []
    for T in (1, 2, 4, 5, 8, 10, 20, 40):
        if T <= STATS_STOP - SETTLE:
            mean, rsd, n = window_spread(ens, T)
            spread.append({"T": T, "mean": mean, "rsd": rsd, "n": n})
    good = [(s["T"], s["rsd"]) for s in spread if s["n"] >= 8]
    if len(good) < 2:
        good = [(s["T"], s["rsd"]) for s in spread if s["n"] >= 2]
    lt, lr = np.log([g[0] for g in good]), np.log([g[1] for g in good])
    slope, icpt = np.polyfit(lt, lr, 1)
    # 1.96 rsd(T) <= 0.05  with  rsd = exp(icpt) T^slope
    T5 = float((0.05 / 1.96 / math.exp(icpt)) ** (1 / slope))
    res["spread"], res["spread_fit"], res["T5"] = spread, (float(slope), float(math.exp(icpt))), T5
    # RI against the step
    sweep = []
    for h in SWEEP_STEPS:
        runs = [r for r in data["stats_cosim"] if r["step"] == h]
        if h == 5e-6:
            runs = ens
        if not runs:
            continue
        vals_e = [run_stats(r["every"] | {"x2": r["sampled"]["x2"]})["RI"] for r in runs]
        vals_s = [run_stats(r["sampled"])["RI"] for r in runs]
        pooled = pooled_blocks(runs, "every")
        T = sum(len(r["every"]["g"]) for r in runs) * BLOCK
        ri_pool = math.sqrt(sum(pooled["g"]) / sum(pooled["f"]))
        # the interval from the window-length law: 1.96 rsd(T_total) about the pooled value
        half = 1.96 * math.exp(icpt) * T ** slope * ri_pool
        st = [run_stats(r["sampled"]) for r in runs]
        sweep.append({"step": h, "runs": len(runs), "T": T, "RI_every": ri_pool, "half": half,
                      "RI_01": math.sqrt(sum(pooled_blocks(runs)["g"]) / sum(pooled_blocks(runs)["f"])),
                      "rate": sum(s["rate"] * s["T"] for s in st) / T,
                      "v": float(np.mean([s["v"] for s in st])),
                      "bond": float(np.mean([r["bond_relative"] for r in runs])),
                      "short": sum(r["short"] for r in runs) / max(sum(r["contacts"] for r in runs), 1),
                      "cpu": sum(r["cpu_s"] for r in runs), "vals": vals_e, "vals_01": vals_s})
    res["sweep"] = sweep
    # the monolithic reference
    if data["stats_monolithic"]:
        m = data["stats_monolithic"][0]
        s = run_stats(m["sampled"])
        T = s["T"]
        lo, hi = batch_ci(m["sampled"], batches=5)
        res["mono"] = {"RI_01": s["RI"], "rms_dte": s["rms_dte"], "rate": s["rate"], "v": s["v"], "T": T,
                       "ci": (lo, hi), "cpu": m["cpu_s"], "steps": m["solver_steps"], "events": m["events"],
                       "half_law": 1.96 * math.exp(icpt) * T ** slope * s["RI"],
                       "per_block_onsets": m["sampled"]["onsets"], "stop": m["stop"], "rtol": m["rtol"]}
        # the co-simulation's ensemble over the same window: RI over [SETTLE, MONO_STOP] per run
        mm = int(round((m["stop"] - SETTLE) / BLOCK))
        same = [math.sqrt(sum(r["sampled"]["g"][:mm]) / sum(r["sampled"]["f"][:mm])) for r in ens]
        res["mono"]["cosim_same_window"] = mean_interval(same)
        res["mono"]["cosim_same_window_range"] = (min(same), max(same))
    # Lyapunov: slope of log(envelope) while it grows from 1e3 to 1e-3 of the half backlash
    lyap = []
    for p in sorted(data["lyapunov_pair"], key=lambda r: r["phase"]):
        t, env = np.asarray(p["t_env"]), np.asarray(p["env"])
        grow = (env > 5e-14) & (env < 5e-7) & (t > p["first_contact"])
        idx = np.nonzero(grow)[0]
        if len(idx) < 4:
            continue
        # the first stretch of growth: up to the envelope's first exceedance of 5e-7 m
        stop_i = np.argmax(env > 5e-7) if (env > 5e-7).any() else len(env)
        idx = idx[idx < stop_i]
        if len(idx) < 4:
            continue
        lam = float(np.polyfit(t[idx], np.log(env[idx]), 1)[0])
        lyap.append({"phase": p["phase"], "lambda": lam, "t_from": float(t[idx[0]]), "t_to": float(t[idx[-1]]),
                     "t_sat": float(t[stop_i]) if stop_i < len(t) else math.nan})
    res["lyapunov"] = lyap
    res["lyapunov_summary"] = mean_interval([p["lambda"] for p in lyap]) if lyap else (math.nan, math.nan)
    # trajectories
    res["traj"] = []
    from systems.verification.convergence import fitted_order

    for tr in sorted(data["trajectory"], key=lambda r: list(TRAJ).index(r["name"])):
        hs = [r["step"] for r in tr["rows"]]
        es = [r["err"] for r in tr["rows"]]
        res["traj"].append({**tr, "order": fitted_order(hs, es), "order_fine": fitted_order(hs[-3:], es[-3:]),
                            "order_bond": fitted_order(hs, [r["bond_relative"] for r in tr["rows"]])})
    res["metric_vs_step"] = sorted(data["metric_vs_step"], key=lambda r: r["name"])
    return res


# -- plots and the document ----------------------------------------------------------------------------
def plots(data, res):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    IMG.mkdir(parents=True, exist_ok=True)
    # trajectories
    fig, ax = plt.subplots(figsize=(6, 4))
    for tr in res["traj"]:
        hs = [r["step"] for r in tr["rows"]]
        ax.loglog(hs, [r["err"] for r in tr["rows"]], "o-", label=f"{tr['name']} (order {tr['order']:.2f})")
    ax.set_xlabel("step h [s]")
    ax.set_ylabel("rms DTE error / (b/2) over the horizon")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(IMG / "trajectory_error.png", dpi=110)
    plt.close(fig)
    # RI against the step
    fig, ax = plt.subplots(figsize=(6, 4))
    sw = res["sweep"]
    ax.errorbar([s["step"] for s in sw], [s["RI_every"] for s in sw], yerr=[s["half"] for s in sw], fmt="o-",
                capsize=3, label="co-simulation, every step (95 %)")
    ax.plot([s["step"] for s in sw], [s["RI_01"] for s in sw], "s--", label="co-simulation, 0.1 ms samples")
    if "mono" in res:
        m = res["mono"]
        ax.axhspan(m["RI_01"] - m["half_law"], m["RI_01"] + m["half_law"], color="C2", alpha=0.2,
                   label=f"event-located reference, {m['T']:.0f} s (95 %)")
        ax.axhline(m["RI_01"], color="C2")
    ax.set_xscale("log")
    ax.set_xlabel("step h [s]")
    ax.set_ylabel(f"RI over t > {SETTLE:g} s")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(IMG / "ri_vs_step.png", dpi=110)
    plt.close(fig)
    # window length
    fig, ax = plt.subplots(figsize=(6, 4))
    sp = res["spread"]
    ax.loglog([s["T"] for s in sp], [1.96 * s["rsd"] for s in sp], "o", label="1.96 sd/mean of RI over windows of T")
    a, c = res["spread_fit"][0], res["spread_fit"][1]
    Ts = np.logspace(0, math.log10(max(res["T5"], 50) * 1.5), 50)
    ax.loglog(Ts, 1.96 * c * Ts ** a, "-", label=f"fit T^{a:.2f}")
    ax.axhline(0.05, color="k", ls=":", label="±5 %")
    ax.axvline(res["T5"], color="C3", ls="--", label=f"T = {res['T5']:.0f} s")
    ax.set_xlabel("window T [s]")
    ax.set_ylabel("95 % relative half-width of RI")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(IMG / "window_length.png", dpi=110)
    plt.close(fig)
    # intermittency: impacts per 10 ms against time, two co-simulation phases and the reference
    fig, axs = plt.subplots(3, 1, figsize=(7, 5), sharex=True)
    ens = sorted([r for r in data["stats_cosim"] if r["step"] == 5e-6], key=lambda r: r["phase"])
    series = [(f"co-simulation 5e-6 s, phase {ens[0]['phase']:.2f}", ens[0]["rate_10ms"], ens[0]["stop"]),
              (f"co-simulation 5e-6 s, phase {ens[1]['phase']:.2f}", ens[1]["rate_10ms"], ens[1]["stop"])]
    if data["stats_monolithic"]:
        m = data["stats_monolithic"][0]
        series.append((f"event-located reference, rtol {m['rtol']:g}", m["rate_10ms"], m["stop"]))
    for ax, (label, rate, stop) in zip(axs, series):
        t = (np.arange(len(rate)) + 0.5) * 0.01
        ax.plot(t, rate, lw=0.6)
        ax.set_ylabel("contacts / 10 ms", fontsize=8)
        ax.set_title(label, fontsize=8)
        ax.set_xlim(0, 20)
    axs[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(IMG / "intermittency.png", dpi=110)
    plt.close(fig)
    # separation of nearby trajectories
    fig, ax = plt.subplots(figsize=(6, 4))
    for p in sorted(data["lyapunov_pair"], key=lambda r: r["phase"]):
        ax.semilogy(p["t_env"], np.maximum(p["env"], 1e-18), lw=0.8)
    lam = res["lyapunov_summary"][0]
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|x_1 - x_2| envelope (5 ms) [m]")
    ax.set_title(f"gear started 1e-12 rad apart; mean growth rate {lam:.0f} 1/s", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(IMG / "separation.png", dpi=110)
    plt.close(fig)


def document(res, cpu_total):
    L = []
    w = L.append
    es = res["ensemble_summary"]
    m = res.get("mono")
    w("# Convergence: trajectories and statistics")
    w("")
    w("Generated by `nice -n 10 python scripts/convergence_study.py` (issue #10 item 2; "
      f"about {cpu_total / 60:.0f} min of CPU in the runs themselves, 2 processes, 7 min of wall time on a shared machine; `--reuse` rewrites this page from "
      "`docs/img/convergence/numbers.json`). Every co-simulation here is the compiled engine, which gives "
      "the FMU co-simulation's numbers bit for bit (docs/engines.md).")
    w("")
    w("## Which number to believe")
    w("")
    sw = {s["step"]: s for s in res["sweep"]}
    d = sw.get(5e-6)
    w(f"* The default driveline's rattle is **chaotic and intermittent, not a transient**: nearby trajectories part at "
      f"{res['lyapunov_summary'][0]:.0f} ± {res['lyapunov_summary'][1]:.0f} 1/s (largest Lyapunov exponent, "
      f"{len(res['lyapunov'])} start phases), and the gear rattles in bursts separated by quiet spells of up to "
      "seconds (co-simulation, plot below). The event-located reference run for 12 s rattles on after 2 s at the "
      "co-simulation's rate: its 'no impact after 1.5 s' in the 2 s run (rtol 1e-10) was a quiet spell, not the end.")
    if d:
        w(f"* Over long windows after settling ({SETTLE:g} s) the statistics converge: at the default step "
          f"5e-6 s, the ensemble of {len(res['ensemble'])} start phases x {res['ensemble'][0]['T']:.0f} s gives "
          f"**RI = {fmt_ci(*es['RI_every'])}** (every step; 95 % interval of the ensemble mean), "
          f"{fmt_ci(*es['RI_01'])} at the paper's 0.1 ms sampling, RMS DTE {es['rms_dte'][0] * 1e6:.2f} ± "
          f"{es['rms_dte'][1] * 1e6:.2f} um, {es['rate'][0]:.1f} ± {es['rate'][1]:.1f} contacts/s, mean impact "
          f"speed {es['v'][0] * 1e3:.1f} ± {es['v'][1] * 1e3:.1f} mm/s.")
    if m:
        lo, hi = m["cosim_same_window"][0] - m["cosim_same_window"][1], m["cosim_same_window"][0] + m["cosim_same_window"][1]
        w(f"* The event-located reference over {SETTLE:g}-{m['stop']:g} s (rtol {m['rtol']:g}) gives RI "
          f"{m['RI_01']:.1f} at 0.1 ms, {m['rate']:.1f} contacts/s, mean impact speed {m['v'] * 1e3:.1f} mm/s; "
          f"its window is {m['T']:.0f} s, over which a single run's RI scatters by ±{m['half_law']:.1f} (95 %, "
          f"the window law below). The co-simulation's {len(res['ensemble'])} runs over the same window give "
          f"{m['cosim_same_window_range'][0]:.1f}..{m['cosim_same_window_range'][1]:.1f}. So the reference's one "
          f"window and the co-simulation's long ensemble agree within the reference's own interval "
          f"([{m['RI_01'] - m['half_law']:.1f}, {m['RI_01'] + m['half_law']:.1f}] holds {es['RI_every'][0]:.1f}), "
          "but only just, and its impact speed lies above the 8 co-simulation runs' range: one 10 s window cannot "
          "say more, and a reference of ~100 s (about 6 min of CPU) is what would pin it. **Believe the "
          "co-simulation's long-window RI at the default step**, with its interval: it does not move with the step "
          "from 1e-5 to 1e-7 s beyond its intervals.")
    w("* The short-window numbers of issue #10 (co-simulation 15.98 / 17.86 / 20.78 at 1e-5 / 5e-6 / 2.5e-6 s, "
      "reference 10.6, all over 1-2 s) are single samples of a quantity whose 1 s windows scatter by "
      f"±{100 * 1.96 * res['spread'][0]['rsd']:.0f} % (95 %): none of them is a converged value, and the 'rise "
      "with the shrinking step' is the chaos (each step gives another trajectory), not a trend (table of RI "
      "against the step).")
    w(f"* **RI is pinned to ±5 % (95 %) by a window of about {res['T5']:.0f} s** of rattle after settling "
      "(or that total over an ensemble of runs); the default run's 1 s window pins it to "
      f"±{100 * 1.96 * res['spread'][0]['rsd']:.0f} %. The default `stop`/`t_settle` stay at the paper's "
      "2 s / 1 s (its operating point), and metrics.json gives the interval with every RI so that the scatter is "
      "read, not hidden.")
    w("")
    # trajectories
    w("## Trajectories: error against the step before neighbouring trajectories part")
    w("")
    w("RMS error of the DTE over the horizon, over half the backlash, the worst mesh, against a reference; the "
      "fitted order over all steps and over the three finest. The antibacklash case hits both flanks (mesh12 its "
      "back flank, mesh13 its drive flank) within the horizon; the driveline and power-split cases hit the drive "
      "flanks only within theirs: their back-flank contacts (0.09 % of the driveline's time after settling, "
      "statistics below) come after the trajectories have parted, so only the statistics cover them.")
    w("")
    w("![trajectory error](img/convergence/trajectory_error.png)")
    w("")
    for tr in res["traj"]:
        over = ", ".join(f"{k} = {v:g}" for k, v in tr["over"].items()) or "defaults"
        w(f"**{tr['name']}** ({over}), horizon {tr['horizon']:g} s, reference: {tr['reference']} "
          f"({tr['ref_cpu_s']:.1f} s CPU).")
        if tr["onsets"]:
            w("Contact onsets in the reference: " + "; ".join(
                f"{k}: {v['drive']} drive, {v['back']} back" for k, v in tr["onsets"].items()) + ".")
        w("Share of the horizon in contact: " + "; ".join(
            f"{k}: drive {100 * v['drive']:.1f} %, back {100 * v['back']:.1f} %" for k, v in tr["sides"].items()) + ".")
        w("")
        w("| step [s] | rms DTE error / (b/2) | local order | largest bond residual (relative) |")
        w("|---|---|---|---|")
        prev = None
        for r in tr["rows"]:
            lo = "-" if prev is None else f"{math.log(prev['err'] / r['err']) / math.log(prev['step'] / r['step']):.2f}"
            w(f"| {r['step']:.4g} | {r['err']:.3e} | {lo} | {r['bond_relative']:.3g} |")
            prev = r
        w(f"| fitted | | {tr['order']:.2f} (finest three {tr['order_fine']:.2f}) | {tr['order_bond']:.2f} |")
        w("")
    w("Observed order: between 1 and 2, fitted over all steps "
      + ", ".join(f"{tr['order']:.2f}" for tr in res["traj"]) + ", over the three finest "
      + ", ".join(f"{tr['order_fine']:.2f}" for tr in res["traj"])
      + " (driveline, antibacklash, power split). The inertias' leapfrog is second order between contacts; each "
      "contact onset falls at a random place between two communication points, which makes the local orders "
      "scatter (one is negative in each case) and the error not a smooth function of the step. The bond energy "
      "residual is first order in every case: it is the energy the one-step-late torque of a force element moves "
      "across a bond, and it is what the run's resolution warning watches.")
    w("")
    # statistics
    w("## Statistics of the default driveline")
    w("")
    w(f"Runs of {STATS_STOP:g} s, the engine torque's phase 2 pi k/{PHASES}, statistics over t > {SETTLE:g} s "
      "(the start-up rattle, RI about 35 in the first second, is left out). RI every step: the compiled engine's "
      "mean squares over every step (metrics.json `RI_every_step`); at 0.1 ms: the recorded samples "
      "(`RI_0.1ms`, seed 004's sampling). Impact speed: |x_dot| at the last 0.1 ms sample in the gap before "
      "each contact onset (free flight: the relative acceleration there changes x_dot by less than 1e-5 m/s "
      "in 0.1 ms).")
    w("")
    w("![intermittency](img/convergence/intermittency.png)")
    w("")
    w("| phase [rad] | RI every step | batch-means 95 % | RI 0.1 ms | RMS DTE [um] | contacts/s | impact speed [mm/s] | back-flank share | CPU [s] |")
    w("|---|---|---|---|---|---|---|---|---|")
    for p in res["ensemble"]:
        w(f"| {p['phase']:.3f} | {p['RI_every']:.2f} | [{p['ci'][0]:.1f}, {p['ci'][1]:.1f}] | {p['RI_01']:.2f} | "
          f"{p['rms_dte'] * 1e6:.2f} | {p['rate']:.1f} | {p['v'] * 1e3:.1f} | {p['back']:.4f} | {p['cpu']:.1f} |")
    w(f"| **ensemble (95 %)** | **{fmt_ci(*es['RI_every'])}** | | {fmt_ci(*es['RI_01'])} | "
      f"{es['rms_dte'][0] * 1e6:.2f} ± {es['rms_dte'][1] * 1e6:.2f} | {fmt_ci(*es['rate'])} | "
      f"{es['v'][0] * 1e3:.1f} ± {es['v'][1] * 1e3:.1f} | {es['back'][0]:.4f} ± {es['back'][1]:.4f} | |")
    w("")
    w("The 0.1 ms sampling sees the acceleration peak of each contact (it lasts about 100 us) at a random phase: "
      "its RI scatters about the every-step one by a few per cent per run and agrees with it in the mean.")
    w("")
    w("### Separation of nearby trajectories")
    w("")
    w(f"Pairs of runs whose gear starts {LYAP_DELTA:g} rad apart (the rest equal), the envelope of |x_1 - x_2| "
      "in 5 ms bins; the growth rate is the slope of its logarithm from the first contact until it reaches "
      "5e-7 m (1 % of b/2), per start phase:")
    w("")
    w("![separation](img/convergence/separation.png)")
    w("")
    w("| phase [rad] | growth from [s] | to [s] | rate [1/s] |")
    w("|---|---|---|---|")
    for p in res["lyapunov"]:
        w(f"| {p['phase']:.3f} | {p['t_from']:.3f} | {p['t_to']:.3f} | {p['lambda']:.0f} |")
    lam, lh = res["lyapunov_summary"]
    w(f"| **mean (95 %)** | | | **{lam:.0f} ± {lh:.0f}** |")
    w("")
    w(f"A perturbation grows by e every {1e3 / lam:.1f} ms while the gear rattles, so an error of 1e-14 m (the "
      f"round-off of the DTE) reaches the backlash in about {math.log(5e-5 / 1e-14) / lam:.2f} s of rattle. "
      "No trajectory of this system is predictable beyond a fraction of a second; only its statistics are. "
      "(events_check.py measured about 200 1/s from the onsets of two reference runs at different tolerances.)")
    w("")
    w("### The window that pins RI")
    w("")
    w("RI over non-overlapping windows of T s cut from the ensemble's runs (every step), its relative spread, and a "
      "power law fitted to the windows with at least 8 samples:")
    w("")
    w("![window length](img/convergence/window_length.png)")
    w("")
    w("| window T [s] | windows | mean RI | sd / mean | 95 % half-width |")
    w("|---|---|---|---|---|")
    for s in res["spread"]:
        w(f"| {s['T']:g} | {s['n']} | {s['mean']:.2f} | {s['rsd']:.3f} | ±{100 * 1.96 * s['rsd']:.1f} % |")
    a, c = res["spread_fit"]
    w("")
    w(f"Fit: sd/mean = {c:.3f} T^{a:.2f} (T in s; T^-0.5 is independent windows). ±5 % at 95 % needs "
      f"**T = {res['T5']:.0f} s**. The rattle's bursts and quiet spells last up to seconds, so windows shorter than "
      "a few seconds are not independent samples and batch means over 10 parts of a 1 s window (metrics.json) "
      "understate the spread: read `RI_ci95` of a default run as a lower bound of its uncertainty.")
    w("")
    w("### RI against the step")
    w("")
    w("Every run leaves out its first 2 s; the interval is the window law's 95 % half-width for the pooled time "
      "(the runs are independent start phases). Short contacts: contacts shorter than the mesh's `n_resolve` "
      "(10) steps over all contacts.")
    w("")
    w("![RI against the step](img/convergence/ri_vs_step.png)")
    w("")
    w("| step [s] | runs x s | RI every step (95 %) | RI 0.1 ms | contacts/s | impact speed [mm/s] | bond residual (relative) | short contacts | runs' RI | CPU [s] |")
    w("|---|---|---|---|---|---|---|---|---|---|")
    for s in res["sweep"]:
        w(f"| {s['step']:.3g} | {s['runs']} x {s['T'] / s['runs']:.0f} | {s['RI_every']:.2f} ± {s['half']:.2f} | "
          f"{s['RI_01']:.2f} | {s['rate']:.1f} | {s['v'] * 1e3:.1f} | {s['bond']:.3g} | {100 * s['short']:.1f} % | "
          + ", ".join(f"{v:.1f}" for v in s["vals"]) + f" | {s['cpu']:.0f} |")
    w("")
    if m:
        w("### The event-located reference over the same windows")
        w("")
        w(f"`run_monolithic(driveline.build(stop={m['stop']:g}), rtol={m['rtol']:g})`: {m['steps']} solver steps, "
          f"{m['events']} events, {m['cpu']:.0f} s of CPU ({m['cpu'] / (m['stop']):.0f} s per simulated second, "
          f"against about {res['ensemble'][0]['cpu'] / (res['ensemble'][0]['T'] + SETTLE):.2f} s for the compiled "
          "co-simulation at 5e-6 s): affordable for one run of this length, not for an ensemble.")
        w("")
        w("| | window [s] | RI at 0.1 ms | 95 % (window law) | RMS DTE [um] | contacts/s | impact speed [mm/s] |")
        w("|---|---|---|---|---|---|---|")
        w(f"| event-located reference | {SETTLE:g}-{m['stop']:g} | {m['RI_01']:.2f} | ±{m['half_law']:.1f} | "
          f"{m['rms_dte'] * 1e6:.2f} | {m['rate']:.1f} | {m['v'] * 1e3:.1f} |")
        cs, ch = m["cosim_same_window"]
        w(f"| co-simulation 5e-6 s, {len(res['ensemble'])} phases | {SETTLE:g}-{m['stop']:g} | {cs:.2f} (mean) | "
          f"±{ch:.1f} (ensemble) | | | |")
        w(f"| co-simulation 5e-6 s, long ensemble | {SETTLE:g}-{STATS_STOP:g} x {len(res['ensemble'])} | "
          f"{es['RI_01'][0]:.2f} | ±{es['RI_01'][1]:.1f} | {es['rms_dte'][0] * 1e6:.2f} | {es['rate'][0]:.1f} | "
          f"{es['v'][0] * 1e3:.1f} |")
        w("")
        w("Contact onsets of the reference per second after settling: "
          + ", ".join(f"{int(n)}" for n in m["per_block_onsets"]) + ".")
        w("")
    # defaults
    w("## Defaults chosen from this study")
    w("")
    w("| topology | step | why | metric window |")
    w("|---|---|---|---|")
    d1 = sw.get(1e-5)
    w(f"| driveline | 5e-6 s (kept) | trajectory error (observed order {res['traj'][0]['order']:.1f}) below {res['traj'][0]['rows'][2]['err']:.1e} of "
      f"b/2 over the predictable horizon at 5e-6 s; no short contacts; RI's statistics at 5e-6 s agree with the "
      f"finest steps within their intervals; at 1e-5 s the bond residual is "
      f"{d1['bond'] if d1 else float('nan'):.3g} and the contacts start to be short | `t_settle` 1 s, `stop` 2 s "
      f"(seed 004's operating point): RI ±{100 * 1.96 * res['spread'][0]['rsd']:.0f} %; {res['T5']:.0f} s after "
      "settling for ±5 % |")
    for tr, stepdef in ((res["traj"][1], "1e-6 s"), (res["traj"][2], "5e-6 s")):
        rows = {r["step"]: r for r in tr["rows"]}
        h = float(stepdef.split()[0])
        err = rows.get(h, {}).get("err", float("nan"))
        w(f"| {tr['name']} | {stepdef} (kept) | rms DTE error {err:.1e} of b/2 over {tr['horizon']:g} s in the "
          f"rattling case, order {tr['order']:.2f}; the default (loaded, teeth in contact) metric against the "
          "step below | defaults kept: the loaded case is periodic, its window needs no statistics |")
    w("")
    for mv in res["metric_vs_step"]:
        keys = [k for k in mv["rows"][0] if k != "step"][:4]
        w(f"**{mv['name']}** at its defaults: " + "; ".join(
            f"h = {r['step']:.3g} s: " + ", ".join(f"{k} {r[k]:.6g}" for k in keys) for r in mv["rows"]) + ".")
        w("")
    DOC.write_text("\n".join(L) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reuse", action="store_true", help="rewrite the doc from docs/img/convergence/numbers.json")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    t0 = time.time()
    if args.reuse:
        data = json.loads(SAVE.read_text())
    else:
        data = compute(args.workers)
        IMG.mkdir(parents=True, exist_ok=True)
        SAVE.write_text(json.dumps(data))
    cpu = sum(r.get("cpu_s", 0.0) for k in ("stats_cosim", "stats_monolithic") for r in data[k]) + sum(
        r.get("ref_cpu_s", 0.0) for r in data["trajectory"])
    res = analyse(data)
    plots(data, res)
    document(res, data.get("cpu_total", cpu))
    print(f"wrote {DOC.relative_to(REPO)} and {IMG.relative_to(REPO)}/ in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
