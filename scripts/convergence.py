"""Error of the co-simulation against the monolithic reference as the communication step shrinks,
in a case with tooth separation (the default idle-rattle driveline: the gear flies inside the
backlash and hits the flanks).

    python scripts/convergence.py [--window 0.03] [--steps 2.5e-5 1.25e-5 6.25e-6 3.125e-6 1.5625e-6]

Prints, per step: the RMS error of the DTE and of the gear speed against the event-located DOP853
reference at rtol 1e-12, the bond energy residual, and the observed order log(e(h)/e(h'))/log(h/h')
between neighbouring steps (any ratio; "-" where an error is exactly 0, a single step gives no
fitted order).  The full study, statistics included, is scripts/convergence_study.py.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

from systems.verification.convergence import fitted_order, local_order, table


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--window", type=float, default=0.03, help="simulated time [s]")
    ap.add_argument("--steps", type=float, nargs="*", default=[2.5e-5, 1.25e-5, 6.25e-6, 3.125e-6, 1.5625e-6])
    ap.add_argument("--fmus", type=Path, default=REPO / "fmus")
    args = ap.parse_args(argv)
    separated, rows = table(args.window, args.steps, args.fmus)
    print(f"driveline (seed 004, gear 5), 0..{args.window} s; teeth separated {100 * separated:.1f} % of the time\n")
    print(f"{'step [s]':>10s} {'rms err DTE [m]':>16s} {'order':>6s} {'rms err gear w [rad/s]':>23s} {'order':>6s} "
          f"{'max bond residual [J]':>22s}")
    prev = None
    for h, e_x, e_w, resid in rows:
        # the local order of neighbouring steps, whatever their ratio; "-" where an error is 0
        o_x = o_w = math.nan
        if prev:
            o_x = local_order(prev[1], e_x, prev[0] / h)
            o_w = local_order(prev[2], e_w, prev[0] / h)
        o_x = "     -" if math.isnan(o_x) else f"{o_x:6.2f}"
        o_w = "     -" if math.isnan(o_w) else f"{o_w:6.2f}"
        print(f"{h:10.4g} {e_x:16.3e} {o_x} {e_w:23.3e} {o_w} {resid:22.3e}")
        prev = (h, e_x, e_w)
    hs = [r[0] for r in rows]
    print(f"\nfitted order over the range: DTE {fitted_order(hs, [r[1] for r in rows]):.2f}, "
          f"gear speed {fitted_order(hs, [r[2] for r in rows]):.2f}, bond residual "
          f"{fitted_order(hs, [r[3] for r in rows]):.2f}")
    print("Local orders scatter: each impact's error depends on where the contact onset falls between two "
          "communication points, which is not a smooth function of the step.")


if __name__ == "__main__":
    main()
