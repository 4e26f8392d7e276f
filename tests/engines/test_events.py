"""The event-located monolithic reference (systems/engines/monolithic.py, events=True) against
closed forms: a single linear impact through a GearMesh, and the impacts of the default
driveline being the same at two tolerances and two step limits."""
from __future__ import annotations

import math

import numpy as np
import pytest

from systems.engines.monolithic import run_monolithic
from systems.model import System
from systems.topologies import driveline

RB_A, RB_B = 0.03, 0.06


def _impact(zeta, J_a=1e-3, J_b=4e-3, v=0.1, b=1e-4, k=2e8):
    """Pinion a flies at v (on the line of action) across half the backlash onto the drive flank
    of gear b, at rest: a linear spring-damper contact, F = k p + c p_dot clipped at F >= 0."""
    m_e = 1.0 / (RB_A**2 / J_a + RB_B**2 / J_b)
    c = 2.0 * zeta * math.sqrt(k * m_e)
    t_contact = math.pi * math.sqrt(m_e / k)
    stop = b / 2 / v + 3 * t_contact
    s = System("impact", {"p": {"type": "Inertia", "params": {"J": J_a, "w_start": v / RB_A}},
                          "g": {"type": "Inertia", "params": {"J": J_b}},
                          "mesh": {"type": "GearMesh", "params": {"rb_a": RB_A, "rb_b": RB_B, "b": b, "k": k,
                                                                  "c": c, "contact": "viscous"}}},
               ["p.phi -> mesh.phi_a", "p.w -> mesh.w_a", "g.phi -> mesh.phi_b", "g.w -> mesh.w_b",
                "mesh.tau_a -> p.tau_a", "mesh.tau_b -> g.tau_a"],
               record=["mesh.x", "mesh.x_dot", "mesh.F"], step=t_contact / 50, stop=stop,
               output_interval=stop / 20)
    return s, m_e, k, c, v, b


def _closed_form(m_e, k, c, v, b):
    """Onset, clip and exit times and the rebound speed of m_e p'' = -max(0, k p + c p'),
    p(0) = 0, p'(0) = v.  In contact p = v/w_d e^(-zeta w_n t) sin(w_d t); the force k p + c p'
    vanishes where w_n^2 (1 - 2 zeta^2) sin(w_d t) + 2 zeta w_n w_d cos(w_d t) = 0, before p
    does (the clip: the damper would pull), and from there the pair flies apart at constant speed."""
    w_n = math.sqrt(k / m_e)
    zeta = c / (2.0 * math.sqrt(k * m_e))
    w_d = w_n * math.sqrt(1.0 - zeta**2)
    t_on = b / 2 / v
    t_c = (math.pi - math.atan2(2.0 * zeta * math.sqrt(1.0 - zeta**2), 1.0 - 2.0 * zeta**2)) / w_d
    decay = math.exp(-zeta * w_n * t_c)
    p_c = v / w_d * decay * math.sin(w_d * t_c)
    v_c = v / w_d * decay * (w_d * math.cos(w_d * t_c) - zeta * w_n * math.sin(w_d * t_c))  # < 0
    return t_on, t_on + t_c, t_on + t_c + p_c / -v_c, -v_c


def _times(res, kind):
    return [t for t, k in res.meta["event_log"] if k == kind]


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.3])
def test_single_linear_impact(zeta):
    s, m_e, k, c, v, b = _impact(zeta)
    t_on, t_clip, t_off, v_out = _closed_form(m_e, k, c, v, b)
    res = run_monolithic(s)
    on, off = _times(res, "mesh.drive_contact:up"), _times(res, "mesh.drive_contact:down")
    clip = _times(res, "mesh.drive_clip:down")
    assert len(on) == len(off) == 1
    assert on[0] == pytest.approx(t_on, rel=1e-12)
    assert len(clip) == 1
    assert clip[0] - on[0] == pytest.approx(t_clip - t_on, rel=1e-8)  # the duration of the push
    if zeta == 0.0:
        assert clip[0] == off[0]  # undamped: the force ends with the contact, at the same event
    assert off[0] - on[0] == pytest.approx(t_off - t_on, rel=1e-8)
    # after the contact the pair flies apart: x_dot is the rebound speed, restitution v_out / v
    assert -res["mesh.x_dot"][-1] == pytest.approx(v_out, rel=1e-8)
    if zeta == 0.0:
        assert v_out == pytest.approx(v, rel=1e-12)
    assert res["mesh.F"][-1] == 0.0


# The default driveline's rattle is chaotic: the onsets of runs at rtol 1e-10 and 1e-12 part by a
# factor of about e every 5 ms once the gear bounces on its flank (scripts/events_check.py: growth
# rate ~200 1/s over the first 0.3 s).  Over 0.075 s (three impacts, the rattle setting in) an
# rtol-1e-8 run is within 1e-7 s of the base; by the fifth impact (0.085 s) it is not.
HORIZON = 0.075


def _onsets(res):
    return [t for t, k in res.meta["event_log"] if k.startswith("mesh.") and k.endswith("_contact:up")]


@pytest.fixture(scope="module")
def rattle():
    system = driveline.build(stop=HORIZON)
    return system, run_monolithic(system)


@pytest.mark.slow
@pytest.mark.parametrize("setting", [{"rtol": 1e-8}, {"max_step": 2e-5}], ids=["rtol 1e-8", "max_step 2e-5"])
def test_driveline_impacts_do_not_depend_on_the_solver(rattle, setting):
    """Default rattling driveline over its predictable horizon HORIZON = 0.075 s (docs/engines.md):
    the contact onsets on both flanks agree in number and within 1e-7 s between the base run
    (rtol 1e-10, no step limit) and rtol 1e-8, and max_step 2e-5 s (four communication steps)."""
    system, base = rattle
    other = run_monolithic(system, **setting)
    a, b = _onsets(base), _onsets(other)
    assert len(a) >= 3 and len(a) == len(b)
    assert max(abs(x - y) for x, y in zip(a, b)) < 1e-7
    exits = [t for t, k in base.meta["event_log"] if k.endswith("_contact:down")]
    assert len(exits) == len(a) and all(on < off for on, off in zip(a, exits))
    # what the reference reports about itself
    m = base.meta
    assert m["event_count"] == sum(m["events"].values()) == len(m["event_log"])
    assert m["solver_steps"] > 0 and m["rhs_evaluations"] > 12 * m["solver_steps"]
    # the gear is in the gap between the impacts: the sampled DTE agrees with the event log
    x, half_b = base["mesh.x"], system.param("mesh", "b") / 2
    t = base.time
    inside = np.zeros(len(t), bool)
    for on, off in zip(a, exits):
        inside |= (t > on) & (t < off)
    assert np.all(np.abs(x[~inside]) <= half_b + 1e-12) and np.all(np.abs(x[inside]) > half_b)
