"""All four papers' reports in one command: docs/studies/seed004.md, seed003.md, seed000.md, seed001.md.

    python scripts/reports.py --run        # run every committed study file (resumable), then write the reports
    python scripts/reports.py              # rewrite the reports from the tables kept in docs/studies/data/

Each report's own script does the work (scripts/report_seed00N.py); this runs them one after the
other in child processes, so one report's failure is named and the others are still written.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SEEDS = ("seed004", "seed003", "seed000", "seed001")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="store_true", help="run the study files first (resumable)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seeds", nargs="*", default=list(SEEDS), choices=SEEDS)
    a = ap.parse_args(argv)
    failed = []
    for seed in a.seeds:
        cmd = [sys.executable, str(REPO / "scripts" / f"report_{seed}.py"), "--workers", str(a.workers)]
        if a.run:
            cmd.append("--run")
        t0 = time.perf_counter()
        rc = subprocess.run(cmd, cwd=REPO).returncode
        print(f"{seed}: {'written' if rc == 0 else f'FAILED (exit {rc})'} in {time.perf_counter() - t0:.0f} s "
              f"-> docs/studies/{seed}.md", flush=True)
        if rc:
            failed.append(seed)
    if failed:
        print(f"error: the report(s) of {', '.join(failed)} failed; the others are written", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
