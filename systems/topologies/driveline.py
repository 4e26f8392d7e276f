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

import numpy as np

from components.mesh.geometry import transverse_pressure_angle
from components.mesh.stiffness import SEED004_TABLE1
from components.units import DEG

from systems.model import System
from systems.analysis.metrics import on_grid
from systems.results import steady
from systems.topologies import START, resolve, with_start

DEFAULTS = {
    "gear": (5, "1", "seed 004 Table 1 gear pair 1..5 (5th: highest rattle index in the paper)"),
    "J_flywheel": (0.1, "kg.m2", "seed 004 §5.3: a passenger-car flywheel is about 0.1 kg m2"),
    "J_hub": (0.005, "kg.m2", "seed 004 §5.3: lower end of its hub sweep 0.005..0.5 (chosen)"),
    "J_shaft": (2e-3, "kg.m2", "chosen: primary shaft with its gear"),
    "k_in": (1.29e4, "N.m/rad", "meant to put the hub/shaft mode at 478 Hz (seed 004 Table 2, mode 3); it gives 447.5 Hz in the gear-5 model and 404.9 Hz in the detailed one (docs/modes.md), 1.48e4 would give 478 Hz; left for the seed 004 report to settle, since it moves every driveline reference"),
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
    "width_scale": (1.0, "1", "seed 004 Fig. 10b: face width over Table 1's (1, 0.9, 0.8, 0.7); k_p scales with it "
                              "(seed 004 §2.3: k_p is proportional to w), eps_beta too (chosen: Maitra's eps_beta = "
                              "w sin(beta)/(pi m_n)); 1 uses the Table 1 pair as it is"),
    "helix_shift": (0.0, "rad", "seed 004 Fig. 10a: helix angle minus Table 1's (+2 deg, -3 deg); chosen: normal module, "
                                "teeth and the path of contact kept, so X_z = pi m_n cos(alpha_t)/cos(beta), "
                                "eps_alpha = L/X_z and eps_beta follow; k_p per unit width kept (seed 004 Fig. 3a: "
                                "the helix barely moves the mean stiffness; Cai's k_p(beta) is not in the seed)"),
    "step": (5e-6, "s", "communication step: the mesh's contacts last ~100 us; at 1e-5 s 24 % of them last fewer "
                        "than the 10 steps that keep a rebound's restitution within 0.5 %, at 5e-6 s none "
                        "(docs/convergence.md; the run warns when it is under-resolved); "
                        "docs/convergence.md: RI's long-window statistics at 5e-6 s lie inside those of "
                        "steps down to 1e-7 s"),
    "stop": (2.0, "s", "seed 004 §5.1 reads the operating point after 2 s"),
    "start": START,
    "output_interval": (1e-4, "s", "seed 004 §4: 0.1 ms sampling"),
    "t_settle": (1.0, "s", "metrics use t >= t_settle (seed 004's 1-2 s window; the rattle is chaotic and "
                           "intermittent, so this window pins RI to tens of per cent only: docs/convergence.md "
                           "gives the window for +-5 %)"),
}


# the units the papers quote these parameters in (run --list shows them beside SI; --set takes any unit)
PAPER_UNITS = {
    "k1": "N*m/deg", "k2": "N*m/deg", "theta12": "deg", "alpha_n": "deg", "backlash": "mm",
    "centre_distance": "mm",
}

RECORD = ["flywheel.w", "flywheel.a", "hub.w", "shaft.w", "shaft.a", "gear.w", "gear.a", "clutch.phi_rel",
          "clutch.tau", "clutch.H", "clutch.E_diss", "mesh.x", "mesh.x_dot", "mesh.F", "mesh.k_mesh",
          "engine.tau", "shaft.phi", "gear.phi",
          "mesh.impacts", "mesh.short_contacts", "mesh.state"]

# the compiled engine keeps these signals' mean square over every step (metrics: RI from every step)
EVERY_STEP = ["gear.a", "flywheel.a"]
PAPER_SAMPLING = 1e-4  # s, seed 004 §4: the 0.1 ms sampling its RI is read at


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


def modified_pair(gear, width_scale, helix_shift, C_a, alpha_n=20.0 * DEG):
    """Cai parameters (eps_alpha, eps, k_p) of a Table 1 pair with its face width scaled and its helix
    angle shifted (seed 004 §5.2, Fig. 10), as DEFAULTS' width_scale and helix_shift describe.
    The unmodified pair's k_p is its calibration to Table 1's mean stiffness; the modified pair's
    mean stiffness then follows from eq. (5)-(7) (k_mean = k_p * integral of eq. 5 over X_z)."""
    from components.mesh.geometry import axial_contact_ratio
    from components.mesh.stiffness import cai_integral, seed004_pair

    pair = seed004_pair(gear)
    beta, X_z, eps_a0 = pair["beta"], pair["X_z"], pair["eps_alpha"]
    k_p0 = pair["k_mean"] / cai_integral(pair["eps"], eps_a0, C_a)
    m_n = X_z * math.cos(beta) / (math.pi * math.cos(transverse_pressure_angle(alpha_n, beta)))
    beta2 = beta + helix_shift
    if not 0.0 < beta2 < 45.0 * DEG:
        raise ValueError(f"driveline: helix_shift = {helix_shift!r} rad puts gear {gear}'s helix angle at "
                         f"{beta2 / DEG:.2f} deg; allowed (0, 45) deg")
    X_z2 = math.pi * m_n * math.cos(transverse_pressure_angle(alpha_n, beta2)) / math.cos(beta2)
    eps_alpha = eps_a0 * X_z / X_z2
    eps = eps_alpha + axial_contact_ratio(pair["width"] * width_scale, beta2, X_z2, alpha_n)
    k_p = k_p0 * width_scale
    return {"eps_alpha": eps_alpha, "eps": eps, "k_p": k_p, "k_mean": k_p * cai_integral(eps, eps_alpha, C_a),
            "beta": beta2, "X_z": X_z2}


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
    if p["width_scale"] != 1.0 or p["helix_shift"] != 0.0:
        if p["width_scale"] <= 0.0:
            raise ValueError(f"driveline: width_scale = {p['width_scale']!r}; allowed > 0")
        mod = modified_pair(int(p["gear"]), p["width_scale"], p["helix_shift"], p["C_a"])
        blocks["mesh"]["params"].update(cai_pair=0, eps_alpha=mod["eps_alpha"], eps=mod["eps"], k_p=mod["k_p"])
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
    return with_start(System("driveline", blocks, connections, record=list(RECORD), step=p["step"], stop=p["stop"],
                  output_interval=p["output_interval"], kind="driveline",
                  # orders of the engine's crankshaft: f_engine is the 2nd order of a four-cylinder engine
                  info={"start": p["start"], "t_settle": p["t_settle"], "alpha_t": g["alpha_t"], "f_ref": 0.5 * p["f_engine"],
                        "every_step": list(EVERY_STEP)}))


def metrics(results, system) -> dict:
    """The run folder's numbers over the steady window, from two passes over its rows read a block
    at a time (Results.chunks), so that a long run's metrics hold one block, not its columns."""
    from systems.analysis.metrics import ratio_interval, settling
    from systems.analysis.sums import Sums

    r = steady(results, system)
    b = system.param("mesh", "b")
    theta12 = system.param("clutch", "theta12")
    n = len(r.time)
    dt = float(r.time[1] - r.time[0]) if n > 1 else None
    grid_any = n > 1 and on_grid(r.time[:2], PAPER_SAMPLING, dt) is not None
    first = Sums(n)
    n_grid = 0
    for i, t, (g, f, phi, x, w) in r.chunks(["gear.a", "flywheel.a", "clutch.phi_rel", "mesh.x", "shaft.w"]):
        first.add(i, g=g, f=f, g2=g * g, f2=f * f, phi=phi, x2=x * x, w=w,
                  separated=(x > -b / 2) & (x < b / 2), back=x <= -b / 2,
                  drive=-phi > theta12, idle=abs(phi) <= theta12)
        if grid_any:
            n_grid += int(on_grid(t, PAPER_SAMPLING, dt).sum())
    g_mean, f_mean = first.mean("g"), first.mean("f")
    # the 0.1 ms samples are the window's own when it was recorded at 0.1 ms (the default)
    grid = first if n_grid == n else Sums(n_grid)
    second, k = Sums(n), 0
    for i, t, (g, f) in r.chunks(["gear.a", "flywheel.a"]):
        gc, fc = g - g_mean, f - f_mean
        second.add(i, gc2=gc * gc, fc2=fc * fc)
        if grid is not first and n_grid:
            on = on_grid(t, PAPER_SAMPLING, dt)
            grid.add(k, g2=g[on] * g[on], f2=f[on] * f[on])
            k += int(on.sum())
    rms = lambda sums, k: float(np.sqrt(sums.mean(k)))  # noqa: E731
    settled = settling(first, "g2", "f2")
    return {
        # seed 004 eq. (8), after Padmanabhan et al.: rms(gear acceleration) / rms(flywheel acceleration)
        "RI": rms(first, "g2") / rms(first, "f2"),
        # batch means over 10 equal parts of the window (0.1 s each by default: 2.5 engine periods)
        "RI_ci95": list(ratio_interval(first, "g2", "f2")[:2]),
        # the window's halves, and whether they differ beyond their scatter (a start not decayed)
        "RI_halves": settled["halves"] if settled else None,
        "RI_settled": settled["settled"] if settled else None,
        **rattle_sources(results, r, system, grid if n_grid >= 20 else None),
        "rms_gear_a_rad_s2": rms(first, "g2"),
        "rms_flywheel_a_rad_s2": rms(first, "f2"),
        # seed 004's Delta-theta = phi_a - phi_b (flywheel ahead of the hub in drive) = -phi_rel
        "clutch_dtheta_mean_deg": float(-first.mean("phi") / DEG),
        "clutch_dtheta_range_deg": [float(-first.max["phi"] / DEG), float(-first.min["phi"] / DEG)],
        "rms_dte_m": rms(first, "x2"),
        "fraction_separated": first.mean("separated"),
        "fraction_back_flank": first.mean("back"),
        "shaft_speed_mean_rad_s": first.mean("w"),
        # eq. (8) with both accelerations taken about their means over the window.  Without drag
        # (seed 004's undamped model of Fig. 6, 10, 11) the driveline speeds up at T_mean/J_total,
        # 18.7 rad/s2 here, which then outweighs the flywheel's 25 Hz part (3.5 rad/s2 rms) in the
        # printed RI; the seed does not say which it took (docs/studies/seed004.md)
        "RI_ac": rms(second, "gc2") / rms(second, "fc2"),
        "RI_ac_ci95": list(ratio_interval(second, "gc2", "fc2")[:2]),
        "gear_a_peak_rad_s2": max(first.max["g"], -first.min["g"]),
        "clutch_fraction_drive": first.mean("drive"),
        "clutch_fraction_idle": first.mean("idle"),
        "impacts_per_s": float((r["mesh.impacts"][-1] - r["mesh.impacts"][0]) / max(r.time[-1] - r.time[0], 1e-12)),
        **clutch_history(results, system),
    }


def rattle_sources(results, r, system, grid) -> dict:
    """RI from the recorded samples at the paper's 0.1 ms (grid: their Sums of g2 and f2, None
    when the record has fewer than 20 on that grid) and from every step of the run, each with its
    batch-means interval and the sampling it was made from.  The acceleration peaks of an impact
    last a few tens of us, so a 0.1 ms sampling sees each impact at a random phase: its RI
    scatters about the every-step one (docs/convergence.md)."""
    from systems.analysis.metrics import every_step_window, ratio_interval
    from systems.analysis.sums import Sums

    out = {}
    if grid is not None:
        lo, hi, _ = ratio_interval(grid, "g2", "f2")
        out["RI_0.1ms"] = float(np.sqrt(grid.mean("g2") / grid.mean("f2")))
        out["RI_0.1ms_ci95"] = [lo, hi]
        out["RI_0.1ms_sampling_s"] = PAPER_SAMPLING
    else:
        out["RI_0.1ms"], out["RI_0.1ms_ci95"], out["RI_0.1ms_sampling_s"] = None, None, None
    t0 = float(r.time[0]) if len(r.time) else 0.0
    window = every_step_window(results, t0)
    source = None
    if window is not None and "gear.a" in window and "flywheel.a" in window:
        source = (window, lambda g2, f2: (g2, f2))
    elif len(r.time) > 1 and abs((r.time[1] - r.time[0]) - system.step) < 1e-9 * system.step:
        source = (r, lambda g, f: (g * g, f * f))  # recorded at every step
    if source is not None and len(source[0].time) >= 20:
        rows, square = source
        sums = Sums(len(rows.time))
        for i, _, (a, c) in rows.chunks(["gear.a", "flywheel.a"]):
            g2, f2 = square(a, c)
            sums.add(i, g2=g2, f2=f2)
        lo, hi, _ = ratio_interval(sums, "g2", "f2")
        out["RI_every_step"] = float(np.sqrt(sums.mean("g2") / sums.mean("f2")))
        out["RI_every_step_ci95"] = [lo, hi]
        out["RI_every_step_sampling_s"] = system.step
    else:  # the FMU engines keep the recorded samples only
        out["RI_every_step"], out["RI_every_step_ci95"], out["RI_every_step_sampling_s"] = None, None, None
    return out


# seed 004 Fig. 7: the clutch's operating point against time, kept as a few samples
HISTORY_TIMES = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0)


def clutch_history(results, system) -> dict:
    """Mean Delta-theta [deg] over the engine period that ends at each of HISTORY_TIMES up to the
    run's end: seed 004 Fig. 7 without its 25 Hz ripple."""
    t = results.time
    period = 1.0 / system.param("engine", "f1")
    out = {}
    for tk in HISTORY_TIMES:
        # the rows of (tk - period, tk], found by binary search: the rest of the run is not read
        i, j = results.index(tk - period - 1e-12, "right"), results.index(tk + 1e-12, "right")
        if len(t) and t[-1] >= tk - 1e-9 and j > i:
            out[f"clutch_dtheta_t{tk:g}s_deg"] = float((-results["clutch.phi_rel"][i:j] / DEG).mean())
    return out


PLOTS = {
    "time": ["engine.tau", "flywheel.w", "shaft.w", "gear.w", "clutch.phi_rel", "mesh.F", "gear.a"],
    "dte": ["mesh.x"],
    "phase": ("mesh.x", "mesh.x_dot"),
    "spectrum": ["gear.a", "flywheel.a", "mesh.F"],
    "fmax": 5000.0,
    "log_frequency": True,  # the engine orders and the 478 Hz mode sit low; impacts fill every frequency
}
