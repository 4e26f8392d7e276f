"""The table lookup (components.sources.table_segment) finds the very segment plain bisection finds,
for even and uneven tables, at the knots, between them, outside them and for NaN/inf, interpreted
and compiled: a table's values are the same to the bit, however the segment is found."""
from __future__ import annotations

import bisect
import math

import numpy as np
import pytest

from components.jit import compiled
from components.sources import prepare_table, table_segment, table_value


def bisection(xs, x):
    """The reference from the standard library: the largest i in [0, n-2] with xs[i] <= x (0 if none,
    or for NaN)."""
    if x != x:
        return 0
    return min(max(bisect.bisect_right(list(xs), x) - 1, 0), len(xs) - 2)


def tables():
    rng = np.random.default_rng(7)
    even = np.linspace(0.0, 0.05, 1001)
    uneven = np.cumsum(rng.exponential(1.0, 300) ** 3) + 0.5          # spacings over six decades
    clustered = np.concatenate([np.linspace(0, 1e-3, 500), np.linspace(1.0, 2.0, 3)])  # all at one end
    for xs in (even, uneven, clustered, np.array([0.0, 1.0]), np.array([0.0, 1.0, 5.0])):
        yield xs, rng.normal(size=xs.size)


@pytest.mark.parametrize("k", range(5))
def test_the_segment_is_the_bisections(k):
    xs, vs = list(tables())[k]
    text = "; ".join(f"{a!r} {b!r}" for a, b in zip(xs.tolist(), vs.tolist()))
    T = prepare_table(text, 0)
    Tc = (np.asarray(T[0]), np.asarray(T[1]), np.asarray(T[2])) + T[3:]
    rng = np.random.default_rng(k)
    span = xs[-1] - xs[0]
    probes = list(xs) + list(rng.uniform(xs[0] - 0.1 * span, xs[-1] + 0.1 * span, 2000))
    probes += [math.nextafter(x, math.inf) for x in xs] + [math.nextafter(x, -math.inf) for x in xs]
    probes += [math.inf, -math.inf, 0.5 * (xs[0] + xs[-1])]
    segment, value = compiled(table_segment), compiled(table_value)
    for x in probes:
        i, _ = table_segment(T, x)
        assert i == bisection(xs, x), (k, x)
        assert segment(Tc, x)[0] == i
        assert value(Tc, x) == table_value(T, x) or (math.isnan(x))
    assert table_segment(T, math.nan)[0] == 0


@pytest.mark.parametrize("periodic", [0, 1])
@pytest.mark.parametrize("k", range(5))
def test_one_lookup_gives_the_three_lookups_numbers_to_the_bit(k, periodic):
    """table_lookup (one search, for a measured speed's w, a and phi) against table_value,
    table_slope and table_integral called apart, interpreted and compiled, at the knots, next to
    them, outside the table, several periods away and at a period's edges."""
    from components.sources import table_integral, table_lookup, table_slope

    xs, vs = list(tables())[k]
    text = "; ".join(f"{a!r} {b!r}" for a, b in zip(xs.tolist(), vs.tolist()))
    T = prepare_table(text, periodic)
    Tc = (np.asarray(T[0]), np.asarray(T[1]), np.asarray(T[2])) + T[3:]
    rng = np.random.default_rng(10 + k)
    span = xs[-1] - xs[0]
    probes = list(xs) + list(rng.uniform(xs[0] - 3.3 * span, xs[-1] + 3.3 * span, 3000))
    probes += [math.nextafter(x, d) for x in xs for d in (math.inf, -math.inf)]
    probes += [xs[0] + j * span + e for j in (-2, -1, 1, 2, 7) for e in (0.0, 1e-15 * span, -1e-15 * span)]
    one = compiled(table_lookup)
    for x in probes:
        want = (table_value(T, x), table_slope(T, x), table_integral(T, x))
        got = table_lookup(T, x)
        assert [g.hex() for g in map(float, got)] == [w.hex() for w in map(float, want)], (k, periodic, x)
        assert [float(g).hex() for g in one(Tc, x)] == [w.hex() for w in map(float, want)], (k, periodic, x)
