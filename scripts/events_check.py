"""The event-located reference on the default rattling driveline: do its impacts depend on the
solver's tolerance and step limit, and for how long is the trajectory predictable?

    python scripts/events_check.py                 # 2 s, the default horizon (several minutes)
    python scripts/events_check.py --stop 0.3

Runs the default driveline through run_monolithic at rtol 1e-10 (the base), 1e-8, 1e-12 and at
rtol 1e-10 with max_step 1e-5 s, and once without events.  For each run: the events per kind,
solver steps, rhs evaluations and wall time.  For each run against the base: the contact onsets
(both flanks) in order, the first that differs by more than 1e-7 s (or that the other run does
not have), and so the horizon up to which the two agree.  Nearby trajectories of rattle separate
exponentially: the growth of the onset differences between 1e-10 and 1e-12 gives an estimate of the
largest Lyapunov exponent (least squares of log |dt| over t, where 1e-13 < |dt| < 1e-4 s).
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np


from systems.engines.monolithic import run_monolithic
from systems.topologies import driveline

TOL = 1e-7  # s, the agreement asked of the onset times (issue #10)
RUNS = {"rtol 1e-10": {}, "rtol 1e-8": {"rtol": 1e-8}, "rtol 1e-12": {"rtol": 1e-12},
        "max_step 1e-5": {"max_step": 1e-5}}


def onsets(res):
    return np.array([t for t, k in res.meta["event_log"] if k.startswith("mesh.") and k.endswith("_contact:up")])


def agreement(a, b, tol=TOL):
    """(onsets that agree from the first on, time of the last of them, largest difference among them)."""
    n = min(len(a), len(b))
    d = np.abs(a[:n] - b[:n])
    bad = np.nonzero(d > tol)[0]
    m = int(bad[0]) if len(bad) else n
    return m, (float(a[m - 1]) if m else 0.0), (float(d[:m].max()) if m else 0.0)


def lyapunov(a, b):
    n = min(len(a), len(b))
    d = np.abs(a[:n] - b[:n])
    keep = (d > 1e-13) & (d < 1e-4)
    if keep.sum() < 3:
        return math.nan
    return float(np.polyfit(a[:n][keep], np.log(d[keep]), 1)[0])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop", type=float, default=2.0)
    ap.add_argument("--skip", nargs="*", default=[], help="run names to leave out")
    args = ap.parse_args(argv)
    system = driveline.build(stop=args.stop)
    t0 = time.perf_counter()
    plain = run_monolithic(system, events=False)
    wall_plain = time.perf_counter() - t0
    print(f"default driveline, {args.stop:g} s")
    print(f"{'without events':16s} steps {plain.meta['solver_steps']:8d}  rhs {plain.meta['rhs_evaluations']:9d}  "
          f"wall {wall_plain:7.1f} s  (max_step 10 x step)")
    results = {}
    for name, kw in RUNS.items():
        if name in args.skip:
            continue
        t0 = time.perf_counter()
        r = run_monolithic(system, **kw)
        wall = time.perf_counter() - t0
        results[name] = r
        m = r.meta
        print(f"{name:16s} steps {m['solver_steps']:8d}  rhs {m['rhs_evaluations']:9d}  wall {wall:7.1f} s  "
              f"events {m['event_count']}  switch evaluations {m['switch_evaluations']}")
        for kind, n in sorted(m["events"].items()):
            print(f"    {kind:32s} {n}")
    base = onsets(results["rtol 1e-10"])
    print(f"\nonsets in the base run: {len(base)} (first at {base[0]:.9f} s)" if len(base) else "no onsets")
    for name, r in results.items():
        if name == "rtol 1e-10":
            continue
        other = onsets(r)
        m, t_last, worst = agreement(base, other)
        print(f"base vs {name:14s}: {len(base)} / {len(other)} onsets; the first {m} agree within {TOL:g} s "
              f"(largest difference {worst:.2e} s), up to t = {t_last:.4f} s")
    if "rtol 1e-12" in results:
        lam = lyapunov(base, onsets(results["rtol 1e-12"]))
        print(f"separation of the onsets, rtol 1e-10 vs 1e-12: growth rate {lam:.0f} 1/s "
              f"(doubling in {math.log(2) / lam * 1e3:.2f} ms)")


if __name__ == "__main__":
    main()
