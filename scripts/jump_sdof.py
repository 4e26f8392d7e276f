"""The jump of a preloaded gear pair with backlash, swept up and down by continuation: the
exploration that chose the case of tests/studies/test_studies.py (studies/jump_sdof.toml).

    python scripts/jump_sdof.py [--n 41] [--out runs/studies/jump_sdof_fine]

Prints, per frequency, the amplitude of the transmission error on both branches in units of
the static deflection, whether the teeth separate, and the closed-form amplitude of the
no-impact motion, with the frequency r_1 f_n where that motion stops existing (its amplitude
reaches the static deflection).  The oscillator's numbers are in studies/systems/sdof_backlash.toml.
"""
from __future__ import annotations

import argparse
import math
import tomllib
from pathlib import Path

from systems.studies import parse, run_study

ROOT = Path(__file__).resolve().parents[1]
K, M_E, ZETA, F_M, F_A, B = 2e8, 0.2, 0.05, 1000.0, 200.0, 5e-5
DELTA, F_N = F_M / K, math.sqrt(K / M_E) / (2 * math.pi)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=41, help="frequencies from 2 to 6 kHz")
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "studies" / "jump_sdof_fine")
    args = ap.parse_args()
    d = tomllib.loads((ROOT / "studies" / "jump_sdof.toml").read_text())
    d["system"] = str(ROOT / "studies" / d["system"])
    d["name"] = "jump_sdof_fine"
    d["sweep"]["src.f1"]["n"] = args.n
    res = run_study(parse(d), out=args.out)
    u = (2 - 4 * ZETA**2 - math.sqrt((2 - 4 * ZETA**2) ** 2 - 4 * (1 - (F_A / F_M) ** 2))) / 2
    print(f"f_n = {F_N:.1f} Hz; no-impact motion exists up to r_1 = {math.sqrt(u):.4f}, {math.sqrt(u) * F_N:.0f} Hz")
    up = {r["src.f1"]: r for r in res.rows if r["branch"] == "up"}
    down = {r["src.f1"]: r for r in res.rows if r["branch"] == "down"}
    print(f"{'f [Hz]':>8} {'r':>6} {'up X/delta':>11} {'sep':>4} {'down X/delta':>13} {'sep':>4} {'linear':>8}")
    for f in sorted(up):
        r = f / F_N
        lin = F_A / F_M / math.sqrt((1 - r * r) ** 2 + (2 * ZETA * r) ** 2)
        su, sd = (("yes" if x["mesh.x.min"] < B / 2 else "no") for x in (up[f], down[f]))
        print(f"{f:8.0f} {r:6.3f} {up[f]['mesh.x.amp'] / DELTA:11.4f} {su:>4} {down[f]['mesh.x.amp'] / DELTA:13.4f} "
              f"{sd:>4} {lin:8.4f}")


if __name__ == "__main__":
    main()
