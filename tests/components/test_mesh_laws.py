"""GearMesh's optional laws, each against an independent solution written here from its equations:
the static transmission error with six harmonics of the mesh order, mesh damping on the line of
action always (the lumped gear pair of Kahraman & Singh), the linear contact law without the
F >= 0 clip (seed 001 eq. 6) and the damping limited by the elastic force (Modelica's
ElastoBacklash).  The mesh runs as the project's FMU in our compiled FMU master; the references
are scipy ODEs of the relative motion, which call nothing of the library.

The rattling case: the pinion is driven at constant speed (SpeedSource), so its static error e
excites the free gear through the mesh, e'' acting as a base excitation; with a light load the
gear flies across the gap and hits both flanks (near the mesh resonance: 3 to 5 impacts a flank
in 3 ms).  Its DTE obeys, with m_b = J_b / rb_b^2,

    x = rb_a Omega t - rb_b phi_b - e(Omega t),   m_b x'' = -F(x, x') + T_load / rb_b - m_b e''

(the reference integrates x and x' directly, so it keeps its digits; x itself is small).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from components.catalog import SPECS
from components.ports import ParameterError
from systems.engines.fmu_master import run_fmu_compiled
from systems.model import System

RB_A, RB_B, Z_A = 0.03, 0.06, 20
J_B, K, B = 4e-3, 2e8, 1e-4
M_B = J_B / RB_B**2  # the gear's inertia on the line of action (the pinion's motion is imposed)
C_5 = 2 * 0.05 * math.sqrt(K * M_B)  # 5 % of critical
RATTLE = {"w0": 500.0, "e1": 50e-6, "T_load": 2.0, "stop": 3e-3}  # mesh at 1.6 kHz, resonance 2.1 kHz


def driven_gear(h, stop, w0, T_load, mesh, phi_start=0.0):
    """SpeedSource pinion -> GearMesh -> gear Inertia with a Load."""
    mesh = {"rb_a": RB_A, "rb_b": RB_B, "z_a": Z_A, "b": B, "k": K, **mesh}
    return System("driven", {
        "pin": {"type": "SpeedSource", "params": {"w0": w0}},
        "gear": {"type": "Inertia", "params": {"J": J_B, "w_start": w0 * RB_A / RB_B, "phi_start": phi_start}},
        "load": {"type": "Load", "params": {"T_load": T_load}},
        "mesh": {"type": "GearMesh", "params": mesh}},
        ["pin.phi -> mesh.phi_a", "pin.w -> mesh.w_a", "gear.phi -> mesh.phi_b", "gear.w -> mesh.w_b",
         "mesh.tau_a -> pin.tau_a", "mesh.tau_b -> gear.tau_a", "gear.w -> load.w", "load.tau -> gear.tau_b"],
        record=["mesh.x", "mesh.x_dot", "mesh.F", "mesh.side"], step=h, stop=stop,
        output_interval=h * max(1, round(1e-6 / h)))


def reference_dte(force, t_eval, w0, T_load, harmonics, x0, v0, max_step=1e-6):
    """x(t) of the driven gear from m_b x'' = -F(x, x') + T_load/rb_b - m_b e''(t), e the STE in time
    (harmonics: n -> (e_n, phase_n), angle n z_a Omega t + phase_n); force(x, x') or, with three
    arguments, force(t, x, x')."""
    om = Z_A * w0

    def e_ddot(t):
        return -sum(a * (n * om) ** 2 * math.sin(n * om * t + ph) for n, (a, ph) in harmonics.items())

    timed = force.__code__.co_argcount == 3

    def rhs(t, y):
        F = force(t, y[0], y[1]) if timed else force(y[0], y[1])
        return [y[1], (-F + T_load / RB_B) / M_B - e_ddot(t)]

    sol = solve_ivp(rhs, [0.0, t_eval[-1]], [x0, v0], method="DOP853", rtol=1e-12, atol=1e-17,
                    t_eval=t_eval, max_step=max_step)
    assert sol.success
    return sol.y[0]


def flank_counts(x):
    """Contacts begun on each flank (drive, back) along a sampled DTE."""
    side = np.where(x > B / 2, 1, np.where(x < -B / 2, -1, 0))
    onset = (side[1:] != 0) & (side[:-1] == 0)
    return int(np.sum(onset & (side[1:] == 1))), int(np.sum(onset & (side[1:] == -1)))


def rattle(fmu_dir, h, mesh, force):
    """(co-simulated x, reference x, results) of the rattling case for one mesh law."""
    p = RATTLE
    r = run_fmu_compiled(driven_gear(h, p["stop"], p["w0"], p["T_load"], {"e1": p["e1"], **mesh}), fmu_dir)
    x_ref = reference_dte(force, r.time, p["w0"], p["T_load"], {1: (p["e1"], 0.0)}, 0.0, -p["e1"] * Z_A * p["w0"])
    return r["mesh.x"], x_ref, r


# -- static transmission error ---------------------------------------------------------------------
def test_harmonic_one_alone_is_the_single_harmonic_error_bit_for_bit(load):
    """With e2..e6 = 0 (default or set) the mesh gives what the single-harmonic STE gave:
    e = e0 + e1 sin(z_a phi_a + e_phase), e_dot = e1 cos(.) z_a w_a, written here in the same
    order of operations, so equal to the last bit, over both flanks and the gap."""
    e0, e1, psi, c = 2e-6, 7e-6, 0.4, 800.0
    plain = load("GearMesh", "plain", rb_a=RB_A, rb_b=RB_B, z_a=Z_A, b=B, k=K, c=c, e0=e0, e1=e1, e_phase=psi)
    zeros = load("GearMesh", "zeros", rb_a=RB_A, rb_b=RB_B, z_a=Z_A, b=B, k=K, c=c, e0=e0, e1=e1, e_phase=psi,
                 **{f"e{n}": 0.0 for n in range(2, 7)}, **{f"e_phase{n}": 1.0 for n in range(2, 7)})
    rng = np.random.default_rng(3)
    sides = set()
    for _ in range(300):
        phi_a, w_a, w_b = rng.uniform(-3, 3), rng.normal(0, 50), rng.normal(0, 25)
        phi_b = (RB_A * phi_a - rng.uniform(-1.5, 1.5) * B) / RB_B
        arg = Z_A * phi_a + psi
        e = e0 + e1 * math.sin(arg)
        x = RB_A * phi_a - RB_B * phi_b - e
        x_dot = RB_A * w_a - RB_B * w_b - e1 * math.cos(arg) * Z_A * w_a
        for mesh in (plain, zeros):
            mesh.set(phi_a=phi_a, w_a=w_a, phi_b=phi_b, w_b=w_b)
            assert mesh.get("x") == x and mesh.get("x_dot") == x_dot
        sides.add(plain.get("side"))
        assert zeros.get("F") == plain.get("F")
    assert sides == {-1, 0, 1}


def test_six_harmonic_error_drives_the_gear_as_scipy_says(fmu_dir):
    """Six harmonics of the mesh order, each with its phase, under load (the teeth stay in
    contact): x(t) converges on the scipy solution at second order (the leapfrog inertia) and is
    within 1e-4 of the vibration amplitude at h = 1e-6 s.  The damping sees e_dot of every
    harmonic: with harmonic 1 alone in e_dot the reference moves 100 times farther."""
    w0, T_load, stop = 100.0, 40.0, 0.01  # harmonic 6 at 1.9 kHz, below the 2.1 kHz resonance
    harm = {1: (0.5e-6, 0.3), 2: (0.3e-6, -1.0), 3: (0.2e-6, 2.0), 4: (0.15e-6, 0.5), 5: (0.1e-6, -2.5),
            6: (0.05e-6, 1.2)}
    mesh = {"c": C_5, "e1": harm[1][0], "e_phase": harm[1][1]}
    for n in range(2, 7):
        mesh[f"e{n}"], mesh[f"e_phase{n}"] = harm[n]
    p0 = T_load / RB_B / K  # static deflection: start in equilibrium with the mean load
    om = Z_A * w0
    x0 = B / 2 + p0 - sum(a * math.sin(ph) for a, ph in harm.values())
    v0 = -sum(n * a * math.cos(ph) for n, (a, ph) in harm.items()) * om

    def force(x, xd):  # the viscous contact law, clipped (never active here: F stays > 500 N)
        return max(K * (x - B / 2) + C_5 * xd, 0.0) if x > B / 2 else 0.0

    errors = []
    for h in (2e-6, 1e-6):
        r = run_fmu_compiled(driven_gear(h, stop, w0, T_load, mesh, phi_start=-(B / 2 + p0) / RB_B), fmu_dir)
        x_ref = reference_dte(force, r.time, w0, T_load, harm, x0, v0, max_step=np.inf)  # smooth: no kinks
        assert r["mesh.F"].min() > 0.5 * T_load / RB_B  # in contact throughout
        errors.append(np.max(np.abs(r["mesh.x"] - x_ref)))
    amplitude = np.max(np.abs(x_ref - x_ref.mean()))
    assert errors[1] < 1e-4 * amplitude, errors[1] / amplitude
    assert 3.5 < errors[0] / errors[1] < 4.5  # second order: the same solution, approached as it should

    def force_h1(t, x, xd):  # a damping that saw harmonic 1's rate only would take this x_dot
        rest = sum(n * a * math.cos(n * om * t + ph) for n, (a, ph) in harm.items() if n > 1) * om
        return force(x, xd + rest)
    wrong = reference_dte(force_h1, r.time, w0, T_load, harm, x0, v0, max_step=np.inf)
    assert np.max(np.abs(wrong - x_ref)) > 100 * errors[1]


# -- where the damping acts, and the clip ----------------------------------------------------------
def test_lumped_damping_acts_in_the_gap_too(fmu_dir):
    """damping = 'always': F = k f(x) + c x_dot, f the dead zone (Kahraman & Singh's lumped gear
    pair), no clip; the force is continuous, so the co-simulation follows scipy closely through a
    rattle on both flanks."""
    def force(x, xd):
        f = x - B / 2 if x > B / 2 else (x + B / 2 if x < -B / 2 else 0.0)
        return K * f + C_5 * xd

    x, x_ref, r = rattle(fmu_dir, 2.5e-7, {"damping": "always", "clip": "off", "c": C_5}, force)
    drive, back = flank_counts(x_ref)
    assert drive >= 4 and back >= 3, (drive, back)
    assert np.max(np.abs(x - x_ref)) < 5e-5 * np.max(np.abs(x_ref))  # 1.5e-5 measured
    gap = r["mesh.side"] == 0
    assert np.all(r["mesh.F"][gap] == C_5 * r["mesh.x_dot"][gap]) and np.any(r["mesh.F"][gap] != 0.0)
    assert r["mesh.F"][r["mesh.side"] == 1].min() < 0.0  # unclipped: the damper pulls as the teeth part


def test_linear_contact_without_clip_is_the_damped_oscillator(fmu_dir):
    """clip = 'off', damping in contact: seed 001 eq. (6), F = k p + c p_dot on the flank in
    contact.  A drop test is then a damped linear oscillator until p returns to 0: it lasts
    pi / omega_d and gives the restitution exp(-zeta pi / sqrt(1 - zeta^2)); the force pulls
    (-c e v) as the teeth part.  The clipped law (today's default) keeps more: tests/components/test_gear_mesh.py."""
    J_a, J_b, v, zeta = 1e-3, 4e-3, 0.1, 0.2
    m_e = 1.0 / (RB_A**2 / J_a + RB_B**2 / J_b)
    c = 2 * zeta * math.sqrt(K * m_e)
    w_d = math.sqrt(K / m_e) * math.sqrt(1 - zeta**2)
    T_c = math.pi / w_d
    h = T_c / 2000
    s = System("drop", {"p": {"type": "Inertia", "params": {"J": J_a, "w_start": v / RB_A, "phi_start": B / 2 / RB_A}},
                        "g": {"type": "Inertia", "params": {"J": J_b}},
                        "mesh": {"type": "GearMesh", "params": {"rb_a": RB_A, "rb_b": RB_B, "b": B, "k": K, "c": c,
                                                                "clip": "off"}}},
               ["p.phi -> mesh.phi_a", "p.w -> mesh.w_a", "g.phi -> mesh.phi_b", "g.w -> mesh.w_b",
                "mesh.tau_a -> p.tau_a", "mesh.tau_b -> g.tau_a"],
               record=["mesh.side", "mesh.F", "mesh.x_dot", "mesh.E_diss"], step=h, stop=1.2 * T_c, output_interval=h)
    r = run_fmu_compiled(s, fmu_dir)
    e = math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    in_contact = r["mesh.side"] == 1
    assert np.sum(in_contact) * h == pytest.approx(T_c, abs=1.5 * h)
    assert -r["mesh.x_dot"][-1] / v == pytest.approx(e, rel=2e-3)
    last = np.nonzero(in_contact)[0][-1]
    assert r["mesh.F"][last] == pytest.approx(-c * e * v, rel=1e-2)  # pulling, as the linear law does
    v_out = -r["mesh.x_dot"][-1]
    assert r["mesh.E_diss"][-1] == pytest.approx(0.5 * m_e * (v * v - v_out * v_out), rel=2e-3)  # the pull included

    # and scipy on the same law (contact from p = 0 at v until p returns to 0)
    def rhs(t, y):
        return [y[1], -(K * y[0] + c * y[1]) / m_e]

    def parted(t, y):
        return y[0] if t > 0.0 else 1.0
    parted.terminal, parted.direction = True, -1
    sol = solve_ivp(rhs, [0, 2 * T_c], [0.0, v], method="DOP853", rtol=1e-12, atol=1e-18, events=parted)
    assert sol.t_events[0][0] == pytest.approx(T_c, rel=1e-9)
    assert -sol.y_events[0][0][1] / v == pytest.approx(e, rel=1e-9)


# -- ElastoBacklash -----------------------------------------------------------------------------------
def test_elasto_backlash_follows_modelica_s_equations(fmu_dir):
    """contact = 'elasto_backlash': Modelica's Rotational.Components.ElastoBacklash, written here
    as its equations read (tau_c, tau_d; 0 when tau_c + tau_d would pull; tau_c + min(tau_c, tau_d)
    on the drive side, tau_c + max(tau_c, tau_d) on the back side).  The force is continuous (the
    damping starts from 0 at the touch), so the co-simulation follows scipy to 1e-5 through the
    rattle; the damping never exceeds the elastic force; today's viscous law (ElastoBacklash2)
    gives a different motion."""
    c = C_5

    def force(x, xd):
        if x > B / 2:
            tau_c, tau_d = K * (x - B / 2), c * xd
            return 0.0 if tau_c + tau_d <= 0.0 else tau_c + min(tau_c, tau_d)
        if x < -B / 2:
            tau_c, tau_d = K * (x + B / 2), c * xd
            return 0.0 if tau_c + tau_d >= 0.0 else tau_c + max(tau_c, tau_d)
        return 0.0

    x, x_ref, r = rattle(fmu_dir, 2.5e-7, {"contact": "elasto_backlash", "c": c}, force)
    drive, back = flank_counts(x_ref)
    assert drive >= 3 and back >= 1, (drive, back)
    assert np.max(np.abs(x - x_ref)) < 1e-5 * np.max(np.abs(x_ref))  # 1.3e-6 measured
    F, side = r["mesh.F"], r["mesh.side"]
    elastic = np.where(side == 1, K * (x - B / 2), np.where(side == -1, K * (x + B / 2), 0.0))
    assert np.all(np.abs(F - elastic) <= np.abs(elastic) * (1 + 1e-12))
    assert np.all(F[side == 1] >= 0.0) and np.all(F[side == -1] <= 0.0)

    x2, _, _ = rattle(fmu_dir, 2.5e-7, {"c": c}, force)  # the same c in today's viscous law
    assert np.max(np.abs(x2 - x_ref)) > 100 * np.max(np.abs(x - x_ref))


# -- bad combinations ---------------------------------------------------------------------------------
@pytest.mark.parametrize("params, names, text", [
    ({"damping": "always", "contact": "hunt_crossley", "clip": "off"}, "damping", "contact = 'viscous'"),
    ({"damping": "always"}, "clip", "'off' (0) when damping = 'always'"),
    ({"damping": "sometimes"}, "damping", "'contact' (0) or 'always' (1)"),
    ({"clip": 2}, "clip", "'off' (0) or 'on' (1)"),
    ({"contact": "elastobacklash"}, "contact", "'elasto_backlash' (3)"),
])
def test_bad_options_name_the_block_the_parameter_and_what_is_allowed(params, names, text):
    with pytest.raises(ParameterError) as err:
        SPECS["GearMesh"].checked(params)
    assert err.value.name == names and str(err.value).startswith(f"GearMesh: parameter {names} = ")
    assert text in str(err.value)
