"""Run a System as a co-simulation of FMUs with the fmpy master.

    results = run_cosim(system, fmu_dir, csv_path=None, progress=False)

Records the system's `record` list every output interval (to a CSV as it
goes when csv_path is given) and measures, for every power bond, the energy
one side delivered and the other received (libcosim's ECCO idea): a force
element computes its torque tau_n from the speed w_n it is given and
"delivers" tau_n w_n h over the step; the inertia receives tau_n (phi_{n+1} -
phi_n).  Their difference, summed over the run, is the bond's energy
residual; it shrinks with the step and tells whether the step is small
enough.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .fmu import Fmu, FmuError
from .master import Master, StepFailed
from ..analysis.results import ResultWriter, Results


class RunFailed(RuntimeError):
    def __init__(self, message, results: Results, csv_path=None, cause=None):
        super().__init__(message)
        self.results, self.csv_path, self.cause = results, csv_path, cause


@dataclass
class Bond:
    element: str
    torque: str   # element output, e.g. tau_a
    inertia: str
    speed: str    # the inertia's w
    delivered: float = 0.0
    received: float = 0.0

    @property
    def residual(self):
        return self.delivered - self.received

    def as_dict(self):
        scale = max(abs(self.delivered), abs(self.received), 1e-300)
        return {"bond": f"{self.element}.{self.torque} -> {self.inertia}", "delivered_J": self.delivered,
                "received_J": self.received, "residual_J": self.residual, "relative": abs(self.residual) / scale}


def find_bonds(system):
    """Power bonds: a torque output to an inertia input paired with that inertia's speed feeding
    the element's matching speed input (tau_a <-> w_a, tau <-> w)."""
    speed_feeds = {(c.dst, c.input): c for c in system.connections if c.output == "w"}
    bonds = []
    for c in system.connections:
        if not c.output.startswith("tau") or not c.input.startswith("tau"):
            continue
        speed_port = "w" + c.output[3:]
        feed = speed_feeds.get((c.src, speed_port))
        if feed is not None and feed.src == c.dst:
            bonds.append(Bond(c.src, c.output, c.dst, "w"))
    return bonds


def load_system(system, fmu_dir):
    """Validated system -> (fmus by block name, connections in FMU variable names)."""
    system.validate(fmu_dir)
    fmus = {}
    try:
        for name in system.blocks:
            fmus[name] = Fmu(system.fmu_path(name, fmu_dir), name)
    except Exception:
        for f in fmus.values():
            f.free()
        raise
    return fmus, system.fmu_connections()


def run_cosim(system, fmu_dir, csv_path=None, progress=False, stop=None) -> Results:
    stop = system.stop if stop is None else stop
    h = system.step
    every = max(1, int(round((system.output_interval or h) / h)))
    n_steps = int(round(stop / h))
    fmus, conns = load_system(system, fmu_dir)
    names = list(system.record)
    ports = {n: system.ports(n, fmu_dir) for n in system.blocks}
    units = [ports[r.split(".", 1)[0]][r.split(".", 1)[1]].unit for r in names]
    groups = {}  # (block, is_integer) -> ([vr], [column])
    for i, r in enumerate(names):
        block, port = r.split(".", 1)
        var = system.blocks[block].variable(port)
        key = (block, fmus[block].variables[var].integer)
        groups.setdefault(key, ([], []))
        groups[key][0].append(fmus[block].vr(var))
        groups[key][1].append(i)
    writer = ResultWriter(csv_path, names, units) if csv_path else None
    times, rows = [], []
    t = 0.0
    bar = None
    try:
        master = Master(fmus, conns)
        for name, f in fmus.items():
            blk = system.blocks[name]
            f.initialize(0.0, stop, **{blk.variable(k): v for k, v in blk.params.items()})
        bonds = find_bonds(system)
        taps = []
        for bond in bonds:
            blk_e, blk_i = system.blocks[bond.element], system.blocks[bond.inertia]
            tau_at = master.where(bond.element, blk_e.variable(bond.torque))
            w_at = master.where(bond.inertia, blk_i.variable("w"))
            phi_vr = fmus[bond.inertia].vr(blk_i.variable("phi")) if "phi" in ports[bond.inertia] else None
            # the inertia's angle is usually read by the master anyway (it feeds a force element)
            phi_at = master.where(bond.inertia, blk_i.variable("phi")) if phi_vr is not None else None
            taps.append((bond, tau_at, w_at, fmus[bond.inertia], phi_vr, phi_at))
        phi_prev = [None] * len(taps)
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=n_steps, unit="step", desc=system.name, mininterval=0.5)

        def sample(t):
            row = [0.0] * len(names)
            for (block, integer), (vrs, idx) in groups.items():
                try:
                    values = fmus[block].get_ints(vrs) if integer else fmus[block].get_reals(vrs)
                except FmuError as e:
                    raise StepFailed(block, ", ".join(names[i].split(".", 1)[1] for i in idx), t, str(e)) from None
                for i, v in zip(idx, values):
                    if not math.isfinite(v):
                        raise StepFailed(block, names[i].split(".", 1)[1], t, f"output is {v}")
                    row[i] = v
            times.append(t)
            rows.append(row)
            if writer:
                writer.append(t, row)

        for n in range(n_steps + 1):
            t = n * h
            master.propagate(t)
            vals = master.values
            for k, (bond, tau_at, w_at, inertia, phi_vr, phi_at) in enumerate(taps):
                if tau_at is None or w_at is None or phi_vr is None:
                    continue
                phi = vals[phi_at[0]][phi_at[1]] if phi_at is not None else inertia.get_reals([phi_vr])[0]
                if phi_prev[k] is not None:
                    tau_prev, w_prev, phi_p = phi_prev[k]
                    bond.delivered += tau_prev * w_prev * h
                    bond.received += tau_prev * (phi - phi_p)
                phi_prev[k] = (vals[tau_at[0]][tau_at[1]], vals[w_at[0]][w_at[1]], phi)
            if n % every == 0:
                sample(t)
            if n == n_steps:
                break
            master.advance(t, h)
            if bar is not None and n % 1000 == 0:
                bar.update(1000 if n else 0)
    except StepFailed as e:
        res = Results(times, {nm: [r[i] for r in rows] for i, nm in enumerate(names)}, dict(zip(names, units)))
        if writer:
            writer.close()
        where = f"; results up to t = {times[-1]:.6g} s are in {csv_path}" if (csv_path and times) else ""
        raise RunFailed(f"run of {system.name!r} stopped: {e}{where}", res, csv_path, e) from None
    finally:
        if bar is not None:
            bar.close()
        if writer:
            writer.close()
        for f in fmus.values():
            f.free()
    res = Results(times, {nm: np.array([r[i] for r in rows]) for i, nm in enumerate(names)},
                  dict(zip(names, units)), meta={"bonds": [b.as_dict() for b in bonds], "step": h})
    return res
