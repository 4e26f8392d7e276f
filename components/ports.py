"""Declarations of a block's variables, written once.

The FMU's modelDescription.xml, the parameter checks and (later) the system
validation all read these declarations, so a port's name, unit and range live
in one place.  Nothing here imports numpy: this module travels inside every
FMU and runs in each doStep.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

# imported here, not lazily: inside an FMU the package may be found on a path that a freed
# instance of another FMU of the same build has already deleted
from .errors import BadInput
from .runtime import BoundBlock

PARAMETER = "parameter"
INPUT = "input"
OUTPUT = "output"


class ParameterError(BadInput):
    """A parameter outside the range its physics allows.

    The message names the block, the parameter, the value and the allowed
    range, because that is what the user needs to fix it.
    """

    def __init__(self, block: str, name: str, value, allowed: str):
        self.block, self.name, self.value, self.allowed = block, name, value, allowed
        super().__init__(f"{block}: parameter {name} = {value!r} is out of range; allowed: {allowed}")


@dataclass(frozen=True)
class Axis:
    """One degree of freedom whose motion an integrator owns: its position, speed and acceleration
    outputs, and the parameters that start them."""

    position: str
    speed: str
    acceleration: str
    position_start: str
    speed_start: str


@dataclass(frozen=True)
class Var:
    """One variable of a block.

    kind: parameter | input | output.  type: Real | Integer.
    min/max are written into the modelDescription and enforced for
    parameters; `exclusive` makes the bounds strict (J > 0, not J >= 0).
    """

    name: str
    kind: str
    unit: str
    description: str
    start: Optional[float] = None
    min: Optional[float] = None
    max: Optional[float] = None
    exclusive_min: bool = False
    exclusive_max: bool = False
    type: str = "Real"
    depends: Optional[tuple] = None  # outputs: the inputs it depends on at the same instant (None: all)
    options: Optional[dict] = None  # Integer parameters that select a law: name -> code (codes stay valid)
    # outputs: a change of this (integer) output is an event a master may land a step on: a contact
    # begins or ends, a stage changes (the FMI 3.0 build returns early there: docs/native.md)
    event: bool = False

    def allowed(self) -> str:
        if self.type == "String":
            return "text"
        if self.options:
            return " or ".join(f"{n!r} ({c})" for n, c in self.options.items())
        lo = "-inf" if self.min is None else repr(self.min)
        hi = "+inf" if self.max is None else repr(self.max)
        left = "(" if (self.exclusive_min or self.min is None) else "["
        right = ")" if (self.exclusive_max or self.max is None) else "]"
        return f"{left}{lo}, {hi}{right} {self.unit}".rstrip()

    def check(self, block: str, value) -> float:
        """Return the value if it is a finite number inside the range, else raise."""
        if self.type == "String":
            if not isinstance(value, str):
                raise ParameterError(block, self.name, value, "a string")
            return value
        if self.options and isinstance(value, str):
            if value not in self.options:
                raise ParameterError(block, self.name, value, self.allowed())
            return self.options[value]
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            try:
                v = float(value) if isinstance(value, str) else None
            except ValueError:
                v = None
            if v is None:
                raise ParameterError(block, self.name, value, "a number in " + self.allowed())
            value = v
        v = float(value)
        if math.isnan(v) or math.isinf(v):
            raise ParameterError(block, self.name, value, "a finite number in " + self.allowed())
        if self.min is not None and (v < self.min or (self.exclusive_min and v == self.min)):
            raise ParameterError(block, self.name, value, self.allowed())
        if self.max is not None and (v > self.max or (self.exclusive_max and v == self.max)):
            raise ParameterError(block, self.name, value, self.allowed())
        if self.type == "Integer":
            if v != int(v):
                raise ParameterError(block, self.name, value, "an integer in " + self.allowed())
            return int(v)
        return v


def param(name, unit, description, start, min=None, max=None, exclusive_min=False,
          exclusive_max=False, type="Real", options=None) -> Var:
    if options:  # a law chosen by name: the codes 0..n-1 are its FMU values
        type, min, max = "Integer", min if min is not None else 0, max if max is not None else len(options) - 1
    return Var(name, PARAMETER, unit, description, start, min, max, exclusive_min, exclusive_max, type,
               options=dict(options) if options else None)


class CrossCheckError(ParameterError):
    """A parameter in its own range that breaks a rule with others (names[0] is the one the rule
    is about)."""

    def __init__(self, block: str, names, values: dict, rule: str):
        self.block, self.names, self.values = block, tuple(names), values
        self.name, self.value, self.allowed = self.names[0], values.get(self.names[0]), rule
        given = ", ".join(f"{n} = {values[n]!r}" for n in self.names[1:] if n in values)
        ValueError.__init__(self, f"{block}: parameter {self.name} = {self.value!r} is out of range"
                                  f"{' given ' + given if given else ''}; allowed: {rule}")


def rule(names, holds: Callable[[dict], bool], text: str):
    """A cross-check: holds(params) is True when the parameters named fit together."""
    def check(p):
        return None if holds(p) else (tuple(names), text)
    check.names, check.text = tuple(names), text
    return check


def inp(name, unit, description, start=0.0) -> Var:
    return Var(name, INPUT, unit, description, start)


def out(name, unit, description, type="Real", depends=None, event=False) -> Var:
    """depends: the inputs the output reacts to within a communication point
    (direct feedthrough); () for an output that is a state, None for all.  event: its changes
    are the block's events (Var.event)."""
    return Var(name, OUTPUT, unit, description, type=type, depends=depends, event=event)


_CHECKED: dict = {}
_CHECKED_MAX = 4096


def _cache_key(block: str, params: dict):
    """A key that tells apart what a check tells apart: the type of each value, and a float by
    its bits (-0.0 and 0.0 are equal and hash alike, yet a start angle of either is kept as
    given); None (no caching) for a value that cannot be a key or a long string."""
    items = []
    for name, value in params.items():
        if isinstance(value, str) and len(value) > 4096:
            return None  # a measured table: kept as a key it would hold megabytes per entry
        kind = type(value)
        if isinstance(value, float):
            value = value.hex()  # NaN too: a check raises on it, so it is never stored
        items.append((name, kind, value))
    try:
        key = (block, frozenset(items))
        hash(key)
    except TypeError:
        return None
    return key


@dataclass(frozen=True)
class BlockSpec:
    """Everything the outside world needs to know about a block.

    `kernel` is the module with the block's physics as plain functions (components.kernel:
    prepare, initial, start, evaluate, update, has_memory); build() binds it to checked
    parameters as a components.runtime.BoundBlock, which the FMU wrapper and the monolithic
    reference drive.  `cross_checks` are rules between parameters (ports.rule), checked
    wherever the ranges are: by the host's validation before any FMU starts, and by the FMU.
    """

    name: str
    description: str
    variables: Sequence[Var]
    kernel: object
    step_size: float = 1e-5
    stop_time: float = 0.1
    doc: str = ""
    cross_checks: Sequence[Callable] = field(default_factory=tuple)
    # Power bonds, declared rather than guessed from names.  A force element lists
    # (torque output, speed input) pairs: the torque it applies through a flange and the speed
    # of that flange.  A node (a block that owns a flange's motion: Inertia, SpeedSource) names
    # its angle and speed outputs and the torque inputs that load it.
    bonds: Sequence[tuple] = ()
    node: Optional[tuple] = None  # (phi output, w output, (torque inputs, ...))
    # What engines, studies and the linearisation need of the block, declared with it (so that a
    # new block touches components/ only):
    # * states: the motion states an integrator owns (the monolithic reference integrates them;
    #   a continuation starts the next point from their end values), one Axis per degree of freedom;
    # * continuation(params, end, T) -> {parameter: value}: what else carries into the next point
    #   of a continuation line, from `end` ({output: its final value}, the outputs `continued`)
    #   and the run's length T; drive_speed(params, T): a speed source's speed at T (a sweep of
    #   it rescales the rotational states' speeds, systems.studies.carry);
    # * mean(name, params) -> (params, note): the parameters of the block's linear model about its
    #   operating point (a mesh's mean stiffness, hysteresis off), for systems.analysis.linear;
    # * tables: {parameter: unit of the table's values}: a parameter that takes a measured table
    #   (x against time in s or angle in rad, by the block's `against`); "@file.csv" reads a file.
    states: Sequence["Axis"] = ()
    continuation: Optional[Callable] = None
    continued: Sequence[str] = ()
    drive_speed: Optional[Callable] = None
    mean: Optional[Callable] = None
    tables: dict = field(default_factory=dict)

    @property
    def parameters(self):
        return [v for v in self.variables if v.kind == PARAMETER]

    @property
    def inputs(self):
        return [v for v in self.variables if v.kind == INPUT]

    @property
    def outputs(self):
        return [v for v in self.variables if v.kind == OUTPUT]

    @property
    def flanges(self):
        """(phi index, w index) among the inputs of each flange whose angle and speed come in as
        inputs: the FMU carries those angles to the end of a step, phi += w h (components/fmi/slave.py),
        and the compiled engine repeats it."""
        names = [v.name for v in self.inputs]
        return [(names.index(n), names.index("w" + n[3:])) for n in names
                if n.startswith("phi") and ("w" + n[3:]) in names]

    def var(self, name: str) -> Var:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(f"{self.name} has no variable {name!r}")

    def defaults(self) -> dict:
        return {v.name: v.start for v in self.parameters}

    def checked(self, params: dict) -> dict:
        """Parameters merged over the defaults, each checked against its range.  A set checked
        before is answered from a cache (a copy): a study, a fit or the operating-point search
        checks the same blocks again and again, and a rule such as the Fourier stiffness's
        positivity samples k(s) 720 times (2.7 ms for each of a power split's eight meshes)."""
        key = _cache_key(self.name, params)
        hit = _CHECKED.get(key) if key is not None else None
        if hit is None:
            hit = self._checked(params)
            if key is not None:
                if len(_CHECKED) >= _CHECKED_MAX:
                    _CHECKED.clear()
                _CHECKED[key] = hit
        return dict(hit)

    def _checked(self, params: dict) -> dict:
        unknown = set(params) - {v.name for v in self.parameters}
        if unknown:
            raise ParameterError(self.name, sorted(unknown)[0], params[sorted(unknown)[0]],
                                 "one of " + ", ".join(v.name for v in self.parameters))
        merged = self.defaults()
        merged.update(params)
        checked = {v.name: v.check(self.name, merged[v.name]) for v in self.parameters}
        for check in self.cross_checks:
            problem = check(checked)
            if problem is not None:
                names, text = problem
                raise CrossCheckError(self.name, names, {n: merged.get(n) for n in names}, text)
        return checked

    def problems(self) -> list:
        """What does not hold in this declaration (checked when the catalog loads)."""
        from .kernel import check

        out = check(self.name, self.kernel)
        names = {v.kind: set() for v in self.variables}
        for v in self.variables:
            names[v.kind].add(v.name)
        outs, pars, ins = names.get(OUTPUT, set()), names.get(PARAMETER, set()), names.get(INPUT, set())
        for axis in self.states:
            for o in (axis.position, axis.speed, axis.acceleration):
                if o not in outs:
                    out.append(f"{self.name}: state axis {axis}: no output {o!r}")
            for q in (axis.position_start, axis.speed_start):
                if q not in pars:
                    out.append(f"{self.name}: state axis {axis}: no parameter {q!r}")
        out += [f"{self.name}: continued output {o!r} does not exist" for o in self.continued if o not in outs]
        out += [f"{self.name}: table parameter {q!r} does not exist" for q in self.tables if q not in pars]
        if self.tables and "against" not in pars:
            out.append(f"{self.name}: a table block needs an 'against' parameter (time or angle)")
        for port in ((self.node[0], self.node[1]) if self.node else ()):
            if port not in outs:
                out.append(f"{self.name}: node output {port!r} does not exist")
        for torque, speed in self.bonds:
            if torque not in outs or speed not in ins:
                out.append(f"{self.name}: bond ({torque!r}, {speed!r}) needs an output and an input")
        expected = [v.name for v in self.outputs]
        if len(set(expected)) != len(expected):
            out.append(f"{self.name}: two outputs of one name")
        if not out and tuple(self.kernel.outputs) != tuple(expected):
            out.append(f"{self.name}: the kernel returns its outputs as {tuple(self.kernel.outputs)}, the spec "
                       f"declares {tuple(expected)}: one order for both")
        if not out:
            n = len(self.kernel.initial(self.kernel.prepare(self.checked({}))))
            if n != len(self.kernel.memory):
                out.append(f"{self.name}: initial() gives {n} memory slots, kernel.memory names "
                           f"{len(self.kernel.memory)}")
        return out

    def build(self, **params):
        """The block's kernel bound to these parameters (raises ParameterError)."""
        return BoundBlock(self.kernel, self.checked(params))
