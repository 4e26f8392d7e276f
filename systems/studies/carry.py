"""Continuation: what one point hands the next on its line.  What carries is declared by each
block (components.ports.BlockSpec), not here:

* its state axes (`states`: an Inertia's phi and w, a LateralBearing's x, y and their speeds):
  the start parameters <- the final values (a speed: the synchronous estimate; the leapfrog half
  step restarts from it, an O(h) perturbation of one step);
* its `continuation(params, end, T)`: a SpeedSource's phi0 <- its final phi (its speed is the next
  point's own w0, dwdt); a TorqueSource's harmonic phases p_k <- p_k + 2 pi f_k T, the phase each
  reached at the end T, so the excitation goes on without a jump although every run's clock
  starts at 0;
* its `drive_speed(params, T)`: where a speed source's speed differs from the one the previous
  point ended at (a speed or mesh-frequency sweep), every rotational state's speed (an axis whose
  speed is in rad/s) is scaled by the ratio: the train driven by the source turns at its new
  kinematic speed with the vibration it had (scaled alike), instead of meeting the driver with a
  jump of speed that would kick it off its branch (seed 001's pair at a 2 kHz mesh: 2 % in f_mesh
  would close the gap at 0.6 m/s).

Not carried: block memory (the clutch's hysteresis state, GearMesh contact counters, the
energy sums of Load and of the bonds), the time (each point runs from t = 0; a GearMesh's
stiffness and error follow the angle, so they continue), a SpeedSource's ramp.
"""
from __future__ import annotations

def _specs(system):
    """(name, spec) of the blocks that are the library's own (another tool's FMU declares nothing)."""
    from components.catalog import SPECS

    return [(name, SPECS[b.type]) for name, b in system.blocks.items() if b.type in SPECS]


def record_for(system) -> list:
    """The outputs a continuation needs recorded: every state axis's position and speed, and
    what the blocks' continuations read."""
    refs = []
    for name, spec in _specs(system):
        for axis in spec.states:
            refs += [f"{name}.{axis.position}", f"{name}.{axis.speed}"]
        refs += [f"{name}.{o}" for o in spec.continued]
    return [r for r in dict.fromkeys(refs) if r not in system.record]


def end_state(results, system) -> dict:
    """{block: {parameter: value}} that starts the next point where this one ended."""
    if not len(results.time):
        return {}
    T = float(results.time[-1])
    state, speeds = {}, {}
    for name, spec in _specs(system):
        carried = {}
        for axis in spec.states:
            carried[axis.position_start] = float(results[f"{name}.{axis.position}"][-1])
            carried[axis.speed_start] = float(results[f"{name}.{axis.speed}"][-1])
        if spec.continuation is not None:
            params = _params(system, name, spec)
            end = {o: float(results[f"{name}.{o}"][-1]) for o in spec.continued}
            carried.update(spec.continuation(params, end, T))
        if spec.drive_speed is not None:
            speeds[name] = spec.drive_speed(_params(system, name, spec), T)
        if carried:
            state[name] = carried
    if speeds:
        state[SPEEDS] = speeds
    return state


SPEEDS = "_speed_sources"  # not a block name (block names are identifiers): the sources' end speeds


def _params(system, name, spec):
    return {v.name: system.param(name, v.name) for v in spec.parameters}


def speed_ratio(system, speeds: dict) -> float:
    """New over old speed of the speed sources: each one's drive speed at the next point's start
    over the one the previous point ended at (1 where there are none, or their ratios differ, or
    an old speed is 0: then there is no one kinematic scale to apply)."""
    specs = dict(_specs(system))
    ratios = {float(specs[n].drive_speed(_params(system, n, specs[n]), 0.0)) / w for n, w in speeds.items()
              if n in specs and specs[n].drive_speed is not None and w != 0.0}
    return ratios.pop() if len(ratios) == 1 and len(speeds) == len([n for n in speeds if n in system.blocks]) else 1.0


def apply(system, state: dict):
    state = state or {}
    for name, params in state.items():
        if name in system.blocks:
            system.blocks[name].params.update(params)
    r = speed_ratio(system, state.get(SPEEDS, {}))
    if r != 1.0:
        for name, spec in _specs(system):
            if name not in state:
                continue
            for axis in spec.states:
                if spec.var(axis.speed).unit == "rad/s":  # a rotation: kinematic; a translation is vibration only
                    b = system.blocks[name]
                    b.params[axis.speed_start] = r * float(b.params[axis.speed_start])
    return system
