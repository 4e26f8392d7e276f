"""Calibration of what a paper leaves out: the `[fit]` section of a study file, run by `study fit`.

    [fit]
    metric = "clutch_dtheta_mean_deg"    # the metric the targets are read in
    seed = 1                             # the search is reproducible, and resumable from its evaluations
    maxiter = 30                         # differential evolution's generations (popsize per parameter)
    popsize = 8
    [[fit.free]]                         # what the paper does not give, with the range one may believe
    name = "k2"; range = [2.0, 20.0]; unit = "N.m/deg"; source = "seed 004 §5.1 gives k1 only; a ..."
    [[fit.target]]                       # points read from a figure, each with its reading uncertainty
    at = {T_mean = 1.0}; value = 2.0; sigma = 0.05

The loss is chi-square, sum(((model - value) / sigma)^2) over the targets: each target is one run of
the study's system at the free values and the target's own `at` values (on top of [fixed] and [run]),
through the study's engine and the topology's metrics.  The search is scipy's differential evolution
(seeded; `updating="deferred"`, so that each generation is a batch of independent runs the worker
processes map; `polish = true` adds scipy's L-BFGS-B from the best member, its gradient's runs a
batch too, for a smooth loss only: the loss of a chaotic metric has no gradient worth following).  Every
evaluation is kept in <out>/evals.jsonl as it finishes, and the same search run again takes the
ones it has: an interrupted fit resumes where it stopped.  A failed run costs the loss inf and is
recorded with its error; the others go on.

After the search: a slice through the best set along each free parameter's range (the others held at
the best: a profile without re-optimisation, cheaper and the same where the parameters are not
correlated; where they are, the slice's interval is too narrow), and the range where the loss stays
within 3.84 of its minimum (chi-square, one degree of freedom, 95 %), its ends found by bisection: a
parameter identifiable from the targets has a narrow one; one the targets do not constrain reaches
its range's bounds (None).  With polish (a smooth loss) also `ci95`, best +- 1.96 sd from the
Gauss-Newton covariance (J^T J)^-1 of the weighted residuals at the best: what the profiles give
where the model is linear over the interval, and the one that holds for correlated parameters.  <out>/fit.json holds the best set, its loss and chi-square per degree of
freedom, each parameter's range with its source and slice interval; fit.png the targets against the
model at the best set, slices.png the slices.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from systems.studies.spec import UNITS, Study, StudyError

CHI2_95_1 = 3.841458820694124  # scipy.stats.chi2.ppf(0.95, 1)


@dataclass
class Free:
    name: str
    lo: float          # SI
    hi: float
    unit: str | None
    source: str


@dataclass
class Target:
    at: dict
    value: float
    sigma: float
    metric: str | None = None  # its own metric, where the figure shows another one (default: fit.metric)


@dataclass
class FitSpec:
    metric: str
    free: list
    targets: list
    seed: int = 1
    maxiter: int = 30
    popsize: int = 8
    slice_points: int = 15
    polish: bool = False


def parse(study: Study, d) -> FitSpec:
    """The study's [fit] table, every problem at once (StudyError naming the study)."""
    problems = []
    if not isinstance(d, dict):
        raise StudyError(study.name, ["fit: a table ([fit]) with metric, [[fit.free]] and [[fit.target]]"])
    known = {"metric", "free", "target", "seed", "maxiter", "popsize", "slice_points", "polish"}
    problems += [f"fit: unknown key {k!r}; known: {', '.join(sorted(known))}" for k in d if k not in known]
    metric = d.get("metric")
    if not isinstance(metric, str) or not metric:
        problems.append("fit.metric: the name of the metric the targets are read in (a key of metrics.json)")
    free = []
    for i, f in enumerate(d.get("free", [])):
        name, rng, unit, source = f.get("name"), f.get("range"), f.get("unit"), f.get("source", "")
        where = f"fit.free[{i}] {name!r}"
        if not isinstance(name, str):
            problems.append(f"fit.free[{i}]: name = the parameter (topology NAME or BLOCK.PARAM)")
            continue
        if unit is not None and unit not in UNITS:
            problems.append(f"{where}: unit {unit!r} unknown; known: {', '.join(UNITS)} (or leave it out: SI)")
            continue
        if not (isinstance(rng, list) and len(rng) == 2 and all(isinstance(x, (int, float)) for x in rng)
                and all(math.isfinite(x) for x in rng) and rng[0] < rng[1]):
            problems.append(f"{where}: range = [lo, hi] with lo < hi, finite, got {rng!r}")
            continue
        if not isinstance(source, str) or not source.strip():
            problems.append(f"{where}: source = where the range comes from (a paper, a handbook, the seed's tables)")
        scale = UNITS[unit] if unit else 1.0
        free.append(Free(name, float(rng[0]) * scale, float(rng[1]) * scale, unit, source))
    if not free:
        problems.append("fit: at least one [[fit.free]] parameter")
    names = {f.name for f in free}
    targets = []
    for i, t in enumerate(d.get("target", [])):
        at, value, sigma, tm = t.get("at", {}), t.get("value"), t.get("sigma"), t.get("metric")
        if tm is not None and (not isinstance(tm, str) or not tm):
            problems.append(f"fit.target[{i}]: metric = a metric's name (or leave it out: fit.metric), got {tm!r}")
            tm = None
        if not isinstance(at, dict):
            problems.append(f"fit.target[{i}]: at = {{NAME = value, ...}}")
            at = {}
        if set(at) & names:
            problems.append(f"fit.target[{i}]: at sets {', '.join(sorted(set(at) & names))}, which is free")
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            problems.append(f"fit.target[{i}]: value = the number read, got {value!r}")
            continue
        if not isinstance(sigma, (int, float)) or not sigma > 0:
            problems.append(f"fit.target[{i}]: sigma = the reading uncertainty (> 0), got {sigma!r}")
            continue
        targets.append(Target(dict(at), float(value), float(sigma), tm))
    if not targets:
        problems.append("fit: at least one [[fit.target]] point")
    clash = names & set(study.fixed)
    if clash:
        problems.append(f"fit: {', '.join(sorted(clash))} is both free and fixed")
    ints = {k: d.get(k, v) for k, v in (("seed", 1), ("maxiter", 30), ("popsize", 8), ("slice_points", 15))}
    for k, v in ints.items():
        if not isinstance(v, int) or isinstance(v, bool) or v < (0 if k == "seed" else 1):
            problems.append(f"fit.{k}: a {'non-negative' if k == 'seed' else 'positive'} integer, got {v!r}")
    polish = d.get("polish", False)
    if not isinstance(polish, bool):
        problems.append(f"fit.polish: true (a local L-BFGS-B after the search: for a smooth loss) or false, got {polish!r}")
    if problems:
        raise StudyError(study.name, problems)
    return FitSpec(metric, free, targets, polish=polish, **ints)


class Loss:
    """The chi-square of a free set: one study point per target, run by the study layer's
    run_point (here, or in its worker processes: fit._Workers), so that both read the same
    system, engine and metric."""

    def __init__(self, study: Study, spec: FitSpec, fmu_dir=None):
        self.study, self.spec, self.fmu_dir = study, spec, fmu_dir
        self._base_dir = ()  # not yet known (None is a topology's)

    def point(self, x, target) -> dict:
        """The study point's values of the free set x at one target."""
        return {**{f.name: float(v) for f, v in zip(self.spec.free, x)}, **target.at}

    def payload(self, x, target) -> tuple:
        """(the point as run_point takes it, None), or (None, why its system cannot be made)."""
        from systems.studies.points import Maker, build_system, engine_for

        if self._base_dir == ():
            self._base_dir = Maker(self.study).base_dir
        try:
            system = build_system(self.study, self.point(x, target))
            return {"system": system.to_dict(), "base_dir": self._base_dir,
                    "engine": engine_for(self.study, system)}, None
        except Exception as e:  # noqa: BLE001 - a set that cannot be made is a result: loss inf, recorded
            return None, f"{type(e).__name__}: {e}"

    def model(self, x) -> tuple:
        """(the metric at each target, the first error or '')."""
        e = self(x)
        return e["model"], e["error"]

    def from_outcomes(self, x, outcomes) -> dict:
        """The evaluation of x from its points' (outcome, why): the outcome run_point gave, or
        None and why the point did not run or finish."""
        values, error = [], ""
        for t, (outcome, why) in zip(self.spec.targets, outcomes):
            name = t.metric or self.spec.metric
            v = outcome["metrics"].get(name) if outcome and outcome["status"] == "ok" else None
            values.append(float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else float("nan"))
            if not math.isfinite(values[-1]) and not error:
                error = (why or (outcome or {}).get("error") or f"metric {name!r} is {v!r}") + f" at {self.point(x, t)}"
        return {"x": [float(v) for v in x], "loss": self.chi2(values), "model": values, "error": error}

    def chi2(self, values) -> float:
        terms = [((v - t.value) / t.sigma) ** 2 for v, t in zip(values, self.spec.targets)]
        return float(sum(terms)) if all(math.isfinite(x) for x in terms) else math.inf

    def __call__(self, x) -> dict:
        """The evaluation of x, its points run in this process."""
        from systems.studies.runner import run_point

        outcomes = []
        for t in self.spec.targets:
            p, why = self.payload(x, t)
            outcomes.append((run_point(p, None, self.fmu_dir)[0] if p is not None else None, why))
        return self.from_outcomes(x, outcomes)


class Evaluations:
    """Every evaluation of a fit, in <out>/evals.jsonl, appended as it finishes: a search run again
    takes the ones it has (keyed by the exact free values) instead of running them."""

    def __init__(self, path: Path):
        self.path = path
        self.known = {}
        if path.exists():
            for line in path.read_text().splitlines():
                try:
                    e = json.loads(line)
                except ValueError:
                    continue  # a line cut by a kill: that evaluation runs again
                self.known[self.key(e["x"])] = e
        self.reused = 0

    @staticmethod
    def key(x):
        return tuple(float(v).hex() for v in x)

    def add(self, e):
        self.known[self.key(e["x"])] = e
        with open(self.path, "a") as f:
            f.write(json.dumps(e) + "\n")


def run_fit(study: Study, out: Path, workers=None, fmu_dir=None, progress=True) -> dict:
    """The search, the slices, fit.json and the plots; the fit's summary (fit.json's contents)."""
    from scipy.optimize import differential_evolution

    spec = parse(study, study.fit)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    loss = Loss(study, spec, fmu_dir)
    book = Evaluations(out / "evals.jsonl")
    workers = workers or len(os.sched_getaffinity(0))
    bounds = [(f.lo, f.hi) for f in spec.free]

    with _Workers(workers, study.run.get("timeout"), fmu_dir) if workers > 1 else _Serial() as pool:
        def evaluate(xs):
            xs = [list(map(float, x)) for x in xs]
            todo = [x for x in xs if Evaluations.key(x) not in book.known]
            book.reused += len(xs) - len(todo)
            for e in pool.map(loss, todo):
                book.add(e)
            return [book.known[Evaluations.key(x)]["loss"] for x in xs]

        def batch_map(f, xs):  # differential evolution's `workers`: a map over one generation
            return evaluate(list(xs))

        def objective(x):  # differential evolution's own function (its map above makes the calls)
            return evaluate([x])[0]

        result = differential_evolution(objective, bounds, seed=spec.seed, maxiter=spec.maxiter,
                                        popsize=spec.popsize, polish=False, updating="deferred",
                                        workers=batch_map)
        best_x = [float(v) for v in result.x]
        polished = None
        if spec.polish:
            best_x, polished = _polish(spec, best_x, evaluate)
        best_loss = evaluate([best_x])[0]
        slices = {}
        for i, f in enumerate(spec.free):
            grid = np.linspace(f.lo, f.hi, spec.slice_points)
            xs = [best_x[:i] + [float(g)] + best_x[i + 1:] for g in grid]
            slices[f.name] = (grid, np.array(evaluate(xs)))
        covariance = _covariance(spec, best_x, evaluate, book) if spec.polish else None
        crossings = _crossings(spec, best_x, best_loss, slices, evaluate,
                               covariance["slice_sd"] if covariance else None)
    best = book.known[Evaluations.key(best_x)]
    dof = len(spec.targets) - len(spec.free)
    summary = {
        "study": study.name, "metric": spec.metric, "loss": "chi-square: sum(((model - value) / sigma)^2)",
        "best": {f.name: v for f, v in zip(spec.free, best_x)},
        "best_given": {f.name: v / UNITS[f.unit] for f, v in zip(spec.free, best_x) if f.unit},
        "chi2": best["loss"], "dof": dof, "chi2_per_dof": best["loss"] / dof if dof > 0 else None,
        "targets": [{"at": t.at, "metric": t.metric or spec.metric, "value": t.value, "sigma": t.sigma, "model": m}
                    for t, m in zip(spec.targets, best["model"])],
        "free": [{"name": f.name, "range": [f.lo, f.hi], "unit": f.unit, "source": f.source,
                  "slice_ci95": crossings[f.name],
                  "ci95": None if covariance is None else [v - 1.96 * covariance["sd"][i], v + 1.96 * covariance["sd"][i]]}
                 for i, (f, v) in enumerate(zip(spec.free, best_x))],
        "covariance": covariance,
        # each slice's grid and loss (null: a set that could not run): a chaotic metric's loss is
        # jagged, and a grid point away from the best within chi-square + 3.84 says the slice's
        # interval, found by bisection about the best, is not the whole story
        "slices": {name: {"x": [float(v) for v in grid],
                          "loss": [float(v) if math.isfinite(v) else None for v in losses]}
                   for name, (grid, losses) in slices.items()},
        "search": {"method": "scipy.optimize.differential_evolution", "seed": spec.seed, "maxiter": spec.maxiter,
                   "popsize": spec.popsize, "generations": int(result.nit), "evaluations": len(book.known),
                   "reused": book.reused, "message": str(result.message)},
        "polish": polished,
        "failed": [e for e in book.known.values() if e.get("error")][:20],
        "engine": study.engine, "run": dict(study.run), "fixed": dict(study.fixed),
    }
    (out / "fit.json").write_text(json.dumps(summary, indent=2))
    _plots(out, spec, summary, slices)
    return summary


class _Workers:
    """The study layer's worker processes (systems.studies.pool.LocalPool) as the search's map:
    each evaluation one task of its targets' points.  A point past the study's [run] timeout, or
    whose worker died, is that evaluation's failure (loss inf, the reason kept), and a new
    worker takes the dead one's place; the other evaluations finish.  Each worker keeps its
    compiled loop across evaluations."""

    def __init__(self, n, timeout, fmu_dir):
        self.n, self.timeout, self.fmu_dir = n, timeout, fmu_dir
        self.pool = None

    def __enter__(self):
        from systems.studies.pool import LocalPool

        self.pool = LocalPool(self.n, self.timeout)
        return self

    def __exit__(self, *exc):
        self.pool.close(kill=exc[0] is not None)
        return False

    def map(self, loss, xs):
        xs = list(xs)
        waiting = list(range(len(xs)))
        got = [None] * len(xs)  # per set: [(outcome, why)] per target
        sent = {}  # set -> the targets its task runs, in the task's order
        done = 0
        while done < len(xs):
            while waiting and self.pool.idle():
                k = waiting.pop(0)
                made = [loss.payload(xs[k], t) for t in loss.spec.targets]
                got[k] = [(None, why) for _, why in made]  # a point that cannot be made keeps its reason
                sent[k] = [i for i, (p, _) in enumerate(made) if p is not None]
                if not sent[k]:
                    done += 1
                    continue
                self.pool.submit({"id": k, "points": [made[i][0] for i in sent[k]], "state": None, "carry": False,
                                  "fmu_dir": None if self.fmu_dir is None else str(self.fmu_dir)})
            for event in self.pool.poll():
                kind, k = event[0], event[1]["id"]
                if kind == "point":
                    got[k][sent[k][event[2]]] = (event[3], None)
                elif kind == "lost":  # this point and the task's later ones did not finish
                    for i in sent[k][event[2]:]:
                        got[k][i] = (None, event[4])
                elif kind == "done":
                    done += 1
        return [loss.from_outcomes(x, outcomes) for x, outcomes in zip(xs, got)]


class _Serial:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    @staticmethod
    def map(f, xs):
        return map(f, xs)


def _polish(spec, x0, evaluate, rel_step=1e-6, maxiter=50):
    """L-BFGS-B from the search's best within the ranges, on each parameter scaled to its range
    (k2 in N.m/rad and theta12 in rad differ by 10^4: unscaled, the quasi-Newton steps zigzag),
    its gradient by forward differences of rel_step of each range, the n + 1 runs of a gradient one
    batch: (the polished set, what the local search said).  For a smooth loss only (fit.polish)."""
    from scipy.optimize import minimize

    lo = np.array([f.lo for f in spec.free])
    span = np.array([f.hi - f.lo for f in spec.free])

    def real(u):
        return [float(v) for v in lo + span * np.clip(u, 0.0, 1.0)]

    def fun_and_grad(u):
        u = np.asarray(u, float)
        us = [np.array(v) for v in _difference_points(list(u), [rel_step] * len(u), [1.0] * len(u))]
        losses = evaluate([real(v) for v in us])
        grad = [(losses[i + 1] - losses[0]) / (us[i + 1][i] - u[i]) for i in range(len(u))]
        return losses[0], np.array(grad)

    u0 = (np.array(x0, float) - lo) / span
    res = minimize(fun_and_grad, u0, jac=True, method="L-BFGS-B", bounds=[(0.0, 1.0)] * len(u0),
                   options={"maxiter": maxiter})
    x = real(res.x)
    if not evaluate([x])[0] <= evaluate([list(x0)])[0]:  # a kink or a failed run: keep the search's best
        return list(x0), {"method": "L-BFGS-B", "kept": "the search's best", "message": str(res.message)}
    return x, {"method": "L-BFGS-B on the ranges scaled to [0, 1]", "iterations": int(res.nit),
               "message": str(res.message)}


def _difference_points(x, steps, hi):
    """x and, per coordinate i, x with steps[i] added to it (subtracted where that passes hi[i]):
    the points of a one-sided difference quotient that stays inside the range, so that a best
    set on its upper bound still has a derivative; divide by the signed step xs[i+1][i] - x[i]."""
    return [list(x)] + [[v + ((steps[i] if v + steps[i] <= hi[i] else -steps[i]) if j == i else 0.0)
                         for j, v in enumerate(x)] for i in range(len(x))]


def _covariance(spec, x, evaluate, book, rel_step=1e-6):
    """Gauss-Newton at the best set (a smooth loss: fit.polish): the Jacobian J of the weighted
    residuals (model - value) / sigma by forward differences, the n + 1 runs one batch, and the
    parameters' covariance (J^T J)^-1, which is what the profiles of a chi-square give where the
    model is linear over the interval: {"sd": [...], "correlation": [[...]]}, None if singular."""
    xs = _difference_points(list(x), [rel_step * (f.hi - f.lo) for f in spec.free], [f.hi for f in spec.free])
    evaluate(xs)  # the runs, one batch, into the book: their models are read from it
    sig = np.array([t.sigma for t in spec.targets])
    r = [np.array(book.known[Evaluations.key(y)]["model"]) / sig for y in xs]
    J = np.column_stack([(r[i + 1] - r[0]) / (xs[i + 1][i] - xs[0][i]) for i in range(len(x))])
    if not np.all(np.isfinite(J)):
        return None
    F = J.T @ J
    try:
        C = np.linalg.inv(F)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.diag(C) > 0):
        return None
    sd = np.sqrt(np.diag(C))
    # slice_sd: along one parameter with the others held, 1 / sqrt(F_ii) (the slices' own width)
    return {"sd": [float(v) for v in sd], "correlation": (C / np.outer(sd, sd)).round(6).tolist(),
            "slice_sd": [float(1.0 / math.sqrt(F[i, i])) if F[i, i] > 0 else None for i in range(len(x))]}


def _crossings(spec, best_x, best_loss, slices, evaluate, slice_sd=None, rel=0.05):
    """Each free parameter's 95 % slice interval: where the loss along it, the others at the best,
    crosses best + CHI2_95_1 on either side of the best, found by bisection between the best and the
    first slice point beyond the threshold (to rel of the crossing's distance from the best: the
    half-width to 5 %; every step one batch of runs for all parameters and sides); None for a side
    that stays below it up to the range's bound (not constrained that way by the targets).  With
    slice_sd (Gauss-Newton, a smooth loss) the quadratic's crossing best -+ 1.96 slice_sd is tried
    first, and kept where the loss there is within 0.25 of the level (one batch instead of ten)."""
    level = best_loss + CHI2_95_1
    brackets = {}  # (i, side) -> [inside, outside]
    out = {f.name: [None, None] for f in spec.free}
    guessed = set()
    if slice_sd:
        tries = [(i, side, best_x[i] + (-1.0 if side == 0 else 1.0) * math.sqrt(CHI2_95_1) * sd)
                 for i, sd in enumerate(slice_sd) if sd for side in (0, 1)]
        tries = [(i, side, g) for i, side, g in tries if spec.free[i].lo <= g <= spec.free[i].hi]
        losses = evaluate([best_x[:i] + [g] + best_x[i + 1:] for i, _, g in tries])
        for (i, side, g), v in zip(tries, losses):
            if abs(v - level) <= 0.25:
                out[spec.free[i].name][side] = float(g)
                guessed.add((i, side))
    for i, f in enumerate(spec.free):
        grid, losses = slices[f.name]
        b = best_x[i]
        for side, sel in ((0, grid < b), (1, grid > b)):
            if (i, side) in guessed:
                continue
            beyond = [g for g, v in zip(grid[sel], losses[sel]) if not v <= level]
            if beyond:
                outside = max(beyond) if side == 0 else min(beyond)
                brackets[(i, side)] = [b, float(outside)]
    while brackets:
        keys = list(brackets)
        mids = [0.5 * sum(brackets[k]) for k in keys]
        xs = [best_x[:i] + [m] + best_x[i + 1:] for (i, _), m in zip(keys, mids)]
        for k, m, v in zip(keys, mids, evaluate(xs)):
            brackets[k][0 if v <= level else 1] = m
        for (i, side) in keys:
            f = spec.free[i]
            inside, outside = brackets[(i, side)]
            if abs(outside - inside) <= rel * abs(inside - best_x[i]) or abs(outside - inside) <= 1e-12 * (f.hi - f.lo):
                out[f.name][side] = 0.5 * (inside + outside)
                del brackets[(i, side)]
    return out


def _plots(out, spec, summary, slices):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    xs = np.arange(len(spec.targets))
    ax.errorbar(xs, [t.value for t in spec.targets], yerr=[1.96 * t.sigma for t in spec.targets], fmt="o",
                label="target (95 % of its reading)")
    ax.plot(xs, [t["model"] for t in summary["targets"]], "s", mfc="none", label="model at the best set")
    ax.set_xticks(xs, [", ".join([f"{k}={v:g}" for k, v in t.at.items()] + ([t.metric] if t.metric else [])) or "-"
                       for t in spec.targets],
                  rotation=30, ha="right", fontsize=8)
    ax.set_ylabel(spec.metric)
    ax.set_title(f"{summary['study']}: chi2 {summary['chi2']:.3g}, " + ", ".join(
        f"{k} = {v:.4g}" for k, v in summary["best"].items()), fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fit.png", dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, len(slices), figsize=(4 * len(slices), 3.5), squeeze=False)
    free = {f.name: f for f in spec.free}
    for ax, (name, (grid, losses)) in zip(axes[0], slices.items()):
        unit = free[name].unit
        scale = UNITS[unit] if unit else 1.0  # drawn in the unit the fit file gives the range in
        x, losses = np.asarray(grid) / scale, np.asarray(losses, float)
        ok = np.isfinite(losses)
        level = summary["chi2"] + CHI2_95_1
        ax.plot(x[ok], losses[ok], "o-", ms=3)
        finite = losses[ok]
        # chi-square over decades when it spans them (a loss with a floor: log about its smallest)
        if finite.size and finite.min() > 0 and finite.max() > 10 * finite.min():
            ax.set_yscale("log")
        top = finite.max() if finite.size else level
        if not ok.all():  # a set that could not be run (its error in evals.jsonl) costs inf: marked at the top
            ax.plot(x[~ok], np.full((~ok).sum(), top), "x", color="C3", label="not run (a named error)")
        ax.axhline(level, color="0.5", ls="--", lw=0.8, label="best + 3.84 (95 %)")
        ax.axvline(summary["best"][name] / scale, color="C3", lw=0.8)
        ax.set_xlabel(f"{name} [{unit or 'SI'}]")
        ax.set_ylabel("chi-square")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(out / "slices.png", dpi=110)
    plt.close(fig)
