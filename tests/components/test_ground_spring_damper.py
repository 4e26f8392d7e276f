"""GroundSpringDamper (components/ground.py), added with no edit outside components/: an inertia on
it is a damped oscillator, J phi'' + d phi' + c (phi - phi0) = 0, whose solution is known in closed
form; every engine runs it (through the block's FMU where the engine runs FMUs), the co-simulation
engines agree to the bit, and the energy it reports dissipated closes the balance."""
from __future__ import annotations

import math

import numpy as np
import pytest

from systems.engines.run import run
from systems.model import Block, System

J, C, D, PHI0, AMP = 0.01, 100.0, 0.05, 0.2, 0.01   # kg.m2, N.m/rad, N.m.s/rad, rad, rad
WN = math.sqrt(C / J)                                 # 100 rad/s
ZETA = D / (2.0 * math.sqrt(C * J))                   # 0.025
WD = WN * math.sqrt(1.0 - ZETA * ZETA)


def exact(t):
    """phi(t) and w(t) from phi(0) = phi0 + AMP, w(0) = 0."""
    e = np.exp(-ZETA * WN * t)
    s, c = np.sin(WD * t), np.cos(WD * t)
    k = ZETA / math.sqrt(1.0 - ZETA * ZETA)
    phi = PHI0 + AMP * e * (c + k * s)
    w = -AMP * e * WN / math.sqrt(1.0 - ZETA * ZETA) * s
    return phi, w


def system(stop=0.2):
    blocks = {"J": Block("Inertia", {"J": J, "phi_start": PHI0 + AMP}),
              "mount": Block("GroundSpringDamper", {"c": C, "d": D, "phi0": PHI0})}
    conns = ["J.phi -> mount.phi", "J.w -> mount.w", "mount.tau -> J.tau_a"]
    return System("mount", blocks, conns, record=["J.phi", "J.w", "mount.tau", "mount.E_diss"], step=2e-5,
                  stop=stop, output_interval=1e-4)


@pytest.fixture(scope="module")
def runs(fmu_dir):
    out = {}
    for engine in ("compiled", "fmu", "fmpy", "libcosim"):
        out[engine] = run(system(), engine, fmu_dir=fmu_dir)
    out["monolithic"] = run(system(), "monolithic")
    return out


@pytest.mark.parametrize("engine", ["compiled", "fmu", "fmpy", "libcosim", "monolithic"])
def test_damped_oscillation_matches_the_closed_form(runs, engine):
    r = runs[engine]
    phi, w = exact(r.time)
    # leapfrog at wn h = 2e-3 and the held damper torque: errors of order (wn h)^2 and zeta wn h, far below 1e-3
    tol = 1e-9 if engine == "monolithic" else 1e-3
    assert np.max(np.abs(r["J.phi"] - phi)) < tol * AMP
    assert np.max(np.abs(r["J.w"] - w)) < tol * AMP * WN
    # its constitutive law at the recorded states; libcosim (Jacobi) records the torque its FMU computed
    # from the angle carried to the step's end, phi + w h, which differs from the inertia's by O(h^2 a)
    law = 1e-3 if engine == "libcosim" else 1e-9
    assert np.max(np.abs(r["mount.tau"] + C * (r["J.phi"] - PHI0) + D * r["J.w"])) < law * C * AMP


def test_co_simulation_engines_agree_to_the_bit(runs):
    # the compiled loop, the C master and the Python master run the same kernels in the same order
    for engine in ("fmu", "fmpy"):
        for name in ("J.phi", "J.w", "mount.tau", "mount.E_diss"):
            assert np.array_equal(runs[engine][name], runs["compiled"][name]), (engine, name)


def test_dissipated_energy_closes_the_balance(runs):
    # fixed steps: the power held over each step sums to the energy lost (the monolithic reference
    # commits the same rule per accepted solver step, which is as coarse as its adaptive steps)
    r = runs["compiled"]
    stored = 0.5 * J * r["J.w"] ** 2 + 0.5 * C * (r["J.phi"] - PHI0) ** 2
    start = 0.5 * C * AMP ** 2
    lost = start - stored
    assert lost[-1] > 0.5 * start  # zeta wn T = 0.5: most of it is gone, so the check has teeth
    assert np.max(np.abs(r["mount.E_diss"] - lost)) < 2e-3 * start


def test_linearised_mode_is_the_oscillators():
    # the linearisation takes the block from its kernel like any other: f = sqrt(c/J)/2 pi, zeta = d/(2 sqrt(cJ))
    from systems.analysis.modes import modes

    m = modes(system())
    assert m.frequencies[0] == pytest.approx(WN / (2.0 * math.pi), rel=1e-6)
    assert m.zeta[0] == pytest.approx(ZETA, rel=1e-6)
