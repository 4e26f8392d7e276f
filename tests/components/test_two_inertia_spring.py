"""Inertia - spring - inertia through FMUs stepped by fmpy: natural frequency and energy."""
from __future__ import annotations

import math

import numpy as np
import pytest

from systems.engines.master import Master

J1, J2, C = 2e-3, 5e-3, 4e4
OMEGA = math.sqrt(C * (1 / J1 + 1 / J2))  # rad/s, free-free torsional mode
WIRING = ["J1.phi -> spring.phi_a", "J1.w -> spring.w_a", "J2.phi -> spring.phi_b", "J2.w -> spring.w_b",
          "spring.tau_a -> J1.tau_a", "spring.tau_b -> J2.tau_a"]


def _pair(load, phi2_start=1e-3):
    j1 = load("Inertia", "J1", J=J1)
    j2 = load("Inertia", "J2", J=J2, phi_start=phi2_start)
    sp = load("SpringDamper", "spring", c=C, d=0.0)
    return Master({"J1": j1, "J2": j2, "spring": sp}, WIRING), j1, j2, sp


def _energy(j1, j2):
    phi1, w1 = j1.get("phi", "w")
    phi2, w2 = j2.get("phi", "w")
    return 0.5 * J1 * w1 * w1 + 0.5 * J2 * w2 * w2 + 0.5 * C * (phi2 - phi1) ** 2


def test_free_vibration_frequency(load):
    h = 0.05 / OMEGA
    m, j1, j2, sp = _pair(load)
    t, rel, times = 0.0, [], []
    n = int(12 * 2 * math.pi / OMEGA / h)
    for i in range(n):
        m.step(t, h)
        t = (i + 1) * h
        rel.append(j2.get("phi") - j1.get("phi"))
        times.append(t)
    rel, times = np.array(rel), np.array(times)
    # upward zero crossings, linearly interpolated
    idx = np.where((rel[:-1] < 0) & (rel[1:] >= 0))[0]
    tc = times[idx] - rel[idx] * (times[idx + 1] - times[idx]) / (rel[idx + 1] - rel[idx])
    f_measured = (len(tc) - 1) / (tc[-1] - tc[0])
    f_exact = OMEGA / (2 * math.pi)
    assert len(tc) >= 10
    assert f_measured == pytest.approx(f_exact, rel=5e-3)


@pytest.mark.slow
@pytest.mark.parametrize("omega_h", [0.05, 0.2, 0.5])
def test_undamped_energy_does_not_drift(load, omega_h):
    h = omega_h / OMEGA
    m, j1, j2, sp = _pair(load)
    n, window = 40_000, 1000  # 40 000 steps: 300 to 3000 periods, a drift of 2.5e-7 per step shows
    first, last = [], []
    t = 0.0
    for i in range(n):
        m.step(t, h)
        t = (i + 1) * h
        if i < window:
            first.append(_energy(j1, j2))
        elif i >= n - window:
            last.append(_energy(j1, j2))
    e_first, e_last = np.mean(first), np.mean(last)
    e0 = 0.5 * C * 1e-3**2
    assert e_first == pytest.approx(e0, rel=0.2 * omega_h)  # bounded oscillation around the initial energy
    assert e_last == pytest.approx(e_first, rel=0.01), (e_first, e_last)
