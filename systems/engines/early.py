"""A master that lands its steps on the blocks' events: FMI 3.0 co-simulation FMUs
(`python -m components.fmi.build --native --fmi3`), our Gauss-Seidel order
(systems.engines.master), and early return (docs/native.md) followed.

    results = run_early(system, "fmus/native-fmi3", contact_step=2.5e-7)
    results["mesh.x"], results.meta["onsets"]["mesh"], results.meta["steps"]
    run driveline --engine early [--contact-step 2.5e-7]

The run is the fmpy master's (systems.engines.cosim: the same observers, sink, rows and failure
rule) with this module's algorithm between two points of the base grid t_n = n h.  Each step
from t: the FMUs that may return early (the gear meshes and clutches) first, one after another,
each with the step so far; one that returns early shortens it, and those stepped before it are
put back to t (FMU state) and stepped again to the shorter end; then every other FMU to the
same end; the inputs at the point reached in dependency order.  Steps run up to the next point
of the grid, so every grid point is a communication point and the rows fall on the output grid
as every engine's do; while a gear mesh is in contact (its `side` is not 0) they are at most
contact_step, since a contact's coupling error decides where the next onset falls
(docs/convergence.md, "Contact onsets").  The bond energies are summed over every step taken.
meta: `onsets` (each mesh's contact onsets, the times side left 0), `events` (every change of an
event output: time, block.output, old, new), `steps`, `early_returns`, `contact_step`, and with
`trace` the traced variables at every communication point, events included; `refine` windows of
smaller steps.
early=False and contact_step=None: the fixed-step master, bit for bit run_cosim.
"""
from __future__ import annotations


import numpy as np

from components.catalog import SPECS
from components.errors import BadInput
from systems.engines.cosim import run_with
from systems.engines.fmu import FmuError, instantiate
from systems.engines.fmu3 import Fmu3
from systems.engines.master import StepFailed
from systems.engines.observers import Reader


def run_early(system, fmu_dir, csv_path=None, progress=False, stop=None, early=True, contact_step=None,
              trace=(), refine=()):
    if contact_step is not None and not (contact_step > 0.0):
        raise BadInput(f"contact_step = {contact_step!r}: allowed > 0 s (the step while a gear mesh is in contact)")
    algo = EarlyReturn(early, contact_step, list(trace), tuple(refine))
    return run_with(system, fmu_dir, csv_path, progress, stop, algo,
                    lambda s, d: instantiate3(s, d, early), variable_steps=True)


def instantiate3(system, fmu_dir, early=True) -> dict:
    """An Fmu3 per block (fmu_dir holds the FMI 3.0 build), or none (those made are freed)."""
    def make(path, name):
        try:
            return Fmu3(path, name, early=early)
        except ValueError as e:
            raise BadInput(f"engine early: block {name!r}: {e} (the engine steps FMI 3.0 FMUs: "
                           "python -m components.fmi.build --native --fmi3)") from None

    return instantiate(system, fmu_dir, make)


class EarlyReturn:
    """The algorithm (systems.engines.algorithms' interface) that steps from one grid point to the
    next in as many steps as the events and contacts ask for."""

    name = "early-return"

    def __init__(self, early=True, contact_step=None, trace=(), refine=()):
        """refine: (t0, t1, step) windows in which the steps are at most `step` (where the error
        of a run comes from: scripts/early_return_check.py --phases)."""
        self.early, self.contact_step, self.trace, self.refine = early, contact_step, trace, refine

    def bind(self, master, system, bonds):
        self.master, self.bonds = master, bonds
        fmus = master.fmus
        self.eventful = [n for n, f in fmus.items() if f.early]
        self.others = [n for n in fmus if n not in self.eventful]
        self.meshes = [n for n, b in system.blocks.items() if b.type == "GearMesh"]
        # the event outputs watched (docs/native.md, "Early return"): every one the library's
        # blocks declare, the meshes' side among them
        self.watched = [(n, b.variable(o.name)) for n, b in system.blocks.items() if b.fmu is None
                        for o in SPECS[b.type].outputs if o.event]
        # where the meshes' side sits among them: read every step (in_contact)
        self.sides = [i for i, (b, p) in enumerate(self.watched) if p == "side" and b in self.meshes]
        # read once per communication point, one call per block and kind (not one per output)
        self.watch = Reader(system, fmus, [f"{b}.{p}" for b, p in self.watched])
        self.tracer = Reader(system, fmus, self.trace) if self.trace else None
        self.last, self.last_step, self.n = None, None, 0
        self.onsets = {m: [] for m in self.meshes}
        self.events, self.steps, self.returns = [], 0, 0
        self.traced = {"time": []} | {r: [] for r in self.trace}

    def meta(self):
        out = {"onsets": {m: list(v) for m, v in self.onsets.items()}, "events": list(self.events),
               "steps": self.steps, "early_returns": self.returns, "contact_step": self.contact_step}
        if self.trace:
            out["trace"] = {k: np.array(v) for k, v in self.traced.items()}
        return out

    def _point(self, t):
        """A communication point reached and its inputs set: its events and trace."""
        now = self.watch.read(t)
        if self.last is not None:
            for (b, p), old, new in zip(self.watched, self.last, now):
                if new != old:
                    self.events.append((t, f"{b}.{p}", old, new))
                    if p == "side" and old == 0 and b in self.onsets:
                        self.onsets[b].append(t)
        self.last = now
        if self.tracer is not None:
            self.traced["time"].append(t)
            for r, v in zip(self.trace, self.tracer.read(t)):
                self.traced[r].append(v)

    def in_contact(self):
        return any(self.last[i] != 0 for i in self.sides)

    def before(self, master, n, t):
        master.propagate(t)
        self.bonds.account(self.last_step)
        self._point(t)
        self.n = n

    def after(self, master, t, h):
        end = (self.n + 1) * h  # the grid point ahead, as the loop computes it
        fmus = master.fmus
        step = h  # from the grid point, as the fixed-step master
        while True:
            if self.contact_step and self.in_contact():
                step = min(step, self.contact_step)
            for t0, t1, fine in self.refine:
                if t0 <= t < t1:
                    step = min(step, fine)
            step, shortened = self._step_events(fmus, t, step)
            self.returns += shortened
            for n in self.others:
                try:
                    fmus[n].do_step(t, step)
                except FmuError as e:
                    raise StepFailed(n, "doStep", t, str(e)) from None
            self.steps += 1
            self.last_step = step
            if t + step >= end - 1e-9 * h:  # on the grid (a landed event within 1e-9 h of it counts as it)
                return
            t = t + step
            master.propagate(t)
            self.bonds.account(step)
            self._point(t)
            step = end - t

    def _step_events(self, fmus, t, step):
        """Step the FMUs that may return early to one common end: (the step taken, 1 if an event
        shortened it)."""
        states, done, shortened = {}, [], 0
        eventful = self.eventful
        for i, n in enumerate(eventful):
            f = fmus[n]
            if i + 1 < len(eventful):  # the last is never put back: nothing after it can shorten the step
                states[n] = f.get_state()
            try:
                reached = f.do_step(t, step)
            except FmuError as e:
                raise StepFailed(n, "doStep", t, str(e)) from None
            if reached < t + step:  # an event: the ones before step again, to it
                step, shortened = reached - t, 1
                for m in done:  # each reached the longer step without an event: none finds one before
                    fmus[m].set_state(states[m])
                    fmus[m].do_step(t, step)
            done.append(n)
        for n, s in states.items():
            fmus[n].free_state(s)
        return step, shortened
