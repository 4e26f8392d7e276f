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

from systems.model import System
from systems.results import steady
from systems.topologies import START, resolve, with_start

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
    # the lateral variant: seed 003 Fig. 2's bearing (x, y) degrees of freedom, eq. 5's projection, eq. 7
    "lateral": (0, "1", "0: torsional (11 inertias; the default, the model every figure but Fig. 5 needs and the "
                        "one the Campbell diagram linearises); 1: every gear body also moves in x, y on its bearings"),
    "m1H": (38.4, "kg", "chosen: steel disc of pitch radius (docs/seed003_powersplit.md §3)"),
    "m1L": (60.0, "kg", "chosen, as m1H"), "m2H": (715.0, "kg", "chosen, as m1H (m3 = m2)"),
    "m2L": (634.0, "kg", "chosen, as m1H"), "m4": (173.0, "kg", "chosen, as m1H (m5 = m4)"),
    "m6": (14850.0, "kg", "chosen, as m1H"),
    "k_b": (1e9, "N/m", "chosen: bearing stiffness of gears 1-5, x and y (top of the paper's output sweep)"),
    "k_b6": (1e9, "N/m", "output-shaft support stiffness, x and y (seed 003 §4.3 sweeps 1e8..1e9)"),
    "zeta_b": (0.05, "1", "chosen: bearing damping ratio, c = 2 zeta sqrt(k m)"),
    "g": (0.0, "m/s2", "chosen 0: with linear bearings and b = 2 b0 the weight only shifts the static position; "
                       "9.81 is eq. 7's -m g (then the start is off equilibrium by the sag's projection, a few um)"),
    "psi_I": (0.0, "rad", "chosen: direction of the centre line 1 -> 2 (3 opposite); Fig. 1 is lost"),
    "psi_II": (45 * DEG, "rad", "chosen: direction of the centre line 6 -> 4H; 5H, 4L, 5L follow at 90 deg steps, "
                                "so the four II-stage forces on gear 6 cancel statically"),
    "dpsi_II": (90 * DEG, "rad", "chosen: angle between neighbouring II-stage pinions around gear 6 (90 deg: the four "
                                 "static forces cancel and gear 6's centre is loaded only dynamically)"),
    "speed_rpm": (3000.0, "rpm", "HP input speed (seed 003 sweeps 1000..6000 rpm; peaks near 2100, 2600, 4300)"),
    "ramp_rpm_s": (0.0, "rpm/s", "chosen: HP input speed ramp (a run-up; the LP input follows at the speed ratio); "
                                 "0: constant speed"),
    "T_load": (639.4e3, "N.m", "chosen: 5 MW per turbine at 6000 rpm, equal power, held over the sweep"),
    "step": (5e-6, "s", "chosen: below 1/40 of the fastest mesh period at 6000 rpm; docs/convergence.md: "
                        "trajectory error against the step without load, every mesh rattling"),
    "stop": (0.2, "s", "chosen"),
    "start": START,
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
    from systems.results import Results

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


class Lateral:
    """The bearing bodies and lines of action of the lateral variant (components/lateral.py)."""

    def __init__(self, p, g, blocks, conns, record):
        self.p, self.blocks, self.conns, self.record = p, blocks, conns, record
        self.slots = {}

    def body(self, name, m, k, static=0.0, psi=0.0):
        c = 2 * self.p["zeta_b"] * math.sqrt(k * m)
        self.blocks[name] = {"type": "LateralBearing", "params": {
            "m": m, "k_x": k, "k_y": k, "c_x": c, "c_y": c, "g": self.p["g"],
            "x_start": static * math.cos(psi), "y_start": static * math.sin(psi)}}
        self.slots[name] = iter("abcd")
        self.record += [f"{name}.x", f"{name}.y"] + ([f"{name}.ax", f"{name}.ay"] if name == "b6" else [])

    def mesh(self, mesh, pinion, rb_a, body_a, body_b, psi):
        loa = f"loa_{mesh}"
        self.blocks[loa] = {"type": "LineOfAction", "params": {"rb_a": rb_a, "psi": psi}}
        sa, sb = next(self.slots[body_a]), next(self.slots[body_b])
        self.conns += [f"{pinion}.phi -> {loa}.phi_a", f"{pinion}.w -> {loa}.w_a",
                       f"{loa}.phi_eff -> {mesh}.phi_a", f"{loa}.w_eff -> {mesh}.w_a", f"{mesh}.F -> {loa}.F",
                       f"{loa}.Fx_a -> {body_a}.Fx_{sa}", f"{loa}.Fy_a -> {body_a}.Fy_{sa}",
                       f"{loa}.Fx_b -> {body_b}.Fx_{sb}", f"{loa}.Fy_b -> {body_b}.Fy_{sb}"]
        for body, side in ((body_a, "a"), (body_b, "b")):
            self.conns += [f"{body}.{q} -> {loa}.{q}_{side}" for q in ("x", "y", "vx", "vy")]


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
    lateral = bool(p["lateral"])
    if lateral:
        lat = Lateral(p, g, blocks, conns, record)
        lat.body("b6", p["m6"], p["k_b6"])
    centres_II = [p["psi_II"] + i * p["dpsi_II"] for i in range(4)]
    normals_II = [c + math.pi + math.pi / 2 - g["alpha_t"] for c in centres_II]  # psi of each II-stage mesh
    # gear 6's static offset under the four II-stage forces (0 when they cancel), F_b = +F n
    F2s = p["T_load"] / (4 * rb6)
    d6 = [sum(F2s * f(n) for n in normals_II) / p["k_b6"] for f in (math.cos, math.sin)] if lateral else [0.0, 0.0]
    if lateral:
        blocks["b6"]["params"].update(x_start=d6[0], y_start=d6[1])
    centre_II = iter(centres_II)
    normal_II = iter(normals_II)
    for s in SETS:
        rb1, rb2 = g[f"rb1{s}"], g[f"rb2{s}"]
        J2 = p[f"J2{s}"]
        F1 = F2 * rb4 / rb2
        x2 = b / 2 + F2 / k2
        x1 = b / 2 + F1 / k1
        # lateral: the static mesh forces push the II-stage pinions and I-stage gears off their centres
        # along the lines of action (the pinion 1 and gear 6 loads cancel), p = -F2/k_b and -F1/k_b in eq. 5
        p2 = -F2 / p["k_b"] if lateral else 0.0
        p1 = -F1 / p["k_b"] if lateral else 0.0
        n46, n56 = next(normal_II), next(normal_II)
        p46 = p2 - (d6[0] * math.cos(n46) + d6[1] * math.sin(n46))
        p56 = p2 - (d6[0] * math.cos(n56) + d6[1] * math.sin(n56))
        phi4 = (x2 - p46) / rb4  # theta6 = 0
        phi5 = (x2 - p56) / rb4
        phi2 = phi4 + F2 * rb4 / p["k_s"]
        phi3 = phi5 + F2 * rb4 / p["k_s"]
        phi1 = (x1 - p1 + rb2 * 0.5 * (phi2 + phi3)) / rb1  # phi2 = phi3 unless gear 6 sits off centre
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
        if lateral:
            lat.body(f"b1{s}", p[f"m1{s}"], p["k_b"])
        for branch, (g2, g4) in (("1", ("2", "4")), ("2", ("3", "5"))):
            n2, n4 = f"g{g2}{s}", f"g{g4}{s}"
            blocks[n2] = {"type": "Inertia", "params": {"J": J2, "w_start": w2, "phi_start": (phi2, phi3)[branch == "2"]}}
            blocks[n4] = {"type": "Inertia", "params": {"J": p["J4"], "w_start": w4, "phi_start": (phi4, phi5)[branch == "2"]}}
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
            if lateral:
                # eq. 5-7: the mesh sees the pinion's angle advanced by the centres' projection; its force
                # acts on both bodies along the line of action (the psi of an external pair: centre line + 90 deg - alpha_t)
                cI = p["psi_I"] + (0.0 if branch == "1" else math.pi)
                cII = next(centre_II) + math.pi  # from pinion 4 to gear 6 (its psi is normals_II's)
                lat.body(f"b{g2}{s}", p[f"m2{s}"], p["k_b"], static=F1 / p["k_b"], psi=cI + math.pi / 2 - g["alpha_t"])
                lat.body(f"b{g4}{s}", p["m4"], p["k_b"], static=-F2 / p["k_b"], psi=cII + math.pi / 2 - g["alpha_t"])
                lat.mesh(mI, f"in{s}", rb1, f"b1{s}", f"b{g2}{s}", cI + math.pi / 2 - g["alpha_t"])
                lat.mesh(mII, n4, rb4, f"b{g4}{s}", "b6", cII + math.pi / 2 - g["alpha_t"])
                conns[:] = [c for c in conns if c not in (f"in{s}.phi -> {mI}.phi_a", f"in{s}.w -> {mI}.w_a",
                                                          f"{n4}.phi -> {mII}.phi_a", f"{n4}.w -> {mII}.w_a")]
            record += [f"{mI}.x", f"{mI}.F", f"{mII}.x", f"{mII}.F", f"{mII}.x_dot", f"{sh}.tau", f"{mI}.x_dot"]
            record += [f"{mI}.state", f"{mII}.state"]
            record += [f"{m}.{c}" for m in (mI, mII) for c in ("impacts", "short_contacts")]  # resolution
        record += [f"in{s}.tau"]
    return with_start(System("powersplit", blocks, conns, record=record, step=p["step"], stop=p["stop"],
                  output_interval=p["output_interval"], kind="powersplit",
                  info={"start": p["start"], "t_settle": p["t_settle"], "alpha_t": g["alpha_t"]}))


def metrics(results, system) -> dict:
    from systems.analysis.metrics import rms

    r = steady(results, system)
    rb6 = system.param("m46H", "rb_b")  # the output gear's base radius, in each of its meshes
    t = r.time
    phi = r["out.phi"]
    trend = np.polyval(np.polyfit(t, phi, 1), t) if len(t) > 2 else phi
    out = {
        "rms_output_acceleration_m_s2": rms(rb6 * (r["out.a"] - r["out.a"].mean())),
        "rms_output_displacement_m": rms(rb6 * (phi - trend)),
    }
    if "b6.x" in r:  # the lateral variant: the output gear's centre (seed 003 Fig. 5's output-shaft response)
        dx, dy = r["b6.x"] - r["b6.x"].mean(), r["b6.y"] - r["b6.y"].mean()
        ax, ay = r["b6.ax"] - r["b6.ax"].mean(), r["b6.ay"] - r["b6.ay"].mean()
        out["rms_output_lateral_displacement_m"] = float(np.sqrt(np.mean(dx**2 + dy**2)))
        out["rms_output_lateral_acceleration_m_s2"] = float(np.sqrt(np.mean(ax**2 + ay**2)))
    # steady state: the RMS over the window's two halves (|change| / mean; small once settled).  The
    # lateral ones apart: a slow lateral mode's decay shows in the displacement long after the
    # acceleration, which the mesh frequencies dominate, has settled (seed 003 Fig. 5)
    half = t >= 0.5 * (t[0] + t[-1]) if len(t) else t
    def about_mean(sigs, part):  # the RMS about the mean over part: of one signal, or radial (x and y)
        return float(np.sqrt(sum(rms(s[part] - s[part].mean()) ** 2 for s in sigs)))

    signals = [("acceleration", (rb6 * r["out.a"],)), ("displacement", (rb6 * (phi - trend),))]
    if "b6.x" in r:
        signals += [("lateral_acceleration", (r["b6.ax"], r["b6.ay"])), ("lateral_displacement", (r["b6.x"], r["b6.y"]))]
    for key, sigs in signals:
        a, b = about_mean(sigs, ~half), about_mean(sigs, half)
        out[f"rms_output_{key}_drift"] = float(abs(b - a) / (0.5 * (a + b))) if a + b > 0 else 0.0
    for name in r.names:
        if name.endswith(".x") and system.blocks[name[:-2]].type == "GearMesh":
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
