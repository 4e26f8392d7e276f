"""One point, run in the process that calls it: System -> engine -> metrics -> a row.

Whatever goes wrong inside a point (a validation error, a parameter out of range, a NaN that
stops the run, an FMU error, a metric that cannot be computed) is the point's result, status
"failed" with the message; it never stops the study.  A point that runs too long is stopped
from outside (systems.studies.pool kills the worker) and recorded "timeout".
"""
from __future__ import annotations

import math
import os
import platform
import socket
import time
from functools import lru_cache
from pathlib import Path

from systems.engines import run as engines
from systems.model import System
from systems.studies import carry


@lru_cache(maxsize=1)
def software() -> dict:
    from systems.analysis.provenance import git_revision, package_version

    return {"version": package_version(), "git": git_revision(), "python": platform.python_version(),
            "numba": package_version("numba"), "host": socket.gethostname()}


def signal_metrics(results, system) -> dict:
    """Metrics of a system that is no topology: each recorded signal's mean, rms, min, max and
    amplitude (max - min)/2 over the settle window (t >= info.t_settle, or the second half)."""
    from systems.analysis.metrics import rms
    from systems.results import steady

    r = steady(results, system)
    out = {}
    for name in r.names:
        x = r[name]
        if not len(x):
            continue
        lo, hi = float(x.min()), float(x.max())
        out.update({f"{name}.mean": float(x.mean()), f"{name}.rms": rms(x), f"{name}.min": lo, f"{name}.max": hi,
                    f"{name}.amp": 0.5 * (hi - lo)})
    return out


def metrics(results, system) -> dict:
    if system.kind:
        from systems import topologies

        return topologies.get(system.kind).metrics(results, system)
    return signal_metrics(results, system)


def _warnings(results, system) -> list:
    from systems.analysis.resolution import resolution
    from systems.results import steady

    return resolution(steady(results, system), system, results.meta.get("bonds", []))["warnings"]


def artefacts(results, system, spec) -> dict:
    """The per-point artefacts a study asked for ([artefacts], systems.studies.spec) over the settle
    window: binned amplitude spectra (each bin's largest amplitude, so a resonance peak survives),
    the share of time in each value of integer signals (seed 001's meshing states), and Poincare
    sections: signals sampled once per excitation period from the window's start (with the last
    orbit_periods periods kept whole for phase diagrams)."""
    import numpy as np

    from systems.analysis.metrics import spectrum
    from systems.results import steady

    r = steady(results, system)
    out = {"spectra": {}, "states": {}}
    for name in spec.get("spectra", []):
        f, a = spectrum(r.time, r[name])
        fmax = min(spec.get("fmax") or f[-1], f[-1])
        edges = np.linspace(0.0, fmax, spec.get("bins", 256) + 1)
        idx = np.searchsorted(edges, f[f <= fmax], side="right") - 1
        amp = np.zeros(len(edges) - 1)
        np.maximum.at(amp, np.clip(idx, 0, len(amp) - 1), a[f <= fmax])
        out["spectra"][name] = {"f_Hz": (0.5 * (edges[1:] + edges[:-1])).tolist(), "amp": amp.tolist(),
                                "df_Hz": float(f[1] - f[0]) if len(f) > 1 else 0.0}
    for name in spec.get("states", []):
        v = np.asarray(r[name])
        values, counts = np.unique(v, return_counts=True)
        out["states"][name] = {str(int(x) if float(x).is_integer() else x): float(c) / len(v)
                               for x, c in zip(values, counts)}
    if spec.get("poincare"):
        out["poincare"] = poincare(r, system, spec)
    return out


def _sample(t, y, tk):
    """y at the times tk: the recorded sample where one lies within 1e-9 of the output interval
    (so an integer signal such as mesh.state stays an integer), linear interpolation otherwise."""
    import numpy as np

    i = np.clip(np.searchsorted(t, tk), 1, len(t) - 1)
    near = np.where(np.abs(t[i - 1] - tk) <= np.abs(t[i] - tk), i - 1, i)
    exact = np.abs(t[near] - tk) <= 1e-9 * (t[1] - t[0])
    return np.where(exact, y[near], np.interp(tk, t, y))


ORBIT_SAMPLES = 100  # per period at most: enough to draw a phase diagram, small in a point file


def poincare(r, system, spec) -> dict:
    """{"period_s", "t0_s", "n", "section": {signal: [values]}, "orbit": {"t_s": [...], signal: [...]}}:
    each signal at t0 + k T (k = 0, 1, ...; linear interpolation between the recorded samples), t0 the
    window's first sample, T the excitation period (spec period, else the system's info
    excitation_period), and the last orbit_periods periods as recorded (thinned to ORBIT_SAMPLES a
    period)."""
    import numpy as np

    T = spec.get("period") or system.info.get("excitation_period")
    if not T:
        raise ValueError("artefacts.poincare: give period = T [s]; the system has no info excitation_period")
    t = np.asarray(r.time, float)
    if t.size < 2:
        return {"period_s": float(T), "t0_s": float(t[0]) if t.size else 0.0, "n": 0, "section": {}, "orbit": {}}
    t0 = float(t[0])
    tk = t0 + T * np.arange(int(np.floor((t[-1] - t0) / T + 1e-9)) + 1)
    sec = {name: _sample(t, np.asarray(r[name], float), tk).tolist() for name in spec["poincare"]}
    orbit = {}
    n_orb = spec.get("orbit_periods", 0)
    if n_orb:
        keep = np.nonzero(t >= t[-1] - n_orb * T - 1e-12 * T)[0]
        stride = max(1, int(np.ceil(len(keep) / (n_orb * ORBIT_SAMPLES))))
        keep = keep[::stride]
        orbit = {"t_s": t[keep].tolist(), **{name: np.asarray(r[name], float)[keep].tolist() for name in spec["poincare"]}}
    return {"period_s": float(T), "t0_s": t0, "n": int(tk.size), "section": sec, "orbit": orbit}


def ensemble(system, engine, rep, fmu_dir) -> tuple:
    """One point as an ensemble over start phases (the study's [replicates]): replicate k of n
    runs with rep["parameter"] (BLOCK.PARAM, a phase in rad) at its own value + 2 pi k / n.  With
    a precision {metric, rel}, n is doubled (each new phase between two run ones, none run twice)
    until the ensemble's 95 % half-width of the metric's mean is at most rel of |mean|, or the
    next n would pass rep["max"].  Returns (the first replicate's Results, for artefacts; the
    metrics; the warnings; the timing).

    The metrics: each number the ensemble's mean, its NAME_ci95 the ensemble's 95 % interval
    [lo, hi] of that mean (Student's t over the replicates, which are independent runs: not the
    batch means of one window, which docs/convergence.md calls a lower bound); a flag
    (NAME_settled) true only if every replicate's is, with one `unsettled:` warning per metric
    that says in how many replicates; anything else the first replicate's; `replicates` the count."""
    from systems.analysis.metrics import mean_interval, unsettled

    block, par = rep["parameter"].split(".", 1)
    base = float(system.param(block, par))
    done, first, timing = {}, None, {"compile_s": 0.0, "loop_cpu_s": 0.0}
    notes: dict = {}
    n = rep["n"]
    while True:
        for k in range(n):
            at = math.gcd(k, n)
            key = (k // at, n // at)  # the phase k/n reduced: run once whatever n reaches it
            if key in done:
                continue
            s = system.copy()
            s.blocks[block].params[par] = base + 2.0 * math.pi * k / n
            r = engines.run(s, engine, fmu_dir=fmu_dir)
            timing["compile_s"] = max(timing["compile_s"], r.meta.get("compile_s", 0.0))
            timing["loop_cpu_s"] += r.meta.get("loop_cpu_s", 0.0)
            m = metrics(r, s)
            for w in _warnings(r, s):
                notes[w] = notes.get(w, 0) + 1
            done[key] = m
            first = r if first is None else first
        runs = list(done.values())
        precision = rep.get("precision")
        if precision is None or 2 * n > rep["max"]:
            break
        mean, half = mean_interval([x[precision["metric"]] for x in runs])
        if half <= precision["rel"] * abs(mean):
            break
        n *= 2
    out, halves = {}, {}
    for name, v in runs[0].items():
        if isinstance(v, bool):
            out[name] = all(x.get(name) is True for x in runs)
        elif isinstance(v, (int, float)) and not name.endswith("_ci95"):
            mean, halves[name] = mean_interval([float(x[name]) for x in runs])
            out[name], out[f"{name}_ci95"] = mean, [mean - halves[name], mean + halves[name]]
        elif name not in out:
            out[name] = v
    out["replicates"] = len(runs)
    warnings = [w if c == len(runs) else f"{w} (in {c} of {len(runs)} replicates)" for w, c in notes.items()]
    for key in [k for k, v in runs[0].items() if k.endswith("_settled") and isinstance(v, bool)]:
        name, bad = key[: -len("_settled")], [x for x in runs if x.get(key) is False]
        if bad:  # one warning per metric, however many replicates (each replicate's own is unsettled())
            warnings.append(f"{unsettled(bad[0])[0]} (in {len(bad)} of {len(runs)} replicates; the first shown)")
    if precision is not None:
        mean, half = out.get(precision["metric"]), halves.get(precision["metric"], math.nan)
        if mean is None or not half <= precision["rel"] * abs(mean):
            warnings.append(f"imprecise: {precision['metric']} = {mean:.4g} +- {half:.3g} (95 %, {len(runs)} start "
                            f"phases of {rep['parameter']}), {half / abs(mean):.1%} of its mean where "
                            f"{precision['rel']:.1%} was asked; replicates.max = {rep['max']} reached: raise it or "
                            f"run longer windows")
    return first, out, warnings, timing


def failure_kind(e: BaseException) -> str:
    """What a failed point's error is, by its base in components.errors: 'bad input' (the point's
    parameters or system are refused: no run happened), 'run failed' (the run started and stopped),
    or 'internal' (anything else: a defect to report)."""
    from components.errors import BadInput, RunError

    return "bad input" if isinstance(e, BadInput) else "run failed" if isinstance(e, RunError) else "internal"


def run_point(point: dict, state: dict | None, fmu_dir, want_state=False) -> tuple:
    """point: {"system": System dict, "base_dir", "engine"}; state: carried from the previous
    point of a continuation line (or None).  Returns (outcome, end state or None)."""
    t0 = time.perf_counter()
    outcome = {"status": "ok", "error": "", "engine": point["engine"], "metrics": {}, "warnings": [],
               "pid": os.getpid(), **software()}
    end = None
    try:
        base = point.get("base_dir")
        system = System.from_dict(point["system"], base_dir=Path(base) if base else None)
        carry.apply(system, state)
        # the table's started_from: a continuation's point starts where the one before it ended
        outcome["started_from"] = "carried" if state else system.info.get("start", "rest")
        wanted = point.get("artefacts") or {}
        extra = [n for n in wanted.get("spectra", []) + wanted.get("states", []) + wanted.get("poincare", [])
                 if n not in system.record]
        system.record = list(system.record) + list(dict.fromkeys(extra))
        if want_state:
            system.record = list(system.record) + carry.record_for(system)
        if point.get("replicates"):
            results, m, outcome["warnings"], outcome["timing"] = ensemble(system, point["engine"],
                                                                          point["replicates"], fmu_dir)
        else:
            results = engines.run(system, point["engine"], fmu_dir=fmu_dir)
            # the loop's own time beside the point's wall time: what a point costs around its loop
            outcome["timing"] = {k: results.meta[k] for k in ("compile_s", "loop_cpu_s") if k in results.meta}
            m = metrics(results, system)
            from systems.analysis.metrics import unsettled

            outcome["warnings"] = _warnings(results, system) + unsettled(m)
        outcome["metrics"] = m
        if wanted:
            outcome["artefacts"] = artefacts(results, system, wanted)
        bad = [k for k, v in m.items() if isinstance(v, float) and not math.isfinite(v)]
        if bad:
            outcome["warnings"].append(f"non-finite metrics: {', '.join(bad)}")
        if want_state:
            end = carry.end_state(results, system)
            outcome["start_state"] = state or {}
    except Exception as e:  # noqa: BLE001 - a point's failure is its result
        outcome["status"] = "failed"
        outcome["failure"] = failure_kind(e)
        outcome["error"] = f"{type(e).__name__}: {e}".strip()
    outcome["wall_s"] = time.perf_counter() - t0
    return outcome, end
