"""Everything wrong with a System, found at once and before any FMU is started: unknown block,
type, port or parameter, a map that names no port, a parameter out of range, wrong causality,
an input fed twice, an input without a default left unconnected, a unit mismatch, a record
entry that names nothing, a step or horizon that is not positive.

The block types' ports come from components.catalog; a block played by another tool's FMU is
checked against that FMU's modelDescription (System.ports), so its FMU file must exist.
"""
from __future__ import annotations

import math

from components.catalog import SPECS
from components.ports import ParameterError

from ..exchange.modeldescription import read
from .scheduling import order


class SystemError_(ValueError):
    """Everything wrong with a system description: one line per problem, each naming the system."""

    def __init__(self, system, problems):
        self.system, self.problems = system, list(problems)
        super().__init__("\n".join(self.lines()))

    def lines(self) -> list:
        return [f"system {self.system!r}: {p}" for p in self.problems]


def validate(system, fmu_dir=None):
    """Raise SystemError_ listing every problem of the system."""
    ports, problems = _blocks(system, fmu_dir)
    fed, more = _connections(system, ports)
    problems += more
    for name, ps in ports.items():
        for p in ps.values():
            if p.causality == "input" and (name, p.name) not in fed and not p.has_default:
                problems.append(f"input {name}.{p.name} is not connected and has no default (start) value")
    problems += _record(system, ports) + _timing(system)
    if not problems:
        problems += _loops(system, ports)
    if problems:
        raise SystemError_(system.name, problems)


def _label(name, b):
    return f"block {name!r} ({b.type})"


def _blocks(system, fmu_dir):
    """(ports of every readable block, problems of the blocks themselves)."""
    problems, ports = [], {}
    for name, b in system.blocks.items():
        if b.type not in SPECS:
            problems.append(f"block {name!r}: unknown type {b.type!r}; known: {', '.join(SPECS)}")
            continue
        label = _label(name, b)
        if b.fmu is not None:
            path = system.fmu_path(name, fmu_dir)
            if not path.exists():
                problems.append(f"{label}: FMU file {str(path)!r} does not exist")
                continue
        try:
            ports[name] = system.ports(name, fmu_dir)
        except Exception as e:  # an unreadable FMU
            problems.append(f"{label}: cannot read {b.fmu!r}: {e}")
            continue
        spec = SPECS[b.type]
        known = {v.name for v in spec.parameters}
        if b.fmu is not None:
            for port in b.map:
                if port not in {v.name for v in spec.variables}:
                    problems.append(f"{label}: map names {port!r}, which is not a port of {b.type}")
        for p in b.params:
            if p not in known:
                problems.append(f"{label}: unknown parameter {p!r}; known: "
                                + ", ".join(v.name for v in spec.parameters))
        if b.fmu is None:
            try:
                spec.checked({k: v for k, v in b.params.items() if k in known})
            except ParameterError as e:
                problems.append(f"{label}: {str(e).removeprefix(f'{spec.name}: ')}")
    return ports, problems


def _connections(system, ports):
    """(input -> the connection feeding it, problems of the connections)."""
    problems, fed = [], {}
    for c in system.connections:
        ok = True
        for block, port, kind in ((c.src, c.output, "output"), (c.dst, c.input, "input")):
            if block not in system.blocks:
                problems.append(f"connection '{c}': unknown block {block!r}")
                ok = False
            elif block in ports:
                p = ports[block].get(port)
                if p is None:
                    problems.append(f"connection '{c}': {_no_port(system, block, port)}")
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
    return fed, problems


def _record(system, ports):
    problems = []
    for r in system.record:
        block, _, port = r.partition(".")
        if block not in system.blocks:
            problems.append(f"record {r!r}: unknown block {block!r}")
        elif block in ports and port not in ports[block]:
            problems.append(f"record {r!r}: {_no_port(system, block, port)}")
    return problems


def _seconds(value) -> bool:
    """A time the engines can count steps with: a finite number > 0 (not a bool, not text)."""
    return (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            and value > 0)


def _timing(system):
    problems = [f"{key} = {getattr(system, key)!r} must be a finite number > 0 s" for key in ("step", "stop")
                if not _seconds(getattr(system, key))]
    oi = system.output_interval
    if oi is not None:
        if not _seconds(oi):
            problems.append(f"output_interval = {oi!r} must be a finite number > 0 s")
        elif _seconds(system.step) and oi < system.step:
            problems.append(f"output_interval = {oi!r} s is shorter than the step {system.step!r} s")
    return problems


def _loops(system, ports):
    """An algebraic loop (a cycle of direct feedthrough) named before any engine starts."""
    deps = {}
    for name, b in system.blocks.items():
        if b.fmu is None:
            spec = SPECS[b.type]
            every = {v.name for v in spec.inputs}
            deps[name] = {b.variable(v.name): (every if v.depends is None else set(v.depends))
                          for v in spec.outputs}
        else:
            deps[name] = dict(read(system.fmu_path(name, None)).dependencies)
    try:
        order(system.fmu_connections(), deps)
    except ValueError as e:
        return [str(e)]
    return []


def _no_port(system, block, port):
    b = system.blocks[block]
    if b.fmu is not None and port in {v.name for v in SPECS[b.type].variables}:
        return f"{block}'s FMU {b.fmu} has no variable {b.variable(port)!r} for port {port!r} (check its map)"
    return f"{block} ({b.type}) has no port {port!r}"
