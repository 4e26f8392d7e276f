"""The monolithic reference: a System's equations integrated as one ODE with scipy.

The same component classes the FMUs run (components/), the same connections
and the same evaluation order (systems.model.scheduling), but the inertias' states are
advanced together by an error-controlled Runge-Kutta method (DOP853) at a
tight tolerance instead of by fixed co-simulation steps.  This is the
yardstick for the co-simulation.

Blocks with memory (the clutch's hysteresis element) commit it after every
accepted solver step, at the state the step ended in; outputs between two
accepted steps are evaluated from the memory at the start of the step, as
the FMU does between communication points.

With events=True (the default) every state-dependent switch of the right-hand side is located
(the blocks' switching functions, components.kernel; systems.engines.events): a tooth contact's
onset and exit on each flank, the clip of the contact force, a step of the mesh stiffness, the
clutch's stage boundaries and its slider sticking and slipping.  At each event the memory is
committed and the solver restarts, so that no adaptive step passes over a short contact or
carries a discontinuity inside it.  events=False keeps the path without event location
(docs/engines.md, "The event-located reference").
"""
from __future__ import annotations

from collections import Counter

import numpy as np
from scipy.integrate import DOP853

from components.catalog import SPECS

from systems.model import order
from systems.results import Results
from systems.engines.events import Switches, bracket

class Assembly:
    def __init__(self, system):
        for name, b in system.blocks.items():
            if b.map:  # a swapped block: its equations are another tool's
                raise ValueError(f"block {name!r} is another tool's FMU ({b.fmu}); the monolithic "
                                 f"reference needs the library's own equations")
        system.validate()
        self.system = system
        self.types = {n: b.type for n, b in system.blocks.items()}
        self.objs = {n: SPECS[b.type].build(**b.params) for n, b in system.blocks.items()}
        self.specs = {n: SPECS[b.type] for n, b in system.blocks.items()}
        # the blocks whose motion states the ODE integrates: those that declare state axes (BlockSpec.states)
        self.states = [n for n in system.blocks if self.specs[n].states]
        self.axes, self.sidx, i = {}, {}, 0
        for n in self.states:  # sidx: output index -> (state index, 0 position / 1 speed / 2 acceleration)
            self.axes[n] = []
            self.sidx[n] = {}
            index = {v.name: j for j, v in enumerate(self.specs[n].outputs)}
            for axis in self.specs[n].states:
                pos, vel, acc = index[axis.position], index[axis.speed], index[axis.acceleration]
                p0, v0 = axis.position_start, axis.speed_start
                self.axes[n].append((i, acc, p0, v0))
                self.sidx[n].update({pos: (i, 0), vel: (i, 1), acc: (i, 2)})
                i += 2
        self.n_states = i
        self.u = {n: [v.start for v in s.inputs] for n, s in self.specs.items()}
        self.in_idx = {n: {v.name: i for i, v in enumerate(s.inputs)} for n, s in self.specs.items()}
        self.out_idx = {n: {v.name: i for i, v in enumerate(s.outputs)} for n, s in self.specs.items()}
        deps = {}
        for n, s in self.specs.items():
            all_in = {v.name for v in s.inputs}
            deps[n] = {v.name: (all_in if v.depends is None else set(v.depends)) for v in s.outputs}
        # flat evaluation program: (src, out index, dst, in index), in dependency order
        self.program = [(c.src, self.out_idx[c.src][c.output], c.dst, self.in_idx[c.dst][c.input])
                        for stage in order(system.connections, deps) for c in stage]
        self.memory = [n for n, o in self.objs.items() if getattr(o, "has_memory", False)]
        self._y = None
        self._t = 0.0
        self._cache = {}
        # the program as evaluate() runs it: (source's kind, source, output, y index, input list
        # of the destination, input index, destination); kind 0: a state's position or speed,
        # read from y; 1: another output of a state block; 2: a block's output
        self._steps = []
        for src, j, dst, i in self.program:
            if src in self.sidx:
                yi, what = self.sidx[src].get(j, (None, 2))
                kind, at = (0, yi + what) if what < 2 else (1, None)
            else:
                kind, at = 2, None
            self._steps.append((kind, src, j, at, self.u[dst], i, dst))

    def y0(self):
        y = np.zeros(self.n_states)
        for n in self.states:
            p = self.system.blocks[n].params
            spec = self.specs[n]
            for i, _, p0, v0 in self.axes[n]:
                y[i] = p.get(p0, spec.var(p0).start)
                y[i + 1] = p.get(v0, spec.var(v0).start)
        return y

    def output(self, name, j):
        """Output j of block name at the current (t, y) and inputs."""
        if name in self.sidx:
            i, what = self.sidx[name].get(j, (None, 2))
            if what < 2:
                return self._y[i + what]
            return self._state_outputs(name)[j]
        out = self._cache.get(name)
        if out is None:
            out = self.objs[name].outputs(self._t, tuple(self.u[name]))
            self._cache[name] = out
        return out[j]

    def _state_outputs(self, name):
        """A state block's outputs, its kernel evaluated at the ODE's state (positions and speeds
        replaced in its memory), so that its accelerations and forces follow y."""
        obj, spec = self.objs[name], self.specs[name]
        put = spec.kernel.with_states
        if put is None:  # its other outputs follow from the inputs alone (an Inertia's acceleration)
            return obj.outputs(self._t, tuple(self.u[name]))
        axes = self.axes[name]
        S = put(obj.P, obj.S, tuple(float(self._y[i]) for i, *_ in axes), tuple(float(self._y[i + 1]) for i, *_ in axes))
        y, _ = spec.kernel.evaluate(obj.P, S, self._t, tuple(self.u[name]))
        return y

    def evaluate(self, t, y):
        """Every connection's value at (t, y), in dependency order: output() written out for the
        program (the ODE's right-hand side is most of the reference's time, and this loop most
        of the glue around the kernels)."""
        self._t, self._y = t, y
        cache, u, objs = self._cache, self.u, self.objs
        cache.clear()
        for kind, src, j, at, u_dst, i, dst in self._steps:
            if kind == 0:
                value = y[at]
            elif kind == 1:
                value = self._state_outputs(src)[j]
            else:
                out = cache.get(src)
                if out is None:
                    out = cache[src] = objs[src].outputs(t, tuple(u[src]))
                value = out[j]
            u_dst[i] = value
            cache.pop(dst, None)

    def rhs(self, t, y):
        self.evaluate(t, y)
        dy = np.empty_like(y)
        for n in self.states:
            out = self._state_outputs(n)
            for i, acc, _, _ in self.axes[n]:
                dy[i] = y[i + 1]
                dy[i + 1] = out[acc]
        return dy

    def commit(self, t_old, t_new, y):
        if not self.memory:
            return
        self.evaluate(t_new, y)
        for n in self.memory:
            self.objs[n].step(t_old, t_new - t_old, tuple(self.u[n]))

    def read(self, ref):
        block, port = ref.split(".", 1)
        return self.output(block, self.out_idx[block][port])


def run_monolithic(system, stop=None, rtol=1e-10, atol=1e-13, max_step=None, events=True, probes=3) -> Results:
    """The system as one ODE.  max_step: None is no limit with events, and ten communication steps
    without them (the regression references' setting).  probes: points inside each step, besides its end, where
    the switching functions are checked for a switch crossed twice within the step."""
    if events:
        return _run_events(system, stop, rtol, atol, max_step, probes)
    return _run_plain(system, stop, rtol, atol, max_step)


def _outputs(asm, system, stop):
    interval = system.output_interval or system.step
    n_out = int(round(stop / interval))
    out_t = np.arange(n_out + 1) * interval
    names = list(system.record)
    units = {r: asm.specs[r.split(".", 1)[0]].var(r.split(".", 1)[1]).unit for r in names}
    return out_t, names, units, np.empty((len(out_t), len(names)))


def _run_events(system, stop, rtol, atol, max_step, probes) -> Results:
    asm = Assembly(system)
    stop = system.stop if stop is None else stop
    out_t, names, units, rows = _outputs(asm, system, stop)
    sw = Switches(asm)
    max_step = np.inf if max_step is None else max_step

    def solver_at(t, y):
        return DOP853(asm.rhs, t, y, stop, rtol=rtol, atol=atol, max_step=max_step)

    def sample_to(t_end, dense):
        nonlocal k
        while k < len(out_t) and out_t[k] <= t_end + 1e-15:
            asm.evaluate(out_t[k], dense(out_t[k]))
            rows[k] = [asm.read(r) for r in names]
            k += 1

    y = asm.y0()
    asm.evaluate(0.0, y)
    rows[0] = [asm.read(r) for r in names]
    k = 1
    solver = solver_at(0.0, y)
    g0 = sw.values(0.0, y)
    steps = nfev = restarts = 0
    counts, log = Counter(), []
    while solver.status == "running":
        t_old = solver.t
        msg = solver.step()
        if solver.status == "failed":
            raise RuntimeError(f"monolithic solver failed at t = {solver.t:.6g} s: {msg}")
        steps += 1
        g1 = sw.values(solver.t, solver.y)
        crossed = sw.crossed(g0, g1)
        dense = solver.dense_output()
        t_end = solver.t
        if not crossed and probes:
            # a switch that is crossed twice inside the step (a contact begun and ended, a grazing
            # touch) leaves both ends on one side: look inside, on the dense output
            for i in range(1, probes + 1):
                t_p = t_old + (solver.t - t_old) * i / (probes + 1)
                crossed = sw.crossed(g0, sw.values(t_p, dense(t_p)))
                if crossed:
                    t_end = t_p
                    break
        if not crossed:
            sample_to(solver.t, dense)
            asm.commit(t_old, solver.t, solver.y)
            g0 = sw.values(solver.t, solver.y)
            continue
        # the first event of the step: bracket each function that changed sign, keep the earliest
        t_ev = t_end
        for j, _ in crossed:
            def g(t, j=j):
                return sw.values(t, dense(t))[j]
            if g(t_ev) * g0[j] <= 0.0:  # it changes sign before the earliest event found so far
                t_ev = bracket(g, t_old, t_ev, g0[j])[1]
        y_ev = solver.y if t_ev == solver.t else dense(t_ev)
        fired = sw.crossed(g0, sw.values(t_ev, y_ev))
        for j, d in fired:
            kind = f"{sw.names[j]}:{'up' if d > 0 else 'down'}"
            counts[kind] += 1
            log.append((float(t_ev), kind))
        sample_to(t_ev, dense)
        asm.commit(t_old, t_ev, y_ev)
        g0 = sw.values(t_ev, y_ev)
        nfev += solver.nfev
        restarts += 1
        solver = solver_at(t_ev, y_ev)
    nfev += solver.nfev
    meta = {"solver_steps": steps, "rhs_evaluations": nfev, "engine": "monolithic", "events": dict(counts),
            "event_count": len(log), "event_log": log, "restarts": restarts,
            "switch_evaluations": sw.evaluations, "rtol": rtol, "atol": atol,
            "max_step": None if max_step == np.inf else max_step, "probes": probes, "event_location": True}
    return Results(out_t[:k], {n: rows[:k, i] for i, n in enumerate(names)}, units, meta=meta)


def _run_plain(system, stop, rtol, atol, max_step) -> Results:
    asm = Assembly(system)
    stop = system.stop if stop is None else stop
    out_t, names, units, rows = _outputs(asm, system, stop)
    solver = DOP853(asm.rhs, 0.0, asm.y0(), stop, rtol=rtol, atol=atol, max_step=max_step or 10 * system.step)
    k = 0

    def sample(tk, y):
        asm.evaluate(tk, y)
        rows[k] = [asm.read(r) for r in names]

    sample(0.0, solver.y)
    k = 1
    steps = 0
    while solver.status == "running" and k < len(out_t):
        t_old = solver.t
        msg = solver.step()
        if solver.status == "failed":
            raise RuntimeError(f"monolithic solver failed at t = {solver.t:.6g} s: {msg}")
        steps += 1
        dense = solver.dense_output()
        while k < len(out_t) and out_t[k] <= solver.t + 1e-15:
            sample(out_t[k], dense(out_t[k]))
            k += 1
        asm.commit(t_old, solver.t, solver.y)
    return Results(out_t[:k], {n: rows[:k, i] for i, n in enumerate(names)}, units,
                   meta={"solver_steps": steps, "rhs_evaluations": solver.nfev, "engine": "monolithic",
                         "event_location": False})
