"""How soon a large study starts, and what its coordinator holds: the `study` command on a grid
of 10^6 points against the same study cut to 10 points (the baseline, measured in the same run),
as wall time to the first `--list` line, to the first finished point file, and the coordinator's
peak RSS (VmHWM) at that moment.  Issue #28 asks: first listed point within 2 s, first point
started within 5 s, coordinator under 300 MB.

    python scripts/bench_study_start.py [--repeat 3]
"""
from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SDOF = REPO / "studies" / "systems" / "sdof_backlash.toml"
STUDY = """name = "{name}"
system = "{sdof}"
[sweep]
"src.f1" = {{lin = [2000.0, 6000.0], n = {n}}}
"mesh.zeta" = {{lin = [0.02, 0.1], n = {m}}}
"src.A1" = {{lin = [10.0, 30.0], n = {m}}}
[run]
stop = 2e-5
[metrics]
keep = ["mesh.x.amp"]
"""


def _peak_mb(pid):
    with open(f"/proc/{pid}/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmHWM")) / 1024


def _cmd(*args):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.Popen([sys.executable, "-m", "systems.commands.study", *map(str, args)], cwd=REPO, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)


def measure(path, out):
    t0 = time.perf_counter()
    p = _cmd(path, "--list")
    p.stdout.readline()
    t_list = time.perf_counter() - t0
    p.kill()
    p.communicate()
    t0 = time.perf_counter()
    p = _cmd(path, "--out", out, "--workers", "2", "--no-progress")
    points = Path(out) / "points"
    while not (points.exists() and any(points.glob("*.json"))):
        if p.poll() is not None:
            raise SystemExit(f"study {path} ended before its first point")
        time.sleep(0.01)
    t_point = time.perf_counter() - t0
    rss = _peak_mb(p.pid)
    p.send_signal(signal.SIGINT)
    p.communicate(timeout=300)
    return t_list, t_point, rss


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        studies = {}
        for label, n, m in (("10 points", 10, 1), ("10^6 points", 100, 100)):
            path = Path(tmp) / f"s{n}.toml"
            path.write_text(STUDY.format(name=f"s{n}", sdof=SDOF, n=n, m=m))
            studies[label] = path
        best = {}
        for k in range(args.repeat):
            for label, path in studies.items():  # interleaved: both see the same machine
                r = measure(path, Path(tmp) / f"out-{path.stem}-{k}")
                best[label] = r if label not in best else tuple(min(a, b) for a, b in zip(best[label], r))
    base = best["10 points"]
    print(f"best of {args.repeat}      first --list line   first point file   coordinator peak RSS")
    for label, (a, b, c) in best.items():
        print(f"{label:12s}     {a:6.2f} s {a / base[0]:5.2f}x   {b:6.2f} s {b / base[1]:5.2f}x   "
              f"{c:6.0f} MB {c / base[2]:5.2f}x")


if __name__ == "__main__":
    main()
