"""Clutch (torsional damper of the clutch disc) with two-stage stiffness and hysteresis.

Seed 004, eq. (1)-(3).  The law is written in the paper's Delta-theta,
dtheta = phi_a - phi_b = -phi_rel: flange a is the flywheel (engine) side,
flange b the hub, so dtheta > 0 is the drive direction.  The block's ports
keep the convention of every two-flange element (components.interfaces):
phi_rel = phi_b - phi_a and tau = -T_c, so the torque on the flywheel is
-T_c and on the hub +T_c.

    T_k(dtheta) = k1 dtheta                                   |dtheta| < theta12     (1)
                = sign(dtheta) [k1 theta12 + k2 (|dtheta| - theta12)]   otherwise
    T_c = T_k + H (+ d * dtheta_dot)                                                   (3)

The viscous term is our addition (d = 0 by default gives eq. 3 as printed).

Hysteresis, eq. (2), read as the two branches of a dry-friction loop: while
dtheta grows, H sits on its upper bound, while it shrinks on its lower bound

    stage   idle (|dtheta|<theta12)   drive (dtheta>theta12)   coast (dtheta<-theta12)
    upper        +H1/2                    H2 - H1/2                 +H1/2
    lower        -H1/2                    -H1/2                     -(H2 - H1/2)

Eq. (2) switches between the branches on the sign of dtheta_dot.  Taken
literally that is a discontinuous function of a speed that, in idle rattle,
crosses zero twice per engine cycle: an explicit co-simulation then
chatters around dtheta_dot = 0, and the literal H = 0 at dtheta_dot = 0 lets
the damper slip freely where a real friction washer sticks.  We integrate
eq. (2) as a Jenkins element instead (a stiff spring k_h in series with a
Coulomb slider whose limits are the bounds above):

    dH/dt = k_h * dtheta_dot, clipped to [lower(dtheta), upper(dtheta)]

It depends on the increments of dtheta, not on the sign of a speed, so it
neither chatters nor sticks at a step boundary; between two communication
points it is integrated exactly.  As k_h -> inf it tends to eq. (2).  The
price is a reversal that takes the angle dH/k_h instead of none: a cycle of
amplitude A in the idle stage dissipates 2 A H1 - H1^2/k_h instead of
2 A H1.  k_h is the method's one parameter; its default (1e4 N.m/rad) makes
a 0.1 N.m reversal take 1e-5 rad.

The element outputs its dissipated energy E_diss (slider work plus viscous
work), so an energy balance of a system can be closed.
"""
from __future__ import annotations


from .interfaces import COMPLIANT, FLANGE_BONDS, FLANGE_INPUTS, compliant, compliant_outputs, loss_output
from .kernel import Kernel, kernel
from .ports import BlockSpec, out, param, rule
from .units import DEG

IDLE, DRIVE, COAST = 0, 1, -1


@kernel
def stage_of(dtheta, theta12):
    if dtheta > theta12:
        return DRIVE
    if dtheta < -theta12:
        return COAST
    return IDLE


@kernel
def elastic_torque(dtheta, k1, k2, theta12):
    """Eq. (1)."""
    if dtheta > theta12:
        return k1 * theta12 + k2 * (dtheta - theta12)
    if dtheta < -theta12:
        return -(k1 * theta12 + k2 * (-dtheta - theta12))
    return k1 * dtheta


@kernel
def hysteresis_bounds(stage, H1, H2):
    """Lower and upper branch of eq. (2) in a stage."""
    if stage == DRIVE:
        return -0.5 * H1, H2 - 0.5 * H1
    if stage == COAST:
        return -(H2 - 0.5 * H1), 0.5 * H1
    return -0.5 * H1, 0.5 * H1


@kernel
def jenkins_update(H, dtheta_from, dtheta_to, k_h, lo, hi):
    """Exact update of the Jenkins element along a straight path of dtheta.

    Returns (H_new, dissipated energy).  The dissipation is the work of H
    along the path minus the change of the energy stored in k_h: the slip
    work at a bound plus the energy released when a bound jumps past H.
    """
    H0 = min(max(H, lo), hi)
    release = (H * H - H0 * H0) / (2.0 * k_h)
    dth = dtheta_to - dtheta_from
    trial = H0 + k_h * dth
    H1 = min(max(trial, lo), hi)
    if H1 == trial:
        return H1, release
    ramp = (H1 - H0) / k_h
    return H1, release + H1 * (dth - ramp)


@kernel
def _piece(H, a, b, theta12, H1, H2, k_h):
    lo, hi = hysteresis_bounds(stage_of(0.5 * (a + b), theta12), H1, H2)
    return jenkins_update(H, a, b, k_h, lo, hi)


@kernel
def hysteresis_path(H, start, end, theta12, H1, H2, k_h):
    """Jenkins update from start to end, split where the path crosses +-theta12 so each piece
    uses the bounds of the stage it lies in (exact for a straight path)."""
    if end > start:
        c1, c2 = -theta12, theta12
    else:
        c1, c2 = theta12, -theta12
    lo, hi = min(start, end), max(start, end)
    dE = 0.0
    a = start
    if lo < c1 < hi:
        H, e = _piece(H, a, c1, theta12, H1, H2, k_h)
        dE += e
        a = c1
    if lo < c2 < hi:
        H, e = _piece(H, a, c2, theta12, H1, H2, k_h)
        dE += e
        a = c2
    H, e = _piece(H, a, end, theta12, H1, H2, k_h)
    dE += e
    return H, dE


def prepare(p):
    return (p["k1"], p["k2"], p["theta12"], p["H1"], p["H2"], p["d"], p["k_h"], p["H_start"])


MEMORY = ("H", "dtheta", "E_diss")  # hysteresis torque, committed dtheta (set in start), energy dissipated
OUTPUTS = COMPLIANT + ("H", "stage", "E_diss")


def initial(P):
    H_start = P[7]  # prepare()'s last
    return (H_start, 0.0, 0.0)


def has_memory(P):
    return True


@kernel
def start(P, S, t, u):
    """The hysteresis element starts at the first relative angle it sees."""
    H, _, E_diss = S
    phi_a, phi_b = u[0], u[2]
    return (H, phi_a - phi_b, E_diss)


@kernel
def evaluate(P, S, t, u):
    k1, k2, theta12, H1, H2, d, k_h = P[0], P[1], P[2], P[3], P[4], P[5], P[6]
    H_c, dtheta_c, E_diss = S
    phi_a, w_a, phi_b, w_b = u[0], u[1], u[2], u[3]
    dtheta = phi_a - phi_b
    H, dE = hysteresis_path(H_c, dtheta_c, dtheta, theta12, H1, H2, k_h)
    dw = w_a - w_b
    T = elastic_torque(dtheta, k1, k2, theta12) + H + d * dw  # eq. (3), T_c
    y = compliant(-T, phi_b - phi_a, w_b - w_a) + (H, stage_of(dtheta, theta12), E_diss + dE)
    return y, (dtheta, H, dE, dw)


@kernel
def update(P, S, t, h, u, y, z):
    dtheta, H, dE, dw = z
    d, E_diss = P[5], S[2]  # prepare()'s d, MEMORY's E_diss
    # the viscous power d*dw^2 is held over the step like the torque it comes from
    return (H, dtheta, E_diss + (dE + d * dw * dw * h))


# -- switching functions (the event-located reference, components.kernel) ---------------------
# (name, direction), direction +1: only upward sign changes are events, -1 only downward, 0 both.
# The stages change at dtheta = +-theta12 (eq. 1 kinks, eq. 2's bounds jump).  Between two
# commits the Jenkins element follows a straight path from the committed (H, dtheta) (hysteresis_path),
# which is exact while the slider does not reverse: so it starts slipping where the trial torque
# H0 + k_h (dtheta - dtheta_c) reaches a bound (a kink of T_c), and stops where dtheta_dot changes
# sign while it slips, which must be committed there.  "Slipping" is read from the memory (the
# committed H on the bound), fixed over a solver step, so each function is continuous within it.
SWITCHES = (("drive_stage", 0), ("coast_stage", 0), ("slip_upper", 1), ("slip_lower", -1),
            ("stick_upper", -1), ("stick_lower", 1))


@kernel
def switches(P, S, t, u):
    theta12, H1, H2, k_h = P[2], P[3], P[4], P[6]
    H_c, dtheta_c = S[0], S[1]
    dtheta = u[0] - u[2]
    dw = u[1] - u[3]
    lo, hi = hysteresis_bounds(stage_of(dtheta, theta12), H1, H2)
    H0 = min(max(H_c, lo), hi)
    trial = H0 + k_h * (dtheta - dtheta_c)
    at_hi = H0 >= hi and hi > lo  # no loop (H1 = H2 = 0): nothing slips
    at_lo = H0 <= lo and hi > lo
    return (dtheta - theta12, dtheta + theta12,
            -1.0 if at_hi else trial - hi, 1.0 if at_lo else trial - lo,
            dw if at_hi else 1.0, dw if at_lo else -1.0)


def mean(name, p):
    """The linear model's clutch: its stage stiffness only, no hysteresis."""
    return dict(p, H1=0.0, H2=0.0, H_start=0.0), f"{name}: hysteresis H1 = H2 = 0 (stage stiffness only)"


SPEC = BlockSpec(
    name="Clutch",
    description="Clutch damper: two-stage stiffness k1/k2 at theta12 with idle/drive hysteresis H1/H2 (seed 004 eq. 1-3)",
    variables=[
        param("k1", "N.m/rad", "Idle-stage stiffness (seed 004: 0.1 N.m/deg)", 0.1 / DEG, min=0.0, exclusive_min=True),
        param("k2", "N.m/rad", "Drive/coast-stage stiffness (chosen 10 N.m/deg: puts the drag operating point at 4.16 deg, seed 004 Fig. 7)",
              10.0 / DEG, min=0.0, exclusive_min=True),
        param("theta12", "rad", "Transition angle between idle and drive/coast stage (4 deg)", 4.0 * DEG, min=0.0),
        param("H1", "N.m", "Idle-stage hysteresis torque, loop height (seed 004: 0.1 N.m)", 0.1, min=0.0),
        param("H2", "N.m", "Drive/coast-stage hysteresis torque, loop height, H2 >= H1 (chosen 1 N.m)", 1.0, min=0.0),
        param("d", "N.m.s/rad", "Optional viscous damping across the clutch", 0.0, min=0.0),
        param("k_h", "N.m/rad", "Pre-slip stiffness of the hysteresis (Jenkins) element: regularises the switch of eq. (2)",
              1e4, min=0.0, exclusive_min=True),
        param("H_start", "N.m", "Initial hysteresis torque", 0.0),
        *FLANGE_INPUTS,
        *compliant_outputs("the flywheel side", "Torque at the hub flange, -T_c, with the clutch torque "
                            "T_c = T_k + H + d dtheta_dot of eq. (3) (seed 004's Delta-theta = -phi_rel)"),
        out("H", "N.m", "Hysteresis torque of eq. (2), regularised, in seed 004's sense (adds to T_c)"),
        out("stage", "1", "Stage: 0 idle, +1 drive (-phi_rel > theta12), -1 coast (-phi_rel < -theta12)",
            type="Integer", event=True),
        loss_output("hysteresis and viscous damping"),
    ],
    kernel=Kernel(prepare=prepare, evaluate=evaluate, initial=initial, start=start, update=update,
                  has_memory=has_memory, SWITCHES=SWITCHES, switches=switches, outputs=OUTPUTS, memory=MEMORY),
    mean=mean,
    bonds=FLANGE_BONDS,
    cross_checks=(rule(("H2", "H1"), lambda p: p["H2"] >= p["H1"],
                       "H2 >= H1 (seed 004: the drive-stage hysteresis is at least the idle-stage one)"),),
)
