"""Sources and loads.

TorqueSource   tau(t) = tau0 + sum_k A_k sin(2 pi f_k t + p_k); seed 004's idle
               engine torque Tm = 2 + 0.5 sin(2 pi 25 t) N.m is the default.
SpeedSource    imposes phi(t), w(t) = w0 + dwdt t on a flange, exactly (a
               kinematic driver that takes the place of an inertia), and
               reports the torque it must deliver, -(sum of the torques
               the connected elements apply to it).  Seed 003 drives its
               inputs by speed and sweeps 1000..6000 rpm.
Load           tau = -(T_load + d_load w): a constant resisting torque and a
               viscous drag, applied to the inertia it is connected to; it absorbs the power
               P = -tau w and reports the energy absorbed, E_diss, P held over each step.
"""
from __future__ import annotations

import math

from .interfaces import NODE_TORQUES, node_torque_inputs
from .kernel import keep_start, keep_update, kernel, never, no_memory
from .ports import BlockSpec, inp, out, param

TWO_PI = 2.0 * math.pi
TORQUE_INPUTS = NODE_TORQUES


class _Kernel:
    """A namespace per block, so that each BlockSpec names the module-like object of its kernel."""

    def __init__(self, **functions):
        self.__dict__.update(functions)


def _stateless():
    return {"initial": no_memory, "has_memory": never, "start": keep_start, "update": keep_update}


# -- TorqueSource -----------------------------------------------------------------------------
def torque_prepare(p):
    return (p["tau0"],) + tuple(x for k in (1, 2, 3) for x in (p[f"A{k}"], TWO_PI * p[f"f{k}"], p[f"p{k}"]))


@kernel
def harmonic_torque(P, t):
    tau0, A1, om1, p1, A2, om2, p2, A3, om3, p3 = P
    tau = tau0
    if A1 != 0.0:
        tau += A1 * math.sin(om1 * t + p1)
    if A2 != 0.0:
        tau += A2 * math.sin(om2 * t + p2)
    if A3 != 0.0:
        tau += A3 * math.sin(om3 * t + p3)
    return tau


@kernel
def torque_evaluate(P, S, t, u):
    return (harmonic_torque(P, t),), ()


# -- SpeedSource ------------------------------------------------------------------------------
def speed_prepare(p):
    return (p["w0"], p["dwdt"], p["phi0"])


@kernel
def speed_evaluate(P, S, t, u):
    w0, dwdt, phi0 = P
    phi = phi0 + w0 * t + 0.5 * dwdt * t * t
    return (phi, w0 + dwdt * t, dwdt, -(u[0] + u[1] + u[2] + u[3] + u[4] + u[5])), ()


# -- Load -------------------------------------------------------------------------------------
def load_prepare(p):
    return (p["T_load"], p["d_load"])


@kernel
def load_evaluate(P, S, t, u):
    T_load, d_load = P
    tau = -(T_load + d_load * u[0])
    P_abs = -tau * u[0]
    return (tau, P_abs, S[0]), ()


@kernel
def load_update(P, S, t, h, u, y, z):
    return (S[0] + y[1] * h,)


TORQUE_KERNEL = _Kernel(prepare=torque_prepare, evaluate=torque_evaluate, **_stateless())
SPEED_KERNEL = _Kernel(prepare=speed_prepare, evaluate=speed_evaluate, **_stateless())
LOAD_KERNEL = _Kernel(prepare=load_prepare, initial=lambda P: (0.0,), has_memory=lambda P: True, start=keep_start,
                      evaluate=load_evaluate, update=load_update)

HARMONICS = []
for _k, (_A, _f) in enumerate(((0.5, 25.0), (0.0, 50.0), (0.0, 75.0)), start=1):
    HARMONICS += [
        param(f"A{_k}", "N.m", f"Amplitude of harmonic {_k}", _A),
        param(f"f{_k}", "Hz", f"Frequency of harmonic {_k}", _f, min=0.0),
        param(f"p{_k}", "rad", f"Phase of harmonic {_k}", 0.0),
    ]

TORQUE_SOURCE = BlockSpec(
    name="TorqueSource",
    description="Torque with a mean and up to three harmonics (default: seed 004 idle engine, 2 + 0.5 sin(2 pi 25 t) N.m)",
    variables=[
        param("tau0", "N.m", "Mean torque", 2.0),
        *HARMONICS,
        out("tau", "N.m", "Torque applied to the connected inertia"),
    ],
    kernel=TORQUE_KERNEL,
    stop_time=1.0,
    step_size=1e-4,
)

SPEED_SOURCE = BlockSpec(
    name="SpeedSource",
    description="Imposed rotation w = w0 + dwdt t (kinematic driver); reports the torque it delivers",
    variables=[
        param("w0", "rad/s", "Speed at t = 0", 100.0),
        param("dwdt", "rad/s2", "Speed ramp rate", 0.0),
        param("phi0", "rad", "Angle at t = 0", 0.0),
        *node_torque_inputs("driven flange"),
        out("phi", "rad", "Imposed angle", depends=()),
        out("w", "rad/s", "Imposed speed", depends=()),
        out("a", "rad/s2", "Imposed acceleration", depends=()),
        out("tau", "N.m", "Torque the source delivers to hold the speed"),
    ],
    kernel=SPEED_KERNEL,
    node=("phi", "w", TORQUE_INPUTS),
)

LOAD = BlockSpec(
    name="Load",
    description="Constant resisting torque plus viscous drag, tau = -(T_load + d_load w)",
    variables=[
        param("T_load", "N.m", "Constant resisting torque", 0.0),
        param("d_load", "N.m.s/rad", "Viscous drag coefficient", 0.0, min=0.0),
        inp("w", "rad/s", "Speed of the loaded inertia"),
        out("tau", "N.m", "Torque applied to the loaded inertia"),
        out("P", "W", "Power absorbed by the load, -tau w"),
        out("E_diss", "J", "Energy absorbed by the load since the start (P held over each step)", depends=()),
    ],
    kernel=LOAD_KERNEL,
    bonds=(("tau", "w"),),
)
