"""GearMesh: backlash dead zone, stiffness over a mesh period, impact restitution."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.mesh.stiffness import SEED004_TABLE1, seed004_pair
from systems.engines.master import Master

from tests.support.drop import restitution  # tests/: the scipy drop

RB_A, RB_B = 0.03, 0.06


def test_dead_zone_and_flank_slopes(load):
    k, b = 3e8, 2e-4
    mesh = load("GearMesh", rb_a=RB_A, rb_b=RB_B, b=b, k=k, z_a=20, z_b=40)
    for x in np.linspace(-3 * b, 3 * b, 61):
        mesh.set(phi_a=x / RB_A, phi_b=0.0, w_a=0.0, w_b=0.0)
        F, tau_a, tau_b, side, dte = mesh.get("F", "tau_a", "tau_b", "side", "x")
        assert dte == pytest.approx(x, abs=1e-15)
        if abs(x) < b / 2 - 1e-12:
            assert F == 0.0 and side == 0
        elif x > b / 2 + 1e-12:
            assert F == pytest.approx(k * (x - b / 2), rel=1e-9) and side == 1
        elif x < -b / 2 - 1e-12:
            assert F == pytest.approx(k * (x + b / 2), rel=1e-9) and side == -1
        assert tau_a == pytest.approx(-RB_A * F, abs=1e-9) and tau_b == pytest.approx(RB_B * F, abs=1e-9)


def _sweep_period(mesh, z_a, n=2000):
    """Stiffness at n positions over one mesh period (one pinion tooth, 2 pi / z_a)."""
    s_grid = (np.arange(n) + 0.5) / n
    ks = []
    for s in s_grid:
        mesh.set(phi_a=s * 2 * math.pi / z_a)
        ks.append(mesh.get("k_mesh"))
        assert mesh.get("s") == pytest.approx(s, abs=1e-9)
    return s_grid, np.array(ks)


def test_rectangular_single_double_tooth_wave(load):
    z_a, eps, k_s, k_d = 23, 1.62, 1.4e8, 2.6e8
    mesh = load("GearMesh", z_a=z_a, k_model=1, eps_alpha=eps, k_s=k_s, k_d=k_d)
    s, k = _sweep_period(mesh, z_a)
    assert np.all(k[s < eps - 1 - 1e-3] == k_d)
    assert np.all(k[s > eps - 1 + 1e-3] == k_s)
    switch = s[np.argmax(k < k_d)]  # first single-tooth sample
    assert switch == pytest.approx(eps - 1, abs=1e-3)
    assert k.mean() == pytest.approx(k_s * (2 - eps) + k_d * (eps - 1), rel=2e-3)
    # it follows the pinion angle: running the angle backwards retraces the same stiffness
    mesh.set(phi_a=-0.25 * 2 * math.pi / z_a)
    assert mesh.get("k_mesh") == (k_d if 0.75 < eps - 1 else k_s)


def cai_reference(s, eps, eps_alpha, C_a, k_p):
    """Seed 004 eq. (5)-(7), vectorised: pairs i X_z behind the reference pair, each carrying
    stiffness only inside its contact length [0, eps X_z]."""
    total = np.zeros_like(s)
    for i in range(int(np.ceil(eps))):
        v = i + s
        single = k_p * np.exp(C_a * np.abs((v - eps / 2) / (1.125 * eps_alpha)) ** 3)
        total += np.where((v >= 0) & (v <= eps), single, 0.0)
    return total


# Seed 004 Table 1 (eps, width mm, helix deg, X_z mm) and the transverse contact ratio typed from a
# hand calculation: eps_beta = w tan(beta_b) / X_z with the base helix angle tan(beta_b) = tan(beta)
# cos(alpha_t), tan(alpha_t) = tan(20 deg) / cos(beta) (normal pressure angle 20 deg, assumed as the
# docs say); eps_alpha = eps - eps_beta.  Pair 1: alpha_t = 23.0 deg, beta_b = 29.9 deg,
# eps_beta = 17.5 * 0.5747 / 18.1732 = 0.5530, eps_alpha = 2.2384.
EPS_ALPHA_BY_HAND = {1: 2.2384, 2: 2.3192, 3: 2.3044, 4: 2.3322, 5: 2.2669}


@pytest.mark.parametrize("gear", sorted(SEED004_TABLE1))
def test_cai_helical_stiffness_against_hand_values(load, gear):
    """Seed 004 eq. (5)-(7) with the hand-typed eps_alpha (not the library's helper) and a given
    peak k_p (not calibrated): the mean over a period is k_p times the integral of eq. (5) over the
    contact length (scipy quad); the shape figures the docs quote hold: a pair enters and leaves at
    3-5 % of its peak, the total varies by 6-9 % peak to peak with a 2-3 % step at s = eps - 2."""
    from scipy.integrate import quad

    z_a, C_a, k_p = 19, -20.0, 1.0e8
    eps = SEED004_TABLE1[gear][5]
    eps_alpha = EPS_ALPHA_BY_HAND[gear]
    assert seed004_pair(gear)["eps_alpha"] == pytest.approx(eps_alpha, abs=1e-4)
    mesh = load("GearMesh", z_a=z_a, k_model=2, cai_pair=gear, k_p=k_p)  # default C_a = -20
    s, k = _sweep_period(mesh, z_a)
    ref = cai_reference(s, eps, eps_alpha, C_a, k_p)
    np.testing.assert_allclose(k, ref, rtol=1e-3)
    single = lambda v: math.exp(C_a * abs((v - eps / 2) / (1.125 * eps_alpha)) ** 3)  # noqa: E731
    integral = quad(single, 0.0, eps, points=[eps / 2], epsabs=0, epsrel=1e-12)[0]
    assert k.mean() == pytest.approx(k_p * integral, rel=1e-4)
    # the third pair leaves contact at s = eps - 2: the one discontinuity of the total
    i = np.argmax(np.abs(np.diff(k)))
    assert s[i + 1] == pytest.approx(eps - 2, abs=1.5e-3)
    k_side = []
    for ds in (-1e-9, 1e-9):  # either side of the jump
        mesh.set(phi_a=(eps - 2 + ds) * 2 * math.pi / z_a)
        k_side.append(mesh.get("k_mesh"))
    step = k_side[0] - k_side[1]
    assert step == pytest.approx(k_p * single(eps), rel=1e-3)  # eps_alpha typed to 4 digits
    assert 0.03 < step / k_p < 0.05  # the pair leaving carries 3-5 % of its peak
    assert 0.02 < step / k.mean() < 0.03
    assert 0.06 < (k.max() - k.min()) / k.mean() < 0.09


def test_cai_shape_with_a_mild_exponent(load):
    """docs/components.md: with C_a = -1 instead of -20 the pairs would enter at 84-86 % of their peak
    and the total would vary by a third peak to peak (33-34 %, seed 004 pairs 1 and 3), far from
    the near-sinusoidal 6-9 % of Fig. 2b; the block follows eq. (5)-(7) written here there too."""
    z_a, C_a, k_p = 19, -1.0, 1.0e8
    for gear, (lo, hi) in ((1, (0.33, 0.34)), (3, (0.335, 0.345))):
        eps, eps_alpha = SEED004_TABLE1[gear][5], EPS_ALPHA_BY_HAND[gear]
        mesh = load("GearMesh", f"mesh{gear}", z_a=z_a, k_model=2, cai_pair=gear, k_p=k_p, C_a=C_a)
        s, k = _sweep_period(mesh, z_a)
        np.testing.assert_allclose(k, cai_reference(s, eps, eps_alpha, C_a, k_p), rtol=1e-3)
        assert 0.84 < math.exp(C_a * abs(eps / 2 / (1.125 * eps_alpha)) ** 3) < 0.87  # a pair at its entry
        assert lo < (k.max() - k.min()) / k.mean() < hi


def test_cai_mean_is_calibrated_to_table_1(load):
    """Without k_p the block calibrates the peak so that the mean is the Table 1 stiffness (a
    definition, not a check of eq. 5-7: that is the test above)."""
    mesh = load("GearMesh", z_a=19, k_model=2, cai_pair=3)
    s, k = _sweep_period(mesh, 19)
    assert k.mean() == pytest.approx(SEED004_TABLE1[3][4], rel=2e-3)


def _drop(load, contact, h=2e-8, **params):
    """Pinion at v/rb_a closes the gap onto a free gear; returns (v_in, v_out, max tensile force).
    It starts 0.1 um short of the drive flank (x = rb_a phi_a - rb_b phi_b): nothing acts in the
    gap, so where the free flight starts does not change the impact, and the flight across the
    whole half backlash would cost three times the contact's steps."""
    J_a, J_b, v, b = 1e-3, 4e-3, 0.1, 1e-4
    ja = load("Inertia", "pinion", J=J_a, w_start=v / RB_A, phi_start=(b / 2 - 1e-7) / RB_A)
    jb = load("Inertia", "gear", J=J_b)
    mesh = load("GearMesh", "mesh", rb_a=RB_A, rb_b=RB_B, b=b, k=2e8, contact=contact, **params)
    m = Master({"pinion": ja, "gear": jb, "mesh": mesh},
               ["pinion.phi -> mesh.phi_a", "pinion.w -> mesh.w_a", "gear.phi -> mesh.phi_b",
                "gear.w -> mesh.w_b", "mesh.tau_a -> pinion.tau_a", "mesh.tau_b -> gear.tau_a"])
    t, touched, F_min = 0.0, False, 0.0
    for i in range(200_000):
        m.step(t, h)
        t += h
        side = mesh.get("side")
        F_min = min(F_min, mesh.get("F"))
        if side == 1:
            touched = True
        elif touched:
            break
    assert touched and side == 0
    v_out = -(RB_A * ja.get("w") - RB_B * jb.get("w"))
    m_e = 1.0 / (RB_A**2 / J_a + RB_B**2 / J_b)
    _drop.E_diss = mesh.get("E_diss")  # read by the energy test; the other callers ignore it
    return v, v_out, F_min, m_e


def test_hunt_crossley_restitution(load):
    gamma = 0.5  # s/m: 1 - gamma v = 0.95 at the 0.1 m/s approach
    v, v_out, F_min, m_e = _drop(load, 1, gamma=gamma)
    e = v_out / v
    e_ode = restitution(m_e, 2e8, v, lambda p, pd: 2e8 * p * (1 + 1.5 * gamma * pd))
    assert e == pytest.approx(e_ode, abs=2e-3)
    assert e == pytest.approx(1 - gamma * v, abs=3e-3)  # Hunt & Crossley's first-order prediction
    assert F_min >= 0.0


@pytest.mark.parametrize("contact, params", [(0, {"c": 2000.0}), (1, {"gamma": 1.0}), (2, {"ce": 0.6})],
                         ids=["viscous", "hunt_crossley", "johnson"])
def test_dissipated_energy_equals_the_kinetic_energy_lost_in_an_impact(load, contact, params):
    """Conservation of energy: once the teeth have parted, the relative motion has lost
    m_e (v_in^2 - v_out^2) / 2, and the mesh must report exactly that as E_diss (no friction)."""
    v, v_out, _, m_e = _drop(load, contact, **params)
    lost = 0.5 * m_e * (v * v - v_out * v_out)
    assert lost > 0.05 * 0.5 * m_e * v * v  # a real loss, not a rounding error
    assert _drop.E_diss == pytest.approx(lost, rel=2e-3)


def test_viscous_contact_never_pulls(load):
    zeta = 0.2
    m_e = 1.0 / (RB_A**2 / 1e-3 + RB_B**2 / 4e-3)
    c = 2 * zeta * math.sqrt(2e8 * m_e)
    v, v_out, F_min, m_e = _drop(load, 0, zeta=zeta, J_a=1e-3, J_b=4e-3)
    e = v_out / v
    assert F_min >= 0.0  # the clipped law never holds the teeth together
    e_ode = restitution(m_e, 2e8, v, lambda p, pd: 2e8 * p + c * pd)
    assert e == pytest.approx(e_ode, abs=3e-3)
    # the unclipped linear oscillator would give exp(-zeta pi / sqrt(1 - zeta^2)); clipping loses less
    assert e > math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))


def _contact_path(m, z_a, z_b, alpha, internal):
    """Contact ratio by plane geometry, not by the textbook formula: walk along the line of action
    (through the pitch point P, at distance rb from both centres) and cut it with the tip circles.
    Gear b's centre is the origin; P = (r_b, 0); for an external pair the pinion centre is at
    (r_a + r_b, 0), for an internal pair (b the ring) at (r_b - r_a, 0)."""
    r_a, r_b = m * z_a / 2, m * z_b / 2
    ra_a = r_a + m
    ra_b = r_b - m if internal else r_b + m
    P = np.array([r_b, 0.0])
    O_a = np.array([r_b - r_a, 0.0]) if internal else np.array([r_b + r_a, 0.0])
    d = np.array([math.sin(alpha), math.cos(alpha)])  # along the line of action

    def cuts(center, radius):  # s where |P + s d - center| = radius
        q = P - center
        bq, cq = q @ d, q @ q - radius * radius
        disc = math.sqrt(bq * bq - cq)
        return -bq - disc, -bq + disc

    a0, a1 = cuts(O_a, ra_a)  # inside the pinion's tip circle
    b0, b1 = cuts(np.zeros(2), ra_b)
    if internal:  # outside the ring's tip circle (its teeth point inwards), on P's side
        lo, hi = max(a0, b1), a1
    else:
        lo, hi = max(a0, b0), min(a1, b1)
    return (hi - lo) / (math.pi * m * math.cos(alpha))


@pytest.mark.parametrize("z_a, z_b, internal", [(20, 40, False), (17, 53, False), (21, 84, True), (25, 75, True)])
def test_contact_ratio_from_geometry(z_a, z_b, internal):
    from components.mesh.geometry import transverse_contact_ratio

    m, alpha = 5e-3, 0.35 if internal else 20 * math.pi / 180
    eps = transverse_contact_ratio(m, z_a, z_b, alpha, internal=internal)
    assert eps == pytest.approx(_contact_path(m, z_a, z_b, alpha, internal), rel=1e-9)
    assert 1.0 < eps < 2.0


def test_static_transmission_error_shifts_the_contact(load):
    """With e = e0 + e1 sin(z_a phi_a + psi), the force is k (rb_a phi_a - rb_b phi_b - e - b/2)."""
    k, b, e0, e1, psi, z_a = 2e8, 1e-4, 3e-6, 5e-6, 0.4, 20
    mesh = load("GearMesh", rb_a=RB_A, rb_b=RB_B, b=b, k=k, z_a=z_a, e0=e0, e1=e1, e_phase=psi)
    for phi_a in np.linspace(0.0, 2 * math.pi / z_a, 9):
        phi_b = (RB_A * phi_a - 8e-5) / RB_B  # 80 um ahead: drive flank for any e in range
        mesh.set(phi_a=phi_a, phi_b=phi_b, w_a=0.0, w_b=0.0)
        e = e0 + e1 * math.sin(z_a * phi_a + psi)
        assert mesh.get("F") == pytest.approx(k * (8e-5 - e - b / 2), rel=1e-9)
        assert mesh.get("x") == pytest.approx(8e-5 - e, rel=1e-9)


@pytest.mark.parametrize("ce", [0.9, 0.8, 0.6, 0.4])
def test_johnson_restitution(load, ce):
    """Drop test: two free gears close the backlash at 0.1 m/s.  The Lankarani-Nikravesh factor
    3(1 - ce^2)/4 of seed 001 delivers more restitution than asked below ce ~ 0.9 (the reference
    is the dimensionless contact ODE, integrated apart from the co-simulation); the exact form
    (ce_form = 1, the default) delivers ce."""
    from components.mesh.contact import lankarani_chi, restitution_of

    v, v_out, F_min, m_e = _drop(load, 2, ce=ce, ce_form=0)
    e_ln = v_out / v
    chi = 0.75 * (1 - ce**2)  # seed 001's factor, written here by hand
    e_ref = restitution(m_e, 2e8, v, lambda p, pd: 2e8 * p * (1 + chi * pd / v))
    assert e_ln == pytest.approx(e_ref, abs=2e-3)  # scipy on the same contact law
    assert restitution_of(lankarani_chi(ce)) == pytest.approx(e_ref, abs=1e-3)  # the module's own integration
    if ce < 0.85:
        assert e_ln > ce + 0.02  # the known overshoot of the seed's form
    v, v_out, F_min, m_e = _drop(load, 2, ce=ce, ce_form=1)
    assert v_out / v == pytest.approx(ce, abs=3e-3) and F_min >= 0.0


@pytest.mark.parametrize("da", [-30e-6, 20e-6, 200e-6])
def test_dynamic_backlash_from_the_centre_distance(load, da):
    """Seed 003 eq. (2)-(3): the backlash follows the instantaneous centre distance.  Reference: the
    normal backlash of the involute pair from its tooth thicknesses on the operating pitch circle
    (GearPair), a separate route through the geometry; first order 2 da sin(alpha)."""
    from components.mesh.geometry import GearPair

    m, z_a, z_b, alpha, b, k = 3e-3, 20, 40, 20 * math.pi / 180, 1e-4, 2e8
    mesh = load("GearMesh", m=m, z_a=z_a, z_b=z_b, alpha=alpha, b=b, k=k)
    mesh.set(da=da, phi_a=0.0, phi_b=0.0)
    b_eff = mesh.get("b_eff")
    gp0, gp = GearPair(m, z_a, z_b, alpha), GearPair(m, z_a, z_b, alpha, dc=-da)
    assert b_eff - b == pytest.approx(gp.j_n - gp0.j_n, rel=1e-9, abs=1e-15)
    assert b_eff - b == pytest.approx(2 * da * math.sin(alpha), rel=0.02)
    # the drive flank closes at the new half gap
    rb_a = m * z_a * math.cos(alpha) / 2
    for x, F in ((0.5 * b_eff - 1e-7, 0.0), (0.5 * b_eff + 1e-6, k * 1e-6)):
        mesh.set(phi_a=x / rb_a)
        assert mesh.get("F") == pytest.approx(F, rel=1e-6, abs=1e-9)


def test_tooth_wedging_when_the_backlash_closes(load):
    """Seed 002 Fig. 8: a centre distance closed past b / (2 sin alpha) wedges the teeth; both flanks
    carry load, so around x = 0 the mesh is twice as stiff and the net force is 2 k x."""
    m, z_a, z_b, alpha, b, k = 3e-3, 20, 40, 20 * math.pi / 180, 1e-4, 2e8
    rb_a = m * z_a * math.cos(alpha) / 2
    mesh = load("GearMesh", m=m, z_a=z_a, z_b=z_b, alpha=alpha, b=b, k=k)
    mesh.set(da=-2e-4, phi_b=0.0)
    b_eff = mesh.get("b_eff")
    assert b_eff < 0
    for x in (-1e-5, 0.0, 1.5e-5):
        mesh.set(phi_a=x / rb_a)
        assert mesh.get("side") == 2 and mesh.get("state") == 9
        assert mesh.get("F") == pytest.approx(2 * k * x, abs=1e-6)
    mesh.set(phi_a=(-b_eff / 2 + 1e-6) / rb_a)  # past the wedge: the drive flank alone
    assert mesh.get("side") == 1 and mesh.get("F") == pytest.approx(k * (-b_eff / 2 + 1e-6 - b_eff / 2), rel=1e-9)


def test_fourier_stiffness_over_a_mesh_period(load):
    z_a, k0 = 25, 3e8
    harm = {"kc1": 2e7, "ks1": -1e7, "kc3": 5e6, "ks4": 2e6}
    mesh = load("GearMesh", z_a=z_a, k_model=3, k=k0, **harm)
    s, k = _sweep_period(mesh, z_a, n=720)
    ref = (k0 + harm["kc1"] * np.cos(2 * np.pi * s) + harm["ks1"] * np.sin(2 * np.pi * s)
           + harm["kc3"] * np.cos(6 * np.pi * s) + harm["ks4"] * np.sin(8 * np.pi * s))
    np.testing.assert_allclose(k, ref, rtol=1e-12)
    assert k.mean() == pytest.approx(k0, rel=1e-9)  # harmonics average out over a period


def test_fourier_stiffness_must_stay_positive(fmu_dir):
    from systems.engines.fmu import Fmu, FmuError

    f = Fmu(fmu_dir / "GearMesh.fmu", "bad")
    try:
        with pytest.raises(FmuError, match="keep k"):
            f.initialize(k_model=3, k=1e8, kc1=2e8)
    finally:
        f.free()


def test_table_stiffness_from_measured_data(load, tmp_path, fmu_dir):
    """k_model = 4: stiffness sampled over one mesh period (e.g. from FE), periodic, linear between
    samples; the table survives the SSP round trip."""
    z_a = 20
    samples = [1.0e8, 1.6e8, 2.4e8, 2.0e8, 1.2e8]
    mesh = load("GearMesh", z_a=z_a, k_model=4, k_table=", ".join(repr(v) for v in samples))
    s, k = _sweep_period(mesh, z_a, n=500)
    ref = np.interp(s, np.arange(len(samples) + 1) / len(samples), samples + samples[:1])
    np.testing.assert_allclose(k, ref, rtol=1e-12)

    from systems.model import System
    from systems.exchange.ssp import export_ssp, import_ssp

    sys_ = System("t", {"m": {"type": "GearMesh", "params": {"k_model": 4, "k_table": "1e8 2e8 3e8"}},
                        "a": {"type": "Inertia", "params": {}}, "b": {"type": "Inertia", "params": {}}},
                  ["a.phi -> m.phi_a", "a.w -> m.w_a", "b.phi -> m.phi_b", "b.w -> m.w_b",
                   "m.tau_a -> a.tau_a", "m.tau_b -> b.tau_a"], record=["m.k_mesh"], stop=1e-4)
    back = import_ssp(export_ssp(sys_, fmu_dir, tmp_path / "t.ssp"), tmp_path / "u")
    assert back.blocks["m"].params["k_table"] == "1e8 2e8 3e8"


@pytest.mark.parametrize("table", ["", "1e8", "1e8, -2e8", "1e8, abc"])
def test_bad_table_is_an_initialization_error(fmu_dir, table):
    from systems.engines.fmu import Fmu, FmuError

    f = Fmu(fmu_dir / "GearMesh.fmu", "bad")
    try:
        with pytest.raises(FmuError, match="k_table"):
            f.initialize(k_model=4, k_table=table)
    finally:
        f.free()


def test_dynamic_backlash_of_an_internal_pair_closes_when_the_centre_distance_grows(load):
    """Ring gear: space width e2' minus pinion thickness s1' on the operating pitch circles, both
    r'(x/r + 2(inv alpha - inv alpha')), gives j_n = 2 (rb_b - rb_a)(inv alpha - inv alpha'): a wider
    centre distance closes the gap of an internal pair (seed 001's 21/84)."""
    m, z_a, z_b, alpha, b = 5e-3, 21, 84, 0.35, 1e-4
    mesh = load("GearMesh", m=m, z_a=z_a, z_b=z_b, alpha=alpha, internal=1, b=b, k=1e9)
    inv = lambda a: math.tan(a) - a  # noqa: E731
    a0 = m * (z_b - z_a) / 2
    for da in (20e-6, -15e-6):
        mesh.set(da=da)
        alpha_w = math.acos(a0 * math.cos(alpha) / (a0 + da))
        r1w, r2w = m * z_a / 2 * (a0 + da) / a0, m * z_b / 2 * (a0 + da) / a0
        half_pitch = math.pi * m / 2
        s1w = r1w * (half_pitch / (m * z_a / 2) + 2 * (inv(alpha) - inv(alpha_w)))
        e2w = r2w * (half_pitch / (m * z_b / 2) + 2 * (inv(alpha) - inv(alpha_w)))
        expected = b + (e2w - s1w) * math.cos(alpha_w)
        assert mesh.get("b_eff") == pytest.approx(expected, rel=1e-9)
        assert (mesh.get("b_eff") < b) == (da > 0)


@pytest.mark.parametrize("before_pitch", [True, False])
def test_friction_torques_at_a_known_contact(load, before_pitch):
    """One pair in contact at a hand-computed place on the path: T_fa = -mu F rho_a, T_fb = +mu F rho_b,
    mu changing sign at the pitch point, with rho from the tangency points (external 20/40, m 3 mm)."""
    m, z_a, z_b, alpha, k, b, mu = 3e-3, 20, 40, 20 * math.pi / 180, 2e8, 1e-4, 0.06
    r_a, r_b = m * z_a / 2, m * z_b / 2
    rb_a, rb_b = r_a * math.cos(alpha), r_b * math.cos(alpha)
    L = (r_a + r_b) * math.sin(alpha)
    u_A = L - math.sqrt((r_b + m) ** 2 - rb_b**2)
    pb = math.pi * m * math.cos(alpha)
    s_P = (rb_a * math.tan(alpha) - u_A) / pb
    s = s_P - 0.1 if before_pitch else s_P + 0.1  # both in the single-tooth zone (eps = 1.64)
    rho_a = u_A + s * pb
    mesh = load("GearMesh", m=m, z_a=z_a, z_b=z_b, alpha=alpha, k=k, b=b, mu_model=1, mu0=mu)
    phi_a = s * 2 * math.pi / z_a
    pen = 5e-6
    w_a = 10.0
    mesh.set(phi_a=phi_a, phi_b=(rb_a * phi_a - b / 2 - pen) / rb_b, w_a=w_a, w_b=w_a * rb_a / rb_b)
    F = k * pen
    sign = 1.0 if (w_a * rho_a - w_a * rb_a / rb_b * (L - rho_a)) > 0 else -1.0
    assert sign == (-1.0 if before_pitch else 1.0)  # sliding reverses at the pitch point
    assert mesh.get("F") == pytest.approx(F, rel=1e-12)
    assert mesh.get("tau_a") == pytest.approx(-rb_a * F - sign * mu * F * rho_a, rel=1e-9)
    assert mesh.get("tau_b") == pytest.approx(rb_b * F + sign * mu * F * (L - rho_a), rel=1e-9)


@pytest.mark.parametrize("steps_per_contact, short", [(40, 0), (5, 1)])
def test_contacts_are_counted_and_the_unresolved_ones_named(fmu_dir, steps_per_contact, short):
    """One impact of a linear undamped contact lasts pi sqrt(m_e / k) (the half period of the
    contact oscillator, independent of the approach speed): at 40 steps per contact it is
    resolved, at 5 steps it is counted as short (fewer than n_resolve = 10 steps)."""
    from systems.engines.cosim import run_cosim
    from systems.model import System

    J_a, J_b, v, b, k = 1e-3, 4e-3, 0.1, 1e-4, 2e8
    m_e = 1.0 / (RB_A**2 / J_a + RB_B**2 / J_b)
    h = np.pi * np.sqrt(m_e / k) / steps_per_contact
    s = System("drop", {"p": {"type": "Inertia", "params": {"J": J_a, "w_start": v / RB_A}},
                        "g": {"type": "Inertia", "params": {"J": J_b}},
                        "mesh": {"type": "GearMesh", "params": {"rb_a": RB_A, "rb_b": RB_B, "b": b, "k": k}}},
               ["p.phi -> mesh.phi_a", "p.w -> mesh.w_a", "g.phi -> mesh.phi_b", "g.w -> mesh.w_b",
                "mesh.tau_a -> p.tau_a", "mesh.tau_b -> g.tau_a"],
               record=["mesh.side", "mesh.impacts", "mesh.short_contacts"], step=h,
               stop=b / 2 / v + 3 * steps_per_contact * h, output_interval=h)
    r = run_cosim(s, fmu_dir)
    assert r["mesh.impacts"][-1] == 1 and r["mesh.short_contacts"][-1] == short
    assert abs(int(np.sum(r["mesh.side"] != 0)) - steps_per_contact) <= 1  # the duration the formula gives


def test_ten_steps_per_contact_keep_the_restitution(fmu_dir):
    """Why n_resolve = 10 (docs/components.md, Contacts): a Hunt-Crossley drop test against scipy's
    restitution, the contact entered at four phases within a step.  At 10 steps per contact the
    worst phase loses under 6e-3 of the restitution (measured 3.4e-3; the docs' table 5.5e-3), at 5
    steps it loses over 1e-2 (2.2e-2; the table 2.95e-2), at 2 the rebound is meaningless."""
    from systems.engines.cosim import run_cosim
    from systems.model import System

    J_a, J_b, v, b, k, gamma = 1e-3, 4e-3, 0.1, 1e-4, 2e8, 0.5
    m_e = 1.0 / (RB_A**2 / J_a + RB_B**2 / J_b)
    e_ref = restitution(m_e, k, v, lambda p, pd: k * p * (1 + 1.5 * gamma * pd))
    worst = {}
    for n, phases in ((10, (0.0, 0.25, 0.5, 0.75)), (5, (0.0, 0.25, 0.5, 0.75)), (2, (0.0,))):
        h = np.pi * np.sqrt(m_e / k) / n
        errs = []
        for frac in phases:  # the pinion starts frac of a step's travel closer
            s = System("drop", {
                "p": {"type": "Inertia", "params": {"J": J_a, "w_start": v / RB_A, "phi_start": frac * v * h / RB_A}},
                "g": {"type": "Inertia", "params": {"J": J_b}},
                "mesh": {"type": "GearMesh", "params": {"rb_a": RB_A, "rb_b": RB_B, "b": b, "k": k, "contact": 1,
                                                        "gamma": gamma}}},
                ["p.phi -> mesh.phi_a", "p.w -> mesh.w_a", "g.phi -> mesh.phi_b", "g.w -> mesh.w_b",
                 "mesh.tau_a -> p.tau_a", "mesh.tau_b -> g.tau_a"],
                record=["mesh.side", "mesh.x_dot"], step=h, stop=b / 2 / v + 4 * n * h, output_interval=h)
            r = run_cosim(s, fmu_dir)
            assert r["mesh.side"][-1] == 0  # parted
            errs.append(abs(-r["mesh.x_dot"][-1] / v - e_ref))
        worst[n] = max(errs)
    assert worst[10] < 6e-3 and worst[5] > 1e-2 and worst[2] > 0.3, worst
