"""Preloaded torsional spring of a scissor (anti-backlash) gear, seed 000 section 3.3.

Between the fixed gear g2 (flange a) and the free gear g3 (flange b):

    T23 = ktor (dtheta0 + theta3 - theta2) + c23 (w3 - w2),   dtheta0 = Tpre / ktor

(seed 000: T23 = ktor(delta-theta + theta3 - theta2), delta-theta = Tpre/ktor,
with the equivalent damping c23 of the spring).  This is a spring-damper with
phi_rel = theta3 - theta2 and unstretched angle phi_rel0 = -Tpre/ktor, so it
calls the spring-damper equation, and a two-flange compliant element with tau = T23: the
torque on g2 is +T23 and on g3 -T23, so the preload turns g3 back against g2 and the two
clamp the pinion tooth.

Seed 000 also writes T23 = ktor(dtheta0 - flag (theta2 - theta3)) with a
rotation flag; that flag only flips its angle convention in reversal.  Our
angles keep one convention, so the spring needs no flag.

Units: seed 000 quotes ktor in N.mm/rad (1e3..1e9) and Tpre in N.mm
(1..1e5); here they are N.m/rad and N.m (divide by 1000).  Seed 000 puts
c23 on the line of action (N.s/m); the torsional c23 here is that times rb2^2.
x_tor = rb2 (theta2 - theta3) is the seed's DTE of the spring.
"""
from __future__ import annotations


from .interfaces import COMPLIANT, FLANGE_BONDS, FLANGE_INPUTS, compliant, compliant_outputs, relative
from .kernel import Kernel, kernel
from .ports import BlockSpec, out, param
from .spring_damper import spring_damper_torque


def prepare(p):
    return (p["ktor"], p["c23"], -p["Tpre"] / p["ktor"], p["rb"])


@kernel
def evaluate(P, S, t, u):
    ktor, c23, phi_rel0, rb = P
    phi_rel, w_rel = relative(u)
    y = compliant(spring_damper_torque(ktor, c23, phi_rel0, phi_rel, w_rel), phi_rel, w_rel)
    return y + (-rb * phi_rel,), ()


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
        *compliant_outputs("the fixed gear g2", "Spring torque T23 = ktor (Tpre/ktor + theta3 - theta2) + c23 (w3 - w2)"),
        out("x_tor", "m", "Spring DTE on the line of action, rb (theta2 - theta3)"),
    ],
    kernel=Kernel(prepare=prepare, evaluate=evaluate, outputs=COMPLIANT + ("x_tor",)),
    bonds=FLANGE_BONDS,
)
