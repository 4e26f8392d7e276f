"""Measured excitation: TorqueSource and SpeedSource from tables (against time or angle, periodic
or held), and TorqueSource's engine-order model.  References: the harmonic source and the ramp
written in closed form here, and the interpolation error bound of a straight line between samples
of a sine, |sin - L| <= A (w h)^2 / 8 (the second derivative's bound times h^2 / 8), reached at the
crests within (1 - cos(w h / 2)) / ((w h)^2 / 8) = 1 - O(h^2)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from components.catalog import SPECS
from components.ports import ParameterError
from components.sources import TORQUE_MODES

TAU0, A, F = 2.0, 0.5, 25.0
W = 2 * math.pi * F


def sine_table(n, periods=1):
    """n samples per period of tau0 + A sin(w t), over `periods` periods, the last equal to the first."""
    t = np.linspace(0.0, periods / F, n * periods + 1)
    return "; ".join(f"{float(x)!r} {TAU0 + A * math.sin(W * x)!r}" for x in t), 1.0 / (F * n)


def test_a_tabulated_torque_reproduces_the_harmonic_source_in_the_fmu(load):
    text, h = sine_table(64)
    harmonic = load("TorqueSource", "harmonic", tau0=TAU0, A1=A, f1=F)
    table = load("TorqueSource", "table", mode=TORQUE_MODES["table"], table=text, periodic=1)
    step, errors, times = 1e-4, [], []
    for n in range(1000):  # 2.5 periods: the periodic table repeats
        errors.append(table.get("tau") - harmonic.get("tau"))
        times.append(n * step)
        for f in (harmonic, table):
            f.do_step(n * step, step)
    bound = A * (W * h) ** 2 / 8
    worst = max(abs(e) for e in errors)
    assert worst <= bound * (1 + 1e-9)
    assert worst >= 0.9 * bound  # the error is the interpolation's, not smaller: it is linear
    # on the samples themselves the two agree to rounding
    on_nodes = [abs(e) for e, t in zip(errors, times) if abs(t / h - round(t / h)) < 1e-9]
    assert len(on_nodes) > 30 and max(on_nodes) < 1e-14


def test_engine_orders_are_the_harmonic_source_at_a_given_speed():
    """Seed 004's Tm = 2 + 0.5 sin(2 pi 25 t) is order 2 of 750 rpm; two orders with phases."""
    spec = SPECS["TorqueSource"]
    speed = 750 * 2 * math.pi / 60
    harm = spec.build(tau0=2.0, A1=0.5, f1=25.0, A2=0.1, f2=50.0, p2=0.7)
    orders = spec.build(mode="orders", tau0=2.0, speed=speed, orders="2 0.5 0; 4 0.1 0.7")
    for t in np.linspace(0.0, 0.3, 301):
        assert orders.outputs(t, (0.0,))[0] == pytest.approx(harm.outputs(t, (0.0,))[0], rel=1e-13, abs=1e-13)
    # against angle the orders follow the flange: theta = phi, whatever the time
    by_angle = spec.build(mode="orders", against="angle", tau0=2.0, orders="2 0.5 0")
    assert by_angle.outputs(123.0, (0.25,))[0] == pytest.approx(2.0 + 0.5 * math.sin(0.5), rel=1e-15)


def test_a_table_against_angle_held_or_periodic():
    spec = SPECS["TorqueSource"]
    held = spec.build(mode="table", against="angle", table="0 1; 1 3; 2 1")
    rep = spec.build(mode="table", against="angle", table="0 1; 1 3; 2 1", periodic="yes")
    tau = lambda b, phi: b.outputs(0.0, (phi,))[0]  # noqa: E731
    assert [tau(held, x) for x in (-1.0, 0.5, 1.5, 7.0)] == [1.0, 2.0, 2.0, 1.0]
    assert [tau(rep, x) for x in (-0.5, 2.5, 4.0 + 1.0, 40.75)] == [2.0, 2.0, 3.0, 2.5]


def test_a_speed_table_imposes_the_exact_integral_of_its_speed():
    """w(t) straight from 10 to 30 rad/s over 2 s, then held: phi is the ramp's closed form, then
    grows at 30 rad/s; the ramp mode gives the same motion."""
    spec = SPECS["SpeedSource"]
    table = spec.build(mode="table", table="0 10; 2 30", phi0=0.5)
    ramp = spec.build(w0=10.0, dwdt=10.0, phi0=0.5)
    u = (0.0,) * 6
    for t in (0.0, 0.3, 1.0, 1.7, 2.0):
        phi, w, a, _ = table.outputs(t, u)
        assert (phi, w, a) == pytest.approx(ramp.outputs(t, u)[:3], rel=1e-14, abs=1e-14)
    phi, w, a, _ = table.outputs(3.0, u)
    assert (phi, w, a) == pytest.approx((0.5 + 10 * 2 + 5 * 4 + 30.0, 30.0, 0.0), rel=1e-14)


def test_a_speed_fluctuation_against_the_mean_angle():
    """dw(theta) = D sin(theta) (a periodic table over a revolution, sampled finely) at w0: then
    phi = theta + (D / w0)(1 - cos theta), w = w0 + D sin theta, theta = w0 t."""
    spec = SPECS["SpeedSource"]
    D, w0, n = 2.0, 50.0, 2000
    th = np.linspace(0.0, 2 * math.pi, n + 1)
    text = "; ".join(f"{float(x)!r} {D * math.sin(x)!r}" for x in th)
    src = spec.build(mode="table", against="angle", periodic="yes", table=text, w0=w0)
    h = 2 * math.pi / n
    for t in (0.01, 0.1, 0.77):
        theta = w0 * t
        phi, w, a, _ = src.outputs(t, (0.0,) * 6)
        assert w == pytest.approx(w0 + D * math.sin(theta), abs=D * h * h / 8 * 1.01)
        assert phi == pytest.approx(theta + D / w0 * (1 - math.cos(theta)), abs=D / w0 * h * h)
        assert a == pytest.approx(D * w0 * math.cos(theta), abs=D * w0 * h)
    with pytest.raises(ParameterError, match="dwdt = 0"):
        spec.build(mode="table", against="angle", table=text, w0=w0, dwdt=1.0)


def test_a_bad_table_is_a_named_error():
    with pytest.raises(ParameterError, match="TorqueSource: parameter table .* x strictly increasing"):
        SPECS["TorqueSource"].build(mode="table", table="0 1; 0 2")
    with pytest.raises(ParameterError, match="TorqueSource: parameter orders"):
        SPECS["TorqueSource"].build(mode="orders", orders="2 x")


def test_a_csv_trace_reaches_the_system_in_si(tmp_path):
    from systems.commands.run import make_system

    trace = tmp_path / "trace.csv"
    trace.write_text("angle [deg],tau [N*mm]\n0,2000\n180,2500\n360,2000\n")
    s = make_system("driveline", [f"engine.table=@{trace}", "engine.mode=table", "engine.against=angle",
                                  "engine.periodic=yes"])
    xs_vs = [tuple(map(float, p.split())) for p in s.blocks["engine"].params["table"].split(";")]
    assert xs_vs == [(0.0, 2.0), (math.pi, 2.5), (2 * math.pi, 2.0)]


def test_the_compiled_engine_and_the_fmus_run_a_table_alike(fmu_dir):
    """A tabulated torque on an inertia: the compiled loop and the FMU co-simulation agree to the
    bit, and the speed is the torque's integral over J (to the integrator's first order)."""
    from systems.engines.compiled import run_compiled
    from systems.engines.cosim import run_cosim
    from systems.model import System

    text = "0 0; 0.01 2; 0.02 0; 0.03 -1"
    s = System("table", {"src": {"type": "TorqueSource", "params": {"mode": "table", "table": text}},
                         "j": {"type": "Inertia", "params": {"J": 0.5}}},
               ["src.tau -> j.tau_a"], record=["src.tau", "j.w"], step=1e-4, stop=0.04, output_interval=1e-4)
    a, b = run_compiled(s), run_cosim(s, fmu_dir)
    assert a["j.w"].tobytes() == b["j.w"].tobytes() and a["src.tau"].tobytes() == b["src.tau"].tobytes()
    impulse = 0.5 * 2 * 0.02 - 0.5 * 1 * 0.01 - 1 * 0.01  # the table's integral to 0.04 s (held at -1)
    assert a["j.w"][-1] == pytest.approx(impulse / 0.5, abs=2 * 1e-4 * 2 / 0.5)


def test_a_long_table_compiles_once_whatever_its_length(fmu_dir):
    """A table reaches the compiled loop as arrays (Kernel.arrays): a torque table of 20 001 points
    and one of 3 run the same generated loop (one source, so one compile for any length), and the
    long one equals the FMU co-simulation (the C master) to the bit, on a torque and on a speed table."""
    import numpy as np

    from systems.engines.compiled import Plan, _source
    from systems.engines.run import run
    from systems.model import System

    t = np.linspace(0.0, 0.05, 20_001)
    long = "; ".join(f"{a!r} {b!r}" for a, b in zip(t.tolist(), (2.0 + np.sin(2 * np.pi * 40 * t)).tolist()))
    speed = "; ".join(f"{a!r} {b!r}" for a, b in zip(t.tolist(), (10.0 + t).tolist()))

    def system(torque, w):
        return System("tables", {"src": {"type": "TorqueSource", "params": {"mode": "table", "table": torque}},
                                 "j": {"type": "Inertia", "params": {"J": 0.5}},
                                 "spring": {"type": "SpringDamper", "params": {"c": 50.0, "d": 0.1}},
                                 "drive": {"type": "SpeedSource", "params": {"mode": "table", "table": w}}},
                      ["src.tau -> j.tau_a", "j.phi -> spring.phi_a", "j.w -> spring.w_a", "drive.phi -> spring.phi_b",
                       "drive.w -> spring.w_b", "spring.tau_a -> j.tau_b", "spring.tau_b -> drive.tau_a"],
                      record=["src.tau", "j.w", "drive.phi", "spring.tau"], step=1e-4, stop=0.04, output_interval=1e-4)

    short = system("0 0; 0.01 2; 0.05 1", "0 10; 0.05 11")
    assert _source(Plan(system(long, speed))) == _source(Plan(short))
    a, b = run(system(long, speed), "compiled"), run(system(long, speed), "fmu", fmu_dir=fmu_dir)
    for name in ("src.tau", "j.w", "drive.phi", "spring.tau"):
        assert a[name].tobytes() == b[name].tobytes(), name
    assert a["src.tau"][100] == pytest.approx(2.0 + np.sin(2 * np.pi * 40 * 0.01), abs=1e-6)
