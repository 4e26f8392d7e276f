"""Inertia kinematics against closed-form solutions, through the FMUs stepped by fmpy."""
from __future__ import annotations

import math

import pytest

from systems.engines.master import Master


def test_constant_torque_is_exact_with_fixed_and_variable_steps(load):
    J, w0, phi0, tau = 0.25, 3.0, 0.5, 1.7
    f = load("Inertia", J=J, w_start=w0, phi_start=phi0)
    f.set(tau_a=1.0, tau_c=0.7)  # two inputs add up to tau
    a = tau / J
    t = 0.0
    steps = [1e-3] * 50 + [3e-3, 7e-4, 2e-3] * 30
    for h in steps:
        f.do_step(t, h)
        t += h
        phi, w, acc = f.get("phi", "w", "a")
        assert phi == pytest.approx(phi0 + w0 * t + 0.5 * a * t * t, rel=1e-12, abs=1e-12)
        assert w == pytest.approx(w0 + a * t, rel=1e-12)
        assert acc == pytest.approx(a, rel=1e-14)


def _harmonic_error(load, h, t_end=0.2):
    """Inertia driven by A sin(W t) from a TorqueSource FMU; max error of phi against
    phi(t) = A/(J W) (t - sin(W t)/W)."""
    J, A, f_hz = 0.01, 0.8, 20.0
    W = 2 * math.pi * f_hz
    src = load("TorqueSource", "src", tau0=0.0, A1=A, f1=f_hz)
    inertia = load("Inertia", "J", J=J)
    m = Master({"src": src, "J": inertia}, ["src.tau -> J.tau_a"])
    t, err = 0.0, 0.0
    n = int(round(t_end / h))
    for i in range(n):
        m.step(t, h)
        t = (i + 1) * h
        exact = A / (J * W) * (t - math.sin(W * t) / W)
        err = max(err, abs(inertia.get("phi") - exact))
    return err


def test_harmonic_torque_converges_at_second_order(load):
    e1 = _harmonic_error(load, 1e-3)
    e2 = _harmonic_error(load, 5e-4)
    order = math.log2(e1 / e2)
    assert 1.8 < order < 2.2, (e1, e2, order)
