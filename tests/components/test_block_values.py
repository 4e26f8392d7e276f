"""Block equations against values worked out by hand in the test (not by the code under test):
the clutch's pre-slip, bound release and start value; TorqueSource's harmonics 2 and 3; the c23
and ktor conversions to the line of action; the DTE rate with a transmission error; tooth
friction in the double-tooth zone and friction law 2; s0; what a wedged mesh reports."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.units import DEG

K1, K2, TH12, H1, H2, KH = 0.1 / DEG, 10 / DEG, 4 * DEG, 0.1, 1.0, 1e4


# -- Clutch ------------------------------------------------------------------------------------
def test_clutch_pre_slip_is_k_h_times_the_angle_from_the_start(load):
    """Inside its bounds the Jenkins element is a spring: H = H_start + k_h (dtheta - dtheta_0),
    dtheta_0 the first relative angle the block sees; past a bound it stays there."""
    H_start, d0 = 0.02, 1.5 * DEG
    c = load("Clutch", k1=K1, k2=K2, theta12=TH12, H1=H1, H2=H2, k_h=KH, H_start=H_start)
    c.set(phi_a=d0, phi_b=0.0)
    assert c.get("H") == H_start  # H_start is the initial H
    for dd in (-8e-6, -3e-6, 1e-6, 2.5e-6, 2.9e-6, 1e-5, -1e-5):
        c.set(phi_a=d0 + dd)  # evaluated from the committed dtheta_0, without a step
        H = c.get("H")
        assert H == pytest.approx(min(max(H_start + KH * dd, -H1 / 2), H1 / 2), rel=1e-9, abs=1e-12)
        T_c = -c.get("tau")
        assert T_c == pytest.approx(K1 * (d0 + dd) + H, rel=1e-12)  # eq. (3) with the pre-slip H


def test_clutch_does_not_chatter_but_holds_its_hysteresis(load):
    """A dither of +-1 urad about a point reached from below, stepped: the literal eq. (2)
    (sign of the speed) would throw H between +H1/2 and -H1/2 at every reversal; the Jenkins
    element stays near the upper bound and moves by k_h times the angle, no more.  Without
    hysteresis (H = 0) the lower bound on H fails."""
    c = load("Clutch", k1=K1, k2=K2, theta12=TH12, H1=H1, H2=H2, k_h=KH)
    t, h = 0.0, 1e-4
    d_top = 1e-3  # from 0 up to 1 mrad: H rises to H1/2 and slips there
    for d in np.linspace(0.0, d_top, 11):
        c.set(phi_a=d)
        c.do_step(t, h)
        t += h
    assert c.get("H") == pytest.approx(H1 / 2, rel=1e-12)
    Hs, ds = [], []
    for i in range(400):
        d = d_top - 1e-6 * (1.0 - math.cos(2 * math.pi * i / 20))  # reverses every 10 steps
        c.set(phi_a=d)
        Hs.append(c.get("H"))
        ds.append(d)
        c.do_step(t, h)
        t += h
    Hs, ds = np.array(Hs), np.array(ds)
    np.testing.assert_allclose(Hs, H1 / 2 - KH * (d_top - ds), rtol=0, atol=1e-12)  # stuck, exactly
    assert Hs.min() > 0.5 * H1 / 2  # the hysteresis holds (0 without it, -H1/2 for the literal law)


def test_clutch_releases_the_pre_slip_energy_when_a_bound_drops_past_h(load):
    """Drive stage, H = 0.9 N.m (H_start); the angle falls 10 urad across theta12.  In the drive
    piece H falls by k_h * 5 urad to 0.85; entering idle its upper bound H1/2 cuts it: the pre-slip
    spring releases (0.85^2 - 0.05^2)/(2 k_h), then H falls 5 urad * k_h more, to 0."""
    c = load("Clutch", k1=K1, k2=K2, theta12=TH12, H1=H1, H2=H2, k_h=KH, H_start=0.9)
    c.set(phi_a=TH12 + 5e-6, phi_b=0.0)
    assert c.get("stage") == 1 and c.get("H") == 0.9 and c.get("E_diss") == 0.0
    c.do_step(0.0, 1e-4)
    c.set(phi_a=TH12 - 5e-6)
    assert c.get("stage") == 0
    assert c.get("H") == pytest.approx(0.0, abs=1e-12)
    assert c.get("E_diss") == pytest.approx((0.85**2 - 0.05**2) / (2 * KH), rel=1e-9)


# -- sources and the anti-backlash spring ------------------------------------------------------
def test_torque_source_harmonics_2_and_3(load):
    p = dict(tau0=-0.7, A1=0.3, f1=11.0, p1=0.2, A2=0.45, f2=37.0, p2=-1.1, A3=0.12, f3=113.0, p3=2.5)
    src = load("TorqueSource", **p)
    h = 2.5e-4
    for i in range(400):
        t = i * h
        want = (-0.7 + 0.3 * math.sin(2 * math.pi * 11 * t + 0.2) + 0.45 * math.sin(2 * math.pi * 37 * t - 1.1)
                + 0.12 * math.sin(2 * math.pi * 113 * t + 2.5))
        assert src.get("tau") == pytest.approx(want, abs=1e-12)
        src.do_step(t, h)


def test_antibacklash_spring_on_the_line_of_action(load):
    """Seed 000 puts the spring on g2's line of action: k_x = ktor / rb2^2 and c23 in N.s/m.  With
    ktor = k_x rb2^2 and the torsional c23 = c_x rb2^2 (docs/components.md), the force T23 / rb2 is
    F_pre - k_x x_tor - c_x x_tor_dot, x_tor = rb2 (theta2 - theta3)."""
    rb2, k_x, c_x, Tpre = 0.0188, 2.8e5, 35.0, 0.8  # N/m, N.s/m, N.m
    s = load("AntibacklashSpring", ktor=k_x * rb2**2, c23=c_x * rb2**2, Tpre=Tpre, rb=rb2)
    for th2, th3, w2, w3 in ((0.1, 0.1, 0.0, 0.0), (0.3, 0.2998, 5.0, 5.4), (-1.0, -0.9995, -3.0, -3.2)):
        s.set(phi_a=th2, phi_b=th3, w_a=w2, w_b=w3)
        x_tor, x_tor_dot = rb2 * (th2 - th3), rb2 * (w2 - w3)
        assert s.get("x_tor") == pytest.approx(x_tor, rel=1e-12, abs=1e-18)
        assert s.get("tau") / rb2 == pytest.approx(Tpre / rb2 - k_x * x_tor - c_x * x_tor_dot, rel=1e-12)


# -- GearMesh ----------------------------------------------------------------------------------
def test_dte_rate_with_a_transmission_error_and_speeds(load):
    """x_dot = d/dt [rb_a phi_a - rb_b phi_b - e1 sin(z_a phi_a + psi)] along the motion, checked
    by a central difference of the block's own x; and the viscous force uses it, on both flanks."""
    rb_a, rb_b, z_a, e1, psi, k, c, b = 0.03, 0.06, 20, 6e-6, 0.7, 2e8, 3e3, 1e-4
    mesh = load("GearMesh", rb_a=rb_a, rb_b=rb_b, z_a=z_a, z_b=40, k=k, b=b, e1=e1, e_phase=psi, c=c)
    for phi_a, w_a, gap, w_b in ((0.013, 40.0, 8e-5, 20.3), (0.4, -25.0, -9e-5, -12.0), (1.1, 7.0, 0.0, 3.4)):
        phi_b = (rb_a * phi_a - gap) / rb_b
        e_dot = e1 * math.cos(z_a * phi_a + psi) * z_a * w_a
        x_dot = rb_a * w_a - rb_b * w_b - e_dot
        mesh.set(phi_a=phi_a, w_a=w_a, phi_b=phi_b, w_b=w_b)
        assert mesh.get("x_dot") == pytest.approx(x_dot, rel=1e-12)
        x = mesh.get("x")
        assert x == pytest.approx(gap - e1 * math.sin(z_a * phi_a + psi), rel=1e-12, abs=1e-18)
        if abs(x) > b / 2:
            side = 1 if x > 0 else -1
            F = side * max(0.0, k * (abs(x) - b / 2) + c * side * x_dot)  # penetration rate side * x_dot
            assert mesh.get("F") == pytest.approx(F, rel=1e-12)
        dt = 1e-7
        xs = []
        for sgn in (1, -1):
            mesh.set(phi_a=phi_a + sgn * w_a * dt, phi_b=phi_b + sgn * w_b * dt)
            xs.append(mesh.get("x"))
        assert (xs[0] - xs[1]) / (2 * dt) == pytest.approx(x_dot, rel=1e-5)


# external 20/40, m = 3 mm, 20 deg, full-depth teeth: the path of contact by hand
M3, ZA, ZB, AL = 3e-3, 20, 40, 20 * math.pi / 180
R_A, R_B = M3 * ZA / 2, M3 * ZB / 2
RB_A, RB_B = R_A * math.cos(AL), R_B * math.cos(AL)
L_T = (R_A + R_B) * math.sin(AL)  # between the tangency points
U_A = L_T - math.sqrt((R_B + M3) ** 2 - RB_B**2)  # where gear b's tip circle cuts the line
U_B = math.sqrt((R_A + M3) ** 2 - RB_A**2)
PB = math.pi * M3 * math.cos(AL)
EPS = (U_B - U_A) / PB  # 1.64


def _loaded_mesh(load, s, pen, w_a, w_b, **friction):
    mesh = load("GearMesh", m=M3, z_a=ZA, z_b=ZB, alpha=AL, k=2e8, b=1e-4, **friction)
    phi_a = s * 2 * math.pi / ZA
    mesh.set(phi_a=phi_a, phi_b=(RB_A * phi_a - 0.5e-4 - pen) / RB_B, w_a=w_a, w_b=w_b)
    return mesh


def test_friction_torques_in_the_double_tooth_zone(load):
    """s = 0.3 < eps - 1: two pairs, at rho = u_A + 0.3 p_b (before the pitch point, sliding
    backwards) and one base pitch further (after it).  Each carries half the normal force."""
    assert 1.6 < EPS < 1.7
    s, pen, w_a, mu0 = 0.3, 4e-6, 30.0, 0.06
    w_b = w_a * RB_A / RB_B
    mesh = _loaded_mesh(load, s, pen, w_a, w_b, mu_model=1, mu0=mu0)
    F = 2e8 * pen
    T_fa = T_fb = 0.0
    for rho in (U_A + s * PB, U_A + (s + 1) * PB):
        v_s = w_a * rho - w_b * (L_T - rho)
        mu = math.copysign(mu0, v_s)
        T_fa -= mu * (F / 2) * rho
        T_fb += mu * (F / 2) * (L_T - rho)
    signs = [math.copysign(1, w_a * r - w_b * (L_T - r)) for r in (U_A + s * PB, U_A + (s + 1) * PB)]
    assert signs == [-1.0, 1.0]  # the pitch point lies between the two pairs
    assert mesh.get("tau_a") == pytest.approx(-RB_A * F + T_fa, rel=1e-9)
    assert mesh.get("tau_b") == pytest.approx(RB_B * F + T_fb, rel=1e-9)


@pytest.mark.parametrize("s, w_ratio, clipped", [(0.75, 1.0, False), (0.75, 0.93, False), (0.2, 1.0, True)])
def test_friction_law_2_at_known_points(load, s, w_ratio, clipped):
    """mu = kappa v_s / v_r, clipped at +-mu_max: at s = 0.75 (single pair, before the pitch point)
    kappa v_s / v_r = -0.0425 under pure rolling speeds; s = 0.2 (two pairs) the first pair sits
    where |kappa v_s / v_r| = 0.30 and is clipped, the second is not."""
    kappa, mu_max, pen, w_a = 0.3, 0.08, 3e-6, 50.0
    w_b = w_a * RB_A / RB_B * w_ratio
    mesh = _loaded_mesh(load, s, pen, w_a, w_b, mu_model=2, kappa=kappa, mu_max=mu_max)
    F = 2e8 * pen
    rhos = [U_A + (s + j) * PB for j in range(2) if U_A + (s + j) * PB <= U_B]
    T_fa, mus = 0.0, []
    for rho in rhos:
        rho_b = L_T - rho
        ratio = kappa * (w_a * rho - w_b * rho_b) / (0.5 * (w_a * rho + w_b * rho_b))
        mus.append(min(max(ratio, -mu_max), mu_max))
        T_fa -= mus[-1] * (F / len(rhos)) * rho
    if s == 0.75 and w_ratio == 1.0:
        assert mus[0] == pytest.approx(-0.0425, abs=5e-4)
    assert (abs(mus[0]) == mu_max) == clipped
    assert mesh.get("tau_a") == pytest.approx(-RB_A * F + T_fa, rel=1e-9)


@pytest.mark.parametrize("mu_model", [1, 2])
def test_friction_reversed_rotation_mirrors_forward(load, mu_model):
    """Both gears turning backwards reverse every sliding speed, so friction, which opposes sliding,
    must reverse its torques with the same size (seed 000 §4.3: reversal mirrors positive rotation);
    the normal-force part -rb_a F stays."""
    pen, w_a = 3e-6, 50.0
    w_b = w_a * RB_A / RB_B  # rolling speeds: no damping force, the friction alone differs
    F = 2e8 * pen
    fric = []
    for sign in (1.0, -1.0):
        mesh = _loaded_mesh(load, 0.75, pen, sign * w_a, sign * w_b, mu_model=mu_model, mu0=0.05, kappa=0.3,
                            mu_max=0.08)
        fric.append(mesh.get("tau_a") + RB_A * F)
    assert abs(fric[0]) > 1e-4 * RB_A * F
    assert fric[1] == pytest.approx(-fric[0], rel=1e-9)


def test_s0_shifts_the_mesh_position(load):
    z_a, eps, k_s, k_d, s0 = 23, 1.62, 1.4e8, 2.6e8, 0.45
    mesh = load("GearMesh", z_a=z_a, k_model=1, eps_alpha=eps, k_s=k_s, k_d=k_d, s0=s0)
    for phi_a in (0.0, 0.01, 0.05, -0.02, 1.3):
        mesh.set(phi_a=phi_a)
        s = (z_a * phi_a / (2 * math.pi) + s0) % 1.0
        assert mesh.get("s") == pytest.approx(s, abs=1e-12)
        assert mesh.get("k_mesh") == (k_d if s < eps - 1 else k_s)


def test_a_wedged_mesh_reports_the_drive_stiffness_and_is_twice_as_stiff(load):
    """Rectangular wave, k_back = 0: while wedged (b_eff < 0), k_mesh is the drive flank's k(s) and
    the force grows by 2 k(s) per metre of DTE (both flanks), by a central difference."""
    m, z_a, z_b, alpha, k_s, k_d = 3e-3, 20, 40, 20 * DEG, 1.2e8, 2.2e8
    rb_a, rb_b = m * z_a * math.cos(alpha) / 2, m * z_b * math.cos(alpha) / 2
    mesh = load("GearMesh", m=m, z_a=z_a, z_b=z_b, alpha=alpha, b=1e-4, k_model=1, eps_alpha=1.6, k_s=k_s, k_d=k_d)
    mesh.set(da=-2e-4)
    for s in (0.1, 0.8):
        phi_a = s * 2 * math.pi / z_a
        phi_b = (rb_a * phi_a - 1e-5) / rb_b  # x = 10 um
        mesh.set(phi_a=phi_a, phi_b=phi_b)
        assert mesh.get("side") == 2 and 1e-5 < -mesh.get("b_eff") / 2  # inside the wedge
        k = k_d if s < 0.6 else k_s
        assert mesh.get("k_mesh") == k
        F = []
        for dx in (1e-7, -1e-7):  # a DTE change at a fixed pinion angle: move gear b
            mesh.set(phi_b=phi_b - dx / rb_b)
            F.append(mesh.get("F"))
        assert (F[0] - F[1]) / 2e-7 == pytest.approx(2 * k, rel=1e-6)
