"""The flank kernels (components/mesh/flanks.py) against hand-worked values: the transmission error
and its rate with every harmonic, the mesh and back-flank positions, the dynamic backlash of seed 003
eq. (2)-(3) at an exact operating pressure angle and to first order, the contact side and the
meshing states, the contact counters.  Kernel functions called directly (no FMU): fast enough for
the mutation runs of scripts/mutation.py."""
from __future__ import annotations

import math

import pytest

from components.mesh import flanks as fl
from tests.support.involute_plane import inv  # tests/: the involute function of the plane construction

PI = math.pi
R3 = math.sqrt(3.0) / 2.0  # cos(pi/6)


def test_side_codes_are_the_documented_ones():
    """docs/components.md: side = +1 (p_d > 0), -1 (p_b > 0), 0 (gap), 2 (both: wedged)."""
    assert (fl.GAP, fl.DRIVE, fl.BACK, fl.WEDGED) == (0, 1, -1, 2)


@pytest.mark.parametrize("phi_a, s", [(0.6 * PI, 0.85), (-0.6 * PI, 0.65), (0.0, 0.25), (0.375 * PI, 0.625)])
def test_mesh_position(phi_a, s):
    """z_a = 2, s0 = 0.25: z_a phi_a / 2 pi = 0.6, -0.6, 0, 0.375 mesh periods; s = frac(that + 0.25):
    0.85, frac(-0.35) = 0.65, 0.25, 0.625."""
    assert fl.mesh_coordinate(2.0, 0.25, phi_a) == pytest.approx(phi_a / PI + 0.25, abs=1e-15)
    assert fl.mesh_position(2.0, 0.25, phi_a) == pytest.approx(s, abs=1e-14)


# z_a = 2, phi_a = 0.6 pi: z_a phi_a = 1.2 pi, and every phase below is chosen so that n z_a phi_a +
# phase_n = pi/6: sin = 1/2, cos = sqrt(3)/2.  rb_a = 0.03, rb_b = 0.05, phi_b = 0.4, w_a = 10,
# w_b = -4: rb_a phi_a - rb_b phi_b = 0.018 pi - 0.02, rb_a w_a - rb_b w_b = 0.3 + 0.2 = 0.5.
Z, PHI_A, PHI_B, W_A, W_B = 2.0, 0.6 * PI, 0.4, 10.0, -4.0
RIGID_X, RIGID_V = 0.018 * PI - 0.02, 0.5


def phase(n):
    return PI / 6 - 1.2 * n * PI


def kin(e0=0.0, e1=0.0, higher_e=(0.0,) * 5):
    higher = tuple(v for n, e in zip(range(2, 7), higher_e) for v in (e, phase(n)))
    return (Z, 0.03, 0.05, 0.25, e0, e1, phase(1), higher)


def test_kinematics_rigid_and_first_harmonic():
    """e = e0 + e1 sin(pi/6) = e0 + e1/2, e_dot = e1 cos(pi/6) z_a w_a = e1 sqrt3/2 * 20;
    x = rb_a phi_a - rb_b phi_b - e, x_dot = rb_a w_a - rb_b w_b - e_dot; s = frac(0.6 + 0.25)."""
    x, v, s = fl.kinematics(kin(), PHI_A, W_A, PHI_B, W_B)
    assert (x, v) == pytest.approx((RIGID_X, RIGID_V), abs=1e-15)
    assert s == pytest.approx(0.85, abs=1e-14)
    x, v, s = fl.kinematics(kin(e0=1e-3, e1=-4e-3), PHI_A, W_A, PHI_B, W_B)
    assert x == pytest.approx(RIGID_X - (1e-3 - 2e-3), abs=1e-15)
    assert v == pytest.approx(RIGID_V - (-4e-3 * R3 * 20.0), abs=1e-14)


@pytest.mark.parametrize("n, e_n", [(2, 1.0), (3, -1.0), (4, 0.5), (5, 1.0), (6, -2.0)])
def test_kinematics_higher_harmonic(n, e_n):
    """Harmonic n alone: e = e_n sin(pi/6) = e_n/2, e_dot = n e_n z_a w_a cos(pi/6) = 20 n e_n sqrt3/2
    (the STE follows the pinion angle, so harmonic n's rate carries the factor n)."""
    higher = [0.0] * 5
    higher[n - 2] = e_n
    x, v, _ = fl.kinematics(kin(higher_e=higher), PHI_A, W_A, PHI_B, W_B)
    assert x == pytest.approx(RIGID_X - e_n / 2, abs=1e-13)
    assert v == pytest.approx(RIGID_V - 20.0 * n * e_n * R3, abs=1e-12)


def test_kinematics_all_harmonics():
    """e0 = 0.2, e1 = 0.3, e_2..6 = 1, -1, 0.5, 1, -2: e = 0.2 + (0.3 + 1 - 1 + 0.5 + 1 - 2)/2 = 0.1;
    sum n e_n = 0.3 + 2 - 3 + 2 + 5 - 12 = -5.7, e_dot = 20 (sqrt3/2)(-5.7) = -114 sqrt3/2."""
    x, v, _ = fl.kinematics(kin(0.2, 0.3, (1.0, -1.0, 0.5, 1.0, -2.0)), PHI_A, W_A, PHI_B, W_B)
    assert x == pytest.approx(RIGID_X - 0.1, abs=1e-13)
    assert v == pytest.approx(RIGID_V + 114.0 * R3, abs=1e-12)


A20 = math.radians(20.0)


@pytest.mark.parametrize("b_sign", [1.0, -1.0])
def test_dynamic_backlash_exact(b_sign):
    """Seed 003 eq. (2)-(3): a = 0.1 m, alpha = 20 deg, rb_sum = a cos 20.  Opened to
    a + da = rb_sum / cos 30 the operating angle is exactly 30 deg, so
    b(da)/2 = b/2 + b_sign rb_sum (inv 30 - inv 20) = 1e-4 + b_sign 0.0939693 * 0.0388471 m."""
    rb_sum = 0.1 * math.cos(A20)
    gap = (1e-4, rb_sum, b_sign, 0.1, inv(A20))
    da = rb_sum / math.cos(PI / 6) - 0.1
    assert da == pytest.approx(0.00850635, rel=1e-5)
    want = 1e-4 + b_sign * rb_sum * ((math.tan(PI / 6) - PI / 6) - (math.tan(A20) - A20))
    assert fl.half_backlash(gap, da) == pytest.approx(want, rel=1e-12)
    assert rb_sum * ((math.tan(PI / 6) - PI / 6) - (math.tan(A20) - A20)) == pytest.approx(0.0939693 * 0.0388471,
                                                                                       rel=1e-5)
    assert fl.half_backlash(gap, 0.0) == 1e-4


@pytest.mark.parametrize("da", [1e-6, -1e-6])
def test_dynamic_backlash_first_order(da):
    """d(b/2) = da sin(alpha) to first order (d inv = tan^2 alpha d alpha, d alpha = da cos alpha /
    (a sin alpha)), external pair; the internal one (b_sign = -1) closes by as much."""
    rb_sum = 0.1 * math.cos(A20)
    for b_sign in (1.0, -1.0):
        got = fl.half_backlash((2e-4, rb_sum, b_sign, 0.1, inv(A20)), da) - 2e-4
        assert got == pytest.approx(b_sign * da * math.sin(A20), rel=1e-4)


@pytest.mark.parametrize("a_plus_da", [0.1 * math.cos(A20), 0.05, -0.2, math.inf])
def test_dynamic_backlash_out_of_range_is_nan(a_plus_da):
    """The centre distance must exceed rb_sum = a cos 20 (cos alpha' < 1) and be finite: at rb_sum
    itself, inside it, negative or infinite there is no operating pressure angle: NaN."""
    rb_sum = 0.1 * math.cos(A20)
    assert math.isnan(fl.half_backlash((1e-4, rb_sum, 1.0, 0.1, inv(A20)), a_plus_da - 0.1))


@pytest.mark.parametrize("offset, s, sb", [(0.3, 0.5, 0.8), (0.3, 0.1, 0.2), (1.7, 0.2, 0.5), (0.4, 0.4, 0.0)])
def test_back_position(offset, s, sb):
    """s* = frac(offset - s): 0.3 - 0.5 = -0.2 -> 0.8; 0.2; 1.5 -> 0.5; 0."""
    assert fl.back_position(offset, s) == pytest.approx(sb, abs=1e-15)


@pytest.mark.parametrize("p_d, p_b, side", [(1e-6, -1e-6, 1), (1e-6, 1e-6, 2), (-1e-6, 1e-6, -1), (-1e-6, -1e-6, 0),
                                            (0.0, -1e-6, 0), (0.0, 0.0, 0), (1e-6, 0.0, 1), (0.0, 1e-6, -1),
                                            (-1e-6, 0.0, 0), (0.5, -0.5, 1), (-0.5, 0.5, -1)])
def test_side_of(p_d, p_b, side):
    """A flank is in contact where its penetration is > 0 (touching at 0 carries no force)."""
    assert fl.side_of(p_d, p_b) == side


@pytest.mark.parametrize("side, pairs, state", [(0, 2, 0), (2, 2, 9), (2, 1, 9), (1, 2, 2), (1, 1, 1), (-1, 3, -3),
                                                (-1, 1, -1)])
def test_meshing_state(side, pairs, state):
    """Seed 001: +-1 single, +-2 double tooth (drive +, back -), 0 separated; 9 wedged."""
    assert fl.meshing_state(side, pairs) == state


@pytest.mark.parametrize("side_c, side, n_in, out", [
    (0, 1, 0.0, (1.0, 6.0, 2.0)),     # drive contact begins: an impact, one step in contact
    (0, -1, 0.0, (1.0, 6.0, 2.0)),    # back contact begins
    (1, 1, 3.0, (4.0, 5.0, 2.0)),     # contact goes on: one step more
    (-1, 2, 3.0, (4.0, 5.0, 2.0)),    # back to wedged: the same contact
    (1, 0, 3.0, (0.0, 5.0, 3.0)),     # ends after 3 < 10 steps: short
    (-1, 0, 9.0, (0.0, 5.0, 3.0)),    # 9 < 10: short
    (1, 0, 10.0, (0.0, 5.0, 2.0)),    # 10 steps: resolved
    (-1, 0, 15.0, (0.0, 5.0, 2.0)),   # 15 steps: resolved
    (0, 0, 0.0, (0.0, 5.0, 2.0)),     # still apart
])
def test_count_contacts(side_c, side, n_in, out):
    """(steps in contact, impacts, short contacts) with 5 impacts and 2 short ones so far, n_resolve = 10."""
    assert fl.count_contacts(side_c, side, n_in, 5.0, 2.0, 10.0) == out
