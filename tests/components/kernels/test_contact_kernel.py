"""The contact laws' kernels (components/mesh/contact.py) called directly, against forces worked by
hand from the laws' equations in the module docstring, the Lankarani-Nikravesh restitution of a
linear contact integrated here by scipy, and the bisection's steps worked by hand.  No FMU: fast
enough for every mutant of scripts/mutation.py."""
from __future__ import annotations

import math

import pytest
from scipy.integrate import solve_ivp

from components.mesh import contact as ct
from components.mesh import mesh


def test_law_codes_are_the_documented_parameter_values():
    """The integer codes are the FMU's parameter values, documented in GearMesh's descriptions."""
    assert (ct.VISCOUS, ct.HUNT_CROSSLEY, ct.JOHNSON, ct.ELASTO_BACKLASH) == (0, 1, 2, 3)
    assert ct.LAWS == {"viscous": 0, "hunt_crossley": 1, "johnson": 2, "elasto_backlash": 3}
    assert (ct.CONTACT, ct.ALWAYS) == (0, 1) and ct.PLACES == {"contact": 0, "always": 1}
    assert ct.CLIPS == {"off": 0, "on": 1} and ct.CE_FORMS == {"lankarani": 0, "exact": 1}
    desc = {v.name: v.description for v in mesh.SPEC.variables}
    assert "0 viscous, 1 Hunt-Crossley" in desc["contact"] and "2 Johnson" in desc["contact"]
    assert "3 viscous with the damping force limited" in desc["contact"]
    assert "'contact' (0)" in desc["damping"] and "'always' (1)" in desc["damping"]
    assert "'on', 1" in desc["clip"] and "'off', 0" in desc["clip"]
    assert "0: chi = 3(1 - ce^2)/4" in desc["ce_form"] and "1: chi that delivers ce exactly" in desc["ce_form"]


# k = 2e8 N/m, p = 1e-5 m: the elastic force k p = 2000 N in every case below
K, P = 2e8, 1e-5


@pytest.mark.parametrize("law, p_dot, c, gamma, F_hand", [
    # VISCOUS  F = k p + c p_dot
    ("viscous", 0.1, 3e3, 0.0, 2000.0 + 3e3 * 0.1),                   # 2300
    ("viscous", -1.0, 3e3, 0.0, 2000.0 - 3e3),                        # -1000 (pulls, unclipped)
    # HUNT_CROSSLEY  F = k p (1 + 1.5 gamma p_dot), seed 004 eq. (4)
    ("hunt_crossley", 0.1, 0.0, 0.4, 2000.0 * (1.0 + 1.5 * 0.4 * 0.1)),   # 2120
    ("hunt_crossley", -2.0, 0.0, 0.4, 2000.0 * (1.0 - 1.5 * 0.4 * 2.0)),  # -400
    # JOHNSON  F = k p (1 + gamma p_dot), gamma = chi / v_minus
    ("johnson", 0.1, 0.0, 0.4, 2000.0 * (1.0 + 0.4 * 0.1)),               # 2080
    ("johnson", -3.0, 0.0, 0.4, 2000.0 * (1.0 - 0.4 * 3.0)),              # -400
    # ELASTO_BACKLASH  F = k p + min(k p, c p_dot)
    ("elasto_backlash", 0.1, 3e3, 0.0, 2000.0 + 300.0),                # damping below the elastic force
    ("elasto_backlash", 1.0, 3e3, 0.0, 2000.0 + 2000.0),               # c p_dot = 3000 limited to k p
    ("elasto_backlash", -1.0, 3e3, 0.0, 2000.0 - 3000.0),              # -1000: the limit acts while pushing only
])
def test_contact_force_by_hand(law, p_dot, c, gamma, F_hand):
    m = ct.LAWS[law]
    F = ct.contact_force(m, K, P, p_dot, c, gamma, 0)
    assert F == pytest.approx(F_hand, rel=1e-12)
    # the clip F >= 0: a contact never pulls
    assert ct.contact_force(m, K, P, p_dot, c, gamma, 1) == pytest.approx(max(F_hand, 0.0), rel=1e-12)
    # clip_margin: the force itself (viscous, ElastoBacklash) or the factor of k p (the others)
    margin = F_hand if m in (ct.VISCOUS, ct.ELASTO_BACKLASH) else F_hand / 2000.0
    assert ct.clip_margin(m, K, P, p_dot, c, gamma) == pytest.approx(margin, rel=1e-12)


def test_clipped_contact_force_is_zero_not_negative():
    F = ct.contact_force(ct.VISCOUS, K, P, -1.0, 3e3, 0.0, 1)
    assert F == 0.0 and math.copysign(1.0, F) == 1.0
    # small forces either side of zero: 2000 - 3e3 * 0.6665 = 0.5 N kept, 2000 - 3e3 * 0.6668 = -0.4 N clipped
    assert ct.contact_force(ct.VISCOUS, K, P, -0.6665, 3e3, 0.0, 1) == pytest.approx(0.5, rel=1e-9)
    assert ct.contact_force(ct.VISCOUS, K, P, -0.6668, 3e3, 0.0, 1) == 0.0
    assert ct.contact_force(ct.VISCOUS, K, P, -0.6668, 3e3, 0.0, 0) == pytest.approx(-0.4, rel=1e-9)


def test_lumped_law_splits_the_damper_by_flank():
    """F = k f(x) + c x_dot (Kahraman & Singh): the damper goes with the flank in contact, half to
    each when wedged, and alone in the gap.  k = 2e8, k_b = 1e8, p_d = 1e-5, p_b = 2e-5, F_c = 300."""
    kb, Fc = 1e8, 300.0
    # drive only: F_d = 2000 + 300
    assert ct.lumped_forces(K, 1e-5, kb, -3e-5, Fc) == pytest.approx((2300.0, 0.0, 2300.0), rel=1e-12)
    # back only: F_bk = 1e8 * 2e-5 - 300 = 1700, F = -1700
    assert ct.lumped_forces(K, -5e-5, kb, 2e-5, Fc) == pytest.approx((0.0, 1700.0, -1700.0), rel=1e-12)
    # wedged: F_d = 2000 + 150, F_bk = 2000 - 150, F = 2150 - 1850 = 300
    assert ct.lumped_forces(K, 1e-5, kb, 2e-5, Fc) == pytest.approx((2150.0, 1850.0, 300.0), rel=1e-12)
    # gap: the damper alone, no flank's normal force
    assert ct.lumped_forces(K, -1e-5, kb, -1e-5, Fc) == (0.0, 0.0, 300.0)
    # touching at p = 0 is not contact (as flanks.side_of): the gap and single-flank branches
    assert ct.lumped_forces(K, 0.0, kb, 0.0, Fc) == (0.0, 0.0, 300.0)
    assert ct.lumped_forces(K, 0.0, kb, 2e-5, Fc) == pytest.approx((0.0, 1700.0, -1700.0), rel=1e-12)
    assert ct.lumped_forces(K, 1e-5, kb, 0.0, Fc) == pytest.approx((2300.0, 0.0, 2300.0), rel=1e-12)


@pytest.mark.parametrize("p_d, p_b", [(1e-5, -3e-5), (-5e-5, 2e-5), (1e-5, 2e-5), (-1e-5, -1e-5), (3e-6, 0.0)])
def test_lumped_law_is_the_dead_zone_spring_plus_the_damper(p_d, p_b):
    kb, Fc = 1e8, -250.0
    F = ct.lumped_forces(K, p_d, kb, p_b, Fc)[2]
    assert F == pytest.approx(K * max(p_d, 0.0) - kb * max(p_b, 0.0) + Fc, rel=1e-12, abs=1e-12)


VF = 1e-3  # v_floor


@pytest.mark.parametrize("side_c, vd0, vb0, p_d, p_b, x_dot, expect", [
    (0, 0.5, 0.6, 1e-6, -1e-5, 0.2, (0.2, 0.6)),      # drive contact begins: its approach speed
    (0, 0.5, 0.6, 1e-6, -1e-5, 1e-4, (VF, 0.6)),      # grazing: the floor
    (0, 0.5, 0.6, 1e-6, -1e-5, -0.2, (VF, 0.6)),      # opening already: the floor
    (1, 0.5, 0.6, 1e-6, -1e-5, 0.2, (0.5, 0.6)),      # drive contact goes on: kept
    (2, 0.5, 0.6, 1e-6, -1e-5, 0.2, (0.5, 0.6)),      # was wedged: kept
    (-1, 0.5, 0.6, 1e-6, -1e-5, 0.2, (0.2, 0.6)),     # from the back flank straight onto the drive flank
    (0, 0.5, 0.6, -1e-5, 1e-6, -0.3, (0.5, 0.3)),     # back contact begins: -x_dot
    (0, 0.5, 0.6, -1e-5, 1e-6, -1e-4, (0.5, VF)),
    (0, 0.5, 0.6, -1e-5, 1e-6, 0.3, (0.5, VF)),
    (-1, 0.5, 0.6, -1e-5, 1e-6, -0.3, (0.5, 0.6)),
    (2, 0.5, 0.6, -1e-5, 1e-6, -0.3, (0.5, 0.6)),
    (1, 0.5, 0.6, -1e-5, 1e-6, -0.3, (0.5, 0.3)),
    (1, 0.5, 0.6, 1e-6, 1e-6, 0.2, (0.5, VF)),        # drive goes on, back newly touches (wedging)
    (-1, 0.5, 0.6, 1e-6, 1e-6, 0.2, (0.2, 0.6)),
    (0, 0.5, 0.6, 0.0, 0.0, 0.2, (0.5, 0.6)),         # p = 0 touches: no contact begins
    (0, 0.5, 0.6, -1e-5, -1e-5, 0.2, (0.5, 0.6)),     # gap: memory kept
])
def test_approach_speed_memory(side_c, vd0, vb0, p_d, p_b, x_dot, expect):
    assert ct.approach_speeds(side_c, vd0, vb0, p_d, p_b, x_dot, VF) == expect


def test_small_formulas_by_hand():
    assert ct.lankarani_chi(0.8) == pytest.approx(0.75 * 0.36, rel=1e-14)  # 3/4 (1 - 0.64) = 0.27
    assert ct.lankarani_chi(1.0) == 0.0
    # 1 / (0.05^2 / 0.01 + 0.1^2 / 0.08) = 1 / (0.25 + 0.125) = 8/3 kg
    assert ct.equivalent_mass(0.05, 0.01, 0.1, 0.08) == pytest.approx(8.0 / 3.0, rel=1e-14)
    # 2 * 0.05 * sqrt(2e8 * 2) = 0.1 * 2e4 = 2000 N s/m
    assert ct.mesh_damping(0.05, 2e8, 2.0) == pytest.approx(2000.0, rel=1e-14)
    assert ct.hunt_crossley_restitution(0.5, 0.4) == pytest.approx(0.8, rel=1e-14)


def restitution_scipy(chi):
    """P'' = -max(0, P (1 + chi P')), P(0) = 0, P'(0) = 1 to the end of the force on the way out
    (P = 0, or the factor 1 + chi P' = 0 first), DOP853 with both ends located as events."""
    def rhs(t, y):
        F = y[0] * (1.0 + chi * y[1])
        return [y[1], -F if F > 0.0 else 0.0]

    def gone(t, y):
        return y[0]

    def unloaded(t, y):
        return 1.0 + chi * y[1]

    for ev in (gone, unloaded):
        ev.terminal, ev.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 50.0), [1e-300, 1.0], method="DOP853", rtol=1e-12, atol=1e-14,
                    events=(gone, unloaded))
    return -sol.y[1, -1]


@pytest.mark.parametrize("chi", [0.0, 0.05, 0.27, 0.5, 0.8, 1.0, 2.0, 3.0, 20.0])
def test_restitution_against_scipy(chi):
    """The RK4 of restitution_of (h = pi/600) ends on the step that passes the force's end: within
    7.7e-7 of the located end over chi in (0, 30] (largest near chi = 0.15, scanned on 360 points).
    chi = 3 and 20 keep the contact longer than 1.07 pi (the force is weak on the way out), chi = 0
    is the undamped half period (e = 1)."""
    assert ct.restitution_of(chi) == pytest.approx(restitution_scipy(chi), abs=1e-6)


def test_restitution_first_order_in_chi():
    """Energy lost along the undamped path P = sin t: chi int_0^pi P P'^2 dt = 2 chi / 3 of the
    1/2 in units of m v^2, so e^2 = 1 - 4 chi / 3 to first order (Lankarani-Nikravesh's chi)."""
    chi = 1e-3
    assert ct.restitution_of(chi) ** 2 == pytest.approx(1.0 - 4.0 * chi / 3.0, abs=3e-6)


def test_chi_for_restitution_inverts_the_contact():
    assert ct.chi_for_restitution(1.0) == 0.0
    assert ct.chi_for_restitution(1.2) == 0.0  # no damping can give more than e = 1
    for ce in (0.8, 0.5):  # 0.5 needs chi > 1: the bracket is widened
        assert restitution_scipy(ct.chi_for_restitution(ce)) == pytest.approx(ce, abs=2e-6)


@pytest.mark.parametrize("ce, tol, hand", [
    # roots (scipy above): ce = 0.8 at chi = 0.37315, ce = 0.5 at chi = 1.43275
    # [0, 1] -> mid 0.5 (e < 0.8) -> [0, .5] -> .25 (e > .8) -> [.25, .5] -> .375 -> [.25, .375]
    # -> .3125 -> [.3125, .375]: width .0625 <= 0.1 * max(1, .375): the midpoint .34375
    (0.8, 0.1, 0.34375),
    # with tol 0.2 it stops at [.25, .375] (width .125 <= .2): .3125
    (0.8, 0.2, 0.3125),
    # e(1) > 0.5 > e(2): [0, 2]; width 2 > 0.1 * 2 -> mid 1 -> [1, 2] -> 1.5 -> [1, 1.5] -> 1.25
    # -> [1.25, 1.5]: width .25 > .15 -> 1.375 -> [1.375, 1.5]: .125 <= .15: 1.4375
    (0.5, 0.1, 1.4375),
    # tol 0.3: [0, 2] -> [1, 2] (1 > .6) -> [1, 1.5] (.5 > .45) -> [1.25, 1.5]: .25 <= .45: 1.375
    (0.5, 0.3, 1.375),
])
def test_chi_for_restitution_bisection_steps(ce, tol, hand):
    assert ct.chi_for_restitution(ce, tol=tol) == hand


@pytest.mark.parametrize("ce", [9.9e-5, 1e-5, 0.0, -0.5, float("nan")])
def test_chi_for_restitution_refuses_a_restitution_it_cannot_invert(ce):
    """e ~ 1/chi for heavy damping: ce = 1e-5 needs chi ~ 1e5, where the RK4 step of restitution_of
    is unstable (the search for a bracket never ended); the error names block, parameter and range."""
    with pytest.raises(ValueError, match=r"GearMesh: ce = .* is below 0\.0001 .*\[0\.0001, 1\]"):
        ct.chi_for_restitution(ce)

