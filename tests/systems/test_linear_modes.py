"""The library's linearisation (systems.analysis.linear, modes) against mass and stiffness
matrices assembled by hand here, for each topology, about operating points worked out by hand.

The hand matrices are written independently of the library (levers of each element's deflection:
a mesh rb_a on the pinion, -rb_b on the gear, docs/conventions.md; a shaft -1, +1), as in
tests/systems/test_modes.py, which checks the same matrices against the co-simulation's free response: so
the library's generic K (finite differences of each block's kernel) meets the free response
through them.  Also checked by hand: the static equilibrium the library solves for (the clutch
angle of the driveline's steady state, the anti-backlash preload balance, the power split's
load sharing), and the Campbell crossings n = 60 f / (z r).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eigh

from systems.analysis.campbell import campbell
from systems.analysis.modes import modes
from systems.topologies import antibacklash, driveline, powersplit
from tests.support.hand_matrices import stiffness  # tests/hand_matrices.py: the hand assembly both modal tests use
from tests.support.paths import REPO


def hand_hz(M, K):
    return np.sqrt(np.clip(eigh(K, M, eigvals_only=True), 0.0, None)) / (2 * math.pi)


def driveline_hand(s, k_clutch):
    p = {name: v[0] for name, v in driveline.DEFAULTS.items()}
    rb_p, rb_c = s.param("mesh", "rb_a"), s.param("mesh", "rb_b")
    k_mesh = 2.4008e8  # seed 004 Table 1, gear 5: mean mesh stiffness
    M = np.diag([p["J_flywheel"], p["J_hub"], p["J_shaft"], 0.25e-3])
    K = stiffness(4, [(k_clutch, {0: 1.0, 1: -1.0}), (p["k_in"], {1: 1.0, 2: -1.0}), (k_mesh, {2: rb_p, 3: -rb_c})])
    return M, K, p


def test_driveline_steady_drive_stage():
    """The default driveline (Cai mesh, hysteresis, drag c_s): steady rotation where the drag takes
    the mean 2 N.m, w = T / c_s; the clutch in its drive stage at theta12 + (T - k1 theta12)/k2 =
    4.16 deg (seed 004 Fig. 7); the mesh unloaded, linearised closed on its mean stiffness."""
    s = driveline.build(gear=5)
    m = modes(s)
    M, K, p = driveline_hand(s, p_k2 := driveline.DEFAULTS["k2"][0])
    assert m.dofs == ["flywheel", "hub", "shaft", "gear"]
    np.testing.assert_allclose(m.M, M, rtol=1e-12)
    np.testing.assert_allclose(m.K, K, rtol=1e-6, atol=1e-6 * np.abs(K).max())
    np.testing.assert_allclose(m.frequencies, hand_hz(M, K), rtol=1e-6, atol=1e-3)
    assert m.frequencies[1:] == pytest.approx([45.68, 447.5, 5132.3], rel=1e-3)  # tests/systems/test_modes.py
    T, k1, th12 = p["T_mean"], p["k1"], p["theta12"]
    assert m.q[0] - m.q[1] == pytest.approx(th12 + (T - k1 * th12) / p_k2, rel=1e-9)
    assert math.degrees(m.q[0] - m.q[1]) == pytest.approx(4.16, abs=0.005)
    assert m.w[2] == pytest.approx(T / p["c_s"], rel=1e-9)  # the drag's steady speed
    assert m.C[2, 2] == pytest.approx(p["c_s"], rel=1e-6)   # drag as damping, nothing else at the shaft
    assert any("mesh: open" in n for n in m.notes)


def test_driveline_unloaded_idle_stage_and_open_mesh():
    """Without the mean torque the clutch sits at 0, in its idle stage k1 (seed 004's neutral linear
    model); with open=True the unloaded mesh keeps its zero stiffness: two rigid modes."""
    s = driveline.build(gear=5)
    m = modes(s, load=False)
    M, K, _ = driveline_hand(s, driveline.DEFAULTS["k1"][0])
    np.testing.assert_allclose(m.frequencies, hand_hz(M, K), rtol=1e-6, atol=1e-3)
    opened = modes(s, load=False, closed=False)
    assert np.count_nonzero(opened.frequencies == 0.0) == 2
    K_open = stiffness(4, [(driveline.DEFAULTS["k1"][0], {0: 1.0, 1: -1.0}), (driveline.DEFAULTS["k_in"][0], {1: 1.0, 2: -1.0})])
    np.testing.assert_allclose(opened.frequencies, hand_hz(M, K_open), rtol=1e-6, atol=1e-3)


def test_antibacklash_preload_balance_and_modes():
    """g1 against g2 (back flank) and g3 (drive flank), the spring between g2 and g3; constant mesh
    stiffness.  The equilibrium's preload T23 from the hand formula (tests/systems/test_topologies.py
    derives it), the frequencies 0, 9552.6, 21317.5 Hz of tests/systems/test_modes.py."""
    s = antibacklash.build(speed_rpm=0.0, preload_at=0)  # Tpre at theta2 = theta3
    k = 1.0e8
    for name in ("mesh12", "mesh13"):
        s.blocks[name].params.update(k_model="constant", k=k)
    m = modes(s)
    p = {name: v[0] for name, v in antibacklash.DEFAULTS.items()}
    rb1 = 0.5 * p["m"] * p["z1"] * math.cos(p["alpha"])
    rb2 = 0.5 * p["m"] * p["z2"] * math.cos(p["alpha"])
    ktor, Tpre, b, L2 = p["ktor"], p["Tpre"], p["backlash"], -p["T2"]
    M = np.diag([p["J1"], p["J2"], p["J3"]])
    K = stiffness(3, [(k, {0: rb1, 1: -rb2}), (k, {0: rb1, 2: -rb2}), (ktor, {1: -1.0, 2: 1.0})])
    np.testing.assert_allclose(m.K, K, rtol=1e-6, atol=1e-6 * np.abs(K).max())
    assert m.frequencies[1:] == pytest.approx([9552.6, 21317.5], rel=1e-4)
    np.testing.assert_allclose(m.frequencies, hand_hz(M, K), rtol=1e-6, atol=1e-3)
    T23 = (Tpre - ktor * b / rb2 - ktor * L2 / (rb2**2 * k)) / (1 + 2 * ktor / (rb2**2 * k))
    q1, q2, q3 = m.q
    x12, x13 = rb1 * q1 - rb2 * q2, rb1 * q1 - rb2 * q3
    assert x13 == pytest.approx(b / 2 + T23 / rb2 / k, rel=1e-7)                 # drive flank, F13 = T23 / rb2
    assert x12 == pytest.approx(-(b / 2 + (L2 + T23) / rb2 / k), rel=1e-7)       # back flank
    assert m.zeta[1] > 0 and m.damped  # the blocks' damping (zeta 0.08 on mesh and spring) is seen


def test_powersplit_equal_share_and_modes():
    """Nine inertias between the held input pinions and the loaded output: the build's equal-share
    equilibrium is the static one, and the frequencies are the hand matrices' (19.23 .. 1384.6 Hz)."""
    s = powersplit.build(speed_rpm=0.0, e1=0.0, e2=0.0)
    m = modes(s)
    p = {name: v[0] for name, v in powersplit.DEFAULTS.items()}
    cb = math.cos(p["beta"])
    k1, k2, k_s = p["k1"] * cb, p["k2"] * cb, p["k_s"]
    dofs = ["out"] + [f"g{g}{st}" for st in "HL" for g in "2345"]
    idx = {d: i for i, d in enumerate(m.dofs)}
    assert sorted(m.dofs) == sorted(dofs) and m.held == ["inH", "inL"]
    M = np.diag([p["J6"] if d == "out" else p[f"J2{d[2]}"] if d[1] in "23" else p["J4"] for d in m.dofs])
    elements = []
    for st in "HL":
        rb2, rb4, rb6 = s.param(f"m12{st}", "rb_b"), s.param(f"m46{st}", "rb_a"), s.param(f"m46{st}", "rb_b")
        for g2, g4 in (("2", "4"), ("3", "5")):
            i2, i4 = idx[f"g{g2}{st}"], idx[f"g{g4}{st}"]
            elements += [(k1, {i2: -rb2}), (k_s, {i2: -1.0, i4: 1.0}), (k2, {i4: rb4, idx["out"]: -rb6})]
    K = stiffness(9, elements)
    np.testing.assert_allclose(m.K, K, rtol=1e-6, atol=1e-6 * np.abs(K).max())
    assert m.frequencies == pytest.approx([19.23, 470.6, 470.6, 499.5, 499.5, 1353.7, 1353.7, 1353.7, 1384.6],
                                          rel=1e-3)
    start = np.array([s.blocks[d].params.get("phi_start", 0.0) for d in m.dofs])
    np.testing.assert_allclose(m.q, start, rtol=1e-7, atol=1e-12)  # topologies/powersplit.py's hand equilibrium


def test_campbell_crossings_by_hand():
    """Power split at 3000 rpm HP: the II-stage mesh order is z4 (z1H / z2H), the LP I-stage order
    z1L (z1H/z2H)(z2L/z1L) = z1H z2L / z2H; each crossing at n = 60 f / order."""
    s = powersplit.build(speed_rpm=3000.0)
    m = modes(s)
    c = campbell(s, m, (1000.0, 6000.0), input="inH", harmonics=(1, 2))
    p = {name: v[0] for name, v in powersplit.DEFAULTS.items()}
    o_II = p["z4"] * p["z1H"] / p["z2H"]
    o_IL = p["z1H"] * p["z2L"] / p["z2H"]
    orders = {o.label: o.order for o in c.orders}
    assert orders["m46H/m46L/m56H/m56L mesh x1"] == pytest.approx(o_II, rel=1e-12)
    assert orders["m12H/m13H mesh x1"] == pytest.approx(p["z1H"], rel=1e-12)
    assert orders["m12L/m13L mesh x1"] == pytest.approx(o_IL, rel=1e-12)
    assert orders["m46H/m46L/m56H/m56L mesh x2"] == pytest.approx(2 * o_II, rel=1e-12)
    f = m.frequencies
    want = sorted(60 * fi / o for o in (o_II, 2 * o_II, p["z1H"], 2 * p["z1H"], o_IL, 2 * o_IL) for fi in f
                  if 1000 <= 60 * fi / o <= 6000)
    got = sorted(x.rpm for x in c.crossings if "mesh" in x.order)
    assert got == pytest.approx(want, rel=1e-12)
    # the crossings issue #11 lists near seed 003's peaks: 2030-2150, 2540-2760, 4060-4310 rpm
    for lo, hi in ((2025, 2160), (2535, 2760), (4055, 4312)):
        assert any(lo <= r <= hi for r in got)


def test_system_file_and_the_modes_command(tmp_path):
    """A system file (studies/systems/sdof_backlash.toml): two free gears on one mesh, whose mode is
    sqrt(k / m_e) / 2 pi, 1/m_e = rb_a^2/J_a + rb_b^2/J_b (the file's header); through the real
    command, which writes modes.json."""
    import json
    import os
    import subprocess
    import sys

    root = REPO
    k, rb, J = 2e8, 0.05, 1e-3
    want = math.sqrt(k * 2 * rb**2 / J) / (2 * math.pi)
    env = dict(os.environ, PYTHONPATH=str(root))
    p = subprocess.run([sys.executable, "-m", "systems.commands.modes", "--system",
                        str(root / "studies" / "systems" / "sdof_backlash.toml"), "--out", str(tmp_path)],
                       capture_output=True, text=True, env=env, cwd=root)
    assert p.returncode == 0, p.stderr
    d = json.loads((tmp_path / "modes.json").read_text())
    assert [m["f_Hz"] for m in d["modes"]] == pytest.approx([0.0, want], rel=1e-6, abs=1e-3)
    assert d["modes"][1]["strain_energy"] == pytest.approx({"mesh": 1.0}, rel=1e-9)
    bad = subprocess.run([sys.executable, "-m", "systems.commands.modes", "powersplit", "--at", "nope=1"],
                         capture_output=True, text=True, env=env, cwd=root)
    assert bad.returncode == 2 and "'nope' is not an inertia" in bad.stderr
