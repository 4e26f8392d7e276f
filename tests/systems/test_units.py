"""Quantities with units at the edges: pint parses what a user types, converts it to the
parameter's SI unit, and refuses a wrong dimension by the parameter's name.  The expected
numbers are the conversions written by hand (pi / 180, 2 pi / 60, 1e-3)."""
from __future__ import annotations

import math

import pytest

from systems.commands.guard import BadInput
from systems.commands.run import main, make_system
from systems.units import UnitError, display, to_unit


@pytest.mark.parametrize("text, unit, expected", [
    ("0.1 N*m/deg", "N.m/rad", 0.1 * 180 / math.pi),
    ("3000 rpm", "rad/s", 3000 * 2 * math.pi / 60),
    ("3000 rpm", "rpm", 3000.0),
    ("50 rps", "rpm", 3000.0),
    ("0.3 mm", "m", 0.3e-3),
    ("80 um", "m", 80e-6),
    ("1e5 N*mm/rad", "N.m/rad", 100.0),
    ("4 deg", "rad", 4 * math.pi / 180),
    ("0.5 N*m*s/rad", "N.m.s/rad", 0.5),
    ("10 g*cm**2", "kg.m2", 1e-6),
    ("1000 rpm/s", "rad/s2", 1000 * 2 * math.pi / 60),
])
def test_quantities_convert_to_the_parameters_unit(text, unit, expected):
    assert to_unit(text, unit) == pytest.approx(expected, rel=1e-15)


def test_the_papers_values_give_the_defaults_to_the_bit():
    from components.units import DEG, NMM
    from systems.topologies import antibacklash, driveline

    assert to_unit("0.1 N*m/deg", "N.m/rad") == driveline.DEFAULTS["k1"][0]
    assert to_unit("4 deg", "rad") == driveline.DEFAULTS["theta12"][0] == 4 * DEG
    assert to_unit("1e5 N*mm/rad", "N.m/rad") == antibacklash.DEFAULTS["ktor"][0] == 1e5 * NMM


@pytest.mark.parametrize("text, unit", [("0.1 N*m", "N.m/rad"), ("25 Hz", "rad/s"), ("3 kg", "m"),
                                        ("1 deg", "m"), ("2 N*m", "N/m")])
def test_a_wrong_dimension_is_an_error_naming_the_parameter(text, unit):
    with pytest.raises(UnitError, match=r"k1 = .*wrong dimension .* in " + unit.replace(".", r"\.")):
        to_unit(text, unit, "k1")


def test_an_unknown_unit_is_an_error_naming_the_parameter():
    with pytest.raises(UnitError, match="backlash = '3 furlongz'"):
        to_unit("3 furlongz", "m", "backlash")


def test_set_takes_units_for_topology_and_block_parameters():
    s = make_system("driveline", ["k1=0.2 N*m/deg", "backlash=80 um", "clutch.H1=150 N*mm", "mesh.alpha=25 deg",
                                  "gear=4"])
    assert s.blocks["clutch"].params["k1"] == pytest.approx(0.2 * 180 / math.pi, rel=1e-15)
    assert s.blocks["mesh"].params["b"] == pytest.approx(80e-6, rel=1e-15)
    assert s.blocks["clutch"].params["H1"] == pytest.approx(0.15, rel=1e-15)
    assert s.blocks["mesh"].params["alpha"] == pytest.approx(25 * math.pi / 180, rel=1e-15)
    s = make_system("driveline", ["engine.mode=orders", "engine.speed=3000 rpm"])  # the engine-order model's speed
    assert s.blocks["engine"].params["speed"] == pytest.approx(3000 * 2 * math.pi / 60, rel=1e-15)
    s = make_system("powersplit", ["speed_rpm=50 rps"])
    assert s.blocks["inH"].params["w0"] == pytest.approx(3000 * 2 * math.pi / 60, rel=1e-15)
    with pytest.raises(BadInput, match=r"--set clutch.k1 = '0.1 N\*m': wrong dimension"):
        make_system("driveline", ["clutch.k1=0.1 N*m"])


def test_list_shows_the_papers_units_beside_si(capsys):
    assert main(["driveline", "--list"]) == 0
    line = next(ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("k1 "))
    assert "N.m/rad" in line and "0.1 N*m/deg" in line
    assert display(100.0, "N.m/rad", "N*mm/rad") == "100000 N*mm/rad"
