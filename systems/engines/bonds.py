"""Power bonds and the energy each one carries (libcosim's ECCO idea), as an observer of the run.

A bond is a flange where a force element meets a node (a block that owns the flange's motion:
Inertia, SpeedSource), as the block specs declare them (components.ports.BlockSpec `bonds` and
`node`): the element's bond torque output feeds one of the node's torque inputs AND the node's
speed output feeds the element's matching speed input.  Connections name the block types' own
ports, so a block played by another tool's FMU is bonded by its type's declarations; its map
only renames the variables that are read.

A force element computes its torque tau_n from the speed w_n it is given and "delivers"
tau_n w_n h over the step; the node receives tau_n (phi_{n+1} - phi_n).

A block of type "fmu" (another tool's FMU with its own ports) declares nothing the library
knows, so a bond through it exists only where the system file names it (the block's `bonds`
and `node`, systems.model.Block).  A torque connection with a declaration at one end only is
not guessed at: unknown_bonds() names it, and the run's meta lists it under "unknown_bonds".  Their difference,
summed over the run, is the bond's energy residual; it shrinks with the step and tells whether
the step is small enough.
"""
from __future__ import annotations

from dataclasses import dataclass

from components.catalog import SPECS
from components.interfaces import bond_energy

from systems.engines.observers import Observer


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


def _element(block) -> dict:
    """torque output -> speed input, as the block's type declares them (or the block itself)."""
    return dict(block.bonds) if block.open else dict(SPECS[block.type].bonds)


def _node(block):
    """(phi output, w output, torque inputs) or None."""
    if block.open:
        n = block.node
        return (n["phi"], n["w"], tuple(n.get("torques", ()))) if n else None
    return SPECS[block.type].node


def find_bonds(system) -> list:
    """The system's bonds, in the order of their torque connections."""
    feeds = {(c.dst, c.input): (c.src, c.output) for c in system.connections}
    bonds = []
    for c in system.connections:
        node = _node(system.blocks[c.dst])
        speed_input = _element(system.blocks[c.src]).get(c.output)
        if node is None or speed_input is None:
            continue
        phi, w, torque_inputs = node
        if c.input in torque_inputs and feeds.get((c.src, speed_input)) == (c.dst, w):
            bonds.append(Bond(c.src, c.output, c.dst, w, phi))
    return bonds


def unknown_bonds(system) -> list:
    """The torque connections where one end declares a bond and the other, a type "fmu" block,
    declares nothing: a line each, saying what to name in the system file."""
    out = []
    for c in system.connections:
        src, dst = system.blocks[c.src], system.blocks[c.dst]
        if not (src.open or dst.open):
            continue
        torque = c.output in _element(src)
        node = _node(dst)
        loads = node is not None and c.input in node[2]
        if torque == loads:
            continue
        if torque:
            out.append(f"{c}: {c.src} delivers a bond torque but {c.dst} (fmu {dst.fmu}) declares no node "
                       f"that takes it; name one with node = {{ phi = .., w = .., torques = [\"{c.input}\"] }}")
        else:
            out.append(f"{c}: {c.dst} takes a bond torque but {c.src} (fmu {src.fmu}) declares none; name it "
                       f"with bonds = {{ {c.output} = \"<its speed input>\" }}")
    return out


def with_unknown(meta, system) -> dict:
    """A run's meta with the torque connections through another tool's FMU whose bond nobody
    declared (unknown_bonds), if there are any."""
    unknown = unknown_bonds(system)
    if unknown:
        meta["unknown_bonds"] = unknown
    return meta


class BondEnergies(Observer):
    """Sums every bond's delivered and received energy from the values the master transfers
    (its angle is read from the node when the master does not read it anyway)."""

    def __init__(self, bonds, system, master, h, driven=False):
        """bonds: the observation's (systems.engines.observation), whose energies this sums.
        driven: the steps vary, and the master's algorithm calls account(h) at every point it
        reaches with the step that reached it (systems.engines.early); observe() then does nothing."""
        self.master, self.h, self.driven = master, h, driven
        self.bonds = list(bonds)
        self.taps = []  # (bond, where the master reads tau, w, the node, angle vr, where it reads phi)
        for bond in self.bonds:
            element, node = system.blocks[bond.element], system.blocks[bond.node]
            fmu = master.fmus[bond.node]
            angle = node.variable(bond.angle)
            self.taps.append((bond, master.where(bond.element, element.variable(bond.torque)),
                               master.where(bond.node, node.variable(bond.speed)), fmu,
                               fmu.vr(angle) if angle in fmu.variables else None, master.where(bond.node, angle)))
        self._prev = [None] * len(self.taps)

    def observe(self, n, t):
        if not self.driven:
            self.account(self.h)

    def account(self, h):
        """The energies of the step of h that reached the point whose inputs were just set (h is
        not used at the first point)."""
        vals = self.master.values
        for k, (bond, tau_at, w_at, fmu, phi_vr, phi_at) in enumerate(self.taps):
            if tau_at is None or w_at is None or phi_vr is None or vals[tau_at[0]] is None:
                continue  # vals[...] is None before a Jacobi master's first transfer
            phi = vals[phi_at[0]][phi_at[1]] if phi_at is not None else fmu.get_reals([phi_vr])[0]
            if self._prev[k] is not None:
                delivered, received = bond_energy(*self._prev[k], phi, h)
                bond.delivered += delivered
                bond.received += received
            self._prev[k] = (vals[tau_at[0]][tau_at[1]], vals[w_at[0]][w_at[1]], phi)

    def as_dicts(self) -> list:
        return [b.as_dict() for b in self.bonds]
