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
