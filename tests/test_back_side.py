"""Back-side contact (seed 002, Guo & Parker 2014) from involute geometry: the tooth pairs in
contact on the drive and back flanks of the seed's example pair, against its eq. (5), (7), (9)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.mesh.geometry import GearPair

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


def test_gear_mesh_back_flank_stiffness_follows_the_geometry(load):
    """GearMesh with the single/double-tooth wave and k_back = 1: on the back flank, the stiffness
    is k_d exactly where the involute geometry puts two pairs in contact on the back line."""
    thin = 0.05 * math.pi * M
    g = pair(thin_a=thin)
    ra_a, ra_b = 0.105 / 2, 0.085 / 2
    k_s, k_d = 1.0e8, 2.0e8
    mesh = load("GearMesh", z_a=41, z_b=32, m=M, alpha=ALPHA, k_model=1, eps_alpha=g.contact_ratio, k_s=k_s,
                k_d=k_d, b=1e-4, k_back=1, ra_a=ra_a, ra_b=ra_b, thin_a=thin)
    rb_a, rb_b = g.rb_a, g.rb_b
    # phi_a = 0 is the instant a pair enters drive contact (s = 0); GearPair's theta = 0 is a drive
    # flank at the pitch point, (u_P - u_A)/rb_a later
    theta0 = (g.u_P - g.u_A) / rb_a
    mismatches = 0
    for f in (np.arange(400) + 0.5) / 400:
        phi_a = f * g.period
        for side, x in ((1, 2e-4), (-1, -2e-4)):
            mesh.set(phi_a=phi_a, phi_b=(rb_a * phi_a - x) / rb_b, w_a=0.0, w_b=0.0)
            assert mesh.get("side") == side
            k = mesh.get("k_mesh")
            pairs = g.drive_pairs(phi_a - theta0) if side == 1 else g.back_pairs(phi_a - theta0)
            mismatches += k != (k_d if pairs == 2 else k_s)
    assert mismatches <= 4  # at most the samples that straddle a switch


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
