"""LateralBearing and LineOfAction (seed 003 eq. 5 and 7, docs/components.md) against hand values and
closed forms: constant forces integrated exactly, a body bouncing on its bearing under its weight
converging to the closed form at second order, eq. 5's lateral term and the mesh force derived from
its potential (F_a = -F dp/dx_a, ...; their power is -F p_dot).  Kernel functions called directly."""
from __future__ import annotations

import math

import pytest

from components import lateral as la
from tests.support.param_checks import lower_bound

approx = lambda x: pytest.approx(x, rel=1e-12, abs=1e-14)  # noqa: E731
B = la.BEARING_KERNEL
HAND = {"m": 2.0, "k_x": 100.0, "k_y": 300.0, "c_x": 4.0, "c_y": 6.0, "g": 9.81,
        "x_start": 0.01, "y_start": -0.02, "vx_start": 0.5, "vy_start": -0.25}
U8 = (1.0, 2.0, 4.0, 8.0, 16.0, -32.0, 0.5, 0.25)  # Fx_a..Fx_d (sum 15), Fy_a..Fy_d (sum -15.25)


def test_bearing_acceleration():
    """(f - k q - c v)/m = (3 - 10 * 0.2 - 4 * 0.5)/0.5 = -2."""
    assert la.bearing_acceleration(0.5, 10.0, 4.0, 0.2, 0.5, 3.0) == approx(-2.0)


def test_bearing_first_evaluation_by_hand():
    """ax = (15 - 100 * 0.01 - 4 * 0.5)/2 = 6; fy = -15.25 - 2 * 9.81 = -34.87,
    ay = (-34.87 - 300 * (-0.02) - 6 * (-0.25))/2 = -13.685; bearing forces (-1 - 2, 6 + 1.5)."""
    P = B.prepare(HAND)
    S = B.start(P, B.initial(P), 0.0, U8)
    y, z = B.evaluate(P, S, 0.0, U8)
    assert y == (0.01, -0.02, 0.5, -0.25, approx(6.0), approx(-13.685), approx(-3.0), approx(7.5)) and z == ()


def run(params, steps, forces):
    P = B.prepare(params)
    S = B.initial(P)
    t, out = 0.0, []
    for h in list(steps) + [None]:
        y, _ = B.evaluate(P, S, t, (0.0,) * 8)
        u = forces(y, t)
        y, z = B.evaluate(P, S, t, u)
        out.append((t, y))
        if h is None:
            return out
        S = B.update(P, S, t, h, u, y, z)
        t += h


def test_constant_forces_are_exact_for_uneven_steps():
    """No bearing stiffness or damping: ax = (3 + 1)/2 = 2, ay = (-1 + 2 - m g)/2 = 0 with m g = 2 * 0.5;
    so x = x0 + vx0 t + t^2 and y moves at its start speed, whatever the steps."""
    p = dict(HAND, k_x=0.0, k_y=0.0, c_x=0.0, c_y=0.0, g=0.5)
    forces = (3.0, 0.0, 0.0, 1.0, 0.0, -1.0, 2.0, 0.0)
    for t, y in run(p, [0.01, 0.03, 0.02, 0.05, 0.005], lambda y, t: forces):
        assert y[0] == pytest.approx(0.01 + 0.5 * t + t * t, rel=1e-13, abs=1e-15)
        assert y[2] == pytest.approx(0.5 + 2 * t, rel=1e-13)
        assert y[1] == pytest.approx(-0.02 - 0.25 * t, rel=1e-13, abs=1e-15)
        assert y[3] == pytest.approx(-0.25, rel=1e-13)
        assert (y[4], y[5]) == (approx(2.0), approx(0.0))
    # and with a constant ay: the weight alone (g = 2, no forces): y = y0 + vy0 t - t^2
    for t, y in run(dict(p, g=2.0), [0.02, 0.01, 0.04], lambda y, t: (0.0,) * 8):
        assert y[1] == pytest.approx(-0.02 - 0.25 * t - t * t, rel=1e-13, abs=1e-15)
        assert y[3] == pytest.approx(-0.25 - 2 * t, rel=1e-13)


def test_weight_on_the_bearing_second_order():
    """m = 2, k_y = 200, g = 9.81: omega = 10 rad/s about the sag -m g/k_y = -0.0981 m; from y = 0 at rest,
    y = -0.0981 (1 - cos 10 t); along x (k_x = 50: omega 5) x = 0.01 cos 5 t.  The error at t = 1 falls 4x
    per halving of h; the bearing force is -k y at every point."""
    p = dict(HAND, k_x=50.0, k_y=200.0, c_x=0.0, c_y=0.0, x_start=0.01, y_start=0.0, vx_start=0.0,
             vy_start=0.0)
    errors = []
    for n in (200, 400):
        out = run(p, [1.0 / n] * n, lambda y, t: (0.0,) * 8)
        t, y = out[-1]
        errors.append((abs(y[0] - 0.01 * math.cos(5 * t)), abs(y[1] + 0.0981 * (1 - math.cos(10 * t))),
                       abs(y[3] + 0.981 * math.sin(10 * t)), abs(y[2] + 0.05 * math.sin(5 * t))))
        assert (y[6], y[7]) == (approx(-50.0 * y[0]), approx(-200.0 * y[1]))
    for coarse, fine in zip(*errors):
        assert 3.6 < coarse / fine < 4.4


def test_bearing_damping_uses_the_synchronous_speed():
    """Damping alone (k = 0, no forces): m v' = -c v, v = v0 exp(-c t/m), x = x0 + v0 m/c (1 - exp(-c t/m))
    (c_x = 4, c_y = 6 with m = 2: rates 2 and 3 1/s); the scheme converges to it at second order, and the
    bearing force is -c v."""
    p = dict(HAND, k_x=0.0, k_y=0.0, g=0.0, x_start=0.0, y_start=0.0)
    errs = []
    for n in (100, 200):
        t, y = run(p, [1.0 / n] * n, lambda y, t: (0.0,) * 8)[-1]
        errs.append((abs(y[2] - 0.5 * math.exp(-2 * t)), abs(y[3] + 0.25 * math.exp(-3 * t)),
                     abs(y[0] - 0.25 * (1 - math.exp(-2 * t))), abs(y[1] + 0.25 / 3 * (1 - math.exp(-3 * t)))))
        assert (y[6], y[7]) == (approx(-4.0 * y[2]), approx(-6.0 * y[3]))
        assert max(errs[-1]) < 2e-5
    for coarse, fine in zip(*errs):
        assert 3.6 < coarse / fine < 4.4


def test_bearing_memory_layout():
    """The memory is the kernel's interface, and the monolithic reference writes it by position
    (systems/engines/monolithic.py: x, y, vx_half, vy_half, ax, ay, h, started)."""
    P = B.prepare(HAND)
    assert B.initial(P) == (0.01, -0.02, 0.5, -0.25, 0.0, 0.0, 0.0, 0.0)  # ... ax, ay, h of no step yet, not started
    y, z = B.evaluate(P, B.initial(P), 0.0, U8)  # ax = 6, ay = -13.685 (above)
    S = B.update(P, B.initial(P), 0.0, 0.1, U8, y, z)
    # v_{1/2} = v0 + a h/2: 0.5 + 0.3 = 0.8, -0.25 - 0.68425; x += v_{1/2} h; started = 1 (monolithic sets it so)
    assert S == (approx(0.01 + 0.08), approx(-0.02 - 0.093425), approx(0.8), approx(-0.93425), approx(6.0),
                 approx(-13.685), 0.1, 1.0)
    assert B.has_memory(P) is False  # (x, y, vx, vy) are motion states an integrator owns


# -- LineOfAction ------------------------------------------------------------------------------
PSI = math.atan2(0.6, 0.8)  # cos psi = 0.8, sin psi = 0.6
U11 = (0.3, 2.0, 1e-3, 2e-3, 0.1, -0.2, -1e-3, 5e-4, 0.05, 0.1, 1000.0)


def loa(u, rb=0.05, psi=PSI):
    P = la.LINE_OF_ACTION.build(rb_a=rb, psi=psi).P
    y, z = la.loa_evaluate(P, (), 0.0, u)
    assert z == ()
    return y


def test_line_of_action_by_hand():
    """p = 2e-3 * 0.8 + 1.5e-3 * 0.6 = 2.5e-3 m, p_dot = 0.05 * 0.8 - 0.3 * 0.6 = -0.14 m/s;
    phi_eff = 0.3 + 2.5e-3/0.05 = 0.35, w_eff = 2 - 0.14/0.05 = -0.8; F = 1000 N along (0.8, 0.6)."""
    assert loa(U11) == (approx(0.35), approx(-0.8), approx(-800.0), approx(-600.0), approx(800.0), approx(600.0),
                        approx(2.5e-3), approx(-0.14))
    P = la.loa_prepare({"rb_a": 0.05, "psi": PSI})
    assert P == (0.05, approx(0.8), approx(0.6))


def test_mesh_force_from_the_potential_of_eq5():
    """The mesh force F = k delta comes from V = k delta^2/2 with delta containing +p: the force on a body
    is -F dp/d(its coordinate), and the forces' power on the two bodies is -F p_dot."""
    F, e = U11[10], 1e-7
    y = loa(U11)
    for i, force in ((2, y[2]), (3, y[3]), (6, y[4]), (7, y[5])):
        up = list(U11)
        up[i] += e
        dp = (loa(tuple(up))[6] - y[6]) / e
        assert force == pytest.approx(-F * dp, rel=1e-6)
    power = y[2] * U11[4] + y[3] * U11[5] + y[4] * U11[8] + y[5] * U11[9]
    assert power == approx(-F * y[7])


def test_specs():
    """docs/ports.md: LateralBearing m = 1 kg (> 0), k = 1e8 N/m, no damping, no gravity, at rest at 0;
    LineOfAction rb_a = 0.05 m (> 0), psi = 0."""
    assert la.LATERAL_BEARING.defaults() == {"m": 1.0, "k_x": 1e8, "k_y": 1e8, "c_x": 0.0, "c_y": 0.0, "g": 0.0,
                                             "x_start": 0.0, "y_start": 0.0, "vx_start": 0.0, "vy_start": 0.0}
    lower_bound(la.LATERAL_BEARING, "m", True, "kg")
    for name, unit in (("k_x", "N/m"), ("k_y", "N/m"), ("c_x", "N.s/m"), ("c_y", "N.s/m"), ("g", "m/s2")):
        lower_bound(la.LATERAL_BEARING, name, False, unit)
    la.LATERAL_BEARING.build(x_start=-1.0, y_start=-1.0, vx_start=-1.0, vy_start=-1.0)
    assert la.LINE_OF_ACTION.defaults() == {"rb_a": 0.05, "psi": 0.0}
    lower_bound(la.LINE_OF_ACTION, "rb_a", True, "m")
    la.LINE_OF_ACTION.build(psi=-2.0)
