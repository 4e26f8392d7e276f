"""AntibacklashSpring (seed 000 section 3.3) against hand values:
T23 = ktor (Tpre/ktor + theta3 - theta2) + c23 (w3 - w2), flange a = g2, b = g3, x_tor = rb (theta2 - theta3)."""
from __future__ import annotations

import pytest

from components import antibacklash as ab
from tests.support.param_checks import lower_bound


def test_preloaded_spring_by_hand():
    """ktor = 400, Tpre = 6, c23 = 2, rb = 0.04; theta2 = 0.1, theta3 = 0.095, w2 = 3, w3 = 2.5:
    T23 = 400 (6/400 - 0.005) + 2 (-0.5) = 6 - 2 - 1 = 3; x_tor = 0.04 * 0.005 = 2e-4 m."""
    P = ab.prepare({"ktor": 400.0, "Tpre": 6.0, "c23": 2.0, "rb": 0.04})
    y, z = ab.evaluate(P, ab.SPEC.kernel.initial(P), 0.0, (0.1, 3.0, 0.095, 2.5))
    assert y == pytest.approx((3.0, -3.0, 3.0, -0.005, -0.5, 2e-4), rel=1e-12) and z == ()
    # at theta3 = theta2 and rest the spring torque is the preload (docs/components.md)
    y, _ = ab.evaluate(P, (), 0.0, (0.7, 0.0, 0.7, 0.0))
    assert y[2] == pytest.approx(6.0, rel=1e-14) and y[5] == 0.0
    assert ab.SPEC.kernel.has_memory(P) is False


def test_spec_defaults_and_ranges():
    """docs/ports.md: ktor = 1e3 N.m/rad (> 0), Tpre = 1 N.m, c23 = 0, rb = 0.05 m (> 0)."""
    assert ab.SPEC.defaults() == {"ktor": 1e3, "Tpre": 1.0, "c23": 0.0, "rb": 0.05}
    lower_bound(ab.SPEC, "ktor", True, "N.m/rad")
    lower_bound(ab.SPEC, "Tpre", False, "N.m")
    lower_bound(ab.SPEC, "c23", False, "N.m.s/rad")
    lower_bound(ab.SPEC, "rb", True, "m")
