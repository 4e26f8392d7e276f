"""What the GearMesh's damping laws do to one impact: the restitution of a drop test for each law.

    python scripts/mesh_laws.py [--zeta 0.05 0.1 0.2 0.4]

A contact closing at speed v on a linear spring k with damping c = 2 zeta sqrt(k m) obeys, in
units of v and of the contact frequency sqrt(k/m), P'' = -f(P, P') with P(0) = 0, P'(0) = 1,
f = F / (m sqrt(k/m) v); the restitution -P' at the exit depends on zeta and the law only.  The
force is the block's own contact law (components.mesh.contact.contact_force, as the FMU calls it),
integrated by scipy with the exit located as an event: where P returns to 0, or, for a clipped
law, where the force vanishes first (the teeth then part at constant speed).  The table goes
into docs/components.md.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from scipy.integrate import solve_ivp


from components.mesh import contact as ct

LAWS = [("viscous, clip on (default; ElastoBacklash2)", ct.VISCOUS, True),
        ("viscous, clip off (seed 001 eq. 6)", ct.VISCOUS, False),
        ("elasto_backlash, clip on (ElastoBacklash)", ct.ELASTO_BACKLASH, True),
        ("elasto_backlash, clip off", ct.ELASTO_BACKLASH, False)]


def restitution(law, clip, zeta):
    c = 2.0 * zeta  # in units of m sqrt(k/m)

    def force(P, V):
        return ct.contact_force(law, 1.0, P, V, c, 0.0, clip)

    def rhs(t, y):
        return [y[1], -force(y[0], y[1])]

    def back_to_zero(t, y):
        return y[0] if t > 0.0 else 1.0
    back_to_zero.terminal, back_to_zero.direction = True, -1

    def released(t, y):  # a clipped law lets go where its unclipped force turns negative
        return ct.contact_force(law, 1.0, y[0], y[1], c, 0.0, False) if t > 1e-9 else 1.0
    released.terminal, released.direction = True, -1

    events = [back_to_zero, released] if clip else [back_to_zero]
    sol = solve_ivp(rhs, [0.0, 10.0], [0.0, 1.0], method="DOP853", rtol=1e-12, atol=1e-14, events=events)
    return -sol.y[:, -1][1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--zeta", type=float, nargs="*", default=[0.05, 0.1, 0.2, 0.4])
    args = ap.parse_args(argv)
    print("| law | " + " | ".join(f"zeta {z:g}" for z in args.zeta) + " |")
    print("|---|" + "---|" * len(args.zeta))
    for name, law, clip in LAWS:
        print(f"| {name} | " + " | ".join(f"{restitution(law, clip, z):.4f}" for z in args.zeta) + " |")
    print("| exp(-zeta pi / sqrt(1 - zeta^2)) | "
          + " | ".join(f"{math.exp(-z * math.pi / math.sqrt(1 - z * z)):.4f}" for z in args.zeta) + " |")


if __name__ == "__main__":
    main()
