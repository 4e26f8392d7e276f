"""Speed of the co-simulation and of the monolithic reference, per topology, measured in one run.

    python scripts/benchmark.py [--sim-time 0.05] [--topologies driveline antibacklash powersplit]

Prints, per topology: wall seconds per simulated second for the fmpy
co-simulation and for the monolithic scipy path, FMU doStep calls per
second, and the ratios of both paths against a baseline measured in the
same run (a bare fmpy loop stepping one Inertia FMU), because the machines
are noisy and absolute figures are not comparable between runs.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from systems import topologies  # noqa: E402
from systems.engines.cosim import run_cosim  # noqa: E402
from systems.engines.fmu import Fmu  # noqa: E402
from systems.engines.monolithic import run_monolithic  # noqa: E402


def baseline(fmu_dir, n=20000):
    """doStep calls per second of one Inertia FMU with one setReal per step: the floor of our FMI overhead."""
    f = Fmu(Path(fmu_dir) / "Inertia.fmu", "baseline")
    f.initialize()
    vr = [f.vr("tau_a")]
    t0 = time.perf_counter()
    for i in range(n):
        f.set_reals(vr, [1.0])
        f.do_step(i * 1e-5, 1e-5)
    dt = time.perf_counter() - t0
    f.free()
    return n / dt


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-time", type=float, default=0.05, help="simulated seconds per topology")
    ap.add_argument("--topologies", nargs="*", default=list(topologies.NAMES))
    ap.add_argument("--fmus", type=Path, default=REPO / "fmus")
    args = ap.parse_args(argv)

    base = baseline(args.fmus)
    print(f"baseline: one Inertia FMU, setReal + doStep: {base:,.0f} steps/s\n")
    head = (f"{'topology':13s} {'FMUs':>4s} {'cosim s/s':>10s} {'FMU steps/s':>12s} {'vs baseline':>11s} "
            f"{'mono s/s':>9s} {'mono steps':>10s} {'cosim/mono':>10s}")
    print(head)
    print("-" * len(head))
    for name in args.topologies:
        system = topologies.get(name).build(stop=args.sim_time)
        t0 = time.perf_counter()
        run_cosim(system, args.fmus)
        t_co = time.perf_counter() - t0
        t0 = time.perf_counter()
        mono = run_monolithic(system)
        t_mono = time.perf_counter() - t0
        n_fmu = len(system.blocks)
        steps = n_fmu * round(args.sim_time / system.step)
        fmu_rate = steps / t_co
        print(f"{name:13s} {n_fmu:4d} {t_co / args.sim_time:10.1f} {fmu_rate:12,.0f} {fmu_rate / base:11.2f} "
              f"{t_mono / args.sim_time:9.1f} {mono.meta['solver_steps']:10d} {t_co / t_mono:10.2f}")
    print("\ncosim s/s, mono s/s: wall seconds per simulated second; vs baseline: FMU steps/s of the whole "
          "master over the bare single-FMU loop (< 1: master overhead per FMU step); cosim/mono: wall-time ratio.")


if __name__ == "__main__":
    main()
