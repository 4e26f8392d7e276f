"""The stiffness law's pair count, switching places and Cai integral against hand values and a
scipy quadrature written here (kernel functions called directly: fast, so that the mutation
subsets of scripts/mutation.py can afford them)."""
from __future__ import annotations

import math

import pytest
from scipy.integrate import quad

from components.mesh import stiffness as st


def cai(eps, eps_alpha, C_a=-20.0, k=2e8):
    return st.prepare(st.CAI, k, 0.0, 0.0, eps_alpha, eps, C_a, 0.0)


@pytest.mark.parametrize("eps, eps_alpha, C_a", [(2.75, 1.6, -20.0), (2.2, 1.3, -1.0), (1.5, 1.5, -5.0)])
def test_cai_integral_against_quadrature(eps, eps_alpha, C_a):
    """k_p = k / I, I = int_0^eps exp(C_a |(v - eps/2) / (1.125 eps_alpha)|^3) dv (seed 004 eq. 5)."""
    ref, _ = quad(lambda v: math.exp(C_a * abs((v - eps / 2) / (1.125 * eps_alpha)) ** 3), 0.0, eps,
                  epsabs=1e-14, epsrel=1e-13)
    assert st.cai_integral(eps, eps_alpha, C_a) == pytest.approx(ref, rel=1e-10)
    K = cai(eps, eps_alpha, C_a)
    assert K[7] == pytest.approx(2e8 / ref, rel=1e-10)


@pytest.mark.parametrize("s, n", [(0.0, 3), (0.5, 3), (0.75, 3), (0.7501, 2), (0.99, 2)])
def test_cai_pairs_in_contact(s, n):
    """eps = 2.75: pairs i = 0, 1, 2 touch while i + s <= 2.75, so three up to s = 0.75, two after."""
    assert st.pairs_in_contact(cai(2.75, 1.6), s) == n


@pytest.mark.parametrize("s, n", [(0.0, 2), (0.59, 2), (0.61, 1), (0.99, 1)])
def test_rectangular_pairs_in_contact(s, n):
    K = st.prepare(st.RECTANGULAR, 0.0, 1e8, 2e8, 1.6, 0.0, 0.0, 0.0)
    assert st.pairs_in_contact(K, s) == n
    assert st.pairs_in_contact(st.prepare(st.CONSTANT, 2e8, 0, 0, 1.6, 0, 0, 0), s) == 1


@pytest.mark.parametrize("s, n", [(0.0, 2), (0.4999, 2), (0.5, 1), (0.75, 1)])
def test_rectangular_pairs_switch_where_the_stiffness_does(s, n):
    """eps_alpha = 1.5: the double-tooth zone is 0 <= s < 0.5; at s = 0.5 the wave is k_s, one pair."""
    K = st.prepare(st.RECTANGULAR, 0.0, 1e8, 2e8, 1.5, 0.0, 0.0, 0.0)
    assert st.pairs_in_contact(K, s) == n
    assert st.stiffness(K, s) == (2e8 if n == 2 else 1e8)


def test_breakpoints_where_a_pair_enters_and_leaves():
    assert st.breakpoints(cai(2.75, 1.6)) == ((1, 0.0), (1, 0.75))
    assert st.breakpoints(cai(2.25, 1.6)) == ((1, 0.0), (1, 0.25))
    assert st.breakpoints(cai(2.0, 1.6)) == ((1, 0.0), (0, 0.0))  # leave = 1: the same place as s = 0
    (n1, s1), (n2, s2) = st.breakpoints(st.prepare(st.RECTANGULAR, 0.0, 1e8, 2e8, 1.6, 0.0, 0.0, 0.0))
    assert (n1, s1, n2) == (1, 0.0, 1) and s2 == pytest.approx(0.6, abs=1e-15)
    assert st.breakpoints(st.prepare(st.RECTANGULAR, 0.0, 1e8, 2e8, 1.0, 0.0, 0.0, 0.0))[1] == (0, 0.0)
    assert st.breakpoints(st.prepare(st.TABLE, 0, 0, 0, 0, 0, 0, 0, table="1e8, 2e8, 3e8")) == ((3, 0.0), (0, 0.0))
    assert st.breakpoints(st.prepare(st.CONSTANT, 2e8, 0, 0, 1.6, 0, 0, 0)) == ((0, 0.0), (0, 0.0))


# -- the model codes, the Table 1 presets and the mean of each law ---------------------------------

def test_model_codes_are_the_documented_ones():
    """docs/components.md: k_model constant (0), rectangular (1), cai (2), fourier (3), table (4); the FMU
    variable holds these integers, so they are interface, not an implementation detail."""
    assert st.MODELS == {"constant": 0, "rectangular": 1, "cai": 2, "fourier": 3, "table": 4}
    assert (st.CONSTANT, st.RECTANGULAR, st.CAI, st.FOURIER, st.TABLE) == (0, 1, 2, 3, 4)


# Seed 004 Table 1 typed here in the table's own units: r_p/r_c, inertia 1e-3 kg m2, width mm, helix deg,
# mean stiffness 1e8 N/m, contact ratio, X_z mm (the paper prints decimal commas).
TABLE1 = {1: (0.26, 1.0, 17.5, 32.0, 2.078, 2.7913, 18.1732),
          2: (0.51, 0.6, 15.1, 31.11, 2.0838, 2.8519, 15.7416),
          3: (0.64, 0.5, 14.55, 30.0, 2.4419, 2.7565, 17.1284),
          4: (1.05, 0.4, 16.4, 30.0, 2.5456, 2.8186, 17.9452),
          5: (1.32, 0.25, 15.2, 30.0, 2.4008, 2.7415, 17.0470)}


@pytest.mark.parametrize("gear", [1, 2, 3, 4, 5])
def test_seed004_pair_is_table_1(gear):
    """Every column of seed 004 Table 1 in SI, and eps_alpha = eps - eps_beta with the face contact
    ratio worked through the base helix angle (another route than the code's):
    sin(beta_b) = sin(beta) cos(alpha_n), eps_beta = w tan(beta_b) / X_z (X_z the transverse base
    pitch; alpha_n = 20 deg, the assumption the docstring states)."""
    ratio, J, w, helix, k, eps, X_z = TABLE1[gear]
    p = st.seed004_pair(gear)
    beta = math.radians(helix)
    assert p["ratio"] == ratio and p["eps"] == eps
    assert p["J_gear"] == pytest.approx(J * 1e-3, rel=1e-12)
    assert p["width"] == pytest.approx(w * 1e-3, rel=1e-12)
    assert p["beta"] == pytest.approx(beta, rel=1e-12)
    assert p["k_mean"] == pytest.approx(k * 1e8, rel=1e-12)
    assert p["X_z"] == pytest.approx(X_z * 1e-3, rel=1e-12)
    beta_b = math.asin(math.sin(beta) * math.cos(math.radians(20.0)))
    eps_beta = w * math.tan(beta_b) / X_z
    assert 0.4 < eps_beta < 0.6  # about half a base pitch of overlap for these widths
    assert p["eps_alpha"] == pytest.approx(eps - eps_beta, rel=1e-12)


def test_rectangular_wave_and_its_mean():
    """eps_alpha = 1.5: two pairs (k_d) for 0 <= s < 0.5, one (k_s) for 0.5 <= s < 1; mean
    0.5 k_s + 0.5 k_d.  eps_alpha = 1.6: mean = 1e8 (2 - 1.6) + 3e8 (1.6 - 1) = 0.4e8 + 1.8e8 = 2.2e8."""
    K = st.prepare(st.RECTANGULAR, 0.0, 1e8, 3e8, 1.5, 0.0, 0.0, 0.0)
    assert [st.stiffness(K, s) for s in (0.0, 0.25, 0.5, 0.75)] == [3e8, 3e8, 1e8, 1e8]
    assert K[1] == pytest.approx(2e8, rel=1e-15)
    assert st.rectangular_mean(1e8, 3e8, 1.6) == pytest.approx(2.2e8, rel=1e-14)
    assert st.prepare(st.RECTANGULAR, 0.0, 1e8, 3e8, 1.6, 0.0, 0.0, 0.0)[1] == pytest.approx(2.2e8, rel=1e-14)


def test_constant():
    """k(s) = k, whatever the other models' parameters say (their wave would have the mean 2.2e8)."""
    K = st.prepare(st.CONSTANT, 2e8, 1e8, 3e8, 1.6, 2.5, -20.0, 0.0)
    assert K[1] == 2e8 and [st.stiffness(K, s) for s in (0.0, 0.3, 0.99)] == [2e8] * 3
    assert st.breakpoints(K) == ((0, 0.0), (0, 0.0))


def test_table_interpolation_and_mean():
    """Nodes 1, 2, 4, 8 (1e8 N/m) at s = 0, 1/4, 1/2, 3/4, periodic: s = 1/8 lies halfway from 1 to 2
    (1.5), s = 5/8 halfway from 4 to 8 (6), s = 7/8 halfway from 8 back to 1 (4.5); the mean of the
    periodic linear interpolant is the mean of the nodes, (1 + 2 + 4 + 8) / 4 = 3.75."""
    K = st.prepare(st.TABLE, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, table="1e8; 2e8 4e8,\t8e8\n")
    assert K[10] == (1e8, 2e8, 4e8, 8e8)
    assert K[1] == pytest.approx(3.75e8, rel=1e-15)
    got = [st.stiffness(K, s) for s in (0.0, 0.125, 0.25, 0.625, 0.875)]
    assert got == pytest.approx([1e8, 1.5e8, 2e8, 6e8, 4.5e8], rel=1e-14)
    (n1, s1), second = st.breakpoints(K)
    assert (n1, s1, second) == (4, 0.0, (0, 0.0))


def test_parse_table_accepts_plain_numbers_only():
    assert st.parse_table("1e8,, 2.5e8 ;3e8") == [1e8, 2.5e8, 3e8]  # an empty field is skipped, not the end
    for bad in ("1_0e8", "inf", "nan", "1e8, \uff12", "1e8, x"):  # \uff12: a full-width 2 (isdigit, not ASCII)
        with pytest.raises(ValueError, match="is not a number"):
            st.parse_table(bad)


def test_fourier_series_by_hand():
    """k(s) = 10 + cos(2 pi s) + sin(4 pi s) - sin(6 pi s) - cos(8 pi s) (each harmonic with one of its
    two coefficients zero, the other +-1):
    s = 1/8:  10 + sqrt2/2 + 1 - sqrt2/2 - (-1) = 12;
    s = 1/12: 10 + sqrt3/2 + sqrt3/2 - 1 - (-1/2) = 9.5 + sqrt3;
    s = 0:    10 + 1 + 0 - 0 - 1 = 10.  Without harmonics k(s) = k exactly."""
    K = st.prepare(st.FOURIER, 10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (1.0, 0.0, 0.0, 1.0, 0.0, -1.0, -1.0, 0.0))
    assert K[1] == 10.0
    assert st.stiffness(K, 1 / 8) == pytest.approx(12.0, abs=1e-13)
    assert st.stiffness(K, 1 / 12) == pytest.approx(9.5 + math.sqrt(3.0), abs=1e-13)
    assert st.stiffness(K, 0.0) == pytest.approx(10.0, abs=1e-13)
    plain = st.prepare(st.FOURIER, 10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert plain[9] == (0.0,) * 2 * st.N_HARMONICS  # the default: four (cos, sin) pairs, all zero
    assert [st.stiffness(plain, s) for s in (0.0, 0.3, 0.7)] == [10.0] * 3
    assert st.breakpoints(K) == ((0, 0.0), (0, 0.0))
    assert st.pairs_in_contact(K, 0.3) == 1


def test_lowest_finds_the_minimum_on_its_grid():
    """10 + 9 sin(2 pi s) is lowest, 10 - 9 = 1, at s = 3/4 = 540/720, a node of the 720-point grid."""
    K = st.prepare(st.FOURIER, 10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 9.0) + (0.0,) * 6)
    assert st.lowest(K) == pytest.approx(1.0, abs=1e-12)


# -- Cai, seed 004 eq. (5)-(7) by hand ----------------------------------------------------------------

def test_cai_single_pair_by_hand():
    """eps = 2, eps_alpha = 1, C_a = -1: k1/k_p = exp(-|(v - 1) / 1.125|^3) on 0 <= v <= 2, else 0.
    v = 1: exp(0) = 1; v = 1.5625: z = 0.5, exp(-1/8); v = 0.5: z = -4/9, exp(-64/729);
    v = 0 and v = 2 (the ends, still in contact): z = -+8/9, exp(-512/729)."""
    f = lambda v: st.cai_single_pair(v, 2.0, 1.0, -1.0)
    assert f(1.0) == 1.0
    assert f(1.5625) == pytest.approx(math.exp(-1 / 8), rel=1e-14)
    assert f(0.5) == pytest.approx(math.exp(-64 / 729), rel=1e-14)
    assert f(0.0) == pytest.approx(math.exp(-512 / 729), rel=1e-14)
    assert f(2.0) == pytest.approx(math.exp(-512 / 729), rel=1e-14)
    assert f(-0.5) == 0.0 and f(-1e-12) == 0.0 and f(2.0 + 1e-12) == 0.0 and f(2.5) == 0.0


def test_cai_total_by_hand():
    """eps = 2.5, eps_alpha = 16/9 (1.125 eps_alpha = 2), C_a = -8, k_p = 2 N/m given: three pairs at
    v = i + s, z = (v - 1.25) / 2.
    s = 0.25: v = 0.25, 1.25, 2.25, z = -1/2, 0, 1/2: K = 2 (e^-1 + 1 + e^-1) = 2 + 4/e.
    s = 0.75: v = 0.75, 1.75 (z = -+1/4: e^(-8/64) each), 2.75 > eps (out of contact): K = 4 e^(-1/8)."""
    K = st.prepare(st.CAI, 5e8, 0.0, 0.0, 16 / 9, 2.5, -8.0, 2.0)
    assert K[8] == 3 and K[7] == 2.0
    assert st.stiffness(K, 0.25) == pytest.approx(2.0 + 4.0 / math.e, rel=1e-14)
    assert st.stiffness(K, 0.75) == pytest.approx(4.0 * math.exp(-1 / 8), rel=1e-14)
    assert [st.pairs_in_contact(K, s) for s in (0.25, 0.5, 0.75)] == [3, 3, 2]


@pytest.mark.parametrize("k_p", [0.0, 1.0, 3e9])
def test_cai_mean_over_a_period(k_p):
    """The mean of K over a period is the single pair's integral over its contact length, k_p I
    (eq. 7: the pairs i + s tile 0 <= v < n_pairs): with k_p = 0 it is calibrated to k = 2e8, with k_p
    given it is k_p I whatever k says; both checked against a scipy quadrature of K(s) itself."""
    eps, eps_alpha, C_a = 2.6, 1.5, -3.0
    I, _ = quad(lambda v: math.exp(C_a * abs((v - eps / 2) / (1.125 * eps_alpha)) ** 3), 0.0, eps, epsrel=1e-13)
    K = st.prepare(st.CAI, 2e8, 0.0, 0.0, eps_alpha, eps, C_a, k_p)
    mean = k_p * I if k_p > 0.0 else 2e8
    assert K[1] == pytest.approx(mean, rel=1e-10)
    assert K[7] == pytest.approx(k_p if k_p > 0.0 else 2e8 / I, rel=1e-10)
    avg, _ = quad(lambda s: st.stiffness(K, s), 0.0, 1.0, points=[0.6], epsrel=1e-12, limit=200)
    assert avg == pytest.approx(mean, rel=1e-9)
