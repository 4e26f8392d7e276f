"""Tooth friction along the path of contact (seed 000 §5.2, Appendix B).

For a pair in contact at distance rho_a from the tangency point of gear a on the line of
action (rho_b = L - rho_a from gear b's, L = a sin(alpha') the length between the tangency
points), the sliding speed is v_s = w_a rho_a - w_b rho_b; it changes sign at the pitch point.
The friction force mu F_n acts across the line of action at the contact point, so

    T_fa = -mu F_n rho_a,   T_fb = +mu F_n rho_b,   dissipated power mu F_n v_s >= 0,

with mu taking the sign of v_s (angles positive in each gear's driven direction, as everywhere).

Friction laws:
  CONSTANT  mu = mu0 sgn(v_s)
  DOWSON    mu = clip(kappa v_s / v_r, -mu_max, +mu_max), v_r = (w_a rho_a + w_b rho_b)/2 the
            rolling speed (its size, so reversed rotation mirrors forward): zero at the pitch point, growing with the slide-to-roll ratio, clipped
            at +-0.08 as in seed 000 Fig. 11 (at v_r = 0 its limit mu_max sgn(v_s)).  Seed 000's Appendix B (its Dowson formula) is lost
            in the copy; this slide-to-roll form reproduces the behaviour the text describes and
            is a stand-in until the formula is recovered.

The normal force is shared equally by the pairs in contact (the mesh model gives the total).
"""
from __future__ import annotations

from ..kernel import kernel

OFF, CONSTANT, DOWSON = 0, 1, 2
LAWS = {"off": OFF, "constant": CONSTANT, "dowson": DOWSON}


@kernel
def coefficient(model, v_s, v_r, mu0, mu_max, kappa):
    if model == CONSTANT:
        return mu0 if v_s > 0.0 else (-mu0 if v_s < 0.0 else 0.0)
    # the slide-to-roll ratio over the rolling speed's size: in reverse (both gears turning backwards)
    # v_r < 0 and mu must still take the sign of v_s, so that friction opposes the sliding
    v_r = abs(v_r)
    if v_r == 0.0:
        # pure sliding, no rolling: the slide-to-roll ratio is infinite and the clip holds (the limit
        # v_r -> 0 of the law), unless nothing slides or kappa = 0 makes mu vanish everywhere
        if v_s == 0.0 or kappa == 0.0:
            return 0.0
        return mu_max if v_s > 0.0 else -mu_max
    mu = kappa * v_s / v_r
    if mu > mu_max:
        return mu_max
    if mu < -mu_max:
        return -mu_max
    return mu


@kernel
def torques(model, F_n, s, w_a, w_b, u_A, u_B, pb, L, mu0, mu_max, kappa):
    """(T_fa, T_fb, dissipated power) for the total normal force F_n >= 0 on one flank at mesh
    position s (s = 0: a pair enters at u_A); the pairs in contact sit one base pitch apart."""
    if F_n <= 0.0:  # a flank not pushing (every step, for the flank out of contact)
        return 0.0, 0.0, 0.0
    n = 0
    u = u_A + s * pb
    while u <= u_B + 1e-15:
        n += 1
        u += pb
    if n == 0:
        return 0.0, 0.0, 0.0
    f = F_n / n
    ta = tb = P = 0.0
    rho_a = u_A + s * pb
    for _ in range(n):
        rho_b = L - rho_a
        v_s = w_a * rho_a - w_b * rho_b
        v_r = 0.5 * (w_a * rho_a + w_b * rho_b)
        mu = coefficient(model, v_s, v_r, mu0, mu_max, kappa)
        ta -= mu * f * rho_a
        tb += mu * f * rho_b
        P += mu * f * v_s
        rho_a += pb
    return ta, tb, P
