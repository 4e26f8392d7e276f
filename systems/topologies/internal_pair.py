"""Meshing states of seed 001's internal pair over mesh frequency, and Poincare sections.

    python scripts/meshing_states.py     # writes the state map and the sections as PNG

The system is the seed's torsional pair: the pinion (21 teeth, m = 5 mm, alpha = 0.35 rad,
50 mm wide) turned at a constant speed, meshing with the ring (84 teeth) that carries a
constant load and its inertia; the mesh is the single/double-tooth wave from the involute
contact ratio (1.884), backlash on both flanks, viscous damping and a static transmission error
at the mesh frequency as the excitation.  Seed 001 Table 1 gives only the geometry and E; the
stiffness, inertia, load, damping and error below are chosen and said so.
"""
from __future__ import annotations

import math

import numpy as np

from components.mesh.geometry import base_radius, transverse_contact_ratio
from components.mesh.stiffness import rectangular_mean

from ..model import System

Z_P, Z_G, M, ALPHA, WIDTH = 21, 84, 5e-3, 0.35, 50e-3  # seed 001 Table 1
STUDY = {
    "k_s": 7.0e8,    # N/m, chosen: single-tooth stiffness of a 50 mm steel pair (ISO 6336 c' ~ 14 N/mm/um)
    "k_d": 1.2e9,    # N/m, chosen: double-tooth zone
    "J_ring": 1.0,   # kg.m2, chosen
    "T_load": 700.0,  # N.m on the ring, chosen: static mesh force 3.5 kN, a few um of deflection
    "zeta": 0.02,    # mesh damping ratio, chosen
    "e1": 10e-6,     # m, static transmission error amplitude at the mesh frequency, chosen
    "b": 100e-6,     # m, total backlash on the line of action, chosen
}


def natural_frequency(**p):
    q = {**STUDY, **p}
    rb_g = base_radius(M, Z_G, ALPHA)
    k_mean = rectangular_mean(q["k_s"], q["k_d"], EPS)
    return math.sqrt(k_mean * rb_g**2 / q["J_ring"]) / (2 * math.pi)


EPS = transverse_contact_ratio(M, Z_P, Z_G, ALPHA, internal=True)


def internal_pair(f_mesh, periods=300, steps_per_period=200, **p) -> System:
    """The pair at mesh frequency f_mesh [Hz], recorded once per communication step."""
    q = {**STUDY, **p}
    w_p = 2 * math.pi * f_mesh / Z_P
    rb_p, rb_g = base_radius(M, Z_P, ALPHA), base_radius(M, Z_G, ALPHA)
    h = 1.0 / (f_mesh * steps_per_period)
    # start on the drive flank at the static deflection, the ring at its kinematic speed
    F0 = q["T_load"] / rb_g
    k0 = rectangular_mean(q["k_s"], q["k_d"], EPS)
    x0 = q["b"] / 2 + F0 / k0
    blocks = {
        "pinion": {"type": "SpeedSource", "params": {"w0": w_p}},
        "ring": {"type": "Inertia", "params": {"J": q["J_ring"], "w_start": w_p * rb_p / rb_g, "phi_start": -x0 / rb_g}},
        "load": {"type": "TorqueSource", "params": {"tau0": -q["T_load"], "A1": 0.0}},
        "mesh": {"type": "GearMesh", "params": {
            "z_a": Z_P, "z_b": Z_G, "m": M, "alpha": ALPHA, "internal": 1, "b": q["b"], "k_model": 1,
            "k_s": q["k_s"], "k_d": q["k_d"], "zeta": q["zeta"], "J_a": 1e6, "J_b": q["J_ring"], "e1": q["e1"]}},
    }
    conns = ["pinion.phi -> mesh.phi_a", "pinion.w -> mesh.w_a", "ring.phi -> mesh.phi_b", "ring.w -> mesh.w_b",
             "mesh.tau_a -> pinion.tau_a", "mesh.tau_b -> ring.tau_a", "load.tau -> ring.tau_b"]
    return System("internal_pair", blocks, conns, record=["mesh.x", "mesh.x_dot", "mesh.F", "mesh.state", "mesh.s"],
                  step=h, stop=periods / f_mesh, output_interval=h, kind="",
                  info={"f_mesh": f_mesh, "steps_per_period": steps_per_period})


def poincare(results, system, skip_periods=100):
    """Poincare section at the mesh period: (x, x_dot) once per period after skip_periods."""
    n = system.info["steps_per_period"]
    x, v = results["mesh.x"], results["mesh.x_dot"]
    idx = np.arange(skip_periods * n, len(x), n)
    return x[idx], v[idx]


def state_fractions(results, system, skip_periods=100):
    """Share of time in each of the five states after skip_periods (keys -2, -1, 0, 1, 2)."""
    st = results["mesh.state"][skip_periods * system.info["steps_per_period"]:].astype(int)
    return {k: float(np.mean(st == k)) for k in (-2, -1, 0, 1, 2)}
