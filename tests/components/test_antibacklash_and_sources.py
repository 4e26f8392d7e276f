"""Anti-backlash spring (seed 000, 3.3), torque/speed sources and the load."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.units import NMM
from systems.engines.master import Master


def test_antibacklash_spring_preload_and_slope(load):
    ktor, Tpre, c23, rb = 5e5 * NMM, 2e3 * NMM, 0.01, 0.04  # seed 000 sweep values in N.mm -> N.m
    s = load("AntibacklashSpring", ktor=ktor, Tpre=Tpre, c23=c23, rb=rb)
    s.set(phi_a=0.3, phi_b=0.3, w_a=0.0, w_b=0.0)
    assert s.get("tau") == pytest.approx(Tpre, rel=1e-12)  # preload at zero relative angle
    assert s.get("tau_a") == pytest.approx(Tpre) and s.get("tau_b") == pytest.approx(-Tpre)
    for dphi in (-2e-3, 1e-3, 4e-3):
        s.set(phi_b=0.3 + dphi, w_b=0.5)
        assert s.get("tau") == pytest.approx(ktor * (Tpre / ktor + dphi) + c23 * 0.5, rel=1e-12)
        assert s.get("x_tor") == pytest.approx(-rb * dphi, rel=1e-12)
    # the spring relaxes at theta3 - theta2 = -Tpre/ktor, the preload angle
    s.set(phi_b=0.3 - Tpre / ktor, w_b=0.0)
    assert s.get("tau") == pytest.approx(0.0, abs=1e-12)


def test_torque_source_default_is_seed_004_engine(load):
    src = load("TorqueSource")
    t, h = 0.0, 1e-3
    for i in range(100):
        assert src.get("tau") == pytest.approx(2 + 0.5 * math.sin(2 * math.pi * 25 * t), abs=1e-12)
        src.do_step(t, h)
        t = (i + 1) * h


@pytest.mark.slow
def test_speed_source_imposes_motion_and_reports_torque(load):
    """A speed ramp drives an inertia through a stiff spring: the torque the source reports
    equals J times the imposed acceleration once the transient has decayed."""
    J, w0, ramp = 0.02, 10.0, 50.0
    src = load("SpeedSource", "src", w0=w0, dwdt=ramp)
    sp = load("SpringDamper", "shaft", c=2e4, d=20.0)
    j = load("Inertia", "J", J=J, w_start=w0)
    m = Master({"src": src, "shaft": sp, "J": j},
               ["src.phi -> shaft.phi_a", "src.w -> shaft.w_a", "J.phi -> shaft.phi_b", "J.w -> shaft.w_b",
                "shaft.tau_a -> src.tau_a", "shaft.tau_b -> J.tau_a"])
    t, h = 0.0, 1e-5
    for i in range(50_000):
        m.step(t, h)
        t = (i + 1) * h
    phi, w = src.get("phi", "w")
    assert w == pytest.approx(w0 + ramp * t, rel=1e-12)
    assert phi == pytest.approx(w0 * t + 0.5 * ramp * t * t, rel=1e-12)
    m.propagate(t)
    assert src.get("tau") == pytest.approx(J * ramp, rel=2e-3)
    assert j.get("w") == pytest.approx(w0 + ramp * t, rel=1e-4)


def test_load_torque_and_power(load):
    ld = load("Load", T_load=3.0, d_load=0.2)
    for w in np.linspace(-5, 50, 12):
        ld.set(w=w)
        assert ld.get("tau") == pytest.approx(-(3.0 + 0.2 * w))
        assert ld.get("P") == pytest.approx((3.0 + 0.2 * w) * w)


def test_load_energy_is_its_power_held_over_each_step(load):
    """E_diss = sum_n P_n h_n with P_n = (T_load + d_load w_n) w_n at each step's start
    (docs/components.md, Sources), over unequal steps and a speed that changes sign."""
    T, d = 3.0, 0.2
    ld = load("Load", T_load=T, d_load=d)
    t, E = 0.0, 0.0
    for w, h in zip((4.0, -2.0, 10.0, 0.5, -7.0), (1e-3, 3e-3, 5e-4, 2e-3, 1e-3)):
        ld.set(w=w)
        ld.do_step(t, h)
        t += h
        E += (T + d * w) * w * h
        assert ld.get("E_diss") == pytest.approx(E, rel=1e-12, abs=1e-15)
