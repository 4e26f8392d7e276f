"""The early-return master (systems.engines.early) on the driveline case of docs/convergence.md
(T_amp = 1.5): its contact onsets against the event-located monolithic reference (rtol 1e-12), for
pairs of a base step and a contact step, beside the fixed-step master at the default step; with the
steps each took and its wall time as a ratio to the fixed-step run's, measured in the same run.
The default window is the case's predictable horizon (0.07 s, docs/convergence.md), over which
issue 27 asks every onset within 1e-7 s.

    python scripts/early_return_check.py [--stop 0.07] [--runs BASE:CONTACT ...]
    python scripts/early_return_check.py --phases     # where the error of the later onsets comes from

--phases: base 2e-5 s, contact 2.5e-7 s, with steps of at most 1.25e-6 s in one phase of the run
at a time (the flight before the first contact, the first contact with 0.6 ms either side of it,
the flight after it), to find which phase's coupling error moves the later onsets.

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
    ap.add_argument("--stop", type=float, default=0.07)
    ap.add_argument("--runs", nargs="*", default=["2e-5:5e-6", "2e-5:1e-6", "2e-5:2.5e-7", "5e-6:2.5e-7",
                                                  "2.5e-6:2.5e-7", "1.25e-6:5e-7"],
                    help="base step:contact step pairs of the early master")
    ap.add_argument("--phases", action="store_true", help="refine one phase of the run at a time (above)")
    ap.add_argument("--fmus", type=Path, default=REPO / "fmus" / "native-fmi3")
    args = ap.parse_args(argv)
    ref_system = driveline.build(stop=args.stop, T_amp=1.5)
    b = ref_system.param("mesh", "b")
    mono = run_monolithic(ref_system, rtol=1e-12)
    ref = reference_onsets(mono)
    if args.phases:
        return phases(args, mono, ref)
    print(f"reference: {len(ref)} drive-flank onsets in {args.stop:g} s (event-located monolithic, rtol 1e-12)")
    runs = [("fixed 5e-06", dict(step=5e-6), dict(early=False))]
    for pair in args.runs:
        base, contact = (float(x) for x in pair.split(":"))
        runs.append((f"early {base:g}, contact {contact:g}", dict(step=base), dict(early=True, contact_step=contact)))
    base_wall = None
    print(f"\n{'master':32s} {'steps':>7s} {'wall':>7s} {'ratio':>6s}  onsets within {TOL:g} s   "
          "error of onsets 1..5 [us]")
    for label, build, kw in runs:
        s = driveline.build(stop=args.stop, T_amp=1.5, **build)
        s.record = ["mesh.x", "mesh.side"]
        s.output_interval = s.step  # the fixed run's onsets are located between its samples
        t0 = time.perf_counter()
        res = run_early(s, args.fmus, **kw)
        wall = time.perf_counter() - t0
        base_wall = base_wall or wall
        on = np.array(res.meta["onsets"]["mesh"]) if kw.get("early") else located_onsets(res, b)
        m, n, d = agreement(on, ref)
        print(f"{label:32s} {res.meta['steps']:7d} {wall:6.2f}s {wall / base_wall:6.2f}  {m:>4d} of {n:<4d}           "
              + ", ".join(f"{1e6 * x:+.3g}" for x in d[:5]))


def phases(args, mono, ref, fine=1.25e-6):
    ends = [t for t, k in mono.meta["event_log"] if k == "mesh.drive_contact:down"]
    a, c, T = ref[0] - 6e-4, ends[0] + 6e-4, args.stop
    print(f"reference: onsets at {', '.join(f'{x:.6f}' for x in ref)} s, the first contact ends at {ends[0]:.6f} s")
    print(f"base 2e-5 s, contact 2.5e-7 s; steps of at most {fine:g} s in:\n")
    for label, windows in [("nothing", []), ("the first flight", [(0.0, a)]), ("the first contact +-0.6 ms", [(a, c)]),
                           ("the flight after it", [(c, T)]), ("all but the first flight", [(a, T)]),
                           ("all but the flight after", [(0.0, c)]), ("everything", [(0.0, T)])]:
        s = driveline.build(stop=T, T_amp=1.5, step=2e-5)
        s.record = ["mesh.x"]
        res = run_early(s, args.fmus, contact_step=2.5e-7, refine=[(t0, t1, fine) for t0, t1 in windows])
        m, n, d = agreement(np.array(res.meta["onsets"]["mesh"]), ref)
        print(f"  {label:28s} {res.meta['steps']:7d} steps  {m} of {n} within {TOL:g} s   "
              + ", ".join(f"{1e6 * x:+.3g}" for x in d[:5]) + " us")


if __name__ == "__main__":
    main()
