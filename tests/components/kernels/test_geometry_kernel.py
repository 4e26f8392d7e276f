"""Involute geometry (components/mesh/geometry.py) against hand-worked textbook formulas written
here in another form (path of contact as approach + recess, backlash from base-circle thicknesses,
the shifted pair's centre distance solved by brentq) and against the independent plane construction
of tests/involute_plane.py (which flanks of the drawn pinion cross each line of action inside both
tip circles).  No FMU: fast enough for the mutation runs of scripts/mutation.py."""
from __future__ import annotations

import math

import pytest
from scipy.optimize import brentq

from components.mesh import geometry as geo
from tests.support.involute_plane import Pair, inv  # tests/: the plane construction

A20 = math.radians(20.0)
M, ZA, ZB = 2e-3, 20, 31
P = math.pi * M  # circular pitch on the reference circle


def path_external(ra_a, ra_b, r_a, r_b, alpha_w, a):
    """Approach (gear b's tip to the pitch point) + recess (the pitch point to the pinion's tip) along
    the line of action, each leg = sqrt(ra^2 - rb^2) - (operating pitch radius) sin(alpha_w); rb =
    rw cos(alpha_w), rw_a + rw_b = a.  Returns (approach, recess)."""
    rw_a, rw_b = a * r_a / (r_a + r_b), a * r_b / (r_a + r_b)
    rb_a, rb_b = rw_a * math.cos(alpha_w), rw_b * math.cos(alpha_w)
    return (math.sqrt(ra_b ** 2 - rb_b ** 2) - rw_b * math.sin(alpha_w),
            math.sqrt(ra_a ** 2 - rb_a ** 2) - rw_a * math.sin(alpha_w))


def test_radii_pitches_and_involute():
    """m = 2 mm, z = 20, 20 deg: rb = 0.5 * 2e-3 * 20 * cos 20 = 0.02 * 0.9396926 = 0.018793852 m;
    p_b = 6.2831853e-3 * 0.9396926 = 5.9042629e-3 m; inv(0.5) = tan 0.5 - 0.5 = 0.0463025;
    10.34 teeth per inch (seed 002): m = 25.4 mm / 10.34 = 2.456480 mm."""
    assert geo.base_radius(M, 20, A20) == pytest.approx(0.0187938524, rel=1e-9)
    assert geo.base_pitch(M, A20) == pytest.approx(5.9042629e-3, rel=1e-7)
    assert geo.inv(0.5) == pytest.approx(0.0463025, rel=1e-6)
    assert geo.module_from_diametral_pitch(10.34) == pytest.approx(2.456480e-3, rel=1e-6)
    for deg in (14.5, 20.0, 25.0, 30.0, 40.0, 45.0, 50.0, 51.5):  # up to 0.9 rad, the range GearPair admits
        a = math.radians(deg)
        assert geo._inv_inverse(inv(a)) == pytest.approx(a, rel=1e-13)


def test_helical_angles():
    """alpha_n = 20 deg, beta = 30 deg: tan(alpha_t) = tan 20 / cos 30 = 0.3639702 / 0.8660254 = 0.4202766,
    alpha_t = 22.79588 deg.  Face contact ratio eps_beta = w sin(beta) / (pi m_n): w = 20 mm, m_n = 2 mm:
    0.02 * 0.5 / (pi 0.002) = 5 / pi, with the transverse base pitch X_z = pi m_n cos(alpha_t) / cos(beta)
    = pi 0.002 * 0.9218 / 0.8660 (alpha_t from the line above); at alpha_n = 25 deg likewise."""
    beta = math.radians(30.0)
    assert math.degrees(geo.transverse_pressure_angle(A20, beta)) == pytest.approx(22.79588, abs=2e-5)
    for alpha_n, kw in ((A20, {}), (math.radians(25.0), {"alpha_n": math.radians(25.0)})):
        alpha_t = math.atan(math.tan(alpha_n) / math.cos(beta))
        X_z = math.pi * 2e-3 * math.cos(alpha_t) / math.cos(beta)
        assert geo.axial_contact_ratio(0.02, beta, X_z, **kw) == pytest.approx(5.0 / math.pi, rel=1e-12)


@pytest.mark.parametrize("tips", [None, (0.0215, 0.0325)])
def test_external_contact_ratio(tips):
    """20/31 teeth, m = 2 mm, 20 deg, standard tips (r + m = 22, 33 mm) or given ones (21.5, 32.5 mm):
    eps_alpha = (approach + recess) / p_b, and the same path from the plane construction's tip cuts."""
    r_a, r_b = 0.5 * M * ZA, 0.5 * M * ZB
    ra_a, ra_b = (r_a + M, r_b + M) if tips is None else tips
    kw = {} if tips is None else {"ra_a": ra_a, "ra_b": ra_b}
    eps = sum(path_external(ra_a, ra_b, r_a, r_b, A20, r_a + r_b)) / (math.pi * M * math.cos(A20))
    assert geo.transverse_contact_ratio(M, ZA, ZB, A20, **kw) == pytest.approx(eps, rel=1e-12)
    u_in, u_out = Pair(M, ZA, ZB, A20, ra_a, ra_b).tip_cuts(+1)
    assert eps == pytest.approx((u_out - u_in) / (math.pi * M * math.cos(A20)), rel=1e-9)
    assert 1.2 < eps < 1.8


# seed 001's internal pair: 21/84 teeth, m = 5 mm, alpha = 0.35 rad.  r_a = 52.5 mm, r_b = 210 mm, a = 157.5 mm,
# tips 57.5 mm (pinion) and 205 mm (the ring's, inside its pitch circle).  Along the line of action from the
# pitch point: recess to the pinion tip sqrt(57.5^2 - 49.31707^2) - 52.5 sin 0.35 = 29.5648 - 18.0021 = 11.5627 mm;
# approach from the ring's tip, r_b sin 0.35 - sqrt(205^2 - 197.26827^2) = 72.0085 - 55.7691 = 16.2394 mm;
# path 27.8021 mm over p_b = pi 5 cos 0.35 = 14.75565 mm: eps_alpha = 1.88416.
def test_internal_contact_ratio_seed001():
    m, a = 5e-3, 0.35
    r_a, r_b = 52.5e-3, 210e-3
    recess = math.sqrt(57.5e-3 ** 2 - (r_a * math.cos(a)) ** 2) - r_a * math.sin(a)
    approach = r_b * math.sin(a) - math.sqrt(205e-3 ** 2 - (r_b * math.cos(a)) ** 2)
    assert (recess, approach) == pytest.approx((11.5627e-3, 16.2394e-3), rel=2e-5)
    eps = (recess + approach) / (math.pi * m * math.cos(a))
    assert eps == pytest.approx(1.88416, rel=2e-5)
    assert geo.transverse_contact_ratio(m, 21, 84, a, internal=True) == pytest.approx(eps, rel=1e-12)
    g = geo.GearPair(m, 21, 84, a, internal=True)
    assert (g.ra_a, g.ra_b, g.a0, g.a) == pytest.approx((57.5e-3, 205e-3, 157.5e-3, 157.5e-3), rel=1e-14)
    assert g.contact_ratio == pytest.approx(eps, rel=1e-12)
    assert g.pitch_point == pytest.approx(approach / (math.pi * m * math.cos(a)), rel=1e-12)
    assert g.u_P == pytest.approx(r_a * math.sin(a), rel=1e-13)  # rb_a tan(a) = r_a sin(a)
    assert all(math.isnan(v) for v in (g.sw_b, g.j_t, g.j_n, g.theta_back))
    # a ring with given tip radii: 206 mm, the pinion's 57 mm
    recess = math.sqrt(57e-3 ** 2 - (r_a * math.cos(a)) ** 2) - r_a * math.sin(a)
    approach = r_b * math.sin(a) - math.sqrt(206e-3 ** 2 - (r_b * math.cos(a)) ** 2)
    eps = (recess + approach) / (math.pi * m * math.cos(a))
    assert geo.transverse_contact_ratio(m, 21, 84, a, internal=True, ra_a=57e-3, ra_b=206e-3) == pytest.approx(eps,
                                                                                                         rel=1e-12)
    assert geo.GearPair(m, 21, 84, a, ra_a=57e-3, ra_b=206e-3, internal=True).contact_ratio == pytest.approx(eps,
                                                                                                         rel=1e-12)


@pytest.mark.parametrize("kw", [{"x_a": 0.1}, {"x_b": 0.1}, {"thin_a": 1e-5}, {"thin_b": 1e-5}])
def test_internal_pair_refuses_shift_and_thinning(kw):
    with pytest.raises(NotImplementedError, match="GearPair: profile shift and thinning are for external pairs"):
        geo.GearPair(5e-3, 21, 84, 0.35, internal=True, **kw)
    with pytest.raises(NotImplementedError, match="GearPair: back-side tracking is for external pairs"):
        geo.GearPair(5e-3, 21, 84, 0.35, internal=True).back_pairs(0.0)


def test_standard_pair_at_the_reference_centre_distance():
    """No shift, no thinning, dc = 0: a = (20 + 31) 2 mm / 2 = 51 mm, alpha_w = 20 deg, pitch circles
    are the reference ones, no backlash; the back flank trails the drive flank by half a pitch,
    theta_back = (p/2) / r_a = pi / 20; the pitch point lies `approach` after the start of contact."""
    g = geo.GearPair(M, ZA, ZB, A20)
    r_a, r_b = 20e-3, 31e-3
    assert (g.a0, g.a, g.alpha_w) == pytest.approx((51e-3, 51e-3, A20), rel=1e-13)
    assert (g.rw_a, g.rw_b, g.ra_a, g.ra_b) == pytest.approx((r_a, r_b, 22e-3, 33e-3), rel=1e-13)
    assert (g.p, g.pb, g.pw) == pytest.approx((P, P * math.cos(A20), P), rel=1e-13)
    assert (g.sw_a, g.sw_b) == pytest.approx((P / 2, P / 2), rel=1e-12)
    assert abs(g.j_t) < 1e-17 and abs(g.j_n) < 1e-17
    assert g.theta_back == pytest.approx(math.pi / 20, rel=1e-12)
    assert g.period == g.mesh_period == pytest.approx(2 * math.pi / 20, rel=1e-15)
    approach, recess = path_external(22e-3, 33e-3, r_a, r_b, A20, 51e-3)
    pb = P * math.cos(A20)
    assert g.u_P == pytest.approx(r_a * math.sin(A20), rel=1e-13)
    assert g.u_B == pytest.approx(g.u_P + recess, rel=1e-13)
    assert g.u_A == pytest.approx(g.u_P - approach, rel=1e-12)
    assert g.contact_ratio == pytest.approx((approach + recess) / pb, rel=1e-12)
    assert g.pitch_point == pytest.approx(approach / pb, rel=1e-12)
    eps = g.contact_ratio
    zones = g.zones()
    assert [z[2] for z in zones] == [2, 1, 2]
    assert [z[0] for z in zones] == pytest.approx([0.0, (eps - 1) * pb, pb], rel=1e-12)
    assert [z[1] for z in zones] == pytest.approx([(eps - 1) * pb, pb, eps * pb], rel=1e-12)


def test_short_path_has_one_zone_and_gaps():
    """Tips cut to 20.8 / 31.8 mm: the path is shorter than a base pitch, one zone of one pair, and
    there are pinion angles with no pair in contact."""
    g = geo.GearPair(M, ZA, ZB, A20, ra_a=20.8e-3, ra_b=31.8e-3)
    approach, recess = path_external(20.8e-3, 31.8e-3, 20e-3, 31e-3, A20, 51e-3)
    assert approach + recess < g.pb
    assert g.zones() == [(0.0, pytest.approx(approach + recess, rel=1e-12), 1)]
    counts = {g.drive_pairs(f * g.period) for f in (0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.95)}
    assert counts == {0, 1}


def test_tips_too_short_for_a_path_of_contact():
    """Tips 19.0 / 29.5 mm, inside the pitch circles: the pinion's tip cuts the line of action at
    sqrt(19^2 - 18.794^2) = 2.79 mm from its tangency point, the gear's at 51 sin 20 - sqrt(29.5^2 -
    29.131^2) = 17.44 - 4.65 = 12.79 mm, beyond it: no path of contact, no pair ever in contact."""
    g = geo.GearPair(M, ZA, ZB, A20, ra_a=19.0e-3, ra_b=29.5e-3)
    assert g.u_B - g.u_A == pytest.approx(2.79e-3 - 12.79e-3, abs=0.01e-3)
    assert {g.drive_pairs(f * g.period) for f in (0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95)} == {0}
    assert {g.back_pairs(f * g.period) for f in (0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95)} == {0}


def test_thinned_pair_backlash():
    """Thinned 0.03 p (pinion) and 0.07 p (gear) at the reference centre distance: the circumferential
    backlash is the thickness removed, 0.1 p, and along the line of action 0.1 p cos 20; the back flank
    trails by (p/2 - 0.03 p) / r_a."""
    g = geo.GearPair(M, ZA, ZB, A20, thin_a=0.03 * P, thin_b=0.07 * P)
    assert (g.s_a, g.s_b) == pytest.approx((0.47 * P, 0.43 * P), rel=1e-13)
    assert g.j_t == pytest.approx(0.1 * P, rel=1e-11)
    assert g.j_n == pytest.approx(0.1 * P * math.cos(A20), rel=1e-11)
    assert g.theta_back == pytest.approx(0.47 * P / 20e-3, rel=1e-12)


@pytest.mark.parametrize("dc", [2e-5, -3e-4])
def test_centre_distance_change(dc):
    """Thinned 0.05 p each, centre distance a = 51 mm - dc.  cos(alpha_w) = rb_sum / a; the operating
    pitch radii split a as 20 : 31; from the base-circle thicknesses s_b = rb (s/r + 2 inv 20)
    the backlash on the line of action is j_n = p_b - s_bA - s_bB + 2 rb_sum inv(alpha_w), to first
    order 0.1 p cos 20 - 2 dc sin 20; the back flank trails by s_a/r_a + 2 (inv 20 - inv alpha_w)."""
    g = geo.GearPair(M, ZA, ZB, A20, thin_a=0.05 * P, thin_b=0.05 * P, dc=dc)
    a = 51e-3 - dc
    rb_a, rb_b = 20e-3 * math.cos(A20), 31e-3 * math.cos(A20)
    alpha_w = math.acos((rb_a + rb_b) / a)
    assert (g.a, g.alpha_w) == pytest.approx((a, alpha_w), rel=1e-13)
    assert (g.rw_a, g.rw_b) == pytest.approx((a * 20 / 51, a * 31 / 51), rel=1e-13)
    assert g.pw == pytest.approx(2 * math.pi * a / 51, rel=1e-13)
    s = 0.45 * P
    j_n = P * math.cos(A20) - rb_a * (s / 20e-3 + 2 * inv(A20)) - rb_b * (s / 31e-3 + 2 * inv(A20)) \
        + 2 * (rb_a + rb_b) * inv(alpha_w)
    assert g.j_n == pytest.approx(j_n, rel=1e-9)
    first = 0.1 * P * math.cos(A20) - 2 * dc * math.sin(A20)
    assert abs(g.j_n - first) < 0.05 * abs(2 * dc * math.sin(A20))
    assert g.j_t == pytest.approx(j_n / math.cos(alpha_w), rel=1e-9)
    assert g.theta_back == pytest.approx(s / 20e-3 + 2 * (inv(A20) - inv(alpha_w)), rel=1e-11)
    approach, recess = path_external(22e-3, 33e-3, 20e-3, 31e-3, alpha_w, a)
    assert g.u_P == pytest.approx(rb_a * math.tan(alpha_w), rel=1e-13)
    assert g.contact_ratio == pytest.approx((approach + recess) / (P * math.cos(A20)), rel=1e-11)
    assert g.pitch_point == pytest.approx(approach / (P * math.cos(A20)), rel=1e-11)


@pytest.mark.parametrize("x_a, x_b", [(0.3, 0.1), (0.5, -0.2), (0.0, 0.25)])
def test_profile_shifted_pair_is_backlash_free_at_its_centre_distance(x_a, x_b):
    """Shift x (in modules): tip r + m (1 + x), thickness p/2 + 2 x m tan 20 on the reference circle; the
    pair's own centre distance a0 = r_sum cos 20 / cos(alpha_w) with inv(alpha_w) = inv 20 +
    2 (x_a + x_b) tan 20 / (z_a + z_b), solved here by brentq; at a0 the shifted pair has no backlash."""
    g = geo.GearPair(M, ZA, ZB, A20, x_a=x_a, x_b=x_b)
    target = inv(A20) + 2 * (x_a + x_b) * math.tan(A20) / (ZA + ZB)
    alpha_w = brentq(lambda a: inv(a) - target, 0.1, 1.2, xtol=1e-15)
    assert g.alpha_w == pytest.approx(alpha_w, rel=1e-11)
    assert g.a0 == pytest.approx(51e-3 * math.cos(A20) / math.cos(alpha_w), rel=1e-12)
    assert (g.ra_a, g.ra_b) == pytest.approx((20e-3 + M * (1 + x_a), 31e-3 + M * (1 + x_b)), rel=1e-13)
    assert (g.s_a, g.s_b) == pytest.approx((P / 2 + 2 * x_a * M * math.tan(A20), P / 2 + 2 * x_b * M * math.tan(A20)),
                                           rel=1e-13)
    assert abs(g.j_t) < 1e-15 and abs(g.j_n) < 1e-15
    assert g.sw_a + g.sw_b == pytest.approx(g.pw, rel=1e-13)


def test_pair_counts_at_the_edges_of_the_zones():
    """From the start of contact (pinion angle theta_0 = (u_A - u_P) / rb_a) a fraction f of the period:
    two pairs while f <= eps - 1 (the first pair has not reached the pinion's tip), one after, both
    edges counted in contact."""
    g = geo.GearPair(M, ZA, ZB, A20)
    eps, T = g.contact_ratio, g.period
    theta_0 = (g.u_A - g.u_P) / g.rb_a
    for f, n in ((0.0, 2), (0.5 * (eps - 1), 2), (eps - 1, 2), (eps - 1 + 1e-6, 1), (0.9, 1), (1 - 1e-6, 1), (1.0, 2)):
        assert g.drive_pairs(theta_0 + f * T) == n


def test_drive_and_back_pairs_follow_the_plane_construction():
    """The pinion drawn in the plane (thinned 0.03 p, the gear 0.07 p): the pinion flanks that cross
    each line of action inside both tip circles.  The plane's pinion angle puts the middle of tooth 0
    on the line of centres, GearPair's theta_a = 0 its drive flank on the pitch point: theta_plane =
    theta_a - s_a / (2 r_a).  In drive contact at theta_a gear a lies j_n / rb_a = 0.1 p cos 20 / rb_a
    ahead of where it is in back contact against the same gear position."""
    g = geo.GearPair(M, ZA, ZB, A20, thin_a=0.03 * P, thin_b=0.07 * P)
    plane = Pair(M, ZA, ZB, A20, 22e-3, 33e-3, thin_a=0.03 * P, thin_b=0.07 * P)
    shift = 0.47 * P / (2 * 20e-3)
    T = 2 * math.pi / ZA
    for f in (0.07, 0.2, 0.33, 0.46, 0.59, 0.72, 0.85, 0.98):
        th = f * T
        assert g.drive_pairs(th) == len(plane.pinion_contacts(th - shift, +1)), f
        assert g.back_pairs(th) == len(plane.pinion_contacts(th - shift, -1)), f
        back = th - 0.1 * P * math.cos(A20) / (20e-3 * math.cos(A20))
        assert g.back_pairs_at_drive_time(th) == len(plane.pinion_contacts(back - shift, -1)), f
    for f in (0.275, 0.665):  # where the back-line count would read the drive line's direction of travel
        assert g.back_pairs(f * T) == len(plane.pinion_contacts(f * T - shift, -1)), f


def test_profile_shift_range():
    """The shifted pair's operating angle comes from Newton, which converges up to about 0.904 rad; the
    limit is 0.9 rad.  Sums of shift for 20/31 teeth at 20 deg: inv(alpha_w) = inv 20 + 2 x tan 20 / 51,
    so x = (inv(alpha_w) - inv 20) 51 / (2 tan 20) = (inv(alpha_w) - 0.0149044) * 70.0607:
    alpha_w = 0.9 rad (inv 0.9 = 1.2601582 - 0.9 = 0.3601582): x = 0.3452538 * 70.0607 = 24.1887;  alpha_w -> 0: x = -1.04421.
    Inside: exact (x = 24.18 gives inv(alpha_w) by the formula); outside: refused, naming GearPair,
    alpha, x_a + x_b and the allowed interval."""
    assert (inv(0.9) - inv(A20)) * 51 / (2 * math.tan(A20)) == pytest.approx(24.1887, abs=1e-4)
    for x in (24.18, -1.04):
        g = geo.GearPair(M, ZA, ZB, A20, x_a=x / 2, x_b=x / 2)
        assert inv(g.alpha_w) == pytest.approx(inv(A20) + 2 * x * math.tan(A20) / 51, rel=1e-10)
        assert g.a0 == pytest.approx(51e-3 * math.cos(A20) / math.cos(g.alpha_w), rel=1e-13)
    for x_a, x_b in ((-0.6, -0.5), (-1.0443, 0.0), (12.0, 12.2), (30.0, 0.0)):
        with pytest.raises(ValueError, match=r"GearPair: alpha = 0\.349.* rad with profile shift x_a \+ x_b = .* out of "
                                             r"range; allowed: .*\(0, 0\.9 rad\].* x_a \+ x_b in \(-1\.0442.*, 24\.1887"):
            geo.GearPair(M, ZA, ZB, A20, x_a=x_a, x_b=x_b)
    with pytest.raises(ValueError, match=r"x_a \+ x_b = -1\.1 is out of range"):  # the sum named: -0.6 - 0.5
        geo.GearPair(M, ZA, ZB, A20, x_a=-0.6, x_b=-0.5)
    with pytest.raises(ValueError, match="GearPair: alpha = 1.0 rad"):  # a pressure angle beyond the limit
        geo.GearPair(M, ZA, ZB, 1.0)


