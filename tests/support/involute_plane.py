"""Two external involute gears drawn in the plane, from the textbook tooth only (no project code):
which tooth flanks cross a line of action inside both tip circles.

Pinion a at the origin, turning counter-clockwise when it drives; gear b at (a, 0), turning
clockwise.  A tooth centred at polar angle psi has at radius rho the flanks at psi +- beta(rho),
beta(rho) = s / (2 r) + inv(alpha) - inv(alpha_rho), cos(alpha_rho) = rb / rho (the thickness s
on the reference circle r, thinning included).  The flanks are intersected with a line numerically
(brentq on the signed distance), and a crossing counts as a pair in contact when it lies inside
both tip circles.  The lines of action are the two common internal tangents of the base circles;
the test checks that each flank family crosses its line at right angles (the line is the flank's
normal there), which is what makes it the line of action.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq


def inv(a):
    return math.tan(a) - a


class Gear:
    def __init__(self, m, z, alpha, ra, thin=0.0, centre=(0.0, 0.0), sense=1.0):
        self.m, self.z, self.alpha, self.ra = m, z, alpha, ra
        self.r = 0.5 * m * z
        self.rb = self.r * math.cos(alpha)
        self.s = 0.5 * math.pi * m - thin
        self.c = np.array(centre, float)
        self.sense = sense  # +1 counter-clockwise positive, -1 clockwise

    def flank(self, k, rho, angle, side):
        """Point at radius rho on flank `side` (+1: the one ahead in the gear's positive sense) of tooth k."""
        beta = self.s / (2 * self.r) + inv(self.alpha) - inv(math.acos(self.rb / rho))
        th = self.sense * (angle + 2 * math.pi * k / self.z + side * beta)
        return self.c + rho * np.array([math.cos(th), math.sin(th)])

    def crossing(self, k, angle, side, p0, d):
        """(u, point, unit tangent) where flank `side` of tooth k crosses the line p0 + u d, or None."""
        n = np.array([-d[1], d[0]])
        f = lambda rho: float(n @ (self.flank(k, rho, angle, side) - p0))
        grid = np.linspace(self.rb * (1 + 1e-12), self.ra, 24)
        vals = [f(r) for r in grid]
        for r0, r1, v0, v1 in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
            if v0 * v1 < 0:
                rho = brentq(f, r0, r1, xtol=1e-15)
                P = self.flank(k, rho, angle, side)
                # the flank begins at the base circle: a crossing there (small pinions) has a one-sided tangent
                T = self.flank(k, rho * (1 + 1e-7), angle, side) - self.flank(k, max(rho * (1 - 1e-7), self.rb),
                                                                               angle, side)
                return float(d @ (P - p0)), P, T / np.linalg.norm(T)
        return None

    def crossings(self, angle, side, p0, d):
        """The crossings of flanks `side` of all teeth with the line."""
        return [c for c in (self.crossing(k, angle, side, p0, d) for k in range(self.z)) if c is not None]


class Pair:
    """The pair at the standard centre distance a = (z_a + z_b) m / 2, so the operating pressure
    angle is alpha; drive and back lines of action from the tangency point on the pinion's base
    circle (u = 0) towards the gear's."""

    def __init__(self, m, z_a, z_b, alpha, ra_a, ra_b, thin_a=0.0, thin_b=0.0):
        self.a = 0.5 * m * (z_a + z_b)
        self.A = Gear(m, z_a, alpha, ra_a, thin_a)
        self.B = Gear(m, z_b, alpha, ra_b, thin_b, centre=(self.a, 0.0), sense=-1.0)
        rb, ca, sa = self.A.rb, math.cos(alpha), math.sin(alpha)
        self.lines = {+1: (rb * np.array([ca, -sa]), np.array([sa, ca])),   # drive: below the centre line
                      -1: (rb * np.array([ca, sa]), np.array([sa, -ca]))}   # back: its mirror image
        self.pb = math.pi * m * ca

    def inside(self, P):
        return np.linalg.norm(P - self.A.c) <= self.A.ra and np.linalg.norm(P - self.B.c) <= self.B.ra

    def pinion_contacts(self, angle, line):
        """The crossings, inside both tip circles, of the pinion flanks that face `line` (+1 drive:
        its leading flanks; -1 back: its trailing flanks) with that line, pinion at `angle`."""
        p0, d = self.lines[line]
        return [c for c in self.A.crossings(angle, line, p0, d) if self.inside(c[1])]

    def gear_contacts(self, angle, line):
        """The same for gear b at `angle` (clockwise): its flanks that meet the pinion's on `line`."""
        p0, d = self.lines[line]
        return [c for c in self.B.crossings(angle, -line, p0, d) if self.inside(c[1])]

    def tip_cuts(self, line):
        """u where the line enters the gear's tip circle and leaves the pinion's (the path of contact)."""
        p0, d = self.lines[line]
        cut = lambda c, ra: brentq(lambda u: np.linalg.norm(p0 + u * d - c) - ra, 0.0, self.a * math.sin(self.A.alpha))
        u_in = cut(self.B.c, self.B.ra)
        u_out = brentq(lambda u: np.linalg.norm(p0 + u * d) - self.A.ra, self.a * math.sin(self.A.alpha) * 0.5,
                       self.a * math.sin(self.A.alpha))
        return u_in, u_out

    def entry_angle(self):
        """The pinion angle at which tooth 0's leading flank crosses the drive line where the gear's
        tip circle cuts it: a pair enters contact (GearMesh's s = 0)."""
        u_in = self.tip_cuts(+1)[0]
        p0, d = self.lines[+1]

        def g(angle):
            c = self.A.crossing(0, angle, +1, p0, d)
            return math.nan if c is None else c[0] - u_in
        grid = np.linspace(-math.pi / 2, math.pi / 2, 721)
        vals = [g(x) for x in grid]
        for x0, x1, v0, v1 in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
            if v0 * v1 < 0:
                return brentq(g, x0, x1, xtol=1e-14)
        raise AssertionError("no entry found")


def two_pair_zones(pair, line, n=48, tol=1e-10):
    """The pinion-angle intervals, as fractions [f0, f1) of one pitch from the entry angle, in which two
    pairs are in contact on `line`: the count on a grid, each change refined by bisection."""
    e, T = pair.entry_angle(), 2 * math.pi / pair.A.z
    count = lambda f: len(pair.pinion_contacts(e + f * T, line))
    grid = [(i + 0.5) / n for i in range(n)]
    vals = [count(f) for f in grid]
    edges = []
    for i in range(n):
        f0, f1 = grid[i], grid[(i + 1) % n] + (1.0 if i == n - 1 else 0.0)
        v0, v1 = vals[i], vals[(i + 1) % n]
        if v0 != v1:
            while f1 - f0 > tol:
                mid = 0.5 * (f0 + f1)
                if count(mid % 1.0) == v0:
                    f0 = mid
                else:
                    f1 = mid
            edges.append((0.5 * (f0 + f1) % 1.0, v1))
    return edges


def pairs_at(edges, f):
    """Pairs in contact at fraction f of the pitch from the list of (edge, count after it)."""
    f %= 1.0
    before = [(x, v) for x, v in edges if x <= f]
    return (before[-1] if before else edges[-1])[1]
