"""Gear mesh with backlash and time-varying stiffness (the GearMesh block): the composer.

The parts, one job each: geometry (components.mesh.geometry: radii, contact ratio, the back
flanks' phase), the stiffness law (stiffness), flank and gap kinematics (flanks), the contact
law (contact) and tooth friction (friction).  This module prepares their constants once,
grouped by the part that uses them, and composes them in evaluate(); the options have names
(stiffness "constant"/"rectangular"/"cai"/"fourier"/"table", contact "viscous"/"hunt_crossley"/
"johnson"/"elasto_backlash", damping "contact"/"always", clip "on"/"off", friction "off"/"constant"/
"dowson"), and the integer codes stay accepted.

Sign convention (docs/conventions.md): each gear's angle is positive in its
own direction of rotation when driven, so a rigid, error-free mesh has
rb_a phi_a = rb_b phi_b for external and internal pairs alike (the pair type
changes the geometry, not the torsional equations).  Flange a is the pinion.

    x     = rb_a phi_a - rb_b phi_b - e(phi_a)      dynamic transmission error
    e     = e0 + sum_{n=1..6} e_n sin(n z_a phi_a + phase_n)   static transmission error (phase_1 = e_phase)
    s     = frac(z_a phi_a / 2 pi + s0)               mesh position, stiffness k(s)
    drive flank  (x >  b/2):  p = x - b/2,  F = +F_n(k, p, p_dot)
    gap          (|x| <= b/2): F = 0
    back flank   (x < -b/2):  p = -x - b/2, F = -F_n(k, p, p_dot)
    F_n: the contact law (components.mesh.contact), clipped at F_n >= 0 unless clip = 'off';
    damping = 'always' instead: F = k f(x) + c x_dot everywhere, the gap included (Kahraman & Singh)
    wedging: when the backlash turns negative (the centre distance closes by more than
    b / (2 sin alpha), seed 002 Fig. 8) both flanks touch at once and F = F_drive - F_back.
    tau_a = -rb_a F,  tau_b = +rb_b F

b is the total backlash along the line of action (seed 004 eq. 4 uses b/2
either side of the centred position).  Seeds 000 and 001 measure the DTE on
the line of action with base radii, as here; seed 004 writes it with pitch
radii (r_p theta_p + r_c theta_c), i.e. along the pitch circle, so its
circumferential backlash enters here as b cos(alpha_t).

Back flank stiffness (k_back):
    0  k_b = k(s), the drive-flank stiffness, as seed 004 does;
    1  seed 002 in mesh-angle form: the back flanks of the pinion meet the back-side line of
       action at the mirror image of the drive-side pattern, so
           k_b(s) = k(s*),  s* = 2 s_P - s + theta_back z_a / (2 pi)
       with s_P the pitch point's place in the mesh period and theta_back = s_a'/r_a' the
       angle by which a pinion tooth's back flank trails its drive flank on the operating
       pitch circle (components.mesh.geometry.GearPair; thin_a thins the pinion's teeth).
       With the argument the actual pinion angle this is eq. (5)/(7) of seed 002 re-read for
       the angle the pinion has in back contact (tests/components/test_back_side.py).
"""
from __future__ import annotations

import functools
import math

from ..interfaces import FLANGE_BONDS, FLANGE_INPUTS, loss_output
from ..kernel import Kernel, keep_start, kernel
from ..ports import BlockSpec, inp, out, param, rule
from ..units import DEG
from . import contact as ct
from . import flanks as fl
from . import friction as fr
from . import stiffness as st
from .geometry import GearPair, base_radius, inv, transverse_contact_ratio

TWO_PI = 2.0 * math.pi


# -- preparation (Python, once per block) ----------------------------------------------------
def radii(p):
    rb_a = p["rb_a"] if p["rb_a"] > 0.0 else base_radius(p["m"], p["z_a"], p["alpha"])
    rb_b = p["rb_b"] if p["rb_b"] > 0.0 else base_radius(p["m"], p["z_b"], p["alpha"])
    return rb_a, rb_b


def stiffness_inputs(p):
    """(eps_alpha, eps, k) the stiffness law is built from: the involute contact ratio where
    eps_alpha = 0 (with the tip radii ra_a, ra_b where given, as the back flanks and the friction
    arms have them), and seed 004's Table 1 pair where cai_pair names one."""
    eps_alpha, eps, k = p["eps_alpha"], p["eps"], p["k"]
    if eps_alpha == 0.0:
        eps_alpha = transverse_contact_ratio(p["m"], p["z_a"], p["z_b"], p["alpha"], internal=bool(p["internal"]),
                                             ra_a=p["ra_a"] or None, ra_b=p["ra_b"] or None)
    if p["k_model"] == st.CAI and p["cai_pair"]:
        preset = st.seed004_pair(p["cai_pair"])
        eps, eps_alpha, k = preset["eps"], preset["eps_alpha"], preset["k_mean"]
    return eps_alpha, eps, k


def prepare_stiffness(p):
    eps_alpha, eps, k = stiffness_inputs(p)
    harmonics = tuple(p[f"k{t}{n}"] for n in range(1, st.N_HARMONICS + 1) for t in ("c", "s"))
    return st.prepare(p["k_model"], k, p["k_s"], p["k_d"], eps_alpha, eps, p["C_a"], p["k_p"], harmonics, p["k_table"])


def pair(p):
    """The involute pair of the back flanks and the friction arms (thinning moves the back flanks'
    phase only, not the path of contact the arms are measured on)."""
    return GearPair(p["m"], p["z_a"], p["z_b"], p["alpha"], ra_a=p["ra_a"] or None, ra_b=p["ra_b"] or None,
                    thin_a=p["thin_a"])


# -- named slots: P, S and y by name (numba reads module-level ints as constants) ------------------
# P, the prepared parameters: one part per sub-model
P_KIN, P_GAP, P_STIFFNESS, P_CONTACT, P_BACK, P_FRICTION, P_N_RESOLVE = range(7)
# P[P_CONTACT], the contact law's constants
C_LAW, C_DAMPING, C_GAMMA, C_CHI, C_V_FLOOR, C_ALWAYS, C_CLIP = range(7)
# S, the memory: the committed side, the approach speeds (drive, back), the friction and damping work,
# then what the last step left for the work integrals (a flag that it did, the flange angles, the
# friction torques, x, the damping force), then the steps in the current contact, the impacts and
# the short contacts so far
MEMORY = ("side", "v_drive", "v_back", "E_fric", "E_damp", "has_prev", "phi_a_prev", "phi_b_prev",
          "tau_fric_a_prev", "tau_fric_b_prev", "x_prev", "F_damp_prev", "n_in_contact", "impacts",
          "short_contacts")
(S_SIDE, S_V_DRIVE, S_V_BACK, S_E_FRIC, S_E_DAMP, S_HAS_PREV, S_PHI_A_PREV, S_PHI_B_PREV, S_TAU_FRIC_A_PREV,
 S_TAU_FRIC_B_PREV, S_X_PREV, S_F_DAMP_PREV, S_N_IN_CONTACT, S_IMPACTS, S_SHORT_CONTACTS) = range(15)
# y, the outputs (the SPEC's, in its order; the catalog checks that the two agree)
OUTPUTS = ("tau_a", "tau_b", "F", "x", "x_dot", "k_mesh", "side", "s", "v_minus", "b_eff", "E_fric", "state",
           "E_diss", "impacts", "short_contacts")
(Y_TAU_A, Y_TAU_B, Y_F, Y_X, Y_X_DOT, Y_K_MESH, Y_SIDE, Y_S, Y_V_MINUS, Y_B_EFF, Y_E_FRIC, Y_STATE, Y_E_DISS,
 Y_IMPACTS, Y_SHORT_CONTACTS) = range(15)


def prepare(p):
    """P = (kin, gap, stiffness, contact, back, friction, n_resolve), each part's constants (P_*)."""
    rb_a, rb_b = radii(p)
    internal = bool(p["internal"])
    K = prepare_stiffness(p)
    higher = tuple(p[f"{v}{n}"] for n in range(2, fl.N_STE + 1) for v in ("e", "e_phase"))
    kin = (p["z_a"], rb_a, rb_b, p["s0"], p["e0"], p["e1"], p["e_phase"], higher)
    rb_sum = rb_a + rb_b if not internal else rb_b - rb_a
    gap = (0.5 * p["b"], rb_sum, -1.0 if internal else 1.0, rb_sum / math.cos(p["alpha"]), inv(p["alpha"]))
    if p["c"] > 0.0:
        c = p["c"]
    elif p["zeta"] > 0.0:
        c = ct.mesh_damping(p["zeta"], K[1], ct.equivalent_mass(rb_a, p["J_a"], rb_b, p["J_b"]))
    else:
        c = 0.0
    law = p["contact"]
    chi = 0.0
    if law == ct.JOHNSON:
        chi = ct.lankarani_chi(p["ce"]) if p["ce_form"] == 0 else ct.chi_for_restitution(p["ce"])
    contact = (law, c, p["gamma"], chi, p["v_floor"], p["damping"] == ct.ALWAYS, bool(p["clip"]))
    mirror = bool(p["k_back"])
    back = (mirror or bool(p["mu_model"]), mirror, 0.0)
    friction = (p["mu_model"], p["mu0"], p["mu_max"], p["kappa"], 0.0, 0.0, 0.0, 0.0)
    if back[0]:  # the same pair serves the back flank and the friction (mu_model makes back[0] true)
        g = pair(p)
        s_P = (g.u_P - g.u_A) / g.pb  # the pitch point's place, s = 0 at a pair entering contact
        back = (True, mirror, 2.0 * s_P + g.theta_back * p["z_a"] / TWO_PI)
        if p["mu_model"]:
            friction = friction[:4] + (g.u_A, g.u_B, g.pb, g.a * math.sin(g.alpha_w))
    return (kin, gap, K, contact, back, friction, float(p["n_resolve"]))


def has_memory(P):
    return True  # every mesh has memory: the committed side, the contact counts, the work integrals


def initial(P):
    v_floor = P[P_CONTACT][C_V_FLOOR]
    # in MEMORY's order: no side yet, the approach speeds at their floor, nothing done
    return (0, v_floor, v_floor, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


start = keep_start  # nothing to take from the first inputs


# -- the step (kernels) ------------------------------------------------------------------------
@kernel
def evaluate(P, S, t, u):
    kin, gap, K, con, fric = P[P_KIN], P[P_GAP], P[P_STIFFNESS], P[P_CONTACT], P[P_FRICTION]
    use_back, mirror, back_offset = P[P_BACK]
    side_c, vd_c, vb_c, E_fric_c, E_damp_c, has_prev = (S[S_SIDE], S[S_V_DRIVE], S[S_V_BACK], S[S_E_FRIC],
                                                        S[S_E_DAMP], S[S_HAS_PREV])
    pa0, pb0, fa0, fb0, x0, Fd0 = (S[S_PHI_A_PREV], S[S_PHI_B_PREV], S[S_TAU_FRIC_A_PREV], S[S_TAU_FRIC_B_PREV],
                                   S[S_X_PREV], S[S_F_DAMP_PREV])
    phi_a, w_a, phi_b, w_b, da = u
    rb_a, rb_b = kin[1], kin[2]
    x, x_dot, s = fl.kinematics(kin, phi_a, w_a, phi_b, w_b)
    k = st.stiffness(K, s)
    half_b = fl.half_backlash(gap, da)
    p_d = x - half_b
    p_b = -x - half_b
    k_b = k
    sb = s
    if use_back and p_b > 0.0:  # where the back flanks' pairs are: read only while p_b > 0
        sb = fl.back_position(back_offset, s)
        if mirror:
            k_b = st.stiffness(K, sb)
    side = fl.side_of(p_d, p_b)
    law, c, gamma, chi, v_floor, always, clip = con
    vd, vb = ct.approach_speeds(side_c, vd_c, vb_c, p_d, p_b, x_dot, v_floor)
    v_minus = vd if (side == fl.DRIVE or side == fl.WEDGED) else vb
    johnson = law == ct.JOHNSON
    g_d = chi / vd if johnson else gamma
    g_b = chi / vb if johnson else gamma
    if always:
        F_d, F_bk, F = ct.lumped_forces(k, p_d, k_b, p_b, c * x_dot)
    else:
        F_d = ct.contact_force(law, k, p_d, x_dot, c, g_d, clip) if p_d > 0.0 else 0.0
        F_bk = ct.contact_force(law, k_b, p_b, -x_dot, c, g_b, clip) if p_b > 0.0 else 0.0
        F = F_d - F_bk
    elastic = (k * p_d if p_d > 0.0 else 0.0) - (k_b * p_b if p_b > 0.0 else 0.0)
    if side == fl.BACK:
        k = k_b
    tau_a, tau_b = -rb_a * F, rb_b * F
    fa = fb = 0.0
    mu_model = fric[0]
    if mu_model:
        _, mu0, mu_max, kappa, u_A, u_B, pb_, L = fric  # prepare()'s friction part, in its order
        # each flank's normal force on its own pairs (torques gives 0 for a flank not pushing, F_n <= 0)
        ta, tb, _ = fr.torques(mu_model, F_d, s, w_a, w_b, u_A, u_B, pb_, L, mu0, mu_max, kappa)
        fa += ta
        fb += tb
        ta, tb, _ = fr.torques(mu_model, F_bk, sb, w_a, w_b, u_A, u_B, pb_, L, mu0, mu_max, kappa)
        fa += ta
        fb += tb
        tau_a += fa
        tau_b += fb
    # work of what was held over the last step, along the motion that step made
    E_fric = E_fric_c
    E_damp = E_damp_c
    if has_prev:
        E_fric -= fa0 * (phi_a - pa0) + fb0 * (phi_b - pb0)
        E_damp += Fd0 * (x - x0)
    # the pairs of the stiffness model's zones: on the back flank at s* only where k_back mirrors them
    # (sb is also the friction's place, which k_back = 0 does not make the stiffness's)
    state = fl.meshing_state(side, st.pairs_in_contact(K, sb if (side == fl.BACK and mirror) else s))
    # in OUTPUTS' order: tau_a, tau_b, F, x, x_dot, k_mesh, side, s, v_minus, b_eff, E_fric, state,
    # E_diss, impacts, short_contacts
    y = (tau_a, tau_b, F, x, x_dot, k, side, s, v_minus, 2.0 * half_b, E_fric, state, E_fric + E_damp,
         int(S[S_IMPACTS]), int(S[S_SHORT_CONTACTS]))
    return y, (side, vd, vb, fa, fb, F - elastic, E_damp)


@kernel
def update(P, S, t, h, u, y, z):
    side, vd, vb, fa, fb, F_damp, E_damp = z
    n_in, impacts, short = fl.count_contacts(S[S_SIDE], side, S[S_N_IN_CONTACT], S[S_IMPACTS], S[S_SHORT_CONTACTS],
                                             P[P_N_RESOLVE])
    phi_a, phi_b = u[0], u[2]
    # in MEMORY's order
    return (side, vd, vb, y[Y_E_FRIC], E_damp, 1.0, phi_a, phi_b, fa, fb, y[Y_X], F_damp, n_in, impacts, short)


# -- switching functions (the event-located reference, components.kernel) ---------------------
# One function per surface where the right-hand side jumps or kinks; (name, direction): which sign
# changes are events, +1 upward only, -1 downward only, 0 both.  A flank's contact starts where its
# penetration turns positive (wedging: both at once); the clip F >= 0 starts where clip_margin turns
# negative inside a contact; the stiffness steps (or kinks) where the mesh position passes one of
# stiffness.breakpoints, a family s_i + j/n_i written as sin(pi n_i (v - s_i)), v unwrapped.  The
# clip and the stiffness count only on a flank the committed side says is in contact: the memory
# is fixed over a solver step, so each function stays continuous within it.
SWITCHES = (("drive_contact", 0), ("back_contact", 0), ("drive_clip", 0), ("back_clip", 0),
            ("drive_stiffness_1", 0), ("drive_stiffness_2", 0), ("back_stiffness_1", 0), ("back_stiffness_2", 0))


@kernel
def _breakpoint(n, s_i, v, active):
    return math.sin(math.pi * n * (v - s_i)) if (active and n > 0) else 1.0


@kernel
def switches(P, S, t, u):
    kin, gap, K, con = P[P_KIN], P[P_GAP], P[P_STIFFNESS], P[P_CONTACT]
    _, mirror, back_offset = P[P_BACK]
    side_c, vd_c, vb_c = S[S_SIDE], S[S_V_DRIVE], S[S_V_BACK]
    phi_a, w_a, phi_b, w_b, da = u
    x, x_dot, s = fl.kinematics(kin, phi_a, w_a, phi_b, w_b)
    half_b = fl.half_backlash(gap, da)
    p_d = x - half_b
    p_b = -x - half_b
    on_d = side_c == fl.DRIVE or side_c == fl.WEDGED
    on_b = side_c == fl.BACK or side_c == fl.WEDGED
    law, c, gamma, chi, _v_floor, always, clip = con
    clipped = clip and not always
    johnson = law == ct.JOHNSON
    k = st.stiffness(K, s)
    k_b = k
    if mirror:
        k_b = st.stiffness(K, fl.back_position(back_offset, s))
    clip_d = ct.clip_margin(law, k, p_d, x_dot, c, chi / vd_c if johnson else gamma) if (on_d and clipped) else 1.0
    clip_b = ct.clip_margin(law, k_b, p_b, -x_dot, c, chi / vb_c if johnson else gamma) if (on_b and clipped) else 1.0
    (n1, s1), (n2, s2) = st.breakpoints(K)
    v = fl.mesh_coordinate(kin[0], kin[3], phi_a)
    vb = v
    if mirror:
        vb = back_offset - v  # the back flank's mesh position before wrapping (flanks.back_position)
    return (p_d, p_b, clip_d, clip_b, _breakpoint(n1, s1, v, on_d), _breakpoint(n2, s2, v, on_d),
            _breakpoint(n1, s1, vb, on_b), _breakpoint(n2, s2, vb, on_b))


def explain(P, S, t, u):
    """Why an evaluation is not finite, where the inputs say so."""
    gap, da = P[P_GAP], u[4]
    _, rb_sum, _, a_ref, _ = gap  # prepare()'s gap part: the base-radius sum and the reference centre distance
    if not math.isfinite(fl.half_backlash(gap, da)):
        return (f"input da = {da!r} m is out of range; allowed: ({rb_sum - a_ref!r}, +inf) m "
                f"(the centre distance must exceed the base-radius sum {rb_sum!r} m)")
    return None


# -- cross-checks: rules between parameters, run by the host's validation and by the FMU -------
def _stiffness_rules(p):
    model = p["k_model"]
    if model == st.RECTANGULAR:
        eps_alpha = stiffness_inputs(p)[0]
        if not (1.0 <= eps_alpha < 2.0):
            return ("eps_alpha",), (f"[1, 2) for the single/double-tooth wave (k_model = rectangular; "
                                    f"eps_alpha in use {eps_alpha!r})")
    elif model == st.CAI:
        eps_alpha, eps, _ = stiffness_inputs(p)
        if not (1.0 < eps < 3.0):
            return ("eps",), f"(1, 3), the range of Cai's formula, seed 004 eq. (5) (eps in use {eps!r})"
        if not (1.0 <= eps_alpha <= eps):
            return ("eps_alpha", "eps"), f"[1, eps] with eps = {eps!r} (eps_alpha in use {eps_alpha!r})"
        if p["C_a"] > 0.0:
            return ("C_a",), "(-inf, 0]: Cai's single-pair stiffness peaks at mid-contact"
    elif model == st.TABLE:
        try:
            values = st.parse_table(p["k_table"])
        except ValueError:
            return ("k_table",), "numbers separated by commas or spaces"
        usable = len(values) >= 2
        for v in values:  # a plain loop: the native build translates this rule (docs/native.md)
            usable = usable and math.isfinite(v) and v > 0.0
        if not usable:
            return ("k_table",), "at least two finite stiffness values > 0 N/m"
    elif model == st.FOURIER:
        low = st.lowest(prepare_stiffness(p))
        if low <= 0.0:
            return (("kc1", "ks1", "kc2", "ks2", "kc3", "ks3", "kc4", "ks4"),
                    f"harmonics that keep k(s) > 0 N/m over the mesh period (lowest now {low!r} N/m)")
    return None


def _tip_rules(p):
    if not (p["k_back"] or p["mu_model"] or p["eps_alpha"] == 0.0):
        return None
    for g, rb in zip("ab", radii(p)):  # the base radii in use: rb_a, rb_b when given
        ra = p[f"ra_{g}"]
        if ra and ra <= rb:
            return (f"ra_{g}",), f"above the base radius {rb!r} m (or 0: r + m)"
    return None


CROSS_CHECKS = (
    rule(("z_b", "z_a", "internal"), lambda p: not p["internal"] or p["z_b"] > p["z_a"],
         "z_b > z_a for an internal pair (gear b is the ring)"),
    rule(("J_a", "zeta", "c"), lambda p: p["c"] > 0.0 or p["zeta"] == 0.0 or p["J_a"] > 0.0,
         "(0, inf) kg.m2 when the damping ratio zeta > 0 sets the mesh damping"),
    rule(("J_b", "zeta", "c"), lambda p: p["c"] > 0.0 or p["zeta"] == 0.0 or p["J_b"] > 0.0,
         "(0, inf) kg.m2 when the damping ratio zeta > 0 sets the mesh damping"),
    rule(("mu_model", "internal"), lambda p: not (p["mu_model"] and p["internal"]),
         "0 for an internal pair (the friction arms follow an external path of contact)"),
    rule(("k_back", "internal"), lambda p: not (p["k_back"] and p["internal"]),
         "0 for an internal pair (seed 002's mirror is external)"),
    rule(("damping", "contact"), lambda p: p["damping"] == ct.CONTACT or p["contact"] == ct.VISCOUS,
         "'contact' (0) unless contact = 'viscous': the lumped damper c x_dot of 'always' replaces the "
         "viscous law's own damping, the other laws have theirs"),
    rule(("clip", "damping"), lambda p: p["damping"] == ct.CONTACT or not p["clip"],
         "'off' (0) when damping = 'always': F = k f(x) + c x_dot acts in the gap too, where no flank "
         "pushes, so there is nothing to clip"),
    # chi_for_restitution inverts the restitution only down to CE_MIN (below, its RK4 goes unstable)
    rule(("ce", "ce_form", "contact"),
         lambda p: p["contact"] != ct.JOHNSON or p["ce_form"] == ct.CE_FORMS["lankarani"] or p["ce"] >= ct.CE_MIN,
         f"[{ct.CE_MIN}, 1] when ce_form = 'exact' inverts the restitution of the Johnson law "
         f"(ce_form 'lankarani' takes any ce in (0, 1])"),
    # the tips before the stiffness: its contact ratio takes sqrt(ra^2 - rb^2), which a tip inside
    # the base circle turned into "math domain error" instead of this rule's message
    _tip_rules,
    _stiffness_rules,
)


# -- the linear model's mesh (systems.analysis.linear) -----------------------------------------------
N_MEAN = 4096  # samples of a mesh period for the mean stiffness


def _mean_stiffness(K):
    return sum(st.stiffness(K, (j + 0.5) / N_MEAN) for j in range(N_MEAN)) / N_MEAN


@functools.lru_cache(maxsize=256)
def _mean_stiffness_of(K):
    # the operating point of every run started there (systems.topologies.with_start) and every point
    # of a study takes this mean; sampling a period is most of their set-up time
    return _mean_stiffness(K)


def linear_mean(name, p):
    """GearMesh parameters for the linear model: constant mean stiffness, the damping it had,
    mean STE only, no friction.  p: the block's checked parameters."""
    K = prepare_stiffness(p)
    try:
        k_mean = _mean_stiffness_of(K)
    except TypeError:  # a prepared stiffness that holds a list (a table) is not hashable
        k_mean = _mean_stiffness(K)
    c = prepare(p)[P_CONTACT][C_DAMPING]
    q = dict(p)
    q.update(k_model=st.CONSTANT, k=k_mean, c=c, zeta=0.0, mu_model=0, k_back=0, e1=0.0)
    for n in range(2, 7):
        q[f"e{n}"] = 0.0
    note = f"{name}: mean mesh stiffness {k_mean:.6g} N/m, damping c = {c:.6g} N.s/m, STE harmonics and friction off"
    return q, note


SPEC = BlockSpec(
    name="GearMesh",
    description="Gear mesh with backlash, mesh-angle dependent stiffness and contact damping",
    variables=[
        param("z_a", "1", "Teeth of gear a (pinion, flange a)", 20, min=1, type="Integer"),
        param("z_b", "1", "Teeth of gear b (flange b; the ring for an internal pair)", 40, min=1, type="Integer"),
        param("m", "m", "Transverse module", 3e-3, min=0.0, exclusive_min=True),
        param("alpha", "rad", "Transverse pressure angle", 20.0 * DEG, min=0.0, max=math.pi / 2, exclusive_min=True,
              exclusive_max=True),
        param("rb_a", "m", "Base radius of gear a; 0: m z_a cos(alpha)/2", 0.0, min=0.0),
        param("rb_b", "m", "Base radius of gear b; 0: m z_b cos(alpha)/2", 0.0, min=0.0),
        param("internal", "1", "'external' (0) or 'internal' (1) pair (gear b is the ring)", 0,
              options={"external": 0, "internal": 1}),
        param("b", "m", "Total backlash along the line of action", 1e-4, min=0.0),
        param("k_model", "1", "Stiffness model: 0 constant, 1 single/double-tooth wave, 2 Cai helical (seed 004 eq. 5-7), "
              "3 Fourier series in the mesh angle, 4 table over one mesh period", 0, options=st.MODELS),
        param("k", "N/m", "Constant stiffness (model 0); mean stiffness that calibrates k_p (model 2); mean (model 3)", 2e8,
              min=0.0, exclusive_min=True),
        param("k_s", "N/m", "Single-tooth zone stiffness (model 1)", 1.5e8, min=0.0, exclusive_min=True),
        *[param(f"k{t}{n}", "N/m", f"Fourier {'cosine' if t == 'c' else 'sine'} amplitude of harmonic {n} (model 3)", 0.0)
          for n in range(1, 5) for t in ("c", "s")],
        param("k_table", "", "Stiffness at N equally spaced mesh positions over one period, 'k0, k1, ...' N/m (model 4)",
              "", type="String"),
        param("k_d", "N/m", "Double-tooth zone stiffness (model 1)", 2.5e8, min=0.0, exclusive_min=True),
        param("eps_alpha", "1", "Transverse contact ratio; 0: from the involute geometry", 0.0, min=0.0),
        param("eps", "1", "Total contact ratio eps_alpha + eps_beta (model 2)", 2.75, min=0.0),
        param("C_a", "1", "Shape coefficient of Cai's single-pair stiffness (model 2, <= 0)", -20.0),
        param("k_p", "N/m", "Peak single-pair stiffness (model 2); 0: calibrated to the mean k", 0.0, min=0.0),
        param("cai_pair", "1", "Seed 004 Table 1 pair 1..5 sets eps, eps_alpha and k (model 2); 0: none", 0,
              min=0, max=5, type="Integer"),
        param("s0", "1", "Mesh position at phi_a = 0, in mesh periods (0: a pair enters contact)", 0.0, min=0.0,
              max=1.0, exclusive_max=True),
        param("contact", "1", "Contact law: 0 viscous, 1 Hunt-Crossley (seed 004 eq. 4), 2 Johnson/Lankarani-Nikravesh "
              "with restitution ce (seed 001 eq. 1, 6), 3 viscous with the damping force limited by the elastic "
              "one (Modelica's ElastoBacklash; 0 is its ElastoBacklash2)", 0, options=ct.LAWS),
        param("damping", "1", "Where the viscous damping c acts: 'contact' (0) in contact only, per flank "
              "(seed 001 eq. 6); 'always' (1) on the line of action also in the gap, F = k f(x) + c x_dot "
              "(Kahraman & Singh 1990; needs contact 'viscous' and clip 'off')", 0, options=ct.PLACES),
        param("clip", "1", "Contact force clipped at F >= 0 ('on', 1: a contact never pulls) or not ('off', 0: "
              "the linear law of seed 001 eq. 6 pulls at the end of a damped contact)", 1, options=ct.CLIPS),
        param("ce", "1", "Restitution coefficient of the Johnson law (seed 001: 0.8)", 0.8, min=0.0, max=1.0,
              exclusive_min=True),
        param("ce_form", "1", "0: chi = 3(1 - ce^2)/4 (Lankarani-Nikravesh, seed 001); 1: chi that delivers ce exactly",
              1, options=ct.CE_FORMS),
        param("n_resolve", "1", "Steps a contact must last to count as resolved (a shorter one is a short contact; "
              "10 keeps a drop test's restitution within 0.5 %)", 10, min=1, type="Integer"),
        param("v_floor", "m/s", "Smallest approach speed the Johnson law divides by (grazing contacts)", 1e-3,
              min=0.0, exclusive_min=True),
        param("c", "N.s/m", "Viscous mesh damping (contact 0 and 3, damping 'always'); 0: from zeta", 0.0, min=0.0),
        param("zeta", "1", "Mesh damping ratio, c = 2 zeta sqrt(k_mean m_e) (needs J_a, J_b)", 0.0, min=0.0),
        param("J_a", "kg.m2", "Inertia of gear a, for the damping ratio", 0.0, min=0.0),
        param("J_b", "kg.m2", "Inertia of gear b, for the damping ratio", 0.0, min=0.0),
        param("gamma", "s/m", "Hunt-Crossley coefficient; restitution e = 1 - gamma v", 0.0, min=0.0),
        param("e0", "m", "Static transmission error, mean", 0.0),
        param("e1", "m", "Static transmission error, amplitude at the mesh frequency", 0.0),
        param("e_phase", "rad", "Static transmission error, phase of harmonic 1", 0.0),
        *[v for n in range(2, fl.N_STE + 1) for v in (
            param(f"e{n}", "m", f"Static transmission error, amplitude of harmonic {n} of the mesh order, "
                  f"e{n} sin({n} z_a phi_a + e_phase{n})", 0.0),
            param(f"e_phase{n}", "rad", f"Static transmission error, phase of harmonic {n}", 0.0))],
        param("k_back", "1", "Back-flank stiffness: 0 same k(s) as the drive flank (seed 004), 1 mirrored phase "
              "from involute geometry (seed 002 eq. 5-9)", 0, options={"same": 0, "mirror": 1}),
        param("ra_a", "m", "Tip radius of gear a (contact ratio where eps_alpha = 0, k_back = 1 and friction "
              "geometry); 0: r + m", 0.0, min=0.0),
        param("ra_b", "m", "Tip radius of gear b (contact ratio where eps_alpha = 0, k_back = 1 and friction "
              "geometry); 0: r + m (internal: r - m)", 0.0, min=0.0),
        param("thin_a", "m", "Thinning of gear a's circular tooth thickness (sets the back flanks' phase)", 0.0,
              min=0.0),
        param("mu_model", "1", "Tooth friction: 0 off, 1 constant mu0 changing sign at the pitch point, 2 Dowson-type "
              "slide/roll law clipped at mu_max (seed 000 5.2)", 0, options=fr.LAWS),
        param("mu0", "1", "Friction coefficient of law 1", 0.05, min=0.0),
        param("mu_max", "1", "Clip of law 2 (seed 000: 0.08)", 0.08, min=0.0),
        param("kappa", "1", "Slope of law 2, mu = kappa v_slide / v_roll", 0.3, min=0.0),
        *FLANGE_INPUTS,
        inp("da", "m", "Deviation of the centre distance from nominal (dynamic backlash, seed 003 eq. 2-3)"),
        out("tau_a", "N.m", "Torque applied to gear a, -rb_a F"),
        out("tau_b", "N.m", "Torque applied to gear b, +rb_b F"),
        out("F", "N", "Mesh force along the line of action (>0 drive flank, <0 back flank)"),
        out("x", "m", "Dynamic transmission error rb_a phi_a - rb_b phi_b - e"),
        out("x_dot", "m/s", "Rate of the dynamic transmission error"),
        out("k_mesh", "N/m", "Current mesh stiffness"),
        out("side", "1", "Contact side: +1 drive flank, 0 separated, -1 back flank, 2 both (tooth wedging)",
            type="Integer", event=True),
        out("s", "1", "Mesh position in the mesh period, [0, 1)"),
        out("v_minus", "m/s", "Approach speed of the current contact (Johnson law)"),
        out("b_eff", "m", "Backlash on the line of action at the current centre distance"),
        out("E_fric", "J", "Work done against tooth friction since the start (part of E_diss)"),
        out("state", "1", "Meshing state (seed 001): +2/+1 double/single tooth on the drive flank, -2/-1 on the "
            "back flank (+-3 for Cai's third pair), 0 separated, 9 wedged (pairs from the stiffness model's zones)",
            type="Integer"),
        loss_output("tooth friction plus contact damping: the work of the damping part F - k p of the mesh "
                    "force and of the friction torques, each held over a step, along the motion"),
        out("impacts", "1", "Contacts begun since the start (the side left 0), counted at the committed steps",
            type="Integer", depends=()),
        out("short_contacts", "1", "Contacts that ended after fewer than n_resolve steps: rebounds the step "
            "does not resolve", type="Integer", depends=()),
    ],
    kernel=Kernel(prepare=prepare, evaluate=evaluate, initial=initial, start=start, update=update,
                  has_memory=has_memory, SWITCHES=SWITCHES, switches=switches, explain=explain,
                  outputs=OUTPUTS, memory=MEMORY),
    bonds=FLANGE_BONDS,
    cross_checks=CROSS_CHECKS,
    mean=linear_mean,
)
