"""Sources and loads.

TorqueSource   one of three laws (`mode`):
               harmonics  tau(t) = tau0 + sum_k A_k sin(2 pi f_k t + p_k); seed 004's idle
                          engine torque Tm = 2 + 0.5 sin(2 pi 25 t) N.m is the default;
               orders     an engine-order model, tau = tau0 + sum_k A_k sin(n_k theta + p_k), with
                          theta = speed t (against time: orders at a given speed) or the driven
                          flange's angle phi (against angle); seed 004's Tm is order 2 of 750 rpm;
               table      a measured torque, interpolated linearly in a table against time or
                          against the angle phi, periodic or held at its ends.
SpeedSource    imposes phi(t), w(t) on a flange, exactly (a kinematic driver that takes the
               place of an inertia), and reports the torque it must deliver, -(sum of the
               torques the connected elements apply to it).  Seed 003 drives its inputs by
               speed and sweeps 1000..6000 rpm.  `mode` ramp: w = w0 + dwdt t; table: a measured
               speed, w(t) from a table against time (phi its exact integral), or a speed
               fluctuation dw(theta) against the mean angle theta = w0 t, w = w0 + dw(theta),
               phi = phi0 + theta + (1/w0) int_0^theta dw (exact, for dwdt = 0).
Load           tau = -(T_load + d_load w): a constant resisting torque and a
               viscous drag, applied to the inertia it is connected to; it absorbs the power
               P = -tau w and reports the energy absorbed, E_diss, P held over each step.
"""
from __future__ import annotations

import functools
import math

from .interfaces import NODE_TORQUES, node_torque_inputs
from .kernel import Kernel, inlined, kernel
from .ports import BlockSpec, inp, out, param, rule

TWO_PI = 2.0 * math.pi
TORQUE_INPUTS = NODE_TORQUES


# -- tables: x strictly increasing, linear between the points -----------------------------------------
HARMONIC, ORDERS, TABLE = 0, 1, 2  # TorqueSource modes
RAMP = 0  # SpeedSource mode (TABLE = 1 there: see SPEED_MODES)
AGAINST = {"time": 0, "angle": 1}
PERIODIC = {"no": 0, "yes": 1}


@functools.lru_cache(maxsize=8)
def parse_pairs(text):
    """'x0 v0; x1 v1; ...' (pairs split by ';' or new lines, x and v by a comma or spaces) ->
    (xs, vs) as tuples of floats; ValueError if it is not pairs of numbers.  Remembered for the
    last few texts: a measured table of 10^6 points is read once, not by every check and prepare."""
    xs, vs = [], []
    for row in text.replace("\n", ";").split(";"):
        parts = row.replace(",", " ").split()
        if not parts:
            continue
        if len(parts) != 2:
            raise ValueError(f"{row.strip()!r} is not a pair 'x v'")
        xs.append(float(parts[0]))
        vs.append(float(parts[1]))
    return tuple(xs), tuple(vs)


def table_problem(text):
    """Why a table string is unusable, or None."""
    try:
        xs, vs = parse_pairs(text)
    except ValueError as e:
        return f"pairs 'x v; x v; ...' of numbers ({e})"
    if len(xs) < 2:
        return "at least two pairs 'x v; x v; ...'"
    for i in range(len(xs)):  # plain loops: the native build translates this check (docs/native.md)
        if not (math.isfinite(xs[i]) and math.isfinite(vs[i])):
            return "finite numbers"
    for i in range(len(xs) - 1):
        if xs[i + 1] <= xs[i]:
            return "x strictly increasing"
    return None


def prepare_table(text, periodic):
    """T = (xs, vs, cumulative integral at the points, periodic, x0, period)."""
    xs, vs = parse_pairs(text)
    cum = [0.0]
    for i in range(len(xs) - 1):
        cum.append(cum[-1] + 0.5 * (vs[i] + vs[i + 1]) * (xs[i + 1] - xs[i]))  # exact for the linear interpolant
    return (xs, vs, tuple(cum), int(periodic), xs[0], xs[-1] - xs[0])


# the table of a block that has none: a placeholder of the same type (numba types a tuple by its
# items), made by the same function so that it cannot differ in type; its values are never read
NO_TABLE = prepare_table("0 0; 1 0", PERIODIC["no"])


@inlined
@kernel
def table_segment(T, x):
    """(i, x in the table's range) with xs[i] <= x <= xs[i+1]: periodic tables wrap x into
    [x0, x0 + period), others clamp to the first or last segment.  i is the largest index in
    [0, n-2] with xs[i] <= x (0 if there is none): found from the index x would have in an evenly
    spaced table, by a galloping search out from it, then bisection.  A trace sampled at a fixed
    rate is found at once, O(1) per lookup whatever its length; any table in O(log n)."""
    xs, periodic, x0, period = T[0], T[3], T[4], T[5]
    n = len(xs)
    if periodic:
        x = x - period * math.floor((x - x0) / period)
    f = (x - x0) / period * (n - 1)
    g = 0
    if f >= n - 2:  # also +inf; NaN fails both tests and starts at 0
        g = n - 2
    elif f > 0.0:
        g = int(f)
    step = 1
    if xs[g] > x:  # gallop down to a bracket xs[lo] <= x < xs[hi] (or lo = 0)
        hi, lo = g, g - 1 if g > 0 else 0
        while lo > 0 and xs[lo] > x:
            hi = lo
            step *= 2
            lo = hi - step if hi > step else 0
    else:  # gallop up to a bracket (or hi = n - 1)
        lo, hi = g, g + 1
        while hi < n - 1 and xs[hi] <= x:
            lo = hi
            step *= 2
            hi = lo + step if lo + step < n - 1 else n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo, x


@inlined
@kernel
def segment_interpolant(T, i, x):
    """On segment i at x (xs[i] <= x <= xs[i+1]): the linear interpolant's value, its slope, and
    its integral from xs[i] to x.  The table's equations, once: every lookup below takes them
    from here."""
    xs, vs = T[0], T[1]
    d = x - xs[i]
    slope = (vs[i + 1] - vs[i]) / (xs[i + 1] - xs[i])
    return vs[i] + d * (vs[i + 1] - vs[i]) / (xs[i + 1] - xs[i]), slope, d * (vs[i] + 0.5 * slope * d)


@inlined
@kernel
def held_ends(T, x):
    """(value, slope, integral from x0) of a non-periodic table at or beyond its ends: the end
    values held, so the slope is 0 beyond an end and the end segment's own on it."""
    xs, vs, cum, x0 = T[0], T[1], T[2], T[4]
    n = len(xs)
    if x <= xs[0]:
        return vs[0], segment_interpolant(T, 0, x)[1] if x == xs[0] else 0.0, vs[0] * (x - x0)
    return vs[n - 1], segment_interpolant(T, n - 2, x)[1] if x == xs[n - 1] else 0.0, \
        cum[n - 1] + vs[n - 1] * (x - xs[n - 1])


@inlined
@kernel
def table_value(T, x):
    """The linear interpolant at x; held at the end values outside a non-periodic table."""
    xs = T[0]
    if not T[3] and (x <= xs[0] or x >= xs[len(xs) - 1]):
        return held_ends(T, x)[0]
    i, x = table_segment(T, x)
    return segment_interpolant(T, i, x)[0]


@inlined
@kernel
def table_slope(T, x):
    """d value / dx of the interpolant (0 beyond a non-periodic table's ends)."""
    xs = T[0]
    if not T[3] and (x <= xs[0] or x >= xs[len(xs) - 1]):
        return held_ends(T, x)[1]
    i, x = table_segment(T, x)
    return segment_interpolant(T, i, x)[1]


@inlined
@kernel
def table_integral(T, x):
    """int_{x0}^{x} of the interpolant (whole periods of a periodic table, the held end values of
    another), exact for the piecewise-linear function."""
    xs, cum, periodic, x0, period = T[0], T[2], T[3], T[4], T[5]
    n = len(xs)
    whole = 0.0
    if periodic:
        k = math.floor((x - x0) / period)
        whole = k * cum[n - 1]
        x = x - k * period
    elif x <= x0 or x >= xs[n - 1]:
        return held_ends(T, x)[2]
    i, x = table_segment(T, x)
    return whole + cum[i] + segment_interpolant(T, i, x)[2]


@kernel
def table_integral_apart(T, x):
    """table_integral, compiled as a function of its own and called (not @inlined): the lookup
    below needs it only where rounding moved a periodic x, and an inlined copy of its search
    there made the speed source's compile five times as long."""
    return table_integral(T, x)


@inlined
@kernel
def table_lookup(T, x):
    """(table_value, table_slope, table_integral) at x, the same three numbers to the bit, from
    one search of the table where the three would search it two or three times: a measured speed
    needs all three every step (w, its derivative a, its integral phi).  Where rounding leaves a
    periodic x outside its period after the wrap, the integral is table_integral's own.  One copy
    of the search only: every inlined copy costs the compile of each block that looks up
    (seconds apiece)."""
    xs, cum, periodic, x0, period = T[0], T[2], T[3], T[4], T[5]
    n = len(xs)
    if not periodic and (x <= xs[0] or x >= xs[n - 1]):
        return held_ends(T, x)
    i, xw = table_segment(T, x)  # periodic: xw = x - k period, as table_integral wraps it
    value, slope, part = segment_interpolant(T, i, xw)
    whole = 0.0
    if periodic:
        if not 0.0 <= xw - x0 < period:  # floor((xw - x0) / period) != 0 exactly then: its own wrap
            return value, slope, table_integral_apart(T, x)
        whole = math.floor((x - x0) / period) * cum[n - 1]
    return value, slope, whole + cum[i] + part


def parse_orders(text):
    """'n A p; n A p; ...' (order, amplitude N.m, phase rad) -> flat tuple (n1, A1, p1, ...)."""
    out = []
    for row in text.replace("\n", ";").split(";"):
        parts = row.replace(",", " ").split()
        if not parts:
            continue
        if len(parts) not in (2, 3):
            raise ValueError(f"{row.strip()!r} is not 'order amplitude [phase]'")
        out += [float(parts[0]), float(parts[1]), float(parts[2]) if len(parts) == 3 else 0.0]
    return tuple(out)


# -- TorqueSource -----------------------------------------------------------------------------
def torque_prepare(p):
    """P = (harmonics, mode, against, theta rate, orders (n, A, p, ...), table)."""
    harmonics = (p["tau0"],) + tuple(x for k in (1, 2, 3) for x in (p[f"A{k}"], TWO_PI * p[f"f{k}"], p[f"p{k}"]))
    mode = int(p["mode"])
    orders = parse_orders(p["orders"] if mode == ORDERS else "0 0 0")  # a placeholder of the same type
    table = prepare_table(p["table"], p["periodic"]) if mode == TABLE else NO_TABLE
    return (harmonics, mode, int(p["against"]), p["speed"], orders, table)


@kernel
def harmonic_torque(P, t):
    tau0, A1, om1, p1, A2, om2, p2, A3, om3, p3 = P
    tau = tau0
    if A1 != 0.0:
        tau += A1 * math.sin(om1 * t + p1)
    if A2 != 0.0:
        tau += A2 * math.sin(om2 * t + p2)
    if A3 != 0.0:
        tau += A3 * math.sin(om3 * t + p3)
    return tau


@kernel
def order_torque(tau0, orders, theta):
    """tau0 + sum_k A_k sin(n_k theta + p_k): orders = (n1, A1, p1, n2, A2, p2, ...)."""
    tau = tau0
    for k in range(len(orders) // 3):
        tau += orders[3 * k + 1] * math.sin(orders[3 * k] * theta + orders[3 * k + 2])
    return tau


@kernel
def torque_evaluate(P, S, t, u):
    mode = P[1]
    if mode == HARMONIC:
        return (harmonic_torque(P[0], t),), ()
    x = t if P[2] == 0 else u[0]  # against time, or against the angle phi of the driven flange
    if mode == ORDERS:
        theta = P[3] * t if P[2] == 0 else x
        return (order_torque(P[0][0], P[4], theta),), ()
    return (table_value(P[5], x),), ()


# -- SpeedSource ------------------------------------------------------------------------------
def speed_prepare(p):
    """P = ((w0, dwdt, phi0), mode, against, table, the table's integral at the start)."""
    mode = int(p["mode"])
    table = NO_TABLE if mode == RAMP else prepare_table(p["table"], p["periodic"])
    return ((p["w0"], p["dwdt"], p["phi0"]), mode, int(p["against"]), table, table_integral(table, 0.0))


@kernel
def speed_evaluate(P, S, t, u):
    tau = -(u[0] + u[1] + u[2] + u[3] + u[4] + u[5])
    if P[1] == RAMP:
        w0, dwdt, phi0 = P[0]
        phi = phi0 + w0 * t + 0.5 * dwdt * t * t
        return (phi, w0 + dwdt * t, dwdt, tau), ()
    w0, phi0, T, I0 = P[0][0], P[0][2], P[3], P[4]
    if P[2] == 0:  # w(t) measured against time; phi its integral
        w, a, integral = table_lookup(T, t)
        return (phi0 + integral - I0, w, a, tau), ()
    theta = w0 * t  # a fluctuation dw(theta) about the mean angle (dwdt = 0: a cross-check)
    dw, slope, integral = table_lookup(T, theta)
    phi = phi0 + theta + (integral - I0) / w0
    return (phi, w0 + dw, slope * w0, tau), ()


# -- Load -------------------------------------------------------------------------------------
def load_prepare(p):
    return (p["T_load"], p["d_load"])


@kernel
def load_evaluate(P, S, t, u):
    T_load, d_load = P
    tau = -(T_load + d_load * u[0])
    P_abs = -tau * u[0]
    return (tau, P_abs, S[0]), ()


@kernel
def load_update(P, S, t, h, u, y, z):
    return (S[0] + y[1] * h,)


def load_initial(P):
    return (0.0,)  # the energy the load has taken


def load_has_memory(P):
    return True


# where the data of a length of its own sits in P: a table's xs, vs and cumulative integral, the orders
TABLE_DATA = (0, 1, 2)
TORQUE_ORDERS, TORQUE_TABLE, SPEED_TABLE = 4, 5, 3
TORQUE_KERNEL = Kernel(prepare=torque_prepare, evaluate=torque_evaluate, outputs=("tau",),
                       arrays=((TORQUE_ORDERS,),) + tuple((TORQUE_TABLE, i) for i in TABLE_DATA))
SPEED_KERNEL = Kernel(prepare=speed_prepare, evaluate=speed_evaluate, outputs=("phi", "w", "a", "tau"),
                      arrays=tuple((SPEED_TABLE, i) for i in TABLE_DATA))
LOAD_KERNEL = Kernel(prepare=load_prepare, evaluate=load_evaluate, initial=load_initial, update=load_update,
                     has_memory=load_has_memory, outputs=("tau", "P", "E_diss"), memory=("E_diss",))

HARMONICS = []
for _k, (_A, _f) in enumerate(((0.5, 25.0), (0.0, 50.0), (0.0, 75.0)), start=1):
    HARMONICS += [
        param(f"A{_k}", "N.m", f"Amplitude of harmonic {_k}", _A),
        param(f"f{_k}", "Hz", f"Frequency of harmonic {_k}", _f, min=0.0),
        param(f"p{_k}", "rad", f"Phase of harmonic {_k}", 0.0),
    ]

TABLE_PARAMS = [
    param("table", "", "mode table: pairs 'x v; x v; ...' in SI (x: s against time, rad against angle), linear "
          "between them; x strictly increasing", "", type="String"),
    param("against", "1", "x of the table (and of the orders): 'time' (0) or 'angle' (1)", 0, options=AGAINST),
    param("periodic", "1", "'no' (0): the end values hold outside the table; 'yes' (1): it repeats with period "
          "x_last - x_first", 0, options=PERIODIC),
]


def _table_rule(modes):
    def check(p):
        if int(p["mode"]) == modes:
            why = table_problem(p["table"])
            if why:
                return ("table",), why
        return None
    check.names, check.text = ("table",), "a table of pairs"
    return check


def _orders_rule(p):
    if int(p["mode"]) != ORDERS:
        return None
    try:
        orders = parse_orders(p["orders"])
    except ValueError as e:
        return ("orders",), f"triples 'order amplitude phase; ...' ({e})"
    finite = len(orders) > 0
    for v in orders:
        finite = finite and math.isfinite(v)
    if not finite:
        return ("orders",), "at least one 'order amplitude [phase]' of finite numbers"
    return None


_orders_rule.names, _orders_rule.text = ("orders",), "orders"

# -- what a continuation and the linearisation take of a source (BlockSpec) -----------------------
def torque_continuation(params, end, T):
    """Each harmonic's phase at the end T of the run, p_k + 2 pi f_k T, so that the next point's
    excitation goes on without a jump although its clock starts at 0."""
    return {f"p{k}": math.fmod(float(params[f"p{k}"]) + TWO_PI * float(params[f"f{k}"]) * T, TWO_PI)
            for k in (1, 2, 3)}


def torque_mean(name, p):
    return dict(p, A1=0.0, A2=0.0, A3=0.0), f"{name}: mean torque tau0 = {p['tau0']:.6g} N.m"


def speed_continuation(params, end, T):
    return {"phi0": float(end["phi"])}  # the angle goes on; the speed is the next point's own


def speed_at(params, T):
    return float(params["w0"]) + float(params["dwdt"]) * T


TORQUE_MODES = {"harmonics": HARMONIC, "orders": ORDERS, "table": TABLE}
SPEED_MODES = {"ramp": RAMP, "table": 1}

TORQUE_SOURCE = BlockSpec(
    name="TorqueSource",
    description="Torque with a mean and up to three harmonics (default: seed 004 idle engine, 2 + 0.5 sin(2 pi 25 t) N.m), "
                "an engine-order model, or a measured table against time or angle",
    variables=[
        param("tau0", "N.m", "Mean torque (modes harmonics and orders)", 2.0),
        *HARMONICS,
        param("mode", "1", "'harmonics' (0), 'orders' (1): tau0 + sum A sin(n theta + p), theta = speed t or phi; "
              "'table' (2): the table's torque", 0, options=TORQUE_MODES),
        param("speed", "rad/s", "mode orders against time: the engine speed the orders are of", 78.53981633974483,
              min=0.0),
        param("orders", "", "mode orders: 'n A p; n A p; ...' order n (per revolution), amplitude A N.m, phase p rad "
              "(seed 004: '2 0.5 0' at 750 rpm)", "2 0.5 0", type="String"),
        *TABLE_PARAMS,
        inp("phi", "rad", "Angle of the driven flange (modes orders and table against angle)"),
        out("tau", "N.m", "Torque applied to the connected inertia", depends=("phi",)),
    ],
    kernel=TORQUE_KERNEL,
    continuation=torque_continuation,
    mean=torque_mean,
    tables={"table": "N.m"},
    stop_time=1.0,
    step_size=1e-4,
    cross_checks=(_table_rule(TABLE), _orders_rule),
)

SPEED_SOURCE = BlockSpec(
    name="SpeedSource",
    description="Imposed rotation w = w0 + dwdt t, or a measured speed from a table (kinematic driver); reports "
                "the torque it delivers",
    variables=[
        param("w0", "rad/s", "Speed at t = 0 (mode ramp); mean speed (mode table against angle)", 100.0),
        param("dwdt", "rad/s2", "Speed ramp rate (mode ramp)", 0.0),
        param("phi0", "rad", "Angle at t = 0", 0.0),
        param("mode", "1", "'ramp' (0): w0 + dwdt t; 'table' (1): w(t) against time, or w0 + dw(theta) against the "
              "mean angle theta = w0 t", 0, options=SPEED_MODES),
        *TABLE_PARAMS,
        *node_torque_inputs("driven flange"),
        out("phi", "rad", "Imposed angle", depends=()),
        out("w", "rad/s", "Imposed speed", depends=()),
        out("a", "rad/s2", "Imposed acceleration", depends=()),
        out("tau", "N.m", "Torque the source delivers to hold the speed"),
    ],
    kernel=SPEED_KERNEL,
    node=("phi", "w", TORQUE_INPUTS),
    continuation=speed_continuation,
    continued=("phi",),
    drive_speed=speed_at,
    tables={"table": "rad/s"},  # against angle: the fluctuation dw about w0, also in rad/s
    cross_checks=(_table_rule(1), rule(("dwdt", "w0", "mode", "against"),
                                       lambda p: not (p["mode"] == 1 and p["against"] == 1)
                                       or (p["dwdt"] == 0.0 and p["w0"] != 0.0),
                                       "dwdt = 0 and w0 != 0 for a table against the mean angle w0 t")),
)

LOAD = BlockSpec(
    name="Load",
    description="Constant resisting torque plus viscous drag, tau = -(T_load + d_load w)",
    variables=[
        param("T_load", "N.m", "Constant resisting torque", 0.0),
        param("d_load", "N.m.s/rad", "Viscous drag coefficient", 0.0, min=0.0),
        inp("w", "rad/s", "Speed of the loaded inertia"),
        out("tau", "N.m", "Torque applied to the loaded inertia"),
        out("P", "W", "Power absorbed by the load, -tau w"),
        out("E_diss", "J", "Energy absorbed by the load since the start (P held over each step)", depends=()),
    ],
    kernel=LOAD_KERNEL,
    bonds=(("tau", "w"),),
)
