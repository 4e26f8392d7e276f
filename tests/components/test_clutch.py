"""Clutch (seed 004 eq. 1-3): stiffness stages and a hysteresis loop whose area is the energy dissipated."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.units import DEG

K1, K2, TH12, H1, H2, KH = 0.1 / DEG, 10 / DEG, 4 * DEG, 0.1, 1.0, 1e4


def _cycle(clutch, amplitude, n=20000):
    """Drive dtheta = A sin(2 pi t) for 1.25 periods; return dtheta, torque, E_diss over the last full period."""
    h = 1.0 / n
    th, T, E, stage = [], [], [], []
    t = 0.0
    for i in range(int(1.25 * n) + 1):
        t = i * h
        d = amplitude * math.sin(2 * math.pi * t)
        dd = amplitude * 2 * math.pi * math.cos(2 * math.pi * t)
        clutch.set(phi_a=d, w_a=dd, phi_b=0.0, w_b=0.0)
        tau, tau_a, tau_b, phi_rel, e, st = clutch.get("tau", "tau_a", "tau_b", "phi_rel", "E_diss", "stage")
        assert tau_a == tau and tau_b == -tau  # the two-flange convention: +tau on flange a's inertia
        # in seed 004's terms: Delta-theta = -phi_rel and T_c = -tau
        th.append(-phi_rel), T.append(-tau), E.append(e), stage.append(st)
        clutch.do_step(t, h)
    q = n // 4  # start the closed loop at the first maximum
    return np.array(th[q:]), np.array(T[q:]), E[-1] - E[q], np.array(stage[q:])


def _loop_area(th, T):
    return np.trapezoid(T, th)  # the path A -> -A -> A encloses the loop; work done on the clutch


def test_elastic_stages_without_hysteresis(load):
    c = load("Clutch", k1=K1, k2=K2, theta12=TH12, H1=0.0, H2=0.0)
    for d in np.linspace(-8 * DEG, 8 * DEG, 33):
        c.set(phi_a=d, phi_b=0.0)
        expected = K1 * d if abs(d) <= TH12 else math.copysign(K1 * TH12 + K2 * (abs(d) - TH12), d)
        assert -c.get("tau") == pytest.approx(expected, rel=1e-12, abs=1e-12)  # T_c = -tau
        assert c.get("stage") == (0 if abs(d) <= TH12 else (1 if d > 0 else -1))


def test_idle_stage_loop_area_equals_dissipated_energy(load):
    A = 2 * DEG
    c = load("Clutch", k1=K1, k2=K2, theta12=TH12, H1=H1, H2=H2, k_h=KH)
    th, T, E, stage = _cycle(c, A)
    assert set(stage) == {0}
    area = _loop_area(th, T)
    exact = 2 * A * H1 - H1**2 / KH  # Jenkins element; eq. (2) taken literally gives 2 A H1
    assert area == pytest.approx(exact, rel=1e-4)
    assert E == pytest.approx(exact, rel=1e-9)  # the block integrates the element exactly
    assert area == pytest.approx(2 * A * H1, rel=H1 / (2 * KH * A) * 1.01)


def test_two_stage_loop_area_equals_dissipated_energy(load):
    A, KH = 6 * DEG, 1e3  # a softer k_h spreads each ramp over ~30 samples, so the trapezoid area is exact enough
    c = load("Clutch", k1=K1, k2=K2, theta12=TH12, H1=H1, H2=H2, k_h=KH)
    th, T, E, stage = _cycle(c, A)
    assert set(stage) == {-1, 0, 1}
    area = _loop_area(th, T)
    # eq. (2): loop height H2 beyond theta12, H1 inside; each reversal of k_h costs dH^2/(2 k_h),
    # each entry into drive/coast (H climbing from H1/2 to H2 - H1/2) (H2 - H1)^2/(2 k_h)
    ideal = 2 * H2 * (A - TH12) + 2 * H1 * TH12
    exact = ideal - H2**2 / KH - (H2 - H1) ** 2 / KH
    assert area == pytest.approx(exact, rel=1e-4)
    assert E == pytest.approx(exact, rel=1e-9)


def test_viscous_damping_dissipation(load):
    d, A = 0.05, 2 * DEG
    c = load("Clutch", k1=K1, k2=K2, theta12=TH12, H1=0.0, H2=0.0, d=d)
    th, T, E, stage = _cycle(c, A)
    exact = math.pi * d * (2 * math.pi) * A**2  # pi d Omega A^2 per cycle at Omega = 2 pi rad/s
    assert _loop_area(th, T) == pytest.approx(exact, rel=1e-3)
    assert E == pytest.approx(exact, rel=1e-3)


def test_hysteresis_does_not_chatter_at_speed_reversal(load):
    """A tiny oscillation around a reversal point: the hysteresis torque moves continuously
    inside its bounds (a literal sign(speed) would jump by H1 at every sign change)."""
    c = load("Clutch", k1=K1, k2=K2, theta12=TH12, H1=H1, H2=H2, k_h=KH)
    Hs, ds = [], []
    for i in range(2000):
        d = 1e-6 * math.sin(2 * math.pi * i / 50)  # well inside the pre-slip range H1/k_h = 1e-5 rad
        c.set(phi_a=d, w_a=0.0)
        Hs.append(c.get("H"))
        ds.append(d)
        c.do_step(i * 1e-4, 1e-4)
    Hs = np.array(Hs)
    assert np.max(np.abs(np.diff(Hs))) < 2 * KH * 1e-6 * 2 * math.pi / 50 + 1e-12
    # and it is there: the pre-slip spring H = k_h dtheta (H = 0 without hysteresis fails this)
    np.testing.assert_allclose(Hs, KH * np.array(ds), rtol=0, atol=1e-13)
