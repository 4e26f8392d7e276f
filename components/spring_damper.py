"""Linear torsional spring-damper (Modelica: Rotational.Components.SpringDamper).

    tau = c (phi_rel - phi_rel0) + d w_rel,   phi_rel = phi_b - phi_a, w_rel = w_b - w_a

A two-flange compliant element (components.interfaces): the torque it applies to the inertia
at flange a is +tau, at flange b -tau.
"""
from __future__ import annotations


from .interfaces import COMPLIANT, FLANGE_BONDS, FLANGE_INPUTS, compliant, compliant_outputs, relative
from .kernel import Kernel, kernel
from .ports import BlockSpec, param


@kernel
def spring_damper_torque(c, d, phi_rel0, phi_rel, w_rel):
    return c * (phi_rel - phi_rel0) + d * w_rel


def prepare(p):
    return (p["c"], p["d"], p["phi_rel0"])


@kernel
def evaluate(P, S, t, u):
    c, d, phi_rel0 = P
    phi_rel, w_rel = relative(u)
    return compliant(spring_damper_torque(c, d, phi_rel0, phi_rel, w_rel), phi_rel, w_rel), ()


SPEC = BlockSpec(
    name="SpringDamper",
    description="Linear torsional spring and damper in parallel between flanges a and b",
    variables=[
        param("c", "N.m/rad", "Spring constant", 1e4, min=0.0),
        param("d", "N.m.s/rad", "Damping constant", 0.0, min=0.0),
        param("phi_rel0", "rad", "Unstretched spring angle", 0.0),
        *FLANGE_INPUTS,
        *compliant_outputs("", "Transmitted torque c (phi_rel - phi_rel0) + d w_rel (Modelica's flange_b.tau)"),
    ],
    kernel=Kernel(prepare=prepare, evaluate=evaluate, outputs=COMPLIANT),
    bonds=FLANGE_BONDS,
)
