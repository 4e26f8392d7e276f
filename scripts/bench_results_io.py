"""Reading a run's results back: the CSV (Results.read, pyarrow's parser), np.loadtxt on the same
CSV (the yardstick), and the Parquet file beside it, as ratios of the best of a few reads.

    python scripts/bench_results_io.py runs/driveline-.../       # a run folder with results.csv
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from systems.results import Results


def best(f, n=5):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main(folder):
    folder = Path(folder)
    csv, parquet = folder / "results.csv", folder / "results.parquet"
    if not parquet.exists():
        Results.read(csv).write_parquet(parquet)
    a = best(lambda: Results.read(csv))
    b = best(lambda: np.loadtxt(csv, delimiter=",", skiprows=1), 3)
    c = best(lambda: Results.read(parquet))
    print(f"CSV {csv.stat().st_size / 1e6:.2f} MB, Parquet {parquet.stat().st_size / 1e6:.2f} MB")
    print(f"np.loadtxt / Results.read(csv)     {b / a:.2f}")
    print(f"np.loadtxt / Results.read(parquet) {b / c:.1f}")


if __name__ == "__main__":
    main(sys.argv[1])
