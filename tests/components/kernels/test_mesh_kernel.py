"""The GearMesh composer (components/mesh/mesh.py) called directly: prepare, evaluate, update,
switches, explain and the parameter rules against values worked by hand from the block's
equations (docs/components.md, GearMesh), the involute geometry in closed form and the papers'
numbers; no FMU build, so that scripts/mutation.py can afford them for every mutant.

The pair throughout, unless a test says otherwise: 20/40 teeth, m = 3 mm, alpha = 20 deg, so
    r_a = 30 mm, r_b = 60 mm, rb = r cos(alpha) = 28.1908 / 56.3816 mm, a = 90 mm,
    p_b = pi m cos(alpha) = 8.8564 mm, tip radii r + m = 33 / 63 mm.
"""
from __future__ import annotations

import math

import pytest

from components.mesh import mesh
from components.ports import CrossCheckError, ParameterError

TWO_PI = 2.0 * math.pi
DEG = math.pi / 180.0
ALPHA = 20.0 * DEG
RB_A = 0.5 * 3e-3 * 20 * math.cos(ALPHA)  # 0.028190779 m
RB_B = 0.5 * 3e-3 * 40 * math.cos(ALPHA)  # 0.056381557 m
PB = math.pi * 3e-3 * math.cos(ALPHA)     # 0.008856394 m


def prep(**params):
    return mesh.prepare(mesh.SPEC.checked(params))


def angles(s, x, rb_a=RB_A, rb_b=RB_B, z_a=20, turns=3):
    """(phi_a, phi_b) with mesh position s (s0 = 0) and DTE x, no transmission error."""
    phi_a = TWO_PI * (turns + s) / z_a
    return phi_a, (rb_a * phi_a - x) / rb_b


def u_at(s, x, x_dot=0.0, w_a=0.0, da=0.0, rb_a=RB_A, rb_b=RB_B, z_a=20):
    """Inputs (phi_a, w_a, phi_b, w_b, da) with mesh position s, DTE x and its rate x_dot."""
    phi_a, phi_b = angles(s, x, rb_a, rb_b, z_a)
    return (phi_a, w_a, phi_b, (rb_a * w_a - x_dot) / rb_b, da)


def ev(P, u, S=None, t=0.0):
    return mesh.evaluate(P, mesh.initial(P) if S is None else S, t, u)


def memory(P, side, vd=None, vb=None):
    """The memory of a mesh whose committed side is `side` with approach speeds vd, vb."""
    S = list(mesh.initial(P))
    S[0] = side
    if vd is not None:
        S[1] = vd
    if vb is not None:
        S[2] = vb
    return tuple(S)


# -- radii, kinematics, outputs -----------------------------------------------------------------
def test_base_radii_from_the_module_or_as_given():
    """x = rb_a phi_a - rb_b phi_b, tau_a = -rb_a F, tau_b = +rb_b F (constant k = 2e8, b = 0.1 mm)."""
    P = prep()
    phi_a, phi_b = 0.3, 0.1495  # x = 0.0281908 * 0.3 - 0.0563816 * 0.1495 = 2.819e-5 m
    x = RB_A * 0.3 - RB_B * 0.1495
    y, _ = ev(P, (phi_a, 2.0, phi_b, 0.5, 0.0))
    assert y[3] == pytest.approx(x, rel=1e-12)
    assert y[4] == pytest.approx(RB_A * 2.0 - RB_B * 0.5, rel=1e-12)
    assert y[2] == 0.0 and y[6] == 0  # |x| < b/2 = 50 um: the gap
    P = prep(rb_a=0.03, rb_b=0.05, b=0.0)
    y, _ = ev(P, (0.3, 0.0, 0.1, 0.0, 0.0))
    x = 0.03 * 0.3 - 0.05 * 0.1  # 4e-3 m on the drive flank
    assert y[3] == pytest.approx(x, rel=1e-12)
    assert y[2] == pytest.approx(2e8 * x, rel=1e-12)
    assert y[0] == pytest.approx(-0.03 * 2e8 * x, rel=1e-12) and y[1] == pytest.approx(0.05 * 2e8 * x, rel=1e-12)


def test_transmission_error_harmonics_and_their_rate():
    """e = e0 + e1 sin(z phi + e_phase) + e2 sin(2 z phi + e_phase2) + e6 sin(6 z phi + e_phase6),
    e_dot = z w_a (e1 cos(.) + 2 e2 cos(.) + 6 e6 cos(.)); s = frac(z phi_a / 2 pi + s0)."""
    P = prep(b=1.0, e0=1e-6, e1=2e-6, e_phase=0.3, e2=3e-6, e_phase2=-0.4, e6=5e-7, e_phase6=1.1, s0=0.25)
    phi_a, w_a, phi_b, w_b = 0.123, 7.0, 0.05, 3.0
    z = 20 * phi_a
    e = 1e-6 + 2e-6 * math.sin(z + 0.3) + 3e-6 * math.sin(2 * z - 0.4) + 5e-7 * math.sin(6 * z + 1.1)
    e_dot = 20 * w_a * (2e-6 * math.cos(z + 0.3) + 2 * 3e-6 * math.cos(2 * z - 0.4) + 6 * 5e-7 * math.cos(6 * z + 1.1))
    y, _ = ev(P, (phi_a, w_a, phi_b, w_b, 0.0))
    assert y[3] == pytest.approx(RB_A * phi_a - RB_B * phi_b - e, rel=1e-12)
    assert y[4] == pytest.approx(RB_A * w_a - RB_B * w_b - e_dot, rel=1e-12)
    v = 20 * phi_a / TWO_PI + 0.25  # 0.6415 mesh periods
    assert y[7] == pytest.approx(v, rel=1e-12)


# -- stiffness inputs ---------------------------------------------------------------------------
def involute_eps(m, z_a, z_b, alpha):
    """External pair, full addendum: [sqrt(ra_a^2 - rb_a^2) + sqrt(ra_b^2 - rb_b^2) - a sin alpha] / p_b."""
    r_a, r_b = m * z_a / 2, m * z_b / 2
    path = (math.sqrt((r_a + m) ** 2 - (r_a * math.cos(alpha)) ** 2)
            + math.sqrt((r_b + m) ** 2 - (r_b * math.cos(alpha)) ** 2) - (r_a + r_b) * math.sin(alpha))
    return path / (math.pi * m * math.cos(alpha))


def test_rectangular_wave_switches_at_the_involute_contact_ratio():
    """eps_alpha = 0: the contact ratio of the 20/40 pair, 1.63519 (two pairs for s < 0.63519)."""
    eps = involute_eps(3e-3, 20, 40, ALPHA)
    assert eps == pytest.approx(1.6352, abs=1e-4)
    P = prep(k_model="rectangular")
    for s, k in ((eps - 1 - 1e-4, 2.5e8), (eps - 1 + 1e-4, 1.5e8), (0.1, 2.5e8), (0.9, 1.5e8)):
        assert ev(P, u_at(s, 0.0))[0][5] == k, s
    P = prep(k_model="rectangular", eps_alpha=1.3)
    assert ev(P, u_at(0.29, 0.0))[0][5] == 2.5e8 and ev(P, u_at(0.31, 0.0))[0][5] == 1.5e8


def test_contact_ratio_from_given_tip_radii():
    """ra_a = 32.5 mm, ra_b = 62.5 mm (shortened addenda): eps_alpha = [sqrt(ra_a^2 - rb_a^2) +
    sqrt(ra_b^2 - rb_b^2) - a sin(alpha)] / p_b = 1.3956, the tips the back flanks and the friction
    arms use as well."""
    eps = (math.sqrt(0.0325 ** 2 - RB_A ** 2) + math.sqrt(0.0625 ** 2 - RB_B ** 2) - 0.09 * math.sin(ALPHA)) / PB
    assert eps == pytest.approx(1.3956, abs=1e-4)
    P = prep(k_model="rectangular", ra_a=0.0325, ra_b=0.0625)
    assert ev(P, u_at(eps - 1 - 1e-4, 0.0))[0][5] == 2.5e8 and ev(P, u_at(eps - 1 + 1e-4, 0.0))[0][5] == 1.5e8
    P = prep(k_model="rectangular", ra_a=0.0325)  # ra_b = r_b + m = 63 mm
    eps = (math.sqrt(0.0325 ** 2 - RB_A ** 2) + math.sqrt(0.063 ** 2 - RB_B ** 2) - 0.09 * math.sin(ALPHA)) / PB
    assert ev(P, u_at(eps - 1 - 1e-4, 0.0))[0][5] == 2.5e8 and ev(P, u_at(eps - 1 + 1e-4, 0.0))[0][5] == 1.5e8


def test_internal_pair_contact_ratio_seed_001():
    """Seed 001's internal pair (21/84 teeth, m = 5 mm, 0.35 rad): eps_alpha = 1.884
    (components/mesh/geometry.py docstring), so the double-tooth zone ends at s = 0.884."""
    P = prep(k_model="rectangular", internal="internal", z_a=21, z_b=84, m=5e-3, alpha=0.35)
    r_a, r_b = 2.5e-3 * 21, 2.5e-3 * 84
    rb_a, rb_b = r_a * math.cos(0.35), r_b * math.cos(0.35)
    assert ev(P, u_at(0.880, 0.0, rb_a=rb_a, rb_b=rb_b, z_a=21))[0][5] == 2.5e8
    assert ev(P, u_at(0.888, 0.0, rb_a=rb_a, rb_b=rb_b, z_a=21))[0][5] == 1.5e8


def cai_shape(s, eps, eps_alpha, C_a=-20.0):
    """sum over pairs i = 0..ceil(eps)-1 of exp(C_a |(i + s - eps/2)/(1.125 eps_alpha)|^3), i + s <= eps."""
    return sum(math.exp(C_a * abs((i + s - eps / 2) / (1.125 * eps_alpha)) ** 3)
               for i in range(math.ceil(eps)) if i + s <= eps)


def test_cai_pair_1_of_table_1():
    """cai_pair = 1: eps = 2.7913, k_mean = 2.078e8 N/m (seed 004 Table 1) and eps_alpha = 2.238
    (docs/components.md, from the helix): the shape of k(s) and its mean, 3 pairs up to s = 0.7913."""
    P = prep(k_model="cai", cai_pair=1, k=1e8, eps=2.2, eps_alpha=1.5)
    ks = [ev(P, u_at((i + 0.5) / 400, 0.0))[0][5] for i in range(400)]
    assert sum(ks) / 400 == pytest.approx(2.078e8, rel=1e-4)
    k1, k2 = ev(P, u_at(0.2, 0.0))[0][5], ev(P, u_at(0.5, 0.0))[0][5]
    assert k1 / k2 == pytest.approx(cai_shape(0.2, 2.7913, 2.238) / cai_shape(0.5, 2.7913, 2.238), rel=2e-4)
    # the pair count in the meshing state: drive contact at s = 0.78 (3 pairs) and 0.80 (2)
    assert ev(P, u_at(0.78, 1e-4))[0][11] == 3 and ev(P, u_at(0.80, 1e-4))[0][11] == 2


def test_cai_pair_applies_to_the_cai_model_only():
    """cai_pair with k_model = constant or fourier leaves k = 1e8; with cai and cai_pair = 0 eps = 2.2 is used."""
    assert ev(prep(cai_pair=1, k=1e8), u_at(0.3, 0.0))[0][5] == 1e8
    assert ev(prep(k_model="fourier", cai_pair=1, k=1e8), u_at(0.3, 0.0))[0][5] == 1e8
    P = prep(k_model="cai", k=1e8, eps=2.2, eps_alpha=1.5)
    k1, k2 = ev(P, u_at(0.1, 0.0))[0][5], ev(P, u_at(0.6, 0.0))[0][5]
    assert k1 / k2 == pytest.approx(cai_shape(0.1, 2.2, 1.5) / cai_shape(0.6, 2.2, 1.5), rel=1e-12)


def test_fourier_harmonics_in_their_order():
    """k(s) = k + sum_n kc_n cos(2 pi n s) + ks_n sin(2 pi n s), each amplitude on its own harmonic."""
    amp = {"kc1": 1e7, "ks1": 2e7, "kc2": 3e6, "ks2": 4e6, "kc3": 5e6, "ks3": 6e6, "kc4": 7e6, "ks4": 8e6}
    P = prep(k_model="fourier", k=2e8, **amp)
    for s in (0.1, 0.37):
        k = 2e8 + sum(amp[f"kc{n}"] * math.cos(TWO_PI * n * s) + amp[f"ks{n}"] * math.sin(TWO_PI * n * s)
                      for n in range(1, 5))
        assert ev(P, u_at(s, 0.0))[0][5] == pytest.approx(k, rel=1e-9)


def test_table_stiffness_interpolates_between_nodes():
    """k at s_i = i/4 = 1e8, 2e8, 3e8, 4e8: s = 0.375 lies half way from 2e8 to 3e8; s = 0.875 from
    4e8 back to 1e8 (periodic)."""
    P = prep(k_model="table", k_table="1e8, 2e8, 3e8, 4e8")
    assert ev(P, u_at(0.375, 0.0))[0][5] == pytest.approx(2.5e8, rel=1e-9)
    assert ev(P, u_at(0.875, 0.0))[0][5] == pytest.approx(2.5e8, rel=1e-9)


# -- backlash and the centre distance ------------------------------------------------------------
@pytest.mark.parametrize("internal", [False, True])
def test_dynamic_backlash_seed_003(internal):
    """b_eff = b + 2 R (inv alpha' - inv alpha) sign, cos alpha' = R / (a + da), a = R / cos alpha,
    R = rb_b +- rb_a; first order b + 2 da sin(alpha) sign (seed 003 eq. 2-3)."""
    if internal:
        P = prep(internal="internal", z_b=84, b=2e-4)
        R = 0.5 * 3e-3 * (84 - 20) * math.cos(ALPHA)
        rb_b = 0.5 * 3e-3 * 84 * math.cos(ALPHA)
    else:
        P = prep(b=2e-4)
        R, rb_b = RB_A + RB_B, RB_B
    sign = -1.0 if internal else 1.0
    assert ev(P, u_at(0.3, 0.0, rb_b=rb_b))[0][9] == 2e-4
    da = 3e-5
    inv = lambda a: math.tan(a) - a
    alpha_w = math.acos(R / (R / math.cos(ALPHA) + da))
    b_eff = 2e-4 + sign * 2 * R * (inv(alpha_w) - inv(ALPHA))
    y, _ = ev(P, u_at(0.3, 0.0, da=da, rb_b=rb_b))
    assert y[9] == pytest.approx(b_eff, rel=1e-9)
    assert y[9] == pytest.approx(2e-4 + sign * 2 * da * math.sin(ALPHA), rel=1e-3)


def test_wedged_teeth_push_on_both_flanks():
    """da = -0.2 mm closes the 0.1 mm backlash (b_eff ~ 1e-4 - 2 * 2e-4 sin 20 deg < 0): at x = 1 um both
    flanks penetrate; F = k p_d - k p_b = 2 k x, side 2, state 9, k_mesh the drive k."""
    P = prep(b=1e-4, v_floor=0.01)
    y, z = ev(P, u_at(0.3, 1e-6, x_dot=0.3, da=-2e-4))
    assert y[9] < 0.0
    assert y[6] == 2 and y[11] == 9 and y[5] == 2e8
    assert y[2] == pytest.approx(2 * 2e8 * 1e-6, rel=1e-6)
    # both contacts begin now: the drive flank closes at 0.3 m/s, the back one opens (floor 0.01);
    # v_minus reports the drive flank's
    assert z[0] == 2 and z[1] == pytest.approx(0.3) and z[2] == 0.01 and y[8] == pytest.approx(0.3)


def test_explain_names_the_centre_distance_limit():
    """cos alpha' = R / (a + da) needs a + da > R: da > R - a = R (1 - 1/cos alpha) = -5.42 mm."""
    P = prep()
    R = RB_A + RB_B
    msg = mesh.explain(P, mesh.initial(P), 0.0, (0.0, 0.0, 0.0, 0.0, -6e-3))
    assert msg.startswith("input da = -0.006 m is out of range")
    assert repr(R - R / math.cos(ALPHA)) in msg and repr(R) in msg
    assert mesh.explain(P, mesh.initial(P), 0.0, (0.0, 0.0, 0.0, 0.0, -5e-3)) is None
    y, _ = ev(P, (0.0, 0.0, 0.0, 0.0, -6e-3))
    assert math.isnan(y[9])


# -- damping and contact laws ------------------------------------------------------------------
def test_viscous_damping_given_or_from_zeta():
    """F = k p + c x_dot on the drive flank, -(k p_b - c x_dot) on the back flank; c = 2 zeta
    sqrt(k_mean m_e), m_e = 1 / (rb_a^2/J_a + rb_b^2/J_b), k_mean of the rectangular wave
    k_s (2 - eps) + k_d (eps - 1) = 1.5e8 * 0.4 + 2.5e8 * 0.6 = 2.1e8 N/m."""
    p, v = 2e-5, 0.01
    P = prep(c=1500.0, zeta=0.3, J_a=1e-3, J_b=4e-3)
    assert ev(P, u_at(0.3, 5e-5 + p, v))[0][2] == pytest.approx(2e8 * p + 1500 * v, rel=1e-12)
    assert ev(P, u_at(0.3, -5e-5 - p, -v))[0][2] == pytest.approx(-(2e8 * p + 1500 * v), rel=1e-12)
    m_e = 1.0 / (RB_A ** 2 / 1e-3 + RB_B ** 2 / 4e-3)
    c = 2 * 0.1 * math.sqrt(2.1e8 * m_e)
    P = prep(k_model="rectangular", eps_alpha=1.6, zeta=0.1, J_a=1e-3, J_b=4e-3)
    assert ev(P, u_at(0.7, 5e-5 + p, v))[0][2] == pytest.approx(1.5e8 * p + c * v, rel=1e-9)
    assert ev(prep(), u_at(0.3, 5e-5 + p, v))[0][2] == pytest.approx(2e8 * p, rel=1e-12)  # c = zeta = 0


def test_clip_keeps_the_viscous_contact_from_pulling():
    """k p + c x_dot = 2e8 * 1e-5 - 1e4 * 0.5 = -3000 N: clipped to 0, or -3000 with clip off."""
    u = u_at(0.3, 5e-5 + 1e-5, -0.5)
    assert ev(prep(c=1e4), u)[0][2] == 0.0
    assert ev(prep(c=1e4, clip="off"), u)[0][2] == pytest.approx(-3000.0, rel=1e-9)
    ub = u_at(0.3, -5e-5 - 1e-5, 0.5)  # the back flank opening as fast
    assert ev(prep(c=1e4), ub)[0][2] == 0.0
    assert ev(prep(c=1e4, clip="off"), ub)[0][2] == pytest.approx(3000.0, rel=1e-9)
    # in the gap (1 um from either flank) no flank pushes however fast it closes: k p + c v would be
    # -2e8 * 1e-6 + 1e4 * 0.5 = 4800 N
    for clip in ("on", "off"):
        assert ev(prep(c=1e4, clip=clip), u_at(0.3, 4.9e-5, 0.5))[0][2] == 0.0
        assert ev(prep(c=1e4, clip=clip), u_at(0.3, -4.9e-5, -0.5))[0][2] == 0.0


def test_hunt_crossley_uses_the_penetration_rate_on_both_flanks():
    """F = k p (1 + 3/2 gamma p_dot), p_dot = +x_dot (drive) or -x_dot (back), seed 004 eq. (4):
    2e8 * 1e-5 * (1 + 1.5 * 0.2 * 0.5) = 2300 N."""
    P = prep(contact="hunt_crossley", gamma=0.2)
    assert ev(P, u_at(0.3, 6e-5, 0.5))[0][2] == pytest.approx(2300.0, rel=1e-12)
    assert ev(P, u_at(0.3, -6e-5, -0.5))[0][2] == pytest.approx(-2300.0, rel=1e-12)
    assert ev(P, u_at(0.3, -6e-5, 0.5))[0][2] == pytest.approx(-1700.0, rel=1e-12)  # opening: 1 - 0.15


def test_johnson_force_with_the_approach_speed_memory():
    """F = k p (1 + chi p_dot / v_minus), chi = 3 (1 - ce^2)/4 = 0.27 for ce = 0.8 (ce_form 0, seed 001).
    A contact that begins now takes v_minus = max(p_dot, v_floor): F = k p (1 + chi) = 2540 N at
    p = 1e-5; a contact already held keeps its committed speed."""
    P = prep(contact="johnson", ce=0.8, ce_form="lankarani", v_floor=0.002)
    y, z = ev(P, u_at(0.3, 6e-5, 0.4))
    assert y[2] == pytest.approx(2e8 * 1e-5 * 1.27, rel=1e-12)
    assert y[8] == pytest.approx(0.4, rel=1e-12) and z[1] == pytest.approx(0.4, rel=1e-12)
    y, z = ev(P, u_at(0.3, 6e-5, 0.001))  # slower than the floor: v_minus = 0.002
    assert y[2] == pytest.approx(2e3 * (1 + 0.27 * 0.5), rel=1e-12) and y[8] == 0.002
    y, _ = ev(P, u_at(0.3, 6e-5, 0.1), S=memory(P, 1, vd=0.4))  # held: v_minus stays 0.4
    assert y[2] == pytest.approx(2e3 * (1 + 0.27 * 0.25), rel=1e-12) and y[8] == 0.4
    y, z = ev(P, u_at(0.3, -6e-5, -0.1), S=memory(P, -1, vb=0.5))  # back flank, closing at 0.1
    assert y[2] == pytest.approx(-2e3 * (1 + 0.27 * 0.2), rel=1e-12) and y[8] == 0.5
    assert mesh.initial(P)[1] == 0.002 and mesh.initial(P)[2] == 0.002
    u = u_at(0.3, 6e-5, 0.4)
    y, z = ev(P, u)
    S = mesh.update(P, mesh.initial(P), 0.0, 1e-5, u, y, z)  # committed: the next step holds 0.4
    assert S[0] == 1 and S[1] == pytest.approx(0.4) and S[2] == 0.002
    assert ev(P, u_at(0.3, 6e-5, 0.1), S)[0][2] == pytest.approx(2e3 * (1 + 0.27 * 0.25), rel=1e-12)
    u = u_at(0.3, -6e-5, -0.3)
    S = mesh.update(P, S, 1e-5, 1e-5, u, *ev(P, u, S))  # now the back flank's contact begins at 0.3
    assert S[0] == -1 and S[2] == pytest.approx(0.3)
    # ce = 1: chi = 0 in both forms, the elastic force alone
    assert ev(prep(contact="johnson", ce=1.0), u_at(0.3, 6e-5, 0.4))[0][2] == pytest.approx(2e3, rel=1e-12)


def test_lumped_damper_acts_in_the_gap_too():
    """damping = always: F = k f(x) + c x_dot, f the dead zone (Kahraman & Singh)."""
    P = prep(damping="always", clip="off", c=200.0)
    assert ev(P, u_at(0.3, 1e-5, 0.3))[0][2] == pytest.approx(60.0, rel=1e-12)
    assert ev(P, u_at(0.3, 6e-5, 0.3))[0][2] == pytest.approx(2e3 + 60.0, rel=1e-12)
    assert ev(P, u_at(0.3, -6e-5, 0.3))[0][2] == pytest.approx(-2e3 + 60.0, rel=1e-12)


# -- the back flanks: seed 002's mirror ---------------------------------------------------------
def back_offset(thin_a=0.0, ra_b=0.063):
    """2 s_P + theta_back z_a / (2 pi): s_P = (u_P - u_A)/p_b with u_P = rb_a tan(alpha), u_A = a sin(alpha)
    - sqrt(ra_b^2 - rb_b^2); theta_back = (p/2 - thin_a)/r_a on the reference circle (a = 90 mm, no
    shift), so theta_back z_a / (2 pi) = 1/2 - thin_a / p."""
    u_A = 0.09 * math.sin(ALPHA) - math.sqrt(ra_b ** 2 - RB_B ** 2)
    s_P = (RB_A * math.tan(ALPHA) - u_A) / PB
    return 2 * s_P + 0.5 - thin_a / (math.pi * 3e-3)


@pytest.mark.parametrize("thin_a, ra_b", [(0.0, 0.0), (2e-4, 0.0), (0.0, 0.0625)])
def test_mirrored_back_flank_stiffness(thin_a, ra_b):
    """k_back = 1: on the back flank k = k(s*), s* = frac(offset - s); rectangular wave with
    eps_alpha = 1.5: k_d for s* < 0.5.  The meshing state counts the pairs at s* too."""
    offset = back_offset(thin_a, ra_b or 0.063)
    P = prep(k_model="rectangular", eps_alpha=1.5, k_back="mirror", thin_a=thin_a, ra_b=ra_b)
    hits = set()
    for i in range(20):
        s = (i + 0.5) / 20
        sb = (offset - s) % 1.0
        if min(abs(sb - 0.5), sb, 1 - sb) < 0.01:
            continue
        k_b = 2.5e8 if sb < 0.5 else 1.5e8
        y, _ = ev(P, u_at(s, -5e-5 - 1e-5))
        assert y[5] == k_b and y[2] == pytest.approx(-k_b * 1e-5, rel=1e-9), s
        assert y[11] == (-2 if sb < 0.5 else -1) and y[6] == -1
        y, _ = ev(P, u_at(s, 5e-5 + 1e-5))  # the drive flank keeps k(s)
        assert y[5] == (2.5e8 if s < 0.5 else 1.5e8) and y[11] == (2 if s < 0.5 else 1)
        hits.add(k_b)
    assert hits == {1.5e8, 2.5e8}


@pytest.mark.parametrize("mu_model", ["off", "constant"])
def test_same_back_flank_stiffness_without_the_mirror(mu_model):
    """k_back = 0 (seed 004): the back flank sees k(s) itself, and the meshing state counts the pairs of
    that zone, with friction (which places its pairs at s*) as without."""
    P = prep(k_model="rectangular", eps_alpha=1.5, mu_model=mu_model)
    for s in (0.2, 0.4, 0.7, 0.9):  # s* = frac(2.2135 - s) = 0.0135, 0.8135, 0.5135, 0.3135
        y, _ = ev(P, u_at(s, -6e-5))
        assert y[5] == (2.5e8 if s < 0.5 else 1.5e8) and y[11] == (-2 if s < 0.5 else -1), s


# -- tooth friction ------------------------------------------------------------------------------
# the friction geometry of the pair: u_A = a sin(alpha) - sqrt(ra_b^2 - rb_b^2) = 2.6727 mm,
# u_B = sqrt(ra_a^2 - rb_a^2) = 17.1546 mm, L = a sin(alpha) = 30.7818 mm
U_A = 0.09 * math.sin(ALPHA) - math.sqrt(0.063 ** 2 - RB_B ** 2)
U_B = math.sqrt(0.033 ** 2 - RB_A ** 2)
L = 0.09 * math.sin(ALPHA)


def friction_hand(mu_of, F, s, w_a, w_b):
    """T_fa = -sum mu F/n rho_a, T_fb = +sum mu F/n rho_b over the n pairs at rho_a = u_A + (s + j) p_b <= u_B."""
    rhos = [U_A + (s + j) * PB for j in range(3) if U_A + (s + j) * PB <= U_B]
    ta = tb = 0.0
    for r in rhos:
        mu = mu_of(w_a * r - w_b * (L - r), 0.5 * (w_a * r + w_b * (L - r)))
        ta -= mu * F / len(rhos) * r
        tb += mu * F / len(rhos) * (L - r)
    return ta, tb, len(rhos)


@pytest.mark.parametrize("s", [0.2, 0.8])  # two pairs at s = 0.2 (s < eps - 1 = 0.635), one at 0.8
def test_constant_friction_on_the_drive_flank(s):
    """mu = 0.05 sgn(v_s), v_s = w_a rho_a - w_b rho_b (seed 000 5.2); tau_a = -rb_a F + T_fa."""
    P = prep(mu_model="constant", mu0=0.05)
    w_a = 100.0
    w_b = RB_A * w_a / RB_B
    y, z = ev(P, u_at(s, 6e-5, 0.0, w_a=w_a))
    ta, tb, n = friction_hand(lambda vs, vr: 0.05 * math.copysign(1.0, vs) if vs else 0.0, 2e3, s, w_a, w_b)
    assert n == (2 if s < 0.5 else 1)
    assert y[0] == pytest.approx(-RB_A * 2e3 + ta, rel=1e-9) and y[1] == pytest.approx(RB_B * 2e3 + tb, rel=1e-9)
    assert (z[3], z[4]) == pytest.approx((ta, tb), rel=1e-9)


@pytest.mark.parametrize("s, clipped", [(0.2, True), (0.9, False)])
def test_dowson_friction_on_the_drive_flank(s, clipped):
    """mu = clip(kappa v_s / |v_r|, +-mu_max) with kappa = 0.3, mu_max = 0.08, mu0 = 0.05 (unused by law 2),
    w_a = 100, w_b = 50 rad/s: at s = 0.2 the two pairs slide fast enough to clip (|mu| 0.3 * 0.99 and
    0.3 * 0.38 > 0.08), at s = 0.9 the one pair has mu = 0.3 * 0.057 / 1.035 = 0.0165."""
    P = prep(mu_model="dowson", kappa=0.3, mu_max=0.08, mu0=0.05)

    def mu(vs, vr):
        return max(-0.08, min(0.08, 0.3 * vs / abs(vr)))
    seen = []

    def mu_seen(vs, vr):
        seen.append(abs(0.3 * vs / vr) > 0.08)
        return mu(vs, vr)
    y, _z = ev(P, u_at(s, 6e-5, 0.0, w_a=100.0))
    ta, tb, _n = friction_hand(mu_seen, 2e3, s, 100.0, 50.0)
    assert all(seen) if clipped else not any(seen)
    assert y[0] == pytest.approx(-RB_A * 2e3 + ta, rel=1e-9) and y[1] == pytest.approx(RB_B * 2e3 + tb, rel=1e-9)


def test_dowson_friction_on_the_back_flank_at_the_mirrored_position():
    """mu = clip(0.3 v_s / |v_r|, +-0.08); on the back flank the pairs sit at s* = frac(offset - s)
    (k_back = 0 keeps k(s)); at s = 0.5 s* = 0.7135: one pair, rho_a = u_A + s* p_b."""
    P = prep(mu_model="dowson", kappa=0.3, mu_max=0.08)
    w_a, w_b = 100.0, 45.0

    def mu(vs, vr):
        return max(-0.08, min(0.08, 0.3 * vs / abs(vr)))
    sb = back_offset() - 0.5 - 1.0
    y, _ = ev(P, u_at(0.5, -6e-5, 0.0, w_a=w_a) [:3] + (w_b, 0.0))
    ta, tb, n = friction_hand(mu, 2e3, sb, w_a, w_b)
    assert n == 1
    assert y[0] == pytest.approx(RB_A * 2e3 + ta, rel=1e-9) and y[1] == pytest.approx(-RB_B * 2e3 + tb, rel=1e-9)


def test_no_friction_in_the_gap_and_when_off():
    P = prep(mu_model="constant")
    y, z = ev(P, u_at(0.3, 0.0, 0.0, w_a=100.0))
    assert y[0] == 0.0 and y[1] == 0.0 and z[3] == 0.0 and z[4] == 0.0
    y, z = ev(prep(), u_at(0.3, 6e-5, 0.0, w_a=100.0))
    assert y[0] == pytest.approx(-RB_A * 2e3, rel=1e-12) and z[3] == 0.0


# -- memory: work integrals and contact counts ---------------------------------------------------
def test_work_of_friction_and_damping_held_over_a_step():
    """E_fric -= T_fa0 (phi_a1 - phi_a0) + T_fb0 (phi_b1 - phi_b0); E_damp += F_damp0 (x1 - x0) with
    F_damp0 = F - k p = c x_dot at the first evaluation; E_diss = E_fric + E_damp."""
    P = prep(mu_model="constant", c=300.0)
    w_a = 100.0
    u0 = u_at(0.8, 6e-5, 0.02, w_a=w_a)
    y0, z0 = ev(P, u0)
    assert y0[10] == 0.0 and y0[12] == 0.0
    assert z0[5] == pytest.approx(300.0 * 0.02, rel=1e-9)
    S1 = mesh.update(P, mesh.initial(P), 0.0, 1e-5, u0, y0, z0)
    u1 = u_at(0.81, 6.1e-5, 0.02, w_a=w_a)
    y1, z1 = ev(P, u1, S1)
    E_fric = -(z0[3] * (u1[0] - u0[0]) + z0[4] * (u1[2] - u0[2]))
    E_damp = 300.0 * 0.02 * (y1[3] - y0[3])
    assert E_fric > 0.0
    assert y1[10] == pytest.approx(E_fric, rel=1e-9) and y1[12] == pytest.approx(E_fric + E_damp, rel=1e-9)
    assert z1[6] == pytest.approx(E_damp, rel=1e-9)
    S2 = mesh.update(P, S1, 1e-5, 1e-5, u1, y1, z1)
    assert S2[3] == y1[10] and S2[4] == z1[6]
    # the teeth part (1 um into the gap): no force, no damping force held, no friction
    u2 = u_at(0.82, 4.9e-5, 0.02, w_a=w_a)
    y2, z2 = ev(P, u2, S2)
    assert y2[2] == 0.0 and z2[3] == 0.0 and z2[4] == 0.0 and z2[5] == 0.0
    S3 = mesh.update(P, S2, 2e-5, 1e-5, u2, y2, z2)
    y3, _z3 = ev(P, u_at(0.83, 4.8e-5, 0.02, w_a=w_a), S3)
    assert y3[10] == y2[10] and y3[12] == y2[12]  # nothing held, no work in the gap


def test_damping_part_on_the_back_flank():
    """F_damp = F - elastic, elastic = k p_d - k p_b: on the back flank F = -(k p_b + c v), so F_damp = -c v."""
    P = prep(c=300.0)
    y, z = ev(P, u_at(0.3, -6e-5, -0.02))
    assert y[2] == pytest.approx(-(2e8 * 1e-5 + 300.0 * 0.02), rel=1e-12)
    assert z[5] == pytest.approx(-300.0 * 0.02, rel=1e-9)


def test_contacts_counted_at_the_committed_steps():
    """gap, drive x3, gap, back x1, gap with n_resolve = 2: two impacts; the back contact lasted one
    step (< 2), so one short contact; the outputs show the counts committed before the step."""
    P = prep(n_resolve=2)
    assert mesh.has_memory(P) and mesh.start(P, mesh.initial(P), 0.0, None) == mesh.initial(P)
    S = mesh.initial(P)
    t = 0.0
    for x, side in ((0.0, 0), (6e-5, 1), (6.5e-5, 1), (6e-5, 1), (0.0, 0), (-6e-5, -1), (0.0, 0)):
        u = u_at(0.3, x, 0.0)
        y, z = ev(P, u, S, t)
        assert y[6] == side
        S = mesh.update(P, S, t, 1e-5, u, y, z)
        t += 1e-5
        assert S[0] == side and S[5] == 1.0 and S[6] == u[0] and S[7] == u[2] and S[10] == y[3]
    assert (S[13], S[14]) == (2.0, 1.0)
    y, _ = ev(P, u_at(0.3, 0.0), S)
    assert (y[13], y[14]) == (2, 1)


# -- switching functions -------------------------------------------------------------------------
def test_switches_of_a_rectangular_viscous_mesh():
    """(p_d, p_b, clip_d, clip_b, sin(pi (v - 0)), sin(pi (v - 0.6)) on the drive side, the same at the
    back flank's v* = offset - v on the back side; 1 where the committed side is not in contact."""
    P = prep(k_model="rectangular", eps_alpha=1.6, c=1e3, k_back="mirror")
    u = u_at(0.3, 6e-5, 0.01)
    v = 3.3  # turns + s
    d = mesh.switches(P, memory(P, 1), 0.0, u)
    assert d[0] == pytest.approx(1e-5, rel=1e-6) and d[1] == pytest.approx(-1.1e-4, rel=1e-6)
    assert d[2] == pytest.approx(2.5e8 * 1e-5 + 1e3 * 0.01, rel=1e-6) and d[3] == 1.0
    assert d[4] == pytest.approx(math.sin(math.pi * v), rel=1e-9)
    assert d[5] == pytest.approx(math.sin(math.pi * (v - 0.6)), rel=1e-9)
    assert d[6] == 1.0 and d[7] == 1.0
    ub = u_at(0.3, -6e-5, 0.01)
    vb = back_offset() - v
    kb = 2.5e8 if (vb % 1.0) < 0.6 else 1.5e8
    d = mesh.switches(P, memory(P, -1), 0.0, ub)
    assert d[2] == 1.0 and d[3] == pytest.approx(kb * 1e-5 - 1e3 * 0.01, rel=1e-6)
    assert d[4] == 1.0 and d[5] == 1.0
    assert d[6] == pytest.approx(math.sin(math.pi * vb), rel=1e-9)
    assert d[7] == pytest.approx(math.sin(math.pi * (vb - 0.6)), rel=1e-9)
    d = mesh.switches(P, memory(P, 2), 0.0, u)  # wedged: both flanks count
    assert d[2] != 1.0 and d[3] != 1.0 and d[4] != 1.0 and d[6] != 1.0


def test_switches_without_mirror_clip_or_breakpoints():
    """k_back = 0: the back flank's breakpoints at v itself; clip off or damping always: no clip
    surface; constant k: no breakpoint; Johnson: 1 + chi p_dot / v_minus, Hunt-Crossley 1 + 1.5 gamma p_dot."""
    for mu_model in ("off", "dowson"):  # friction places its pairs at s*, the stiffness stays at s
        P = prep(k_model="rectangular", eps_alpha=1.6, c=1e3, mu_model=mu_model)
        d = mesh.switches(P, memory(P, -1), 0.0, u_at(0.3, -6e-5, 0.01))
        assert d[6] == pytest.approx(math.sin(math.pi * 3.3), rel=1e-9)
        assert d[7] == pytest.approx(math.sin(math.pi * 2.7), rel=1e-9)
        assert d[3] == pytest.approx(2.5e8 * 1e-5 - 10.0, rel=1e-6)  # k(0.3) = k_d; k(s* = 0.91) would be k_s
        d = mesh.switches(P, memory(P, 0), 0.0, u_at(0.3, 0.0, 0.01))  # gap committed: no clip, no breakpoint
        assert d[2:] == (1.0,) * 6
    P = prep(c=1e3, clip="off")
    assert mesh.switches(P, memory(P, 2), 0.0, u_at(0.3, 6e-5, 0.01))[2:] == (1.0,) * 6
    P = prep(c=1e3, clip="off", damping="always")
    assert mesh.switches(P, memory(P, 1), 0.0, u_at(0.3, 6e-5, 0.01))[2] == 1.0
    P = prep(contact="johnson", ce=0.8, ce_form="lankarani")
    d = mesh.switches(P, memory(P, 2, vd=0.5, vb=0.25), 0.0, u_at(0.3, 6e-5, 0.01))
    assert d[2] == pytest.approx(1 + 0.27 * 0.01 / 0.5, rel=1e-12)
    assert d[3] == pytest.approx(1 - 0.27 * 0.01 / 0.25, rel=1e-12)
    P = prep(contact="hunt_crossley", gamma=0.4)
    d = mesh.switches(P, memory(P, 2), 0.0, u_at(0.3, 6e-5, 0.01))
    assert d[2] == pytest.approx(1 + 1.5 * 0.4 * 0.01, rel=1e-12) and d[3] == pytest.approx(1 - 0.006, rel=1e-12)
    assert [n for n, _ in mesh.SWITCHES] == ["drive_contact", "back_contact", "drive_clip", "back_clip",
                                             "drive_stiffness_1", "drive_stiffness_2", "back_stiffness_1",
                                             "back_stiffness_2"]
    assert all(direction == 0 for _, direction in mesh.SWITCHES)


def test_switches_of_a_table_and_of_the_dynamic_backlash():
    """A table of N = 3 values kinks at s = j/3: sin(3 pi v), v = 3.2 (sin(9.6 pi) = -0.951); da widens
    the gap the contact surfaces see."""
    P = prep(k_model="table", k_table="1e8, 2e8, 3e8", b=1e-4)
    d = mesh.switches(P, memory(P, 1), 0.0, u_at(0.2, 6e-5, 0.0, da=1e-5))
    b_eff = ev(P, u_at(0.2, 0.0, da=1e-5))[0][9]
    assert b_eff == pytest.approx(1e-4 + 2e-5 * math.sin(ALPHA), rel=1e-3)
    assert d[0] == pytest.approx(6e-5 - b_eff / 2, rel=1e-9)
    assert d[4] == pytest.approx(math.sin(3 * math.pi * 3.2), rel=1e-9) and d[5] == 1.0
    assert d[4] == pytest.approx(-0.9511, abs=1e-4)


# -- parameter rules -----------------------------------------------------------------------------
def refused(params, name, *texts):
    with pytest.raises(CrossCheckError) as e:
        mesh.SPEC.checked(params)
    msg = str(e.value)
    assert e.value.name == name and msg.startswith(f"GearMesh: parameter {name} ="), msg
    for t in texts:
        assert t in msg, (t, msg)


@pytest.mark.parametrize("eps_alpha, ok", [(1.0, True), (1.999, True), (2.0, False), (0.999, False)])
def test_rectangular_wave_needs_one_to_two_pairs(eps_alpha, ok):
    params = {"k_model": "rectangular", "eps_alpha": eps_alpha}
    if ok:
        mesh.SPEC.checked(params)
    else:
        refused(params, "eps_alpha", "[1, 2)", f"eps_alpha in use {eps_alpha!r}")


def test_rectangular_rule_reads_the_involute_contact_ratio():
    """eps_alpha = 0: 12/12 teeth at 20 deg have eps in [1, 2); 100/100 teeth at 15 deg have 2.27,
    more than the wave's two pairs: refused with the ratio in use."""
    assert 1.0 <= involute_eps(3e-3, 12, 12, ALPHA) < 2.0
    mesh.SPEC.checked({"k_model": "rectangular", "z_a": 12, "z_b": 12})
    eps = involute_eps(3e-3, 100, 100, 15 * DEG)
    assert eps == pytest.approx(2.27, abs=0.01)
    refused({"k_model": "rectangular", "z_a": 100, "z_b": 100, "alpha": 15 * DEG}, "eps_alpha", f"in use {eps:.6}")


@pytest.mark.parametrize("params, name, text", [
    ({"eps": 1.0, "eps_alpha": 1.0}, "eps", "(1, 3)"),
    ({"eps": 3.0, "eps_alpha": 1.5}, "eps", "(1, 3)"),
    ({"eps": 0.5, "eps_alpha": 0.5}, "eps", "(1, 3)"),
    ({"eps": 3.5, "eps_alpha": 1.5}, "eps", "(1, 3)"),
    ({"eps": 2.5, "eps_alpha": 0.99}, "eps_alpha", "[1, eps] with eps = 2.5"),
    ({"eps": 2.5, "eps_alpha": 2.51}, "eps_alpha", "eps_alpha in use 2.51"),
    ({"eps": 2.5, "eps_alpha": 1.5, "C_a": 0.01}, "C_a", "(-inf, 0]"),
])
def test_cai_ranges(params, name, text):
    refused(dict(k_model="cai", **params), name, text)


@pytest.mark.parametrize("params", [{"eps": 1.001, "eps_alpha": 1.0}, {"eps": 2.999, "eps_alpha": 2.999},
                                    {"eps": 2.5, "eps_alpha": 1.0, "C_a": 0.0}])
def test_cai_edges_accepted(params):
    mesh.SPEC.checked(dict(k_model="cai", **params))


def test_cai_rule_reads_the_table_1_pair():
    """cai_pair = 3 brings eps = 2.7565, eps_alpha 2.304: valid although eps = 5 is given."""
    mesh.SPEC.checked({"k_model": "cai", "cai_pair": 3, "eps": 5.0, "eps_alpha": 0.5})


@pytest.mark.parametrize("table, text", [("1e8, abc", "numbers separated"), ("1e8", "at least two"),
                                         ("1e8, 1e999", "finite"),  # 1e999 reads as inf
                                         ("1e8, 0", "at least two"), ("1e8, -2e8", "at least two")])
def test_table_rule(table, text):
    refused({"k_model": "table", "k_table": table}, "k_table", text)


def test_table_of_two_positive_values_accepted():
    mesh.SPEC.checked({"k_model": "table", "k_table": "1e8, 1"})


def test_fourier_stiffness_must_stay_positive():
    """k = 1e8 (1 + cos 2 pi s) touches 0 at s = 1/2: refused naming the harmonics; 0.999e8 stays > 0."""
    refused({"k_model": "fourier", "k": 1e8, "kc1": 1e8}, "kc1", "lowest now 0.0 N/m", "ks4")
    mesh.SPEC.checked({"k_model": "fourier", "k": 1e8, "kc1": 0.999e8})
    mesh.SPEC.checked({"k_model": "fourier", "k": 1e8, "kc1": 1e8 - 0.5})  # lowest k(1/2) = 0.5 N/m, still > 0
    refused({"k_model": "fourier", "k": 1e8, "ks4": -1.2e8}, "kc1", "k(s) > 0")


@pytest.mark.parametrize("params, name", [
    ({"k_back": 1, "ra_a": RB_A}, "ra_a"),  # the tip on the base circle: no involute flank
    ({"mu_model": 1, "ra_b": RB_B * 0.99}, "ra_b"),
    ({"ra_a": 0.025}, "ra_a"),  # eps_alpha = 0 reads the tips too
    ({"rb_a": 0.03, "k_back": 1, "ra_a": 0.0299}, "ra_a"),  # the base radius in use
])
def test_tips_above_the_base_circles(params, name):
    refused(params, name, "above the base radius")


def test_a_tip_inside_the_base_circle_is_named_before_the_stiffness_reads_it():
    """k_model 2 takes the contact ratio from the tips (eps_alpha = 0): a tip radius below the base
    radius used to reach sqrt(ra^2 - rb^2) in the stiffness rule as 'math domain error'."""
    with pytest.raises(CrossCheckError) as e:
        mesh.SPEC.checked({"k_model": 2, "ra_a": 1e-6})
    assert e.value.name == "ra_a" and "above the base radius" in str(e.value)


def test_tips_unchecked_where_nothing_reads_them():
    mesh.SPEC.checked({"eps_alpha": 1.5, "ra_a": 0.02})
    mesh.SPEC.checked({"k_back": 1, "ra_a": RB_A * 1.001, "ra_b": RB_B * 1.001})


@pytest.mark.parametrize("params, name, text", [
    ({"internal": 1, "z_b": 20}, "z_b", "z_b > z_a"),
    ({"internal": 1, "z_b": 15}, "z_b", "z_b > z_a"),  # a ring smaller than its pinion
    ({"zeta": 0.1, "J_b": 1e-3}, "J_a", "(0, inf) kg.m2"),
    ({"zeta": 0.1, "J_a": 1e-3}, "J_b", "(0, inf) kg.m2"),
    ({"mu_model": 2, "internal": 1, "z_b": 84}, "mu_model", "0 for an internal pair"),
    ({"k_back": 1, "internal": 1, "z_b": 84}, "k_back", "0 for an internal pair"),
    ({"damping": 1, "contact": 1, "clip": 0}, "damping", "'contact' (0) unless"),
    ({"damping": 1, "clip": 1}, "clip", "'off' (0)"),
])
def test_rules_between_parameters(params, name, text):
    refused(params, name, text)


@pytest.mark.parametrize("params", [{"internal": 1, "z_b": 21}, {"zeta": 0.1, "c": 0.5}, {"zeta": 0.1, "J_a": 1, "J_b": 1},
                                    {"damping": 1, "clip": 0}, {"mu_model": 1}, {"k_back": 1},
                                    {"eps_alpha": 2.5}, {"C_a": 1.0}, {"eps": 5.0}, {"k_table": "x"}])
def test_rules_accept_what_fits(params):
    """... and a stiffness model's rules leave the other models alone (constant k here)."""
    mesh.SPEC.checked(params)


# -- the declared ranges: each parameter's physical limit, refused just outside ------------------
# (name, a value just outside, the range the message must state).  Why these limits: tooth counts
# are whole teeth (>= 1); module, stiffnesses, restitution and the Johnson floor are divisors or
# magnitudes that must be > 0; the pressure angle of an involute lies strictly between 0 and 90 deg;
# radii, backlash, damping, inertias, thinning and friction coefficients are sizes (>= 0, 0 meaning
# "from the geometry" or "off" where the docs say so); s0 is a place in one mesh period [0, 1);
# seed 004's Table 1 has pairs 1..5 (0: none); a contact lasts at least one step.
RANGES = [
    ("z_a", 0, "[1, +inf) 1"), ("z_b", 0, "[1, +inf) 1"), ("m", 0.0, "(0.0, +inf) m"),
    ("alpha", 0.0, "(0.0, 1.5707963267948966) rad"), ("alpha", math.pi / 2, "(0.0, 1.5707963267948966) rad"),
    ("rb_a", -1e-9, "[0.0, +inf) m"), ("rb_b", -1e-9, "[0.0, +inf) m"), ("b", -1e-12, "[0.0, +inf) m"),
    ("k", 0.0, "(0.0, +inf) N/m"), ("k_s", 0.0, "(0.0, +inf) N/m"), ("k_d", 0.0, "(0.0, +inf) N/m"),
    ("eps_alpha", -1e-9, "[0.0, +inf) 1"), ("eps", -1e-9, "[0.0, +inf) 1"), ("k_p", -1.0, "[0.0, +inf) N/m"),
    ("cai_pair", 6, "[0, 5] 1"), ("cai_pair", -1, "[0, 5] 1"), ("s0", 1.0, "[0.0, 1.0) 1"),
    ("s0", -1e-9, "[0.0, 1.0) 1"), ("ce", 0.0, "(0.0, 1.0] 1"), ("ce", 1.0 + 1e-9, "(0.0, 1.0] 1"),
    ("n_resolve", 0, "[1, +inf) 1"), ("v_floor", 0.0, "(0.0, +inf) m/s"), ("c", -1e-9, "[0.0, +inf) N.s/m"),
    ("zeta", -1e-9, "[0.0, +inf) 1"), ("J_a", -1e-9, "[0.0, +inf) kg.m2"), ("J_b", -1e-9, "[0.0, +inf) kg.m2"),
    ("gamma", -1e-9, "[0.0, +inf) s/m"), ("ra_a", -1e-9, "[0.0, +inf) m"), ("ra_b", -1e-9, "[0.0, +inf) m"),
    ("thin_a", -1e-9, "[0.0, +inf) m"), ("mu0", -1e-9, "[0.0, +inf) 1"), ("mu_max", -1e-9, "[0.0, +inf) 1"),
    ("kappa", -1e-9, "[0.0, +inf) 1"),
    ("internal", 2, "'external' (0) or 'internal' (1)"),
    ("k_model", 5, "'constant' (0) or 'rectangular' (1) or 'cai' (2) or 'fourier' (3) or 'table' (4)"),
    ("contact", 4, "'viscous' (0) or 'hunt_crossley' (1) or 'johnson' (2) or 'elasto_backlash' (3)"),
    ("damping", 2, "'contact' (0) or 'always' (1)"), ("clip", 2, "'off' (0) or 'on' (1)"),
    ("ce_form", 2, "'lankarani' (0) or 'exact' (1)"), ("k_back", 2, "'same' (0) or 'mirror' (1)"),
    ("mu_model", 3, "'off' (0) or 'constant' (1) or 'dowson' (2)"),
]


@pytest.mark.parametrize("name, value, allowed", RANGES)
def test_each_parameter_is_refused_outside_its_range(name, value, allowed):
    with pytest.raises(ParameterError) as e:
        mesh.SPEC.checked({name: value})
    assert str(e.value) == f"GearMesh: parameter {name} = {value!r} is out of range; allowed: {allowed}"


@pytest.mark.parametrize("name, value", [("z_a", 1), ("b", 0.0), ("s0", 0.999), ("ce", 1.0), ("cai_pair", 5),
                                         ("n_resolve", 1), ("alpha", 1e-3), ("m", 1e-6), ("eps", 0.0)])
def test_the_edges_inside_are_accepted(name, value):
    assert mesh.SPEC.checked({name: value, **({"eps_alpha": 1.5} if name in ("z_a", "alpha", "m") else {})})[name] \
        == value


def test_integer_parameters_take_whole_numbers():
    for name in ("z_a", "z_b", "cai_pair", "n_resolve"):
        with pytest.raises(ParameterError, match=f"parameter {name} = 2.5 .*an integer"):
            mesh.SPEC.checked({name: 2.5})


def test_the_harmonics_declared_are_the_ones_the_laws_read():
    """Fourier stiffness harmonics 1..4 (kc_n, ks_n) and STE harmonics 2..6 (e_n, e_phase_n) beside e1,
    e_phase (docs/components.md): no more, no fewer, and each reaches the law."""
    names = [v.name for v in mesh.SPEC.parameters]
    assert [n for n in names if n[:2] in ("kc", "ks") and n[2:].isdigit()] == \
        ["kc1", "ks1", "kc2", "ks2", "kc3", "ks3", "kc4", "ks4"]
    assert [n for n in names if n[0] == "e" and n[1:].isdigit()] == ["e0", "e1", "e2", "e3", "e4", "e5", "e6"]
    assert [n for n in names if n.startswith("e_phase")] == ["e_phase"] + [f"e_phase{n}" for n in range(2, 7)]
    for n in range(2, 7):  # e_n sin(n z phi + e_phase_n) alone, at phi_a = 0.01: x = rb_a phi_a - e
        P = prep(b=1.0, **{f"e{n}": 1e-6, f"e_phase{n}": 0.2})
        y, _ = ev(P, (0.01, 0.0, 0.0, 0.0, 0.0))
        assert y[3] == pytest.approx(RB_A * 0.01 - 1e-6 * math.sin(n * 20 * 0.01 + 0.2), rel=1e-12), n


def test_defaults_are_the_documented_ones():
    """The defaults docs/components.md (GearMesh, "Defaults") states, with their sources: ISO 53's
    20 deg, seed 001's ce = 0.8, seed 000's mu_max = 0.08, the n_resolve table, C_a's reasoning."""
    documented = dict(z_a=20, z_b=40, m=3e-3, alpha=20.0 * DEG, rb_a=0.0, rb_b=0.0, internal=0, b=1e-4,
                      k_model=0, k=2e8, k_s=1.5e8, k_d=2.5e8, k_table="", eps_alpha=0.0, eps=2.75, C_a=-20.0,
                      k_p=0.0, cai_pair=0, s0=0.0, contact=0, damping=0, clip=1, ce=0.8, ce_form=1, n_resolve=10,
                      v_floor=1e-3, c=0.0, zeta=0.0, J_a=0.0, J_b=0.0, gamma=0.0, e0=0.0, e1=0.0, e_phase=0.0,
                      k_back=0, ra_a=0.0, ra_b=0.0, thin_a=0.0, mu_model=0, mu0=0.05, mu_max=0.08, kappa=0.3,
                      **{f"k{t}{n}": 0.0 for n in range(1, 5) for t in "cs"},
                      **{f"{v}{n}": 0.0 for n in range(2, 7) for v in ("e", "e_phase")})
    assert mesh.SPEC.defaults() == documented
    for name, v in mesh.SPEC.defaults().items():
        assert type(v) is type(documented[name]), name


def test_the_fourier_amplitudes_say_which_is_the_cosine():
    """kc_n multiplies cos(2 pi n s), ks_n sin(2 pi n s) (the law above): the descriptions say so."""
    for n in range(1, 5):
        assert f"cosine amplitude of harmonic {n}" in mesh.SPEC.var(f"kc{n}").description
        assert f"sine amplitude of harmonic {n}" in mesh.SPEC.var(f"ks{n}").description
        assert "cosine" not in mesh.SPEC.var(f"ks{n}").description


def test_switches_follow_s0_and_the_unwrapped_pinion_angle():
    """v = z_a phi_a / (2 pi) + s0: with s0 = 0.25 and e0 = 1 um the rectangular wave's breakpoints sit at
    sin(pi v), sin(pi (v - 0.6)), v = 3.3 + 0.25 (e0 moves x, not v)."""
    P = prep(k_model="rectangular", eps_alpha=1.6, s0=0.25, e0=1e-6)
    d = mesh.switches(P, memory(P, 1), 0.0, u_at(0.3, 6e-5, 0.0))
    assert d[0] == pytest.approx(6e-5 - 1e-6 - 5e-5, rel=1e-6)
    assert d[4] == pytest.approx(math.sin(math.pi * 3.55), rel=1e-9)
    assert d[5] == pytest.approx(math.sin(math.pi * (3.55 - 0.6)), rel=1e-9)


def test_work_counted_from_a_step_committed_at_phi_a_zero():
    """The held damping force counts over the next step even when the committed pinion angle was 0:
    E_damp = c x_dot0 (x1 - x0) = 300 * 0.02 * 1e-6."""
    P = prep(c=300.0)
    u0 = (0.0, 0.0, -6e-5 / RB_B, -0.02 / RB_B, 0.0)  # x = 6e-5, x_dot = 0.02
    y0, z0 = ev(P, u0)
    S1 = mesh.update(P, mesh.initial(P), 0.0, 1e-5, u0, y0, z0)
    y1, _ = ev(P, (0.0, 0.0, -6.1e-5 / RB_B, -0.02 / RB_B, 0.0), S1)
    assert y1[12] == pytest.approx(300.0 * 0.02 * 1e-6, rel=1e-6)


@pytest.mark.parametrize("ce, form, ok", [(1e-5, "exact", False), (1e-4, "exact", True), (1e-5, "lankarani", True)])
def test_exact_restitution_is_refused_below_its_range(ce, form, ok):
    """chi_for_restitution inverts ce only down to 1e-4 (contact.CE_MIN): the host's parameter check
    says so before prepare, where the search used to run forever."""
    params = {"contact": "johnson", "ce": ce, "ce_form": form}
    if ok:
        mesh.SPEC.checked(params)
    else:
        refused(params, "ce", "[0.0001, 1]", "ce_form 'lankarani'")
    mesh.SPEC.checked({"contact": "viscous", "ce": 1e-5, "ce_form": "exact"})  # ce unused by the viscous law
