"""How far a run through another library's integrator may move from its recorded reference.

The monolithic reference is scipy's DOP853.  scipy promises a local error per step within
atol + rtol |y|; it does not promise the last bit, and a release that reorders one sum, or
picks another step, moves the trajectory by about the integration error itself.  A check that
holds that trajectory bit for bit fails for the next person who installs a newer scipy;
a check that tolerates anything passes a broken model.  So a reference of this kind keeps:

* its own global error, measured when it was recorded: the same system solved with rtol and
  atol divided by TIGHT (tolerance proportionality: that run's error is about TIGHT^(-7/8) of
  this one's for an eighth-order method, so their difference is this run's error);
* the predictable horizon: where that error's running maximum reaches PREDICTABLE of a series'
  largest magnitude.  Beyond it two equally good runs have parted (the default driveline's
  rattle is chaotic, docs/convergence.md), and only statistics are comparable.

A new run then passes if, sample by sample up to the horizon,

    |x_new - x_ref| <= K * E_ref(t) + n(t) * (rtol * scale + atol) + 8 eps scale,

with E_ref the running maximum of the reference's error (K = 10: the new run's own error may be
up to nine times the reference's; two scipy releases were measured 4x apart on the driveline),
and n(t) the solver steps taken up to t: the sum of the local errors scipy promises per step,
which bounds the global error where the flow does not amplify it (the antibacklash gear's
error stays at 1e-8 of its scales and scatters from sample to sample, so its measured error
alone is no bound at the first samples),
and beyond the horizon if each statistic (RI, impacts per second) lies within the scatter of
two independent windows of that length, measured from a long run of the same system
(`window_scatter`).  tests/verification/test_solver_tolerance.py shows that this passes for release-like
perturbations of the integrator and fails for a 1 % change of a stiffness.
"""
from __future__ import annotations

import numpy as np

from systems.verification.compare import _picks

TIGHT = 100.0        # rtol and atol of the error-estimating run: the reference's over this
K = 10.0             # how many times the reference's own error a new run may differ by
PREDICTABLE = 1e-3   # the horizon ends where the reference's error reaches this of a scale
ULPS = 8             # rounding of a series' scale allowed where no integration error has grown yet
Z95 = 1.96


def envelope(err):
    """The running maximum: an error that passes through zero at a sample is not zero there."""
    return np.maximum.accumulate(np.asarray(err, dtype=np.float64))


def error_section(res, tight, names, rtol, atol) -> dict:
    """The reference's global error at its samples: |run - tight run| for every series, with
    the tolerances and the solver steps of the run (the local error scipy promises)."""
    n = min(len(res.time), len(tight.time))
    picks = [i for i in _picks(len(res.time)) if i < n]
    return {"n": n, "t": [float(res.time[i]) for i in picks], "rtol": rtol, "atol": atol,
            "steps_per_s": res.meta["solver_steps"] / float(res.time[-1]),
            "vars": {name: [float(v) for v in np.abs(np.asarray(res[name])[picks] - np.asarray(tight[name])[picks])]
                     for name in names}}


def error_of_summary(ref: dict, tight, renamed, rtol, atol, steps_per_s) -> dict:
    """error_section for a reference that kept only its samples (one recorded by another
    environment): its samples against today's tight run, with the tolerances and the solver
    steps per second of today's run at them (the old run's own were not kept)."""
    renamed = {} if ref.get("names") == "current" else (renamed or {})
    n = min(ref["n"], len(tight.time))
    picks = [i for i in _picks(ref["n"]) if i < n]
    out = {}
    for name, r in ref["vars"].items():
        new, factor = renamed.get(name, (name, 1.0))
        out[name] = [float(v) for v in np.abs(np.asarray(r["samples"])[:len(picks)]
                                              - factor * np.asarray(tight[new])[picks])]
    return {"n": n, "t": [float(tight.time[i]) for i in picks], "rtol": rtol, "atol": atol,
            "steps_per_s": steps_per_s, "vars": out}


def horizon(ref: dict) -> float:
    """The last sample time at which every series' error envelope is below PREDICTABLE of its
    scale (the whole recorded time when the error never gets there)."""
    t = np.asarray(ref["error"]["t"])
    ok = np.ones(len(t), dtype=bool)
    for name, err in ref["error"]["vars"].items():
        scale = max(ref["vars"][name]["scale"], 1e-300)
        ok &= envelope(err) <= PREDICTABLE * scale
    bad = np.flatnonzero(~ok)
    return float(t[-1] if not len(bad) else t[max(bad[0] - 1, 0)])


def window_scatter(values) -> float:
    """sd / mean of a statistic over independent windows of one length."""
    v = np.asarray(values, dtype=np.float64)
    return float(v.std(ddof=1) / v.mean())


def check(ref: dict, res, renamed=None, statistics=None, partial=False) -> dict:
    """A new run against a reference of this kind; statistics: the run's own values of the
    reference's statistics (beyond the horizon), computed by the case.  Returns {'ok', 'horizon', 'trajectory':
    (worst ratio to the bound, series, time), 'statistics': {name: {...}}, 'problems': [...]}.
    A run shorter than the reference is compared over the samples it has (its statistics are
    not), and is not ok unless `partial` says it was cut short on purpose."""
    renamed = {} if ref.get("names") == "current" else (renamed or {})
    problems = []
    t_h = horizon(ref)
    n = min(len(res.time), ref["n"])
    picks = [i for i in _picks(ref["n"]) if i < n]
    t_ref = np.asarray(ref["error"]["t"])
    worst = (0.0, "", 0.0)
    for name, r in ref["vars"].items():
        new, factor = renamed.get(name, (name, 1.0))
        x = np.asarray(res[new], dtype=np.float64)[picks] * factor
        x_ref = np.asarray(r["samples"])[:len(picks)]
        scale = max(r["scale"], 1e-300)
        err = envelope(ref["error"]["vars"][name])
        k = min(len(picks), len(err))
        inside = t_ref[:k] <= t_h + 1e-12
        local = ref["error"]["steps_per_s"] * t_ref[:k] * (ref["error"]["rtol"] * scale + ref["error"]["atol"])
        # + a few units in the last place of the scale: at t = 0 both runs evaluate the same
        # state, and only rounding (another order of a sum in another numpy) may tell them apart
        bound = K * err[:k] + local + ULPS * np.finfo(np.float64).eps * scale
        ratio = np.abs(x[:k] - x_ref[:k]) / bound
        ratio = np.where(inside, ratio, 0.0)
        if np.isnan(x[:k][inside]).any():
            ratio = np.where(np.isnan(ratio) & inside, np.inf, ratio)
        i = int(np.argmax(ratio)) if k else 0
        if k and ratio[i] > worst[0]:
            worst = (float(ratio[i]), name, float(t_ref[i]))
    if worst[0] > 1.0:
        problems.append(f"{worst[1]} differs from the reference at t = {worst[2]:.6g} s by {worst[0]:.3g} times "
                        f"its bound (K * the reference's own integration error + the local errors scipy promises), "
                        f"inside the predictable horizon {t_h:.4g} s")
    stats = {}
    if len(res.time) < ref["n"]:
        if not partial:
            problems.append(f"the run has {len(res.time)} rows, the reference {ref['n']}: statistics not compared")
    elif ref.get("statistics"):
        for name, s in ref["statistics"].items():
            value = (statistics or {}).get(name)
            # two independent windows, each scattering by `scatter` of the mean: their difference
            half = Z95 * np.sqrt(2.0) * s["scatter"] * s["value"]
            ok = value is not None and np.isfinite(value) and abs(value - s["value"]) <= half
            stats[name] = {"reference": s["value"], "run": value, "half_width_95": float(half), "ok": bool(ok)}
            if not ok:
                problems.append(f"{name} = {value} beyond the horizon, the reference's {s['value']:.4g} +- {half:.3g} "
                                f"(95 %, windows of {s['window_s']:g} s scatter by {s['scatter']:.2f} of their mean)")
    return {"ok": not problems, "horizon": t_h, "trajectory": worst, "statistics": stats, "problems": problems}
