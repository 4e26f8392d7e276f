"""Instantiate/free cycles of one FMU in one process, each instance unpacked in a folder of its own
(as a host that extracts per run does), to show that memory and memory maps stay flat.

    python scripts/fmu_cycles.py [--cycles 10000] [--block Inertia] [--fmu PATH] [--every 1000]

Each cycle: unpack the FMU into a fresh folder, fmi2Instantiate, the full initialization, one
doStep, fmi2GetReal, fmi2Terminate, fmi2FreeInstance (fmpy then unloads the binary), remove the
folder.  Printed: RSS (VmRSS) and the number of memory maps (/proc/self/maps) every --every
cycles, then the growth after the warm-up.  Exit 1 if RSS grew by more than 20 MB or the maps by
more than 16 after it (before the binary released its implementation, a sweep failed at cycle
3263 with 65 517 maps in use).
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path

from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

WARMUP = 100  # allocator arenas and caches settle in the first cycles


def rss_mb() -> float:
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def maps() -> int:
    with open("/proc/self/maps") as f:
        return sum(1 for _ in f)


def cycle(fmu: Path, md, work: Path, i: int) -> float:
    d = work / f"u{i}"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(d)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=str(d), modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=f"c{i}")
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.doStep(0.0, 1e-5)
        out = slave.getReal([md.modelVariables[0].valueReference])[0]
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(d, ignore_errors=True)
    return out


def run(fmu: Path, cycles: int, every: int, report=print):
    """[(cycle, rss MB, maps)] sampled every `every` cycles from the end of the warm-up."""
    md = read_model_description(str(fmu))
    samples = []
    with tempfile.TemporaryDirectory(prefix="fmucycles_") as work:
        for i in range(cycles):
            cycle(fmu, md, Path(work), i)
            if i + 1 >= WARMUP and ((i + 1 - WARMUP) % every == 0 or i + 1 == cycles):
                samples.append((i + 1, rss_mb(), maps()))
                report(f"{i + 1:6d} cycles  RSS {samples[-1][1]:8.1f} MB  maps {samples[-1][2]:6d}")
    return samples


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=10000)
    ap.add_argument("--every", type=int, default=1000)
    ap.add_argument("--block", default="Inertia")
    ap.add_argument("--fmu", help="an FMU file (default: build --block into a temp folder)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="fmucycles_build_") as tmp:
        if args.fmu:
            fmu = Path(args.fmu)
        else:
            from components.fmi.build import build
            fmu = build([args.block], Path(tmp), quiet=True)[0]
        samples = run(fmu, max(args.cycles, WARMUP + 1), args.every)
    (n0, r0, m0), (n1, r1, m1) = samples[0], samples[-1]
    print(f"{fmu.name}: {n1} cycles; after the {n0}-cycle warm-up RSS {r0:.1f} -> {r1:.1f} MB "
          f"(+{r1 - r0:.1f} MB), memory maps {m0} -> {m1} ({m1 - m0:+d})")
    ok = r1 - r0 <= 20.0 and m1 - m0 <= 16
    print("flat" if ok else "GROWS")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
