"""Speed of every engine, per topology, measured in one run and reported as ratios.

    python scripts/benchmark.py [--sim-time 0.05] [--topologies driveline antibacklash powersplit]
                                [--no-compile-times] [--no-memory] [--fmu-only] [--fmus DIR]

--fmu-only: the FMU figures alone (baseline, fmpy master, C master); --fmu-only --fmus A --against B
[--repeat 5]: both masters on two builds of the FMUs, alternately in one process, best of each.

Per topology: the FMU co-simulation (our fmpy master, Gauss-Seidel; and the same master's loop
in C, the compiled FMU master) in microseconds per FMU-step, the compiled engine (components' kernels in one numba loop) in nanoseconds per whole
step, and the monolithic scipy reference, each in wall seconds per simulated second, with the
ratios between them.  Yardsticks measured in the same run, because the machines are noisy:

* a bare fmpy loop stepping one Inertia FMU (setReal + doStep): the floor of any Python master;
* the default driveline written by hand in C (scripts/bench/driveline.c, compiled here with cc,
  same scheme and arithmetic, its constants from the kernels' prepared parameters): the
  compiled engine's target is within 2x of it;
* compile times of the compiled engine, first (in a fresh cache) and from the disk cache, each
  in a new process;
* peak memory of a 60 s driveline run (6 million steps, output every 1e-4 s) in the compiled
  engine, in a new process;
* a measured engine torque against time of 10^3 to 10^6 points (10 kHz) in the compiled loop,
  per step against the harmonic engine torque's, and its compile (one loop for every length);
* the command line end to end (scripts/bench_cli.py, one run each, --no-cli to leave it out):
  CPU after start-up over the loop's own CPU, and peak RSS against the run's length;
* a study end to end (--no-study to leave it out): seed 004's Fig. 6a study (50 points of 2 s)
  on 2 workers through the `study` command, its wall time against the points' own loop time
  divided by the workers plus one compile (or cache load), and the cost of a point around its
  loop (each point file's wall_s less its loop_cpu_s).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

from systems import topologies
from systems.engines.compiled import Plan, run_compiled
from systems.engines.cosim import run_cosim
from systems.engines.fmu import Fmu
from systems.engines.fmu_master import run_fmu_compiled
from systems.engines.monolithic import run_monolithic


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


def c_driveline(tmp: Path):
    """Compile the hand-written C driveline with the default system's constants; (path, system)."""
    system = topologies.get("driveline").build()
    plan = Plan(system)
    P = dict(zip(plan.names, plan.P))
    kin, gap, K, con = P["mesh"][0], P["mesh"][1], P["mesh"][2], P["mesh"][3]
    eng, cl, ins = P["engine"][0], P["clutch"], P["input_shaft"]  # the TorqueSource's harmonics: (tau0, A1, om1, p1, ...)
    assert P["engine"][1] == 0, "the C yardstick is written for the harmonic TorqueSource"
    consts = {
        "STEP": system.step, "EVERY": round(system.output_interval / system.step),
        "T_SETTLE": system.info["t_settle"],
        "EN_TAU0": eng[0], "EN_A1": eng[1], "EN_OM1": eng[2], "EN_P1": eng[3],
        "CL_K1": cl[0], "CL_K2": cl[1], "CL_TH12": cl[2], "CL_H1": cl[3], "CL_H2": cl[4], "CL_D": cl[5],
        "CL_KH": cl[6], "CL_HSTART": cl[7], "IS_C": ins[0], "IS_D": ins[1], "IS_PHI0": ins[2],
        "DS_T": P["drag_shaft"][0], "DS_D": P["drag_shaft"][1], "DG_T": P["drag_gear"][0], "DG_D": P["drag_gear"][1],
        "FW_J": P["flywheel"][0], "HUB_J": P["hub"][0], "SH_J": P["shaft"][0], "GR_J": P["gear"][0],
        "ME_ZA": kin[0], "ME_RBA": kin[1], "ME_RBB": kin[2], "ME_S0": kin[3], "ME_E0": kin[4], "ME_E1": kin[5],
        "ME_EPH": kin[6], "ME_HALFB": gap[0], "ME_EPSA": K[4], "ME_EPS": K[5], "ME_CA": K[6], "ME_KP": K[7],
        "ME_NPAIRS": K[8], "ME_GAMMA": con[2],
    }
    assert K[0] == 2 and con[0] == 1 and con[1] == 0.0, "the C yardstick is written for Cai + Hunt-Crossley"
    bad = [k for k, v in consts.items() if not isinstance(v, (int, float))]
    assert not bad, f"the C yardstick reads numbers; {bad} are not (a kernel's parameter layout changed)"
    (tmp / "params.h").write_text("".join(f"#define {k} ({v!r})\n" if isinstance(v, float) else f"#define {k} {v}\n"
                                          for k, v in consts.items()))
    exe = tmp / "driveline"
    cmd = [os.environ.get("CC", "cc"), "-O2", "-march=native", "-ffp-contract=off", "-I", str(tmp), str(REPO / "scripts/bench/driveline.c"),
           "-o", str(exe), "-lm"]
    subprocess.run(cmd, check=True)
    return exe, system


def run_c(exe, n_steps):
    out = subprocess.run([str(exe), str(n_steps)], capture_output=True, text=True, check=True).stdout.split()
    return float(out[1]), float(out[3])


CHILD_COMPILE = textwrap.dedent("""
    import json, sys, time
    t0 = time.perf_counter()
    from systems.topologies import get
    from systems.engines.compiled import run_compiled
    c0 = time.process_time()
    r = run_compiled(get(sys.argv[1]).build(stop=1e-4))
    # CPU seconds beside wall: numba compiles in this one thread, so its CPU time does not grow
    # with what else the machine runs
    print(json.dumps({"compile_s": r.meta["compile_s"], "compile_cpu_s": time.process_time() - c0,
                      "process_s": time.perf_counter() - t0}))
""")

CHILD_MEMORY = textwrap.dedent("""
    import json, sys, time
    from systems.topologies import get
    from systems.engines.compiled import run_compiled
    s = get("driveline").build(stop=60.0, step=1e-5, output_interval=1e-4)  # 6 million steps, as issue 9 asks
    t0 = time.perf_counter()
    r = run_compiled(s, csv_path=sys.argv[1])
    # VmHWM: this process's own peak (ru_maxrss would carry the parent's over fork and exec)
    hwm = [int(l.split()[1]) for l in open("/proc/self/status") if l.startswith("VmHWM")][0]
    print(json.dumps({"rows": len(r.time), "wall_s": time.perf_counter() - t0, "peak_rss_mb": hwm / 1024}))
""")


CHILD_TABLES = textwrap.dedent("""
    import json, sys
    import numpy as np
    from systems.topologies import get
    from systems.engines.compiled import run_compiled

    def table(t, v):
        return "; ".join(f"{a!r} {b!r}" for a, b in zip(t.tolist(), v.tolist()))

    # each trace is the block's own formula sampled, so that the motion, and the work of a step
    # (contacts cost more than flight), stays that of the formula's run
    def torque(s, n):  # the driveline's engine torque, measured: its harmonic as a 10 kHz trace
        t = np.arange(n) * 1e-4
        s.blocks["engine"].params.update(mode="table", table=table(t, 2.0 + 0.5 * np.sin(2 * np.pi * 25 * t)))

    def speed(s, n):  # the internal pair's pinion speed, measured: its constant speed as a trace (the same
        t, w0 = np.arange(n) * 1e-4, s.blocks["pinion"].params["w0"]  # motion, so the same work per step)
        s.blocks["pinion"].params.update(mode="table", table=table(t, np.full(n, w0)))

    out = {}
    lengths = [0] + [int(x) for x in sys.argv[1:]]  # 0: the block's own harmonic torque or ramp speed
    for family, topology, edit in (("torque", "driveline", torque), ("speed", "internal_pair", speed)):
        systems, loops, compile_s = {}, {n: [] for n in lengths}, {}
        for n in lengths:
            s = get(topology).build()
            s.stop = 2.0
            if n:
                edit(s, n)
            systems[n] = s
            compile_s[n] = run_compiled(s.copy()).meta["compile_s"]  # the first run's compile or cache load
        for _ in range(5):  # rounds of every length in turn: a ratio within a round sees one speed of the host
            for n in lengths:
                loops[n].append(run_compiled(systems[n].copy()).meta["loop_cpu_s"])
        for n in lengths:
            steps = round(systems[n].stop / systems[n].step)
            ratios = sorted(a / b for a, b in zip(loops[n], loops[0]))
            out[f"{family} {n}"] = {"ns_step": min(loops[n]) / steps * 1e9, "compile_s": compile_s[n],
                                    "ratio": ratios[len(ratios) // 2], "spread": (ratios[0], ratios[-1])}
    print(json.dumps(out))
""")


def child(script, *args, env=None):
    out = subprocess.run([sys.executable, "-c", script, *args], capture_output=True, text=True, cwd=REPO,
                         env=env, check=True).stdout
    return json.loads(out.splitlines()[-1])


def study_overhead(path=REPO / "studies" / "seed004" / "fig6a_k1_undamped.toml", workers=2):
    """The `study` command on a study of many short points, in a child process: its wall time
    against what its points' loops alone would take on `workers` cores."""
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "systems.commands.study", str(path), "--workers", str(workers),
                        "--out", str(Path(tmp) / "out"), "--no-progress"], cwd=REPO, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        points = [json.loads(f.read_text()) for f in (Path(tmp) / "out" / "points").glob("*.json")]
    loop = sum(p["timing"]["loop_cpu_s"] for p in points)
    compile_s = max(p["timing"]["compile_s"] for p in points)
    around = sum(p["wall_s"] - p["timing"]["loop_cpu_s"] for p in points) / len(points)
    bound = loop / workers + compile_s
    print(f"\nstudy {path.relative_to(REPO)}: {len(points)} points on {workers} workers in {wall:.2f} s wall; "
          f"their loops {loop:.2f} s CPU, / {workers} workers + one compile or cache load ({compile_s:.2f} s) = "
          f"{bound:.2f} s: {wall / bound:.2f}x; per point around its loop {1e3 * around:.0f} ms "
          f"(system, start state, metrics, point file)")


def fmu_only(args):
    """The FMU co-simulation figures alone: per FMU-step, our fmpy master and the C master.  With
    --against B, each master on both builds, alternately in one process, best of --repeat runs each
    in process CPU time (the machines are noisy and shared), and their ratio."""
    base = baseline(args.fmus)
    print(f"FMUs {args.fmus}\nbaseline: one Inertia FMU, setReal + doStep: {1e6 / base:.2f} us per FMU-step")
    if args.against:
        print(f"us of CPU per FMU-step, best of {args.repeat}, A and B in turn first: "
              f"A = {args.fmus}, B = {args.against}")
        print(f"{'topology':13s} {'blocks':>6s} {'fmpy A':>8s} {'fmpy B':>8s} {'A/B':>6s} {'C A':>8s} {'C B':>8s} "
              f"{'A/B':>6s}")
    else:
        print(f"{'topology':13s} {'blocks':>6s} {'fmpy us/FMU-step':>16s} {'C master':>9s}")
    for name in args.topologies:
        system = topologies.get(name).build(stop=args.sim_time)
        steps = len(system.blocks) * round(args.sim_time / system.step)

        def timed(run, fmus, clock=time.perf_counter):
            t0 = clock()
            run(system, fmus)
            return (clock() - t0) / steps * 1e6

        if args.against:
            line = f"{name:13s} {len(system.blocks):6d}"
            for run in (run_cosim, run_fmu_compiled):
                a, b = [], []
                for i in range(args.repeat):  # in turn first: whichever runs second in a pair gained ~10 % here
                    for fmus, out in ((args.fmus, a), (args.against, b))[:: 1 if i % 2 == 0 else -1]:
                        out.append(timed(run, fmus, time.process_time))
                line += f" {min(a):8.2f} {min(b):8.2f} {min(a) / min(b):6.3f}"
            print(line)
        else:
            us_fmu, us_cm = timed(run_cosim, args.fmus), timed(run_fmu_compiled, args.fmus)
            print(f"{name:13s} {len(system.blocks):6d} {us_fmu:16.2f} {us_cm:9.2f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-time", type=float, default=0.05, help="simulated seconds per topology for the FMU path")
    # internal_pair's horizon is a number of mesh periods, not a stop time: not benchmarked here
    ap.add_argument("--topologies", nargs="*", default=["driveline", "antibacklash", "powersplit"])
    ap.add_argument("--fmus", type=Path, default=REPO / "fmus")
    ap.add_argument("--no-compile-times", action="store_true")
    ap.add_argument("--no-memory", action="store_true")
    ap.add_argument("--no-tables", action="store_true")
    ap.add_argument("--no-cli", action="store_true")
    ap.add_argument("--no-study", action="store_true")
    ap.add_argument("--fmu-only", action="store_true", help="only the FMU masters' figures (per FMU-step)")
    ap.add_argument("--against", type=Path, help="with --fmu-only: a second build of the FMUs to compare with")
    ap.add_argument("--repeat", type=int, default=5, help="with --against: runs of each, best taken")
    args = ap.parse_args(argv)
    if args.fmu_only:
        return fmu_only(args)

    base = baseline(args.fmus)
    print(f"baseline: one Inertia FMU, setReal + doStep: {base:,.0f} steps/s ({1e6 / base:.2f} us per FMU-step)")
    with tempfile.TemporaryDirectory() as tmp:
        exe, dl = c_driveline(Path(tmp))
        n_c = round(dl.stop / dl.step)
        runs = [run_c(exe, n_c) for _ in range(3)]  # the best of three, as for the compiled engine
        ri_c, ns_c = runs[0][0], min(ns for _, ns in runs)
    print(f"hand-written C driveline: {ns_c:.1f} ns per step (full default run, RI {ri_c:.12g})\n")

    head = (f"{'topology':13s} {'blocks':>6s} {'fmpy us/FMU-step':>16s} {'C master':>9s} {'ratio':>6s} "
            f"{'compiled ns/step':>16s} {'ns/block-step':>13s} {'fmpy/compiled':>13s} {'mono s/s':>9s} {'vs C':>6s}")
    print(head)
    print("-" * len(head))
    for name in args.topologies:
        mod = topologies.get(name)
        system = mod.build(stop=args.sim_time)
        nb = len(system.blocks)
        t0 = time.perf_counter()
        run_cosim(system, args.fmus)
        t_co = time.perf_counter() - t0
        us_fmu = t_co / (nb * round(args.sim_time / system.step)) * 1e6
        t0 = time.perf_counter()
        run_fmu_compiled(system, args.fmus)
        us_cm = (time.perf_counter() - t0) / (nb * round(args.sim_time / system.step)) * 1e6
        full = mod.build()
        run_compiled(full.copy())  # warm: compile or load from the disk cache
        t_c = math.inf
        for _ in range(3):  # the best of three: a run is short and the machine shared
            t0 = time.perf_counter()
            res = run_compiled(full.copy())
            t_c = min(t_c, time.perf_counter() - t0 - res.meta["compile_s"])
        n_full = round(full.stop / full.step)
        ns_step = t_c / n_full * 1e9
        t0 = time.perf_counter()
        run_monolithic(system)
        t_mono = time.perf_counter() - t0
        vs_c = f"{ns_step / ns_c:6.2f}" if name == "driveline" else "     -"
        if name == "driveline":
            ri = mod.metrics(res, full)["RI"]
            vs_c += f"  (RI compiled {ri:.12g}, C {ri_c:.12g})"
        print(f"{name:13s} {nb:6d} {us_fmu:16.2f} {us_cm:9.2f} {us_fmu / us_cm:6.2f} {ns_step:16.1f} {ns_step / nb:13.1f} "
              f"{us_fmu * nb * 1e3 / ns_step:13.0f} {t_mono / args.sim_time:9.1f} {vs_c}")
    print("\nfmpy: the FMU co-simulation with the Python master over --sim-time; C master: the same FMUs in the "
          "compiled FMU master (ratio: fmpy over it); compiled: the full default run, compile excluded; "
          "fmpy/compiled: time per whole step, FMU path over compiled; vs C: compiled over the hand-written C.")

    if not args.no_compile_times:
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "XDG_CACHE_HOME": cache}
            print("\ncompile of the compiled engine (a new process each; fresh cache, then from the cache):")
            for name in args.topologies:
                first = child(CHILD_COMPILE, name, env=env)
                again = child(CHILD_COMPILE, name, env=env)
                print(f"  {name:13s} first {first['compile_s']:6.2f} s ({first['compile_cpu_s']:5.2f} s CPU)   "
                      f"from cache {again['compile_s']:6.3f} s (whole process {again['process_s']:.2f} s)")
    if not args.no_memory:
        with tempfile.TemporaryDirectory() as tmp:
            m = child(CHILD_MEMORY, str(Path(tmp) / "results.csv"))
            size = (Path(tmp) / "results.csv").stat().st_size / 1e6
        print(f"\n60 s driveline, compiled, output every 1e-4 s: {m['rows']:,} rows in {m['wall_s']:.1f} s, "
              f"peak RSS {m['peak_rss_mb']:.0f} MB, CSV {size:.0f} MB")
    if not args.no_tables:
        lengths = (1_001, 100_001, 1_000_001)
        m = child(CHILD_TABLES, *map(str, lengths))
        print("\nmeasured tables against time (10 kHz), compiled loop CPU per step (best of 5), and its ratio to the "
              "same block's own formula (0 points): the median of 5 rounds that run every length in turn [its spread]:")
        for family, what in (("torque", "driveline, TorqueSource"), ("speed", "internal pair, SpeedSource")):
            h = m[f"{family} 0"]
            cells = [f"{n:,} pts {c['ns_step']:.1f} ns ({c['ratio']:.2f}x [{c['spread'][0]:.2f}, {c['spread'][1]:.2f}], "
                     f"load {c['compile_s']:.2f} s)" for n in lengths for c in [m[f"{family} {n}"]]]
            print(f"  {what}: formula {h['ns_step']:.1f} ns; " + "; ".join(cells))
    if not args.no_study:
        study_overhead()
    if not args.no_cli:
        import bench_cli

        print()
        bench_cli.main(["--repeat", "1"])
    self_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"(this benchmark process: peak RSS {self_rss:.0f} MB)")


if __name__ == "__main__":
    main()
