"""Everything wrong with a System, found at once and before any FMU is started: unknown block,
type, port or parameter, a map that names no port, a parameter out of range, wrong causality,
an input fed twice, an input without a default left unconnected, a unit mismatch, a record
entry that names nothing, a step or horizon that is not positive.

The block types' ports come from components.catalog; a block played by another tool's FMU is
checked against that FMU's modelDescription (System.ports), so its FMU file must exist.  A block
of type "fmu" is checked against its modelDescription alone: its parameters' types and ranges,
a connection's variable types (Real, Integer, Boolean) beside its units, every input connected
or given a constant, its declared bonds; and the whole system for an algebraic loop (a cycle of
direct feedthrough, from the specs' `depends` and the FMUs' ModelStructure).
"""
from __future__ import annotations

import math
import numbers

from components.catalog import SPECS
from components.errors import BadInput
from components.ports import ParameterError

from systems.model.scheduling import order


class SystemError_(BadInput):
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
        b = system.blocks[name]
        for p in ps.values():
            if p.causality != "input" or (name, p.name) in fed:
                continue
            if b.open and p.name not in b.params:
                # FMI 2.0 gives every input a start value, so it cannot tell a placeholder from a
                # value meant to hold: a third-party FMU's input must be connected or set
                problems.append(f"input {name}.{p.name} of {b.fmu} is not connected; connect it or give it "
                                f"a constant in params ({p.name} = ...), its start value "
                                f"{_start(system, name, p.name, fmu_dir)} is not taken silently")
            elif not p.has_default:
                problems.append(f"input {name}.{p.name} is not connected and has no default (start) value")
    problems += _bonds(system, ports)
    if len(ports) == len(system.blocks):  # every block readable: its dependencies are known
        problems += _loops(system, list(fed.values()), fmu_dir)
    problems += _record(system, ports) + _timing(system)
    if problems:
        raise SystemError_(system.name, problems)


def _label(name, b):
    return f"block {name!r} ({b.type})"


def _blocks(system, fmu_dir):
    """(ports of every readable block, problems of the blocks themselves)."""
    problems, ports = [], {}
    for name, b in system.blocks.items():
        if b.open:
            found, more = _open_block(system, name, b, fmu_dir)
            problems += more
            if found is not None:
                ports[name] = found
            continue
        if b.bonds or b.node:
            problems.append(f"{_label(name, b)}: bonds and node are declared by the type {b.type} itself; "
                            "only a block of type 'fmu' declares its own")
        if b.type not in SPECS:
            problems.append(f"block {name!r}: unknown type {b.type!r}; known: {', '.join(SPECS)}, "
                            "or 'fmu' for any FMI 2.0 co-simulation FMU")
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
        src, dst = ports[c.src][c.output], ports[c.dst][c.input]
        if src.type != dst.type or src.type == "String":
            problems.append(f"connection '{c}': type mismatch, {src.type} -> {dst.type} "
                            "(a connection carries Real, Integer or Boolean values of one type)")
        if src.unit and dst.unit and src.unit != dst.unit:
            problems.append(f"connection '{c}': unit mismatch, {src.unit} -> {dst.unit}")
    return fed, problems


def _open_block(system, name, b, fmu_dir):
    """(ports or None, problems) of a block of type "fmu": everything from its modelDescription."""
    label = f"block {name!r} (fmu {b.fmu!r})"
    if b.fmu is None:
        return None, [f"block {name!r}: type 'fmu' needs fmu = \"path/to/file.fmu\""]
    path = system.fmu_path(name, fmu_dir)
    if not path.exists():
        return None, [f"{label}: FMU file {str(path)!r} does not exist"]
    try:
        from systems.model.modeldescription import read

        description = read(path)
        ports = system.ports(name, fmu_dir)
    except Exception as e:  # an unreadable FMU
        return None, [f"{label}: cannot read {b.fmu!r}: {e}"]
    problems = []
    if description.model_identifier is None:
        problems.append(f"{label}: not a co-simulation FMU (no CoSimulation element in its modelDescription)")
    if b.map:
        problems.append(f"{label}: map renames a catalog type's ports; a type 'fmu' block uses its FMU's "
                        f"own variable names ({', '.join(list(ports)[:6])}, ...)")
    for k, value in b.params.items():
        p = ports.get(k)
        if p is None or p.causality == "output":
            what = "an output" if p is not None else "no such variable"
            problems.append(f"{label}: params names {k!r}: {what}; settable: "
                            + ", ".join(n for n, q in ports.items() if q.causality in ("parameter", "input")))
            continue
        why = _value_problem(p, value)
        if why:
            problems.append(f"{label}: {p.causality} {k!r} = {value!r}: {why}")
    return ports, problems


def _value_problem(p, value):
    """Why a value does not fit a variable of an FMU (its type, then its declared min/max), or None."""
    if p.type == "String":
        return None if isinstance(value, str) else "expected a string (String variable)"
    if p.type == "Boolean":
        return None if isinstance(value, bool) else "expected true or false (Boolean variable)"
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return f"expected a number ({p.type} variable)"
    if p.type == "Integer" and value != int(value):
        return "expected an integer (Integer variable)"
    if not math.isfinite(value):
        return "expected a finite number"
    lo = None if p.min is None else float(p.min)
    hi = None if p.max is None else float(p.max)
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        return (f"outside the FMU's declared range [{'-inf' if lo is None else p.min}, "
                f"{'+inf' if hi is None else p.max}] {p.unit}").rstrip()
    return None


def _start(system, name, port, fmu_dir):
    from systems.model.modeldescription import read

    return read(system.fmu_path(name, fmu_dir)).variables[port].start


def _bonds(system, ports):
    """A type "fmu" block's declared bonds must name its own ports, with the right causality."""
    problems = []
    for name, b in system.blocks.items():
        if not b.open or name not in ports:
            continue
        ps, label = ports[name], f"block {name!r} (fmu {b.fmu!r})"

        def check(port, kind, what):
            p = ps.get(port)
            if p is None or p.causality != kind or p.type != "Real":
                problems.append(f"{label}: {what} {port!r} is not a Real {kind} of its FMU")

        for torque, speed in b.bonds.items():
            check(torque, "output", "bond torque")
            check(speed, "input", "bond speed")
        if b.node:
            unknown = set(b.node) - {"phi", "w", "torques"}
            if unknown or not {"phi", "w"} <= set(b.node):
                problems.append(f"{label}: node needs phi and w (outputs) and torques (inputs); "
                                f"got {', '.join(sorted(b.node))}")
            else:
                check(b.node["phi"], "output", "node angle")
                check(b.node["w"], "output", "node speed")
                for t in b.node.get("torques", []):
                    check(t, "input", "node torque")
    return problems


def _loops(system, connections, fmu_dir):
    """An algebraic loop among the connections whose ports exist, named before any FMU starts
    (the master would refuse it later)."""
    try:
        deps = {name: system.dependencies(name, fmu_dir) for name in system.blocks}
        order(connections, deps)
    except ValueError as e:
        foreign = [n for n, b in system.blocks.items() if b.fmu is not None]
        return [f"{e}" + (f" (through another tool's FMU: {', '.join(foreign)})" if foreign else "")]
    return []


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


def _no_port(system, block, port):
    b = system.blocks[block]
    if b.open:
        return f"{block}'s FMU {b.fmu} has no parameter, input or output {port!r}"
    if b.fmu is not None and port in {v.name for v in SPECS[b.type].variables}:
        return f"{block}'s FMU {b.fmu} has no variable {b.variable(port)!r} for port {port!r} (check its map)"
    return f"{block} ({b.type}) has no port {port!r}"
