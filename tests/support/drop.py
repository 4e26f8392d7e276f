"""The drop test's reference, shared by the restitution tests: the contact ODE on the line of action
integrated by scipy, apart from the library's code."""
from __future__ import annotations

import math

from scipy.integrate import solve_ivp


def restitution(m_e, k, v, force):
    """m_e p'' = -max(0, force(p, p_dot)) from p = 0, p_dot = v (the penetration, seed 004 eq. 4 for
    Hunt-Crossley), until the force returns to 0 on the way out: the rebound speed over v.  A force
    that goes to 0 before p does (viscous) leaves the teeth in free flight at that speed, so this is
    also the speed where p returns to 0.  k sets the time scale only: the linear contact's half
    period T = pi sqrt(m_e / k); the run is 5 T long, resolved to T / 2000."""
    T = math.pi * math.sqrt(m_e / k)

    def rhs(t, y):
        return [y[1], -max(force(y[0], y[1]), 0.0) / m_e]

    def parted(t, y):  # not at the start, where a law proportional to p is 0 too
        return force(y[0], y[1]) if t > 1e-3 * T else 1.0
    parted.terminal, parted.direction = True, -1
    sol = solve_ivp(rhs, [0, 5 * T], [0.0, v], events=parted, rtol=1e-11, atol=1e-16, max_step=T / 2000)
    return -sol.y_events[0][0][1] / v
