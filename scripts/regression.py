"""Record, or check, the regression cases against their reference files.

    python scripts/regression.py check                               # every case, printed one a line
    python scripts/regression.py check --only driveline-monolithic
    python scripts/regression.py record [--only CASE ...]            # rewrite references (say why in the commit)
    python scripts/regression.py adopt --old DIR                     # monolithic references another environment
                                                                     # recorded -> tests/reference/previous

Exact cases (the FMU co-simulation, the compiled engine, the internal-pair sweep) are held bit
for bit over their whole default run; the reference also keeps the digests of the first rows
(its prefix), which is how far tests/verification/test_regression.py runs the slow FMU cases.  The monolithic
cases go through scipy's integrator and are held to their own integration error over their
predictable horizon, and by statistics beyond it (systems/verification/solver_tolerance.py).
Recording an integrator case also runs the error-estimating tight run and, where the run is
not predictable to its end, a long compiled run that measures the statistics' scatter.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from systems.verification.regression import cases

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DEST = REPO / "tests" / "reference"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=("record", "check", "adopt"))
    ap.add_argument("--old", type=Path, help="adopt: the folder of references an older environment recorded")
    ap.add_argument("--recorded-by", default="an older environment", help="adopt: which (written into the file)")
    ap.add_argument("--dest", type=Path, default=DEFAULT_DEST)
    ap.add_argument("--fmus", type=Path, default=REPO / "fmus")
    ap.add_argument("--only", nargs="*", help="case names (default: all)")
    ap.add_argument("--suite", action="store_true", help="check: run each case only as far as the test suite does")
    args = ap.parse_args(argv)
    todo = cases()
    names = args.only or list(todo)
    unknown = [n for n in names if n not in todo]
    if unknown:
        print(f"error: unknown case {', '.join(unknown)}; the cases are {', '.join(todo)}", file=sys.stderr)
        return 2
    args.dest.mkdir(parents=True, exist_ok=True)
    if args.action == "adopt":
        out = args.dest / "previous"
        out.mkdir(exist_ok=True)
        for name in names:
            case = todo[name]
            old = args.old / f"{case.reference}.json"
            if case.exact or case.reference != name or not old.exists():
                continue
            ref = case.adopt(json.loads(old.read_text()), args.fmus, args.recorded_by)
            (out / old.name).write_text(json.dumps(ref))
            print(f"adopted {old} -> {out / old.name}")
        return 0
    bad = 0
    for name in names:
        case = todo[name]
        path = args.dest / f"{case.reference}.json"
        if args.action == "record":
            if case.reference != name:
                continue  # held against another case's reference
            ref = case.record_reference(args.fmus)
            path.write_text(json.dumps(ref))
            print(f"recorded {name}: {ref['n']} rows -> {path}")
            continue
        ref = json.loads(path.read_text())
        stop = case.suite_stop if args.suite else None
        c = case.check(ref, case.run(args.fmus, stop=stop), partial=stop is not None)
        bad += not c["ok"]
        print(f"{name:28s} {c['text']}{'' if c['ok'] else '  FAIL'}", flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
