"""Event location for the monolithic reference: the blocks' switching functions as one vector,
where they change sign on a solver step, and the bracket of the first change.

Each block kernel that has switches declares them (components.kernel: SWITCHES, switches()); an
Assembly's vector holds them all, evaluated at (t, y) with the memory committed last.  A step
[t0, t1] holds an event of function j when its value leaves its sign at t0 in an allowed
direction; the event is bracketed on the step's dense output to a few ulp of t and the solver
restarts at the bracket's far end, where the function has taken its new sign, so that the memory
committed there sees the new side (a contact's approach speed, a slider on its bound).
"""
from __future__ import annotations

import math

# how many ulp of t the bracket of an event may span (2 s of rattle: 4e-16 s per ulp)
XTOL_ULP = 4.0


class Switches:
    """The switching functions of every block of an Assembly, in one list."""

    def __init__(self, asm):
        self.asm = asm
        self.blocks = []  # (block name, Block, first index)
        self.names, self.directions = [], []
        for name, obj in asm.objs.items():
            if not obj.switch_names:
                continue
            self.blocks.append((name, obj, len(self.names)))
            self.names += [f"{name}.{s}" for s in obj.switch_names]
            self.directions += list(obj.switch_directions)
        self.evaluations = 0

    def __len__(self):
        return len(self.names)

    def values(self, t, y):
        self.asm.evaluate(t, y)
        self.evaluations += 1
        g = []
        for name, obj, _ in self.blocks:
            g.extend(obj.switches(t, tuple(self.asm.u[name])))
        return g

    def crossed(self, g0, g1):
        """[(index, direction)] of the functions that changed sign from g0 to g1 in their allowed
        direction.  A function that starts exactly on zero (committed on its surface) is not an event:
        it leaves the surface to the side the commit put it on."""
        out = []
        for j, (a, b, d) in enumerate(zip(g0, g1, self.directions)):
            if a < 0.0 <= b and d >= 0:
                out.append((j, 1))
            elif a > 0.0 >= b and d <= 0:
                out.append((j, -1))
        return out


def bracket(f, t0, t1, sign0):
    """(a, b) with f(a) on the side sign0 (> 0 or < 0) and f(b) not, b - a within XTOL_ULP ulp of
    t1; f(t0) has sign0 and f(t1) does not.  Illinois regula falsi: superlinear, never leaves the
    bracket."""
    a, b = t0, t1
    fa, fb = f(a), f(b)
    side = 0
    tol = XTOL_ULP * math.ulp(max(abs(t0), abs(t1), 1e-300))
    while b - a > tol:
        if fa != fb:
            m = b - fb * (b - a) / (fb - fa)
        else:
            m = 0.5 * (a + b)
        if not (a < m < b) or m - a < 0.5 * tol or b - m < 0.5 * tol:
            m = 0.5 * (a + b)
        fm = f(m)
        if (fm > 0.0) == (sign0 > 0.0) and fm != 0.0:
            a, fa = m, fm
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = m, fm
            if side == 1:
                fa *= 0.5
            side = 1
    return a, b
