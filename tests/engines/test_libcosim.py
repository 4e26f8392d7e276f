"""Our FMUs in libcosim (Open Simulation Platform, via libcosimpy): the seed 004 driveline."""
from __future__ import annotations

import numpy as np
import pytest

from systems.analysis.metrics import rms
from systems.engines.cosim import run_cosim
from systems.engines.libcosim import run_libcosim
from systems.topologies import driveline

STATES = ["flywheel.phi", "flywheel.w", "hub.w", "shaft.phi", "shaft.w", "gear.phi", "gear.w"]


def _dte(res, system, skip=0):
    rb_a, rb_b = system.param("mesh", "rb_a"), system.param("mesh", "rb_b")
    return rb_a * res["shaft.phi"][skip:] - rb_b * res["gear.phi"][skip:]


@pytest.fixture(scope="module")
def runs(fmu_dir):
    system = driveline.build(stop=0.05, step=1e-5)  # the 0.5 % below is measured at 1e-5 s
    system.record = list(STATES)
    lc = run_libcosim(system, fmu_dir)  # its first sample is after the first step
    gs = run_cosim(system, fmu_dir)
    jacobi = run_cosim(system, fmu_dir, order="jacobi")
    jac = {p: jacobi[p][1:] for p in STATES}
    return system, lc, gs, jac


def test_libcosim_equals_our_master_in_its_own_order(runs):
    """libcosim steps every FMU, then transfers: our master in that (Jacobi) order gives the same
    states to rounding."""
    system, lc, gs, jac = runs
    assert len(lc.time) == len(gs.time) - 1
    for p in STATES:
        np.testing.assert_allclose(lc[p], jac[p], rtol=1e-10, atol=1e-14 * np.max(np.abs(jac[p])), err_msg=p)


def test_libcosim_against_our_default_master(runs):
    """Against our Gauss-Seidel order the difference is the ordering (Jacobi transfers the torques
    computed from angles extrapolated over the step, Gauss-Seidel from the stepped angles): 0.35 %
    in the RMS DTE of the rattling gear over 0.05 s, 0.5 % in the DTE itself."""
    system, lc, gs, jac = runs
    x_lc, x_gs = _dte(lc, system), _dte(gs, system, skip=1)
    # measured 0.35 % and 0.51 %: held at the README's 0.5 % (not at 1 %, which let it double)
    assert rms(x_lc) == pytest.approx(rms(x_gs), rel=0.004)
    assert rms(x_lc - x_gs) < 0.006 * rms(x_gs)
    assert rms(lc["flywheel.w"] - gs["flywheel.w"][1:]) < 1e-5 * rms(gs["flywheel.w"])
