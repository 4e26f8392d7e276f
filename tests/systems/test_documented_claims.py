"""Documented physics claims (issue #15) against values that do not come from the code: the
driveline's contact durations against the linear contact's half period, the rattling gear's flat
acceleration spectrum against the spectrum of a train of half-sine pulses, the back-flank phase
against the plane construction, the wedged Johnson force by hand, and the n_resolve table against a
scipy drop test."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import welch

pytest.importorskip("numba")

from systems.engines.compiled import run_compiled  # noqa: E402
from systems.topologies import driveline  # noqa: E402

from tests.support.drop import restitution  # noqa: E402  (tests/: the scipy drop)
from tests.support.involute_plane import inv  # noqa: E402  (tests/: the involute function)

# the default driveline's contact, by hand: seed 004 Table 1 pair 5 (J_gear = 2.5e-4 kg m2,
# k_mean = 2.4008e8 N/m), the primary shaft J_shaft = 2e-3 kg m2, base radii from the 75 mm centre
# distance and the 1.32 ratio at the transverse pressure angle of 20 deg normal / 30 deg helix
ALPHA_T = math.atan(math.tan(math.radians(20.0)) / math.cos(math.radians(30.0)))
RB_SUM = 0.075 * math.cos(ALPHA_T)
RB_P, RB_G = RB_SUM * 1.32 / 2.32, RB_SUM / 2.32
J_SHAFT, J_GEAR, K_MEAN = 2e-3, 2.5e-4, 2.4008e8
# during a ~100 us contact the shaft is free: its spring k_in to the hub sets a 448 Hz mode, a period
# of 2.2 ms, so the contact sees the two inertias alone
M_E = 1.0 / (RB_P ** 2 / J_SHAFT + RB_G ** 2 / J_GEAR)
T_CONTACT = math.pi * math.sqrt(M_E / K_MEAN)  # half period of the linear contact: 97.5 us


def _contacts(step, stop=2.0):
    """The default driveline (compiled) sampled every step: its results and the duration of each
    contact (|x| > b/2) from the recorded DTE."""
    s = driveline.build(stop=stop, step=step, output_interval=step)
    r = run_compiled(s)
    x = np.asarray(r["mesh.x"])
    on = (np.abs(x) > s.param("mesh", "b") / 2).astype(int)
    d = np.diff(on)
    begin, end = np.flatnonzero(d == 1) + 1, np.flatnonzero(d == -1) + 1
    end = end[end > begin[0]]
    n = min(begin.size, end.size)
    return r, (end[:n] - begin[:n]) * step


@pytest.fixture(scope="module")
def default_run():
    return _contacts(5e-6)


def test_contacts_last_the_half_period_of_the_linear_contact(default_run):
    """docs/components.md: "the driveline's contacts last about 100 us; at 1e-5 s 27 % are short".
    The half period pi sqrt(m_e / k_mean) of a linear contact (97.5 us here) is independent of the
    impact speed; the Hunt-Crossley factor (gamma v ~ 0.01-0.1) and the stiffness's wave move it by
    a few per cent.  At 1e-5 s that is 9.75 steps, so a contact spans 9 or 10 committed steps
    and a good part of them falls below n_resolve = 10: 24 % in the default 2 s run (the doc said 27 %,
    an older run's count; it now says 24 %).  At 5e-6 s, 19.5 steps: none short."""
    assert T_CONTACT == pytest.approx(97.5e-6, rel=2e-3)
    r, dur = default_run
    assert dur.size > 50
    assert np.median(dur) == pytest.approx(T_CONTACT, rel=0.05)
    assert np.all(np.abs(dur / T_CONTACT - 1) < 0.15)
    assert r["mesh.short_contacts"][-1] == 0
    r10, dur10 = _contacts(1e-5)
    share = r10["mesh.short_contacts"][-1] / r10["mesh.impacts"][-1]
    assert 0.1 < share < 0.4, share
    # the mesh's counter against the record: the contacts the DTE shows spanning fewer than 10 steps
    # (not derived from the 9.75 steps alone: with a uniform entry phase a contact of d steps spans 9
    # with probability 10 - d, i.e. 0.25 at T_CONTACT, but the contacts last a few per cent longer
    # (the 5e-6 run: 99 us on average, 9.9 steps) and each per cent of d moves that share by 0.1,
    # so the spread of the durations, not T_CONTACT, sets it; the band above stays as wide)
    assert share == pytest.approx(np.mean(dur10 < 9.5e-5), abs=2.0 / dur10.size), share
    assert np.median(dur10) == pytest.approx(T_CONTACT, rel=0.1)


def test_rattling_gear_acceleration_is_flat_to_5_khz(default_run):
    """README: "the rattling gear's acceleration is flat to 5 kHz".  Between impacts the unloaded
    gear is free (no drag), so gear.a is a train of short pulses, each close to a half sine of
    duration T = 97.5 us (the test above).  The power spectrum of such a train is the pulse
    rate times the mean |pulse spectrum|^2 (plus the correlation of the pulses, which shapes the
    low frequencies only), and a half sine's |spectrum| ~ cos(pi f T) / (1 - (2 f T)^2) is flat to
    about 1/(2T) = 5.1 kHz (-2.0 dB at 5 kHz), with its first zero at 1.5/T = 15.4 kHz.  Measured:
    Welch over t >= 1 s of the 2 s run sampled every step (fs = 200 kHz), octave bands from 50 Hz to
    5 kHz within 2 dB of each other, the fall to the 3.2-5 kHz band within 1 dB of the half sine's,
    and the spectrum falling off above (the 8-12 kHz band more than 5 dB below)."""
    r, _ = default_run
    t = np.asarray(r.time)
    a = np.asarray(r["gear.a"])[t >= 1.0]
    f, P = welch(a, fs=1 / 5e-6, nperseg=a.size // 4, noverlap=a.size // 8)

    def band(lo, hi):
        m = (f >= lo) & (f < hi)
        return 10 * np.log10(P[m].mean())

    def half_sine(lo, hi):
        ff = np.linspace(lo, hi, 200)
        x = ff * T_CONTACT
        return 10 * np.log10(np.mean((np.cos(np.pi * x) / (1 - 4 * x * x)) ** 2))

    edges = [50, 100, 200, 400, 800, 1600, 3200, 5000]
    levels = np.array([band(lo, hi) for lo, hi in zip(edges[:-1], edges[1:])])
    assert levels.max() - levels.min() < 2.0, levels
    fall = levels[-1] - levels[:4].mean()
    assert fall == pytest.approx(half_sine(3200, 5000) - half_sine(50, 800), abs=1.0), fall
    assert band(8000, 12000) < levels.max() - 5.0


def test_wedged_johnson_force_by_hand(load):
    """docs/components.md (tooth wedging): a wedged contact (b_eff < 0, side 2, state 9) pushes on
    both flanks, F = F_drive - F_back, with the Johnson factor (1 + chi p_dot / v) of seed 001
    eq. (1), (6).  By hand for the default 20/40 pair (m = 3 mm, 20 deg, b = 0.1 mm, k = 2e8 N/m)
    closed by da = -0.3 mm, chi = 3 (1 - 0.8^2) / 4 = 0.27 (Lankarani-Nikravesh): both flanks
    begin their contact at the same step, the drive flank closing at x_dot = 0.05 m/s and the
    back one opening, so the drive keeps v = x_dot and the back v_floor = 1e-3 m/s; the output
    v_minus is the drive flank's (one value from x_dot).  A step later, with x_dot = -0.02 m/s, both
    speeds are held: the drive flank's factor 1 - 0.27 * 0.02 / 0.05, the back's 1 + 0.27 * 0.02 / 1e-3.
    (The doc said "one v_minus (from x_dot)"; the force uses each flank's own, as it now says.)"""
    m, alpha, b, k, da, ce, v_floor = 3e-3, math.radians(20.0), 1e-4, 2e8, -3e-4, 0.8, 1e-3
    rb_a, rb_b = m * 20 * math.cos(alpha) / 2, m * 40 * math.cos(alpha) / 2
    R = rb_a + rb_b
    a_op = math.acos(R / (R / math.cos(alpha) + da))
    b_eff = b + 2 * R * (inv(a_op) - inv(alpha))  # seed 003 eq. (2)
    assert b_eff < 0
    chi = 0.75 * (1 - ce * ce)
    mesh = load("GearMesh", contact=2, ce=ce, ce_form=0, k=k, b=b, v_floor=v_floor)

    def put(x, x_dot):
        mesh.set(phi_a=x / rb_a, w_a=x_dot / rb_a, phi_b=0.0, w_b=0.0, da=da)
        return x - b_eff / 2, -x - b_eff / 2  # the penetrations of the drive and back flanks

    p_d, p_b = put(1e-6, 0.05)
    assert (mesh.get("side"), mesh.get("state")) == (2, 9)
    assert mesh.get("b_eff") == pytest.approx(b_eff, rel=1e-9)
    F_d = k * p_d * (1 + chi * 0.05 / 0.05)
    F_b = max(0.0, k * p_b * (1 + chi * -0.05 / v_floor))  # opening much faster than v_floor: clipped to 0
    assert F_b == 0.0
    assert mesh.get("F") == pytest.approx(F_d - F_b, rel=1e-9)
    assert mesh.get("v_minus") == pytest.approx(0.05, rel=1e-12)
    mesh.do_step(0.0, 1e-6)
    p_d, p_b = put(2e-6, -0.02)
    assert mesh.get("side") == 2
    F_d = k * p_d * (1 + chi * -0.02 / 0.05)
    F_b = k * p_b * (1 + chi * 0.02 / v_floor)
    assert mesh.get("F") == pytest.approx(F_d - F_b, rel=1e-9)
    assert mesh.get("v_minus") == pytest.approx(0.05, rel=1e-12)
    # the reading the doc's words allowed, one v = 0.05 for both flanks, is 5 times off on the back one
    assert abs(mesh.get("F") - (F_d - k * p_b * (1 + chi * 0.02 / 0.05))) > 0.5 * k * p_b


def test_back_flank_phase_follows_neither_da_nor_b(load):
    """docs/components.md (k_back = 1): the back-flank stiffness phase "follows neither da nor b".
    Expected phase: the plane construction of tests/involute_plane.py (seed 002's pair, 41/32 teeth,
    25 deg, pinion thinned 0.03 p, gear 0.07 p), which puts k_d where two pairs touch the back line
    at a pinion angle.  On that line the pairs follow the pinion's angle and its own thinning alone
    (the gear's thinning, i.e. the rest of b, does not move them: tests/components/test_back_side.py), so the
    expected zones are the same for every b; da is by design not followed (the phase is fixed at
    set-up, da = 0; a real centre-distance change would move it, seed 002 eq. 8).  GearMesh told
    b = 0.1 p cos(alpha) (the construction's) and twice that, each with da = 0, +0.1 mm and -0.05 mm,
    gives k_d exactly on the construction's two-pair zones of the back line in all six."""
    from tests.support.involute_plane import Pair, pairs_at, two_pair_zones

    M, ALPHA = 25.4e-3 / 10.34, math.radians(25.0)  # seed 002: diametral pitch 10.34 1/in, converted
    p = math.pi * M
    P = Pair(M, 41, 32, ALPHA, 0.105 / 2, 0.085 / 2, thin_a=0.03 * p, thin_b=0.07 * p)
    zones = two_pair_zones(P, -1)
    u_in, u_out = P.tip_cuts(+1)
    eps = (u_out - u_in) / P.pb
    k_s, k_d = 1.0e8, 2.0e8
    rb_a, rb_b, T = P.A.rb, P.B.rb, 2 * math.pi / 41
    fs = [f for f in (np.arange(200) + 0.5) / 200
          if min(abs((f - x + 0.5) % 1.0 - 0.5) for x, _ in zones) > 1e-6]  # off the switches
    expected = [k_d if pairs_at(zones, f) == 2 else k_s for f in fs]
    assert k_s in expected and k_d in expected
    for b in (0.1 * p * math.cos(ALPHA), 0.2 * p * math.cos(ALPHA)):
        mesh = load("GearMesh", z_a=41, z_b=32, m=M, alpha=ALPHA, k_model=1, eps_alpha=eps, k_s=k_s, k_d=k_d,
                    b=b, k_back=1, ra_a=0.105 / 2, ra_b=0.085 / 2, thin_a=0.03 * p)
        for da in (0.0, 1e-4, -5e-5):
            got = []
            for f in fs:
                mesh.set(phi_a=f * T, phi_b=(rb_a * f * T + 1e-3) / rb_b, w_a=0.0, w_b=0.0, da=da)
                assert mesh.get("side") == -1
                got.append(mesh.get("k_mesh"))
            assert got == expected, (b, da)


# the drop of the n_resolve table: two free inertias close the 0.1 mm gap on a Hunt-Crossley mesh
RB_A, RB_B, J_A, J_B, K, B, GAMMA, V = 0.03, 0.06, 1e-3, 4e-3, 2e8, 1e-4, 1.0, 0.1
M_E_DROP = 1.0 / (RB_A ** 2 / J_A + RB_B ** 2 / J_B)
T_DROP = math.pi * math.sqrt(M_E_DROP / K)


def _drop(steps_per_contact, phase, **law):
    """Restitution of one drive-flank impact through the compiled engine; the contact begins
    `phase` of a step before a step's end.  The mesh's law: Hunt-Crossley at GAMMA unless given."""
    from systems.model import System

    h = T_DROP / steps_per_contact
    s = System("drop", {
        "p": {"type": "Inertia", "params": {"J": J_A, "w_start": V / RB_A, "phi_start": (B / 2 - phase * h * V) / RB_A}},
        "g": {"type": "Inertia", "params": {"J": J_B}},
        "mesh": {"type": "GearMesh", "params": {"rb_a": RB_A, "rb_b": RB_B, "b": B, "k": K,
                                                **(law or {"contact": 1, "gamma": GAMMA})}}},
        ["p.phi -> mesh.phi_a", "p.w -> mesh.w_a", "g.phi -> mesh.phi_b", "g.w -> mesh.w_b",
         "mesh.tau_a -> p.tau_a", "mesh.tau_b -> g.tau_a"],
        record=["mesh.side", "p.w", "g.w"], step=h, stop=h * (3 * steps_per_contact + 5), output_interval=h)
    r = run_compiled(s)
    assert r["mesh.side"][-1] == 0  # parted again: the rebound speed is the free flight's
    return -(RB_A * r["p.w"][-1] - RB_B * r["g.w"][-1]) / V


def test_n_resolve_table_against_a_scipy_drop():
    """docs/components.md's n_resolve table: the restitution error of a drop at n steps per contact.
    Checked against scipy (not a 2000-step run, which this checks equals scipy to 1e-6) with
    gamma v = 0.1 (e = 0.909, the driveline's gamma = 1 s/m at 0.1 m/s), relative error, the worst of
    five entry phases within a step: under 6e-3 at 10 steps (the "within 0.5 %" of n_resolve = 10),
    and falling at second order, as the held-force leapfrog must: the worst error at n steps over
    that at 2 n steps per contact is 4 in the limit (measured 5.1, 4.2, 4.0 from n = 5, 10, 15).
    At 3 and 2 steps the error depends on the phase by more than a decade, and the table's single
    phase (8.7e-3 at 3, a dip below 5 steps' 2.95e-2) understated it: the worst is 0.12 at 3 steps
    and above 1 at 2 (the doc now gives both rows)."""
    e_ref = restitution(M_E_DROP, K, V, lambda p, pd: K * p * (1 + 1.5 * GAMMA * pd))  # seed 004 eq. 4
    assert e_ref == pytest.approx(1 - GAMMA * V, abs=1e-2)  # Hunt & Crossley's first order
    assert _drop(2000, 0.5) == pytest.approx(e_ref, abs=1e-6)
    phases = (0.001, 0.25, 0.5, 0.75, 0.999)
    worst = {n: max(abs(_drop(n, f) / e_ref - 1) for f in phases) for n in (50, 30, 20, 15, 10, 7, 5, 3, 2)}
    # second order: 4 per halving; 3.3..6 leaves room for the third-order term still large at 5 steps
    # (5.1 there) and for the worst of five phases sampling a phase-dependent error a little differently
    # at n and 2 n; a first-order error (2) or a third-order one (8) falls outside
    for n in (5, 10, 15):
        assert 3.3 < worst[n] / worst[2 * n] < 6.0, (n, worst[n], worst[2 * n])
    assert worst[10] < 6e-3
    assert worst[3] > 5e-2 and worst[2] > 1.0
    assert all(worst[a] < worst[b] for a, b in zip((50, 30, 20, 15, 10, 7, 5, 3), (30, 20, 15, 10, 7, 5, 3, 2)))


def test_rattle_index_scatters_by_tens_of_per_cent_between_1_s_windows():
    """README and docs/convergence.md: RI "scatters by tens of per cent between 1 s windows" (+-59 %
    at 95 %, so a standard deviation of about 30 % of the mean), and the long-window value is
    16.7 +- 0.6 (8 runs x 40 s).  Eight 1 s windows of one fresh 10 s run (after 2 s of settling):
    for normal scatter their sample standard deviation would lie within [0.58, 1.44] of the true one
    (chi-square, 7 degrees of freedom, 95 %), i.e. 0.17..0.43 of the mean; the rattle's quiet spells
    make the windows' distribution heavier-tailed than that (this run: RI 2.5 .. 24.9, 0.54 of the
    mean), so 0.12..0.8 holds the claim and fails for a steady rattle (a few per cent) or a dying one
    (windows falling geometrically: above 0.8).  Their mean, whose own scatter is about
    30 % / sqrt(8) = 11 % (more with the heavy tail), must lie within 35 % of the RI of the whole
    8 s after settling (the topology's metrics; not the docs' 16.7, which this code made): that is
    the root of the windows' mean RI^2, as the flywheel's 25 Hz acceleration has the same mean
    square in each window (this run: 17.5 against their mean 15.6)."""
    from systems.analysis.metrics import rattle_index

    s = driveline.build(stop=10.0, t_settle=2.0)  # t_settle sets the metrics' window only
    r = run_compiled(s)
    t = np.asarray(r.time)
    ri = []
    for k in range(2, 10):
        w = (t >= k) & (t < k + 1)
        ri.append(rattle_index(np.asarray(r["gear.a"])[w], np.asarray(r["flywheel.a"])[w]))
    ri = np.array(ri)
    cv = ri.std(ddof=1) / ri.mean()
    assert 0.12 < cv < 0.8, (ri, cv)
    ri_long = driveline.metrics(r, s)["RI"]
    assert ri_long == pytest.approx(np.sqrt(np.mean(ri ** 2)), rel=0.02), (ri_long, ri)
    assert abs(ri.mean() / ri_long - 1) < 0.35, (ri, ri_long)


def test_internal_pair_leaves_steady_contact_above_the_closed_form_limit():
    """README and docs/studies/seed001.md: swept up, seed 001's pair (Johnson contact, ce = 0.8) leaves
    steady contact between 550 and 600 Hz, above the end of the no-impact branch of the linear
    response, 517 Hz.  That limit by hand: rb_g = m z_g cos(alpha) / 2 = 0.1974 m, the
    single/double-tooth mean k = (2 - eps) k_s + (eps - 1) k_d = 1.142e9 N/m (eps = 1.884), m_e =
    J_ring / rb_g^2 = 25.66 kg, f_n = sqrt(k / m_e) / 2 pi = 1062 Hz; the static deflection d = T /
    (rb_g k) = 3.11 um under the TE amplitude e1 = 10 um separates where the undamped response
    e1 r^2 / (1 - r^2) reaches d: r^2 = d / (e1 + d), f = 517 Hz.  Started in static contact, the pair
    stays in contact (no gap, no back flank) at 0.9 of it and separates at 600 Hz."""
    from systems.topologies import internal_pair as ip

    rb_g = 5e-3 * 84 * math.cos(0.35) / 2
    k = (2 - 1.884) * 7e8 + (1.884 - 1) * 1.2e9
    m_e = 1.0 / rb_g ** 2
    f_n = math.sqrt(k / m_e) / (2 * math.pi)
    d = 700.0 / (rb_g * k)
    f_lin = f_n * math.sqrt(d / (10e-6 + d))
    assert f_lin == pytest.approx(517.0, abs=2.0) and d == pytest.approx(3.11e-6, rel=2e-3)

    def states(f):
        s = ip.build(f_mesh=f, periods=200, settle_periods=100)
        st = np.asarray(run_compiled(s)["mesh.state"])
        return st[len(st) // 2:]

    low = states(0.9 * f_lin)
    assert np.all(low >= 1), np.unique(low)  # drive flank, one or two pairs, all along
    high = states(600.0)
    assert np.mean(high == 0) > 0.05, np.unique(high, return_counts=True)  # it leaves the flank


# docs/components.md, "Restitution of one impact", typed in: law -> restitution at zeta 0.05, 0.1, 0.2, 0.4
RESTITUTION_TABLE = {
    ("viscous", True): (0.8588, 0.7441, 0.5717, 0.3635),
    ("viscous", False): (0.8545, 0.7292, 0.5266, 0.2538),
    ("elasto_backlash", True): (0.8630, 0.7586, 0.6138, 0.4536),
    ("elasto_backlash", False): (0.8587, 0.7435, 0.5654, 0.3167),
}


@pytest.mark.parametrize("law, clip", list(RESTITUTION_TABLE))
def test_restitution_table_against_a_drop_written_here(law, clip):
    """The table's every entry against a drop test written from the laws' definitions in
    contact.py's docstring, not from its code: in units of m_e, k and the approach speed,
    p'' = -F(p, p'), p(0) = 0, p'(0) = 1, c = 2 zeta; viscous F = p + c p', ElastoBacklash
    F = p + min(p, c p') (the damping never above the elastic force while it pushes); the clip
    F >= 0.  The rebound speed where p returns to 0 (the free flight after a clipped end keeps the
    speed) is the restitution; scipy's DOP853 at rtol 1e-12 resolves it far below the table's 4
    digits.  The unclipped viscous row is also exp(-zeta pi / sqrt(1 - zeta^2)).  And the library's
    own drop (GearMesh with that law, clip and zeta between two inertias, the compiled engine) at
    1000 steps per contact gives each entry to 1e-3: an unclipped contact ends on a force jump c v
    that the grid samples, an O(h) error of about 2 zeta pi / n (measured: 3.5e-3 at 100 steps,
    3e-4 at 1000)."""
    from scipy.integrate import solve_ivp

    def force(p, v, c):
        F = p + (c * v if law == "viscous" else min(p, c * v))
        return max(F, 0.0) if clip else F

    def back(t, y, c):
        return y[0]
    back.terminal, back.direction = True, -1

    for zeta, expected in zip((0.05, 0.1, 0.2, 0.4), RESTITUTION_TABLE[law, clip]):
        c = 2 * zeta
        sol = solve_ivp(lambda t, y, c: (y[1], -force(y[0], y[1], c)), (0.0, 50.0), (0.0, 1.0), method="DOP853",
                        rtol=1e-12, atol=1e-14, events=back, args=(c,), max_step=0.01)
        e = -sol.y_events[0][0][1]
        assert e == pytest.approx(expected, abs=6e-5), (zeta, e)
        if law == "viscous" and not clip:
            assert e == pytest.approx(math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)), rel=1e-8)
        e_lib = _drop(1000, 0.5, contact=law, clip=int(clip), zeta=zeta, J_a=J_A, J_b=J_B)
        assert e_lib == pytest.approx(expected, abs=1e-3), (zeta, e_lib)


def test_internal_pair_has_two_motions_below_the_closed_form_limit():
    """docs/studies/seed001.md: swept down, the impacting motion persists to 350 Hz and the pair
    returns to steady contact at 300 Hz; between that and the jump up two motions coexist (the
    hysteresis of a softening, contact-loss nonlinearity).  Below 517 Hz (the closed form of the
    test above) the linear no-impact response exists, so a start in static contact must stay in
    contact there; the second motion is reached from a start with a relative speed of 0.3 m/s on the
    line of action (the ring's speed raised by 0.3 / rb_g), and it must still rattle on both flanks
    after 200 mesh periods, where a transient of the weakly damped pair (zeta 0.02, Johnson ce 0.8)
    has long died.  At 300 Hz the same kick dies out: one motion only."""
    from systems.topologies import internal_pair as ip

    rb_g = 5e-3 * 84 * math.cos(0.35) / 2

    def states(f, kick):
        s = ip.build(f_mesh=f, periods=400, settle_periods=200)
        s.blocks["ring"].params["w_start"] += kick / rb_g
        st = np.asarray(run_compiled(s)["mesh.state"])
        return st[len(st) // 2:]

    assert np.all(states(400.0, 0.0) >= 1)  # the no-impact branch
    rattle = states(400.0, 0.3)
    assert np.mean(rattle == 0) > 0.3 and np.mean(rattle < 0) > 0.1  # gap and back-flank impacts persist
    assert np.all(states(300.0, 0.3) >= 1)  # below the down jump the kick dies out
