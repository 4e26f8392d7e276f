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


def test_breakpoints_where_a_pair_enters_and_leaves():
    assert st.breakpoints(cai(2.75, 1.6)) == ((1, 0.0), (1, 0.75))
    assert st.breakpoints(cai(2.25, 1.6)) == ((1, 0.0), (1, 0.25))
    assert st.breakpoints(cai(2.0, 1.6)) == ((1, 0.0), (0, 0.0))  # leave = 1: the same place as s = 0
    (n1, s1), (n2, s2) = st.breakpoints(st.prepare(st.RECTANGULAR, 0.0, 1e8, 2e8, 1.6, 0.0, 0.0, 0.0))
    assert (n1, s1, n2) == (1, 0.0, 1) and s2 == pytest.approx(0.6, abs=1e-15)
    assert st.breakpoints(st.prepare(st.RECTANGULAR, 0.0, 1e8, 2e8, 1.0, 0.0, 0.0, 0.0))[1] == (0, 0.0)
    assert st.breakpoints(st.prepare(st.TABLE, 0, 0, 0, 0, 0, 0, 0, table="1e8, 2e8, 3e8")) == ((3, 0.0), (0, 0.0))
    assert st.breakpoints(st.prepare(st.CONSTANT, 2e8, 0, 0, 1.6, 0, 0, 0)) == ((0, 0.0), (0, 0.0))
