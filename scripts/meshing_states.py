"""Seed 001's internal pair swept over mesh frequency: which of the five meshing states it visits.

    python scripts/meshing_states.py [--points 25] [--periods 300] [--out runs/meshing_states]

Writes state_map.png (share of time in each state against f_mesh / f_n), poincare.png (the
(x, x_dot) section once per mesh period at four frequencies) and states.csv, and prints the table.
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]

from systems.engines.run import run
from systems.topologies.internal_pair import natural_frequency, internal_pair, poincare, state_fractions

LABELS = {2: "double tooth, drive", 1: "single tooth, drive", 0: "separated", -1: "single tooth, back",
          -2: "double tooth, back"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=25)
    ap.add_argument("--periods", type=int, default=300)
    ap.add_argument("--low", type=float, default=0.2, help="lowest f_mesh / f_n")
    ap.add_argument("--high", type=float, default=1.4, help="highest f_mesh / f_n")
    ap.add_argument("--out", type=Path, default=REPO / "runs" / "meshing_states")
    ap.add_argument("--fmus", type=Path, default=REPO / "fmus")
    args = ap.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    args.out.mkdir(parents=True, exist_ok=True)
    fn = natural_frequency()
    ratios = np.linspace(args.low, args.high, args.points)
    rows, sections = [], {}
    show = {int(round(q * (len(ratios) - 1))) for q in (0.0, 1 / 3, 2 / 3, 1.0)}
    print(f"internal pair 21/84, mesh natural frequency f_n = {fn:.1f} Hz")
    print(f"{'f/f_n':>6s} " + " ".join(f"{k:>6d}" for k in LABELS))
    for i, r in enumerate(ratios):
        system = internal_pair(r * fn, periods=args.periods)
        res = run(system, "fmu", fmu_dir=args.fmus)  # the FMUs in our C master (the fmpy master's numbers, bit for bit)
        skip = args.periods // 3
        fr = state_fractions(res, system, skip_periods=skip)
        rows.append((r, fr))
        if i in show:
            sections[r] = poincare(res, system, skip_periods=skip)
        print(f"{r:6.3f} " + " ".join(f"{fr[k]:6.3f}" for k in LABELS))
    with open(args.out / "states.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["f_mesh/f_n"] + [f"state {k} ({LABELS[k]})" for k in LABELS])
        for r, fr in rows:
            w.writerow([r] + [fr[k] for k in LABELS])
    fig, ax = plt.subplots(figsize=(9, 4.5))
    bottom = np.zeros(len(rows))
    for k, color in zip(LABELS, ("tab:blue", "tab:cyan", "tab:gray", "tab:orange", "tab:red")):
        vals = np.array([fr[k] for _, fr in rows])
        ax.bar(ratios, vals, bottom=bottom, width=(ratios[1] - ratios[0]) * 0.9 if len(ratios) > 1 else 0.05,
               label=f"{k:+d} {LABELS[k]}", color=color)
        bottom += vals
    ax.set_xlabel("mesh frequency / mesh natural frequency")
    ax.set_ylabel("share of time")
    ax.set_title("Seed 001 internal pair: meshing states")
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(args.out / "state_map.png", dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, len(sections), figsize=(3.4 * len(sections), 3.4), squeeze=False)
    b = internal_pair(fn).param("mesh", "b")
    for ax, (r, (x, v)) in zip(axes[0], sorted(sections.items())):
        ax.plot(1e6 * x, v, ".", ms=3)
        for sgn in (-0.5, 0.5):
            ax.axvline(1e6 * sgn * b, color="k", ls="--", lw=0.7)
        ax.set_title(f"f/f_n = {r:.2f}")
        ax.set_xlabel("x [um]")
    axes[0, 0].set_ylabel("x_dot [m/s]")
    fig.suptitle("Poincare sections at the mesh period")
    fig.tight_layout()
    fig.savefig(args.out / "poincare.png", dpi=110)
    plt.close(fig)
    print(f"wrote {args.out / 'state_map.png'}, {args.out / 'poincare.png'}, {args.out / 'states.csv'}")


if __name__ == "__main__":
    main()
