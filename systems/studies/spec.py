"""A study file (TOML) read into a Study: what to run, what to vary, what to keep.

    name = "ri_k1"                      # default: the file's stem
    topology = "driveline"              # or: system = "my_system.toml" (relative to this file)
    engine = "auto"                     # auto | compiled | fmu | fmpy | libcosim

    [fixed]                             # overrides every point shares: topology parameters or BLOCK.PARAM
    H1 = 0.1
    "clutch.k_h" = 5e3

    [sweep]                             # the axes; their cartesian product (a grid) unless zipped
    k1 = {log = [0.05, 5.0], n = 10, unit = "N.m/deg"}   # log range; unit: converted to SI here
    gear = [1, 2, 3, 4, 5]              # a list
    zip = [["theta12", "k2"]]           # optional: these axes vary together (equal lengths); zip = true: all

    [[points]]                          # optional: an explicit list of points (each a table of values),
    H1 = 0.0                            # multiplied with the sweep's grid
    [[points]]
    H1 = 0.3

    [run]                               # per-point run settings
    stop = 0.5                          # simulated time [s]
    settle = 0.25                       # metrics from t >= settle [s] (the topology's t_settle)
    step = 5e-6                         # communication step [s] (optional)
    output_interval = 1e-4              # [s] (optional)
    timeout = 120                       # wall-clock limit of one point [s]; the worker is killed past it

    [metrics]
    keep = ["RI", "clutch_dtheta_mean_deg"]   # default: every scalar metric of the topology

    [replicates]                        # optional: each point run over start phases, its metrics the
    parameter = "engine.p1"             # ensemble's: replicate k of n has BLOCK.PARAM + 2 pi k / n [rad]
    n = 4                               # replicates to begin with (at least 2)
    precision = {metric = "RI", rel = 0.05}  # optional: n doubled (the new phases between the old)
    max = 32                            # until the ensemble's 95 % half-width is <= rel of its mean, or n = max

    [continuation]                      # optional: follow one axis in order from the previous end state
    parameter = "src.f1"
    branches = ["up", "down"]           # default: up, then down from where up ended

    [artefacts]                         # optional, kept per point in its points/<key>.json
    spectra = ["out.a"]                 # amplitude spectrum of these signals over the settle window,
    fmax = 6000.0                       # up to fmax [Hz] (default: Nyquist), in `bins` bins (default 256),
    bins = 256                          # each bin's largest amplitude (peaks survive the binning)
    states = ["mesh.state"]             # share of the settle window in each value of these integer signals
    poincare = ["mesh.x", "mesh.x_dot"] # these signals once per excitation period from the settle time on
    period = 1e-3                       # [s] the excitation period (default: the system's info
                                        # excitation_period, which internal_pair sets to 1/f_mesh)
    orbit_periods = 4                   # also keep the last 4 periods of these signals whole (phase
                                        # diagrams, force histories; default 0), at most 100 samples each

Values are SI (the blocks' units, docs/ports.md) unless an axis names a `unit` from UNITS, which
is converted here, at the edge; the table then has both the SI column and the given one.
"""
from __future__ import annotations

import itertools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from components.errors import BadInput
from components.units import DEG, NMM

ENGINES = ("auto", "compiled", "fmu", "fmpy", "libcosim")
RUN_KEYS = ("stop", "settle", "step", "output_interval", "timeout")
TOP_KEYS = {"name", "topology", "system", "engine", "fixed", "sweep", "points", "run", "metrics", "continuation", "fit",
            "description", "artefacts", "replicates"}
REPLICATE_KEYS = ("parameter", "n", "max", "precision")
ARTEFACT_KEYS = ("spectra", "fmax", "bins", "states", "poincare", "period", "orbit_periods")
BRANCHES = ("up", "down")

# unit a study may give a value in -> factor to the SI unit the blocks take (docs/conventions.md)
UNITS = {
    "deg": DEG, "N.m/deg": 1.0 / DEG, "N.m.s/deg": 1.0 / DEG, "N.mm": NMM, "N.mm/rad": NMM, "N.mm/deg": NMM / DEG,
    "mm": 1e-3, "um": 1e-6, "rpm": 2.0 * math.pi / 60.0, "kHz": 1e3,
}


class StudyError(BadInput):
    """A study file that cannot be run: every problem at once, each naming the study."""

    def __init__(self, study, problems):
        self.study, self.problems = study, list(problems)
        super().__init__("\n".join(self.lines()))

    def lines(self):
        return [f"study {self.study!r}: {p}" for p in self.problems]


@dataclass
class Axis:
    name: str               # topology parameter or BLOCK.PARAM
    values: list            # SI
    unit: str | None = None  # the unit the study gave them in (None: SI)
    given: list | None = None  # the values as given, in `unit`


@dataclass
class Study:
    name: str
    source: dict            # {"topology": name} or {"system": absolute path}
    engine: str = "auto"
    fixed: dict = field(default_factory=dict)
    axes: list = field(default_factory=list)       # [Axis]
    zipped: list = field(default_factory=list)     # [[axis name, ...]]: groups that vary together
    points: list = field(default_factory=list)     # explicit [{name: value}]
    run: dict = field(default_factory=dict)
    keep: list | None = None                       # metric names; None: every scalar
    continuation: dict | None = None               # {"parameter": name, "branches": [...]}
    artefacts: dict | None = None                  # {"spectra": [...], "fmax", "bins", "states": [...]}
    fit: dict | None = None                        # the [fit] table as given (systems.studies.fit parses it)
    replicates: dict | None = None                 # {"parameter", "n", "max", "precision": {metric, rel} | None}
    path: Path | None = None
    text: str = ""                                  # the file as read, kept beside the table

    def axis(self, name) -> Axis:
        return next(a for a in self.axes if a.name == name)

    def swept(self) -> list:
        """The names that vary between points, in the table's column order."""
        names = [a.name for a in self.axes]
        for p in self.points:
            names += [k for k in p if k not in names]
        return names

    def groups(self) -> list:
        """The factors of the product, in order: each axis (a zipped group as one) as its list of
        {name: value}, then the explicit points; the grid's last factor varies fastest."""
        groups, seen = [], set()
        for a in self.axes:
            if a.name in seen:
                continue
            group = next((g for g in self.zipped if a.name in g), [a.name])
            seen.update(group)
            cols = [self.axis(n).values for n in group]
            groups.append([dict(zip(group, vals)) for vals in zip(*cols)])
        if self.points:
            groups.append([dict(p) for p in self.points])
        return groups

    def count(self) -> int:
        """How many points, without making them (a 10^6-point grid is a product of short axes)."""
        return math.prod(len(g) for g in self.groups())

    def values_at(self, i: int) -> dict:
        """Point i's swept values {name: SI value}: i read as a mixed-radix number over groups()."""
        groups = self.groups()
        picks = []
        for g in reversed(groups):
            i, r = divmod(i, len(g))
            picks.append(g[r])
        out = {}
        for part in reversed(picks):
            out.update(part)
        return out

    def iter_combinations(self):
        """Every point's swept values {name: SI value}, in the study's order, one at a time."""
        for combo in itertools.product(*self.groups()):
            d = {}
            for part in combo:
                d.update(part)
            yield d

    def combinations(self) -> list:
        return list(self.iter_combinations())


def _range(name, spec, problems):
    """An axis's values from a list or a {lin|log = [a, b], n = N} table."""
    if isinstance(spec, list):
        if not spec:
            problems.append(f"sweep {name}: empty list")
        return list(spec)
    if isinstance(spec, dict):
        kind = [k for k in ("lin", "log") if k in spec]
        extra = set(spec) - {"lin", "log", "n", "unit", "values"}
        if extra:
            problems.append(f"sweep {name}: unknown key(s) {', '.join(sorted(extra))}; known: lin, log, n, unit, values")
        if "values" in spec:
            return list(spec["values"])
        if len(kind) != 1 or not isinstance(spec.get(kind[0]), list) or len(spec[kind[0]]) != 2:
            problems.append(f"sweep {name}: give a list, or lin = [first, last] or log = [first, last] with n")
            return []
        a, b = (float(v) for v in spec[kind[0]])
        n = spec.get("n")
        if not isinstance(n, int) or n < 1:
            problems.append(f"sweep {name}: n must be an integer >= 1, got {n!r}")
            return []
        if kind[0] == "log":
            if a <= 0 or b <= 0:
                problems.append(f"sweep {name}: a log range needs positive ends, got [{a}, {b}]")
                return []
            return [a] if n == 1 else [math.exp(math.log(a) + (math.log(b) - math.log(a)) * i / (n - 1))
                                       for i in range(n)]
        return [a] if n == 1 else [a + (b - a) * i / (n - 1) for i in range(n)]
    problems.append(f"sweep {name}: expected a list or a table (lin/log, n), got {type(spec).__name__}")
    return []


def _distinct_finite(name, si, given, problems):
    """An axis whose values repeat would give two points one key and lose a row of the table;
    a NaN or an infinity is no parameter value (NaN also compares unequal to itself)."""
    bad = [g for v, g in zip(si, given) if isinstance(v, float) and not math.isfinite(v)]
    if bad:
        problems.append(f"sweep {name}: {', '.join(repr(b) for b in bad)} is not a finite number")
    seen, repeated = set(), []
    for v, g in zip(si, given):
        if isinstance(v, float) and not math.isfinite(v):
            continue
        key = repr(v)
        if key in seen and g not in repeated:
            repeated.append(g)
        seen.add(key)
    if repeated:
        problems.append(f"sweep {name}: the value(s) {', '.join(repr(r) for r in repeated)} appear more than once; "
                        "each point needs its own value (a replicate belongs on an axis of its own, e.g. a start phase)")


def _uniform(values):
    """A list with any float in it becomes all floats, so that one compiled loop serves every
    point (numba specialises on the argument types)."""
    if any(isinstance(v, float) for v in values) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                         for v in values):
        return [float(v) for v in values]
    return values


def parse(d: dict, path: Path | None = None, text: str = "") -> Study:
    name = d.get("name") or (path.stem if path else "study")
    problems = [f"unknown top-level key {k!r}; known: {', '.join(sorted(TOP_KEYS))}" for k in d if k not in TOP_KEYS]
    if ("topology" in d) == ("system" in d):
        problems.append("name exactly one of topology = NAME or system = FILE")
    source = {}
    if "topology" in d:
        source = {"topology": d["topology"]}
    elif "system" in d:
        p = Path(d["system"])
        p = p if p.is_absolute() or path is None else (path.parent / p)
        if not p.exists():
            problems.append(f"system file {str(p)!r} does not exist")
        source = {"system": str(p.resolve())}
    engine = d.get("engine", "auto")
    if engine not in ENGINES:
        problems.append(f"engine {engine!r}: allowed {', '.join(ENGINES)}")
    sweep = dict(d.get("sweep", {}))
    zipped = sweep.pop("zip", [])
    axes = []
    for key, spec in sweep.items():
        values = _range(key, spec, problems)
        unit = spec.get("unit") if isinstance(spec, dict) else None
        if unit is not None and unit not in UNITS:
            problems.append(f"sweep {key}: unit {unit!r} unknown; known: {', '.join(UNITS)} (or leave it out: SI)")
            unit = None
        given = list(values) if unit else None
        si = [v * UNITS[unit] for v in values] if unit else values
        _distinct_finite(key, si, values, problems)
        axes.append(Axis(key, _uniform(si), unit, given))
    if zipped is True:
        zipped = [[a.name for a in axes]] if axes else []
    if not isinstance(zipped, list) or not all(isinstance(g, list) for g in zipped):
        problems.append("sweep zip: give a list of lists of axis names, or zip = true")
        zipped = []
    names = {a.name: a for a in axes}
    for g in zipped:
        unknown = [n for n in g if n not in names]
        if unknown:
            problems.append(f"sweep zip: {', '.join(unknown)} not among the sweep's axes ({', '.join(names)})")
        elif len({len(names[n].values) for n in g}) > 1:
            problems.append(f"sweep zip {g}: the zipped axes need equal lengths, got "
                            + ", ".join(f"{n}: {len(names[n].values)}" for n in g))
    run = dict(d.get("run", {}))
    for k in run:
        if k not in RUN_KEYS:
            problems.append(f"run.{k}: unknown; known: {', '.join(RUN_KEYS)}")
        elif not isinstance(run[k], (int, float)) or run[k] <= 0:
            problems.append(f"run.{k} must be a positive number of seconds, got {run[k]!r}")
    metrics = d.get("metrics", {})
    keep = metrics.get("keep") if isinstance(metrics, dict) else None
    cont = d.get("continuation")
    if cont is not None:
        par = cont.get("parameter")
        if par not in names:
            problems.append(f"continuation.parameter {par!r} must be one of the sweep's axes ({', '.join(names)})")
        elif any(par in g for g in zipped):
            problems.append(f"continuation.parameter {par!r} cannot be zipped with other axes")
        branches = cont.get("branches", list(BRANCHES))
        if not branches or any(b not in BRANCHES for b in branches) or len(set(branches)) != len(branches):
            problems.append(f"continuation.branches {branches!r}: a list of distinct 'up', 'down'")
        extra = set(cont) - {"parameter", "branches"}
        if extra:
            problems.append(f"continuation: unknown key(s) {', '.join(sorted(extra))}; known: parameter, branches")
        cont = {"parameter": par, "branches": list(branches)}
    points = d.get("points", [])
    if not isinstance(points, list) or not all(isinstance(p, dict) for p in points):
        problems.append("points: an array of tables ([[points]])")
        points = []
    clash = [k for p in points for k in p if k in names]
    if clash:
        problems.append(f"points: {', '.join(sorted(set(clash)))} also swept in [sweep]")
    fixed = d.get("fixed", {})
    both = [k for k in fixed if k in names or any(k in p for p in points)]
    if both:
        # the swept value would silently win over the fixed one
        problems.append(f"fixed: {', '.join(sorted(both))} also swept ([sweep] or [[points]]); give each "
                        "parameter in one place")
    artefacts = d.get("artefacts")
    if artefacts is not None:
        artefacts = _artefacts(artefacts, problems)
    replicates = d.get("replicates")
    if replicates is not None:
        replicates = _replicates(replicates, problems, cont is not None, names, points)
    if problems:
        raise StudyError(name, problems)
    return Study(artefacts=artefacts, fit=d.get("fit"), replicates=replicates, name=name, source=source, engine=engine, fixed=dict(d.get("fixed", {})), axes=axes, zipped=zipped,
                 points=points, run=run, keep=keep, continuation=cont, path=path, text=text)


def _replicates(r, problems, continuation, swept, points):
    """The [replicates] table checked: every problem named, with the allowed values."""
    if not _table("replicates", r, REPLICATE_KEYS, problems):
        return None
    par = r.get("parameter")
    if not isinstance(par, str) or "." not in par:
        problems.append(f"replicates.parameter {par!r}: a block's phase as BLOCK.PARAM [rad] (e.g. 'engine.p1')")
    elif par in swept or any(par in p for p in points):
        problems.append(f"replicates.parameter {par!r} is also swept: the replicates shift the point's own value")
    n = r.get("n", 4)
    if not isinstance(n, int) or isinstance(n, bool) or n < 2:
        problems.append(f"replicates.n {n!r}: an integer >= 2 (an ensemble of one has no spread)")
        n = 4
    most = r.get("max", n)
    if not isinstance(most, int) or isinstance(most, bool) or most < n:
        problems.append(f"replicates.max {most!r}: an integer >= replicates.n ({n})")
        most = n
    precision = r.get("precision")
    if precision is not None:
        if not isinstance(precision, dict) or set(precision) != {"metric", "rel"}:
            problems.append("replicates.precision: {metric = NAME, rel = FRACTION}")
            precision = None
        elif not isinstance(precision["rel"], (int, float)) or not 0.0 < precision["rel"] < 1.0:
            problems.append(f"replicates.precision.rel {precision['rel']!r}: a fraction of the mean in (0, 1)")
            precision = None
        else:
            precision = {"metric": str(precision["metric"]), "rel": float(precision["rel"])}
    if continuation:
        problems.append("replicates: not with [continuation] (a line carries one end state from point to point)")
    return {"parameter": par, "n": n, "max": most, "precision": precision}


def _table(name, value, keys, problems) -> bool:
    """Whether a section is a table; its keys outside `keys` named as a problem."""
    if not isinstance(value, dict):
        problems.append(f"{name}: a table ({', '.join(keys)})")
        return False
    extra = set(value) - set(keys)
    if extra:
        problems.append(f"{name}: unknown key(s) {', '.join(sorted(extra))}; known: {', '.join(keys)}")
    return True


def _artefacts(a, problems):
    if not _table("artefacts", a, ARTEFACT_KEYS, problems):
        return None
    out = {"spectra": a.get("spectra", []), "states": a.get("states", []), "fmax": a.get("fmax"),
           "bins": a.get("bins", 256), "poincare": a.get("poincare", []), "period": a.get("period"),
           "orbit_periods": a.get("orbit_periods", 0)}
    for k in ("spectra", "states", "poincare"):
        if not isinstance(out[k], list) or not all(isinstance(x, str) and "." in x for x in out[k]):
            problems.append(f"artefacts.{k}: a list of recorded signals BLOCK.OUTPUT, got {out[k]!r}")
    if out["fmax"] is not None and (not isinstance(out["fmax"], (int, float)) or out["fmax"] <= 0):
        problems.append(f"artefacts.fmax must be a positive frequency [Hz], got {out['fmax']!r}")
    if out["period"] is not None and (not isinstance(out["period"], (int, float)) or out["period"] <= 0):
        problems.append(f"artefacts.period must be a positive time [s], got {out['period']!r}")
    if not isinstance(out["orbit_periods"], int) or not 0 <= out["orbit_periods"] <= 50:
        problems.append(f"artefacts.orbit_periods must be an integer in [0, 50], got {out['orbit_periods']!r}")
    if not isinstance(out["bins"], int) or not 2 <= out["bins"] <= 4096:
        problems.append(f"artefacts.bins must be an integer in [2, 4096], got {out['bins']!r}")
    return out


def load(path) -> Study:
    path = Path(path).resolve()
    try:
        if not path.is_file():  # a device or a FIFO would block or fill memory
            why = "does not exist" if not path.exists() else "is not a regular file"
            raise StudyError(path.stem, [f"study file {str(path)!r} {why}"])
        text = path.read_bytes().decode("utf-8")
        d = tomllib.loads(text)
    except OSError as e:
        raise StudyError(path.stem, [f"cannot read the study file {str(path)!r}: {e.strerror or e}"]) from None
    except UnicodeDecodeError as e:
        raise StudyError(path.stem, [f"{str(path)!r} is not a TOML file (not UTF-8 text: {e.reason})"]) from None
    except tomllib.TOMLDecodeError as e:
        raise StudyError(path.stem, [f"{path}: not valid TOML: {e}"]) from None
    return parse(d, path, text)
