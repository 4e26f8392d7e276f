"""Idle gear rattle in an automotive driveline: seed 004's reduced nonlinear model (Fig. 5b).

    TorqueSource -> flywheel =clutch= hub --k_in-- shaft (primary gear) )mesh( unloaded gear
                                                    |c_s (drag)              |c_g (drag)

Engine torque Tm = 2 + 0.5 sin(2 pi 25 t) N.m on the flywheel (seed 004 §4);
clutch with k1/k2 at theta12 and hysteresis H1/H2 (eq. 1-3); input shaft
k_in between hub and primary shaft; Cai helical mesh stiffness for one of
the five Table 1 pairs (eq. 5-7) with backlash and Hunt-Crossley damping
(eq. 4); viscous drag c_s on the primary shaft (seed 004 §5.1: "shaft
viscous damping c_s = 0.5 N.m.s/rad, simulating drag torque").  Metric:
rattle index RI = rms(gear acceleration) / rms(flywheel acceleration), eq. (8).

Where the seed is silent the value is chosen and said so below.  The drag
must sit downstream of the clutch and upstream of the mesh: with c_s = 0.5
the mean torque (2 N.m) settles the clutch at theta12 + (2 - k1 theta12)/k2
= 4.16 deg, the operating point of seed 004 Fig. 7, and leaves the gear pair
unloaded, as idle rattle needs.
"""
from __future__ import annotations

import math

from components.mesh.geometry import transverse_pressure_angle
from components.mesh.stiffness import SEED004_TABLE1
from components.units import DEG

from ..model import System
from . import resolve, steady

DEFAULTS = {
    "gear": (5, "1", "seed 004 Table 1 gear pair 1..5 (5th: highest rattle index in the paper)"),
    "J_flywheel": (0.1, "kg.m2", "seed 004 §5.3: a passenger-car flywheel is about 0.1 kg m2"),
    "J_hub": (0.005, "kg.m2", "seed 004 §5.3: lower end of its hub sweep 0.005..0.5 (chosen)"),
    "J_shaft": (2e-3, "kg.m2", "chosen: primary shaft with its gear"),
    "k_in": (1.29e4, "N.m/rad", "chosen so the hub/shaft mode is 478 Hz, mode 3 of seed 004 Table 2"),
    "k1": (0.1 / DEG, "N.m/rad", "seed 004 §5.1: commercial idle-stage stiffness 0.1 N.m/deg"),
    "k2": (10.0 / DEG, "N.m/rad", "chosen 10 N.m/deg: gives the 4.16 deg operating point of Fig. 7"),
    "theta12": (4.0 * DEG, "rad", "chosen 4 deg: inside the paper's sweep 1..4.2 deg, near Fig. 7's point"),
    "H1": (0.1, "N.m", "seed 004 §5.1: H1 = 0.1 N.m reduces rattle"),
    "H2": (1.0, "N.m", "chosen: seed 004 requires H2 > H1, gives no value"),
    "k_h": (1e4, "N.m/rad", "pre-slip stiffness of the regularised hysteresis (docs/components.md)"),
    "c_s": (0.5, "N.m.s/rad", "seed 004 §5.1 Fig. 7-9: drag on the primary shaft"),
    "c_g": (0.0, "N.m.s/rad", "drag on the unloaded gear (seed 004: none)"),
    "T_mean": (2.0, "N.m", "seed 004 §4: Tm = 2 + 0.5 sin(2 pi 25 t)"),
    "T_amp": (0.5, "N.m", "seed 004 §4"),
    "f_engine": (25.0, "Hz", "seed 004 §4: 2nd order of a 750 rpm four-cylinder engine"),
    "backlash": (0.1e-3, "m", "chosen: total backlash on the line of action, 0.1 mm"),
    "gamma": (1.0, "s/m", "chosen: Hunt-Crossley coefficient, restitution 0.9 at 0.1 m/s"),
    "C_a": (-20.0, "1", "Cai shape coefficient (not in the seed; docs/components.md)"),
    "centre_distance": (0.075, "m", "chosen: 75 mm passenger-car gearbox; sets the base radii with r_p/r_c"),
    "alpha_n": (20.0 * DEG, "rad", "assumed normal pressure angle"),
    "step": (5e-6, "s", "communication step: the mesh's contacts last ~100 us; at 1e-5 s 27 % of them last fewer "
                        "than the 10 steps that keep a rebound's restitution within 0.5 %, at 5e-6 s none "
                        "(closing note of issue #9/#10; the run warns when it is under-resolved)"),
    "stop": (2.0, "s", "seed 004 §5.1 reads the operating point after 2 s"),
    "output_interval": (1e-4, "s", "seed 004 §4: 0.1 ms sampling"),
    "t_settle": (1.0, "s", "metrics use t >= t_settle"),
}

RECORD = ["flywheel.w", "flywheel.a", "hub.w", "shaft.w", "shaft.a", "gear.w", "gear.a", "clutch.phi_rel",
          "clutch.tau", "clutch.H", "clutch.E_diss", "mesh.x", "mesh.x_dot", "mesh.F", "mesh.k_mesh",
          "engine.tau", "shaft.phi", "gear.phi",
          "mesh.impacts", "mesh.short_contacts"]


def geometry(gear, centre_distance, alpha_n):
    """Base radii and pinion teeth for a Table 1 pair: r_p/r_c from the table, the chosen
    centre distance, and z_p = 2 pi rb_p / X_z rounded (X_z is the table's base pitch)."""
    ratio, J_gear, width, beta, k_mean, eps, X_z = SEED004_TABLE1[gear]
    alpha_t = transverse_pressure_angle(alpha_n, beta)
    rb_sum = centre_distance * math.cos(alpha_t)
    rb_p, rb_c = rb_sum * ratio / (1 + ratio), rb_sum / (1 + ratio)
    z_p = max(3, round(2 * math.pi * rb_p / X_z))
    z_c = max(3, round(z_p / ratio))
    return {"rb_p": rb_p, "rb_c": rb_c, "z_p": z_p, "z_c": z_c, "J_gear": J_gear, "alpha_t": alpha_t}


def build(**overrides) -> System:
    p = resolve(DEFAULTS, overrides, "driveline")
    if p["gear"] not in SEED004_TABLE1:
        raise ValueError(f"driveline: gear = {p['gear']!r} is not a gear pair of seed 004 Table 1; "
                         f"allowed: {', '.join(map(str, sorted(SEED004_TABLE1)))}")
    # no block name is a prefix of another: fmpy.ssp matches parameters to components by prefix
    g = geometry(int(p["gear"]), p["centre_distance"], p["alpha_n"])
    blocks = {
        "engine": {"type": "TorqueSource", "params": {"tau0": p["T_mean"], "A1": p["T_amp"], "f1": p["f_engine"]}},
        "flywheel": {"type": "Inertia", "params": {"J": p["J_flywheel"]}},
        "clutch": {"type": "Clutch", "params": {"k1": p["k1"], "k2": p["k2"], "theta12": p["theta12"],
                                                "H1": p["H1"], "H2": p["H2"], "k_h": p["k_h"]}},
        "hub": {"type": "Inertia", "params": {"J": p["J_hub"]}},
        "input_shaft": {"type": "SpringDamper", "params": {"c": p["k_in"]}},
        "shaft": {"type": "Inertia", "params": {"J": p["J_shaft"]}},
        "drag_shaft": {"type": "Load", "params": {"d_load": p["c_s"]}},
        "mesh": {"type": "GearMesh", "params": {
            "z_a": g["z_p"], "z_b": g["z_c"], "rb_a": g["rb_p"], "rb_b": g["rb_c"], "b": p["backlash"],
            "k_model": 2, "cai_pair": int(p["gear"]), "C_a": p["C_a"], "contact": 1, "gamma": p["gamma"]}},
        "gear": {"type": "Inertia", "params": {"J": g["J_gear"]}},
        "drag_gear": {"type": "Load", "params": {"d_load": p["c_g"]}},
    }
    connections = [
        "engine.tau -> flywheel.tau_a",
        "flywheel.phi -> clutch.phi_a", "flywheel.w -> clutch.w_a",
        "hub.phi -> clutch.phi_b", "hub.w -> clutch.w_b",
        "clutch.tau_a -> flywheel.tau_b", "clutch.tau_b -> hub.tau_a",
        "hub.phi -> input_shaft.phi_a", "hub.w -> input_shaft.w_a",
        "shaft.phi -> input_shaft.phi_b", "shaft.w -> input_shaft.w_b",
        "input_shaft.tau_a -> hub.tau_b", "input_shaft.tau_b -> shaft.tau_a",
        "shaft.w -> drag_shaft.w", "drag_shaft.tau -> shaft.tau_b",
        "shaft.phi -> mesh.phi_a", "shaft.w -> mesh.w_a", "gear.phi -> mesh.phi_b", "gear.w -> mesh.w_b",
        "mesh.tau_a -> shaft.tau_c", "mesh.tau_b -> gear.tau_a",
        "gear.w -> drag_gear.w", "drag_gear.tau -> gear.tau_b",
    ]
    return System("driveline", blocks, connections, record=list(RECORD), step=p["step"], stop=p["stop"],
                  output_interval=p["output_interval"], kind="driveline",
                  info={"t_settle": p["t_settle"], "alpha_t": g["alpha_t"]})


def metrics(results, system) -> dict:
    from ..analysis.metrics import rattle_index, rattle_index_interval, rms

    r = steady(results, system)
    b = system.param("mesh", "b")
    x = r["mesh.x"]
    return {
        "RI": rattle_index(r["gear.a"], r["flywheel.a"]),
        # batch means over 10 equal parts of the window (0.1 s each by default: 2.5 engine periods)
        "RI_ci95": list(rattle_index_interval(r["gear.a"], r["flywheel.a"])[:2]),
        "rms_gear_a_rad_s2": rms(r["gear.a"]),
        "rms_flywheel_a_rad_s2": rms(r["flywheel.a"]),
        # seed 004's Delta-theta = phi_a - phi_b (flywheel ahead of the hub in drive) = -phi_rel
        "clutch_dtheta_mean_deg": float(-r["clutch.phi_rel"].mean() / DEG),
        "clutch_dtheta_range_deg": [float(-r["clutch.phi_rel"].max() / DEG), float(-r["clutch.phi_rel"].min() / DEG)],
        "rms_dte_m": rms(x),
        "fraction_separated": float(((x > -b / 2) & (x < b / 2)).mean()),
        "fraction_back_flank": float((x <= -b / 2).mean()),
        "shaft_speed_mean_rad_s": float(r["shaft.w"].mean()),
    }


PLOTS = {
    "time": ["engine.tau", "flywheel.w", "shaft.w", "gear.w", "clutch.phi_rel", "mesh.F", "gear.a"],
    "dte": ["mesh.x"],
    "phase": ("mesh.x", "mesh.x_dot"),
    "spectrum": ["gear.a", "flywheel.a", "mesh.F"],
    "fmax": 5000.0,
}
