"""A gear body's lateral motion on its bearings, and a mesh's line of action (seed 003 Fig. 2, eq. 5, 7).

LateralBearing: the centre of one gear body, mass m, in the transverse plane (x, y), held by its
bearings (stiffness k_x, k_y and damping c_x, c_y to the housing), under the forces of up to four
meshes and its weight (seed 003 eq. 7, the x_i / y_i lines):

    m x'' + c_x x' + k_x x = Fx_a + Fx_b + Fx_c + Fx_d
    m y'' + c_y y' + k_y y = Fy_a + Fy_b + Fy_c + Fy_d - m g

Integrated like the Inertia (components/inertia.py, why there): leapfrog with held forces, the
closing half-kick deferred, the reported speed the synchronous estimate v_n = v_{n-1/2} + a_{n-1}
h_{n-1}/2; the bearing's own damping force uses that estimate (an explicit step; stable while
h sqrt(k/m) < 2 and the damping is light).  Its (x, y, vx, vy) are motion states an integrator
owns (the monolithic reference integrates them, systems/engines/monolithic.py).

LineOfAction: eq. 5's lateral term of one mesh and eq. 7's mesh force components.  The mesh's
dynamic transmission error is

    delta = rb_a theta_a - rb_b theta_b + (x_a - x_b) cos(psi) + (y_a - y_b) sin(psi) - e      (5)

with psi the angle of the line of action from the +x axis.  The GearMesh block computes
rb_a phi_a - rb_b phi_b - e from its flange inputs, so this block hands it the pinion's angle
advanced by the projection, phi_a + p / rb_a, p = (x_a - x_b) cos psi + (y_a - y_b) sin psi
(and the speed likewise): the mesh's DTE, force, damping and backlash are then eq. 5-6 exactly.
Its stiffness and TE follow that angle too, so their phase moves by z_a p / rb_a (5e-3 rad of
mesh phase for p = 10 um on seed 003's 70 mm pinion), the contact point's shift along the line
of action.  The mesh force F (> 0 pressing the drive flanks) acts on the bodies along the line
of action, from the potential of eq. 5 (seed 003 eq. 7 prints the opposite signs; see
docs/seed003_powersplit.md, garbled point 8):

    F_a = -F (cos psi, sin psi),   F_b = +F (cos psi, sin psi)

Units: m, m/s, N, kg, N/m, N.s/m, rad.
"""
from __future__ import annotations

import math

from .kernel import Kernel, kernel
from .ports import Axis, BlockSpec, inp, out, param

FORCE_INPUTS = ("a", "b", "c", "d")


# -- LateralBearing -----------------------------------------------------------------------------
def bearing_prepare(p):
    return (p["m"], p["k_x"], p["k_y"], p["c_x"], p["c_y"], p["g"],
            p["x_start"], p["y_start"], p["vx_start"], p["vy_start"])


def bearing_initial(P):
    # x, y, vx_{n-1/2}, vy_{n-1/2}, ax_{n-1}, ay_{n-1}, h_{n-1}, started (0/1)
    return (P[6], P[7], P[8], P[9], 0.0, 0.0, 0.0, 0.0)


def bearing_has_memory(P):
    return False  # (x, y, vx, vy) are motion states an integrator owns


@kernel
def bearing_acceleration(m, k, c, q, v, f):
    """(f - k q - c v) / m: one axis of eq. 7's bearing lines."""
    return (f - k * q - c * v) / m


@kernel
def bearing_evaluate(P, S, t, u):
    m, kx, ky, cx, cy, g = P[0], P[1], P[2], P[3], P[4], P[5]
    x, y, vxh, vyh, axp, ayp, hp, started = S
    if started:
        vx, vy = vxh + 0.5 * axp * hp, vyh + 0.5 * ayp * hp
    else:
        vx, vy = P[8], P[9]
    fx = u[0] + u[1] + u[2] + u[3]
    fy = u[4] + u[5] + u[6] + u[7] - m * g
    ax = bearing_acceleration(m, kx, cx, x, vx, fx)
    ay = bearing_acceleration(m, ky, cy, y, vy, fy)
    return (x, y, vx, vy, ax, ay, -kx * x - cx * vx, -ky * y - cy * vy), ()


@kernel
def bearing_update(P, S, t, h, u, y, z):
    x, yy, vxh, vyh, axp, ayp, hp, started = S
    ax, ay = y[4], y[5]
    if started:
        vxh += 0.5 * ax * (hp + h)
        vyh += 0.5 * ay * (hp + h)
    else:
        vxh = P[8] + 0.5 * ax * h
        vyh = P[9] + 0.5 * ay * h
    return (x + vxh * h, yy + vyh * h, vxh, vyh, ax, ay, h, 1.0)


def bearing_with_states(P, S, q, v):
    """The memory of a body at centre q = (x, y) moving at v = (vx, vy), started (its bearing
    forces then follow the integrator's state)."""
    return (q[0], q[1], v[0], v[1], 0.0, 0.0, 0.0, 1.0)


BEARING_KERNEL = Kernel(prepare=bearing_prepare, evaluate=bearing_evaluate, initial=bearing_initial,
                        update=bearing_update, has_memory=bearing_has_memory, with_states=bearing_with_states,
                        outputs=("x", "y", "vx", "vy", "ax", "ay", "F_bx", "F_by"),
                        memory=("x", "y", "vx_half", "vy_half", "ax_prev", "ay_prev", "h_prev", "started"))


LATERAL_BEARING = BlockSpec(
    name="LateralBearing",
    description="A gear body's centre in the transverse plane on its bearings (seed 003 eq. 7), up to four mesh forces",
    variables=[
        param("m", "kg", "Mass of the gear body", 1.0, min=0.0, exclusive_min=True),
        param("k_x", "N/m", "Bearing stiffness along x", 1e8, min=0.0),
        param("k_y", "N/m", "Bearing stiffness along y", 1e8, min=0.0),
        param("c_x", "N.s/m", "Bearing damping along x", 0.0, min=0.0),
        param("c_y", "N.s/m", "Bearing damping along y", 0.0, min=0.0),
        param("g", "m/s2", "Gravity along -y (seed 003 eq. 7: -m g); 0: none", 0.0, min=0.0),
        param("x_start", "m", "Initial x", 0.0),
        param("y_start", "m", "Initial y", 0.0),
        param("vx_start", "m/s", "Initial x speed", 0.0),
        param("vy_start", "m/s", "Initial y speed", 0.0),
        *[inp(f"Fx_{c}", "N", f"Force along x applied to the body by connection {c}") for c in FORCE_INPUTS],
        *[inp(f"Fy_{c}", "N", f"Force along y applied to the body by connection {c}") for c in FORCE_INPUTS],
        out("x", "m", "Centre displacement along x", depends=()),
        out("y", "m", "Centre displacement along y", depends=()),
        out("vx", "m/s", "Speed along x (synchronous estimate at the communication point)", depends=()),
        out("vy", "m/s", "Speed along y (synchronous estimate)", depends=()),
        out("ax", "m/s2", "Acceleration along x from the forces currently applied"),
        out("ay", "m/s2", "Acceleration along y from the forces currently applied"),
        out("F_bx", "N", "Bearing force on the body along x, -k_x x - c_x vx (the support load, reversed)", depends=()),
        out("F_by", "N", "Bearing force on the body along y, -k_y y - c_y vy", depends=()),
    ],
    kernel=BEARING_KERNEL,
    states=(Axis("x", "vx", "ax", "x_start", "vx_start"), Axis("y", "vy", "ay", "y_start", "vy_start")),
)


# -- LineOfAction -------------------------------------------------------------------------------
def loa_prepare(p):
    return (p["rb_a"], math.cos(p["psi"]), math.sin(p["psi"]))


@kernel
def loa_evaluate(P, S, t, u):
    rb_a, cp, sp = P
    phi_a, w_a, xa, ya, vxa, vya, xb, yb, vxb, vyb, F = u
    p = (xa - xb) * cp + (ya - yb) * sp  # eq. 5's lateral term
    p_dot = (vxa - vxb) * cp + (vya - vyb) * sp
    return (phi_a + p / rb_a, w_a + p_dot / rb_a, -F * cp, -F * sp, F * cp, F * sp, p, p_dot), ()


LOA_KERNEL = Kernel(prepare=loa_prepare, evaluate=loa_evaluate,
                    outputs=("phi_eff", "w_eff", "Fx_a", "Fy_a", "Fx_b", "Fy_b", "p", "p_dot"))


LINE_OF_ACTION = BlockSpec(
    name="LineOfAction",
    description="A mesh's line of action between two laterally moving gears (seed 003 eq. 5, 7): the pinion "
                "angle the GearMesh sees and the mesh force's x/y components",
    variables=[
        param("rb_a", "m", "Base radius of the pinion (gear a of the mesh)", 0.05, min=0.0, exclusive_min=True),
        param("psi", "rad", "Angle of the line of action from the +x axis (seed 003: phi_ij)", 0.0),
        inp("phi_a", "rad", "Angle of the pinion inertia"),
        inp("w_a", "rad/s", "Speed of the pinion inertia"),
        inp("x_a", "m", "Pinion centre x"), inp("y_a", "m", "Pinion centre y"),
        inp("vx_a", "m/s", "Pinion centre x speed"), inp("vy_a", "m/s", "Pinion centre y speed"),
        inp("x_b", "m", "Gear centre x"), inp("y_b", "m", "Gear centre y"),
        inp("vx_b", "m/s", "Gear centre x speed"), inp("vy_b", "m/s", "Gear centre y speed"),
        inp("F", "N", "Mesh force (GearMesh.F, > 0 on the drive flanks)"),
        out("phi_eff", "rad", "Pinion angle advanced by the lateral projection, phi_a + p / rb_a (to GearMesh.phi_a)",
            depends=("phi_a", "x_a", "y_a", "x_b", "y_b")),
        out("w_eff", "rad/s", "Its speed, w_a + p_dot / rb_a (to GearMesh.w_a)",
            depends=("w_a", "vx_a", "vy_a", "vx_b", "vy_b")),
        out("Fx_a", "N", "Mesh force on the pinion along x, -F cos(psi)", depends=("F",)),
        out("Fy_a", "N", "Mesh force on the pinion along y, -F sin(psi)", depends=("F",)),
        out("Fx_b", "N", "Mesh force on the gear along x, +F cos(psi)", depends=("F",)),
        out("Fy_b", "N", "Mesh force on the gear along y, +F sin(psi)", depends=("F",)),
        out("p", "m", "Lateral term of eq. 5, (x_a - x_b) cos psi + (y_a - y_b) sin psi",
            depends=("x_a", "y_a", "x_b", "y_b")),
        out("p_dot", "m/s", "Its rate", depends=("vx_a", "vy_a", "vx_b", "vy_b")),
    ],
    kernel=LOA_KERNEL,
)
