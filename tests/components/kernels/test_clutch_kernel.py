"""The clutch's kernel (seed 004 eq. 1-3, the Jenkins element of docs/components.md) against values
worked by hand: each case's arithmetic is in its comment.  Kernel functions called directly (no FMU),
so that scripts/mutation.py can afford them for every mutant.

Hand parameters used throughout (chosen so that no two of them coincide and a swapped index shows):
k1 = 2, k2 = 30 N.m/rad, theta12 = 0.1 rad, H1 = 0.2, H2 = 1.0 N.m, d = 0.5 N.m.s/rad, k_h = 100 N.m/rad.
Bounds of eq. (2) with these: idle (-0.1, 0.1), drive (-0.1, 0.9), coast (-0.9, 0.1).
"""
from __future__ import annotations

import pytest

from components import clutch as c
from components.units import DEG
from tests.support.param_checks import lower_bound, refused

K1, K2, TH, H1, H2, D, KH = 2.0, 30.0, 0.1, 0.2, 1.0, 0.5, 100.0
HAND = dict(k1=K1, k2=K2, theta12=TH, H1=H1, H2=H2, d=D, k_h=KH)
approx = lambda x: pytest.approx(x, rel=1e-12, abs=1e-15)  # noqa: E731


def P(**over):
    return c.prepare({**HAND, "H_start": 0.0, **over})


def test_stage_codes_of_the_output():
    """The output `stage` is documented as 0 idle, +1 drive, -1 coast; idle includes |dtheta| = theta12
    (docs/components.md: idle |dtheta| <= theta12)."""
    assert (c.IDLE, c.DRIVE, c.COAST) == (0, 1, -1)
    assert [c.stage_of(x, TH) for x in (0.0, 0.0999, 0.1, 0.1001, -0.0999, -0.1, -0.1001, 5.0, -5.0)] == \
        [0, 0, 0, 1, 0, 0, -1, 1, -1]


@pytest.mark.parametrize("dtheta, T", [
    (0.05, 0.1),      # idle: k1 dtheta = 2 * 0.05
    (-0.07, -0.14),   # idle: 2 * (-0.07)
    (0.3, 6.2),       # drive: k1 theta12 + k2 (0.3 - 0.1) = 0.2 + 30 * 0.2
    (-0.3, -6.2),     # coast: -(0.2 + 30 * 0.2), odd in dtheta
    (-0.25, -4.7),    # coast: -(0.2 + 30 * 0.15)
    (0.1, 0.2),       # at theta12 both branches give k1 theta12 (eq. 1 is continuous)
])
def test_elastic_torque_eq1(dtheta, T):
    assert c.elastic_torque(dtheta, K1, K2, TH) == approx(T)


def test_hysteresis_bounds_eq2():
    """The table of docs/components.md with H1 = 0.2, H2 = 1: drive (-H1/2, H2 - H1/2) = (-0.1, 0.9),
    coast (-(H2 - H1/2), H1/2) = (-0.9, 0.1), idle (-0.1, 0.1)."""
    assert c.hysteresis_bounds(c.DRIVE, H1, H2) == (approx(-0.1), approx(0.9))
    assert c.hysteresis_bounds(c.COAST, H1, H2) == (approx(-0.9), approx(0.1))
    assert c.hysteresis_bounds(c.IDLE, H1, H2) == (approx(-0.1), approx(0.1))
    assert c.hysteresis_bounds(1, 0.4, 3.0) == (approx(-0.2), approx(2.8))


@pytest.mark.parametrize("H, a, b, lo, hi, H_new, E", [
    # sticking: trial = 0.01 + 100 * (0.3001 - 0.3) = 0.02 inside (-0.05, 0.05): no work
    (0.01, 0.3, 0.3001, -0.05, 0.05, 0.02, 0.0),
    # slipping up: trial = 0 + 100 * 0.002 = 0.2 > 0.05; the ramp to the bound takes 0.05/100 = 5e-4 rad,
    # the slider then slips 0.002 - 5e-4 = 1.5e-3 rad at 0.05 N.m: 7.5e-5 J
    (0.0, 0.3, 0.302, -0.05, 0.05, 0.05, 7.5e-5),
    # slipping down from 0.02: ramp (-0.04 - 0.02)/100 = -6e-4, slip -0.003 + 6e-4 = -2.4e-3 at -0.04: 9.6e-5 J
    (0.02, -0.1, -0.103, -0.04, 0.05, -0.04, 9.6e-5),
    # a bound jumped past H (0.3 > hi = 0.1): H drops to 0.1 and the spring releases (0.09 - 0.01)/200 = 4e-4 J
    (0.3, 0.2, 0.2, -0.1, 0.1, 0.1, 4e-4),
    # released and then slipping on at the bound: 4e-4 + 0.1 * 0.001 = 5e-4 J (no ramp: already on it)
    (0.3, 0.2, 0.201, -0.1, 0.1, 0.1, 5e-4),
    # below the lower bound: (0.25 - 0.04)/200 = 1.05e-3 J, then sticking back up: trial -0.2 + 0.05 = -0.15
    (-0.5, 0.0, 0.0005, -0.2, 0.1, -0.15, 1.05e-3),
])
def test_jenkins_update_by_hand(H, a, b, lo, hi, H_new, E):
    assert c.jenkins_update(H, a, b, KH, lo, hi) == (approx(H_new), approx(E))


def test_hysteresis_path_through_the_three_stages():
    """coast -> idle -> drive from the coast lower bound, k_h = 100, each piece with its own bounds:
    -0.3 .. -0.1 (coast): -0.9 ramps 1.0/100 = 0.01 rad to 0.1, slips 0.19 at 0.1: 0.019 J
    -0.1 ..  0.1 (idle):  stays at 0.1 = hi, slips 0.2 at 0.1: 0.02 J
     0.1 ..  0.3 (drive): ramps 0.8/100 = 0.008 to 0.9, slips 0.192 at 0.9: 0.1728 J
    and the way back is the mirror image (coast's bounds are drive's, negated)."""
    assert c.hysteresis_path(-0.9, -0.3, 0.3, TH, H1, H2, KH) == (approx(0.9), approx(0.2118))
    assert c.hysteresis_path(0.9, 0.3, -0.3, TH, H1, H2, KH) == (approx(-0.9), approx(0.2118))
    # only +theta12 crossed: 0.05 .. 0.1 from H = 0: ramps 0.001 to 0.1, slips 0.049 at 0.1 (4.9e-3 J),
    # then drive as above from 0.1: 0.1728 J
    assert c.hysteresis_path(0.0, 0.05, 0.3, TH, H1, H2, KH) == (approx(0.9), approx(0.0049 + 0.1728))
    # only -theta12 crossed going down: 0.05 .. -0.1 from H = 0: ramps -0.001 to -0.1, slips -0.149 at -0.1
    # (0.0149 J); coast -0.1 .. -0.3 from -0.1: ramps 0.008 to -0.9, slips 0.192 at -0.9 (0.1728 J)
    assert c.hysteresis_path(0.0, 0.05, -0.3, TH, H1, H2, KH) == (approx(-0.9), approx(0.0149 + 0.1728))
    # inside coast going up (-0.3 .. -0.2) from its lower bound: ramps 1.0/100 = 0.01 rad to 0.1, slips 0.09
    # at 0.1; inside drive going down (0.3 .. 0.2), the mirror image
    assert c.hysteresis_path(-0.9, -0.3, -0.2, TH, H1, H2, KH) == (approx(0.1), approx(0.009))
    assert c.hysteresis_path(0.9, 0.3, 0.2, TH, H1, H2, KH) == (approx(-0.1), approx(0.009))
    # inside one stage (drive, 0.2 .. 0.3): H = 0.5 sticks for 0.004 rad to 0.9, slips 0.096 at 0.9
    assert c.hysteresis_path(0.5, 0.2, 0.3, TH, H1, H2, KH) == (approx(0.9), approx(0.0864))
    # down from drive into idle from H = 0.9: drive 0.3 .. 0.1, the slider sticks back (-0.1 - 0.9)/100 =
    # -0.01 rad to -0.1 and slips -0.19 at -0.1 (0.019 J); idle 0.1 .. 0.0 on its lower bound: -0.1 at -0.1 (0.01 J)
    assert c.hysteresis_path(0.9, 0.3, 0.0, TH, H1, H2, KH) == (approx(-0.1), approx(0.019 + 0.01))


E9 = 1e-9  # 1 nrad


@pytest.mark.parametrize("H, a, b, H_new, a_out, b_out", [
    (-0.5, -0.102, -0.1, -0.3, -0.102, -0.1 - E9),  # up from coast onto -theta12: trial -0.5 + 100 * 0.002
    (0.5, 0.102, 0.1, 0.3, 0.102, 0.1 + E9),        # down from drive onto +theta12
    (0.5, 0.1, 0.102, 0.7, 0.1 + E9, 0.102),        # up from +theta12 into drive
    (-0.5, -0.1, -0.102, -0.7, -0.1 - E9, -0.102),  # down from -theta12 into coast
])
def test_a_path_that_touches_theta12_is_the_limit_of_one_that_stays_outside(H, a, b, H_new, a_out, b_out):
    """A step that starts or ends exactly on +-theta12 spends no angle in the idle stage, so the
    drive/coast bounds hold all along (H is not clipped into idle's (-0.1, 0.1), nothing is released):
    the same as the limit of a path that stays 1 nrad outside."""
    assert c.hysteresis_path(H, a, b, TH, H1, H2, KH) == (approx(H_new), approx(0.0))
    assert c.hysteresis_path(H, a_out, b_out, TH, H1, H2, KH) == (pytest.approx(H_new, abs=1e-6), approx(0.0))


def test_memory_initial_and_start():
    """H starts at H_start; the committed angle is the first dtheta = phi_a - phi_b seen; E_diss at 0."""
    Pk = P(H_start=0.03)
    assert c.initial(Pk) == (0.03, 0.0, 0.0)
    assert c.has_memory(Pk) is True  # the hysteresis torque is memory no integrator owns (monolithic commits it)
    assert c.start(Pk, (0.03, 0.0, 0.7), 0.0, (0.5, 9.0, 0.2, 8.0)) == (0.03, approx(0.3), 0.7)


def test_evaluate_and_update_by_hand():
    """dtheta = 0.35 - 0.05 = 0.3, dtheta_dot = 3 - 0.5 = 2.5, from the committed (H, dtheta) = (0, 0):
    idle 0 .. 0.1: ramps 0.001 to 0.1, slips 0.099 at 0.1 (0.0099 J); drive 0.1 .. 0.3: ramps 0.008 to 0.9,
    slips 0.192 at 0.9 (0.1728 J): H = 0.9, dE = 0.1827.  T_c = T_k + H + d dtheta_dot = 6.2 + 0.9 + 1.25
    = 8.35, tau = -T_c, phi_rel = -dtheta, w_rel = -dtheta_dot.  Update with h = 0.01: E += dE + d dw^2 h,
    d dw^2 h = 0.5 * 6.25 * 0.01 = 0.03125."""
    Pk = P()
    u = (0.35, 3.0, 0.05, 0.5)
    y, z = c.evaluate(Pk, (0.0, 0.0, 0.25), 0.0, u)
    assert y == (approx(-8.35), approx(8.35), approx(-8.35), approx(-0.3), approx(-2.5), approx(0.9), 1,
                 approx(0.25 + 0.1827))
    assert z == (approx(0.3), approx(0.9), approx(0.1827), approx(2.5))
    S = c.update(Pk, (0.0, 0.0, 0.25), 0.0, 0.01, u, y, z)
    assert S == (approx(0.9), approx(0.3), approx(0.25 + 0.1827 + 0.03125))


def test_switching_functions_by_hand():
    """switches = (dtheta - theta12, dtheta + theta12, slip_upper, slip_lower, stick_upper, stick_lower):
    a free slider (H0 inside its bounds) has the trial torque's distances to the bounds, trial = H0 +
    k_h (dtheta - dtheta_c); one on a bound has the speed dtheta_dot that ends the slip."""
    Pk = P()
    # sticking in idle: H0 = 0.05, trial = 0.05 + 100 * (0.0203 - 0.0200) = 0.08
    assert c.switches(Pk, (0.05, 0.02, 0.0), 0.0, (0.0203, 4.0, 0.0, 1.0)) == (
        approx(-0.0797), approx(0.1203), approx(-0.02), approx(0.18), 1.0, -1.0)
    # slipping on idle's upper bound 0.1 (trial = 0.1 + 1 = 1.1): stick_upper is dtheta_dot = 3
    assert c.switches(Pk, (0.1, 0.02, 0.0), 0.0, (0.03, 4.0, 0.0, 1.0)) == (
        approx(-0.07), approx(0.13), -1.0, approx(1.2), approx(3.0), -1.0)
    # slipping on drive's lower bound -0.1 going back (trial = -0.1 - 100 * 0.01 = -1.1), dtheta_dot = -2
    assert c.switches(Pk, (-0.1, 0.21, 0.0), 0.0, (0.2, 1.0, 0.0, 3.0)) == (
        approx(0.1), approx(0.3), approx(-2.0), 1.0, 1.0, approx(-2.0))
    # the angles relative to flange b: dtheta = 0.53 - 0.5, dtheta_dot = 4.5 - 1.5, as in the second case
    assert c.switches(Pk, (0.1, 0.02, 0.0), 0.0, (0.53, 4.5, 0.5, 1.5)) == (
        approx(-0.07), approx(0.13), -1.0, approx(1.2), approx(3.0), -1.0)
    # no loop (H1 = H2 = 0): bounds (0, 0), nothing slips, trial = 100 * 0.01 = 1
    assert c.switches(P(H1=0.0, H2=0.0), (0.0, 0.02, 0.0), 0.0, (0.03, 4.0, 0.0, 1.0)) == (
        approx(-0.07), approx(0.13), approx(1.0), approx(1.0), 1.0, -1.0)


def test_switch_directions_match_the_crossings_they_detect():
    """slip_upper is an event when the trial torque rises through the upper bound (dtheta growing), so
    +1; slip_lower when it falls through the lower one, -1; stick_upper when dtheta_dot falls through 0
    while on the upper bound, -1; stick_lower when it rises through 0 on the lower bound, +1; a stage is
    entered from either side, 0.  Checked on the functions themselves along those motions."""
    assert c.SWITCHES == (("drive_stage", 0), ("coast_stage", 0), ("slip_upper", 1), ("slip_lower", -1),
                          ("stick_upper", -1), ("stick_lower", 1))
    Pk = P()
    g = lambda S, dth, dw: c.switches(Pk, S, 0.0, (dth, dw, 0.0, 0.0))  # noqa: E731
    free = (0.05, 0.02, 0.0)  # reaches hi = 0.1 at dtheta = 0.02 + 0.05/100 = 0.0205, lo at 0.0185
    assert g(free, 0.0204, 1.0)[2] < 0 < g(free, 0.0206, 1.0)[2]    # rising: direction +1
    assert g(free, 0.0186, -1.0)[3] > 0 > g(free, 0.0184, -1.0)[3]  # falling: direction -1
    assert g((0.1, 0.02, 0.0), 0.03, 0.1)[4] > 0 > g((0.1, 0.02, 0.0), 0.03, -0.1)[4]
    assert g((-0.1, 0.02, 0.0), 0.01, -0.1)[5] < 0 < g((-0.1, 0.02, 0.0), 0.01, 0.1)[5]


def test_defaults_are_the_documented_ones():
    """docs/components.md: k1 = 0.1 N.m/deg, H1 = 0.1 N.m (seed 004); chosen k2 = 10 N.m/deg,
    theta12 = 4 deg, H2 = 1 N.m; k_h = 1e4 N.m/rad (a 0.1 N.m reversal in 1e-5 rad); d = 0 gives eq. (3)
    as printed; H_start = 0."""
    d = c.SPEC.defaults()
    assert d["k1"] == approx(0.1 / DEG) and d["k2"] == approx(10.0 / DEG) and d["theta12"] == approx(4 * DEG)
    assert (d["H1"], d["H2"], d["d"], d["k_h"], d["H_start"]) == (0.1, 1.0, 0.0, 1e4, 0.0)
    # the documented drag operating point: 2 N.m mean torque, H = 0: k1 theta12 + k2 (x - theta12) = 2
    # gives x = 4 deg + (2 - 0.4)/10 deg = 4.16 deg (seed 004, Fig. 7)
    x = d["theta12"] + (2.0 - d["k1"] * d["theta12"]) / d["k2"]
    assert x / DEG == pytest.approx(4.16, rel=1e-12)
    assert 0.1 / d["k_h"] == pytest.approx(1e-5, rel=1e-12)


def test_parameter_ranges():
    for name, exclusive in (("k1", True), ("k2", True), ("k_h", True), ("theta12", False), ("d", False),
                            ("H1", False)):
        lower_bound(c.SPEC, name, exclusive, "N.m/rad" if name[0] == "k" else c.SPEC.var(name).unit)
    lower_bound(c.SPEC, "H2", False, "N.m", H1=0.0)
    c.SPEC.build(H_start=-3.0)  # any initial torque
    # seed 004: the drive-stage hysteresis is at least the idle one; H2 = H1 is allowed
    refused(c.SPEC, "H2", "H2 >= H1", H1=0.5, H2=0.4)
    c.SPEC.build(H1=0.5, H2=0.5)
