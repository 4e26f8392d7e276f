"""Where a co-simulation's contact onsets part from the event-located reference, and why: the
error budget that an early-return master (issue 27) works against.

    python scripts/onset_budget.py [--stop 0.2]

The driveline case of docs/convergence.md (T_amp = 1.5), run by the compiled engine (the FMU
co-simulation to the bit) at fixed steps, each sample recorded; each contact onset located after
the run by linear interpolation of x across b/2 between the two samples that bracket it, which is
what landing a step on the onset (early return) would give at best.  Against the event-located
monolithic reference (rtol 1e-12): the error of each onset in turn, and how many onsets from the
first agree within 1e-7 s.  The first onset follows free flight alone; every later one follows
the contacts before it, whose coupling error (the one-step-late torque across the mesh bond, first
order in the step: the bond residual) no landing of steps removes.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from systems.engines.monolithic import run_monolithic
from systems.engines.run import run
from systems.topologies import driveline

TOL = 1e-7  # s


def reference_onsets(res):
    return np.array([t for t, k in res.meta["event_log"] if k.startswith("mesh.") and k.endswith("_contact:up")])


def located_onsets(res, b):
    t, g = res.time, res["mesh.x"] - b / 2
    i = np.nonzero((g[:-1] < 0) & (g[1:] >= 0))[0]
    return t[i] + (t[i + 1] - t[i]) * (-g[i]) / (g[i + 1] - g[i])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stop", type=float, default=0.2)
    ap.add_argument("--steps", type=float, nargs="*", default=[2e-5, 1e-5, 5e-6, 2.5e-6, 1.25e-6])
    args = ap.parse_args(argv)
    system = driveline.build(stop=args.stop, T_amp=1.5)
    b = system.param("mesh", "b")
    t0 = time.perf_counter()
    ref = reference_onsets(run_monolithic(system, rtol=1e-12))
    print(f"reference: event-located monolithic, rtol 1e-12, {len(ref)} drive-flank onsets in {args.stop:g} s "
          f"({time.perf_counter() - t0:.1f} s); the first at {ref[0]:.9f} s" if len(ref) else "no onsets")
    print(f"\n{'step [s]':>9}  {'bond residual':>13}  onsets within {TOL:g} s   error of onset 1, 2, 3, 4, 5 [us]")
    for h in args.steps:
        s = driveline.build(stop=args.stop, T_amp=1.5, step=h)
        s.output_interval = h
        res = run(s, "compiled")
        on = located_onsets(res, b)
        n = min(len(on), len(ref))
        d = on[:n] - ref[:n]
        agree = int(np.argmax(np.abs(d) > TOL)) if np.any(np.abs(d) > TOL) else n
        worst = max((x["relative"] for x in res.meta.get("bonds", [])), default=float("nan"))
        print(f"{h:9.3g}  {worst:13.3g}  {agree:>4d} of {n:<4d}           "
              + ", ".join(f"{1e6 * x:+.3g}" for x in d[:5]))


if __name__ == "__main__":
    main()
