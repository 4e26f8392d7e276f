"""Tooth friction's kernels (components/mesh/friction.py) called directly, against torques worked by
hand from T_fa = -mu F rho_a, T_fb = +mu F rho_b on a path of contact with round numbers, and the
power balance: the dissipated power equals minus the power of the friction torques on the gears.

The path: L = 30 mm between the tangency points, contact from u_A = 4 mm to u_B = 18 mm, base pitch
8 mm (contact ratio 1.75); w_a = 100, w_b = 50 rad/s (pure rolling at the pitch point rho_a = L/3 = 10 mm,
where w_a rho_a = w_b (L - rho_a)).  No FMU: fast enough for every mutant of scripts/mutation.py."""
from __future__ import annotations

import pytest

from components.mesh import friction as fr
from components.mesh import mesh

L, U_A, U_B, PB = 0.030, 0.004, 0.018, 0.008
W_A, W_B = 100.0, 50.0


def torques(model, F_n, s, w_a=W_A, w_b=W_B, mu0=0.05, mu_max=0.06, kappa=0.1):
    return fr.torques(model, F_n, s, w_a, w_b, U_A, U_B, PB, L, mu0, mu_max, kappa)


def test_law_codes_are_the_documented_parameter_values():
    assert (fr.OFF, fr.CONSTANT, fr.DOWSON) == (0, 1, 2)
    assert fr.LAWS == {"off": 0, "constant": 1, "dowson": 2}
    desc = {v.name: v.description for v in mesh.SPEC.variables}["mu_model"]
    assert "0 off, 1 constant mu0" in desc and "2 Dowson" in desc


@pytest.mark.parametrize("v_s, mu", [(0.3, 0.05), (-1e-9, -0.05), (0.0, 0.0)])
def test_constant_law_takes_the_sign_of_sliding(v_s, mu):
    assert fr.coefficient(fr.CONSTANT, v_s, 1.0, 0.05, 0.08, 0.3) == mu


@pytest.mark.parametrize("v_s, v_r, mu", [
    (0.1, 1.0, 0.3 * 0.1 / 1.0),      # 0.03: inside the clip
    (-0.1, 1.0, -0.03),
    (0.1, -1.0, 0.03),               # reversed rotation: the rolling speed's size, mu keeps v_s's sign
    (-0.1, -0.5, -0.06),
    (0.5, 1.0, 0.08),                # 0.15 clipped at mu_max
    (-0.5, 1.0, -0.08),
    (-0.5, -1.0, -0.08),
    (0.0, 1.0, 0.0),                 # the pitch point: no sliding, no friction
    (0.0, 0.0, 0.0),                 # standing still
    (0.2, 0.0, 0.08),                # pure sliding: the ratio is infinite, the clip holds (limit v_r -> 0)
    (-0.2, 0.0, -0.08),
])
def test_dowson_law_by_hand(v_s, v_r, mu):
    assert fr.coefficient(fr.DOWSON, v_s, v_r, 0.05, 0.08, 0.3) == pytest.approx(mu, rel=1e-14, abs=0.0)


def test_dowson_law_pure_sliding_limit_is_the_limit_of_the_law():
    """v_r -> 0 from either side gives the clip with v_s's sign, and kappa = 0 gives mu = 0 throughout."""
    for v_r in (1e-300, -1e-300, 0.0):
        assert fr.coefficient(fr.DOWSON, 0.2, v_r, 0.05, 0.08, 0.3) == 0.08
    assert fr.coefficient(fr.DOWSON, 0.2, 0.0, 0.05, 0.08, 0.0) == 0.0
    assert fr.coefficient(fr.DOWSON, 0.2, 1e-300, 0.05, 0.08, 0.0) == 0.0


def test_constant_law_in_the_double_tooth_zone():
    """s = 0.25: pairs at rho_a = 4 + 2 = 6 mm and 14 mm (22 mm lies past u_B), F_n = 1000 N, 500 N each.
    pair 1: v_s = 100 * 0.006 - 50 * 0.024 = -0.6 m/s, mu = -0.05:
            T_fa = +0.05 * 500 * 0.006 = 0.15, T_fb = -0.05 * 500 * 0.024 = -0.6, P = 0.05 * 500 * 0.6 = 15
    pair 2: v_s = 1.4 - 50 * 0.016 = +0.6, mu = +0.05:
            T_fa = -0.05 * 500 * 0.014 = -0.35, T_fb = +0.05 * 500 * 0.016 = 0.4, P = 15
    sums: T_fa = -0.2, T_fb = -0.2, P = 30 W."""
    ta, tb, P = torques(fr.CONSTANT, 1000.0, 0.25)
    assert (ta, tb, P) == pytest.approx((-0.2, -0.2, 30.0), rel=1e-12)
    assert P == pytest.approx(-(ta * W_A + tb * W_B), rel=1e-12)  # what the gears lose is dissipated


def test_dowson_law_in_the_double_tooth_zone():
    """As above with kappa = 0.1, mu_max = 0.06.
    pair 1: v_r = (0.6 + 1.2) / 2 = 0.9, kappa v_s / v_r = -0.0667, clipped to -0.06:
            T_fa = 0.06 * 500 * 0.006 = 0.18, T_fb = -0.06 * 500 * 0.024 = -0.72, P = 18
    pair 2: v_r = (1.4 + 0.8) / 2 = 1.1, mu = 0.1 * 0.6 / 1.1 = 0.6/11, mu f = 300/11:
            T_fa = -300/11 * 0.014 = -4.2/11, T_fb = 300/11 * 0.016 = 4.8/11, P = 300/11 * 0.6 = 180/11
    sums: T_fa = (1.98 - 4.2)/11 = -2.22/11, T_fb = (-7.92 + 4.8)/11 = -3.12/11, P = 378/11."""
    ta, tb, P = torques(fr.DOWSON, 1000.0, 0.25)
    assert (ta, tb, P) == pytest.approx((-2.22 / 11, -3.12 / 11, 378.0 / 11), rel=1e-12)
    assert P == pytest.approx(-(ta * W_A + tb * W_B), rel=1e-12)


@pytest.mark.parametrize("model", [fr.CONSTANT, fr.DOWSON])
def test_reversed_rotation_mirrors_the_torques(model):
    """Both gears turning backwards: sliding reverses everywhere, so the torques change sign and the
    dissipated power stays."""
    fwd = torques(model, 1000.0, 0.25)
    rev = torques(model, 1000.0, 0.25, w_a=-W_A, w_b=-W_B)
    assert rev == pytest.approx((-fwd[0], -fwd[1], fwd[2]), rel=1e-12)


def test_single_pair_zone():
    """s = 0.9: one pair at rho_a = 4 + 7.2 = 11.2 mm (the next at 19.2 mm is past u_B) with all of
    F_n = 1000 N; v_s = 1.12 - 50 * 0.0188 = 0.18 > 0: T_fa = -0.05 * 1000 * 0.0112 = -0.56,
    T_fb = 0.05 * 1000 * 0.0188 = 0.94, P = 0.05 * 1000 * 0.18 = 9."""
    assert torques(fr.CONSTANT, 1000.0, 0.9) == pytest.approx((-0.56, 0.94, 9.0), rel=1e-12)


def test_a_pair_at_the_end_of_the_path_counts_despite_rounding():
    """u_B = 18.5 mm, s = 0.8125: the second pair sits at 4 + 6.5 + 8 = 18.5 mm (0.004 + 0.0065 + 0.008
    comes out 3.5e-18 above 0.0185): two pairs, 500 N each, at rho_a = 10.5 mm (v_s = 1.05 - 50 * 0.0195
    = 0.075) and 18.5 mm (v_s = 1.85 - 50 * 0.0115 = 1.275), both mu = +0.05:
    T_fa = -25 (0.0105 + 0.0185) = -0.725, T_fb = 25 (0.0195 + 0.0115) = 0.775, P = 25 * 1.35 = 33.75."""
    assert 0.004 + 0.8125 * 0.008 + 0.008 > 0.0185
    got = fr.torques(fr.CONSTANT, 1000.0, 0.8125, W_A, W_B, U_A, 0.0185, PB, L, 0.05, 0.08, 0.3)
    assert got == pytest.approx((-0.725, 0.775, 33.75), rel=1e-12)


def test_no_force_or_no_pair_no_friction():
    assert torques(fr.CONSTANT, 0.0, 0.25) == (0.0, 0.0, 0.0)
    assert torques(fr.CONSTANT, -5.0, 0.25) == (0.0, 0.0, 0.0)
    assert torques(fr.CONSTANT, -0.5, 0.25) == (0.0, 0.0, 0.0)
    # a small force is no different: F_n = 0.5 N scales the 1000 N case, (-0.2, -0.2, 30) / 2000
    assert torques(fr.CONSTANT, 0.5, 0.25) == pytest.approx((-1e-4, -1e-4, 0.015), rel=1e-12)
    # a path shorter than where s puts the first pair (u_A + s pb = 10 mm > u_B = 9 mm): nothing touches
    assert fr.torques(fr.CONSTANT, 1000.0, 0.75, W_A, W_B, U_A, 0.009, PB, L, 0.05, 0.08, 0.3) == (0.0, 0.0, 0.0)
