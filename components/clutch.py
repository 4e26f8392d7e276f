"""Clutch (torsional damper of the clutch disc) with two-stage stiffness and hysteresis.

Seed 004, eq. (1)-(3).  dtheta = phi_a - phi_b is the paper's Delta-theta:
flange a is the flywheel (engine) side, flange b the hub, so dtheta > 0 is
the drive direction.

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

from .ports import BlockSpec, out, param
from .spring_damper import FLANGE_INPUTS
from .units import DEG

IDLE, DRIVE, COAST = 0, 1, -1


def stage_of(dtheta, theta12):
    if dtheta > theta12:
        return DRIVE
    if dtheta < -theta12:
        return COAST
    return IDLE


def elastic_torque(dtheta, k1, k2, theta12):
    """Eq. (1)."""
    if dtheta > theta12:
        return k1 * theta12 + k2 * (dtheta - theta12)
    if dtheta < -theta12:
        return -(k1 * theta12 + k2 * (-dtheta - theta12))
    return k1 * dtheta


def hysteresis_bounds(stage, H1, H2):
    """Lower and upper branch of eq. (2) in a stage."""
    if stage == DRIVE:
        return -0.5 * H1, H2 - 0.5 * H1
    if stage == COAST:
        return -(H2 - 0.5 * H1), 0.5 * H1
    return -0.5 * H1, 0.5 * H1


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


class Clutch:
    def __init__(self, k1, k2, theta12, H1, H2, d, k_h, H_start):
        if H2 < H1:
            from .ports import ParameterError

            raise ParameterError("Clutch", "H2", H2, f">= H1 = {H1!r} N.m (seed 004: drive-stage hysteresis exceeds idle)")
        self.k1, self.k2, self.theta12 = k1, k2, theta12
        self.H1, self.H2, self.d, self.k_h = H1, H2, d, k_h
        self.H = H_start  # committed hysteresis torque at dtheta_c
        self.dtheta_c = None  # committed relative angle (None until the first inputs arrive)
        self.E_diss = 0.0
        self.has_memory = True  # the hysteresis torque (the monolithic path commits it per step)
        self._last_u = None
        self._last_eval = None

    def _evaluate(self, u):
        # doStep commits at the inputs the outputs were just evaluated at: reuse that evaluation
        if u == self._last_u:
            return self._last_eval
        phi_a, w_a, phi_b, w_b = u
        dtheta = phi_a - phi_b
        if self.dtheta_c is None:
            self.dtheta_c = dtheta
        H, dE = self._path(self.H, self.dtheta_c, dtheta)
        self._last_u = u
        self._last_eval = (dtheta, w_a - w_b, stage_of(dtheta, self.theta12), H, dE)
        return self._last_eval

    def _path(self, H, start, end):
        """Jenkins update from start to end, split where the path crosses +-theta12 so each
        piece uses the bounds of the stage it lies in (exact for a straight path)."""
        th = self.theta12
        cuts = [c for c in ((-th, th) if end > start else (th, -th)) if min(start, end) < c < max(start, end)]
        dE = 0.0
        a = start
        for b in cuts + [end]:
            lo, hi = hysteresis_bounds(stage_of(0.5 * (a + b), th), self.H1, self.H2)
            H, e = jenkins_update(H, a, b, self.k_h, lo, hi)
            dE += e
            a = b
        return H, dE

    def outputs(self, t, u):
        dtheta, dw, stage, H, dE = self._evaluate(u)
        T = elastic_torque(dtheta, self.k1, self.k2, self.theta12) + H + self.d * dw
        return (-T, T, T, dtheta, H, stage, self.E_diss + dE)

    def step(self, t, h, u):
        dtheta, dw, stage, H, dE = self._evaluate(u)
        self.dtheta_c, self.H = dtheta, H
        self._last_u = None  # the committed state moved: earlier evaluations are stale
        # the viscous power d*dw^2 is held over the step like the torque it comes from
        self.E_diss += dE + self.d * dw * dw * h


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
        out("tau_a", "N.m", "Torque applied to the flywheel side (flange a), -T_c"),
        out("tau_b", "N.m", "Torque applied to the hub side (flange b), +T_c"),
        out("tau", "N.m", "Clutch torque T_c = T_k + H + d dtheta_dot (eq. 3)"),
        out("dtheta", "rad", "Relative angle phi_a - phi_b (positive in drive)"),
        out("H", "N.m", "Hysteresis torque (eq. 2, regularised)"),
        out("stage", "1", "Stage: 0 idle, +1 drive, -1 coast", type="Integer"),
        out("E_diss", "J", "Energy dissipated by hysteresis and viscous damping since the start"),
    ],
    cls=Clutch,
    bonds=(("tau_a", "w_a"), ("tau_b", "w_b")),
)
