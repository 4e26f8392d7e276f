"""Drawing a long run's plots: the run folder's PNGs (systems.analysis.plots.make_plots) of a
synthetic driveline result of N samples, through the envelope (min and max per pixel column in
the time histories, both coordinates' extremes per column in the phase plot: the default)
against every sample drawn (the baseline, in the same run), best of a few.

    python scripts/bench_plots.py [--samples 1000000] [--repeat 3]
"""
from __future__ import annotations

import argparse
import math
import tempfile

import numpy as np

from components.catalog import SPECS
from systems.analysis import plots
from systems.results import Results
from systems.topologies import driveline

from bench_results_io import best  # the best of n timed calls (run from scripts/, as every script here)


def synthetic(system, n):
    t = np.linspace(0.0, system.stop, n)
    data, units = {}, {}
    rng = np.random.default_rng(0)
    for i, ref in enumerate(system.record):
        block, port = ref.split(".", 1)
        units[ref] = SPECS[system.blocks[block].type].var(port).unit
        data[ref] = 1e-4 * np.sin(2 * math.pi * (25.0 + i) * t) + 1e-6 * rng.normal(size=n)
    return Results(t, data, units)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    system = driveline.build(stop=args.samples * 1e-4)
    system.info["t_settle"] = 0.0
    res = synthetic(system, args.samples)
    with tempfile.TemporaryDirectory() as tmp:
        draw = lambda: plots.make_plots(res, system, tmp, "steady", driveline.PLOTS)  # noqa: E731
        thinned = best(draw, args.repeat)
        columns = plots.COLUMNS, plots.PHASE_COLUMNS
        plots.COLUMNS = plots.PHASE_COLUMNS = args.samples  # every sample drawn
        try:
            full = best(draw, args.repeat)
        finally:
            plots.COLUMNS, plots.PHASE_COLUMNS = columns
    print(f"{args.samples} samples, {len(system.record)} signals, best of {args.repeat}")
    print(f"every sample drawn        {full:7.2f} s")
    print(f"through the envelope      {thinned:7.2f} s   ({full / thinned:.1f}x faster)")


if __name__ == "__main__":
    main()
