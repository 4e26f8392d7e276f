"""Fixed-step co-simulation master over our FMU host (systems.engines.fmu): the transfers
between FMUs and the steps, which an algorithm (systems.engines.algorithms) puts in order.

  * propagate(t) sets every connection output -> input in an order derived from the FMUs'
    own ModelStructure (systems.model.order): an output is read once every connected input
    it depends on has been set at t.  Inertia states (phi, w) depend on nothing, so they go
    first; the force elements are direct feedthrough, so their torques follow from the
    current states; the torques then reach the inertias.  step(t, h) is propagate + advance.
  * transfer_jacobi(t) reads every connected output, then sets every input.
  * advance(t, h) calls doStep(t, h) on every FMU.
An FMU without dependency information is taken to depend on all its inputs.  A plan entry
carries one kind of value (Real, Integer or Boolean: what another tool's FMU may connect) through
that kind's FMI functions; only Real values are checked for being finite.  A cycle of
feedthrough dependencies is an algebraic loop; the master refuses it and names the
variables in it.

FMPy simulates single FMUs only (FMPy issues #15 and #662); this is the
multi-FMU part.
"""
from __future__ import annotations

import math
from collections import defaultdict

from components.errors import RunError

from systems.model import Connection, order


class FmuError(RunError):
    """A failed FMI call: the instance, the function, its status and the FMU's last log messages.
    Defined here, not beside the host (systems.engines.fmu) that raises it, so that what handles
    it imports no fmpy: the compiled engine's runs import the masters' failure rules, and fmpy
    is 40 ms of their start-up."""

    def __init__(self, instance, function, status, messages):
        self.instance, self.function, self.status, self.messages = instance, function, status, messages
        text = "; ".join(m for _, m in messages[-5:]) or "no log message"
        super().__init__(f"{instance}: {function} returned {status}: {text}")


class StepFailed(RunError):
    def __init__(self, block, variable, time, detail):
        self.block, self.variable, self.time = block, variable, time
        super().__init__(f"block {block!r}, variable {variable!r}, t = {time:.9g} s: {detail}")


class Master:
    def __init__(self, fmus: dict, connections):
        self.fmus = dict(fmus)
        self.connections = [Connection.parse(c) for c in connections]
        for c in self.connections:
            for block, var, kind in ((c.src, c.output, "output"), (c.dst, c.input, "input")):
                if block not in self.fmus:
                    raise KeyError(f"connection {c}: unknown block {block!r}")
                v = self.fmus[block].variables.get(var)
                if v is None or v.causality != kind:
                    raise KeyError(f"connection {c}: {block} has no {kind} {var!r}")
        self.plan = self._plan()
        self.values = [None] * len(self.plan)

    def _plan(self):
        """Per stage, source block and kind: (source fmu, [output vrs], names, [(dst fmu, [input vrs],
        [positions])], kind)."""
        deps = {name: f.description.dependencies for name, f in self.fmus.items()}
        plan = []
        for stage in order(self.connections, deps):
            by_src = defaultdict(list)
            for c in stage:
                by_src[c.src, self.fmus[c.src].variables[c.output].kind].append(c)
            for (src, kind), cons in by_src.items():
                outs = sorted({c.output for c in cons})
                pos = {o: i for i, o in enumerate(outs)}
                by_dst = defaultdict(list)
                for c in cons:
                    by_dst[c.dst].append(c)
                targets = [(self.fmus[dst], [self.fmus[dst].vr(c.input) for c in dcons], [pos[c.output] for c in dcons])
                           for dst, dcons in by_dst.items()]
                plan.append((self.fmus[src], [self.fmus[src].vr(o) for o in outs], outs, targets, kind))
        return plan

    def propagate(self, t=float("nan")):  # noqa: C901 - the hot loop, kept flat
        """Set every input from its source at time t; the values read stay in self.values
        (one list per plan entry) for the caller's bookkeeping."""
        store = self.values
        for k, (src, vrs, names, targets, kind) in enumerate(self.plan):
            if kind != "Real":
                store[k] = self._transfer(src, vrs, names, targets, kind, t)
                continue
            try:
                values = src.get_reals(vrs)
            except FmuError as e:
                raise StepFailed(src.name, "/".join(names), t, str(e)) from None
            store[k] = values
            for i, v in enumerate(values):
                if not math.isfinite(v):
                    raise StepFailed(src.name, names[i], t, f"output is {v}")
            for dst, dvrs, positions in targets:
                dst.set_reals(dvrs, [values[p] for p in positions])

    @staticmethod
    def _read(src, vrs, names, kind, t):
        try:
            return src.getter(kind)(vrs)
        except FmuError as e:
            raise StepFailed(src.name, "/".join(names), t, str(e)) from None

    @staticmethod
    def _write(targets, kind, values, t):
        for dst, dvrs, positions in targets:
            try:
                dst.setter(kind)(dvrs, [values[p] for p in positions])
            except FmuError as e:
                raise StepFailed(dst.name, f"set{kind}", t, str(e)) from None

    def _transfer(self, src, vrs, names, targets, kind, t):
        """An Integer or Boolean entry: read, then set (nothing to check for finiteness)."""
        values = self._read(src, vrs, names, kind, t)
        self._write(targets, kind, values, t)
        return values

    def step(self, t, h):
        """One Gauss-Seidel step: the inputs at t in dependency order, then doStep."""
        self.propagate(t)
        self.advance(t, h)

    def transfer_jacobi(self, t=float("nan")):
        """Read every connected output first, then set every input: no output sees an input set
        at this instant (what libcosim and fmpy's SSP runner do after each step; see
        systems.engines.algorithms)."""
        got = []
        for src, vrs, names, targets, kind in self.plan:
            if kind != "Real":
                got.append(self._read(src, vrs, names, kind, t))
                continue
            try:
                values = src.get_reals(vrs)
            except FmuError as e:
                raise StepFailed(src.name, "/".join(names), t, str(e)) from None
            for i, v in enumerate(values):  # as propagate: no NaN or inf reaches another FMU
                if not math.isfinite(v):
                    raise StepFailed(src.name, names[i], t, f"output is {v}")
            got.append(values)
        for (src, vrs, names, targets, kind), values in zip(self.plan, got):
            if kind != "Real":
                self._write(targets, kind, values, t)
                continue
            for dst, dvrs, positions in targets:
                dst.set_reals(dvrs, [values[p] for p in positions])
        self.values = got

    def advance(self, t, h):
        """doStep(t, h) on every FMU, once the inputs at t are set."""
        for name, f in self.fmus.items():
            try:
                f.do_step(t, h)
            except FmuError as e:
                raise StepFailed(name, "doStep", t, str(e)) from None

    def where(self, block, output):
        """(plan entry, position) at which propagate() reads block.output, or None."""
        for k, (src, vrs, names, targets, kind) in enumerate(self.plan):
            if src is self.fmus[block] and output in names:
                return k, names.index(output)
        return None

    def initialize(self, start_time=0.0, stop_time=None, parameters=None):
        """Initialize every FMU; parameters: block -> {variable: value}."""
        parameters = parameters or {}
        for name, f in self.fmus.items():
            f.initialize(start_time, stop_time, **parameters.get(name, {}))

    def free(self):
        for f in self.fmus.values():
            f.free()
