"""The start state is a topology parameter (systems.topologies.with_start): from rest, or at the
quasi-static operating point under the mean loads.  Held against closed forms of the driveline
(seed 004's clutch stage law, the drag balance, d'Alembert's uniform acceleration), which the
library's equilibrium solver does not use: a run started there stays there, one started from rest
rattles; the point follows block parameters set after the build; metrics.json and the study table
say which start a run had."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from systems.commands.sets import make_system
from systems.engines.run import run
from systems.topologies import antibacklash, base_radii, driveline, powersplit

T = 2.0  # N.m, the driveline's mean engine torque (T_mean)


def _twist(system, torque):
    """Seed 004 eq. (1): the clutch's two-stage law solved for the twist under a torque."""
    k1, k2, th12 = (system.param("clutch", k) for k in ("k1", "k2", "theta12"))
    return torque / k1 if torque <= k1 * th12 else th12 + (torque - k1 * th12) / k2


def test_the_loaded_operating_point_is_held_and_rest_is_not():
    s = driveline.build(start="operating", T_amp=0.0, stop=0.2)
    r = run(s, "compiled")
    c_s = s.param("drag_shaft", "d_load")
    rb_a, rb_b = base_radii(s, "mesh")
    assert np.allclose(-r["clutch.phi_rel"], _twist(s, T), rtol=0, atol=1e-12)   # 4.16 deg: theta12 + (T - k1 theta12)/k2
    assert math.isclose(math.degrees(_twist(s, T)), 4.16, rel_tol=1e-12)
    # the drag takes the whole torque (to the equilibrium solver's tolerance, 1e-10 of the torques)
    assert np.allclose(r["shaft.w"], T / c_s, rtol=1e-9, atol=0)
    assert np.allclose(r["gear.w"], T / c_s * rb_a / rb_b, rtol=1e-9, atol=0)
    assert np.abs(r["mesh.x"]).max() < 1e-10                                      # the unloaded gear mid-backlash (b/2 = 5e-5 m)
    assert r["mesh.impacts"][-1] == 0 and np.abs(r["gear.a"]).max() == 0.0
    assert s.info["start"] == "operating" and "steady rotation" in s.info["start_notes"][0]
    rest = run(driveline.build(T_amp=0.0, stop=0.2), "compiled")
    assert rest["mesh.impacts"][-1] > 10  # the same system from rest: the decay of its start rattles (25 in 0.2 s)


def test_without_drag_it_starts_on_the_uniformly_accelerating_equilibrium():
    s = driveline.build(start="operating", T_amp=0.0, c_s=0.0, stop=0.2)
    r = run(s, "compiled")
    rb_a, rb_b = base_radii(s, "mesh")
    i = rb_a / rb_b
    J = s.param("flywheel", "J"), s.param("hub", "J"), s.param("shaft", "J"), s.param("gear", "J") * i * i
    a = T / sum(J)  # d'Alembert: the whole driveline as one inertia
    # the clutch carries what accelerates the rest (the mesh's stiffness varying under the gear's small
    # torque moves it in the eighth digit)
    assert np.allclose(-r["clutch.phi_rel"], _twist(s, a * sum(J[1:])), rtol=1e-6, atol=0)
    t = r.time[r.time > 0.01]
    # the inertias' leapfrog starts half a step behind (w at t_{1/2}): a h / 2 of speed, 2e-4 of a at 0.01 s
    assert np.allclose(r["shaft.w"][r.time > 0.01], a * t, rtol=1e-3, atol=0)
    assert np.allclose(r["gear.w"][-1] / r["shaft.w"][-1], i, rtol=1e-4)
    b = s.param("mesh", "b")
    assert np.all(r["mesh.x"] > b / 2)  # on its drive flank throughout: the gear is driven, never flies


def test_the_point_follows_block_parameters_set_after_the_build(tmp_path):
    s = make_system("driveline", ["start=operating", "T_amp=0", "clutch.k2=5 N*m/deg"])
    r = run(s, "compiled", stop=0.05)
    assert s.param("clutch", "k2") == pytest.approx(5.0 / math.radians(1.0))
    assert np.allclose(-r["clutch.phi_rel"], _twist(s, T), rtol=0, atol=1e-12)  # 4.32 deg with the new k2
    assert math.isclose(math.degrees(_twist(s, T)), 4.32, rel_tol=1e-12)
    from systems.commands.run import main

    out = tmp_path / "run"
    assert main(["driveline", "--set", "start=operating", "--stop", "0.01", "--no-plots", "--no-progress",
                 "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["start"]["state"] == "operating" and m["start"]["notes"]
    # a start the topology does not know: bad input (exit 2), named with the allowed ones
    assert main(["driveline", "--set", "start=moving", "--stop", "0.01", "--out", str(tmp_path / "no")]) == 2


def test_a_start_other_than_rest_or_operating_is_refused():
    with pytest.raises(ValueError, match="start = 'moving'; allowed: 'rest', 'operating'"):
        driveline.build(start="moving")


def _flange_speed(system, mesh, flange):
    """The start speed of what turns a mesh's flange: an inertia's w_start, a speed source's w0."""
    (c,) = [c for c in system.connections if c.dst == mesh and c.input == f"w_{flange}"]
    node = system.blocks[c.src]
    return node.params["w_start"] if node.type == "Inertia" else system.param(c.src, "w0")


@pytest.mark.parametrize("mod", [antibacklash, powersplit])
def test_every_topology_starts_at_its_operating_point_on_request(mod):
    """The other topologies, held to their gear geometry (not to the equilibrium solver): at the
    operating point every mesh turns without slip along its line of action, rb_a |w_a| = rb_b |w_b|
    from the base radii, and the train turns; the first accelerations are no larger than from
    rest (the antibacklash gear's fall 280-fold, 5e6 to 1.8e4 rad/s^2; the power split's are its
    sources' harmonics either way, equal to 2e-13)."""
    s = mod.build(start="operating")
    assert s.info["start"] == "operating"
    meshes = [n for n, b in s.blocks.items() if b.type == "GearMesh"]
    assert meshes
    for m in meshes:
        rb_a, rb_b = base_radii(s, m)
        va, vb = rb_a * abs(_flange_speed(s, m, "a")), rb_b * abs(_flange_speed(s, m, "b"))
        assert va > 1.0 and va == pytest.approx(vb, rel=1e-9), (m, va, vb)  # m/s on the line of action
    first = {}
    for state in ("rest", "operating"):
        r = run(mod.build(start=state, stop=0.002), "compiled")
        first[state] = max(np.abs(r[n][:20]).max() for n in r.names if n.endswith(".a"))
    assert first["operating"] <= first["rest"] * (1 + 1e-9)


def test_the_settling_check_is_welch_s_interval_on_the_window_s_halves():
    """metrics.settling against scipy's Welch t-test on the same batch ratios: its interval of the
    halves' difference holds scipy's (it floors the Welch degrees of freedom, so it is a little
    wider, never narrower); a decaying series is unsettled, a stationary one settled."""
    from scipy import stats

    from systems.analysis.metrics import settling
    from systems.analysis.sums import Sums

    rng = np.random.default_rng(7)
    n = 10_000
    t = np.arange(n) / n
    f = 1.0 + 0.1 * rng.standard_normal(n)
    for g, expected in ((1.0 + 0.5 * rng.standard_normal(n), True), ((1.0 + 3.0 * np.exp(-t / 0.5)) * (1.0 + 0.5 * rng.standard_normal(n)), False)):
        sums = Sums(n)
        sums.add(0, g2=g * g, f2=f * f)
        got = settling(sums, "g2", "f2")
        ri2 = (g * g).reshape(10, -1).mean(axis=1) / (f * f).mean()  # from the arrays: 10 batches, n % 10 == 0
        ref = stats.ttest_ind(ri2[5:], ri2[:5], equal_var=False).confidence_interval(0.95)
        lo, hi = got["drift_ci95"]
        assert lo <= ref.low and hi >= ref.high and (hi - lo) <= 1.15 * (ref.high - ref.low)
        assert got["settled"] is expected and bool(ref.low <= 0.0 <= ref.high) is expected
        halves = [np.sqrt(np.mean((g * g)[sl]) / np.mean((f * f)[sl])) for sl in (slice(0, n // 2), slice(n // 2, n))]
        assert np.allclose(got["halves"], halves, rtol=1e-12)


def test_the_no_drag_driveline_from_rest_is_flagged_unsettled_and_from_its_operating_point_is_not(tmp_path):
    """Seed 004's undamped driveline (c_s = 0, Figs. 6a, 6b, 10, 11): from rest its RI over the
    default 1-2 s window is the decay of the start (1700 impacts/s, halves 3.70 and 3.24); from the
    accelerating equilibrium it has no impact at all, and its halves agree (1.326, 1.328)."""
    from systems.commands.run import main

    got = {}
    for start in ("rest", "operating"):
        out = tmp_path / start
        assert main(["driveline", "--set", "c_s=0", "--set", f"start={start}", "--no-plots", "--no-progress",
                     "--out", str(out)]) == 0
        got[start] = json.loads((out / "metrics.json").read_text())
    rest, op = got["rest"], got["operating"]
    assert rest["metrics"]["RI_settled"] is False and rest["metrics"]["impacts_per_s"] > 1000
    assert any(w.startswith("unsettled: RI is") for w in rest["resolution"]["warnings"])
    assert op["metrics"]["RI_settled"] is True and op["metrics"]["impacts_per_s"] == 0
    assert not any(w.startswith("unsettled") for w in op["resolution"]["warnings"])
