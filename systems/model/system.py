"""Declarative system description: blocks, connections, what to record.

A System is plain data, written in Python or loaded from a TOML file that a
user can edit without code:

    name = "two_inertias"
    step = 1e-5            # communication step [s]
    stop = 0.1             # [s]
    output_interval = 1e-4 # [s]
    connections = ["J1.phi -> spring.phi_a", "spring.tau_a -> J1.tau_a", ...]
    record = ["J1.w", "spring.tau"]

    [blocks.J1]
    type = "Inertia"            # a block of the catalog: fmus/Inertia.fmu
    params = { J = 2e-3 }

    [blocks.spring]             # the same block from another tool's FMU:
    type = "SpringDamper"
    fmu = "ForeignSpring.fmu"
    map = { c = "stiffness", phi_a = "angleA", tau_a = "torqueA" }   # our name -> theirs

Port names in connections and record are always the block type's own
(docs/ports.md); `map` translates them for a swapped FMU, names it leaves
out are taken as they are.  validate() lists every problem at once: unknown
block, type, port or parameter, wrong causality, an input fed twice, an
input without a default left unconnected, a unit mismatch, a parameter out
of range.
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import tomli_w

from components.catalog import SPECS
from components.ports import ParameterError

from .scheduling import Connection


class SystemError_(ValueError):
    """Everything wrong with a system description, one problem per line."""

    def __init__(self, system, problems):
        self.problems = list(problems)
        super().__init__(f"system {system!r} is not valid:\n  - " + "\n  - ".join(self.problems))


@dataclass
class Port:
    name: str       # the block type's port name
    variable: str   # the FMU's variable name (after the map)
    causality: str  # parameter | input | output
    unit: str
    has_default: bool


@dataclass
class Block:
    type: str
    params: dict = field(default_factory=dict)
    fmu: str | None = None
    map: dict = field(default_factory=dict)

    def variable(self, port: str) -> str:
        return self.map.get(port, port)


def _fmu_ports(path: Path):
    """name -> (causality, unit, has_start) of an FMU's variables."""
    from fmpy import read_model_description

    md = read_model_description(str(path), validate=False)
    out = {}
    for v in md.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""
        out[v.name] = (v.causality, unit, v.start is not None)
    return out


@dataclass
class System:
    name: str
    blocks: dict
    connections: list
    record: list = field(default_factory=list)
    step: float = 1e-5
    stop: float = 0.1
    output_interval: float | None = None
    kind: str = ""          # topology name, for its metrics and plots
    info: dict = field(default_factory=dict)  # topology values the metrics need (radii, ...)
    base_dir: Path | None = None  # relative FMU paths in a TOML file are relative to it

    def __post_init__(self):
        self.blocks = {k: (v if isinstance(v, Block) else Block(**v)) for k, v in self.blocks.items()}
        self.connections = [Connection.parse(c) for c in self.connections]

    # -- ports ---------------------------------------------------------------------------
    def fmu_path(self, name: str, fmu_dir: Path) -> Path:
        b = self.blocks[name]
        if b.fmu is None:
            return Path(fmu_dir) / f"{b.type}.fmu"
        p = Path(b.fmu)
        return p if p.is_absolute() or self.base_dir is None else self.base_dir / p

    def ports(self, name: str, fmu_dir: Path | None = None) -> dict:
        """The block type's ports, resolved to the variables of the FMU that plays it."""
        b = self.blocks[name]
        spec = SPECS[b.type]
        foreign = _fmu_ports(self.fmu_path(name, fmu_dir)) if b.fmu is not None else None
        ports = {}
        for v in spec.variables:
            var = b.variable(v.name)
            if foreign is None:
                ports[v.name] = Port(v.name, var, v.kind, v.unit, v.start is not None)
            elif var in foreign:
                caus, unit, has_start = foreign[var]
                ports[v.name] = Port(v.name, var, caus, unit, has_start)
        return ports

    # -- checks -------------------------------------------------------------------------
    def validate(self, fmu_dir: Path | None = None):
        problems = []
        ports = {}
        for name, b in self.blocks.items():
            if b.type not in SPECS:
                problems.append(f"block {name!r}: unknown type {b.type!r}; known: {', '.join(SPECS)}")
                continue
            if b.fmu is not None:
                path = self.fmu_path(name, fmu_dir)
                if not path.exists():
                    problems.append(f"block {name!r}: FMU file {str(path)!r} does not exist")
                    continue
            try:
                ports[name] = self.ports(name, fmu_dir)
            except Exception as e:  # an unreadable FMU
                problems.append(f"block {name!r}: cannot read {b.fmu!r}: {e}")
                continue
            spec = SPECS[b.type]
            if b.fmu is not None:
                for port in b.map:
                    if port not in {v.name for v in spec.variables}:
                        problems.append(f"block {name!r}: map names {port!r}, which is not a port of {b.type}")
            for p in b.params:
                if p not in {v.name for v in spec.parameters}:
                    problems.append(f"block {name!r}: unknown parameter {p!r} of {b.type}; known: "
                                    + ", ".join(v.name for v in spec.parameters))
            if b.fmu is None:
                try:
                    spec.checked({k: v for k, v in b.params.items() if k in {x.name for x in spec.parameters}})
                except ParameterError as e:
                    problems.append(f"block {name!r}: {e}")
        fed = {}
        for c in self.connections:
            ok = True
            for block, port, kind in ((c.src, c.output, "output"), (c.dst, c.input, "input")):
                if block not in self.blocks:
                    problems.append(f"connection '{c}': unknown block {block!r}")
                    ok = False
                elif block in ports:
                    p = ports[block].get(port)
                    if p is None:
                        problems.append(f"connection '{c}': {self._no_port(block, port)}")
                        ok = False
                    elif p.causality != kind:
                        problems.append(f"connection '{c}': {block}.{port} is an {p.causality}, not an {kind}")
                        ok = False
                else:
                    ok = False
            if not ok:
                continue
            if (c.dst, c.input) in fed:
                problems.append(f"input {c.dst}.{c.input} is fed twice: by '{fed[(c.dst, c.input)]}' and by '{c}'")
            fed[(c.dst, c.input)] = c
            u_src, u_dst = ports[c.src][c.output].unit, ports[c.dst][c.input].unit
            if u_src and u_dst and u_src != u_dst:
                problems.append(f"connection '{c}': unit mismatch, {u_src} -> {u_dst}")
        for name, ps in ports.items():
            for p in ps.values():
                if p.causality == "input" and (name, p.name) not in fed and not p.has_default:
                    problems.append(f"input {name}.{p.name} is not connected and has no default (start) value")
        for r in self.record:
            block, _, port = r.partition(".")
            if block not in self.blocks:
                problems.append(f"record {r!r}: unknown block {block!r}")
            elif block in ports and port not in ports[block]:
                problems.append(f"record {r!r}: {self._no_port(block, port)}")
        for key in ("step", "stop"):
            if not (getattr(self, key) > 0):
                problems.append(f"{key} = {getattr(self, key)!r} must be > 0 s")
        if self.output_interval is not None and self.output_interval < self.step:
            problems.append(f"output_interval = {self.output_interval!r} s is shorter than the step {self.step!r} s")
        if problems:
            raise SystemError_(self.name, problems)
        return self

    def _no_port(self, block, port):
        b = self.blocks[block]
        if b.fmu is not None and port in {v.name for v in SPECS[b.type].variables}:
            return f"{block}'s FMU {b.fmu} has no variable {b.variable(port)!r} for port {port!r} (check its map)"
        return f"{block} ({b.type}) has no port {port!r}"

    # -- files --------------------------------------------------------------------------
    def to_dict(self) -> dict:
        d = {"name": self.name, "kind": self.kind, "step": self.step, "stop": self.stop,
             "connections": [str(c) for c in self.connections], "record": list(self.record)}
        if self.output_interval is not None:
            d["output_interval"] = self.output_interval
        if self.info:
            d["info"] = dict(self.info)
        d["blocks"] = {}
        for name, b in self.blocks.items():
            entry = {"type": b.type, "params": dict(b.params)}
            if b.fmu is not None:
                entry["fmu"] = b.fmu
                entry["map"] = dict(b.map)
            d["blocks"][name] = entry
        return d

    def to_toml(self, path) -> Path:
        path = Path(path)
        path.write_bytes(tomli_w.dumps(self.to_dict()).encode())
        return path

    @classmethod
    def from_dict(cls, d: dict, base_dir=None) -> "System":
        d = dict(d)
        blocks = {k: Block(**v) for k, v in d.pop("blocks", {}).items()}
        known = {"name", "kind", "step", "stop", "connections", "record", "output_interval", "info"}
        unknown = set(d) - known
        if unknown:
            raise SystemError_(d.get("name", "?"), [f"unknown top-level key {k!r}; known: {', '.join(sorted(known))}"
                                                    for k in sorted(unknown)])
        return cls(blocks=blocks, base_dir=base_dir, **d)

    @classmethod
    def from_toml(cls, path) -> "System":
        path = Path(path)
        with open(path, "rb") as f:
            return cls.from_dict(tomllib.load(f), base_dir=path.parent)

    def copy(self) -> "System":
        return System.from_dict(self.to_dict(), base_dir=self.base_dir)
