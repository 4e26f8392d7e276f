"""Flanks and gap: where the teeth are relative to each other.

    e     = e0 + sum_{n=1..6} e_n sin(n z_a phi_a + phase_n)   static transmission error, harmonics of
                                                            the mesh order (phase_1 is e_phase)
    x     = rb_a phi_a - rb_b phi_b - e                   dynamic transmission error (line of action)
    s     = frac(z_a phi_a / 2 pi + s0)                   mesh position, in mesh periods
    b(da) = b + 2 rb_sum (inv alpha' - inv alpha) b_sign  seed 003 eq. (2)-(3), cos alpha' = rb_sum / (a + da)
    p_d   = x - b/2   (drive flank),   p_b = -x - b/2   (back flank)

Both penetrations are positive only when the backlash is negative (tooth wedging, seed 002
Fig. 8).  The back flank's place in its own mesh period, seed 002 eq. (5)/(7) in mesh-angle form,
is s* = 2 s_P - s + theta_back z_a / (2 pi) (components.mesh.mesh explains the terms).
"""
from __future__ import annotations

import math

from ..kernel import kernel
from .geometry import inv

TWO_PI = 2.0 * math.pi
N_STE = 6  # harmonics of the static transmission error; 2..N_STE live in kin[7] as (e_n, phase_n) pairs
GAP, DRIVE, BACK, WEDGED = 0, 1, -1, 2  # contact side


@kernel
def mesh_coordinate(z_a, s0, phi_a):
    """The mesh position before it is wrapped into one period: mesh periods since s = 0."""
    return z_a * phi_a / TWO_PI + s0


@kernel
def mesh_position(z_a, s0, phi_a):
    v = mesh_coordinate(z_a, s0, phi_a)
    # v % 1.0, not v - math.floor(v): numba's floor is an int64, which wraps beyond 2**63 (a run
    # gone unstable, phi ~ 1e24 rad), so the compiled engine and the FMU parted there; % gives the
    # same bits as v - floor(v) for every other v (but 0.0 for -0.0) in Python and numba alike
    return v % 1.0


@kernel
def kinematics(kin, phi_a, w_a, phi_b, w_b):
    """(x, x_dot, s) from the flange states; kin = (z_a, rb_a, rb_b, s0, e0, e1, e_phase, higher),
    higher = (e_2, phase_2, ..., e_6, phase_6).  The STE follows the pinion angle, so its rate is
    e_dot = z_a w_a sum_n n e_n cos(n z_a phi_a + phase_n): every harmonic reaches the damping."""
    z_a, rb_a, rb_b, s0, e0, e1, e_phase, higher = kin
    arg = z_a * phi_a + e_phase
    e = e0 + e1 * math.sin(arg)
    e_dot = e1 * math.cos(arg) * z_a * w_a
    for i in range(N_STE - 1):
        e_n = higher[2 * i]
        if e_n != 0.0:  # an absent harmonic adds nothing, not even a rounding (harmonic 1 alone is bit for bit)
            n = i + 2
            arg_n = n * z_a * phi_a + higher[2 * i + 1]
            e += e_n * math.sin(arg_n)
            e_dot += n * e_n * math.cos(arg_n) * z_a * w_a
    x = rb_a * phi_a - rb_b * phi_b - e
    x_dot = rb_a * w_a - rb_b * w_b - e_dot
    return x, x_dot, mesh_position(z_a, s0, phi_a)


@kernel
def half_backlash(gap, da):
    """b(da)/2 on the line of action; gap = (b/2, rb_sum, b_sign, a_nominal, inv alpha).  An
    increase da of the centre distance opens an external pair's gap (first order 2 da sin alpha)
    and closes an internal one's (b_sign = -1).  NaN where a + da does not exceed rb_sum."""
    half_b, rb_sum, b_sign, a_nominal, inv_alpha = gap
    if da == 0.0:
        return half_b
    c = rb_sum / (a_nominal + da)
    if not (0.0 < c < 1.0):
        return math.nan
    return 0.5 * (2.0 * half_b + b_sign * 2.0 * rb_sum * (inv(math.acos(c)) - inv_alpha))


@kernel
def back_position(back_offset, s):
    """s* of the back flank (seed 002 mirror relation), in [0, 1)."""
    sb = back_offset - s
    return sb % 1.0  # as mesh_position


@kernel
def side_of(p_d, p_b):
    if p_d > 0.0:
        return WEDGED if p_b > 0.0 else DRIVE
    return BACK if p_b > 0.0 else GAP


@kernel
def meshing_state(side, pairs):
    """Seed 001's five meshing states: +-1 single tooth, +-2 double tooth (+-3 a third Cai pair),
    0 separated; 9 wedged (both flanks in contact, not one of seed 001's states)."""
    if side == GAP:
        return 0
    if side == WEDGED:
        return 9
    return side * pairs


@kernel
def count_contacts(side_c, side, n_in, impacts, short, n_resolve):
    """Contacts and how well the step resolves them, committed once per step: a contact begins
    where the side leaves 0 (an impact) and is short when it ends after fewer than n_resolve
    steps.  A drop test through the compiled engine loses 0.5 % of its restitution at 10 steps
    per contact, 3 % at 5 and 90 % at 2 (docs/components.md), so a short contact is one whose
    rebound the step does not resolve.  Counted in steps of whoever commits: communication steps
    in co-simulation, accepted solver steps in the monolithic reference."""
    if side != GAP:
        if side_c == GAP:
            return 1.0, impacts + 1.0, short
        return n_in + 1.0, impacts, short
    if side_c != GAP and n_in < n_resolve:
        return 0.0, impacts, short + 1.0
    return 0.0, impacts, short
