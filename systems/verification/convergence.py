"""Error of the co-simulation against the monolithic reference as the communication step shrinks,
in the default idle-rattle driveline (the gear flies inside the backlash and hits the flanks):
scripts/convergence.py prints it, tests/verification/test_convergence.py checks its orders."""
from __future__ import annotations

import math

from systems.engines import run as engines
from systems.engines.monolithic import run_monolithic
from systems.topologies import driveline
from systems.analysis.metrics import rms


def fitted_order(steps, errors):
    """Least-squares slope of log(error) over log(step), over the pairs with a positive error
    (an error of exactly 0, e.g. a bond residual of a run without contact, has no logarithm);
    nan with fewer than two distinct steps left."""
    pairs = [(h, e) for h, e in zip(steps, errors) if h > 0 and e > 0 and math.isfinite(e)]
    lx = [math.log(h) for h, _ in pairs]
    ly = [math.log(e) for _, e in pairs]
    n = len(pairs)
    if n < 2:
        return math.nan
    mx, my = sum(lx) / n, sum(ly) / n
    sxx = sum((a - mx) ** 2 for a in lx)
    if sxx == 0.0:
        return math.nan
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx


def local_order(e_coarse, e_fine, ratio=2.0):
    """log(e(h)/e(h/ratio)) / log(ratio); nan where either error is not positive."""
    if not (e_coarse > 0 and e_fine > 0):
        return math.nan
    return math.log(e_coarse / e_fine) / math.log(ratio)


def table(window, steps, fmu_dir, engine="fmu", max_step=5e-6, **overrides):
    """(share of the reference's time with the teeth separated, [(step, rms error of the DTE,
    rms error of the gear speed, largest bond energy residual)]) for a driveline run of `window` s.
    engine: the co-simulation that runs the FMUs: "fmu" (our master's loop in C) by default, or
    "fmpy" (the same master in Python, the same numbers bit for bit, a few times slower).
    max_step: the reference's largest step (None: the solver's own; on the default 0.03 s case
    the two references differ by 7e-16 m of DTE, and max_step = 5e-6 costs 16 times the time)."""
    system = driveline.build(stop=window, **overrides)
    ref = run_monolithic(system, rtol=1e-12, **({"max_step": max_step} if max_step else {}))
    b = system.param("mesh", "b")
    separated = float(((abs(ref["mesh.x"]) < b / 2)).mean())
    rows = []
    for h in steps:
        res = engines.run(driveline.build(stop=window, step=h, **overrides), engine, fmu_dir=fmu_dir)
        e_x = rms(res["mesh.x"] - ref["mesh.x"])
        e_w = rms(res["gear.w"] - ref["gear.w"])
        resid = max(abs(bd["residual_J"]) for bd in res.meta["bonds"])
        rows.append((h, e_x, e_w, resid))
    return separated, rows
