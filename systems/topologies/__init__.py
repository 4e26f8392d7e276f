"""The three topologies of the papers that `run` knows: driveline (seed 004), antibacklash
(seed 000), powersplit (seed 003), internal_pair (seed 001).  Each module has DEFAULTS (value, unit, source: one place a
user overrides), build(**overrides) -> System, and metrics(results, system) -> dict, which
reads the parameters of the blocks that ran (System.param).  internal_pair (seed 001) also keeps
internal_pair(), the viscous pair of scripts/meshing_states.py.
"""
from __future__ import annotations

import importlib
import math
import numbers

from components.mesh.geometry import base_radius

NAMES = ("driveline", "antibacklash", "powersplit", "internal_pair")


def get(name):
    if name not in NAMES:
        raise KeyError(f"unknown topology {name!r}; known: {', '.join(NAMES)}")
    return importlib.import_module(f"{__name__}.{name}")


# every topology's `start` parameter (its DEFAULTS entry): where a run starts from
START = ("rest", "1", "the start state: 'rest' (every inertia at its phi_start and w_start, 0 unless set) or "
                      "'operating' (the quasi-static operating point under the mean loads, as `modes` solves it: the "
                      "steady rotation where the loads' damping holds the system, else the uniformly accelerating "
                      "equilibrium; it sets every inertia's phi_start and w_start; docs/studies.md, 'Start state')")
STARTS = ("rest", "operating")


def with_start(system, start=None):
    """The system set to start where system.info["start"] (or `start`) says: 'rest' leaves the
    inertias' start values as they are; 'operating' puts them at the quasi-static operating point
    of the system's current parameters (systems.analysis.linear.Linearizer.equilibrium: the mean
    loads, the mean mesh stiffness, no hysteresis; a clutch's slider starts relaxed, H_start = 0
    unless set).  Called by every topology's build() and again after block parameters are set
    (run --set, a study's point), so the point follows the parameters that run."""
    start = system.info.get("start", "rest") if start is None else start
    if start not in STARTS:
        raise ValueError(f"{system.kind or system.name}: start = {start!r}; allowed: {', '.join(map(repr, STARTS))}")
    system.info["start"] = start
    if start == "operating":
        from systems.analysis.linear import LinearizationError, Linearizer

        try:
            lin = Linearizer(system)
            q, w, notes = lin.equilibrium()
        except LinearizationError as e:
            raise LinearizationError(f"{system.kind or system.name}: start = 'operating': {e}") from None
        q = _open_meshes_as_started(lin, q, w)
        for name, q_i, w_i in zip(lin.dofs, q, w):
            system.blocks[name].params["phi_start"] = float(q_i)
            system.blocks[name].params["w_start"] = float(w_i)
        system.info["start_notes"] = list(notes)
    return system


def _open_meshes_as_started(lin, q, w):
    """An inertia held by nothing but a mesh open at the operating point (an unloaded gear) may sit
    anywhere in the backlash: the equilibrium leaves it where its continuation stopped, at a flank's
    edge, one touch from an impact.  It is put where the start angles put it (the DTE those give:
    the middle of the backlash at rest), which is also where a slow run-up from rest leaves it."""
    import numpy as np

    q0, w0 = lin.start_state()
    q = np.array(q, float)
    tangents = lin.tangents(q, w, closed=False)[0]
    lin.start(q, w)
    forces = {el.name: lin.force(el, q, w) for el in lin.elements}
    scale = max([np.abs(f).max() for f in forces.values()] + [1e-300])
    for el in lin.elements:
        if lin.types[el.name] != "GearMesh":
            continue
        ix = el.out_idx["x"]
        others = [e.name for e in lin.elements if e is not el]
        K_others = sum((tangents[n][0] for n in others), np.zeros((len(q), len(q))))
        # held by nothing else, and the mesh carries no more than the equilibrium's residual
        js = {lin.index[n] for _, n, what in el.feeds if what == "phi" and n in lin.index}
        js = {j for j in js if not np.any(K_others[j]) and all(forces[n][j] == 0.0 for n in others)
              and abs(forces[el.name][j]) <= 1e-8 * scale}
        if len(js) != 1:
            continue
        j = js.pop()
        lin.start(q0, w0)
        target = lin.outputs(el, q0, w0)[ix]
        lin.start(q, w)
        x = lin.outputs(el, q, w)[ix]
        moved = q.copy()
        moved[j] += 1e-3
        slope = (lin.outputs(el, moved, w)[ix] - x) / 1e-3  # x is linear in each flange angle
        if slope != 0.0:
            q[j] += (target - x) / slope
    return q


def resolve(defaults: dict, overrides: dict, topology: str) -> dict:
    """Defaults merged with overrides; an unknown name is an error that lists the known ones."""
    unknown = [k for k in overrides if k not in defaults]
    if unknown:
        raise KeyError(f"{topology}: unknown parameter(s) {', '.join(unknown)}; known: {', '.join(defaults)}")
    values = {k: v[0] for k, v in defaults.items()}
    values.update({k: _typed(topology, k, v, defaults[k]) for k, v in overrides.items()})
    return values


def _typed(topology, name, value, default):
    """An override of the default's kind: an integer where the default is one (2.0 is 2, 2.5 and
    'abc' are errors, never truncated), a number where it is a number (true is not one)."""
    v, unit, source = default
    if isinstance(v, bool) or isinstance(v, str):
        if type(value) is not type(v):
            raise ValueError(f"{topology}: {name} = {value!r} must be a {type(v).__name__} ({source})")
        return value
    number = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if isinstance(v, numbers.Integral):
        if not number or not math.isfinite(value) or value != int(value):
            raise ValueError(f"{topology}: {name} = {value!r} must be an integer ({source})")
        return int(value)
    if not number:
        raise ValueError(f"{topology}: {name} = {value!r} must be a number [{unit}] ({source})")
    return value


def base_radii(system, mesh):
    """(rb_a, rb_b) of a GearMesh block: its parameters, or m z cos(alpha) / 2 where one is 0,
    as the block itself takes them."""
    p = lambda name: system.param(mesh, name)  # noqa: E731
    return tuple(p(f"rb_{s}") if p(f"rb_{s}") > 0.0 else base_radius(p("m"), p(f"z_{s}"), p("alpha")) for s in "ab")
