"""Co-simulation error against the monolithic reference shrinks with the step, with tooth separation."""
from __future__ import annotations

import pytest

from systems.verification.convergence import fitted_order, table


@pytest.mark.slow
def test_rattle_case_converges(fmu_dir):
    steps = [2.5e-5, 1.25e-5, 6.25e-6, 3.125e-6]
    # the reference at the solver's own steps: 7e-16 m of DTE from the max_step = 5e-6 s one, far
    # below the finest co-simulation's error, in a sixteenth of the time
    separated, rows = table(0.03, steps, fmu_dir, max_step=None)
    assert separated > 0.9  # the gear flies inside the backlash most of the time
    e_x = [r[1] for r in rows]
    e_w = [r[2] for r in rows]
    resid = [r[3] for r in rows]
    assert all(a > b for a, b in zip(e_x, e_x[1:])), e_x
    assert all(a > b for a, b in zip(e_w, e_w[1:])), e_w
    assert 1.5 < fitted_order(steps, e_x) < 5, e_x
    assert 1.5 < fitted_order(steps, e_w) < 5, e_w
    assert 0.8 < fitted_order(steps, resid) < 1.2, resid  # the bond energy residual is first order
    assert e_x[-1] < 1e-4 * 5e-5  # DTE error at the finest step: below 1e-4 of the half backlash


def test_orders_of_degenerate_inputs_are_nan_not_a_crash():
    import math

    from systems.verification.convergence import local_order

    assert abs(fitted_order([2e-5, 1e-5, 5e-6], [16.0, 4.0, 1.0]) - 2.0) < 1e-12
    assert math.isnan(fitted_order([1e-5], [1.0]))              # one step: no slope (was 0/0)
    assert math.isnan(fitted_order([1e-5, 1e-5], [1.0, 2.0]))   # one distinct step
    assert abs(fitted_order([2e-5, 1e-5, 5e-6], [4.0, 1.0, 0.0]) - 2.0) < 1e-12  # an exact 0 left out
    assert math.isnan(local_order(1.0, 0.0)) and abs(local_order(9.0, 1.0, 3.0) - 2.0) < 1e-12
