"""Continuation: what one point hands the next on its line.

Carried (as the next point's parameters, so the next run starts where this one ended):
* Inertia: phi_start, w_start <- the final phi and w (w: the synchronous estimate; the leapfrog
  half step restarts from it, an O(h) perturbation of one step);
* SpeedSource: phi0 <- the final phi (its speed is the next point's own w0, dwdt);
* TorqueSource: each harmonic's phase p_k <- p_k + 2 pi f_k T, the phase it reached at the end
  T, so the excitation goes on without a jump although every run's clock starts at 0.

Not carried: block memory (the clutch's hysteresis state, GearMesh contact counters, the
energy sums of Load and of the bonds), the time (each point runs from t = 0; a GearMesh's
stiffness and error follow the angle, so they continue), a SpeedSource's ramp.
"""
from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi


def record_for(system) -> list:
    """The outputs a continuation needs recorded: every node's phi and w."""
    refs = []
    for name, b in system.blocks.items():
        if b.type == "Inertia":
            refs += [f"{name}.phi", f"{name}.w"]
        elif b.type == "SpeedSource":
            refs.append(f"{name}.phi")
    return [r for r in refs if r not in system.record]


def end_state(results, system) -> dict:
    """{block: {parameter: value}} that starts the next point where this one ended."""
    if not len(results.time):
        return {}
    T = float(results.time[-1])
    state = {}
    for name, b in system.blocks.items():
        if b.type == "Inertia":
            state[name] = {"phi_start": float(results[f"{name}.phi"][-1]), "w_start": float(results[f"{name}.w"][-1])}
        elif b.type == "SpeedSource":
            state[name] = {"phi0": float(results[f"{name}.phi"][-1])}
        elif b.type == "TorqueSource":
            state[name] = {f"p{k}": math.fmod(float(system.param(name, f"p{k}"))
                                              + TWO_PI * float(system.param(name, f"f{k}")) * T, TWO_PI)
                           for k in (1, 2, 3)}
    return state


def apply(system, state: dict):
    for name, params in (state or {}).items():
        if name in system.blocks:
            system.blocks[name].params.update(params)
    return system
