"""Conventions every block shares, declared once (as Modelica's Rotational.Interfaces).

Flanges.  A force element connects two flanges, a and b, and takes the angle and speed of the
inertia at each (FLANGE_INPUTS).  Its torque outputs tau_a / tau_b are the torques it applies to
those inertias, so an inertia only adds its inputs (NODE_TORQUES).

Two-flange compliant element (Modelica's PartialCompliant).  One relative-angle sign for every
torsional element: phi_rel = phi_b - phi_a, w_rel = w_b - w_a, and one torque tau, the torque
at flange b (Modelica's flange_b.tau).  The torque applied to the inertia at flange a is +tau,
to the one at flange b -tau: a stretched spring (phi_rel > phi_rel0) pulls the two together.
In a driveline where flange a drives flange b the shaft winds up with phi_rel < 0, so tau < 0,
as in Modelica.  The gear mesh is not a torsional element: its relative quantity is the dynamic
transmission error on the line of action (docs/conventions.md).

Losses.  Every block that dissipates energy outputs E_diss [J], the energy dissipated since
the start, so that an energy balance of a system can be closed (LOSS_OUTPUT).
"""
from __future__ import annotations

from .kernel import kernel
from .ports import inp, out

FLANGE_INPUTS = (
    inp("phi_a", "rad", "Angle of the inertia at flange a"),
    inp("w_a", "rad/s", "Speed of the inertia at flange a"),
    inp("phi_b", "rad", "Angle of the inertia at flange b"),
    inp("w_b", "rad/s", "Speed of the inertia at flange b"),
)
FLANGE_BONDS = (("tau_a", "w_a"), ("tau_b", "w_b"))  # torque output, speed of that flange

NODE_TORQUES = ("tau_a", "tau_b", "tau_c", "tau_d", "tau_e", "tau_f")  # six cover the power split's output gear


def node_torque_inputs(what="inertia"):
    return tuple(inp(n, "N.m", f"Torque applied to the {what} by connection {n[-1]}") for n in NODE_TORQUES)


def compliant_outputs(what: str, tau_meaning: str):
    """The outputs of a two-flange compliant element, in the order compliant() returns them."""
    return (
        out("tau_a", "N.m", f"Torque applied to the inertia at flange a{what and ' (' + what + ')'}, +tau"),
        out("tau_b", "N.m", "Torque applied to the inertia at flange b, -tau"),
        out("tau", "N.m", tau_meaning),
        out("phi_rel", "rad", "Relative angle phi_b - phi_a"),
        out("w_rel", "rad/s", "Relative speed w_b - w_a"),
    )


def loss_output(what):
    return out("E_diss", "J", f"Energy dissipated since the start ({what})")


@kernel
def relative(u):
    """(phi_rel, w_rel) of the flange inputs u = (phi_a, w_a, phi_b, w_b, ...)."""
    return u[2] - u[0], u[3] - u[1]


@kernel
def bond_energy(tau, w, phi, phi_now, h):
    """(delivered, received) through a bond over one step of h, from the element's torque tau and
    the node's speed w and angle phi at the step's start and the node's angle phi_now at its end:
    tau w h by the element's account, tau (phi_now - phi) by the node's.  Their difference over a
    run is the coupling's energy error (docs/engines.md).  The masters' observers and the compiled
    engine call this; the C master repeats it (systems/engines/native/fmu_master.c)."""
    return tau * w * h, tau * (phi_now - phi)


COMPLIANT = ("tau_a", "tau_b", "tau", "phi_rel", "w_rel")  # what compliant() returns, in its order


@kernel
def compliant(tau, phi_rel, w_rel):
    """(tau_a, tau_b, tau, phi_rel, w_rel): the flange torques of PartialCompliant, in one place."""
    return tau, -tau, tau, phi_rel, w_rel
