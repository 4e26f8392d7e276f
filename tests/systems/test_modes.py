"""Natural frequencies of each topology from mass and stiffness matrices assembled by hand in this
file, against the co-simulation's free response (the FMUs in the compiled FMU master).

Each topology is held at an operating point where it is linear: teeth closed on one flank by a
static torque, constant mesh stiffness, the clutch in its drive stage without hysteresis, no
damping and no excitation.  From that equilibrium (worked out by hand) plus a small random
displacement of every inertia, the co-simulation runs free.  The frequencies come from a fit: the
Inertia's leapfrog makes the recorded angles obey q_{n+1} - 2 q_n + q_{n-1} = -h^2 M^-1 K q_n + c
exactly for a linear undamped system, so a least-squares fit of G = h^2 M^-1 K (and the constant
c) to the record gives the co-simulation's own M^-1 K; its eigenvalues are omega^2.  A contact
that opened, a force counted twice or a wrong lever arm would leave a residual or move a
frequency (a mesh force twice too large moves its mode by sqrt 2).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eigh

from systems.engines.fmu_master import run_fmu_compiled
from systems.topologies import antibacklash, driveline, powersplit
from tests.support.hand_matrices import stiffness  # tests/hand_matrices.py: the hand assembly both modal tests use



def fitted_frequencies(runs, dofs, h):
    """Fit G in q_{n+1} - 2 q_n + q_{n-1} = -G q_n + c_run over one or more free responses (a
    constant per run); omega = sqrt(eig(G)) / h, and the fit's relative residual.  Modes of one
    frequency show only a cos and a sin pattern in one response, so a triple one needs two runs."""
    Ys, Xs = [], []
    for j, r in enumerate(runs):
        q = np.column_stack([r[f"{d}.phi"] for d in dofs])
        q = q - q[len(q) // 2]  # about a point in the record: keeps the regression well scaled
        Ys.append(q[2:] - 2 * q[1:-1] + q[:-2])
        const = np.zeros((len(q) - 2, len(runs)))
        const[:, j] = 1.0
        Xs.append(np.column_stack([q[1:-1], const]))
    Y, X = np.vstack(Ys), np.vstack(Xs)
    coef, *_ = np.linalg.lstsq(X, Y, rcond=None)
    G = -coef[:len(dofs)].T
    residual = np.linalg.norm(Y - X @ coef) / np.linalg.norm(Y)
    w2 = np.sort(np.linalg.eigvals(G).real) / h**2
    return np.sqrt(np.clip(w2, 0.0, None)), residual


def hand_frequencies(M, K):
    return np.sqrt(np.clip(eigh(K, M, eigvals_only=True), 0.0, None))


def run_free(fmu_dir, system, dofs, n_steps):
    system.record = [f"{d}.phi" for d in dofs] + [f"{m}.side" for m, b in system.blocks.items()
                                                   if b.type == "GearMesh"]
    system.stop = n_steps * system.step
    system.output_interval = system.step
    return run_fmu_compiled(system, fmu_dir)


def perturb(system, start, scale, rng):
    """phi_start = the hand equilibrium + a random displacement of size scale [rad]."""
    for dof, phi in start.items():
        system.blocks[dof].params["phi_start"] = phi + scale * rng.uniform(-1, 1)


def check(fmu_dir, system, dofs, M, K, scale, start, n_steps=3000, skip_rigid=True, n_runs=1, seed=15):
    # each test its own generator: the displacements must not depend on which tests ran before
    rng = np.random.default_rng(seed)
    runs = []
    for _ in range(n_runs):
        perturb(system, start, scale, rng)
        r = run_free(fmu_dir, system, dofs, n_steps)
        for name in r.names:
            if name.endswith(".side"):
                assert np.all(r[name] == r[name][0]) and r[name][0] != 0, f"{name}: the contact must stay closed"
        runs.append(r)
    got, residual = fitted_frequencies(runs, dofs, system.step)
    want = hand_frequencies(M, K)
    assert residual < 1e-6, residual
    lo = 1 if skip_rigid else 0
    if skip_rigid:  # the free-free rigid mode
        assert got[0] < 1e-3 * want[1]
    np.testing.assert_allclose(got[lo:], want[lo:], rtol=1e-6)
    return want / (2 * math.pi)


def test_driveline_modes(fmu_dir):
    """Flywheel - clutch (drive stage, k2) - hub - input shaft k_in - shaft - mesh - gear, the gear
    held by a constant resisting torque that balances 20 N.m on the flywheel.  Frequencies
    0, 45.68, 447.5, 5132.3 Hz (gear 5)."""
    T = 20.0
    s = driveline.build(gear=5, T_mean=T, T_amp=0.0, c_s=0.0, H1=0.0, H2=0.0, gamma=0.0, step=5e-6)
    p = {name: v[0] for name, v in driveline.DEFAULTS.items()}
    rb_p, rb_c = s.param("mesh", "rb_a"), s.param("mesh", "rb_b")
    k_mesh = 2.4008e8  # seed 004 Table 1, gear 5: mean mesh stiffness, held constant
    s.blocks["mesh"].params.update(k_model="constant", k=k_mesh)
    s.blocks["drag_gear"].params.update(T_load=T * rb_c / rb_p, d_load=0.0)
    k1, k2, th12, k_in, b = p["k1"], p["k2"], p["theta12"], p["k_in"], p["backlash"]
    # the static chain, gear at 0: mesh F = T/rb_p, shaft twist T/k_in, clutch on its second stage
    phi_shaft = (b / 2 + T / rb_p / k_mesh) / rb_p
    phi_hub = phi_shaft + T / k_in
    phi_fly = phi_hub + th12 + (T - k1 * th12) / k2
    start = {"flywheel": phi_fly, "hub": phi_hub, "shaft": phi_shaft, "gear": 0.0}
    dofs = list(start)
    M = np.diag([p["J_flywheel"], p["J_hub"], p["J_shaft"], 0.25e-3])  # gear 5's unloaded gear (Table 1)
    K = stiffness(4, [(k2, {0: 1.0, 1: -1.0}), (k_in, {1: 1.0, 2: -1.0}), (k_mesh, {2: rb_p, 3: -rb_c})])
    f = check(fmu_dir, s, dofs, M, K, scale=2e-7, start=start)
    assert f[1:] == pytest.approx([45.68, 447.5, 5132.3], rel=1e-3)


def test_antibacklash_modes(fmu_dir):
    """Pinion g1 against g2 (back flank) and g3 (drive flank), g2 ~ ktor ~ g3, at rest under the
    preload and the balanced T1, T2; constant mesh stiffness 1e8 N/m, no damping.  Frequencies
    0, 9552.6 Hz (g2 and g3 against each other through the pinion) and 21317.5 Hz."""
    s = antibacklash.build(speed_rpm=0.0, zeta=0.0, zeta_spring=0.0, preload_at=0)  # Tpre at theta2 = theta3
    k = 1.0e8
    for m in ("mesh12", "mesh13"):
        s.blocks[m].params.update(k_model="constant", k=k)
    p = {name: v[0] for name, v in antibacklash.DEFAULTS.items()}
    rb1 = 0.5 * p["m"] * p["z1"] * math.cos(p["alpha"])
    rb2 = 0.5 * p["m"] * p["z2"] * math.cos(p["alpha"])
    ktor, Tpre, b, L2 = p["ktor"], p["Tpre"], p["backlash"], -p["T2"]
    T23 = (Tpre - ktor * b / rb2 - ktor * L2 / (rb2**2 * k)) / (1 + 2 * ktor / (rb2**2 * k))
    F13, F12 = T23 / rb2, -(L2 + T23) / rb2
    start = {"g1": 0.0, "g2": (b / 2 - F12 / k) / rb2, "g3": -(b / 2 + F13 / k) / rb2}
    M = np.diag([p["J1"], p["J2"], p["J3"]])
    K = stiffness(3, [(k, {0: rb1, 1: -rb2}), (k, {0: rb1, 2: -rb2}), (ktor, {1: -1.0, 2: 1.0})])
    f = check(fmu_dir, s, list(start), M, K, scale=1e-6, start=start)
    assert f[1:] == pytest.approx([9552.6, 21317.5], rel=1e-4)


@pytest.mark.slow
def test_powersplit_modes(fmu_dir):
    """Nine inertias between two inputs held at rest (speed sources) and the loaded output; eight
    meshes (k cos(beta), seed 003 eq. 6) and four linkage shafts, no damping or transmission error,
    about the build's equal-share equilibrium.  Frequencies 19.23, 470.6 (x2), 499.5 (x2),
    1353.7 (x3), 1384.6 Hz."""
    s = powersplit.build(speed_rpm=0.0, zeta=0.0, zeta_s=0.0, e1=0.0, e2=0.0,
                        k_ripple1=0.0, k_ripple2=0.0)  # the hand model: constant mesh stiffness
    p = {name: v[0] for name, v in powersplit.DEFAULTS.items()}
    cb = math.cos(p["beta"])
    k1, k2, k_s = p["k1"] * cb, p["k2"] * cb, p["k_s"]
    dofs = ["out"] + [f"g{g}{st}" for st in "HL" for g in "2345"]
    idx = {d: i for i, d in enumerate(dofs)}
    M = np.diag([p["J6"]] + [p[f"J2{st}"] if g in "23" else p["J4"] for st in "HL" for g in "2345"])
    elements = []
    for st in "HL":
        rb2, rb4, rb6 = s.param(f"m12{st}", "rb_b"), s.param(f"m46{st}", "rb_a"), s.param(f"m46{st}", "rb_b")
        for g2, g4 in (("2", "4"), ("3", "5")):
            i2, i4 = idx[f"g{g2}{st}"], idx[f"g{g4}{st}"]
            elements += [(k1, {i2: -rb2}),  # the input pinion is held: x1 = -rb2 phi2
                         (k_s, {i2: -1.0, i4: 1.0}),
                         (k2, {i4: rb4, idx["out"]: -rb6})]
    K = stiffness(len(dofs), elements)
    start = {d: s.blocks[d].params.get("phi_start", 0.0) for d in dofs}
    # 4000 steps (20 ms, 0.4 of a period of the slowest mode, the heavy I-stage gears on their
    # shafts at 19 Hz): the leapfrog's recurrence is exact, so the fit needs every mode to move,
    # not a whole period of it (3000 steps passed at 1e-6 for seeds 3, 7 and 15; 12000 cost 4x)
    f = check(fmu_dir, s, dofs, M, K, scale=1e-6, start=start, n_steps=4000, skip_rigid=False,
              n_runs=3)  # a triple mode needs two responses; with two the fit was singular for most draws
    assert f == pytest.approx([19.23, 470.6, 470.6, 499.5, 499.5, 1353.7, 1353.7, 1353.7, 1384.6], rel=1e-3)
