"""ForeignSpring: a hand-written C FMU of the spring-damper, built and checked like another tool's export."""
from __future__ import annotations

import pytest
from fmpy.validation import validate_fmu

from systems.engines.fmu import Fmu, FmuError


def expected(c, d, offset, phi_a, w_a, phi_b, w_b):
    return c * (phi_b - phi_a - offset) + d * (w_b - w_a)


def test_validate_fmu_reports_nothing(foreign_fmu):
    assert foreign_fmu.name == "ForeignSpring.fmu" and foreign_fmu.is_file()
    assert validate_fmu(str(foreign_fmu)) == []


@pytest.mark.parametrize("c, d, offset", [(1.0e4, 0.0, 0.0), (250.0, 3.5, 0.02), (0.0, 12.0, -0.1)])
def test_torques_follow_the_spring_damper_law(foreign_fmu, c, d, offset):
    inputs = [
        (0.0, 0.0, 0.0, 0.0),
        (0.1, -2.0, 0.35, 4.0),
        (-1.2, 10.0, -1.0, 7.5),
        (3.0, 0.5, 2.9, 0.5),
    ]
    f = Fmu(foreign_fmu, "x")
    try:
        f.initialize(stiffness=c, damping=d, angleOffset=offset)
        for phi_a, w_a, phi_b, w_b in inputs:
            f.set(angleA=phi_a, speedA=w_a, angleB=phi_b, speedB=w_b)
            tau = expected(c, d, offset, phi_a, w_a, phi_b, w_b)
            ta, tb, ts = f.get("torqueA", "torqueB", "springTorque")  # direct feedthrough, no doStep
            assert ta == pytest.approx(tau, rel=1e-12, abs=1e-12)
            assert tb == pytest.approx(-tau, rel=1e-12, abs=1e-12)
            assert ts == pytest.approx(tau, rel=1e-12, abs=1e-12)
            f.do_step(0.0, 1e-3)
            assert f.get("springTorque") == pytest.approx(tau, rel=1e-12, abs=1e-12)
    finally:
        f.free()


def test_default_parameters_are_the_declared_start_values(foreign_fmu):
    f = Fmu(foreign_fmu, "x")
    try:
        f.initialize()
        assert f.get("stiffness", "damping", "angleOffset") == [1.0e4, 0.0, 0.0]
        f.set(angleA=0.0, angleB=0.01, speedA=1.0, speedB=2.0)
        assert f.get("torqueA") == pytest.approx(100.0)
    finally:
        f.free()


def test_negative_stiffness_is_rejected_with_a_message(foreign_fmu):
    f = Fmu(foreign_fmu, "x")
    try:
        with pytest.raises(FmuError) as info:
            f.initialize(stiffness=-5.0, damping=1.0)
        err = info.value
        assert err.status == "error"
        assert err.function == "exitInitializationMode"
        assert err.messages and any("stiffness" in m for _, m in err.messages)
        assert "stiffness" in str(err)
    finally:
        f.free()


def test_unknown_value_reference_is_an_error_with_a_message(foreign_fmu):
    f = Fmu(foreign_fmu, "x")
    try:
        f.initialize()
        with pytest.raises(FmuError) as info:
            f.get_reals([999])
        assert info.value.status == "error"
        assert any("999" in m for _, m in info.value.messages)
    finally:
        f.free()
