"""The regression cases: every topology's default run through the FMUs, the compiled engine and
the monolithic reference, and four points of seed 001's internal-pair sweep.  Their results are
in tests/reference (scripts/regression.py records and checks them; tests/verification/test_regression.py
runs them).

Two kinds of case:

* exact: our own arithmetic (the FMU co-simulation, the compiled engine).  Held bit for bit:
  the SHA-256 of every recorded series, or 1e-12 of its largest magnitude where an arithmetic
  order was changed on purpose.  The reference also keeps the digests of a shorter run, its
  `prefix` (the first rows of the same run, equal to the bit): the test suite runs the FMU cases
  that far, since a fixed-step run that equals its reference over its first rows is the same
  arithmetic, and the compiled engine, its twin to the bit, runs the whole horizon.
* integrator: the monolithic reference, whose numbers go through scipy's DOP853.  Held to its
  own integration error over its predictable horizon, and by statistics beyond it
  (systems.verification.solver_tolerance says how, and why).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from systems.engines import run as engines
from systems.topologies import get
from systems.topologies.internal_pair import internal_pair, natural_frequency
from systems.verification import solver_tolerance
from systems.verification.compare import compare, summarize

# outputs renamed or re-signed since the references were recorded: old -> (new, factor)
RENAMED: dict = {
    # every two-flange element: phi_rel = phi_b - phi_a and tau = Modelica's flange_b.tau (components.interfaces)
    "clutch.dtheta": ("clutch.phi_rel", -1.0),
    "clutch.tau": ("clutch.tau", -1.0),
    "spring.T23": ("spring.tau", 1.0),
}

SWEEP_RATIOS = (0.3, 0.6, 1.0, 1.4)  # f_mesh / f_n of the internal pair (scripts/meshing_states.py)
SWEEP_PERIODS = 120
RTOL, ATOL = 1e-10, 1e-13           # the monolithic cases' tolerances (run_monolithic's defaults)
SCATTER_WINDOWS = 40                 # windows of the long run that measures a statistic's scatter
REFERENCE = Path(__file__).resolve().parents[2] / "tests" / "reference"


def driveline_statistics(res, system) -> dict:
    """Seed 004's RI (eq. 8, from the 0.1 ms samples) and the drive flank's impacts per second,
    over the metrics' window t >= t_settle: the run folder's own numbers (driveline.metrics)."""
    from systems.topologies import driveline

    m = driveline.metrics(res, system)
    return {"RI": m["RI"], "impacts_per_s": m["impacts_per_s"]}


@dataclass(frozen=True)
class Case:
    name: str
    reference: str                     # the file in tests/reference, without .json
    build: Callable                    # () -> System
    engine: str                        # 'fmu', 'compiled' or 'monolithic'
    prefix_stop: Optional[float] = None   # exact cases: the shorter run the suite checks (digests recorded)
    partial_stop: Optional[float] = None  # integrator cases predictable to their end: the suite's shorter run
    tight_stop: Optional[float] = None    # integrator cases: how far the error-estimating run goes
    statistics: Optional[Callable] = None  # integrator cases: (Results, System) -> {name: value}
    record: tuple = field(default=())   # outputs recorded beside the system's own

    @property
    def exact(self) -> bool:
        return self.engine != "monolithic"

    @property
    def suite_stop(self) -> Optional[float]:
        """How far tests/verification/test_regression.py runs the case (None: its whole default run)."""
        return self.prefix_stop if self.engine == "fmu" else self.partial_stop

    def system(self, stop=None, edit=None):
        s = self.build()
        if self.record:
            s.record = list(s.record) + [r for r in self.record if r not in s.record]
        if stop is not None:
            s.stop = stop
        if edit is not None:
            edit(s)
        return s

    def run(self, fmu_dir, stop=None, edit=None, fmu_engine="fmpy", **solver):
        """The case's run; stop shortens it, edit(system) changes the system (tests only),
        solver: run_monolithic's rtol, atol and max_step for an integrator case.  fmu_engine: the
        master of an 'fmu' case, fmpy (the readable reference, scripts/regression.py) or fmu (our
        loop in C over the same FMUs, bit for bit fmpy: tests/engines/test_fmu_master.py)."""
        s = self.system(stop, edit)
        if self.engine == "monolithic":  # the references were recorded without event location
            return engines.run(s, "monolithic", events=False, rtol=solver.get("rtol", RTOL),
                               atol=solver.get("atol", ATOL), max_step=solver.get("max_step"))
        # a case's 'fmu' is the FMU co-simulation in Python (fmpy), the readable reference
        return engines.run(s, {"fmu": fmu_engine}.get(self.engine, self.engine), fmu_dir=fmu_dir)

    # --- recording -------------------------------------------------------------------------
    def record_reference(self, fmu_dir, progress=print) -> dict:
        res = self.run(fmu_dir)
        ref = summarize(res)
        if self.exact:
            if self.prefix_stop is not None:
                short = self.run(fmu_dir, stop=self.prefix_stop)
                n = len(short.time)
                same = all(np.array_equal(np.asarray(short[v]), np.asarray(res[v])[:n]) for v in res.names)
                if not same or not np.array_equal(short.time, res.time[:n]):
                    raise RuntimeError(f"{self.name}: the run to {self.prefix_stop} s is not the first rows of the "
                                       "whole run; no prefix can stand for it")
                ref["prefix"] = summarize(short)
            return ref
        progress(f"{self.name}: the error-estimating run (rtol {RTOL / solver_tolerance.TIGHT:g})")
        tight = self.run(fmu_dir, stop=self.tight_stop, rtol=RTOL / solver_tolerance.TIGHT,
                         atol=ATOL / solver_tolerance.TIGHT)
        ref["solver"] = {"method": "DOP853", "rtol": RTOL, "atol": ATOL, "tight": solver_tolerance.TIGHT,
                         "versions": _versions()}
        ref["error"] = solver_tolerance.error_section(res, tight, list(ref["vars"]), RTOL, ATOL)
        t_h = solver_tolerance.horizon(ref)
        ref["horizon_s"] = t_h
        if t_h < res.time[-1] * (1 - 1e-9):
            if self.statistics is None:
                raise RuntimeError(f"{self.name}: predictable only to {t_h:g} s of {res.time[-1]:g} s, and the case "
                                   "names no statistics for the rest")
            progress(f"{self.name}: predictable to {t_h:.4g} s; measuring the statistics' scatter")
            ref["statistics"] = self.measure_statistics(res)
        return ref

    def adopt(self, old: dict, fmu_dir, recorded_by: str) -> dict:
        """A reference another environment recorded (samples only), made checkable: its
        integration error measured against a tight run of today (tests/reference/previous)."""
        ref = dict(old)
        tight = self.run(fmu_dir, stop=self.tight_stop, rtol=RTOL / solver_tolerance.TIGHT,
                         atol=ATOL / solver_tolerance.TIGHT)
        today = json.loads((REFERENCE / f"{self.reference}.json").read_text())
        ref["error"] = solver_tolerance.error_of_summary(old, tight, RENAMED, RTOL, ATOL,
                                                         today["error"]["steps_per_s"])
        ref["recorded_by"] = recorded_by
        return ref

    def measure_statistics(self, res) -> dict:
        """The statistics of the recorded run, each with the scatter of windows of the same
        length over a long run of the same system (the compiled engine: the same equations,
        a thousand times faster; its statistics agree with the monolithic run's, docs/convergence.md)."""
        s = self.system()
        start = s.info["t_settle"]
        window = s.stop - start
        values = self.statistics(res, s)
        long = self.system(stop=start + window * SCATTER_WINDOWS)
        run = engines.run(long, "compiled")
        per_window = {k: [] for k in values}
        for i in range(SCATTER_WINDOWS):
            lo, hi = start + i * window, start + (i + 1) * window
            m = (run.time >= lo - 1e-12) & (run.time <= hi + 1e-12)
            sub = type(run)(run.time[m], {n: np.asarray(run[n])[m] for n in run.names}, run.units)
            one = self.statistics(sub, _with_settle(long, lo))
            for k in values:
                per_window[k].append(one[k])
        return {k: {"value": float(values[k]), "window_s": window, "scatter": solver_tolerance.window_scatter(v),
                    "scatter_from": f"{SCATTER_WINDOWS} windows of {window:g} s, compiled engine"}
                for k, v in per_window.items()}

    # --- checking --------------------------------------------------------------------------
    def check(self, ref: dict, res, partial=False) -> dict:
        """{'ok', 'text'} of a run of this case against its reference; partial: an integrator
        case's run cut short on purpose (its trajectory is checked as far as it goes)."""
        if self.exact:
            target = ref if len(res.time) == ref["n"] or "prefix" not in ref else ref["prefix"]
            c = compare(target, res, RENAMED)
            ok = c["bitwise"] or c["worst"][1] <= 1e-12
            what = "bit for bit" if c["bitwise"] else f"max rel diff {c['worst'][1]:.3g} ({c['worst'][0]})"
            return {"ok": ok, "text": what + ("" if target is ref else f" over the first {target['n']} rows")}
        stats = self.statistics(res, self.system()) if ref.get("statistics") and len(res.time) == ref["n"] else None
        c = solver_tolerance.check(ref, res, RENAMED, stats, partial=partial)
        worst = c["trajectory"]
        text = (f"within {worst[0]:.2g} of its bound to {c['horizon']:.4g} s (worst {worst[1] or '-'})"
                + "".join(f"; {k} {v['run']:.4g} (ref {v['reference']:.4g} +- {v['half_width_95']:.3g})"
                          for k, v in c["statistics"].items()))
        return {"ok": c["ok"], "text": text if c["ok"] else "; ".join(c["problems"]), "detail": c}


def _with_settle(system, t_settle):
    system.info = {**system.info, "t_settle": t_settle}
    return system


def _versions() -> dict:
    import scipy

    return {"numpy": np.__version__, "scipy": scipy.__version__}


def cases() -> dict:
    """name -> Case.  The compiled engine's cases are held against the FMU co-simulation's
    references: it is that path's twin, to the bit."""
    def topology(name):
        # the references are the defaults when they were recorded: the driveline's step was 1e-5 s then
        pinned = {"driveline": {"step": 1e-5}}.get(name, {})
        return lambda: get(name).build(**pinned)

    def sweep(ratio):
        return lambda: internal_pair(ratio * natural_frequency(), periods=SWEEP_PERIODS)

    def sweep_prefix(ratio):
        return sweep(ratio)().stop * 0.25

    # how far the suite runs each FMU case (about a tenth of its CPU), and each integrator case's
    # error-estimating run (the driveline's trajectories part at about 0.12 s).  The suite runs the
    # driveline's monolithic case to 0.3 s, past its horizon (its statistics over the whole run
    # are checked by tests/verification/test_solver_tolerance.py's release-like run, which is the same check
    # on a run that did part from the reference); the antibacklash gear and the power split are
    # predictable over their whole runs, and the suite runs 40 % of them
    prefix = {"driveline": 0.2, "antibacklash": 0.01, "powersplit": 0.04}
    monolithic = {"driveline": dict(tight_stop=0.3, statistics=driveline_statistics, record=("mesh.impacts",),
                                    partial_stop=0.3),
                  "antibacklash": dict(partial_stop=0.02), "powersplit": dict(partial_stop=0.08)}
    out = {}
    for name in ("driveline", "antibacklash", "powersplit"):
        out[f"{name}-fmu"] = Case(f"{name}-fmu", f"{name}-fmu", topology(name), "fmu", prefix_stop=prefix[name])
        out[f"{name}-monolithic"] = Case(f"{name}-monolithic", f"{name}-monolithic", topology(name), "monolithic",
                                         **monolithic[name])
        out[f"{name}-compiled"] = Case(f"{name}-compiled", f"{name}-fmu", topology(name), "compiled")
    for r in SWEEP_RATIOS:
        out[f"internal_pair-{r:g}"] = Case(f"internal_pair-{r:g}", f"internal_pair-{r:g}", sweep(r), "fmu",
                                           prefix_stop=sweep_prefix(r))
        out[f"internal_pair-{r:g}-compiled"] = Case(f"internal_pair-{r:g}-compiled", f"internal_pair-{r:g}",
                                                     sweep(r), "compiled")
    return out
