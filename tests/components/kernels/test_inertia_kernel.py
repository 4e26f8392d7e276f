"""The Inertia's kernel (J a = sum of the six torques; leapfrog with held torques, docs/components.md)
against closed forms: constant torque is integrated exactly for any sequence of steps, and a lone
oscillator phi'' = -omega^2 phi converges to cos(omega t) at second order with a bounded energy.
Kernel functions called directly (no FMU)."""
from __future__ import annotations

import math

import pytest

from components import inertia as inr
from tests.support.param_checks import lower_bound

approx = lambda x: pytest.approx(x, rel=1e-12, abs=1e-14)  # noqa: E731


def run(J, phi0, w0, steps, torque):
    """Drive the kernel as a co-simulation master does: outputs at t, torque from them, commit."""
    P = inr.prepare({"J": J, "phi_start": phi0, "w_start": w0})
    S = inr.start(P, inr.initial(P), 0.0, (0.0,) * 6)
    t, out = 0.0, []
    for h in steps:
        y, z = inr.evaluate(P, S, t, (0.0,) * 6)
        u = torque(y[0], y[1], t)
        y, z = inr.evaluate(P, S, t, u)
        out.append((t, y))
        S = inr.update(P, S, t, h, u, y, z)
        t += h
    y, _ = inr.evaluate(P, S, t, (0.0,) * 6)
    y, _ = inr.evaluate(P, S, t, torque(y[0], y[1], t))
    out.append((t, y))
    return out


def test_acceleration_adds_the_six_torques():
    """(1 + 2 + 4 + 8 + 16 + 32) / 2 = 31.5: each input counted once, with its sign."""
    assert inr.acceleration(2.0, (1.0, 2.0, 4.0, 8.0, 16.0, 32.0)) == 31.5
    assert inr.acceleration(0.5, (0.0, 0.0, 0.0, 0.0, 0.0, -3.0)) == -6.0


def test_first_evaluation_is_the_start_state():
    P = inr.prepare({"J": 2.0, "phi_start": 0.3, "w_start": -1.5})
    y, z = inr.evaluate(P, inr.initial(P), 0.0, (1.0, 0.0, 0.0, 0.0, 0.0, 3.0))
    assert y == (0.3, -1.5, 2.0) and z == ()


def test_constant_torque_is_exact_for_uneven_steps():
    """a = (3 - 1 + 0.5 + 0.25 - 2 + 1) / 1.75 = 1 rad/s2: phi = 0.3 - 1.5 t + t^2/2, w = -1.5 + t at every
    communication point, whatever the steps (docs: exact for a lone inertia under constant torque)."""
    tau = (3.0, -1.0, 0.5, 0.25, -2.0, 1.0)
    steps = [0.01, 0.03, 0.02, 0.05, 0.005, 0.04, 0.01]
    for t, (phi, w, a) in run(1.75, 0.3, -1.5, steps, lambda phi, w, t: tau):
        assert phi == pytest.approx(0.3 - 1.5 * t + 0.5 * t * t, rel=1e-13, abs=1e-14)
        assert w == pytest.approx(-1.5 + t, rel=1e-13, abs=1e-14)
        assert a == pytest.approx(1.0, rel=1e-13)


def test_oscillator_second_order_and_bounded_energy():
    """J = 0.5, tau = -k phi with k = 50: omega = 10 rad/s, phi = 0.2 cos(10 t).  Leapfrog: the error at
    t = 1 s falls 4x per halving of h, and the energy J w^2/2 + k phi^2/2 stays within (omega h)^2
    (relative) of its start, a bound that falls 4x per halving too: no drift (symplectic)."""
    J, k, A = 0.5, 50.0, 0.2
    errors, devs = [], []
    for n in (200, 400):
        h = 1.0 / n
        out = run(J, A, 0.0, [h] * n, lambda phi, w, t: (-k * phi, 0.0, 0.0, 0.0, 0.0, 0.0))
        t, (phi, w, a) = out[-1]
        errors.append((abs(phi - A * math.cos(10 * t)), abs(w + 10 * A * math.sin(10 * t))))
        E0 = 0.5 * k * A * A
        dev = max(abs(0.5 * J * y[1] ** 2 + 0.5 * k * y[0] ** 2 - E0) / E0 for _, y in out)
        assert dev < (10 * h) ** 2
        devs.append(dev)
        assert a == pytest.approx(-k * phi / J, rel=1e-12)
    for e_coarse, e_fine in (*zip(*errors), devs):
        assert 3.6 < e_coarse / e_fine < 4.4


def test_memory_as_documented():
    """The memory is the kernel's interface (components/kernel.py: FMU state, the compiled engine), laid
    out as initial() documents it: phi, w_{n-1/2}, a_{n-1}, h_{n-1}, started (0/1); before the first step
    there is no previous a or h.  has_memory: (phi, w) are motion states an integrator owns."""
    P = inr.prepare({"J": 2.0, "phi_start": 0.3, "w_start": -1.5})
    assert inr.initial(P) == (0.3, -1.5, 0.0, 0.0, 0.0)
    y, z = inr.evaluate(P, inr.initial(P), 0.0, (1.0, 0.0, 0.0, 0.0, 0.0, 3.0))  # a = 2
    S = inr.update(P, inr.initial(P), 0.0, 0.1, (1.0, 0.0, 0.0, 0.0, 0.0, 3.0), y, z)
    assert S == (approx(0.3 - 0.14), approx(-1.4), 2.0, 0.1, 1.0)  # w_{1/2} = -1.5 + 2 * 0.05, phi += w_{1/2} h
    assert inr.has_memory(P) is False


def test_spec_defaults_and_range():
    """docs/ports.md: J = 0.001 kg.m2 (> 0), at rest at angle 0 by default."""
    assert inr.SPEC.defaults() == {"J": 1e-3, "phi_start": 0.0, "w_start": 0.0}
    lower_bound(inr.SPEC, "J", True, "kg.m2")
    inr.SPEC.build(phi_start=-2.0, w_start=-3.0)
