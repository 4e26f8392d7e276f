"""What a user waits for through the command line (issue #23): CPU, wall and peak memory of `run`,
set against the compiled loop's own CPU measured in the same process (metrics.json "timing").

    python scripts/bench_cli.py [--repeat 3] [--long]

Each command runs as a child process; its CPU (user + system, every thread) and peak RSS come
from the kernel (os.wait4), its loop CPU from the loop's own thread.  Start-up is the same
command at a negligible length (1 ms: interpreter, imports, the loop from the numba cache, the
tiny files), measured in the same run, so that

    end-to-end over loop = (CPU - start-up CPU) / loop CPU

is what the writing and analysis around the loop cost per unit of loop.  Best of --repeat for
times (the machines are noisy and shared); memory from the longest runs, which show whether it
grows with the run: the 6 s and 60 s runs (and 600 s with --long) with and without plots.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def run_cli(args, out: Path) -> dict:
    """One `run` in a child process: its CPU, wall, peak RSS and the timing of its metrics.json."""
    cmd = [sys.executable, "-m", "systems.commands.run", *args, "--out", str(out), "--no-progress"]
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode()
    p.stderr.close()
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode:
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}):\n{err}")
    timing = json.loads((out / "metrics.json").read_text()).get("timing", {})
    return {"cpu_s": ru.ru_utime + ru.ru_stime, "wall_s": wall, "peak_mb": ru.ru_maxrss / 1024, **timing}


def best(args, tmp: Path, repeat: int) -> dict:
    runs = [run_cli(args, tmp / f"r{len(list(tmp.iterdir()))}") for _ in range(repeat)]
    return {k: min(r[k] for r in runs) for k in runs[0]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--long", action="store_true", help="also the 600 s run (about 1.5 min each)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as t:
        tmp = Path(t)
        case = ["driveline", "--stop", "20", "--set", "step=1e-5"]
        short = ["driveline", "--stop", "0.001", "--set", "step=1e-5"]
        print("`run driveline --stop 20 --set step=1e-5` (2 M steps, 200 001 rows), best of "
              f"{args.repeat}; start-up: the same at --stop 0.001")
        for plots in (False, True):
            flag = [] if plots else ["--no-plots"]
            s, r = best(short + flag, tmp, args.repeat), best(case + flag, tmp, args.repeat)
            ratio = (r["cpu_s"] - s["cpu_s"]) / r["loop_cpu_s"]
            print(f"  {'with plots' if plots else 'no plots  '}: CPU {r['cpu_s']:5.2f} s, wall {r['wall_s']:5.2f} s; "
                  f"start-up CPU {s['cpu_s']:4.2f} s; loop CPU {r['loop_cpu_s']:4.2f} s; loop and writers wall "
                  f"{r['run_s']:4.2f} s")
            print(f"      end-to-end CPU over loop CPU, start-up taken off: {ratio:.2f}; "
                  f"wall after start-up over loop CPU: {(r['wall_s'] - s['wall_s']) / r['loop_cpu_s']:.2f}")
        print("\npeak RSS against the run's length (default step and output interval, one run each):")
        for stop in (6, 60) + ((600,) if args.long else ()):
            row = []
            for plots in (False, True):
                m = run_cli(["driveline", "--stop", str(stop)] + ([] if plots else ["--no-plots"]),
                            tmp / f"m{stop}{plots}")
                row.append(f"{'plots' if plots else 'no plots'} {m['peak_mb']:5.0f} MB")
            print(f"  {stop:4d} s ({stop * 10_000 + 1:>9,} rows): {', '.join(row)}")


if __name__ == "__main__":
    main()
