"""Torsional spring-loaded anti-backlash (scissor) gear, seed 000.

    drive T1 -> g1 (pinion) ==mesh12== g2 (fixed gear) -> load T2
                         \\==mesh13== g3 (free gear)
                                        g2 ~~ preloaded spring ktor, Tpre, c23 ~~ g3

Three inertias (seed 000 §2), the meshes g1-g2 and g1-g3 with the phase
between them (§4.2), the spring between g2 and g3 (§3.3).  Drive torque T1
on g1 and load T2 on g2 (seed 000 Fig. 11: T1 = 100 N.mm, T2 = 200 N.mm,
balanced at the 1:2 ratio).  Positive rotation starts g1 at +n rpm with
the torques as given; reversal (`reverse = 1`) starts it at -n rpm with both
torques reversed, so the other flanks carry the load.  `drive = 1` holds g1 at
the speed instead (a SpeedSource named g1), the operating condition of seed 000 §5.3's RDTE/ODTE
studies; `preload_at` says where Tpre is the spring torque (both flanks closed by default);
`friction = 1` adds seed 000's tooth friction to both meshes.  Metrics: x1, x2,
xtor and their RDTE / ODTE (§5.3: RMS and RMS about the mean).

The phase between the two meshes (seed 000 §4.1-4.3): g2 and g3 are identical gears, so both
meshes see the same pinion angle; the one pushed onto its back flank by the preload takes the
back-flank stiffness of seed 002's mirror relation (GearMesh k_back = 1).  The phase, and the
replacement of meshing points in reversal (when the load moves to the other flanks), then follow
from the involute geometry instead of a constant (phase_model = 0 keeps the seed's rebuilt one).

Seed 000's parameter table is not in the copy; geometry, inertias and mesh
stiffness below are chosen (docs/seed000_antibacklash.md gives the
reasoning).  The preload pushes g3 back against g2: with the pinion held,
mesh g1-g3 sits on its drive flank and g1-g2 on its back flank.
"""
from __future__ import annotations

import math

from components.mesh.contact import equivalent_mass
from components.mesh.geometry import base_radius, transverse_contact_ratio
from components.units import DEG, NMM

from systems.model import System
from systems.results import steady
from systems.topologies import START, resolve, with_start

RPM = 2 * math.pi / 60

DEFAULTS = {
    "z1": (20, "1", "chosen (seed 000 table lost): 1:2 ratio matches T2/T1 = 2"),
    "z2": (40, "1", "chosen; g2 and g3 have the same teeth"),
    "m": (1e-3, "m", "chosen: module 1 mm, servo/radar scissor gears"),
    "alpha": (20 * DEG, "rad", "standard pressure angle, zero-shift pair (seed 000 §4.1)"),
    "J1": (1.23e-6, "kg.m2", "chosen: steel disc at the pitch radius, 10 mm wide"),
    "J2": (9.86e-6, "kg.m2", "chosen: steel disc, 5 mm wide (g2 and g3 each half of the split gear)"),
    "J3": (9.86e-6, "kg.m2", "chosen, = J2"),
    "k_s": (7e7, "N/m", "chosen: single-tooth stiffness of a 5 mm wide pair (ISO 6336 c' ~ 14 N/mm/um)"),
    "k_d": (1.4e8, "N/m", "chosen: double-tooth zone = 2 x single"),
    "zeta": (0.08, "1", "seed 000 Figs. 12-15: damping ratio 0.08 (also 0.2)"),
    "backlash": (0.05e-3, "m", "chosen: 50 um total on the line of action, without the scissor"),
    "phase_model": (1, "1", "1: each mesh takes the stiffness of the flank it touches at the pinion's angle, the "
                            "back flank's from the involute mirror relation (seed 002 eq. 5-9), so the g1g2/g1g3 "
                            "phase and the reversal follow from the geometry; 0: seed 000's constant phase mesh_phase"),
    "mesh_phase": (0.4217, "1", "phase_model 0 only: phase of mesh g1-g3 at t = 0 in mesh periods, seed 000 §4.2 "
                                "theta13|t=0 = phi_p' - phi_p - 2 phi, rebuilt in docs/seed000_antibacklash.md"),
    "ktor": (1e5 * NMM, "N.m/rad", "seed 000 Figs. 19-20: 1e5 N.mm/rad (sweep 1e3..1e9 N.mm/rad)"),
    "Tpre": (1000 * NMM, "N.m", "seed 000 Fig. 18: 1000 N.mm (sweep 1..1e5 N.mm); where it acts: preload_at"),
    "preload_at": (1, "1", "where Tpre is the spring torque. 1 (closed): both flanks just touching, teeth undeformed "
                           "(x_tor = backlash): seed 000 §3.3, T23 = ktor (Tpre/ktor + theta3 - theta2) with the angles "
                           "of its backlash-free assembly ('two sides of a tooth of g1 contact ... g2 and g3', §2) and "
                           "'ignoring the effects of gear tooth deformation'. 0 (aligned): at theta2 = theta3, so the "
                           "preload left at closure is Tpre - ktor backlash / rb2, negative above ktor = Tpre rb2 / "
                           "backlash (3.76e5 N.mm/rad at 1000 N.mm): the spring cannot close the backlash"),
    "drive": (0, "1", "0 (torque): T1 on a free g1 (seed 000 Fig. 11-17, friction slows it, Fig. 15); 1 (speed): g1 "
                      "held at speed_rpm (seed 000 §5.3: RDTE/ODTE 'at a specific constant rotation speed (2000 rpm)'), "
                      "T1 unused"),
    "friction": (0, "1", "tooth friction on both meshes: 0 off, 1 seed 000 §5.2 (mu = 0 at the pitch point, growing "
                         "away from it, clipped at +-mu_max; the Dowson formula of its Appendix B is lost: GearMesh "
                         "mu_model 2, mu = kappa v_slide / v_roll)"),
    "mu_max": (0.08, "1", "seed 000 §5.2: mu clipped to [-0.08, 0.08]"),
    "kappa": (0.3, "1", "chosen: GearMesh's default slope of mu = kappa v_slide / v_roll (clip reached near the "
                        "ends of the path, the shape of seed 000 Fig. 11)"),
    "zeta_spring": (0.08, "1", "chosen: the mesh damping ratio applied to the spring (c23 not given)"),
    "T1": (100 * NMM, "N.m", "seed 000 Fig. 11: drive torque 100 N.mm"),
    "T2": (200 * NMM, "N.m", "seed 000 Fig. 11: load torque 200 N.mm on g2"),
    "speed_rpm": (2000.0, "rpm", "seed 000 §5.3: 2000 rpm"),
    "reverse": (0, "1", "0 positive rotation, 1 reversal (seed 000 §4.3)"),
    "step": (1e-6, "s", "chosen: mesh modes near 20 kHz with these small gears need omega*h < 0.2; "
                        "docs/convergence.md: trajectory error against the step, rattling on both flanks"),
    "stop": (0.05, "s", "chosen: 33 mesh periods at 2000 rpm"),
    "start": START,
    "output_interval": (1e-5, "s", "seed 000 uses a 1e-5 s step"),
    "t_settle": (0.01, "s", "metrics use t >= t_settle"),
}


# the units the papers quote these parameters in (run --list shows them beside SI; --set takes any unit)
PAPER_UNITS = {
    "m": "mm", "alpha": "deg", "backlash": "um", "ktor": "N*mm/rad", "Tpre": "N*mm", "T1": "N*mm",
    "T2": "N*mm", "k_s": "N/um", "k_d": "N/um", "step": "us", "stop": "ms", "output_interval": "us",
    "t_settle": "ms",
}

RECORD = ["g1.w", "g2.w", "g3.w", "g1.a", "mesh12.x", "mesh12.F", "mesh12.x_dot", "mesh13.x", "mesh13.F",
          "mesh13.x_dot", "spring.tau", "spring.x_tor", "mesh12.k_mesh", "mesh13.k_mesh",
          "mesh12.impacts", "mesh12.short_contacts", "mesh13.impacts", "mesh13.short_contacts", "mesh12.state",
          "mesh13.state"]

PLOTS = {
    "time": ["g1.w", "g2.w", "mesh12.F", "mesh13.F", "spring.tau", "spring.x_tor"],
    "dte": ["mesh12.x", "mesh13.x", "spring.x_tor"],
    "phase": ("mesh12.x", "mesh12.x_dot"),
    "spectrum": ["mesh12.x", "mesh13.x", "g1.a"],
    "fmax": 20000.0,
    "order_speed": "g1.w",  # orders of the pinion: the mesh order is z1
}


def build(**overrides) -> System:
    p = resolve(DEFAULTS, overrides, "antibacklash")
    z1, z2, m, alpha = int(p["z1"]), int(p["z2"]), p["m"], p["alpha"]
    rb1, rb2 = base_radius(m, z1, alpha), base_radius(m, z2, alpha)
    eps = transverse_contact_ratio(m, z1, z2, alpha)
    sign = -1.0 if int(p["reverse"]) else 1.0
    w1 = sign * p["speed_rpm"] * RPM
    w2 = w1 * rb1 / rb2
    # spring damping from a ratio on the g2-g3 relative mode
    J23 = p["J2"] * p["J3"] / (p["J2"] + p["J3"])
    c23 = 2 * p["zeta_spring"] * math.sqrt(p["ktor"] * J23)
    geometric = int(p["phase_model"]) == 1
    if int(p["preload_at"]) not in (0, 1) or int(p["drive"]) not in (0, 1) or int(p["friction"]) not in (0, 1):
        raise ValueError(f"antibacklash: preload_at, drive and friction take 0 or 1 (got {p['preload_at']}, "
                         f"{p['drive']}, {p['friction']})")
    # the spring block's Tpre acts at theta2 = theta3; closed flanks sit at x_tor = backlash, where the
    # spring has relaxed by ktor backlash / rb2 (docs/seed000_antibacklash.md, "Preload")
    Tpre_aligned = p["Tpre"] + (p["ktor"] * p["backlash"] / rb2 if int(p["preload_at"]) == 1 else 0.0)
    mesh = {"z_a": z1, "z_b": z2, "m": m, "alpha": alpha, "b": p["backlash"], "k_model": 1, "eps_alpha": eps,
            "k_s": p["k_s"], "k_d": p["k_d"], "zeta": p["zeta"], "J_a": p["J1"], "k_back": 1 if geometric else 0}
    if int(p["friction"]):
        mesh.update(mu_model=2, mu_max=p["mu_max"], kappa=p["kappa"])
    held = int(p["drive"]) == 1
    blocks = {
        "load": {"type": "TorqueSource", "params": {"tau0": -sign * p["T2"], "A1": 0.0}},
        "g1": ({"type": "SpeedSource", "params": {"w0": w1}} if held
               else {"type": "Inertia", "params": {"J": p["J1"], "w_start": w1}}),
        "g2": {"type": "Inertia", "params": {"J": p["J2"], "w_start": w2}},
        "g3": {"type": "Inertia", "params": {"J": p["J3"], "w_start": w2}},
        "mesh12": {"type": "GearMesh", "params": {**mesh, "J_b": p["J2"], "s0": 0.0}},
        "mesh13": {"type": "GearMesh", "params": {**mesh, "J_b": p["J3"],
                                                  "s0": 0.0 if geometric else p["mesh_phase"] % 1.0}},
        "spring": {"type": "AntibacklashSpring", "params": {"ktor": p["ktor"], "Tpre": Tpre_aligned, "c23": c23, "rb": rb2}},
    }
    if not held:
        blocks = {"drive": {"type": "TorqueSource", "params": {"tau0": sign * p["T1"], "A1": 0.0}}, **blocks}
    connections = ([] if held else ["drive.tau -> g1.tau_a"]) + [
        "load.tau -> g2.tau_a",
        "g1.phi -> mesh12.phi_a", "g1.w -> mesh12.w_a", "g2.phi -> mesh12.phi_b", "g2.w -> mesh12.w_b",
        "mesh12.tau_a -> g1.tau_b", "mesh12.tau_b -> g2.tau_b",
        "g1.phi -> mesh13.phi_a", "g1.w -> mesh13.w_a", "g3.phi -> mesh13.phi_b", "g3.w -> mesh13.w_b",
        "mesh13.tau_a -> g1.tau_c", "mesh13.tau_b -> g3.tau_a",
        "g2.phi -> spring.phi_a", "g2.w -> spring.w_a", "g3.phi -> spring.phi_b", "g3.w -> spring.w_b",
        "spring.tau_a -> g2.tau_c", "spring.tau_b -> g3.tau_b",
    ]
    m_e = equivalent_mass(rb1, p["J1"], rb2, p["J2"])
    return with_start(System("antibacklash", blocks, connections, record=list(RECORD), step=p["step"], stop=p["stop"],
                  output_interval=p["output_interval"], kind="antibacklash",
                  info={"start": p["start"], "t_settle": p["t_settle"], "m_e": m_e}))


def metrics(results, system) -> dict:
    from systems.analysis.metrics import odte, rdte

    r = steady(results, system)
    out = {}
    for label, name in (("x1", "mesh12.x"), ("x2", "mesh13.x"), ("xtor", "spring.x_tor")):
        out[f"RDTE_{label}_m"] = rdte(r[name])
        out[f"ODTE_{label}_m"] = odte(r[name])
    for label, name in (("x1", "mesh12.x"), ("x2", "mesh13.x")):
        x, b = r[name], system.param(name.split(".")[0], "b")
        out[f"fraction_separated_{label}"] = float(((x > -b / 2) & (x < b / 2)).mean())
    out["mean_T23_N_m"] = float(r["spring.tau"].mean())
    # the pinion's speed over the window: a torque-driven g1 slows under friction (seed 000 Fig. 15)
    out["g1_rpm_mean"] = float(r["g1.w"].mean() * 60 / (2 * math.pi))
    return out


# -- what the seed's figures are read against -----------------------------------------------------
def reference_geometry():
    """rb2, the backlash, the mesh stiffnesses and T2 from the topology's DEFAULTS (not from a run)."""
    p = {k: v[0] for k, v in DEFAULTS.items()}
    rb2 = 0.5 * p["m"] * p["z2"] * math.cos(p["alpha"])
    return {"rb2": rb2, "b": p["backlash"], "k_s": p["k_s"], "k_d": p["k_d"], "T2": p["T2"], "Tpre": p["Tpre"],
            "ktor": p["ktor"]}


def flank_rdte(r, dte, b):
    """RDTE of the DTE measured from the flank it touches: our x is measured from the middle of the gap
    (x1, x2 sit near +-b/2, xtor near b), the paper's gear has no gap; mean = sqrt(RDTE^2 - ODTE^2)."""
    rd, od = r.get(f"RDTE_{dte}_m", math.nan), r.get(f"ODTE_{dte}_m", math.nan)
    m = math.sqrt(max(rd * rd - od * od, 0.0))
    off = b if dte == "xtor" else b / 2
    return math.sqrt((m - off) ** 2 + od * od)
