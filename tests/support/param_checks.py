"""Range checks of a block's parameters, for the kernel tests: the project's standard for bad input
is an error that names the component, the parameter and the allowed range."""
from __future__ import annotations

import pytest

from components.ports import ParameterError


def refused(spec, name: str, allowed: str, **params):
    """spec.build(**params) raises a ParameterError naming the block, the parameter `name` and `allowed`."""
    with pytest.raises(ParameterError) as e:
        spec.build(**params)
    text = str(e.value)
    assert text.startswith(f"{spec.name}: parameter {name} = "), text
    assert allowed in text, text
    return e.value


def lower_bound(spec, name, exclusive, unit, **others):
    """The range [0, inf) (or (0, inf) if exclusive) of a parameter: -0.5 refused, 0.5 accepted, 0 refused
    exactly when the bound is exclusive.  (0.5 and -0.5: a bound moved by +-1 is seen.)"""
    allowed = f"{'(' if exclusive else '['}0.0, +inf) {unit}"
    refused(spec, name, allowed, **{name: -0.5}, **others)
    spec.build(**{name: 0.5}, **others)
    if exclusive:
        refused(spec, name, allowed, **{name: 0.0}, **others)
    else:
        spec.build(**{name: 0.0}, **others)
