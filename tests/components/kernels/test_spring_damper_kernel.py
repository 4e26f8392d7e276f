"""SpringDamper (Modelica Rotational.Components.SpringDamper) against hand values:
tau = c (phi_rel - phi_rel0) + d w_rel, phi_rel = phi_b - phi_a, +tau on flange a, -tau on flange b."""
from __future__ import annotations

import pytest

from components import spring_damper as sd
from tests.support.param_checks import lower_bound


def test_torque_by_hand():
    """c = 200, d = 3, phi_rel0 = 0.01: phi_rel = 0.5 - 0.2 = 0.3, w_rel = 1 - 5 = -4:
    tau = 200 (0.3 - 0.01) + 3 (-4) = 58 - 12 = 46."""
    assert sd.spring_damper_torque(200.0, 3.0, 0.01, 0.3, -4.0) == pytest.approx(46.0, rel=1e-14)
    P = sd.prepare({"c": 200.0, "d": 3.0, "phi_rel0": 0.01})
    y, z = sd.evaluate(P, sd.SPEC.kernel.initial(P), 0.0, (0.2, 5.0, 0.5, 1.0))
    assert y == pytest.approx((46.0, -46.0, 46.0, 0.3, -4.0), rel=1e-14) and z == ()
    assert sd.SPEC.kernel.has_memory(P) is False


def test_spec_defaults_and_ranges():
    """docs/ports.md: c = 1e4 N.m/rad, d = 0, unstretched at phi_rel0 = 0; c, d >= 0."""
    assert sd.SPEC.defaults() == {"c": 1e4, "d": 0.0, "phi_rel0": 0.0}
    lower_bound(sd.SPEC, "c", False, "N.m/rad")
    lower_bound(sd.SPEC, "d", False, "N.m.s/rad")
    sd.SPEC.build(phi_rel0=-0.5)
