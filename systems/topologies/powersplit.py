"""Marine power-split gearbox, seed 003, torsional model.

    HP speed -> 1H ==12== 2H ~~k_s~~ 4H ==46== \\
                \\==13== 3H ~~k_s~~ 5H ==56== -> 6 (output) -> load torque
    LP speed -> 1L ==12== 2L ~~k_s~~ 4L ==46== /
                \\==13== 3L ~~k_s~~ 5L ==56== /

Each input pinion (imposed speed, seed 003 §4.1 sweeps 1000..6000 rpm)
meshes with two I-stage gears; linkage shafts (torsional springs, §4.2
sweeps k_s 1e5..1e7 N.m/rad) carry the torque to the II-stage pinions; all
four mesh with the one output gear, which carries the load torque.
Backlash in every mesh: the paper's "initial backlash" b0 (0.3 / 0.8 / 1.3
mm) is the half gap of its eq. (2)-(4) (b = 2 b0), so the total backlash of
each mesh is 2 b0.  The torsional reduction keeps 9 inertias (2, 3, 4, 5 of
each set and 6) and two speed sources; the bearing (x, y) degrees of
freedom of the paper's 33-DOF model, and with them eq. (3)'s dynamic centre
distance, are left out (b stays 2 b0).  Eq. (6)'s factor cos(beta) is
applied to stiffness and damping.

Teeth and modules are seed 003 Table 1; inertias, face widths, mesh
stiffness, damping, transmission errors and torques are not in the paper
and are chosen (docs/seed003_powersplit.md).  The run starts in static
equilibrium under the load (each mesh closed on its drive flank by its
static deflection, each linkage shaft twisted by its torque), with equal
power from the two inputs.  Metrics: RMS of the output's angular
acceleration, as rb6 * theta6'' on the line of action, and of its
vibration displacement rb6 (theta6 - mean motion), both with the mean removed.
"""
from __future__ import annotations

import math

import numpy as np

from components.mesh.geometry import transverse_pressure_angle
from components.units import DEG

from ..model import System
from . import resolve, steady

RPM = 2 * math.pi / 60
SETS = ("H", "L")

DEFAULTS = {
    "z1H": (32, "1", "seed 003 Table 1"), "z1L": (40, "1", "seed 003 Table 1"),
    "z2H": (138, "1", "seed 003 Table 1 (z3 = z2)"), "z2L": (130, "1", "seed 003 Table 1 (z3 = z2)"),
    "z4": (30, "1", "seed 003 Table 1 (z5 = z4, both sets)"), "z6": (278, "1", "seed 003 Table 1"),
    "m1": (5e-3, "m", "seed 003 Table 1: I-stage normal module 5 mm"),
    "m2": (8e-3, "m", "seed 003 Table 1: II-stage normal module 8 mm"),
    "alpha_n": (20 * DEG, "rad", "seed 003 Table 1"),
    "beta": (25 * DEG, "rad", "seed 003 Table 1 (printed once; both stages)"),
    "J2H": (51.8, "kg.m2", "chosen: steel disc, pitch radius, 0.2 m face"), "J2L": (40.8, "kg.m2", "chosen, as J2H"),
    "J4": (1.52, "kg.m2", "chosen: steel disc, pitch radius, 0.4 m face"),
    "J6": (1.118e4, "kg.m2", "chosen: steel disc, pitch radius, 0.4 m face"),
    "k1": (4e9, "N/m", "chosen: I-stage mean mesh stiffness (ISO 6336 c_gamma ~ 20 N/mm/um x 0.2 m)"),
    "k2": (8e9, "N/m", "chosen: II-stage mean mesh stiffness (x 0.4 m)"),
    "zeta": (0.05, "1", "chosen mesh damping ratio"),
    "k_s": (5e5, "N.m/rad", "seed 003 §4.2: the optimum linkage-shaft stiffness"),
    "zeta_s": (0.02, "1", "chosen linkage-shaft damping ratio"),
    "b0": (0.3e-3, "m", "seed 003 §4: initial (half) backlash 0.3 mm; also 0.8, 1.3"),
    "e1": (5e-6, "m", "chosen: I-stage static TE amplitude at the mesh frequency (ISO 1328 grade 5-6)"),
    "e2": (8e-6, "m", "chosen: II-stage static TE amplitude"),
    # the paper's time-varying mesh stiffness (seed 003 abstract, eq. 6: k_ij(t)); it prints no law or value
    "k_ripple1": (0.1, "1", "chosen: I-stage stiffness fluctuation, k(s) = k1 [1 + k_ripple1 cos(2 pi s)] over the "
                            "mesh period (docs/seed003_powersplit.md §3: herringbone, total contact ratio > 4, 0.1 a "
                            "generous upper value); the default because seed 003 models k_ij(t); 0: the constant "
                            "stiffness the topology had before"),
    "k_ripple2": (0.1, "1", "chosen: II-stage stiffness fluctuation, as k_ripple1"),
    "k_phase": (0.0, "rad", "chosen: phase of the stiffness fluctuation against the TE harmonic 1 (both follow the "
                            "pinion's mesh position s); 0: stiffest where the TE passes zero upwards (unknown in the paper)"),
    # the paper's e_ij(t) has no law or value either: harmonics 2..3 of the mesh order, off by default
    "e1_h2": (0.0, "m", "chosen: I-stage static TE, harmonic 2 of the mesh order (0: one harmonic, as before)"),
    "e2_h2": (0.0, "m", "chosen: II-stage static TE, harmonic 2 of the mesh order"),
    "e1_h3": (0.0, "m", "chosen: I-stage static TE, harmonic 3"),
    "e2_h3": (0.0, "m", "chosen: II-stage static TE, harmonic 3"),
    "speed_rpm": (3000.0, "rpm", "HP input speed (seed 003 sweeps 1000..6000 rpm; peaks near 2100, 2600, 4300)"),
    "ramp_rpm_s": (0.0, "rpm/s", "chosen: HP input speed ramp (a run-up; the LP input follows at the speed ratio); "
                                 "0: constant speed"),
    "T_load": (639.4e3, "N.m", "chosen: 5 MW per turbine at 6000 rpm, equal power, held over the sweep"),
    "step": (5e-6, "s", "chosen: below 1/40 of the fastest mesh period at 6000 rpm; docs/convergence.md: "
                        "trajectory error against the step without load, every mesh rattling"),
    "stop": (0.2, "s", "chosen"),
    "output_interval": (2e-5, "s", "chosen"),
    "t_settle": (0.05, "s", "metrics use t >= t_settle"),
}


# the units the papers quote these parameters in (run --list shows them beside SI; --set takes any unit)
PAPER_UNITS = {
    "m1": "mm", "m2": "mm", "alpha_n": "deg", "beta": "deg", "b0": "mm", "e1": "um", "e2": "um", "k1": "N/um",
    "k2": "N/um", "T_load": "kN*m", "step": "us", "output_interval": "us",
}

PLOTS = {
    "time": ["out.w", "out.a_t", "m46H.F", "m12H.F", "m12L.F", "shaft24H.tau"],
    "dte": ["m12H.x", "m46H.x", "m12L.x", "m46L.x"],
    "phase": ("m46H.x", "m46H.x_dot"),
    "spectrum": ["out.a_t", "m12H.x", "m46H.x"],
    "fmax": 6000.0,
    "order_speed": "inH.w",  # orders of the HP input pinion: the I-stage HP mesh order is z1H
    "orders": (32.0,),
    # the load each stage shares: the two I-stage gears of each input, the four II-stage pinions on the output
    "sharing": {"inputs (power)": ["inH.P", "inL.P"], "I stage, HP": ["m12H.F", "m13H.F"], "I stage, LP": ["m12L.F", "m13L.F"],
                "II stage": ["m46H.F", "m56H.F", "m46L.F", "m56L.F"]},
}


def derived(results, system):
    """The output gear's acceleration on the line of action, rb6 theta6'' [m/s2] (out.a_t): the
    quantity the metrics report, so that the plots and the metrics read the same; the power each
    input delivers, tau w [W] (in<s>.P), for the HP/LP sharing."""
    from ..analysis.results import Results

    rb6 = system.param("m46H", "rb_b")
    data, units = dict(results.data), {**results.units, "out.a_t": "m/s2"}
    data["out.a_t"] = rb6 * results["out.a"]
    for s in SETS:
        if f"in{s}.tau" in results and f"in{s}.w" in results:
            data[f"in{s}.P"], units[f"in{s}.P"] = results[f"in{s}.tau"] * results[f"in{s}.w"], "W"
    return Results(results.time, data, units, results.meta)


def geometry(p):
    alpha_t = transverse_pressure_angle(p["alpha_n"], p["beta"])
    cb = math.cos(p["beta"])
    rb = lambda z, mn: 0.5 * z * (mn / cb) * math.cos(alpha_t)  # noqa: E731
    g = {"alpha_t": alpha_t, "rb6": rb(p["z6"], p["m2"]), "rb4": rb(p["z4"], p["m2"])}
    for s in SETS:
        g[f"rb1{s}"] = rb(p[f"z1{s}"], p["m1"])
        g[f"rb2{s}"] = rb(p[f"z2{s}"], p["m1"])
    return g


def mesh_laws(p, stage, k):
    """The GearMesh parameters of a stage's time-varying stiffness and TE harmonics 2-3 (seed 003 eq. 5-6:
    k_ij(t), e_ij(t)); nothing when they are off, so that the constant-stiffness, one-harmonic mesh
    stays the block it was (bit for bit)."""
    out = {}
    ripple = p[f"k_ripple{stage}"]
    if ripple:
        if not 0.0 <= ripple < 1.0:
            raise ValueError(f"powersplit: k_ripple{stage} = {ripple} must be in [0, 1) (k(s) > 0)")
        # k(s) = k [1 + r cos(2 pi s + k_phase)] as the Fourier law's harmonic 1
        out.update(k_model="fourier", kc1=ripple * k * math.cos(p["k_phase"]), ks1=-ripple * k * math.sin(p["k_phase"]))
    for n in (2, 3):
        if p[f"e{stage}_h{n}"]:
            out[f"e{n}"] = p[f"e{stage}_h{n}"]
    return out


def build(**overrides) -> System:
    p = resolve(DEFAULTS, overrides, "powersplit")
    g = geometry(p)
    cb = math.cos(p["beta"])
    b = 2 * p["b0"]
    rb6, rb4 = g["rb6"], g["rb4"]
    k1, k2 = p["k1"] * cb, p["k2"] * cb  # eq. (6): F = cos(beta) [k f(delta) + c delta']
    w1H = p["speed_rpm"] * RPM
    # kinematics from the HP side: w6 from HP, LP pinion speed to match
    w2H = w1H * g["rb1H"] / g["rb2H"]
    w4 = w2H
    w6 = w4 * rb4 / rb6
    F2 = p["T_load"] / (4 * rb6)  # equal share of the four II-stage meshes
    blocks, conns, record = {}, [], ["out.w", "out.a", "out.phi", "inH.w", "inL.w"]
    blocks["out"] = {"type": "Inertia", "params": {"J": p["J6"], "w_start": w6}}
    blocks["load"] = {"type": "TorqueSource", "params": {"tau0": -p["T_load"], "A1": 0.0}}
    conns.append("load.tau -> out.tau_e")
    out_inputs = iter(["tau_a", "tau_b", "tau_c", "tau_d"])
    z_mesh2 = int(p["z4"])
    for s in SETS:
        rb1, rb2 = g[f"rb1{s}"], g[f"rb2{s}"]
        J2 = p[f"J2{s}"]
        F1 = F2 * rb4 / rb2
        x2 = b / 2 + F2 / k2
        x1 = b / 2 + F1 / k1
        phi4 = x2 / rb4  # theta6 = 0
        phi2 = phi4 + F2 * rb4 / p["k_s"]
        phi1 = (x1 + rb2 * phi2) / rb1
        w1 = w2H * rb2 / rb1 if s == "L" else w1H
        w2 = w1 * rb1 / rb2
        blocks[f"in{s}"] = {"type": "SpeedSource", "params": {"w0": w1, "phi0": phi1}}
        if p["ramp_rpm_s"]:
            blocks[f"in{s}"]["params"]["dwdt"] = p["ramp_rpm_s"] * RPM * w1 / w1H
        c1 = 2 * p["zeta"] * math.sqrt(k1 * J2 / rb2**2)  # pinion speed imposed: m_e = J2 / rb2^2
        me2 = 1.0 / (rb4**2 / p["J4"] + rb6**2 / p["J6"])
        c2 = 2 * p["zeta"] * math.sqrt(k2 * me2)
        J24 = J2 * p["J4"] / (J2 + p["J4"])
        c_s = 2 * p["zeta_s"] * math.sqrt(p["k_s"] * J24)
        for branch, (g2, g4) in (("1", ("2", "4")), ("2", ("3", "5"))):
            n2, n4 = f"g{g2}{s}", f"g{g4}{s}"
            blocks[n2] = {"type": "Inertia", "params": {"J": J2, "w_start": w2, "phi_start": phi2}}
            blocks[n4] = {"type": "Inertia", "params": {"J": p["J4"], "w_start": w4, "phi_start": phi4}}
            mI, mII, sh = f"m1{g2}{s}", f"m{g4}6{s}", f"shaft{g2}{g4}{s}"
            blocks[mI] = {"type": "GearMesh", "params": {
                "z_a": int(p[f"z1{s}"]), "z_b": int(p[f"z2{s}"]), "rb_a": rb1, "rb_b": rb2, "b": b, "k": k1,
                "c": c1 * cb, "e1": p["e1"], **mesh_laws(p, "1", k1)}}
            blocks[mII] = {"type": "GearMesh", "params": {
                "z_a": z_mesh2, "z_b": int(p["z6"]), "rb_a": rb4, "rb_b": rb6, "b": b, "k": k2,
                "c": c2 * cb, "e1": p["e2"], **mesh_laws(p, "2", k2)}}
            blocks[sh] = {"type": "SpringDamper", "params": {"c": p["k_s"], "d": c_s}}
            conns += [
                f"in{s}.phi -> {mI}.phi_a", f"in{s}.w -> {mI}.w_a", f"{n2}.phi -> {mI}.phi_b", f"{n2}.w -> {mI}.w_b",
                f"{mI}.tau_a -> in{s}.tau_{'a' if branch == '1' else 'b'}", f"{mI}.tau_b -> {n2}.tau_a",
                f"{n2}.phi -> {sh}.phi_a", f"{n2}.w -> {sh}.w_a", f"{n4}.phi -> {sh}.phi_b", f"{n4}.w -> {sh}.w_b",
                f"{sh}.tau_a -> {n2}.tau_b", f"{sh}.tau_b -> {n4}.tau_a",
                f"{n4}.phi -> {mII}.phi_a", f"{n4}.w -> {mII}.w_a", f"out.phi -> {mII}.phi_b", f"out.w -> {mII}.w_b",
                f"{mII}.tau_a -> {n4}.tau_b", f"{mII}.tau_b -> out.{next(out_inputs)}",
            ]
            record += [f"{mI}.x", f"{mI}.F", f"{mII}.x", f"{mII}.F", f"{mII}.x_dot", f"{sh}.tau", f"{mI}.x_dot"]
            record += [f"{mI}.state", f"{mII}.state"]
            record += [f"{m}.{c}" for m in (mI, mII) for c in ("impacts", "short_contacts")]  # resolution
        record += [f"in{s}.tau"]
    return System("powersplit", blocks, conns, record=record, step=p["step"], stop=p["stop"],
                  output_interval=p["output_interval"], kind="powersplit",
                  info={"t_settle": p["t_settle"], "alpha_t": g["alpha_t"]})


def metrics(results, system) -> dict:
    from ..analysis.metrics import rms

    r = steady(results, system)
    rb6 = system.param("m46H", "rb_b")  # the output gear's base radius, in each of its meshes
    t = r.time
    phi = r["out.phi"]
    trend = np.polyval(np.polyfit(t, phi, 1), t) if len(t) > 2 else phi
    out = {
        "rms_output_acceleration_m_s2": rms(rb6 * (r["out.a"] - r["out.a"].mean())),
        "rms_output_displacement_m": rms(rb6 * (phi - trend)),
    }
    for name in r.names:
        if name.endswith(".x"):
            x, b = r[name], system.param(name[:-2], "b")
            # the DTE from the drive flank, x - b/2: the teeth's deflection (< 0 apart), without the gap's offset
            out[f"rms_dte_flank_{name[:-2]}_m"] = rms(x - b / 2)
            out[f"odte_{name[:-2]}_m"] = rms(x - x.mean())  # its oscillating part, about the mean
            out[f"fraction_out_of_contact_{name[:-2]}"] = float((x < b / 2).mean())
    r = derived(r, system)
    for label, names in PLOTS["sharing"].items():
        # load sharing coefficient: the largest share of a branch over equal sharing (1: equal)
        if not all(n in r for n in names):
            continue
        total = sum(r[n] for n in names)
        ok = total != 0.0
        share = max(float(np.max(r[n][ok] / total[ok])) for n in names) if ok.any() else float("nan")
        key = label.replace(" (power)", "").replace(",", "").replace(" ", "_")
        out[f"load_sharing_coefficient_{key}"] = share * len(names)
    return out
