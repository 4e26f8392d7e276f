"""Record, or check, the default runs of every topology against reference files.

    python scripts/regression.py record [--dest tests/reference]   # once, before a restructuring
    python scripts/regression.py check                              # after it: prints each case

A case is a default run of a topology (driveline, antibacklash, powersplit) through the FMUs
(our Gauss-Seidel master) and through the monolithic reference, and four points of seed 001's
internal-pair sweep through the FMUs.  The reference file of a case keeps, for every recorded
variable, the SHA-256 of the whole float64 series (the bit-for-bit claim) and every 50th sample
plus the last (the 1e-12 claim, scaled by the largest magnitude of the series, where the
arithmetic order changed).  tests/test_regression.py runs the same cases.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from systems.analysis.compare import compare, summarize  # noqa: E402
from systems.analysis.regression import RENAMED, cases  # noqa: E402

DEFAULT_DEST = REPO / "tests" / "reference"
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=("record", "check"))
    ap.add_argument("--dest", type=Path, default=DEFAULT_DEST)
    ap.add_argument("--fmus", type=Path, default=REPO / "fmus")
    ap.add_argument("--only", nargs="*", help="case names (default: all)")
    args = ap.parse_args(argv)
    todo = cases()
    names = args.only or list(todo)
    args.dest.mkdir(parents=True, exist_ok=True)
    bad = 0
    for name in names:
        reference, run = todo[name]
        if args.action == "record" and reference != name:
            continue  # held against another case's reference
        res = run(args.fmus)
        path = args.dest / f"{reference}.json"
        if args.action == "record":
            path.write_text(json.dumps(summarize(res)))
            print(f"recorded {name}: {len(res.time)} rows -> {path}")
        else:
            c = compare(json.loads(path.read_text()), res, RENAMED)
            ok = c["bitwise"] or c["worst"][1] <= 1e-12
            bad += not ok
            print(f"{name:28s} {'bit for bit' if c['bitwise'] else 'max rel diff %.3g (%s)' % (c['worst'][1], c['worst'][0])}"
                  f"{'' if ok else '  FAIL'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
