"""Involute spur/helical geometry in the transverse plane (SI: m, rad).

Standard full-depth teeth (addendum = module) unless tip radii are given.
External pair:  a = (z_a + z_b) m / 2,
    eps_alpha = [sqrt(ra_a^2 - rb_a^2) + sqrt(ra_b^2 - rb_b^2) - a sin(alpha)] / p_b
Internal pair (b is the ring, its tip circle lies inside its pitch circle):
    a = (z_b - z_a) m / 2,  ra_b = r_b - m,
    eps_alpha = [sqrt(ra_a^2 - rb_a^2) - sqrt(ra_b^2 - rb_b^2) + a sin(alpha)] / p_b
with p_b = pi m cos(alpha) the base pitch.  The seed 001 internal pair
(21/84 teeth, m = 5 mm, alpha = 0.35 rad) gives eps_alpha = 1.884.
"""
from __future__ import annotations

import math

from ..kernel import kernel


def base_radius(m, z, alpha):
    return 0.5 * m * z * math.cos(alpha)


def base_pitch(m, alpha):
    return math.pi * m * math.cos(alpha)


def transverse_contact_ratio(m, z_a, z_b, alpha, internal=False, ra_a=None, ra_b=None):
    r_a, r_b = 0.5 * m * z_a, 0.5 * m * z_b
    rb_a, rb_b = r_a * math.cos(alpha), r_b * math.cos(alpha)
    ra_a = r_a + m if ra_a is None else ra_a
    if internal:
        ra_b = r_b - m if ra_b is None else ra_b
        a = r_b - r_a
        path = math.sqrt(ra_a**2 - rb_a**2) - math.sqrt(ra_b**2 - rb_b**2) + a * math.sin(alpha)
    else:
        ra_b = r_b + m if ra_b is None else ra_b
        a = r_a + r_b
        path = math.sqrt(ra_a**2 - rb_a**2) + math.sqrt(ra_b**2 - rb_b**2) - a * math.sin(alpha)
    return path / base_pitch(m, alpha)


def transverse_pressure_angle(alpha_n, beta):
    return math.atan(math.tan(alpha_n) / math.cos(beta))


def axial_contact_ratio(width, beta, X_z, alpha_n=20.0 * math.pi / 180.0):
    """eps_beta = w sin(beta) / (pi m_n), written with the transverse base pitch
    X_z = pi m_n cos(alpha_t) / cos(beta):  eps_beta = w tan(beta) cos(alpha_t) / X_z."""
    alpha_t = transverse_pressure_angle(alpha_n, beta)
    return width * math.tan(beta) * math.cos(alpha_t) / X_z


INCH = 0.0254  # m


def module_from_diametral_pitch(P_d):
    """Module [m] of a diametral pitch P_d [teeth per inch] (seed 002 quotes 10.34 1/in)."""
    return INCH / P_d


@kernel
def inv(a):
    """Involute function tan(a) - a."""
    return math.tan(a) - a


ALPHA_W_MAX = 0.9  # rad (51.6 deg): _inv_inverse's Newton from 0.5 rad converges up to about 0.904 rad


def _inv_inverse(y, a=0.5):
    """The angle whose involute function is y (Newton), for 0 < y <= inv(ALPHA_W_MAX); beyond that the
    first step leaves (0, pi/2) and the iteration does not come back."""
    for _ in range(50):
        f = math.tan(a) - a - y
        a -= f / math.tan(a) ** 2
    return a


class GearPair:
    """Involute pair in the transverse plane: the drive- and back-side lines of action and the
    tooth pairs in contact on each, from the geometry alone (seed 002 §2).

    Angles of the driving gear (a, the pinion) are positive in its driving direction.
    theta_a = 0 is the instant a drive flank of gear a passes the pitch point.
    Positions u along each line of action are measured from the tangency point on the base
    circle of gear a; the flanks cross the drive line at u = u_P + rb_a theta_a + k p_b and the
    back line (the mirror line about the line of centres) at u = u_P - rb_a (theta_a - theta_back)
    + k p_b, where theta_back = s_a'/r_a' is the angle by which the back flank of a tooth trails
    its drive flank on the operating pitch circle.  A pair is in contact where u lies between
    the two tip circles' cuts of that line, which the mirror symmetry makes equal on both lines.

    thin_a, thin_b: reduction of the circular tooth thickness at the reference circle [m]
    (backlash by thinning); dc: reduction of the centre distance from the reference one [m].
    Tip radii default to r + m (full addendum); pass ra_* for given outer diameters.
    """

    def __init__(self, m, z_a, z_b, alpha, ra_a=None, ra_b=None, thin_a=0.0, thin_b=0.0, dc=0.0, internal=False,
                 x_a=0.0, x_b=0.0, width=None):
        self.internal = internal
        if internal and (x_a or x_b or thin_a or thin_b):
            raise NotImplementedError("GearPair: profile shift and thinning are for external pairs")
        self.m, self.z_a, self.z_b, self.alpha, self.width = m, z_a, z_b, alpha, width
        self.r_a, self.r_b = 0.5 * m * z_a, 0.5 * m * z_b
        self.rb_a, self.rb_b = self.r_a * math.cos(alpha), self.r_b * math.cos(alpha)
        # profile shift x (in modules): longer addendum and thicker tooth on the reference circle
        self.ra_a = self.r_a + m * (1.0 + x_a) if ra_a is None else ra_a
        if internal:  # the ring's teeth point inwards: its tip circle lies inside its pitch circle
            self.ra_b = self.r_b - m if ra_b is None else ra_b
        else:
            self.ra_b = self.r_b + m * (1.0 + x_b) if ra_b is None else ra_b
        self.p = math.pi * m  # circular pitch on the reference circle
        self.pb = self.p * math.cos(alpha)  # base pitch
        # the backlash-free centre distance of the shifted pair: inv a' = inv a + 2 (x_a + x_b) tan a / (z_a + z_b)
        r_sum = self.r_b - self.r_a if internal else self.r_a + self.r_b
        inv_w = inv(alpha) + 2.0 * (x_a + x_b) * math.tan(alpha) / (z_a + z_b)
        if not 0.0 < inv_w <= inv(ALPHA_W_MAX):
            per = (z_a + z_b) / (2.0 * math.tan(alpha))  # x_a + x_b per unit of inv(alpha_w) - inv(alpha)
            raise ValueError(f"GearPair: alpha = {alpha!r} rad with profile shift x_a + x_b = {x_a + x_b!r} is out of "
                             f"range; allowed: an operating pressure angle in (0, {ALPHA_W_MAX} rad], for this alpha "
                             f"x_a + x_b in ({-per * inv(alpha)!r}, {per * (inv(ALPHA_W_MAX) - inv(alpha))!r}]")
        self.a0 = r_sum * math.cos(alpha) / math.cos(_inv_inverse(inv_w))
        self.a = self.a0 - dc
        self.alpha_w = math.acos(r_sum * math.cos(alpha) / self.a)  # operating pressure angle
        self.s_a = 0.5 * self.p + 2.0 * x_a * m * math.tan(alpha) - thin_a
        self.s_b = 0.5 * self.p + 2.0 * x_b * m * math.tan(alpha) - thin_b
        k = self.a / r_sum
        self.rw_a, self.rw_b = self.r_a * k, self.r_b * k  # operating pitch radii
        d_inv = 2.0 * (inv(alpha) - inv(self.alpha_w))
        self.sw_a = self.rw_a * (self.s_a / self.r_a + d_inv)  # thickness on the operating pitch circle
        self.sw_b = self.rw_b * (self.s_b / self.r_b + d_inv)
        self.pw = 2.0 * math.pi * self.rw_a / z_a
        self.j_t = self.pw - self.sw_a - self.sw_b  # circumferential backlash, operating pitch circle
        self.j_n = self.j_t * math.cos(self.alpha_w)  # along the line of action
        self.u_P = self.rb_a * math.tan(self.alpha_w)
        self.u_B = math.sqrt(self.ra_a ** 2 - self.rb_a ** 2)
        if internal:  # both centres on the same side of the line of action
            self.u_A = math.sqrt(self.ra_b ** 2 - self.rb_b ** 2) - self.a * math.sin(self.alpha_w)
        else:
            self.u_A = self.a * math.sin(self.alpha_w) - math.sqrt(self.ra_b ** 2 - self.rb_b ** 2)
        self.theta_back = self.sw_a / self.rw_a
        self.period = 2.0 * math.pi / z_a  # mesh period as a pinion angle
        if internal:  # thicknesses and backlash above follow external-gear formulas: not for a ring
            self.sw_b = self.j_t = self.j_n = self.theta_back = float("nan")

    @property
    def contact_ratio(self):
        return (self.u_B - self.u_A) / self.pb

    @property
    def pitch_point(self):
        """Place of the pitch point in the mesh period, from the start of contact (s units)."""
        return (self.u_P - self.u_A) / self.pb

    def zones(self):
        """(start, end, pairs) along the path of contact, distances from its start [m]: double-tooth
        zones of length (eps - 1) p_b at both ends, single-tooth between (1 <= eps < 2)."""
        L = self.u_B - self.u_A
        d = L - self.pb
        if d <= 0:
            return [(0.0, L, 1)]
        return [(0.0, d, 2), (d, self.pb, 1), (self.pb, L, 2)]

    @property
    def mesh_period(self):
        """Mesh period as an angle of gear a [rad]; divide by its speed for seconds."""
        return self.period

    def _count(self, u0):
        """Pairs with u0 + k pb in [u_A, u_B]."""
        lo = math.ceil((self.u_A - u0) / self.pb - 1e-12)
        hi = math.floor((self.u_B - u0) / self.pb + 1e-12)
        return max(0, hi - lo + 1)

    def drive_pairs(self, theta_a):
        return self._count(self.u_P + self.rb_a * theta_a)

    def back_pairs(self, theta_a):
        """Pairs in contact on the back flanks with gear a at theta_a (the back flanks closed)."""
        if self.internal:
            raise NotImplementedError("GearPair: back-side tracking is for external pairs (seed 002)")
        return self._count(self.u_P - self.rb_a * (theta_a - self.theta_back))

    def back_pairs_at_drive_time(self, t):
        """Seed 002's n_b(t): t is the angle gear a has in drive contact at this position of gear b;
        in back contact gear a sits j_n / rb_a behind it."""
        return self.back_pairs(t - self.j_n / self.rb_a)
