"""The FMU binary answers fmi2SetReal of inputs and fmi2GetReal of outputs from the memory it
shares with the slave (components/fmi/native/pyfmu.c, components/fmi/slave.py): what it answers
must be what the physics says at the inputs just set, never a value cached before them.

Checked against hand formulas (the spring-damper law, a lone inertia under constant torque), and
the declarations the cache relies on (an output with depends=() does not react to any input)
against the kernels themselves.
"""
from __future__ import annotations

import itertools
import math

import pytest

from components.catalog import SPECS
from systems.engines.fmu import FmuError


def test_feedthrough_outputs_follow_every_input_set(load):
    """SpringDamper: tau = c (phi_b - phi_a) + d (w_b - w_a), read after every setReal, whichever
    inputs it sets and however the sets and the steps interleave."""
    c, d = 1e3, 2.0
    f = load("SpringDamper", "sd", c=c, d=d)
    ins, outs = [f.vr(n) for n in ("phi_a", "w_a", "phi_b", "w_b")], [f.vr(n) for n in ("tau_a", "tau_b", "w_rel")]
    u = [0.0, 0.0, 0.0, 0.0]
    t, h = 0.0, 1e-4
    for k, (i, value) in enumerate(itertools.product(range(4), (0.25, -1.5, 3.0))):
        u[i] = value
        f.set_reals([ins[i]], [value])  # one input at a time: each set must make the next read evaluate
        tau = c * (u[2] - u[0]) + d * (u[3] - u[1])
        assert f.get_reals(outs) == [tau, -tau, u[3] - u[1]], (k, u)
        assert f.get_reals(ins) == u  # inputs read back as set
        if k % 3 == 2:
            f.do_step(t, h)  # carries phi += w h (docs: Jacobi masters read right after the step)
            t += h
            u[0] += u[1] * h
            u[2] += u[3] * h
            tau = c * (u[2] - u[0]) + d * (u[3] - u[1])
            assert f.get_reals(outs[:1]) == [tau]
    f.set_reals(ins, [1.0, 2.0, 0.5, -1.0])  # all four in one call
    assert f.get_reals(outs[:1]) == [c * (0.5 - 1.0) + d * (-1.0 - 2.0)]


def test_inertia_state_outputs_after_steps_and_acceleration_after_sets(load):
    """A lone inertia under constant torque: phi = a t^2 / 2, w = a t (exact for the leapfrog,
    components/inertia.py), read right after each doStep; setting a torque changes the reported
    acceleration at once and leaves phi and w as they were."""
    J, tau, h = 0.02, 3.0, 1e-3
    f = load("Inertia", "j", J=J)
    phi, w, a, tau_a, tau_b = (f.vr(n) for n in ("phi", "w", "a", "tau_a", "tau_b"))
    f.set_reals([tau_a], [tau])
    acc = tau / J
    for n in range(1, 6):
        f.do_step((n - 1) * h, h)
        t = n * h
        got_phi, got_w = f.get_reals([phi, w])
        assert got_phi == pytest.approx(0.5 * acc * t * t, rel=1e-12)
        assert got_w == pytest.approx(acc * t, rel=1e-12)
        f.set_reals([tau_b], [-1.0])
        assert f.get_reals([a]) == [pytest.approx((tau - 1.0) / J, rel=1e-15)]
        assert f.get_reals([phi, w]) == [got_phi, got_w]  # states: no input moves them
        f.set_reals([tau_b], [0.0])
        assert f.get_reals([a, phi]) == [pytest.approx(acc, rel=1e-15), got_phi]


def test_outputs_that_fail_after_a_step_are_reported_by_the_read(load):
    """doStep evaluates a node's outputs for the next read; when they are not finite that read,
    not the step, is the fmi2Error that names them, and nothing answers after it."""
    f = load("Inertia", "blowup", J=1e-3)
    f.set_reals([f.vr("tau_a")], [1e308])  # finite, so accepted; the acceleration is not
    f.do_step(0.0, 1e-5)
    f.messages.clear()
    with pytest.raises(FmuError) as err:
        f.get_reals([f.vr("phi")])
    assert "fmi2GetReal: output phi = inf" in str(err.value), err.value
    for call in (lambda: f.get_reals([f.vr("phi")]), lambda: f.set_reals([f.vr("tau_a")], [0.0]),
                 lambda: f.do_step(1e-5, 1e-5)):
        with pytest.raises(FmuError, match="not allowed after an error"):
            call()


def _inputs(spec, scale):
    """Input values that move every flange and force (a rad, a rad/s, a N.m ... times scale)."""
    return tuple(scale * (1.0 + 0.37 * i) * (1e-3 if v.unit in ("rad", "m") else 1.0)
                 for i, v in enumerate(spec.inputs))


@pytest.mark.parametrize("name", [n for n, s in SPECS.items() if any(v.depends == () for v in s.outputs)])
def test_outputs_declared_as_states_do_not_react_to_inputs(name):
    """The binary keeps an output with depends=() across setReal of inputs (and the master orders
    its reads by the same declaration), so each must be the same function of the state whatever
    the inputs: evaluated at three input vectors after a few steps, they agree bit for bit."""
    spec = SPECS[name]
    states = [j for j, v in enumerate(spec.outputs) if v.depends == ()]
    block = spec.build()
    t, h = 0.0, 1e-5
    for n in range(5):
        block.step(t, h, _inputs(spec, 1.0 + n))
        t += h
    seen = [tuple(block.outputs(t, _inputs(spec, scale))[j] for j in states) for scale in (0.0, 1.0, -2.5)]
    assert seen[0] == seen[1] == seen[2], (name, [spec.outputs[j].name for j in states], seen)


def test_steps_without_a_call_into_python_keep_the_clock(load):
    """A block without memory read at its inputs steps in the binary alone (pyfmu.c: the clock and
    phi += w h); the next evaluation must still be at the FMU's clock t_n = t_{n-1} + h:
    TorqueSource's default torque 2 + 0.5 sin(2 pi 25 t), read after each step."""
    f = load("TorqueSource", "engine")
    tau, phi = f.vr("tau"), f.vr("phi")
    h, t = 1.7e-3, 0.0
    for n in range(12):
        f.set_reals([phi], [0.1 * n])
        assert f.get_reals([tau]) == [pytest.approx(2.0 + 0.5 * math.sin(2.0 * math.pi * 25.0 * t), rel=1e-13)], n
        f.do_step(t, h)
        t = t + h  # the FMU's own clock: the host's time plus the step, as it was given
    assert f.get_reals([tau]) == [pytest.approx(2.0 + 0.5 * math.sin(2.0 * math.pi * 25.0 * t), rel=1e-13)]
    f.do_step(t, h)
    f.do_step(t + h, h)  # two steps with no read between: the second is the slave's own, at the clock set
    t = (t + h) + h
    assert f.get_reals([tau]) == [pytest.approx(2.0 + 0.5 * math.sin(2.0 * math.pi * 25.0 * t), rel=1e-13)]
