"""Back-side contact (seed 002, Guo & Parker 2014) from involute geometry: the tooth pairs in
contact on the drive and back flanks of the seed's example pair, against its eq. (5), (7), (9)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.mesh.geometry import GearPair
from tests.support.involute_plane import Pair, pairs_at, two_pair_zones  # noqa: E402  (tests/: the plane construction)
from scipy.optimize import brentq

# seed 002 Table 1: 41 / 32 teeth, diametral pitch 10.34 1/in, 25 deg, outer diameters 0.105 / 0.085 m
M = 25.4e-3 / 10.34  # module from the diametral pitch, converted at the edge
ALPHA = math.radians(25.0)
N = 4000


def pair(**kw):
    return GearPair(M, 41, 32, ALPHA, ra_a=0.105 / 2, ra_b=0.085 / 2, **kw)


def counts(g):
    T = g.period
    t = (np.arange(N) + 0.5) / N * T
    n = np.array([g.drive_pairs(x) for x in t])
    nb = np.array([g.back_pairs_at_drive_time(x) for x in t])
    return t / T, n, nb


def eq9_shift(g):
    """The delta that makes n_b(t) = n(-t - T/2 + delta T) hold best, on a grid of 1/N."""
    s, n, nb = counts(g)
    best, best_err = None, None
    for k in range(N):
        d = k / N
        idx = np.floor(((-s - 0.5 + d) % 1.0) * N).astype(int)
        err = np.count_nonzero(nb != n[idx])
        if best_err is None or err < best_err:
            best, best_err = d, err
    return (best + 0.5) % 1.0 - 0.5, best_err


def test_pair_geometry():
    g = pair()
    assert 1.0 < g.contact_ratio < 2.0  # seed 002 Fig. 5: one or two pairs
    assert abs(g.j_n) < 1e-15  # the ideal pair has no backlash
    s, n, nb = counts(g)
    assert set(n) == {1, 2} and set(nb) == {1, 2}
    assert n.mean() == pytest.approx(g.contact_ratio, abs=2 / N)  # mean pairs in contact = contact ratio
    assert nb.mean() == pytest.approx(g.contact_ratio, abs=2 / N)


def test_ideal_pair_back_side_mirrors_drive_side_about_T4_and_3T4():
    g = pair()
    T = g.period
    for centre in (0.25, 0.75):
        for tau in np.linspace(0.003, 0.497, 150):
            assert g.back_pairs_at_drive_time((centre + tau) * T) == g.drive_pairs((centre - tau) * T)
    delta, mismatches = eq9_shift(g)
    assert abs(delta) <= 1.5 / N and mismatches <= 4  # eq. (5): n_b(t) = n(-t - T/2)


def test_thinned_teeth_shift_the_back_side_by_b_over_p():
    """Both teeth 10 % thinner: 2b = 0.1 p of backlash, b/p = 0.05, eq. (7): shift 0.05 T."""
    thin = 0.05 * math.pi * M
    g = pair(thin_a=thin, thin_b=thin)
    assert g.j_t == pytest.approx(0.1 * math.pi * M, rel=1e-12)
    delta, mismatches = eq9_shift(g)
    assert delta == pytest.approx(0.05, abs=1.5 / N) and mismatches <= 4


@pytest.mark.parametrize("thin_a, thin_b, shift", [(0.1, 0.0, 0.0), (0.0, 0.1, 0.1), (0.05, 0.05, 0.05)],
                         ids=["pinion-only", "gear-only", "equal"])
def test_which_gear_is_thinned_decides_the_back_side_shift(thin_a, thin_b, shift):
    """The same total backlash 0.1 p (b/p = 0.05), by thinning the pinion, the gear, or both.  Seed 002
    eq. (7) shifts n_b(t) = n(-t - T/2 + (b/p) T) by 0.05 T in all three cases; the involute geometry
    shifts it by the driven gear's thinning over p: 0.00 T, 0.10 T, 0.05 T.  Eq. (7) holds for equal
    thinning only (docs/components.md)."""
    p = math.pi * M
    g = pair(thin_a=thin_a * p, thin_b=thin_b * p)
    assert g.j_t == pytest.approx(0.1 * p, rel=1e-12)
    delta, mismatches = eq9_shift(g)
    assert delta == pytest.approx(shift, abs=1.5 / N) and mismatches <= 4


def test_centre_distance_reduction_takes_back_part_of_the_shift():
    """dc tan(alpha)/p = 0.025 on top of the thinning.  Seed 002 eq. (8)-(9) put the shift at
    (b - dc tan alpha)/p = 0.025 T.  Exact involute geometry gives delta = 1/2 - sw_b cos(alpha')/p_b
    (only the driven gear's thickness on the operating pitch circle matters), whose first-order
    form is b/p - (2 r_b / a) dc tan(alpha)/p: the centre-distance term carries a factor 2 r_b / a
    (0.877 here) that the seed's chord argument leaves out.  The reduction is 0.0217 T exactly
    (0.0219 T to first order), not 0.025 T."""
    thin = 0.05 * math.pi * M
    dc = 0.025 * math.pi * M / math.tan(ALPHA)
    g = pair(thin_a=thin, thin_b=thin, dc=dc)
    delta, mismatches = eq9_shift(g)
    exact = 0.5 - g.sw_b * math.cos(g.alpha_w) / g.pb
    first_order = 0.05 - 2 * g.r_b / g.a0 * 0.025
    assert delta == pytest.approx(exact, abs=1.5 / N) and mismatches <= 6
    assert exact == pytest.approx(first_order, abs=5e-4)
    # by hand: r_b / a0 = 32 / (41 + 32), so the centre-distance term is 2 * 32/73 * 0.025 = 0.02192 T
    assert 0.05 - delta == pytest.approx(2 * 32 / 73 * 0.025, abs=5e-4)
    assert abs((0.05 - delta) - 0.025) > 0.002  # not the seed's 0.025 T


def _gear_angle(P, line, theta):
    """Gear b's angle at which its flanks meet the pinion's (at theta) on `line`: tooth 0's crossing
    put on the pinion's first contact point."""
    target = P.pinion_contacts(theta, line)[0][0]
    p0, d = P.lines[line]

    def g(beta):
        c = P.B.crossing(0, beta, -line, p0, d)
        return math.nan if c is None else c[0] - target
    grid = np.linspace(-math.pi, math.pi, 721)
    vals = [g(x) for x in grid]
    for x0, x1, v0, v1 in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if v0 * v1 < 0:
            return brentq(g, x0, x1, xtol=1e-14)
    raise AssertionError("gear b never meets the pinion")


def test_back_flanks_cut_by_the_tip_circles_in_the_plane():
    """The back flanks of both gears drawn in the plane (tests/involute_plane.py, unequal thinning
    0.03 p / 0.07 p): they cross the back line at right angles (it is their line of action), gear b
    turned into back contact puts its flanks on the very points of the pinion's, and the angle between
    its drive and back contact is the textbook backlash (thin_a + thin_b) cos(alpha) on the line of
    action.  The pairs in contact on the back line follow the pinion's angle alone: thinning the gear
    instead changes nothing there (seed 002 eq. 7's b/p shift is a shift in drive-contact time)."""
    p = math.pi * M
    P = Pair(M, 41, 32, ALPHA, 0.105 / 2, 0.085 / 2, thin_a=0.03 * p, thin_b=0.07 * p)
    theta = P.entry_angle() + 0.3 * 2 * math.pi / 41
    for line in (+1, -1):
        pin = P.pinion_contacts(theta, line)
        assert all(abs(c[2] @ P.lines[line][1]) < 1e-8 for c in pin)  # flank normal along the line
        gear = P.gear_contacts(_gear_angle(P, line, theta), line)
        assert sorted(c[0] for c in gear) == pytest.approx(sorted(c[0] for c in pin), abs=1e-10)
        assert all(abs(c[2] @ P.lines[line][1]) < 1e-8 for c in gear)
        us = sorted(c[0] for c in pin)
        assert np.diff(us) == pytest.approx(P.pb, rel=1e-9)  # neighbours one base pitch apart
    dj = (_gear_angle(P, -1, theta) - _gear_angle(P, +1, theta)) % (2 * math.pi / 32)
    assert P.B.rb * dj == pytest.approx(0.1 * p * math.cos(ALPHA), rel=1e-9)
    other = Pair(M, 41, 32, ALPHA, 0.105 / 2, 0.085 / 2, thin_a=0.03 * p, thin_b=0.0)
    for f in np.linspace(0.01, 0.99, 12):
        th = P.entry_angle() + f * 2 * math.pi / 41
        assert len(P.pinion_contacts(th, -1)) == len(other.pinion_contacts(th, -1))


def test_gear_mesh_back_flank_stiffness_follows_the_plane_geometry(load):
    """GearMesh with the single/double-tooth wave and k_back = 1 (pinion thinned 0.03 p, the gear
    0.07 p: GearMesh is told thin_a and the backlash): on each flank the stiffness is k_d exactly
    where the plane construction puts two pairs on that line of action, at the same pinion angle
    (phi_a = 0: a pair enters drive contact at the gear's tip circle)."""
    p = math.pi * M
    P = Pair(M, 41, 32, ALPHA, 0.105 / 2, 0.085 / 2, thin_a=0.03 * p, thin_b=0.07 * p)
    zones = {line: two_pair_zones(P, line) for line in (+1, -1)}
    u_in, u_out = P.tip_cuts(+1)
    eps = (u_out - u_in) / P.pb  # the contact ratio of the plane construction
    k_s, k_d = 1.0e8, 2.0e8
    mesh = load("GearMesh", z_a=41, z_b=32, m=M, alpha=ALPHA, k_model=1, eps_alpha=eps, k_s=k_s, k_d=k_d,
                b=0.1 * p * math.cos(ALPHA), k_back=1, ra_a=0.105 / 2, ra_b=0.085 / 2, thin_a=0.03 * p)
    rb_a, rb_b, T = P.A.rb, P.B.rb, 2 * math.pi / 41
    mismatches = 0
    edges = [x for line in zones for x, _ in zones[line]]
    for f in (np.arange(400) + 0.5) / 400:
        if min(abs((f - x + 0.5) % 1.0 - 0.5) for x in edges) < 1e-6:
            continue  # on a switch
        for side, x in ((1, 1e-3), (-1, -1e-3)):
            mesh.set(phi_a=f * T, phi_b=(rb_a * f * T - x) / rb_b, w_a=0.0, w_b=0.0)
            assert mesh.get("side") == side
            mismatches += mesh.get("k_mesh") != (k_d if pairs_at(zones[side], f) == 2 else k_s)
    assert mismatches == 0


def test_profile_shift_and_zones():
    """A shifted pair at its shifted centre distance has no backlash (the thickness route and the
    inv(alpha') route agree); the zones along the path add up; diametral pitch converts to module."""
    from components.mesh.geometry import module_from_diametral_pitch

    assert module_from_diametral_pitch(10.34) == pytest.approx(2.4565e-3, rel=1e-4)
    g = GearPair(3e-3, 14, 37, math.radians(20), x_a=0.4, x_b=0.1)
    assert abs(g.j_t) < 1e-12  # zero backlash at the centre distance inv(alpha') gives
    assert g.a0 > 0.5 * 3e-3 * (14 + 37)  # positive shift sum opens the centre distance
    z = g.zones()
    assert z[0][2] == 2 and z[1][2] == 1 and z[2][2] == 2
    assert z[-1][1] == pytest.approx(g.u_B - g.u_A)
    assert z[0][1] == pytest.approx((g.contact_ratio - 1) * g.pb)
    assert 0.0 < g.pitch_point < g.contact_ratio


def test_internal_pair_geometry_seed_001():
    """Seed 001 Table 1 internal pair: the path of contact by GearPair equals the textbook contact
    ratio for internal gears (1.884) and splits into the zones its meshing states use."""
    from components.mesh.geometry import transverse_contact_ratio

    g = GearPair(5e-3, 21, 84, 0.35, internal=True)
    assert g.contact_ratio == pytest.approx(transverse_contact_ratio(5e-3, 21, 84, 0.35, internal=True), rel=1e-12)
    assert g.contact_ratio == pytest.approx(1.884, abs=1e-3)
    assert g.a0 == pytest.approx(0.5 * 5e-3 * (84 - 21))
    (s0, e0, n0), (s1, e1, n1), (s2, e2, n2) = g.zones()
    assert (n0, n1, n2) == (2, 1, 2) and e0 == pytest.approx((g.contact_ratio - 1) * g.pb)
