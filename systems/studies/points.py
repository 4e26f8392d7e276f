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
    names = list(study.fixed) + study.swept() + ([study.replicates["parameter"]] if study.replicates else [])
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
    first = study.values_at(0)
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
    if "topology" in study.source:
        problems += _aliases(study, top, block, first)
    if problems:
        raise StudyError(study.name, problems)


def _alternatives(study, name, value):
    """Other values of a topology parameter to build with: the axis's other values, the
    topology's default, a nearby number."""
    out = [v for v in (study.axis(name).values if name in [a.name for a in study.axes] else []) if v != value]
    default = topologies.get(study.source["topology"]).DEFAULTS[name][0]
    out.append(default)
    if isinstance(value, float):
        out.append(value * 1.25 + 1e-9)
    elif isinstance(value, int) and not isinstance(value, bool):
        out += [value - 1, value + 1]
    return [v for v in out if v != value]


def _moved(a, b) -> set:
    """The BLOCK.PARAM names whose values differ between two Systems of the same topology."""
    out = set()
    for name, blk in a.blocks.items():
        other = b.blocks.get(name)
        for k in set(blk.params) | set(other.params if other else {}):
            if other is None or repr(blk.params.get(k)) != repr(other.params.get(k)):
                out.add(f"{name}.{k}")
    return out


def _aliases(study, top, block, first) -> list:
    """Two names for one parameter: a topology parameter whose every effect is a block parameter
    the study also names as BLOCK.PARAM (k1 and clutch.k1).  Both would be applied, the block
    name last, so the topology name's values would silently not run.  Found by building the
    point with the topology parameter changed and seeing which block parameters move.  A
    topology parameter that moves more than the overridden ones (gear, with mesh.b fixed) still
    runs its values, and the override is taken as meant."""
    if not top or not block:
        return []
    values = {k: v for k, v in {**study.fixed, **first}.items() if "." not in k}
    base = build_system(study, values, blocks=False)
    where = lambda x: "[fixed]" if x in study.fixed else "[sweep]"  # noqa: E731
    problems = []
    for name in top:
        for alt in _alternatives(study, name, values[name]):
            try:
                other = build_system(study, {**values, name: alt}, blocks=False)
            except Exception:  # noqa: BLE001 - a value the topology refuses tells nothing; try the next
                continue
            moved = _moved(base, other)
            if moved and moved <= set(block):
                names = ", ".join(f"{n} {where(n)}" for n in sorted(moved))
                problems.append(f"{name} {where(name)} and {names} name one parameter (the topology's {name} sets "
                                f"{', '.join(sorted(moved))}); the block name would override {name}, whose values "
                                "would not run: give it once")
            break
    return problems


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
    blocks_given = any("." in k for k in over)
    if "topology" in study.source:
        mod = topologies.get(study.source["topology"])
        top = {k: (float(v) if isinstance(mod.DEFAULTS[k][0], float) and isinstance(v, int) else v)
               for k, v in top.items()}
        start = top.get("start", mod.DEFAULTS["start"][0]) if "start" in mod.DEFAULTS else None
        # with block values to come, the operating point is found once, after them (not also before)
        system = mod.build(**(dict(top, start="rest") if blocks_given and start is not None else top))
        if blocks_given and start is not None:
            system.info["start"] = start
    else:
        system = System.from_toml(study.source["system"])
        run.update(top)  # a system file's top-level names are run settings (stop, step, ...)
    for k, v in over.items():
        if "." in k:
            b, p = k.split(".", 1)
            system.blocks[b].params[p] = _typed(system, k, v)
    if blocks_given and "topology" in study.source:  # the operating point of the point's own parameters
        topologies.with_start(system)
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


class Maker:
    """Makes point i of a study from its values, the same way for every caller, so that a point
    made again (to check a point file against the study) gets the same key."""

    def __init__(self, study: Study):
        self.study = study
        self.base_dir = None if "topology" in study.source else str(System.from_toml(study.source["system"]).base_dir)
        self.given_of = {a.name: a for a in study.axes if a.unit}

    def __call__(self, i, values) -> Point:
        system = build_system(self.study, values)
        given = {f"{n} [{self.given_of[n].unit}]": self.given_of[n].given[self.given_of[n].values.index(v)]
                 for n, v in values.items() if n in self.given_of}
        return Point(i, values, given, system.to_dict(), self.base_dir, engine_for(self.study, system))

    def independent(self, i, values=None) -> Point:
        p = self(i, self.study.values_at(i) if values is None else values)
        what = {"system": p.system, "engine": p.engine}
        if self.study.replicates:  # an ensemble is other numbers than its first run
            what["replicates"] = self.study.replicates
        p.key = digest(what)
        return p


def iter_points(study: Study):
    """Every point of the study, with its key, in the table's order, made as they are taken: a
    10^6-point grid starts at once and costs the memory of one point.  A continuation study
    groups its points into lines first (systems.studies.points._lines)."""
    check_names(study)
    make = Maker(study)
    if study.continuation is not None:
        yield from _lines(study, study.combinations(), make)
        return
    for i, values in enumerate(study.iter_combinations()):
        yield make.independent(i, values)


def expand(study: Study) -> list:
    """Every point of the study, with its key, in the table's order."""
    return list(iter_points(study))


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
