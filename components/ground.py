"""Spring and damper from one flange to the housing (Modelica: Rotational.Components.SpringDamper
with flange_b connected to a Fixed; a torsional vibration damper, an engine mount or a bearing's
drag seen by one shaft).

    tau = -(c (phi - phi0) + d w)                  [N.m], the torque applied to the inertia
    E_diss(t_{n+1}) = E_diss(t_n) + d w_n^2 h_n    [J], the damper's power held over each step

With flange b fixed, Modelica's phi_rel = phi_b - phi_a = -phi and its flange_b.tau = c phi_rel + d w_rel
= -(c phi + d w) is the torque on the flange that moves: this block's tau (phi0 = 0).  The dissipated
energy is summed as the Load and the Clutch sum theirs (the power at the step's start held over
the step), so an energy balance of a system with it closes.

Analytic reference (tests/components/test_ground_spring_damper.py): an inertia J on it, started at
phi0 + Phi with speed 0, is the damped oscillator J phi'' + d phi' + c (phi - phi0) = 0.
"""
from __future__ import annotations

from .kernel import Kernel, kernel
from .ports import BlockSpec, inp, out, param

OUTPUTS = ("tau", "E_diss")
MEMORY = ("E_diss",)


def prepare(p):
    return (p["c"], p["d"], p["phi0"])


def initial(P):
    return (0.0,)  # nothing dissipated yet


def has_memory(P):
    return True  # the dissipated energy


@kernel
def evaluate(P, S, t, u):
    c, d, phi0 = P
    phi, w = u
    (E_diss,) = S
    return (-(c * (phi - phi0) + d * w), E_diss), (d * w * w,)


@kernel
def update(P, S, t, h, u, y, z):
    (E_diss,) = S
    (power,) = z
    return (E_diss + power * h,)


SPEC = BlockSpec(
    name="GroundSpringDamper",
    description="Torsional spring and damper from a flange to the housing, tau = -(c (phi - phi0) + d w)",
    variables=[
        param("c", "N.m/rad", "Spring constant to the housing", 0.0, min=0.0),
        param("d", "N.m.s/rad", "Damping constant to the housing", 1e-3, min=0.0),
        param("phi0", "rad", "Angle at which the spring is unstretched", 0.0),
        inp("phi", "rad", "Angle of the inertia at the flange"),
        inp("w", "rad/s", "Speed of the inertia at the flange"),
        out("tau", "N.m", "Torque applied to the inertia, -(c (phi - phi0) + d w)"),
        out("E_diss", "J", "Energy dissipated by the damper since the start (its power held over each step)",
            depends=()),
    ],
    kernel=Kernel(prepare=prepare, evaluate=evaluate, initial=initial, update=update, has_memory=has_memory,
                  outputs=OUTPUTS, memory=MEMORY),
    bonds=(("tau", "w"),),
)
