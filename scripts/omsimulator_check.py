"""Our SSP archive as exported, run unchanged by OpenModelica's OMSimulator, against our own
Gauss-Seidel master (engine fmu) on the same FMUs: what OMSimulator says (errors, warnings,
algebraic loops) and max |difference| / max |ours| per signal over growing windows.  The rattle
is chaotic (a perturbation grows by e every 5.3 ms, docs/convergence.md), so agreement is asked
over the predictable horizon, 0.07 s for the default driveline.

    python scripts/omsimulator_check.py --oms /path/to/OMSimulator [--stop 0.2] [--keep DIR]

OMSimulator is not part of the project's install (docs/interoperability.md says how it was built).
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
SIGNALS = ["gear.w", "mesh.x", "flywheel.w", "shaft.w", "clutch.tau"]
WINDOWS = (0.02, 0.05, 0.07, 0.1, 0.2)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--oms", required=True, help="the OMSimulator executable")
    ap.add_argument("--stop", type=float, default=0.2)
    ap.add_argument("--keep", type=Path, help="keep the archive, OMSimulator's log and both results here")
    args = ap.parse_args(argv)
    import pyarrow.csv as pc

    with tempfile.TemporaryDirectory() as tmp:
        work = args.keep or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        ours = work / "ours"
        subprocess.run([sys.executable, "-m", "systems", "driveline", "--stop", str(args.stop), "--export-ssp",
                        str(work / "driveline.ssp"), "--out", str(ours), "--force", "--engine", "fmu", "--no-plots",
                        "--no-progress"], check=True, cwd=REPO, capture_output=True)
        version = subprocess.run([args.oms, "--version"], capture_output=True, text=True).stdout.strip()
        t0 = time.perf_counter()
        oms = subprocess.run([args.oms, "driveline.ssp", "--resultFile=oms.csv"], cwd=work, capture_output=True,
                             text=True)
        wall = time.perf_counter() - t0
        log = oms.stdout + oms.stderr
        (work / "oms.log").write_text(log)
        print(f"{version}: exit {oms.returncode} in {wall:.1f} s")
        said = [line for line in log.splitlines() if line.startswith(("error", "warning")) or "loop" in line.lower()]
        print("\n".join(said) if said else "no error, no warning, no algebraic loop reported")
        if oms.returncode != 0 or not (work / "oms.csv").exists():
            return 1
        theirs = pc.read_csv(work / "oms.csv").to_pydict()
        mine = pc.read_csv(ours / "results.csv").to_pydict()
        tt, to = np.array(theirs["time"]), np.array(mine["time [s]"])
        # OMSimulator writes a row before and after each step at the same time: take the last
        idx = np.searchsorted(tt, to + 1e-12, side="right") - 1
        column = {k.split(" ")[0]: k for k in mine}
        print(f"\nmax |OMSimulator - ours| / max |ours| over [0, T] (its CSV carries 12 significant digits)")
        print("     T  " + "  ".join(f"{n:>10s}" for n in SIGNALS))
        for T in (w for w in WINDOWS if w <= args.stop + 1e-12):
            m = to <= T
            row = []
            for n in SIGNALS:
                a, b = np.array(mine[column[n]])[m], np.array(theirs[f"driveline.driveline.{n}"])[idx][m]
                row.append(f"{np.max(np.abs(a - b)) / max(np.max(np.abs(a)), 1e-300):10.2g}")
            print(f"{T:6.2f}  " + "  ".join(row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
