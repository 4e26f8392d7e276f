"""Linear torsional spring-damper (Modelica: Rotational.Components.SpringDamper).

    phi_rel = phi_b - phi_a,  w_rel = w_b - w_a
    tau     = c (phi_rel - phi_rel0) + d w_rel

tau is the torque the element transmits (Modelica's flange_b.tau).  The
torque it applies to the inertia at flange a is +tau, at flange b -tau: a
stretched spring pulls the two inertias towards each other.
"""
from __future__ import annotations

from .ports import BlockSpec, inp, out, param

FLANGE_INPUTS = [
    inp("phi_a", "rad", "Angle of the inertia at flange a"),
    inp("w_a", "rad/s", "Speed of the inertia at flange a"),
    inp("phi_b", "rad", "Angle of the inertia at flange b"),
    inp("w_b", "rad/s", "Speed of the inertia at flange b"),
]


def spring_damper_torque(c, d, phi_rel0, phi_rel, w_rel):
    return c * (phi_rel - phi_rel0) + d * w_rel


class SpringDamper:
    def __init__(self, c, d, phi_rel0):
        self.c, self.d, self.phi_rel0 = c, d, phi_rel0

    def outputs(self, t, u):
        phi_a, w_a, phi_b, w_b = u
        phi_rel = phi_b - phi_a
        w_rel = w_b - w_a
        tau = spring_damper_torque(self.c, self.d, self.phi_rel0, phi_rel, w_rel)
        return (tau, -tau, tau, phi_rel, w_rel)

    def step(self, t, h, u):
        pass


SPEC = BlockSpec(
    name="SpringDamper",
    description="Linear torsional spring and damper in parallel between flanges a and b",
    variables=[
        param("c", "N.m/rad", "Spring constant", 1e4, min=0.0),
        param("d", "N.m.s/rad", "Damping constant", 0.0, min=0.0),
        param("phi_rel0", "rad", "Unstretched spring angle", 0.0),
        *FLANGE_INPUTS,
        out("tau_a", "N.m", "Torque applied to the inertia at flange a (= +tau)"),
        out("tau_b", "N.m", "Torque applied to the inertia at flange b (= -tau)"),
        out("tau", "N.m", "Transmitted torque c (phi_rel - phi_rel0) + d w_rel"),
        out("phi_rel", "rad", "Relative angle phi_b - phi_a"),
        out("w_rel", "rad/s", "Relative speed w_b - w_a"),
    ],
    cls=SpringDamper,
    bonds=(("tau_a", "w_a"), ("tau_b", "w_b")),
)
