"""Power bonds and the energy each one carries (libcosim's ECCO idea), as an observer of the run.

A bond is a flange where a force element meets a node (a block that owns the flange's motion:
Inertia, SpeedSource).

A force element computes its torque tau_n from the speed w_n it is given and "delivers"
tau_n w_n h over the step; the node receives tau_n (phi_{n+1} - phi_n).  Their difference,
summed over the run, is the bond's energy residual; it shrinks with the step and tells whether
the step is small enough.
"""
from __future__ import annotations

from dataclasses import dataclass

from .observers import Observer


@dataclass
class Bond:
    element: str
    torque: str   # the element's torque output, e.g. tau_a
    node: str
    speed: str    # the node's speed output (w)
    angle: str    # the node's angle output (phi)
    delivered: float = 0.0
    received: float = 0.0

    @property
    def residual(self):
        return self.delivered - self.received

    def as_dict(self):
        scale = max(abs(self.delivered), abs(self.received), 1e-300)
        return {"bond": f"{self.element}.{self.torque} -> {self.node}", "delivered_J": self.delivered,
                "received_J": self.received, "residual_J": self.residual, "relative": abs(self.residual) / scale}


def find_bonds(system) -> list:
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
            bonds.append(Bond(c.src, c.output, c.dst, "w", "phi"))
    return bonds


class BondEnergies(Observer):
    """Sums every bond's delivered and received energy from the values the master transfers
    (its angle is read from the node when the master does not read it anyway)."""

    def __init__(self, system, master, h):
        self.master, self.h = master, h
        self.bonds = find_bonds(system)
        self._taps = []
        for bond in self.bonds:
            element, node = system.blocks[bond.element], system.blocks[bond.node]
            fmu = master.fmus[bond.node]
            angle = node.variable(bond.angle)
            self._taps.append((bond, master.where(bond.element, element.variable(bond.torque)),
                               master.where(bond.node, node.variable(bond.speed)), fmu,
                               fmu.vr(angle) if angle in fmu.variables else None, master.where(bond.node, angle)))
        self._prev = [None] * len(self._taps)

    def observe(self, n, t):
        vals, h = self.master.values, self.h
        for k, (bond, tau_at, w_at, fmu, phi_vr, phi_at) in enumerate(self._taps):
            if tau_at is None or w_at is None or phi_vr is None or vals[tau_at[0]] is None:
                continue  # vals[...] is None before a Jacobi master's first transfer
            phi = vals[phi_at[0]][phi_at[1]] if phi_at is not None else fmu.get_reals([phi_vr])[0]
            if self._prev[k] is not None:
                tau_prev, w_prev, phi_p = self._prev[k]
                bond.delivered += tau_prev * w_prev * h
                bond.received += tau_prev * (phi - phi_p)
            self._prev[k] = (vals[tau_at[0]][tau_at[1]], vals[w_at[0]][w_at[1]], phi)

    def as_dicts(self) -> list:
        return [b.as_dict() for b in self.bonds]
