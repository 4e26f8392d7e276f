"""Each topology against a static balance worked out by hand (not by the code under test)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.units import DEG
from systems.engines.fmu_master import run_fmu_compiled
from systems.engines.compiled import run_compiled
from systems.topologies import antibacklash, base_radii, driveline, powersplit
from tests.support.involute_plane import Pair, pairs_at, two_pair_zones  # tests/: the plane construction


def test_driveline_clutch_operating_point(fmu_dir):
    """With the drag c_s downstream of the clutch, the mean engine torque 2 N.m passes the clutch:
    dtheta = theta12 + (2 - k1 theta12) / k2 = 4.16 deg (seed 004 Fig. 7), without hysteresis."""
    s = driveline.build(H1=0.0, H2=0.0, stop=1.2, step=2e-5, output_interval=1e-3)
    # the compiled engine: the FMU co-simulation's twin to the bit (tests/verification/test_regression.py), a
    # hundred times faster over the 1.2 s the clutch needs to settle
    r = run_compiled(s).after(1.0)
    k1, k2, th = 0.1 / DEG, 10 / DEG, 4 * DEG
    expected = th + (2.0 - k1 * th) / k2
    assert expected / DEG == pytest.approx(4.16, abs=0.005)
    assert -r["clutch.phi_rel"].mean() == pytest.approx(expected, rel=2e-3)
    assert r["shaft.w"].mean() == pytest.approx(2.0 / 0.5, rel=0.02)  # drag balances the mean torque


@pytest.mark.parametrize("reverse", [0, 1])
def test_antibacklash_static_balance_both_directions(fmu_dir, reverse):
    """g3: T23 = rb2 F13; g2: T23 - T2 + rb2 F12 = 0 (T2 resisting the motion).  Both meshes stay
    closed in both directions; the load moves onto mesh g1-g2's back flank in reversal."""
    # every step recorded: the forces jump with the tooth count, so a sparser sampling aliases its
    # harmonics at the sampling rate into the mean (0.3 % at a 1e-5 s output interval)
    s = antibacklash.build(reverse=reverse, stop=0.01, output_interval=1e-6)
    r = run_fmu_compiled(s, fmu_dir).after(0.003)
    rb2, T2 = base_radii(s, "mesh12")[1], antibacklash.DEFAULTS["T2"][0]
    T23 = r["spring.tau"].mean()
    load = T2 if not reverse else -T2  # the load torque on g2 acts against the direction of rotation
    assert r["mesh13.F"].mean() == pytest.approx(T23 / rb2, rel=2e-3)
    assert r["mesh12.F"].mean() == pytest.approx((load - T23) / rb2, rel=2e-3)
    b12, b13 = s.param("mesh12", "b"), s.param("mesh13", "b")
    assert np.all(r["mesh12.x"] <= -b12 / 2) and np.all(r["mesh13.x"] >= b13 / 2)  # no backlash either way
    assert np.sign(r["g1.w"].mean()) == (-1 if reverse else 1)


@pytest.mark.parametrize("reverse", [0, 1])
def test_antibacklash_preload_balance_by_hand(fmu_dir, reverse):
    """The spring torque the scissor settles at, from the teeth at rest in their gaps (no initial
    phase imposed), against the balance solved by hand: g3: T23 = rb2 F13; g2: L2 + rb2 F12 + T23 = 0
    (L2 the signed load torque on g2); spring: T23 = Tpre + ktor (theta3 - theta2) with
    theta3 - theta2 = (x12 - x13)/rb2 = -(b + (F13 - F12)/k)/rb2 (mesh g1-g2 on its back flank,
    g1-g3 on its drive flank, constant k), so

        T23 = (Tpre - ktor b / rb2 - ktor L2 / (rb2^2 k)) / (1 + 2 ktor / (rb2^2 k))   (0.7304 N.m)

    The backlash costs the preload ktor b / rb2 = 0.266 N.m of its 1 N.m."""
    s = antibacklash.build(reverse=reverse, stop=0.008, output_interval=1e-6, preload_at=0)  # Tpre at theta2 = theta3
    k = 1.0e8
    for m in ("mesh12", "mesh13"):
        s.blocks[m].params.update(k_model="constant", k=k)
    r = run_fmu_compiled(s, fmu_dir).after(0.004)
    p = {name: v[0] for name, v in antibacklash.DEFAULTS.items()}
    m, z2, alpha = p["m"], p["z2"], p["alpha"]
    rb2 = 0.5 * m * z2 * math.cos(alpha)
    L2 = p["T2"] if reverse else -p["T2"]
    ktor, Tpre, b = p["ktor"], p["Tpre"], p["backlash"]
    T23 = (Tpre - ktor * b / rb2 - ktor * L2 / (rb2**2 * k)) / (1 + 2 * ktor / (rb2**2 * k))
    assert r["spring.tau"].mean() == pytest.approx(T23, rel=1e-6)
    assert r["mesh13.F"].mean() == pytest.approx(T23 / rb2, rel=1e-6)
    assert r["mesh12.F"].mean() == pytest.approx(-(L2 + T23) / rb2, rel=1e-6)


@pytest.mark.parametrize("reverse", [0, 1])
def test_antibacklash_preload_at_closed_flanks_by_hand(fmu_dir, reverse):
    """preload_at = 1 (the default): Tpre is the spring torque with both flanks just touching and
    the teeth undeformed (seed 000 §3.3), so the backlash costs nothing and only the tooth
    deflections relax the spring: with theta3 - theta2 = -(b + (F13 - F12)/k)/rb2 as above and
    T23 = Tpre - ktor ((theta2 - theta3) rb2 - b)/rb2,

        T23 = (Tpre - ktor L2 / (rb2^2 k)) / (1 + 2 ktor / (rb2^2 k))

    Above ktor = Tpre rb2 / b (3.76e5 N.mm/rad at 1000 N.mm) the aligned definition leaves no
    preload at closure, so g1-g2 opens; the closed one keeps both meshes in contact."""
    k = 1.0e8
    p = {name: v[0] for name, v in antibacklash.DEFAULTS.items()}
    rb2 = 0.5 * p["m"] * p["z2"] * math.cos(p["alpha"])
    L2 = p["T2"] if reverse else -p["T2"]
    for ktor in (p["ktor"], 1.0e3):  # 1e5 and 1e6 N.mm/rad
        runs = {}
        for at in (0, 1):
            s = antibacklash.build(reverse=reverse, stop=0.008, output_interval=1e-6, ktor=ktor, preload_at=at)
            for m in ("mesh12", "mesh13"):
                s.blocks[m].params.update(k_model="constant", k=k)
            runs[at] = (s, run_fmu_compiled(s, fmu_dir).after(0.004))
        s, r = runs[1]
        T23 = (p["Tpre"] - ktor * L2 / (rb2**2 * k)) / (1 + 2 * ktor / (rb2**2 * k))
        assert r["spring.tau"].mean() == pytest.approx(T23, rel=1e-6)
        assert np.all(r["mesh12.x"] <= -p["backlash"] / 2) and np.all(r["mesh13.x"] >= p["backlash"] / 2)
        if ktor > p["Tpre"] * rb2 / p["backlash"]:
            s0, r0 = runs[0]
            m = antibacklash.metrics(r0, s0)
            # the load's side of g1-g2 still carries; the other opens for good in the direction the load frees
            assert p["Tpre"] - ktor * p["backlash"] / rb2 < 0
            assert max(m["fraction_separated_x1"], m["fraction_separated_x2"]) > 0.99


def test_antibacklash_held_speed_with_friction_energy(fmu_dir):
    """drive = 1 holds g1 at 2000 rpm (seed 000 §5.3's constant speed): it does not slow down under
    friction as the torque-driven pinion does (Fig. 15), and the power the source delivers is the
    load's plus what friction and the mesh damping dissipate (E_diss of both meshes) plus the
    spring damper's c23 w_rel^2."""
    s = antibacklash.build(drive=1, friction=1, stop=0.02, output_interval=1e-6)
    s.record += ["g1.tau", "g1.phi", "g2.phi", "mesh12.E_diss", "mesh13.E_diss", "mesh12.E_fric", "spring.w_rel"]
    r = run_fmu_compiled(s, fmu_dir).after(0.005)
    w1 = 2000 * 2 * math.pi / 60
    np.testing.assert_allclose(r["g1.w"], w1, rtol=1e-12)
    dt = r.time[1] - r.time[0]
    E_in = np.sum(r["g1.tau"][1:] * r["g1.w"][1:]) * dt
    E_load = antibacklash.DEFAULTS["T2"][0] * (r["g2.phi"][-1] - r["g2.phi"][0])
    E_mesh = sum(r[f"{m}.E_diss"][-1] - r[f"{m}.E_diss"][0] for m in ("mesh12", "mesh13"))
    E_spring = s.param("spring", "c23") * np.sum(r["spring.w_rel"][1:] ** 2) * dt
    assert r["mesh12.E_fric"][-1] > 0.05 * E_in  # friction matters here
    assert E_in == pytest.approx(E_load + E_mesh + E_spring, rel=0.01)
    free = antibacklash.build(friction=1, stop=0.02)
    rf = run_fmu_compiled(free, fmu_dir)
    assert rf["g1.w"][-1] < 0.9 * w1  # the torque-driven pinion is braked


def test_powersplit_load_sharing_by_hand(fmu_dir):
    """Every angle starts at 0 (teeth centred in their gaps, shafts untwisted: no phase imposed),
    the load closes the gaps.  By hand, per branch of set s (deviations from the rigid motion,
    u = -rb6 phi6 the output's lag on the line of action): the II-stage force is
        F2_s = (u - d_s) / C_s,   d_s = (b/2)(1 + rb4/rb2_s),  C_s = 1/k2 + (rb4/rb2_s)^2/k1 + rb4^2/k_s
    (the lost motion and the compliance referred to the output mesh), and 2 (F2_H + F2_L) rb6 = T_load.
    The I-stage gears differ (z2 138 / 130), so the lost motion differs and the HP branches carry
    12.8 % more than the LP ones with b0 = 1.3 mm and stiff shafts, not the equal share T_load/(4 rb6)."""
    k_s, b0 = 1e7, 1.3e-3
    # no transmission error (it would keep the output mode swinging) and damping that settles the
    # slow output mode (J6 against the four branches, ~90 Hz) within the run: neither moves the balance
    # the hand formula is for constant mesh stiffness: the seed 003 ripple (now the default) off
    s = powersplit.build(stop=0.08, k_s=k_s, b0=b0, e1=0.0, e2=0.0, zeta=0.2, zeta_s=2.0, output_interval=1e-4,
                         k_ripple1=0.0, k_ripple2=0.0)
    for blk in s.blocks.values():
        if blk.type == "Inertia":
            blk.params["phi_start"] = 0.0
        elif blk.type == "SpeedSource":
            blk.params["phi0"] = 0.0
    r = run_fmu_compiled(s, fmu_dir).after(0.06)
    T_load = powersplit.DEFAULTS["T_load"][0]
    rb6, rb4 = s.param("m46H", "rb_b"), s.param("m46H", "rb_a")
    k1, k2, b = s.param("m12H", "k"), s.param("m46H", "k"), 2 * b0
    C = {st: 1 / k2 + (rb4 / s.param(f"m12{st}", "rb_b")) ** 2 / k1 + rb4**2 / k_s for st in "HL"}
    d = {st: b / 2 * (1 + rb4 / s.param(f"m12{st}", "rb_b")) for st in "HL"}
    u = (T_load / (2 * rb6) + d["H"] / C["H"] + d["L"] / C["L"]) / (1 / C["H"] + 1 / C["L"])
    F2 = {st: (u - d[st]) / C[st] for st in "HL"}
    assert F2["H"] / F2["L"] == pytest.approx(1.128, abs=1e-3)
    for st in "HL":
        for mesh in (f"m46{st}", f"m56{st}"):
            assert r[f"{mesh}.F"].mean() == pytest.approx(F2[st], rel=1e-4), mesh
        F1 = F2[st] * rb4 / s.param(f"m12{st}", "rb_b")
        assert r[f"m12{st}.F"].mean() == pytest.approx(F1, rel=1e-4)
    # the output turns at the speed the HP input imposes through both stages
    w1 = powersplit.DEFAULTS["speed_rpm"][0] * 2 * math.pi / 60
    rb1H, rb2H = s.param("m12H", "rb_a"), s.param("m12H", "rb_b")
    assert r["out.w"].mean() == pytest.approx(w1 * rb1H / rb2H * rb4 / rb6, rel=1e-4)


@pytest.mark.slow
@pytest.mark.parametrize("mu_model", [0, 1, 2])
def test_antibacklash_friction_work_closes_the_energy_balance(fmu_dir, mu_model):
    """Seed 000 Fig. 15: no drive, no load; the preloaded spring keeps both meshes loaded.  With
    tooth friction the gears slow down and the kinetic + elastic energy lost equals the friction
    work the meshes report; without it nothing is lost.  Constant stiffness and no damping, so
    friction is the only loss."""
    s = antibacklash.build(T1=0.0, T2=0.0, zeta=0.0, zeta_spring=0.0, stop=0.02, output_interval=1e-6)
    for m in ("mesh12", "mesh13"):
        s.blocks[m].params.update(k_model=0, k=1.0e8, mu_model=mu_model, mu0=0.05)
    s.record += ["g1.w", "g2.w", "g3.w", "mesh12.E_fric", "mesh13.E_fric", "g2.phi", "g3.phi", "g1.phi"]
    r = run_fmu_compiled(s, fmu_dir)
    p = antibacklash.DEFAULTS
    J1, J2, J3, ktor = (p[k][0] for k in ("J1", "J2", "J3", "ktor"))
    Tpre = s.param("spring", "Tpre")  # the spring block's: its torque at theta2 = theta3 (preload_at)
    kin = 0.5 * (J1 * r["g1.w"] ** 2 + J2 * r["g2.w"] ** 2 + J3 * r["g3.w"] ** 2)
    dphi = r["g3.phi"] - r["g2.phi"] + Tpre / ktor
    spring = 0.5 * ktor * dphi**2
    mesh = sum(0.5 * 1.0e8 * np.maximum(np.abs(r[f"{m}.x"]) - s.param(m, "b") / 2, 0.0) ** 2
               for m in ("mesh12", "mesh13"))
    total = kin + spring + mesh
    fric = r["mesh12.E_fric"] + r["mesh13.E_fric"]
    lost = total[0] - total[-1]
    if mu_model == 0:
        assert fric[-1] == 0.0
        assert abs(lost) < 1e-3 * total[0]  # the bounded O(h^2) energy error of the scheme, no drift
        q = len(r.time) // 5  # the undamped spring mode keeps oscillating: compare mean speeds
        assert r["g1.w"][-q:].mean() == pytest.approx(r["g1.w"][:q].mean(), rel=2e-3)
    else:
        q = len(r.time) // 5
        assert r["g1.w"][-q:].mean() < 0.95 * r["g1.w"][:q].mean()  # friction brakes the pair
        assert fric[-1] > 0 and lost == pytest.approx(fric[-1], rel=0.01)
        # and all along the run, not only at the end
        np.testing.assert_allclose(total[0] - total, fric, atol=0.01 * fric[-1])


@pytest.mark.slow
@pytest.mark.parametrize("reverse", [0, 1])
def test_antibacklash_mesh_phase_from_the_geometry(fmu_dir, reverse):
    """Seed 000 §4.2-4.3: g1-g2 runs on its back flank, g1-g3 on its drive flank, both at the pinion's
    angle.  Their stiffness follows the pairs in contact on each line of action in the plane
    construction of tests/involute_plane.py (the textbook tooth drawn with its tip circle, no project
    code), in positive rotation and in reversal alike (nothing to swap when angles keep one
    convention).  The mesh's s = 0 is the plane's entry angle: a pair enters drive contact where the
    gear's tip circle cuts the drive line."""
    s = antibacklash.build(reverse=reverse, stop=0.006, output_interval=1e-6)
    s.record += ["mesh12.s", "mesh13.s", "g1.phi", "mesh12.side", "mesh13.side"]
    r = run_fmu_compiled(s, fmu_dir).after(0.002)  # the teeth start centred in the gap; the preload closes it in 1.5 ms
    p = antibacklash.DEFAULTS
    m, z1, z2, alpha = p["m"][0], p["z1"][0], p["z2"][0], p["alpha"][0]
    plane = Pair(m, z1, z2, alpha, ra_a=0.5 * m * z1 + m, ra_b=0.5 * m * z2 + m)  # full-depth teeth
    zones = {line: two_pair_zones(plane, line) for line in (+1, -1)}
    assert [n for _, n in zones[+1]] == [1, 2] and [n for _, n in zones[-1]] in ([1, 2], [2, 1])
    k_s, k_d = p["k_s"][0], p["k_d"][0]
    T = 2 * math.pi / z1
    bad = checked = 0
    for phi, k12, k13, s12, s13 in zip(r["g1.phi"], r["mesh12.k_mesh"], r["mesh13.k_mesh"], r["mesh12.side"],
                                       r["mesh13.side"]):
        assert s12 <= 0 and s13 >= 0  # the preload holds g2 on the back flank, g3 on the drive flank
        f = (phi / T) % 1.0
        if s12 == -1:
            checked += 1
            bad += k12 != (k_d if pairs_at(zones[-1], f) == 2 else k_s)
        if s13 == 1:
            checked += 1
            bad += k13 != (k_d if pairs_at(zones[+1], f) == 2 else k_s)
    assert checked > 1.8 * len(r.time) and bad <= 0.002 * checked  # only samples that straddle a switch
