"""Gear mesh with backlash and time-varying stiffness (the GearMesh block).

Sign convention (docs/conventions.md): each gear's angle is positive in its
own direction of rotation when driven, so a rigid, error-free mesh has
rb_a phi_a = rb_b phi_b for external and internal pairs alike (the pair type
changes the geometry, not the torsional equations).  Flange a is the pinion.

    x     = rb_a phi_a - rb_b phi_b - e(phi_a)      dynamic transmission error
    e     = e0 + e1 sin(z_a phi_a + e_phase)          static transmission error
    s     = frac(z_a phi_a / 2 pi + s0)               mesh position, stiffness k(s)
    drive flank  (x >  b/2):  p = x - b/2,  F = +F_n(k, p, p_dot)
    gap          (|x| <= b/2): F = 0
    back flank   (x < -b/2):  p = -x - b/2, F = -F_n(k, p, p_dot)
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
       the angle the pinion has in back contact (tests/test_back_side.py).
"""
from __future__ import annotations

import math

from ..ports import BlockSpec, ParameterError, inp, out, param
from ..spring_damper import FLANGE_INPUTS
from ..units import DEG
from . import contact as ct
from . import friction as fr
from .geometry import GearPair, base_radius, inv, transverse_contact_ratio
from .stiffness import CAI, MeshStiffness, seed004_pair

TWO_PI = 2.0 * math.pi


class GearMesh:
    def __init__(self, z_a, z_b, m, alpha, rb_a, rb_b, internal, b, k_model, k, k_s, k_d,
                 eps_alpha, eps, C_a, k_p, cai_pair, s0, contact, c, zeta, J_a, J_b, gamma,
                 e0, e1, e_phase, k_back, ra_a, ra_b, thin_a, ce, ce_form, v_floor,
                 mu_model, mu0, mu_max, kappa, kc1, ks1, kc2, ks2, kc3, ks3, kc4, ks4, k_table):
        name = "GearMesh"
        if internal and z_b <= z_a:
            raise ParameterError(name, "z_b", z_b, f"> z_a = {z_a} for an internal pair (b is the ring)")
        self.z_a = z_a
        self.rb_a = rb_a if rb_a > 0.0 else base_radius(m, z_a, alpha)
        self.rb_b = rb_b if rb_b > 0.0 else base_radius(m, z_b, alpha)
        if eps_alpha == 0.0:
            eps_alpha = transverse_contact_ratio(m, z_a, z_b, alpha, internal=bool(internal))
        if k_model == CAI and cai_pair:
            preset = seed004_pair(cai_pair)
            eps, eps_alpha, k = preset["eps"], preset["eps_alpha"], preset["k_mean"]
        self.stiffness = MeshStiffness(k_model, k, k_s, k_d, eps_alpha, eps, C_a, k_p, block=name,
                                       harmonics=((kc1, ks1), (kc2, ks2), (kc3, ks3), (kc4, ks4)), table=k_table)
        self.half_b = 0.5 * b
        self.s0 = s0
        self.contact = contact
        self.gamma = gamma
        if c > 0.0:
            self.c = c
        elif zeta > 0.0:
            if J_a <= 0.0 or J_b <= 0.0:
                bad = "J_a" if J_a <= 0.0 else "J_b"
                raise ParameterError(name, bad, J_a if bad == "J_a" else J_b,
                                     "(0, inf) kg.m2 when the damping ratio zeta > 0 sets the mesh damping")
            self.c = ct.mesh_damping(zeta, self.stiffness.k_mean,
                                     ct.equivalent_mass(self.rb_a, J_a, self.rb_b, J_b))
        else:
            self.c = 0.0
        self.e0, self.e1, self.e_phase = e0, e1, e_phase
        # dynamic backlash (seed 003 eq. 2-3): the base-circle sum and the nominal pressure angle
        self.rb_sum = self.rb_a + self.rb_b if not internal else self.rb_b - self.rb_a
        self.b_sign = -1.0 if internal else 1.0  # a wider centre distance closes a ring's gap
        self.alpha = alpha
        self.a_nominal = self.rb_sum / math.cos(alpha)
        self.inv_alpha = inv(alpha)
        # Johnson / Lankarani-Nikravesh: the approach speed of the current contact is memory
        self.has_memory = contact == ct.JOHNSON
        self.chi = ct.lankarani_chi(ce) if ce_form == 0 else ct.chi_for_restitution(ce)
        self.v_floor = v_floor
        self.side_c, self.v_minus_c = 0, (v_floor, v_floor)  # committed side, approach speeds (drive, back)
        self._trial = (0, (v_floor, v_floor))
        self._last_u, self._last_t, self._last_y = None, None, None
        self.mu_model, self.mu0, self.mu_max, self.kappa = mu_model, mu0, mu_max, kappa
        self.E_fric = 0.0
        self._fric = (0.0, 0.0)  # friction torques of the last evaluation
        self._prev = None  # (phi_a, phi_b, T_fa, T_fb) committed at the last step
        if mu_model:
            if internal:
                raise ParameterError(name, "mu_model", mu_model, "0 for an internal pair (friction arms are external)")
            self.has_memory = True
            gp = GearPair(m, z_a, z_b, alpha, ra_a=ra_a or None, ra_b=ra_b or None)
            self.fr_geom = (gp.u_A, gp.u_B, gp.pb, gp.a * math.sin(gp.alpha_w))
        self.back_mirror = bool(k_back)
        if self.back_mirror and internal:
            raise ParameterError(name, "k_back", k_back, "0 for an internal pair (seed 002's mirror is external)")
        self.back_geometry = self.back_mirror or bool(mu_model)  # back-flank contact positions needed
        if self.back_geometry:
            g = GearPair(m, z_a, z_b, alpha, ra_a=ra_a or None, ra_b=ra_b or None, thin_a=thin_a)
            # the drive-side count with s = 0 at a pair entering contact: the pitch point sits at s_P
            self.s_P = (g.u_P - g.u_A) / g.pb
            self.back_offset = 2.0 * self.s_P + g.theta_back * z_a / TWO_PI

    def mesh_position(self, phi_a):
        v = self.z_a * phi_a / TWO_PI + self.s0
        return v - math.floor(v)

    def backlash(self, da):
        """Seed 003 eq. (2)-(3) on the line of action: b(da) = b + 2 (rb_a + rb_b) (inv alpha' - inv alpha),
        cos alpha' = (rb_a + rb_b) / (a + da); an increase da of the centre distance opens the gap of an
        external pair (first order 2 da sin alpha) and closes that of an internal one (rb_b - rb_a,
        opposite sign)."""
        if da == 0.0:
            return 2.0 * self.half_b
        c = self.rb_sum / (self.a_nominal + da)
        if not (0.0 < c < 1.0):
            lo = self.rb_sum - self.a_nominal
            raise FloatingPointError(f"GearMesh: input da = {da!r} m is out of range; allowed: ({lo!r}, +inf) m "
                                     f"(the centre distance must exceed the base-radius sum {self.rb_sum!r} m)")
        return 2.0 * self.half_b + self.b_sign * 2.0 * self.rb_sum * (inv(math.acos(c)) - self.inv_alpha)

    def outputs(self, t, u):
        # doStep commits at the inputs the outputs were just evaluated at: reuse that evaluation
        if u == self._last_u and t == self._last_t:
            return self._last_y
        self._last_u, self._last_t = u, t
        self._last_y = y = self._evaluate(t, u)
        return y

    def _evaluate(self, t, u):
        phi_a, w_a, phi_b, w_b, da = u
        arg = self.z_a * phi_a + self.e_phase
        e = self.e0 + self.e1 * math.sin(arg)
        e_dot = self.e1 * math.cos(arg) * self.z_a * w_a
        x = self.rb_a * phi_a - self.rb_b * phi_b - e
        x_dot = self.rb_a * w_a - self.rb_b * w_b - e_dot
        s = self.mesh_position(phi_a)
        k = self.stiffness(s)
        half_b = self.half_b if da == 0.0 else 0.5 * self.backlash(da)
        p_d = x - half_b  # penetration on the drive flank
        p_b = -x - half_b  # on the back flank; both > 0 only when the backlash is negative (wedging)
        k_b = k
        if p_b > 0.0 and self.back_geometry:
            sb = self.back_offset - s
            sb -= math.floor(sb)
            if self.back_mirror:
                k_b = self.stiffness(sb)
        else:
            sb = s
        if p_d > 0.0:
            side = 2 if p_b > 0.0 else 1
        else:
            side = -1 if p_b > 0.0 else 0
        # Johnson: each flank remembers how fast its contact closed, from the step it began
        vd, vb = self.v_minus_c
        was_d, was_b = self.side_c in (1, 2), self.side_c in (-1, 2)
        if p_d > 0.0 and not was_d:
            vd = x_dot if x_dot > self.v_floor else self.v_floor
        if p_b > 0.0 and not was_b:
            vb = -x_dot if -x_dot > self.v_floor else self.v_floor
        self._trial = (side, (vd, vb))
        v_minus = vd if side in (1, 2) else vb
        johnson = self.contact == ct.JOHNSON
        g_d = self.chi / vd if johnson else self.gamma
        g_b = self.chi / vb if johnson else self.gamma
        F_d = ct.contact_force(self.contact, k, p_d, x_dot, self.c, g_d) if p_d > 0.0 else 0.0
        F_bk = ct.contact_force(self.contact, k_b, p_b, -x_dot, self.c, g_b) if p_b > 0.0 else 0.0
        F = F_d - F_bk
        if side == -1:
            k = k_b
        tau_a, tau_b = -self.rb_a * F, self.rb_b * F
        fa = fb = 0.0
        if self.mu_model:
            u_A, u_B, pb_, L = self.fr_geom
            for Fn, s_f in ((F_d, s), (F_bk, sb)):
                if Fn > 0.0:
                    ta, tb, _ = fr.torques(self.mu_model, Fn, s_f, w_a, w_b, u_A, u_B, pb_, L, self.mu0,
                                           self.mu_max, self.kappa)
                    fa += ta
                    fb += tb
            tau_a += fa
            tau_b += fb
        self._fric = (fa, fb)
        E_fric = self.E_fric
        if self._prev is not None:  # work of the torques held over the last step, in the inertias' motion
            pa, pbb, fa0, fb0 = self._prev
            E_fric -= fa0 * (phi_a - pa) + fb0 * (phi_b - pbb)
        if side == 0:
            state = 0
        elif side == 2:
            state = 9  # wedged: both flanks in contact (not one of seed 001's five states; +-3 is Cai's third pair)
        else:  # seed 001's five meshing states: +-1 single tooth, +-2 double tooth, 0 separated
            state = side * self.stiffness.pairs_in_contact(s if side == 1 else sb)
        return (tau_a, tau_b, F, x, x_dot, k, side, s, v_minus, 2.0 * half_b, E_fric, state)

    def step(self, t, h, u):
        if self.has_memory:
            y = self.outputs(t, u)
            self.side_c, self.v_minus_c = self._trial
            self.E_fric = y[10]
            self._prev = (u[0], u[2], *self._fric)
            self._last_u = None  # the committed memory moved: earlier evaluations are stale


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
        param("internal", "1", "0 external pair, 1 internal pair (gear b is the ring)", 0, min=0, max=1, type="Integer"),
        param("b", "m", "Total backlash along the line of action", 1e-4, min=0.0),
        param("k_model", "1", "Stiffness model: 0 constant, 1 single/double-tooth wave, 2 Cai helical (seed 004 eq. 5-7), "
              "3 Fourier series in the mesh angle, 4 table over one mesh period", 0, min=0, max=4, type="Integer"),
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
              "with restitution ce (seed 001 eq. 1, 6)", 0, min=0, max=2, type="Integer"),
        param("ce", "1", "Restitution coefficient of the Johnson law (seed 001: 0.8)", 0.8, min=0.0, max=1.0,
              exclusive_min=True),
        param("ce_form", "1", "0: chi = 3(1 - ce^2)/4 (Lankarani-Nikravesh, seed 001); 1: chi that delivers ce exactly",
              1, min=0, max=1, type="Integer"),
        param("v_floor", "m/s", "Smallest approach speed the Johnson law divides by (grazing contacts)", 1e-3,
              min=0.0, exclusive_min=True),
        param("c", "N.s/m", "Viscous mesh damping; 0: from zeta", 0.0, min=0.0),
        param("zeta", "1", "Mesh damping ratio, c = 2 zeta sqrt(k_mean m_e) (needs J_a, J_b)", 0.0, min=0.0),
        param("J_a", "kg.m2", "Inertia of gear a, for the damping ratio", 0.0, min=0.0),
        param("J_b", "kg.m2", "Inertia of gear b, for the damping ratio", 0.0, min=0.0),
        param("gamma", "s/m", "Hunt-Crossley coefficient; restitution e = 1 - gamma v", 0.0, min=0.0),
        param("e0", "m", "Static transmission error, mean", 0.0),
        param("e1", "m", "Static transmission error, amplitude at the mesh frequency", 0.0),
        param("e_phase", "rad", "Static transmission error, phase", 0.0),
        param("k_back", "1", "Back-flank stiffness: 0 same k(s) as the drive flank (seed 004), 1 mirrored phase "
              "from involute geometry (seed 002 eq. 5-9)", 0, min=0, max=1, type="Integer"),
        param("ra_a", "m", "Tip radius of gear a (k_back = 1 and friction geometry); 0: r + m", 0.0, min=0.0),
        param("ra_b", "m", "Tip radius of gear b (k_back = 1 and friction geometry); 0: r + m", 0.0, min=0.0),
        param("thin_a", "m", "Thinning of gear a's circular tooth thickness (sets the back flanks' phase)", 0.0,
              min=0.0),
        param("mu_model", "1", "Tooth friction: 0 off, 1 constant mu0 changing sign at the pitch point, 2 Dowson-type "
              "slide/roll law clipped at mu_max (seed 000 5.2)", 0, min=0, max=2, type="Integer"),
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
            type="Integer"),
        out("s", "1", "Mesh position in the mesh period, [0, 1)"),
        out("v_minus", "m/s", "Approach speed of the current contact (Johnson law)"),
        out("b_eff", "m", "Backlash on the line of action at the current centre distance"),
        out("E_fric", "J", "Work done against tooth friction since the start"),
        out("state", "1", "Meshing state (seed 001): +2/+1 double/single tooth on the drive flank, -2/-1 on the "
            "back flank (+-3 for Cai's third pair), 0 separated, 9 wedged (pairs from the stiffness model's zones)",
            type="Integer"),
    ],
    cls=GearMesh,
    bonds=(("tau_a", "w_a"), ("tau_b", "w_b")),
)
