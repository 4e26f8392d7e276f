"""Meshing states of seed 001's internal pair over mesh frequency, and Poincare sections.

    python scripts/meshing_states.py     # writes the state map and the sections as PNG

The system is the seed's torsional pair: the pinion (21 teeth, m = 5 mm, alpha = 0.35 rad,
50 mm wide) turned at a constant speed, meshing with the ring (84 teeth) that carries a
constant load and its inertia; the mesh is the single/double-tooth wave from the involute
contact ratio (1.884), backlash on both flanks, viscous damping and a static transmission error
at the mesh frequency as the excitation.  Seed 001 Table 1 gives only the geometry and E; the
stiffness, inertia, load, damping and error below are chosen and said so.
"""
from __future__ import annotations

import math

import numpy as np

from components.mesh.geometry import base_radius, transverse_contact_ratio
from components.mesh.stiffness import rectangular_mean

from systems.model import System

Z_P, Z_G, M, ALPHA, WIDTH = 21, 84, 5e-3, 0.35, 50e-3  # seed 001 Table 1
E_MODULUS, NU = 210e9, 0.3  # seed 001 Table 1: steel [Pa], Poisson's ratio
STUDY = {
    "k_s": 7.0e8,    # N/m, chosen: single-tooth stiffness of a 50 mm steel pair (ISO 6336 c' ~ 14 N/mm/um)
    "k_d": 1.2e9,    # N/m, chosen: double-tooth zone
    "J_ring": 1.0,   # kg.m2, chosen
    "T_load": 700.0,  # N.m on the ring, chosen: static mesh force 3.5 kN, a few um of deflection
    "zeta": 0.02,    # mesh damping ratio, chosen
    "e1": 10e-6,     # m, static transmission error amplitude at the mesh frequency, chosen
    "b": 100e-6,     # m, total backlash on the line of action, chosen
}


def natural_frequency(**p):
    q = {**STUDY, **p}
    rb_g = base_radius(M, Z_G, ALPHA)
    k_mean = rectangular_mean(q["k_s"], q["k_d"], EPS)
    return math.sqrt(k_mean * rb_g**2 / q["J_ring"]) / (2 * math.pi)


EPS = transverse_contact_ratio(M, Z_P, Z_G, ALPHA, internal=True)


def internal_pair(f_mesh, periods=300, steps_per_period=200, **p) -> System:
    """The pair at mesh frequency f_mesh [Hz], recorded once per communication step."""
    q = {**STUDY, **p}
    w_p = 2 * math.pi * f_mesh / Z_P
    rb_p, rb_g = base_radius(M, Z_P, ALPHA), base_radius(M, Z_G, ALPHA)
    h = 1.0 / (f_mesh * steps_per_period)
    # start on the drive flank at the static deflection, the ring at its kinematic speed
    F0 = q["T_load"] / rb_g
    k0 = rectangular_mean(q["k_s"], q["k_d"], EPS)
    x0 = q["b"] / 2 + F0 / k0
    blocks = {
        "pinion": {"type": "SpeedSource", "params": {"w0": w_p}},
        "ring": {"type": "Inertia", "params": {"J": q["J_ring"], "w_start": w_p * rb_p / rb_g, "phi_start": -x0 / rb_g}},
        "load": {"type": "TorqueSource", "params": {"tau0": -q["T_load"], "A1": 0.0}},
        "mesh": {"type": "GearMesh", "params": {
            "z_a": Z_P, "z_b": Z_G, "m": M, "alpha": ALPHA, "internal": 1, "b": q["b"], "k_model": 1,
            "k_s": q["k_s"], "k_d": q["k_d"], "zeta": q["zeta"], "J_a": 1e6, "J_b": q["J_ring"], "e1": q["e1"]}},
    }
    conns = ["pinion.phi -> mesh.phi_a", "pinion.w -> mesh.w_a", "ring.phi -> mesh.phi_b", "ring.w -> mesh.w_b",
             "mesh.tau_a -> pinion.tau_a", "mesh.tau_b -> ring.tau_a", "load.tau -> ring.tau_b"]
    return System("internal_pair", blocks, conns, record=["mesh.x", "mesh.x_dot", "mesh.F", "mesh.state", "mesh.s"],
                  step=h, stop=periods / f_mesh, output_interval=h, kind="",
                  info={"f_mesh": f_mesh, "steps_per_period": steps_per_period})


def poincare(results, system, skip_periods=100):
    """Poincare section at the mesh period: (x, x_dot) once per period after skip_periods."""
    n = system.info["steps_per_period"]
    x, v = results["mesh.x"], results["mesh.x_dot"]
    idx = np.arange(skip_periods * n, len(x), n)
    return x[idx], v[idx]


def state_fractions(results, system, skip_periods=100):
    """Share of time in each of the five states after skip_periods (keys -2, -1, 0, 1, 2)."""
    st = results["mesh.state"][skip_periods * system.info["steps_per_period"]:].astype(int)
    return {k: float(np.mean(st == k)) for k in (-2, -1, 0, 1, 2)}


# ------------------------------------------------------------------ the topology (`run internal_pair`, studies)
#
# Seed 001's pair as a topology a study can sweep: the same geometry, the seed's contact law
# (Johnson's explicit force with Lankarani-Nikravesh dissipation, eq. (1) and (6), restitution
# ce = 0.8) instead of the viscous one of internal_pair() above (which the regression cases and
# scripts/meshing_states.py run).  The excitation frequency f_mesh is the parameter;
# step, stop and the metrics' window follow from it in mesh periods, so every point of a
# frequency sweep is resolved alike.  Everything but Table 1 and ce is chosen (the copy of the
# seed has no other value); docs/studies/seed001.md shows what each choice does.

# -- the seed's own arithmetic (the report checks its numbers against these) --------------------
def seed_geometry():
    """Internal pair 21/84, standard addendum m (not in the seed): radii and the contact ratio."""
    rp, rg = M * Z_P / 2, M * Z_G / 2
    rbp, rbg = rp * math.cos(ALPHA), rg * math.cos(ALPHA)
    rap, rag = rp + M, rg - M            # the ring's tip circle is inside its pitch circle
    # the contact ratio is the mesh's own (components.mesh.geometry), the one the block runs with
    return {"rp": rp, "rg": rg, "rbp": rbp, "rbg": rbg, "rap": rap, "rag": rag, "a": rg - rp, "eps": EPS}


def pereira(dR_mm):
    """Eq. (2)-(5) as Pereira, Ramalho & Ambrosio (Nonlinear Dyn. 63, 2011) give them, which the copy's
    garbled lines match term by term: a, b, Y, n for a clearance dR [mm]."""
    if dR_mm <= 10.0:
        a, b = 0.965, 0.0965
        Y = 1.51 * math.log(1000 * dR_mm) ** -0.151 if dR_mm <= 0.34954 else 0.0151 * dR_mm + 1.151
        n = Y * dR_mm ** -0.005
    else:
        a, b, n, Y = 0.39, 0.85, 1.094, math.nan
    return a, b, Y, n


DEFAULTS = {
    "f_mesh": (1000.0, "Hz", "the excitation (meshing) frequency z_p n_p / 60 that seed 001's figures sweep; "
                             "0.94 f_n with the defaults"),
    "T_load": (700.0, "N.m", "chosen (not in seed 001): load on the ring, static mesh force 3.5 kN, ~3 um deflection"),
    "J_ring": (1.0, "kg.m2", "chosen (Ig not in the copy): m_e = J_ring / rb_g^2 = 25.7 kg; the pinion is held at "
                             "its speed (Ip -> inf), so f_mesh is exact at every point"),
    "k_s": (7.0e8, "N/m", "chosen: single-tooth stiffness of a 50 mm steel pair (ISO 6336 c' ~ 14 N/mm/um); "
                          "seed 001 eq. (6)'s K_i is a cylinder-contact stiffness, see docs/studies/seed001.md"),
    "k_d": (1.2e9, "N/m", "chosen: double-tooth zone"),
    "backlash": (100e-6, "m", "chosen: total backlash on the line of action, b/2 each side (seed 001 D(tau) "
                              "is the half on each side, eq. in 3.1)"),
    "e1": (10e-6, "m", "chosen: static transmission error amplitude at the mesh frequency (seed 001 e(tau))"),
    "ce": (0.8, "1", "seed 001 section 2.1: restitution coefficient 0.8"),
    "ce_form": (1, "1", "1: chi that delivers ce exactly; 0: seed 001's 3(1 - ce^2)/4 (which delivers 0.847)"),
    "v_floor": (1e-3, "m/s", "chosen: smallest approach speed eq. (1) divides by (a lasting contact's x_dot(-))"),
    "periods": (400, "1", "chosen: mesh periods simulated at each point"),
    "settle_periods": (200, "1", "chosen: mesh periods before the metrics' window and the Poincare section (at most "
                                 "half the run: the study layer's window is never shorter than the second half)"),
    "steps_per_period": (200, "1", "chosen: communication steps per mesh period (a 1 kHz contact of ~0.5 ms: "
                                   "~100 steps)"),
}

PAPER_UNITS = {"backlash": "um", "e1": "um", "k_s": "N/um", "k_d": "N/um"}

RECORD = ["mesh.x", "mesh.x_dot", "mesh.F", "mesh.state", "mesh.s", "mesh.impacts", "mesh.short_contacts",
          "ring.w", "ring.a"]

PLOTS = {
    "time": ["mesh.x", "mesh.x_dot", "mesh.F", "mesh.state", "ring.a"],
    "dte": ["mesh.x"],
    "phase": ("mesh.x", "mesh.x_dot"),
    "spectrum": ["mesh.x", "ring.a"],
}


def build(**overrides) -> System:
    from systems.topologies import resolve

    p = resolve(DEFAULTS, overrides, "internal_pair")
    f = float(p["f_mesh"])
    if not f > 0.0:
        raise ValueError(f"internal_pair: f_mesh = {f!r} Hz must be > 0")
    n, periods, skip = int(p["steps_per_period"]), int(p["periods"]), int(p["settle_periods"])
    if not 0 <= skip < periods:
        raise ValueError(f"internal_pair: settle_periods = {skip} must lie in [0, periods = {periods})")
    system = internal_pair(f, periods=periods, steps_per_period=n, k_s=p["k_s"], k_d=p["k_d"], J_ring=p["J_ring"],
                           T_load=p["T_load"], e1=p["e1"], b=p["backlash"])
    mesh = system.blocks["mesh"].params
    mesh.update({"contact": 2, "ce": float(p["ce"]), "ce_form": int(p["ce_form"]), "v_floor": float(p["v_floor"])})
    mesh.pop("zeta")  # the Johnson law's dissipation is its own (eq. 1); no viscous term
    system.kind = "internal_pair"
    system.record = list(RECORD)
    system.info.update({"t_settle": skip / f, "excitation_period": 1.0 / f, "f_n": natural_frequency(
        k_s=p["k_s"], k_d=p["k_d"], J_ring=p["J_ring"])})
    return system


def metrics(results, system) -> dict:
    """Over the metrics' window: the share of time in each of the five states, the DTE's mean and
    amplitude, the mesh force's extremes and how often it reverses (back-flank contacts), the
    impacts per mesh period, and the Poincare section's spread (period-1 or not)."""
    from systems.results import steady

    r = steady(results, system)
    T = system.info["excitation_period"]
    st = np.rint(r["mesh.state"]).astype(int)
    out = {f"share_{name}": float(np.mean(st == k)) for k, name in
           ((2, "drive_double"), (1, "drive_single"), (0, "separated"), (-1, "back_single"), (-2, "back_double"))}
    x, F = r["mesh.x"], r["mesh.F"]
    b = system.param("mesh", "b")
    out.update({"dte_mean_m": float(x.mean()), "dte_amp_m": 0.5 * float(x.max() - x.min()),
                "dte_min_over_half_b": float(x.min() / (0.5 * b)), "F_max_N": float(F.max()), "F_min_N": float(F.min()),
                "f_mesh_over_f_n": 1.0 / (T * system.info["f_n"])})
    dur = float(r.time[-1] - r.time[0]) if len(r.time) > 1 else 0.0
    imp = r["mesh.impacts"]
    out["impacts_per_period"] = float(imp[-1] - imp[0]) * T / dur if dur > 0 else float("nan")
    sec = poincare_section(r.time, x, T, float(r.time[0]))
    out["poincare_spread_over_half_b"] = float(np.ptp(sec) / (0.5 * b)) if sec.size else float("nan")
    out["poincare_points"] = int(sec.size)
    return out


def poincare_section(t, y, period, t0):
    """y sampled once per excitation period from t0 on (linear interpolation between samples)."""
    t = np.asarray(t, float)
    if t.size < 2:
        return np.zeros(0)
    tk = t0 + period * np.arange(int(np.floor((t[-1] - t0) / period + 1e-9)) + 1)
    return np.interp(tk, t, np.asarray(y, float))
