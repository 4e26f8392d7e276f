"""Impacts on the back flank (x < -b/2): two free gears close the gap backwards, through the FMUs
in the compiled FMU master, against the contact ODE integrated by scipy in this file.  Checks the
penetration-rate damping (p = -x - b/2, p_dot = -x_dot) of each law, the Johnson approach-speed
memory and the grazing floor v_floor, where the drive-flank drop tests cannot reach."""
from __future__ import annotations

import math

import numpy as np
import pytest

from systems.engines.fmu_master import run_fmu_compiled
from systems.model import System

from tests.support.drop import restitution as scipy_restitution  # tests/: the scipy drop

RB_A, RB_B, J_A, J_B, K, B = 0.03, 0.06, 1e-3, 4e-3, 2e8, 1e-4
M_E = 1.0 / (RB_A**2 / J_A + RB_B**2 / J_B)  # 0.556 kg on the line of action
T_CONTACT = math.pi * math.sqrt(M_E / K)  # 1.66e-4 s: half period of the linear contact


def back_drop(fmu_dir, v, mesh_params, steps_per_contact=400, start_gap=2e-9):
    """The pinion turns backwards at v / rb_a, start_gap short of the back flank; returns the
    recorded results (every step) and the system."""
    h = T_CONTACT / steps_per_contact
    phi_a = (-B / 2 + start_gap) / RB_A
    s = System("back_drop", {
        "p": {"type": "Inertia", "params": {"J": J_A, "w_start": -v / RB_A, "phi_start": phi_a}},
        "g": {"type": "Inertia", "params": {"J": J_B}},
        "mesh": {"type": "GearMesh", "params": {"rb_a": RB_A, "rb_b": RB_B, "b": B, "k": K, **mesh_params}}},
        ["p.phi -> mesh.phi_a", "p.w -> mesh.w_a", "g.phi -> mesh.phi_b", "g.w -> mesh.w_b",
         "mesh.tau_a -> p.tau_a", "mesh.tau_b -> g.tau_a"],
        record=["mesh.x", "mesh.x_dot", "mesh.side", "mesh.F", "mesh.v_minus", "mesh.E_diss", "p.w", "g.w"],
        step=h, stop=start_gap / v + 1.6 * T_CONTACT, output_interval=h)
    return run_fmu_compiled(s, fmu_dir), s


def restitution(r):
    side = r["mesh.side"]
    touched = np.flatnonzero(side != 0)
    assert touched.size and np.all(side[touched] == -1), "a back-flank contact only"
    assert touched[-1] < len(side) - 5, "the teeth part again"
    v_out = RB_A * r["p.w"][-1] - RB_B * r["g.w"][-1]  # free flight after the contact: constant
    return v_out, touched


CHI = 0.75 * (1 - 0.6**2)  # seed 001's Lankarani-Nikravesh factor for ce = 0.6, by hand
LAWS = {
    # p_dot is the penetration rate -x_dot on the back flank; the signed x_dot of seed 004's
    # eq. (4) would push the flanks together while they close and return more than came in
    "viscous": ({"contact": 0, "c": 2000.0}, lambda v: lambda p, pd: K * p + 2000.0 * pd),
    "hunt_crossley": ({"contact": 1, "gamma": 1.0}, lambda v: lambda p, pd: K * p * (1 + 1.5 * 1.0 * pd)),
    # the approach speed v_minus held from the start of the contact, not the current rate
    "johnson": ({"contact": 2, "ce": 0.6, "ce_form": 0}, lambda v: lambda p, pd: K * p * (1 + CHI * pd / v)),
}


@pytest.mark.parametrize("law", list(LAWS))
def test_back_flank_restitution_against_scipy(fmu_dir, law):
    v = 0.1
    params, force = LAWS[law]
    r, s = back_drop(fmu_dir, v, params)
    v_out, touched = restitution(r)
    e_ref = scipy_restitution(M_E, K, v, force(v))
    assert 0.3 < e_ref < 0.95  # a real loss
    assert v_out / v == pytest.approx(e_ref, abs=2e-3)
    assert np.all(r["mesh.F"][touched] <= 0.0)  # the back flank only pushes, as the drive flank does
    lost = 0.5 * M_E * (v * v - v_out * v_out)  # what the relative motion lost is what the mesh reports
    assert r["mesh.E_diss"][-1] == pytest.approx(lost, rel=5e-3)
    if law == "johnson":
        # the memory: one approach speed for the whole contact, although x_dot runs from -v to +e v
        vm = r["mesh.v_minus"][touched]
        assert vm == pytest.approx(np.full_like(vm, v), rel=5e-3)
        assert r["mesh.x_dot"][touched].max() > 0.5 * e_ref * v


def test_johnson_grazing_contact_uses_the_floor(fmu_dir):
    """Closing at 0.2 mm/s, below v_floor = 1 mm/s: the law divides by v_floor, so the contact is
    five times less damped than a fast one (restitution from scipy with v_minus = v_floor, far
    above ce); without the floor it would divide by 0.2 mm/s and return the fast impact's 0.74."""
    v, v_floor = 2e-4, 1e-3
    r, s = back_drop(fmu_dir, v, {"contact": 2, "ce": 0.6, "ce_form": 0, "v_floor": v_floor})
    v_out, touched = restitution(r)
    e_floor = scipy_restitution(M_E, K, v, lambda p, pd: K * p * (1 + CHI * pd / v_floor))
    e_no_floor = scipy_restitution(M_E, K, v, lambda p, pd: K * p * (1 + CHI * pd / v))
    assert e_floor - e_no_floor > 0.1
    assert v_out / v == pytest.approx(e_floor, abs=2e-3)
    assert np.all(r["mesh.v_minus"][touched] == v_floor)
