"""Preloaded torsional spring of a scissor (anti-backlash) gear, seed 000 section 3.3.

Between the fixed gear g2 (flange a) and the free gear g3 (flange b):

    T23 = ktor (dtheta0 + theta3 - theta2) + c23 (w3 - w2),   dtheta0 = Tpre / ktor

(seed 000: T23 = ktor(delta-theta + theta3 - theta2), delta-theta = Tpre/ktor,
with the equivalent damping c23 of the spring).  This is a spring-damper with
phi_rel = theta3 - theta2 and unstretched angle phi_rel0 = -Tpre/ktor, so it
calls the spring-damper equation.  The torque on g2 is +T23 and on g3 -T23:
the preload turns g3 back against g2 and the two clamp the pinion tooth.

Seed 000 also writes T23 = ktor(dtheta0 - flag (theta2 - theta3)) with a
rotation flag; that flag only flips its angle convention in reversal.  Our
angles keep one convention, so the spring needs no flag.

Units: seed 000 quotes ktor in N.mm/rad (1e3..1e9) and Tpre in N.mm
(1..1e5); here they are N.m/rad and N.m (divide by 1000).  Seed 000 puts
c23 on the line of action (N.s/m); the torsional c23 here is that times rb2^2.
x_tor = rb2 (theta2 - theta3) is the seed's DTE of the spring.
"""
from __future__ import annotations

from .ports import BlockSpec, out, param
from .spring_damper import FLANGE_INPUTS, spring_damper_torque


class AntibacklashSpring:
    def __init__(self, ktor, Tpre, c23, rb):
        self.ktor, self.Tpre, self.c23, self.rb = ktor, Tpre, c23, rb
        self.phi_rel0 = -Tpre / ktor

    def outputs(self, t, u):
        phi_a, w_a, phi_b, w_b = u
        phi_rel = phi_b - phi_a
        T23 = spring_damper_torque(self.ktor, self.c23, self.phi_rel0, phi_rel, w_b - w_a)
        return (T23, -T23, T23, phi_rel, -self.rb * phi_rel)

    def step(self, t, h, u):
        pass


SPEC = BlockSpec(
    name="AntibacklashSpring",
    description="Preloaded torsional spring between the fixed gear g2 and the free gear g3 of a scissor gear (seed 000, 3.3)",
    variables=[
        param("ktor", "N.m/rad", "Torsional stiffness of the spring (seed 000 sweeps 1..1e6 N.m/rad)", 1e3,
              min=0.0, exclusive_min=True),
        param("Tpre", "N.m", "Preload torque at theta3 = theta2 (seed 000 sweeps 1e-3..100 N.m)", 1.0, min=0.0),
        param("c23", "N.m.s/rad", "Torsional damping of the spring", 0.0, min=0.0),
        param("rb", "m", "Base radius of g2/g3, for x_tor", 0.05, min=0.0, exclusive_min=True),
        *FLANGE_INPUTS,
        out("tau_a", "N.m", "Torque applied to the fixed gear g2 (flange a), +T23"),
        out("tau_b", "N.m", "Torque applied to the free gear g3 (flange b), -T23"),
        out("T23", "N.m", "Spring torque between g2 and g3"),
        out("phi_rel", "rad", "theta3 - theta2"),
        out("x_tor", "m", "Spring DTE on the line of action, rb (theta2 - theta3)"),
    ],
    cls=AntibacklashSpring,
    bonds=(("tau_a", "w_a"), ("tau_b", "w_b")),
)
