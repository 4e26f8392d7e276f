"""The early-return master (systems.engines.early) on the driveline case of docs/convergence.md
(T_amp = 1.5): its contact onsets against the event-located monolithic reference (rtol 1e-12), for
a base step and several contact steps, beside the fixed-step master at the default step; with the
steps each took and its wall time as a ratio to the fixed-step run's, measured in the same run.

    python scripts/early_return_check.py [--stop 0.2] [--base 2e-5] [--contact 5e-6 1e-6 2.5e-7]

Needs the FMI 3.0 native FMUs: python -m components.fmi.build --native --fmi3.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from onset_budget import located_onsets, reference_onsets  # the same locators, beside this script

from systems.engines.early import run_early
from systems.engines.monolithic import run_monolithic
from systems.topologies import driveline

REPO = Path(__file__).resolve().parents[1]
TOL = 1e-7


def agreement(on, ref):
    n = min(len(on), len(ref))
    d = on[:n] - ref[:n]
    m = int(np.argmax(np.abs(d) > TOL)) if np.any(np.abs(d) > TOL) else n
    return m, n, d


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stop", type=float, default=0.2)
    ap.add_argument("--base", type=float, default=2e-5)
    ap.add_argument("--contact", type=float, nargs="*", default=[5e-6, 1e-6, 2.5e-7])
    ap.add_argument("--fmus", type=Path, default=REPO / "fmus" / "native-fmi3")
    args = ap.parse_args(argv)
    ref_system = driveline.build(stop=args.stop, T_amp=1.5)
    b = ref_system.param("mesh", "b")
    ref = reference_onsets(run_monolithic(ref_system, rtol=1e-12))
    print(f"reference: {len(ref)} drive-flank onsets in {args.stop:g} s (event-located monolithic, rtol 1e-12)")
    runs = [("fixed 5e-06", dict(step=5e-6), dict(early=False))]
    runs += [(f"early {args.base:g}, contact {c:g}", dict(step=args.base), dict(early=True, contact_step=c))
             for c in args.contact]
    base_wall = None
    print(f"\n{'master':32s} {'steps':>7s} {'wall':>7s} {'ratio':>6s}  onsets within {TOL:g} s   "
          "error of onsets 1..5 [us]")
    for label, build, kw in runs:
        s = driveline.build(stop=args.stop, T_amp=1.5, **build)
        s.record = ["mesh.x", "mesh.side"]
        t0 = time.perf_counter()
        run = run_early(s, args.fmus, **kw)
        wall = time.perf_counter() - t0
        base_wall = base_wall or wall
        on = np.array(run.onsets["mesh"]) if kw.get("early") else located_onsets(run, b)
        m, n, d = agreement(on, ref)
        print(f"{label:32s} {run.steps:7d} {wall:6.2f}s {wall / base_wall:6.2f}  {m:>4d} of {n:<4d}           "
              + ", ".join(f"{1e6 * x:+.3g}" for x in d[:5]))


if __name__ == "__main__":
    main()
