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


from .interfaces import NODE_TORQUES, node_torque_inputs
from .kernel import Kernel, keep_start, kernel
from .ports import Axis, BlockSpec, out, param

TORQUE_INPUTS = NODE_TORQUES


def prepare(p):
    return (p["J"], p["phi_start"], p["w_start"])


def initial(P):
    # phi, w_{n-1/2}, a_{n-1}, h_{n-1}, started (0/1)
    return (P[1], P[2], 0.0, 0.0, 0.0)


def has_memory(P):
    return False  # its (phi, w) are the motion states an integrator owns; nothing else to commit


start = keep_start  # nothing to take from the first inputs


@kernel
def acceleration(J, u):
    return (u[0] + u[1] + u[2] + u[3] + u[4] + u[5]) / J


@kernel
def evaluate(P, S, t, u):
    J, w_start = P[0], P[2]
    phi, w_half, a_prev, h_prev, started = S
    w = w_half + 0.5 * a_prev * h_prev if started else w_start
    return (phi, w, acceleration(J, u)), ()


@kernel
def update(P, S, t, h, u, y, z):
    phi, w_half, a_prev, h_prev, started = S
    a = y[2]
    if started:
        w_half += 0.5 * a * (h_prev + h)
    else:
        w_half = P[2] + 0.5 * a * h
    phi += w_half * h
    return (phi, w_half, a, h, 1.0)


SPEC = BlockSpec(
    name="Inertia",
    description="Rotational inertia J with up to six torque inputs; leapfrog integration of the held torques",
    variables=[
        param("J", "kg.m2", "Moment of inertia", 1e-3, min=0.0, exclusive_min=True),
        param("phi_start", "rad", "Initial angle", 0.0),
        param("w_start", "rad/s", "Initial angular speed", 0.0),
        *node_torque_inputs(),
        out("phi", "rad", "Absolute rotation angle", depends=()),
        out("w", "rad/s", "Absolute angular speed (synchronous estimate at the communication point)", depends=()),
        out("a", "rad/s2", "Angular acceleration from the torques currently applied"),
    ],
    kernel=Kernel(prepare=prepare, evaluate=evaluate, initial=initial, start=start, update=update, has_memory=has_memory,
                  outputs=("phi", "w", "a"), memory=("phi", "w_half", "a_prev", "h_prev", "started")),
    node=("phi", "w", TORQUE_INPUTS),
    states=(Axis("phi", "w", "a", "phi_start", "w_start"),),
)
