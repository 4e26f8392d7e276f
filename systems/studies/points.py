"""A study's points: each one's System (built in the parent, so the key is what runs), its
engine and its key.

The key is a hash of everything that defines a point's numbers: the whole System after the
overrides (every block parameter, the wiring, step, stop, sampling, the settle window), the
engine that runs it and, on a continuation line, the key of the point it starts from.  A
changed study file (another fixed value, another step) therefore gives other keys, and the
points computed before are not reused for it.  The code's version is not part of the key (a
commit during a long study would void it); every row records it instead.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field

from components.catalog import SPECS

from systems import topologies
from systems.model import System
from systems.studies.spec import RUN_KEYS, Study, StudyError


@dataclass
class Point:
    index: int              # position in the study's table
    values: dict            # swept name -> SI value
    given: dict             # "name [unit]" -> value as the study gave it (axes with a unit)
    system: dict            # System.to_dict() of what runs
    base_dir: str | None
    engine: str
    key: str = ""
    line: int | None = None     # continuation line (None: an independent point)
    branch: str | None = None   # up / down
    pos: int | None = None      # position on its line (both branches in order)
    info: dict = field(default_factory=dict)


def _split(study, names):
    """(topology-level names, BLOCK.PARAM names)."""
    return [n for n in names if "." not in n], [n for n in names if "." in n]


def check_names(study: Study):
    """Unknown topology parameters, blocks or block parameters named by the study, all at once,
    before any point is built."""
    names = list(study.fixed) + study.swept()
    top, block = _split(study, names)
    problems = []
    if "topology" in study.source:
        try:
            known = topologies.get(study.source["topology"]).DEFAULTS
        except KeyError as e:
            raise StudyError(study.name, [str(e.args[0])]) from None
        problems += [f"{n!r} is not a parameter of topology {study.source['topology']!r}; known: {', '.join(known)}"
                     for n in top if n not in known]
    else:
        problems += [f"{n!r}: a system file takes BLOCK.PARAM names and the run settings "
                     f"({', '.join(RUN_KEYS[:-1])}) only" for n in top if n not in RUN_KEYS[:-1]]
    if problems:
        raise StudyError(study.name, problems)
    first = study.combinations()[0]
    system = build_system(study, {k: v for k, v in {**study.fixed, **first}.items() if "." not in k}, blocks=False)
    for n in block:
        b, p = n.split(".", 1)
        if b not in system.blocks:
            problems.append(f"{n!r}: no block {b!r}; blocks: {', '.join(system.blocks)}")
            continue
        spec = SPECS.get(system.blocks[b].type)
        if spec is not None and p not in [v.name for v in spec.parameters]:
            problems.append(f"{n!r}: {b} ({system.blocks[b].type}) has no parameter {p!r}; "
                            f"parameters: {', '.join(v.name for v in spec.parameters)}")
    if problems:
        raise StudyError(study.name, problems)


def _typed(system, name, value):
    """A block parameter declared Real gets a float (one numba specialisation for every point)."""
    b, p = name.split(".", 1)
    spec = SPECS.get(system.blocks[b].type)
    if spec is not None and isinstance(value, int) and not isinstance(value, bool):
        var = next((v for v in spec.parameters if v.name == p), None)
        if var is not None and getattr(var, "type", "Real") == "Real":
            return float(value)
    return value


def build_system(study: Study, values: dict, blocks=True) -> System:
    """The System of one point: the source, the fixed overrides, the point's values, the run settings."""
    over = {**study.fixed, **values}
    if not blocks:
        over = {k: v for k, v in over.items() if "." not in k}
    top = {k: v for k, v in over.items() if "." not in k}
    run = dict(study.run)
    if "topology" in study.source:
        mod = topologies.get(study.source["topology"])
        top = {k: (float(v) if isinstance(mod.DEFAULTS[k][0], float) and isinstance(v, int) else v)
               for k, v in top.items()}
        system = mod.build(**top)
    else:
        system = System.from_toml(study.source["system"])
        run.update(top)  # a system file's top-level names are run settings (stop, step, ...)
    for k, v in over.items():
        if "." in k:
            b, p = k.split(".", 1)
            system.blocks[b].params[p] = _typed(system, k, v)
    if "stop" in run:
        system.stop = float(run["stop"])
    if "step" in run:
        system.step = float(run["step"])
    if "output_interval" in run:
        system.output_interval = float(run["output_interval"])
    if "settle" in run:
        system.info["t_settle"] = float(run["settle"])
    return system


def engine_for(study: Study, system: System) -> str:
    """The engine that runs the point, as `run --engine` chooses it."""
    from systems.engines.run import choose

    return choose(system, study.engine)[0]


def digest(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:20]


def expand(study: Study) -> list:
    """Every point of the study, with its key, in the table's order."""
    check_names(study)
    combos = study.combinations()
    base_dir = None if "topology" in study.source else str(System.from_toml(study.source["system"]).base_dir)
    given_of = {a.name: a for a in study.axes if a.unit}

    def make(i, values):
        system = build_system(study, values)
        given = {f"{n} [{given_of[n].unit}]": given_of[n].given[given_of[n].values.index(v)]
                 for n, v in values.items() if n in given_of}
        return Point(i, values, given, system.to_dict(), base_dir, engine_for(study, system))

    if study.continuation is None:
        points = [make(i, v) for i, v in enumerate(combos)]
        for p in points:
            p.key = digest({"system": p.system, "engine": p.engine})
        return points
    return _lines(study, combos, make)


def _lines(study, combos, make):
    """Continuation: the points that differ only in the followed parameter form a line, run in
    the parameter's order up, then down from where up ended.  Each key chains the one before,
    so a point is reused only if the whole path that led to it is the same."""
    par = study.continuation["parameter"]
    lines = {}
    for v in combos:
        rest = tuple(sorted((k, repr(x)) for k, x in v.items() if k != par))
        lines.setdefault(rest, []).append(v)
    points, i = [], 0
    for line_no, members in enumerate(lines.values()):
        members = sorted(members, key=lambda v: v[par])
        order = []
        for branch in study.continuation["branches"]:
            order += [(branch, v) for v in (members if branch == "up" else members[::-1])]
        prev = None
        for pos, (branch, v) in enumerate(order):
            p = make(i, v)
            p.line, p.branch, p.pos = line_no, branch, pos
            p.key = digest({"system": p.system, "engine": p.engine, "branch": branch, "from": prev})
            prev = p.key
            points.append(p)
            i += 1
    return points
