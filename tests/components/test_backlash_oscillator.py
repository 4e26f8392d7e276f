"""A 2-DOF backlash oscillator written here as a scipy right-hand side (no library code), against the
co-simulation of the real FMUs Inertia + GearMesh + Inertia (with a TorqueSource and a Load),
stepped by the compiled FMU master (bit for bit the Python master over fmpy,
tests/engines/test_fmu_master.py).

    J_a phi_a'' = A sin(2 pi f t) - rb_a F,      J_b phi_b'' = rb_b F - d_g phi_b'
    x = rb_a phi_a - rb_b phi_b - e1 sin(z_a phi_a + psi),   s = frac(z_a phi_a / 2 pi)
    k(s) = k0 + kc1 cos(2 pi s) + ks2 sin(4 pi s)            (time-varying: follows the pinion)
    F = +k (x - b/2)(1 + 3/2 gamma x_dot)   x >  b/2   (Hunt-Crossley on the penetration rate)
        -k (-x - b/2)(1 - 3/2 gamma x_dot)  x < -b/2,  0 in the gap

The zero-mean torque swings the pinion through the whole backlash, so the teeth rattle on both
flanks.  The reference is integrated by DOP853 at rtol 1e-12, restarted at every flank crossing
(the right-hand side is smooth between them).

Tolerance: the co-simulation's leapfrog is second order; a contact that begins inside a step adds
an error whose constant depends on where in the step it begins, so the error is not a smooth
C h^2 but stays under an envelope.  Measured on this case (max |x - x_ref| over 20 ms, b = 0.1 mm):
4e-6 s: 2.4e-3 b, 2e-6: 1.4e-3 b, 1e-6: 5.6e-4 b, 5e-7: 1.0e-5 b (order 2.6 over the decade);
eleven steps from 5e-6 to 5e-7 s all stayed below 7e-4 b (h / 1 us)^2.  A reference with the
sign of the transmission-error rate flipped is 3e-3 b away at 5e-7 s, twelve times the bound.  The test asserts that envelope with a margin (1e-3 b (h/1us)^2), the fall
with the step, and equal impacts on both flanks at the reference's times.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from systems.engines.fmu_master import run_fmu_compiled
from systems.model import System

RB_A, RB_B, J_A, J_B = 0.03, 0.06, 1e-3, 4e-3
Z_A, K0, KC1, KS2 = 20, 2e8, 3e7, 1e7
B, GAMMA, E1, PSI = 1e-4, 1.0, 4e-6, 0.3
A, F_HZ, D_G = 2.0, 40.0, 2e-3
STOP, EVERY = 0.02, 2e-5


def dte(phi_a, phi_b):
    return RB_A * phi_a - RB_B * phi_b - E1 * np.sin(Z_A * phi_a + PSI)


def rhs(t, y):
    pa, wa, pb, wb = y
    arg = Z_A * pa + PSI
    x = RB_A * pa - RB_B * pb - E1 * math.sin(arg)
    xd = RB_A * wa - RB_B * wb - E1 * math.cos(arg) * Z_A * wa
    s = (Z_A * pa / (2 * math.pi)) % 1.0
    k = K0 + KC1 * math.cos(2 * math.pi * s) + KS2 * math.sin(4 * math.pi * s)
    F = 0.0
    if x > B / 2:
        F = max(0.0, k * (x - B / 2) * (1 + 1.5 * GAMMA * xd))
    elif x < -B / 2:
        F = -max(0.0, k * (-x - B / 2) * (1 - 1.5 * GAMMA * xd))
    return [wa, (A * math.sin(2 * math.pi * F_HZ * t) - RB_A * F) / J_A, wb, (RB_B * F - D_G * wb) / J_B]


def _drive(t, y):
    return dte(y[0], y[2]) - B / 2


def _back(t, y):
    return -dte(y[0], y[2]) - B / 2


_drive.terminal = _back.terminal = True


def reference(times):
    """x at the given times and the flank crossings [(t, flank)]: from the gap, entries and exits
    alternate, the first an entry."""
    t0, y0, xs, crossings = 0.0, np.zeros(4), [], []
    while t0 < times[-1]:
        sol = solve_ivp(rhs, [t0, times[-1]], y0, method="DOP853", rtol=1e-12, atol=1e-15, events=[_drive, _back],
                        dense_output=True, first_step=1e-8)
        inside = (times >= t0) & (times <= sol.t[-1])
        Y = sol.sol(times[inside])
        xs.append(dte(Y[0], Y[2]))
        t0, y0 = sol.t[-1], sol.y[:, -1]
        if sol.status == 1:  # a flank crossing: note it and step past it
            crossings.append((t0, 1 if len(sol.t_events[0]) else -1))
            nxt = solve_ivp(rhs, [t0, t0 + 1e-10], y0, method="DOP853", rtol=1e-12, atol=1e-15)
            t0, y0 = nxt.t[-1], nxt.y[:, -1]
    x = np.concatenate(xs)
    assert len(x) == len(times)
    return x, crossings


def system(h):
    return System("backlash_oscillator", {
        "src": {"type": "TorqueSource", "params": {"tau0": 0.0, "A1": A, "f1": F_HZ}},
        "p": {"type": "Inertia", "params": {"J": J_A}},
        "g": {"type": "Inertia", "params": {"J": J_B}},
        "drag": {"type": "Load", "params": {"d_load": D_G}},
        "mesh": {"type": "GearMesh", "params": {
            "rb_a": RB_A, "rb_b": RB_B, "z_a": Z_A, "b": B, "k": K0, "k_model": "fourier", "kc1": KC1, "ks2": KS2,
            "contact": "hunt_crossley", "gamma": GAMMA, "e1": E1, "e_phase": PSI}}},
        ["src.tau -> p.tau_a", "p.phi -> mesh.phi_a", "p.w -> mesh.w_a", "g.phi -> mesh.phi_b", "g.w -> mesh.w_b",
         "mesh.tau_a -> p.tau_b", "mesh.tau_b -> g.tau_a", "g.w -> drag.w", "drag.tau -> g.tau_b"],
        record=["mesh.x", "mesh.side", "mesh.impacts"], step=h, stop=STOP, output_interval=EVERY)


def contacts(side, time):
    """(start time, flank) of each contact in a sampled side signal."""
    begin = np.flatnonzero((side[1:] != 0) & (side[:-1] == 0)) + 1
    return [(time[i], int(side[i])) for i in begin]


STEPS = (4e-6, 2e-6, 1e-6, 5e-7)


@pytest.fixture(scope="module")
def ref():
    times = np.round(np.arange(0.0, STOP + 0.5 * EVERY, EVERY), 12)
    x, crossings = reference(times)
    return times, x, crossings


@pytest.fixture(scope="module")
def runs(fmu_dir):
    return {h: run_fmu_compiled(system(h), fmu_dir) for h in STEPS}


def test_reference_rattles_on_both_flanks(ref):
    times, x, crossings = ref
    entries = [side for (t, side) in crossings[::2]]
    assert entries.count(1) >= 4 and entries.count(-1) >= 2


@pytest.mark.parametrize("h", STEPS)
def test_cosimulation_within_its_step_error_of_the_reference(ref, runs, h):
    times, x_ref, crossings = ref
    r = runs[h]
    np.testing.assert_allclose(r.time, times, rtol=0, atol=1e-12)
    err = np.max(np.abs(r["mesh.x"] - x_ref))
    assert err < 1e-3 * B * (h / 1e-6) ** 2, (h, err / B)
    # the same impacts, on the same flanks, at the reference's times (to one output interval)
    got, want = contacts(r["mesh.side"], r.time), crossings[::2]
    assert [s for _, s in got] == [s for _, s in want]
    assert np.max(np.abs(np.array([t for t, _ in got]) - np.array([t for t, _ in want]))) <= EVERY + h
    assert r["mesh.impacts"][-1] == len(want)


def test_error_falls_with_the_step(ref, runs):
    """Over the decade 4e-6 .. 5e-7 s the error falls at least as h^1.5 (measured: h^2.6), and
    each halving of the step lowers it."""
    times, x_ref, _ = ref
    e = [np.max(np.abs(runs[h]["mesh.x"] - x_ref)) for h in STEPS]
    assert all(a > b for a, b in zip(e, e[1:])), e
    assert math.log(e[0] / e[-1]) / math.log(STEPS[0] / STEPS[-1]) > 1.5
