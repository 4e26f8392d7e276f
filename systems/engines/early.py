"""A master that lands its steps on the blocks' events: FMI 3.0 co-simulation FMUs
(`python -m components.fmi.build --native --fmi3`), our Gauss-Seidel order
(systems.engines.master), and early return (docs/native.md) followed.

    run = run_early(system, "fmus/native-fmi3", contact_step=1e-6)
    run.time, run["mesh.x"], run.onsets["mesh"], run.steps

Each step from t: the inputs at t in dependency order; then the FMUs that may return early (the
gear meshes and clutches), one after another, each with the step so far; one that returns early
shortens it, and those stepped before it are put back to t (FMU state) and stepped again to the
shorter end; then every other FMU to the same end.  The step is the base step h up to the next
multiple of h, so the grid is kept and every point of it is a communication point; while a
gear mesh is in contact (its `side` is not 0) it is at most contact_step, since a contact's
coupling error decides where the next onset falls (docs/convergence.md, "Contact onsets").
early=False and contact_step=None: the fixed-step master, the same calls as run_cosim.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from systems.engines.fmu3 import Fmu3
from systems.engines.master import Master, StepFailed
from systems.engines.fmu import FmuError


@dataclass
class EarlyRun:
    time: np.ndarray
    values: dict
    onsets: dict = field(default_factory=dict)      # mesh -> contact onsets [s] (side left 0)
    steps: int = 0
    early_returns: int = 0

    def __getitem__(self, name):
        return self.values[name]


def run_early(system, fmu_dir, early=True, contact_step=None, stop=None) -> EarlyRun:
    from pathlib import Path

    h = system.step
    stop = system.stop if stop is None else stop
    fmus = {}
    try:
        for name, b in system.blocks.items():
            fmus[name] = Fmu3(Path(fmu_dir) / f"{b.type}.fmu", name, early=early)
        master = Master(fmus, system.fmu_connections())
        master.initialize(0.0, stop, {name: b.fmu_parameters() for name, b in system.blocks.items()})
        eventful = [n for n, f in fmus.items() if f.early]
        others = [n for n in fmus if n not in eventful]
        meshes = [n for n, b in system.blocks.items() if b.type == "GearMesh"]
        record = list(system.record)
        rows, times = [], []
        onsets = {m: [] for m in meshes}
        side = {m: 0 for m in meshes}
        t, k, steps, returns = 0.0, 0, 0, 0
        n_grid = round(stop / h)
        while True:
            master.propagate(t)
            rows.append([fmus[r.split(".", 1)[0]].get(r.split(".", 1)[1]) for r in record])
            times.append(t)
            now = {m: fmus[m].get("side") for m in meshes}
            for m in meshes:
                if side[m] == 0 and now[m] != 0 and t > 0.0:
                    onsets[m].append(t)
            side = now
            if k >= n_grid:
                break
            end = (k + 1) * h  # the grid point ahead
            step = h if t == k * h else end - t  # on the grid: h itself, as the fixed-step master
            if contact_step and any(v != 0 for v in side.values()):
                step = min(step, contact_step)
            step, shortened = _step_events(fmus, eventful, t, step)
            returns += shortened
            for n in others:
                try:
                    fmus[n].do_step(t, step)
                except FmuError as e:
                    raise StepFailed(n, "doStep", t, str(e)) from None
            t = t + step
            if t >= end - 1e-9 * h:  # on the grid (a landed event within 1e-9 h of it counts as it)
                t, k = end, k + 1
            steps += 1
        return EarlyRun(np.array(times), {r: np.array([row[i] for row in rows]) for i, r in enumerate(record)},
                        onsets, steps, returns)
    finally:
        for f in fmus.values():
            f.free()


def _step_events(fmus, eventful, t, step):
    """Step the FMUs that may return early to one common end: (the step taken, 1 if an event
    shortened it)."""
    states, done, shortened = {}, [], 0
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
