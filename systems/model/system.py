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

    [blocks.engine]             # any FMI 2.0 co-simulation FMU, with its own ports:
    type = "fmu"
    fmu = "EngineMap.fmu"
    params = { torqueMax = 120.0, throttle = 0.4 }  # parameters, or a constant for an input
    bonds = { crankTorque = "crankSpeed" }          # optional: torque output -> speed input

Port names in connections and record are always the block type's own
(docs/ports.md); `map` translates them for a swapped FMU, names it leaves
out are taken as they are.  A block of type "fmu" has no catalog type: its
ports, their types (Real, Integer, Boolean, String), units, start values and
output dependencies are its modelDescription's (docs/open_systems.md).  validate() lists every problem at once: unknown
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

from systems.model.modeldescription import read
from systems.model.connection import Connection
from systems.model.validation import SystemError_, validate


FMU = "fmu"  # the block type of an arbitrary FMU, described by its own modelDescription


@dataclass
class Port:
    name: str       # the block type's port name
    variable: str   # the FMU's variable name (after the map)
    causality: str  # parameter | input | output
    unit: str
    has_default: bool
    type: str = "Real"  # Real | Integer | Boolean | String (an Enumeration is an Integer)
    min: object = None
    max: object = None


@dataclass
class Block:
    type: str
    params: dict = field(default_factory=dict)
    fmu: str | None = None
    map: dict = field(default_factory=dict)
    # a type "fmu" block's power bonds, which its FMU cannot declare (components.ports.BlockSpec):
    # as a force element {torque output: speed input}, as a node {"phi": .., "w": .., "torques": [..]}
    bonds: dict = field(default_factory=dict)
    node: dict = field(default_factory=dict)

    @property
    def open(self) -> bool:
        """An arbitrary FMU (type "fmu"), not a block of the catalog."""
        return self.type == FMU

    def variable(self, port: str) -> str:
        return self.map.get(port, port)

    def fmu_parameters(self) -> dict:
        """The parameters as the FMU takes them: FMU variable names (after the map), and a law
        chosen by name (k_model = "cai") as the Integer code its FMU variable holds."""
        spec = None if self.open else SPECS.get(self.type)
        declared = {v.name: v for v in spec.parameters} if spec is not None else {}
        out = {}
        for k, v in self.params.items():
            var = declared.get(k)
            if var is not None and var.options and isinstance(v, str) and v in var.options:
                v = var.options[v]
            out[self.variable(k)] = v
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
    info: dict = field(default_factory=dict)  # topology values no block owns (t_settle, derived quantities)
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
        """The block type's ports, resolved to the variables of the FMU that plays it; for a
        type "fmu" block every parameter, input and output of its FMU, under its own name."""
        b = self.blocks[name]
        if b.open:
            return {v.name: Port(v.name, v.name, v.causality, v.unit, v.start is not None, v.kind, v.min, v.max)
                    for v in read(self.fmu_path(name, fmu_dir)).variables.values()
                    if v.causality in ("parameter", "input", "output")}
        spec = SPECS[b.type]
        foreign = read(self.fmu_path(name, fmu_dir)).variables if b.fmu is not None else None
        ports = {}
        for v in spec.variables:
            var = b.variable(v.name)
            if foreign is None:
                ports[v.name] = Port(v.name, var, v.kind, v.unit, v.start is not None, v.type, v.min, v.max)
            elif var in foreign:
                f = foreign[var]
                ports[v.name] = Port(v.name, var, f.causality, f.unit, f.start is not None, f.kind, f.min, f.max)
        return ports

    def dependencies(self, name: str, fmu_dir: Path | None = None) -> dict:
        """output port -> the set of input ports it depends on at the same instant: the block
        spec's `depends` for a catalog block, its FMU's ModelStructure otherwise."""
        b = self.blocks[name]
        if b.fmu is None:
            spec = SPECS[b.type]
            every = {v.name for v in spec.inputs}
            return {v.name: (every if v.depends is None else set(v.depends)) for v in spec.outputs}
        deps = read(self.fmu_path(name, fmu_dir)).dependencies
        if b.open:
            return {o: set(i) for o, i in deps.items()}
        port = {b.variable(v.name): v.name for v in SPECS[b.type].variables}
        return {port[o]: {port[i] for i in ins if i in port} for o, ins in deps.items() if o in port}

    def param(self, block: str, name: str):
        """The value of a block parameter that runs: the block's own, or its type's default.
        Metrics and plots read parameters here, so each has one owner, the block."""
        b = self.blocks[block]
        if name in b.params:
            return b.params[name]
        if b.open:
            var = read(self.fmu_path(block, None)).variables[name]
            return var.start
        var = SPECS[b.type].var(name)
        if var.kind != "parameter":
            raise KeyError(f"{block} ({b.type}): {name!r} is an {var.kind}, not a parameter")
        return var.start

    def fmu_connections(self) -> list:
        """The connections in the variable names of the FMUs that play the blocks (after each map)."""
        b = self.blocks
        return [Connection(c.src, b[c.src].variable(c.output), c.dst, b[c.dst].variable(c.input))
                for c in self.connections]

    def validate(self, fmu_dir: Path | None = None) -> "System":
        """Every problem at once (systems.model.validation); raises SystemError_."""
        validate(self, fmu_dir)
        return self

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
                if not b.open or b.map:
                    entry["map"] = dict(b.map)
            if b.bonds:
                entry["bonds"] = dict(b.bonds)
            if b.node:
                entry["node"] = dict(b.node)
            d["blocks"][name] = entry
        return d

    def to_toml(self, path) -> Path:
        path = Path(path)
        path.write_bytes(tomli_w.dumps(self.to_dict()).encode())
        return path

    @classmethod
    def from_dict(cls, d: dict, base_dir=None) -> "System":
        """A System from plain data (a TOML file's tables); every malformed entry is one line of
        the SystemError_ it raises, never a TypeError from a constructor."""
        d = dict(d)
        name = d.get("name", "?")
        problems = []
        blocks = {}
        raw = d.pop("blocks", {})
        if not isinstance(raw, dict):
            raw, problems = {}, [f"'blocks' must be a table of blocks, not {type(raw).__name__}"]
        keys = {"type", "params", "fmu", "map", "bonds", "node"}
        for k, v in raw.items():
            if not isinstance(v, dict):
                problems.append(f"block {k!r}: expected a table with type = ..., not {v!r}")
            elif "type" not in v or set(v) - keys:
                extra = ", ".join(sorted(set(v) - keys))
                problems.append(f"block {k!r}: " + (f"unknown key(s) {extra}; known: {', '.join(sorted(keys))}"
                                                    if extra else "no type = \"...\""))
            elif not all(isinstance(v.get(t, {}), dict) for t in ("params", "map", "bonds", "node")):
                problems.append(f"block {k!r}: params, map, bonds and node must be tables")
            else:
                blocks[k] = Block(**v)
        known = {"name", "kind", "step", "stop", "connections", "record", "output_interval", "info"}
        problems += [f"unknown top-level key {k!r}; known: {', '.join(sorted(known))}" for k in sorted(set(d) - known)]
        for key in ("connections", "record"):
            if not isinstance(d.get(key, []), list):
                problems.append(f"{key} must be a list of strings, not {d[key]!r}")
        if not problems:
            for c in d.get("connections", []):
                try:
                    Connection.parse(c)
                except (ValueError, TypeError):
                    problems.append(f"connection {c!r}: expected 'block.output -> block.input'")
        if problems:
            raise SystemError_(name, problems)
        return cls(blocks=blocks, base_dir=base_dir, **d)

    @classmethod
    def from_toml(cls, path) -> "System":
        """A system file; an unreadable file or a TOML error (syntax, a table declared twice) is a
        SystemError_ naming the file, the line and the column."""
        path = Path(path)
        try:
            if not path.is_file():  # a device or a FIFO would block or fill memory
                why = "does not exist" if not path.exists() else "is not a regular file"
                raise SystemError_(str(path), [f"system file {why}"])
            with open(path, "rb") as f:
                data = tomllib.load(f)
        except OSError as e:
            raise SystemError_(str(path), [f"cannot read the system file: {e.strerror or e}"]) from None
        except UnicodeDecodeError as e:
            raise SystemError_(str(path), [f"not a TOML file (not UTF-8 text: {e.reason})"]) from None
        except tomllib.TOMLDecodeError as e:
            raise SystemError_(str(path), [f"TOML error: {e}"]) from None
        return cls.from_dict(data, base_dir=path.parent)

    def copy(self) -> "System":
        return System.from_dict(self.to_dict(), base_dir=self.base_dir)
