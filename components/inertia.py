"""Rotational inertia (Modelica: Rotational.Components.Inertia).

    J * a = tau_a + tau_b + tau_c + tau_d + tau_e + tau_f

Each input is the torque one connected element applies to this inertia (so
the inertia only adds them); unconnected inputs stay at 0.  Six inputs cover
the power-split output gear: four meshes, a load and one spare.

Integration over a communication step (why this scheme): in co-simulation
the torques are evaluated once, at the start of the step, from the states at
that instant, and held.  The "exact for constant torque" update
phi += w h + a h^2/2, w += a h is explicit Euler in w and gains energy once
two inertias are coupled by a stiff spring (a mesh at 5 kHz with a 1e-5 s
step).  We use velocity Verlet (leapfrog) instead, with its closing
half-kick deferred to the next step, when the torque at the new position is
known:

    w_{n+1/2} = w_{n-1/2} + a_n (h_{n-1} + h_n)/2     (first step: w_0 + a_0 h_0/2)
    phi_{n+1} = phi_n + w_{n+1/2} h_n

This is symplectic (a coupled undamped system keeps a bounded energy for
omega*h < 2), second order, and still exact for a lone inertia under constant
torque: phi_n = phi_0 + w_0 t + a t^2/2.  The reported speed is the
synchronous estimate w_n = w_{n-1/2} + a_{n-1} h_{n-1}/2, exact under
constant torque and second-order accurate otherwise; it does not depend on
the current inputs, so no algebraic loop forms through a damper.
"""
from __future__ import annotations

from .ports import BlockSpec, inp, out, param

TORQUE_INPUTS = ("tau_a", "tau_b", "tau_c", "tau_d", "tau_e", "tau_f")


class Inertia:
    def __init__(self, J, phi_start, w_start):
        self.J = J
        self.phi = phi_start
        self.w_start = w_start
        self.w_half = w_start
        self.a_prev = 0.0
        self.h_prev = 0.0
        self.started = False

    def acceleration(self, u) -> float:
        return (u[0] + u[1] + u[2] + u[3] + u[4] + u[5]) / self.J

    def speed(self) -> float:
        if not self.started:
            return self.w_start
        return self.w_half + 0.5 * self.a_prev * self.h_prev

    def outputs(self, t, u):
        return (self.phi, self.speed(), self.acceleration(u))

    def step(self, t, h, u):
        a = self.acceleration(u)
        if self.started:
            self.w_half += 0.5 * a * (self.h_prev + h)
        else:
            self.w_half = self.w_start + 0.5 * a * h
            self.started = True
        self.phi += self.w_half * h
        self.a_prev = a
        self.h_prev = h


SPEC = BlockSpec(
    name="Inertia",
    description="Rotational inertia J with up to six torque inputs; leapfrog integration of the held torques",
    variables=[
        param("J", "kg.m2", "Moment of inertia", 1e-3, min=0.0, exclusive_min=True),
        param("phi_start", "rad", "Initial angle", 0.0),
        param("w_start", "rad/s", "Initial angular speed", 0.0),
        *[inp(n, "N.m", f"Torque applied to the inertia by connection {n[-1]}") for n in TORQUE_INPUTS],
        out("phi", "rad", "Absolute rotation angle", depends=()),
        out("w", "rad/s", "Absolute angular speed (synchronous estimate at the communication point)", depends=()),
        out("a", "rad/s2", "Angular acceleration from the torques currently applied"),
    ],
    cls=Inertia,
    node=("phi", "w", TORQUE_INPUTS),
)
