"""TorqueSource, SpeedSource and Load (docs/components.md, "Sources" and "Measured excitation")
against hand values: the formulas typed here, the tables' interpolants and integrals worked by hand
(trapezoids of a piecewise-linear function), seed 004's idle engine torque.  Kernel functions
called directly (no FMU).

The hand table used most:  x = -1, 1, 2, 4 with v = 3, -1, 2, 2   (slopes -2, 3, 0)
    cumulative integral at the points: 0, (3 - 1)/2 * 2 = 2, 2 + (-1 + 2)/2 * 1 = 2.5, 2.5 + 2 * 2 = 6.5
"""
from __future__ import annotations

import math

import pytest

from components import sources as so
from components.ports import ParameterError
from tests.support.param_checks import lower_bound, refused

TABLE = "-1 3; 1, -1\n2 2;; 4 2;"
approx = lambda x: pytest.approx(x, rel=1e-12, abs=1e-13)  # noqa: E731


def table(text=TABLE, periodic=0):
    return so.prepare_table(text, periodic)


# -- tables -------------------------------------------------------------------------------------
def test_parse_pairs_and_orders():
    """Rows split by ';' or new lines, numbers by commas or spaces, empty rows skipped."""
    assert so.parse_pairs(TABLE) == ((-1.0, 1.0, 2.0, 4.0), (3.0, -1.0, 2.0, 2.0))
    with pytest.raises(ValueError, match="'1 2 3' is not a pair 'x v'"):
        so.parse_pairs("0 1; 1 2 3")
    with pytest.raises(ValueError, match="is not a pair"):
        so.parse_pairs("0 1; 5")
    assert so.parse_orders("2 0.5 0.1;\n\n4, -0.25") == (2.0, 0.5, 0.1, 4.0, -0.25, 0.0)
    for bad in ("2", "2 0.5 0 1"):
        with pytest.raises(ValueError, match="is not 'order amplitude \\[phase\\]'"):
            so.parse_orders("1 1 1; " + bad)


@pytest.mark.parametrize("text, why", [
    ("0 1; 1 x", "pairs 'x v; x v; ...' of numbers"),
    ("0 1; 1 2 3", "pairs 'x v; x v; ...' of numbers ('1 2 3' is not a pair 'x v')"),
    ("0 1", "at least two pairs"),
    ("", "at least two pairs"),
    ("0 1; 1 nan", "finite numbers"),
    ("inf 1; 1 2", "finite numbers"),
    ("0 1; 0 2", "x strictly increasing"),
    ("0 1; 2 1; 1 1", "x strictly increasing"),
    ("0 1; 1 1; 3 1; 2 1", "x strictly increasing"),
    ("0 1; 1 5", None),
    (TABLE, None),
])
def test_table_problem(text, why):
    problem = so.table_problem(text)
    assert (problem is None) if why is None else (problem is not None and problem.startswith(why)), problem


def test_prepared_table():
    assert table() == ((-1.0, 1.0, 2.0, 4.0), (3.0, -1.0, 2.0, 2.0), (0.0, 2.0, 2.5, 6.5), 0, -1.0, 5.0)
    assert table(periodic=1)[3] == 1
    # the placeholder of a block without a table has a table's type (numba) and no area
    assert so.NO_TABLE == ((0.0, 1.0), (0.0, 0.0), (0.0, 0.0), 0, 0.0, 1.0)


@pytest.mark.parametrize("x, i", [(-1.0, 0), (0.0, 0), (0.999, 0), (1.0, 1), (1.5, 1), (2.0, 2), (3.0, 2),
                                  (3.99, 2)])
def test_segment_is_found_by_bisection(x, i):
    """Segments are half-open, [xs[i], xs[i+1]) (as the periodic wrap into [x0, x0 + period))."""
    assert so.table_segment(table(), x) == (i, x)


def test_segments_of_a_long_table():
    T = so.prepare_table("; ".join(f"{k} {k * k}" for k in range(9)), 0)
    for k in range(8):
        assert so.table_segment(T, k + 0.5) == (k, k + 0.5)
        assert so.table_value(T, k + 0.5) == k * k + 0.5 * (2 * k + 1)  # the chord of x^2


@pytest.mark.parametrize("x, v, slope", [
    (-3.0, 3.0, 0.0), (-1.0, 3.0, -2.0), (0.0, 1.0, -2.0), (1.0, -1.0, 3.0), (1.5, 0.5, 3.0),
    (2.0, 2.0, 0.0), (3.0, 2.0, 0.0), (4.0, 2.0, 0.0), (9.0, 2.0, 0.0),
])
def test_value_and_slope_non_periodic(x, v, slope):
    """Linear between the points, held at the end values outside (slope 0 there)."""
    T = table()
    assert so.table_value(T, x) == approx(v)
    assert so.table_slope(T, x) == approx(slope)


def test_held_ends_are_exact_and_slope_zero_only_outside():
    """Outside [x0, x_last] the end values hold exactly; at the ends the slope is the end segment's."""
    T = so.prepare_table("0 0; 0.1 0.7; 0.3 0.1", 0)
    assert so.table_value(T, 0.3) == 0.1 and so.table_value(T, 7.0) == 0.1
    assert so.table_value(T, 0.0) == 0.0 and so.table_value(T, -7.0) == 0.0
    assert so.table_slope(T, 0.0) == approx(7.0) and so.table_slope(T, 0.3) == approx(-3.0)
    assert so.table_slope(T, -1e-9) == 0.0 and so.table_slope(T, 0.3 + 1e-9) == 0.0
    U = so.prepare_table("0 1; 1 3", 0)  # one segment: the ends alone
    assert so.table_value(U, 0.5) == 2.0 and so.table_slope(U, 0.5) == 2.0 and so.table_integral(U, 1.0) == 2.0


@pytest.mark.parametrize("x, v, slope", [
    (4.0, 3.0, -2.0),      # 4 = -1 + one period of 5
    (5.0, 1.0, -2.0),      # 0 + 5
    (6.5, 0.5, 3.0),       # 1.5 + 5
    (-6.0, 3.0, -2.0),     # -1 - 5
    (-3.0, 2.0, 0.0),      # 2 - 5
    (-2.0, 2.0, 0.0),      # 3 - 5
    (13.0, 2.0, 0.0),      # 3 + 2 * 5
])
def test_periodic_table_repeats(x, v, slope):
    T = table(periodic=1)
    assert so.table_value(T, x) == approx(v)
    assert so.table_slope(T, x) == approx(slope)


@pytest.mark.parametrize("x, F", [
    (-1.0, 0.0),
    (0.0, 2.0),                 # (3 + 1)/2 * 1
    (1.0, 2.0), (1.5, 1.875),   # 2 + (-1 + 0.5)/2 * 0.5
    (2.0, 2.5), (3.0, 4.5), (4.0, 6.5),
    (6.0, 10.5),                # held at 2 beyond the end: 6.5 + 2 * 2
    (-2.0, -3.0),               # held at 3 before the start: 3 * (-2 - (-1))
])
def test_integral_non_periodic(x, F):
    assert so.table_integral(table(), x) == approx(F)


@pytest.mark.parametrize("x, F", [
    (4.0, 6.5),                 # one period (6.5) from x0 = -1
    (5.0, 8.5),                 # one period + int_{-1}^{0} = 6.5 + 2
    (15.0, 21.5),               # 0 + 3 periods: 3 * 6.5 + 2
    (-6.0, -6.5),               # one period back
    (-3.0, -4.0),               # one period back, then int_{-1}^{2} = 2.5
])
def test_integral_periodic(x, F):
    assert so.table_integral(table(periodic=1), x) == approx(F)


def test_integral_is_the_antiderivative_of_the_value():
    T = table(periodic=1)
    for x in (-4.3, 0.7, 2.9, 7.1):
        dF = (so.table_integral(T, x + 1e-6) - so.table_integral(T, x - 1e-6)) / 2e-6
        assert dF == pytest.approx(so.table_value(T, x), abs=1e-6)


# -- TorqueSource ------------------------------------------------------------------------------
def torque(t, phi=0.0, **params):
    P = so.TORQUE_SOURCE.build(**params).P
    y, z = so.torque_evaluate(P, (), t, (phi,))
    assert z == ()
    return y[0]


@pytest.mark.parametrize("A", [(1.0, -1.0, 0.3), (-1.0, 0.3, 1.0), (0.3, 1.0, -1.0)])
def test_three_harmonics(A):
    """tau = tau0 + sum A_k sin(2 pi f_k t + p_k), written out here; amplitudes +-1 and of both signs."""
    f, p = (3.0, 7.0, 11.0), (0.1, -0.2, 0.3)
    params = dict(tau0=1.5, **{f"A{k + 1}": A[k] for k in range(3)}, **{f"f{k + 1}": f[k] for k in range(3)},
                  **{f"p{k + 1}": p[k] for k in range(3)})
    for t in (0.0, 0.013, 0.05, 0.31):
        expected = 1.5 + sum(A[k] * math.sin(2 * math.pi * f[k] * t + p[k]) for k in range(3))
        assert torque(t, **params) == approx(expected)


def test_default_is_seed_004_idle_engine_and_equals_its_order_model():
    """Seed 004: Tm = 2 + 0.5 sin(2 pi 25 t) N.m; as orders, order 2 of 750 rpm (2 * 750/60 = 25 Hz)."""
    for t in (0.0, 0.003, 0.01, 0.0137, 0.5):
        Tm = 2.0 + 0.5 * math.sin(2 * math.pi * 25 * t)
        assert torque(t) == approx(Tm)
        assert torque(t, mode="orders") == pytest.approx(Tm, abs=1e-12)
        assert torque(t, mode=1, speed=750 * 2 * math.pi / 60, orders="2 0.5 0") == pytest.approx(Tm, abs=1e-12)


def test_orders_against_time_and_angle():
    """tau = tau0 + sum A_k sin(n_k theta + p_k), theta = speed t (time) or the input phi (angle)."""
    orders = "2 0.5 0.1; 3.5 -0.25 -1"
    Tq = lambda th: 1.0 + 0.5 * math.sin(2 * th + 0.1) - 0.25 * math.sin(3.5 * th - 1.0)  # noqa: E731
    assert so.order_torque(1.0, so.parse_orders(orders), 0.7) == approx(Tq(0.7))
    assert torque(0.02, tau0=1.0, mode="orders", orders=orders, speed=30.0) == approx(Tq(0.6))
    assert torque(0.02, phi=2.5, tau0=1.0, mode="orders", orders=orders, speed=30.0, against="angle") == \
        approx(Tq(2.5))
    # an orders string is read only in mode orders
    assert torque(0.0, tau0=1.0, A1=0.0, orders="not orders") == 1.0


def test_torque_table_against_time_and_angle():
    assert torque(1.5, phi=3.0, mode="table", table=TABLE) == approx(0.5)
    assert torque(1.5, phi=3.0, mode=2, table=TABLE, against=1) == approx(2.0)
    assert torque(5.0, mode="table", table=TABLE, periodic="yes") == approx(1.0)


def test_codes_are_the_documented_ones():
    """The FMU carries the integer codes of the options (docs/ports.md)."""
    assert so.TORQUE_MODES == {"harmonics": 0, "orders": 1, "table": 2}
    assert so.SPEED_MODES == {"ramp": 0, "table": 1}
    assert so.AGAINST == {"time": 0, "angle": 1} and so.PERIODIC == {"no": 0, "yes": 1}
    assert (so.HARMONIC, so.ORDERS, so.TABLE, so.RAMP) == (0, 1, 2, 0)
    assert so.TWO_PI == 2 * math.pi


def test_torque_source_spec():
    """docs/components.md, docs/ports.md: seed 004's defaults (tau0 = 2, A1 = 0.5, f1 = 25 Hz) with room for
    harmonics 2 and 3 (50, 75 Hz, off); speed 750 rpm with orders '2 0.5 0'; a 1 s experiment at 1e-4 s
    (400 steps a period of the 25 Hz default)."""
    d = so.TORQUE_SOURCE.defaults()
    assert d == {"tau0": 2.0, "A1": 0.5, "f1": 25.0, "p1": 0.0, "A2": 0.0, "f2": 50.0, "p2": 0.0, "A3": 0.0,
                 "f3": 75.0, "p3": 0.0, "mode": 0, "speed": pytest.approx(750 * 2 * math.pi / 60, rel=1e-15),
                 "orders": "2 0.5 0", "table": "", "against": 0, "periodic": 0}
    assert (so.TORQUE_SOURCE.stop_time, so.TORQUE_SOURCE.step_size) == (1.0, 1e-4)
    for name in ("f1", "f2", "f3", "speed"):
        lower_bound(so.TORQUE_SOURCE, name, False, so.TORQUE_SOURCE.var(name).unit)
    so.TORQUE_SOURCE.build(tau0=-3.0, A1=-2.0, p1=-1.0, p2=-1.0, p3=-1.0)


def test_torque_source_refuses_bad_tables_and_orders():
    refused(so.TORQUE_SOURCE, "table", "at least two pairs", mode="table", table="0 1")
    refused(so.TORQUE_SOURCE, "table", "x strictly increasing", mode=2, table="0 1; 0 2")
    refused(so.TORQUE_SOURCE, "orders", "triples 'order amplitude phase; ...' ('2' is not", mode="orders",
            orders="2")
    refused(so.TORQUE_SOURCE, "orders", "at least one 'order amplitude [phase]' of finite numbers", mode=1,
            orders="")
    refused(so.TORQUE_SOURCE, "orders", "of finite numbers", mode=1, orders="2 nan 0")
    # each is checked only in its own mode
    so.TORQUE_SOURCE.build(mode="harmonics", table="0 1", orders="2")
    so.TORQUE_SOURCE.build(mode="orders", table="0 1")
    so.TORQUE_SOURCE.build(mode="table", table=TABLE, orders="2")


# -- SpeedSource -------------------------------------------------------------------------------
U6 = (1.0, 2.0, 4.0, 8.0, 16.0, -32.0)  # the delivered torque is -(sum) = 1


def speed(t, **params):
    P = so.SPEED_SOURCE.build(**params).P
    y, z = so.speed_evaluate(P, (), t, U6)
    assert z == () and y[3] == 1.0
    return y[:3]


def test_speed_ramp():
    """phi = phi0 + w0 t + dwdt t^2/2 = 0.5 + 3 * 2 - 0.25 * 4 = 5.5, w = 3 - 0.5 * 2 = 2, a = -0.5."""
    assert speed(2.0, w0=3.0, dwdt=-0.5, phi0=0.5) == (approx(5.5), approx(2.0), -0.5)


def test_speed_table_against_time():
    """w = L(t), phi = phi0 + int_0^t L, a = L'(t); int_0^t L = F(t) - F(0) = F(t) - 2 (hand table)."""
    assert speed(1.5, phi0=0.5, mode="table", table=TABLE) == (approx(0.5 - 0.125), approx(0.5), approx(3.0))
    assert speed(0.0, phi0=0.5, mode=1, table=TABLE) == (approx(0.5), approx(1.0), approx(-2.0))
    assert speed(6.0, phi0=0.5, mode=1, table=TABLE) == (approx(0.5 + 8.5), approx(2.0), 0.0)


def test_speed_table_that_starts_after_zero():
    """L: 1 at t = 0.5 to 4 at t = 2, held at 1 before: int_0^1 L = 0.5 * 1 + 0.5 * (1 + 2)/2 = 1.25,
    w(1) = 2, a = 2."""
    assert speed(1.0, phi0=0.25, mode="table", table="0.5 1; 2 4") == (approx(1.5), approx(2.0), approx(2.0))


def test_speed_fluctuation_against_mean_angle():
    """theta = w0 t = 2 * 0.75 = 1.5: w = w0 + L(1.5) = 2.5, phi = phi0 + theta + (F(1.5) - F(0))/w0
    = 0.5 + 1.5 - 0.125/2, a = w0 L'(1.5) = 6."""
    assert speed(0.75, w0=2.0, phi0=0.5, mode="table", table=TABLE, against="angle") == (
        approx(0.5 + 1.5 - 0.0625), approx(2.5), approx(6.0))


def test_speed_source_spec():
    """docs/ports.md: w0 = 100 rad/s, no ramp, phi0 = 0, mode ramp; a table against the mean angle needs
    dwdt = 0 and w0 != 0 (phi divides by w0)."""
    d = so.SPEED_SOURCE.defaults()
    assert d == {"w0": 100.0, "dwdt": 0.0, "phi0": 0.0, "mode": 0, "table": "", "against": 0, "periodic": 0}
    rule = "dwdt = 0 and w0 != 0 for a table against the mean angle w0 t"
    angle = dict(mode="table", table=TABLE, against="angle")
    for bad in (dict(dwdt=0.5), dict(dwdt=-0.5), dict(w0=0.0)):
        refused(so.SPEED_SOURCE, "dwdt", rule, **angle, **bad)
    for good in (dict(w0=1.0), dict(w0=-1.0), dict(w0=3.0)):
        so.SPEED_SOURCE.build(**angle, **good)
    so.SPEED_SOURCE.build(mode="table", table=TABLE, against="time", dwdt=0.5, w0=0.0)
    so.SPEED_SOURCE.build(mode="ramp", against="angle", dwdt=0.5, w0=0.0)
    refused(so.SPEED_SOURCE, "table", "at least two pairs", mode="table", table="")
    so.SPEED_SOURCE.build(mode="ramp", table="")
    so.SPEED_SOURCE.build(mode=0, table="0 1", w0=-5.0, dwdt=-1.0, phi0=-1.0)


# -- Load --------------------------------------------------------------------------------------
def test_load_by_hand():
    """T_load = 2, d_load = 0.5, w = 4: tau = -(2 + 2) = -4, P = 16 W; E_diss: 0.3 + 16 * 0.01."""
    K = so.LOAD_KERNEL
    P = K.prepare({"T_load": 2.0, "d_load": 0.5})
    S = K.initial(P)
    assert S == (0.0,)
    assert K.has_memory(P) is True  # E_diss is memory no integrator owns (the monolithic path commits it)
    y, z = K.evaluate(P, (0.3,), 0.0, (4.0,))
    assert y == (-4.0, 16.0, 0.3) and z == ()
    assert K.update(P, (0.3,), 0.0, 0.01, (4.0,), y, z) == (approx(0.46),)
    # a constant torque, not friction: it does not turn with the speed (docs/components.md)
    assert K.evaluate(P, (0.0,), 0.0, (-2.0,))[0][:2] == (-1.0, -2.0)


def test_load_spec():
    assert so.LOAD.defaults() == {"T_load": 0.0, "d_load": 0.0}
    lower_bound(so.LOAD, "d_load", False, "N.m.s/rad")
    so.LOAD.build(T_load=-1.0)
    with pytest.raises(ParameterError):
        so.LOAD.build(d_load=float("nan"))
