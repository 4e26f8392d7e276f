"""The block declarations: laws chosen by name with the codes kept, rules between parameters
checked where the ranges are, and values that are not numbers refused."""
from __future__ import annotations

import pytest

from components.catalog import SPECS
from components.ports import CrossCheckError, ParameterError


@pytest.mark.parametrize("param, name, code", [("k_model", "cai", 2), ("k_model", "table", 4),
                                               ("contact", "hunt_crossley", 1), ("contact", "johnson", 2),
                                               ("mu_model", "dowson", 2), ("k_back", "mirror", 1),
                                               ("internal", "internal", 1)])
def test_laws_by_name_and_by_code(param, name, code):
    spec = SPECS["GearMesh"]
    extra = {"internal": {"z_b": 84}, "k_model": {"k_table": "1e8, 2e8"}}.get(param, {})
    assert spec.checked({param: name, **extra})[param] == code
    assert spec.checked({param: code, **extra})[param] == code


def test_an_unknown_law_names_the_choices():
    with pytest.raises(ParameterError) as e:
        SPECS["GearMesh"].checked({"contact": "hertz"})
    assert "GearMesh" in str(e.value) and "contact" in str(e.value) and "'johnson' (2)" in str(e.value)


def test_clutch_rule_names_both_parameters():
    with pytest.raises(CrossCheckError) as e:
        SPECS["Clutch"].checked({"H1": 2.0})
    msg = str(e.value)
    assert "\n" not in msg
    assert msg.startswith("Clutch: parameter H2 = 1.0") and "H1 = 2.0" in msg and "H2 >= H1" in msg


@pytest.mark.parametrize("params, name", [
    ({"internal": 1, "z_a": 40, "z_b": 20}, "z_b"),
    ({"zeta": 0.1}, "J_a"),
    ({"k_model": "rectangular", "eps_alpha": 2.2}, "eps_alpha"),
    ({"k_model": "cai", "eps": 2.5, "eps_alpha": 2.7}, "eps_alpha"),
    ({"k_model": "fourier", "k": 1e8, "kc1": 2e8}, "kc1"),
    ({"k_model": "table", "k_table": "1e8, -1"}, "k_table"),
    ({"k_back": 1, "ra_a": 0.02}, "ra_a"),  # z_a = 20, m = 3 mm: base radius 28.2 mm
    ({"mu_model": 1, "internal": 1, "z_b": 84}, "mu_model"),
])
def test_mesh_rules(params, name):
    with pytest.raises(CrossCheckError) as e:
        SPECS["GearMesh"].checked(params)
    assert e.value.name == name and f"parameter {name} =" in str(e.value)


@pytest.mark.parametrize("value", [True, "abc", None, [1.0]])
def test_values_that_are_not_numbers_are_refused(value):
    with pytest.raises(ParameterError):
        SPECS["Inertia"].checked({"J": value})


def test_a_law_by_name_reaches_the_fmu(load, fmu_dir):
    """A system file may say k_model = "cai": the host hands the FMU its Integer code."""
    from systems.engines.cosim import run_cosim
    from systems.topologies import driveline

    named = driveline.build(stop=0.002)
    named.blocks["mesh"].params.update(k_model="cai", contact="hunt_crossley")
    by_code = driveline.build(stop=0.002)
    a, b = run_cosim(named, fmu_dir), run_cosim(by_code, fmu_dir)
    for name in a.names:
        assert (a[name] == b[name]).all(), name


def test_a_set_checked_again_is_answered_as_the_first_time():
    """checked() answers a set it has seen from a cache: the answer is a copy (a caller's edit does
    not reach the next one), a value keeps its sign and type (-0.0 is equal to 0.0 and hashes
    alike), and a set that fails fails every time, the cache notwithstanding."""
    spec = SPECS["Inertia"]
    first = spec.checked({"phi_start": 0.0})
    first["phi_start"] = 99.0
    assert spec.checked({"phi_start": 0.0})["phi_start"] == 0.0
    neg = spec.checked({"phi_start": -0.0})["phi_start"]
    assert neg == 0.0 and str(neg) == "-0.0"
    for _ in range(2):
        with pytest.raises(CrossCheckError):
            SPECS["Clutch"].checked({"H1": 2.0})
    fourier = {"k_model": "fourier", "k": 1e8, "kc1": 2e8}  # k(s) < 0 over part of the period
    for _ in range(2):
        with pytest.raises(CrossCheckError) as e:
            SPECS["GearMesh"].checked(fourier)
        assert "kc1" in str(e.value)


def test_a_long_table_is_checked_every_time_and_not_kept():
    """A measured table (megabytes of text) is not kept as a cache key: checked() still answers
    it, and the cache holds no entry for it."""
    from components import ports

    table = "; ".join(f"{k * 1e-4!r} {1.0 + 0.1 * k!r}" for k in range(2000))
    before = len(ports._CHECKED)
    got = SPECS["TorqueSource"].checked({"mode": "table", "table": table})
    assert got["table"] == table and len(ports._CHECKED) == before
