"""Sources and loads.

TorqueSource   tau(t) = tau0 + sum_k A_k sin(2 pi f_k t + p_k); seed 004's idle
               engine torque Tm = 2 + 0.5 sin(2 pi 25 t) N.m is the default.
SpeedSource    imposes phi(t), w(t) = w0 + dwdt t on a flange, exactly (a
               kinematic driver that takes the place of an inertia), and
               reports the torque it must deliver, -(sum of the torques
               the connected elements apply to it).  Seed 003 drives its
               inputs by speed and sweeps 1000..6000 rpm.
Load           tau = -(T_load + d_load w): a constant resisting torque and a
               viscous drag, applied to the inertia it is connected to.
"""
from __future__ import annotations

import math

from .inertia import TORQUE_INPUTS
from .ports import BlockSpec, inp, out, param

TWO_PI = 2.0 * math.pi


class TorqueSource:
    def __init__(self, tau0, A1, f1, p1, A2, f2, p2, A3, f3, p3):
        self.tau0 = tau0
        self.harmonics = [(A, TWO_PI * f, p) for A, f, p in ((A1, f1, p1), (A2, f2, p2), (A3, f3, p3)) if A != 0.0]

    def torque(self, t):
        tau = self.tau0
        for A, om, p in self.harmonics:
            tau += A * math.sin(om * t + p)
        return tau

    def outputs(self, t, u):
        return (self.torque(t),)

    def step(self, t, h, u):
        pass


class SpeedSource:
    def __init__(self, w0, dwdt, phi0):
        self.w0, self.dwdt, self.phi0 = w0, dwdt, phi0

    def outputs(self, t, u):
        phi = self.phi0 + self.w0 * t + 0.5 * self.dwdt * t * t
        return (phi, self.w0 + self.dwdt * t, self.dwdt, -(u[0] + u[1] + u[2] + u[3] + u[4] + u[5]))

    def step(self, t, h, u):
        pass


class Load:
    def __init__(self, T_load, d_load):
        self.T_load, self.d_load = T_load, d_load

    def outputs(self, t, u):
        tau = -(self.T_load + self.d_load * u[0])
        return (tau, -tau * u[0])

    def step(self, t, h, u):
        pass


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
    cls=TorqueSource,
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
        *[inp(n, "N.m", f"Torque applied to the driven flange by connection {n[-1]}") for n in TORQUE_INPUTS],
        out("phi", "rad", "Imposed angle", depends=()),
        out("w", "rad/s", "Imposed speed", depends=()),
        out("a", "rad/s2", "Imposed acceleration", depends=()),
        out("tau", "N.m", "Torque the source delivers to hold the speed"),
    ],
    cls=SpeedSource,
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
        out("P", "W", "Power absorbed by the load"),
    ],
    cls=Load,
    bonds=(("tau", "w"),),
)
