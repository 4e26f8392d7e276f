"""Seed 001 internal pair (systems/topologies/internal_pair.py) against a single-degree-of-freedom
reference written here (no library code): drive-side contact only at 0.3 f_n, a period-1 rattle on
both flanks at 0.6 f_n; and the script that writes the state map and the Poincare sections.

The reference is the pair's equation of relative motion on the line of action.  The pinion is a
speed source (phi_p = w_p t), so with q = rb_g phi_g and x = rb_p phi_p - q - e1 sin(Omega t),
Omega = z_p w_p = 2 pi f_mesh, the ring's J phi_g'' = rb_g F - T_load reads

    m_e x'' = F0 - F(x, x') + m_e e1 Omega^2 sin(Omega t),      m_e = J / rb_g^2,  F0 = T_load / rb_g
    F = max(0,  k(t) (x - b/2) + c x')       x >  b/2   (drive flank, viscous, clipped at 0)
      = -max(0, k(t) (-x - b/2) - c x')      x < -b/2   (back flank, the same stiffness)
      = 0                                    in the gap
    k(t) = k_d while two pairs are in contact (a mesh period's first eps - 1), k_s otherwise,
    c = 2 zeta sqrt(k_mean m_e),  k_mean = k_s (2 - eps) + k_d (eps - 1)

with eps the involute contact ratio of the internal pair computed here from the tooth geometry.
It is integrated by DOP853 (rtol 1e-10), restarted at every stiffness step and every flank
crossing (events), so the right-hand side is smooth within each piece.

What the co-simulation may differ by (its coupling error).  The ring's leapfrog holds the mesh
force of each communication point over [t_n - h/2, t_n + h/2], so a stiffness step that happens
inside a step acts from the midpoint of the two grid points that straddle it: the reference puts
the steps there (grid_time), which removes the O(h) part of the error; without it the FMU would be
off by the impulse (k_d - k_s) p dt of the shifted step.  The mesh phase s0 is set half a step
off the grid for that, so that no grid point falls on a step (with s0 = 0 rounding decides the
stiffness at every t = j T, and the section scatters by 4e-4 m/s).  What is left is the leapfrog's
second-order error, relative (omega_n h)^2 / 12 of the orbit's swing, and, at 0.6 f_n, each
contact's start and end sampled on the grid (a share error of at most one step per change).
"""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import root

from systems.engines.fmu_master import run_fmu_compiled
from systems.topologies.internal_pair import internal_pair, poincare, state_fractions
from tests.support.paths import REPO


# seed 001 Table 1 geometry and the topology's chosen values (systems/topologies/internal_pair.py STUDY)
Z_P, Z_G, M, ALPHA = 21, 84, 5e-3, 0.35
K_S, K_D, J_RING, T_LOAD, ZETA, E1, B = 7.0e8, 1.2e9, 1.0, 700.0, 0.02, 10e-6, 100e-6
N = 200  # communication steps per mesh period (the topology's default)
S0 = 1.0 - 0.5 / N  # a pair enters half a step after each t = j T: no stiffness step on a grid point


def contact_ratio_internal(m, z_p, z_g, alpha):
    """Path of contact over the base pitch: from where the line of action enters the ring's tip
    circle (radius r_g - m, inside the ring) to where it leaves the pinion's (r_p + m)."""
    r_p, r_g = m * z_p / 2, m * z_g / 2
    rb_p, rb_g = r_p * math.cos(alpha), r_g * math.cos(alpha)
    a = r_g - r_p
    u_leave = math.sqrt((r_p + m) ** 2 - rb_p**2)
    u_enter = math.sqrt((r_g - m) ** 2 - rb_g**2) - a * math.sin(alpha)
    return (u_leave - u_enter) / (math.pi * m * math.cos(alpha))


EPS = contact_ratio_internal(M, Z_P, Z_G, ALPHA)
RB_P, RB_G = M * Z_P * math.cos(ALPHA) / 2, M * Z_G * math.cos(ALPHA) / 2
M_E = J_RING / RB_G**2
K_MEAN = K_S * (2 - EPS) + K_D * (EPS - 1)
# the block's zeta with the masses it is given (J_a = 1e6 for the speed-held pinion: 6e-8 of m_e)
C = 2 * ZETA * math.sqrt(K_MEAN / (RB_P**2 / 1e6 + RB_G**2 / J_RING))
F0, HB = T_LOAD / RB_G, B / 2
F_N = math.sqrt(K_MEAN / M_E) / (2 * math.pi)


def grid_time(t, h):
    """Where the held-force leapfrog puts a step of the force that happens at t (not on the grid)."""
    return (math.ceil(t / h) - 0.5) * h


def stiffness_steps(f, periods, s0, h):
    """(time, k, pairs) from which each stiffness holds: a pair enters at frac(f t + s0) = 0, the
    older pair leaves at frac(f t + s0) = eps - 1; both moved to where the grid samples them."""
    T = 1.0 / f
    steps = []
    for j in range(-1, periods + 2):
        steps.append((grid_time((j - s0) * T, h), K_D, 2))
        steps.append((grid_time((j + EPS - 1 - s0) * T, h), K_S, 1))
    steps.sort()
    first = max(i for i, st in enumerate(steps) if st[0] <= 0.0)
    return [(0.0,) + steps[first][1:]] + [st for st in steps[first + 1:] if st[0] < periods * T]


def reference(f, y0, periods, s0=S0, h=None, window=0):
    """The SDOF pair from (x, x') = y0 at t = 0 over `periods` mesh periods: the Poincare section at
    t = j T, the time share of each state (side times pairs) and the impacts (t, side, |x'|) from
    period `window` on."""
    T = 1.0 / f
    h = h or T / N
    Om = 2 * math.pi * f
    steps = stiffness_steps(f, periods, s0, h) + [(periods * T, None, None)]
    y = np.array(y0, float)
    sec = [y.copy()]
    marks = [j * T for j in range(1, periods + 1)]
    share = dict.fromkeys((-2, -1, 0, 1, 2), 0.0)
    impacts = []
    t_w = window * T
    for (t0, k, pairs), (t1, _, _) in zip(steps[:-1], steps[1:]):
        while t0 < t1:
            x, v = y
            side = 1 if x > HB or (x == HB and v > 0) else (-1 if x < -HB or (x == -HB and v < 0) else 0)

            def rhs(t, y, side=side, k=k):
                x, v = y
                F = 0.0
                if side == 1:
                    F = max(0.0, k * (x - HB) + C * v)
                elif side == -1:
                    F = -max(0.0, k * (-x - HB) - C * v)
                return [v, (F0 - F) / M_E + E1 * Om * Om * math.sin(Om * t)]

            if side == 0:  # watch both flanks from the gap, the one in contact from a contact
                events = [lambda t, y: y[0] - HB, lambda t, y: -y[0] - HB]
            else:
                events = [lambda t, y, s=side: s * y[0] - HB]
            for g in events:
                g.terminal, g.direction = True, (1 if side == 0 else -1)
            sol = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=1e-10, atol=1e-14, events=events,
                            dense_output=True)
            te = sol.t[-1]
            while marks and marks[0] <= te and (marks[0] < te or sol.status == 0):
                sec.append(sol.sol(marks.pop(0)))
            if te > t_w:
                share[side * pairs] += te - max(t0, t_w)
            y = sol.y[:, -1].copy()
            if sol.status == 1:  # on a flank: put it exactly there, the speed says which way it goes
                s_new = side if side != 0 else (1 if y[0] > 0 else -1)
                y[0] = s_new * HB
                if side == 0 and te >= t_w:
                    impacts.append((te, s_new, abs(y[1])))
            t0 = te
    total = sum(share.values())
    return np.array(sec), {k: v / total for k, v in share.items()}, impacts


def orbit(f, seed, s0=S0, h=None):
    """The period-1 orbit's section (x, x') at t = j T: a fixed point of the reference's map over
    one mesh period, by Newton from seed (in units of b/2 and the seed's speed)."""
    scale = np.array([HB, abs(seed[1])])

    def residual(z):
        return reference(f, z * scale, 1, s0=s0, h=h)[0][-1] / scale - z
    sol = root(residual, np.asarray(seed) / scale, method="hybr", options={"xtol": 1e-13, "eps": 1e-12})
    assert np.max(np.abs(residual(sol.x))) < 1e-9, sol.message
    return sol.x * scale


def pair_on(f, periods, y0=None, n=N, s0=S0):
    """The topology's system at f, n steps per period, with the mesh phase s0 off the grid; started
    at the section y0 if given (the ring's angle and speed that give x and x' at t = 0), else at
    its static start."""
    s = internal_pair(f, periods=periods, steps_per_period=n)
    s.blocks["mesh"].params["s0"] = s0
    if y0 is not None:
        w_p = s.blocks["pinion"].params["w0"]
        ring = s.blocks["ring"].params
        ring["phi_start"] = -y0[0] / RB_G
        ring["w_start"] = (RB_P * w_p - E1 * 2 * math.pi * f - y0[1]) / RB_G
    return s


def test_contact_ratio_is_seed001s():
    assert EPS == pytest.approx(1.884, abs=5e-4)  # docs/components.md, seed 001 pair 21/84, 5 mm, 0.35 rad


def test_low_frequency_orbit_converges_to_the_references(fmu_dir):
    """0.3 f_n: drive flank only, a period-1 orbit whose section (x, x') the FMUs reach at second
    order in the step: the error to the reference falls by 4 when the step halves."""
    f = 0.3 * F_N
    s0 = 1.0 - 0.25 / N  # off the grid at N and 2 N steps per period
    err = {}
    for n in (N, 2 * N):
        s = pair_on(f, periods=60, n=n, s0=s0)
        r = run_fmu_compiled(s, fmu_dir)
        fr = state_fractions(r, s, skip_periods=30)
        assert fr[0] == fr[-1] == fr[-2] == 0.0
        assert fr[2] == pytest.approx(EPS - 1, abs=1.0 / n)  # the double-tooth zone to a step
        x, v = poincare(r, s, skip_periods=30)
        swing = np.array([np.ptp(r["mesh.x"][-n:]), np.ptp(r["mesh.x_dot"][-n:])])
        assert np.ptp(x) < 1e-5 * swing[0] and np.ptp(v) < 1e-4 * swing[1]  # the FMUs' section is one point
        # the reference from the topology's own start (static deflection, ring at its kinematic
        # speed); the transient decays by exp(-2 pi zeta f_n / f) = 0.66 a period: 40 leave 1e-7
        sec, share, impacts = reference(f, (HB + F0 / K_MEAN, -E1 * 2 * math.pi * f), 40, s0=s0, h=1 / (f * n),
                                        window=30)
        assert not impacts and share[0] == share[-1] == share[-2] == 0.0
        assert np.ptp(sec[-10:, 0]) < 1e-5 * swing[0]  # period-1 in the reference too
        err[n] = np.abs(np.array([x[-1], v[-1]]) - sec[-1]) / swing
    # measured: 1.5e-3 and 2.2e-3 of the swing at 200 steps, 4.1 and 4.0 times less at 400;
    # the mesh damping doubled would be 5e-2 away in x', the steps at their exact times 3e-3 (O(h))
    assert np.all(err[N] < 3e-3)
    assert np.all((3.3 < err[N] / err[2 * N]) & (err[N] / err[2 * N] < 4.8))


def test_back_side_rattle_is_the_references_period_one_orbit(fmu_dir):
    """0.6 f_n: drive and back flanks both hit once a period.  From the topology's static start the
    reference wanders for 50 to 150 periods (how long depends on the stiffness steps' timing to a
    tenth of a step: a chaotic transient) before it locks on the period-1 orbit (Floquet
    multipliers |0.88|), so the orbit is found by Newton, seeded with its section typed from a
    300-period reference run, and the FMUs start on it; their own orbit, 20 periods later, is
    compared with it at N and 2 N steps per period."""
    f = 0.6 * F_N
    s0 = 1.0 - 0.25 / N
    Om = 2 * math.pi * f
    err = {}
    for n in (N, 2 * N):
        h = 1.0 / (f * n)
        y_orb = orbit(f, (-6.77e-5, 0.261), s0=s0, h=h)
        _, share, impacts = reference(f, y_orb, 2, s0=s0, h=h, window=1)
        s = pair_on(f, periods=30, y0=y_orb, n=n, s0=s0)
        r = run_fmu_compiled(s, fmu_dir)
        x, v = poincare(r, s, skip_periods=20)
        swing = np.array([np.ptp(r["mesh.x"][-n:]), np.ptp(r["mesh.x_dot"][-n:])])
        assert np.ptp(x) < 1e-3 * swing[0] and np.ptp(v) < 1e-3 * swing[1]  # the FMUs' orbit is period-1
        # the leapfrog's error, O((omega_n h)^2) of the swing, and each contact's start sampled on
        # the grid: the viscous force's jump c v at the touch mislocated by up to a step, an impulse
        # c v h that moves x' by c v h / m_e and x by that over omega_n
        smooth = (2 * math.pi * F_N * h) ** 2
        kick = C * max(i[2] for i in impacts) * h / M_E
        err[n] = np.abs(np.array([x[-1], v[-1]]) - y_orb)
        assert err[n][0] < smooth * swing[0] + kick / (2 * math.pi * F_N)
        assert err[n][1] < smooth * swing[1] + kick
        # the states: each change of state sampled on the grid, so a share is off by one step per change
        fr = state_fractions(r, s, skip_periods=20)
        changes = np.count_nonzero(np.diff(np.rint(r["mesh.state"][-n:])))
        assert changes == 5  # into the drive flank, two pairs to one and back, out; the back flank, out
        for k in (-2, -1, 0, 1, 2):
            assert fr[k] == pytest.approx(share[k], abs=changes / n)
        assert share[0] > 0.3 and share[-1] + share[-2] > 0.25 and share[1] + share[2] > 0.25
        # one impact per flank and period, at the reference's speed: the FMUs' speed at their last
        # point in the gap, carried to the reference's touch by the free flight
        assert sorted(i[1] for i in impacts) == [-1, 1]
        st, xd, t, T = np.rint(r["mesh.state"]).astype(int), r["mesh.x_dot"], r.time, 1.0 / f
        for t_hit, side, v_ref in impacts:
            entries = [i for i in range(len(st) - n, len(st)) if st[i - 1] == 0 and np.sign(st[i]) == side]
            assert len(entries) == 1
            i0 = entries[0] - 1
            dt = (t_hit - t[i0]) % T  # the reference's touch after the FMUs' last point in the gap
            assert dt < 1.5 * h
            v_fmu = abs(xd[i0] + (F0 / M_E + E1 * Om * Om * math.sin(Om * t[i0])) * dt)
            assert v_fmu == pytest.approx(v_ref, rel=smooth)
    assert np.all(err[2 * N] < err[N])


@pytest.mark.slow
def test_script_writes_the_plots(tmp_path, fmu_dir):
    proc = subprocess.run([sys.executable, str(REPO / "scripts" / "meshing_states.py"), "--points", "3",
                           "--periods", "90", "--out", str(tmp_path), "--fmus", str(fmu_dir)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    for f in ("state_map.png", "poincare.png", "states.csv"):
        assert (tmp_path / f).stat().st_size > 0
