"""Continuation: what one point hands the next on its line.

Carried (as the next point's parameters, so the next run starts where this one ended):
* Inertia: phi_start, w_start <- the final phi and w (w: the synchronous estimate; the leapfrog
  half step restarts from it, an O(h) perturbation of one step);
* SpeedSource: phi0 <- the final phi (its speed is the next point's own w0, dwdt); where that
  speed differs from the one the previous point ended at (a speed or mesh-frequency sweep), every
  Inertia's w_start is scaled by the ratio: the train driven by the source turns at its new
  kinematic speed with the vibration it had (scaled alike), instead of meeting the driver with a
  jump of speed that would kick it off its branch (seed 001's pair at a 2 kHz mesh: 2 % in f_mesh would close the
  gap at 0.6 m/s);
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
    state, speeds = {}, {}
    for name, b in system.blocks.items():
        if b.type == "Inertia":
            state[name] = {"phi_start": float(results[f"{name}.phi"][-1]), "w_start": float(results[f"{name}.w"][-1])}
        elif b.type == "SpeedSource":
            state[name] = {"phi0": float(results[f"{name}.phi"][-1])}
            speeds[name] = float(system.param(name, "w0")) + float(system.param(name, "dwdt")) * T
        elif b.type == "TorqueSource":
            state[name] = {f"p{k}": math.fmod(float(system.param(name, f"p{k}"))
                                              + TWO_PI * float(system.param(name, f"f{k}")) * T, TWO_PI)
                           for k in (1, 2, 3)}
    if speeds:
        state[SPEEDS] = speeds
    return state


SPEEDS = "_speed_sources"  # not a block name (block names are identifiers): the sources' end speeds


def speed_ratio(system, speeds: dict) -> float:
    """New over old speed of the SpeedSources (1 where there are none, or their ratios differ,
    or an old speed is 0: then there is no one kinematic scale to apply)."""
    ratios = {float(system.param(n, "w0")) / w for n, w in speeds.items() if n in system.blocks and w != 0.0}
    return ratios.pop() if len(ratios) == 1 and len(speeds) == len([n for n in speeds if n in system.blocks]) else 1.0


def apply(system, state: dict):
    state = state or {}
    for name, params in state.items():
        if name in system.blocks:
            system.blocks[name].params.update(params)
    r = speed_ratio(system, state.get(SPEEDS, {}))
    if r != 1.0:
        for name, b in system.blocks.items():
            if b.type == "Inertia" and name in state:
                b.params["w_start"] = r * float(b.params["w_start"])
    return system
