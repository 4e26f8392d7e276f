"""Command line: run a topology, write results, plots and metrics into a run folder.

    run driveline [--set gear=4 --set H1=0.2 --set clutch.k_h=5e3] [--stop 1.0] [--out runs/x]
    run antibacklash | powersplit ...
    run --system my_system.toml          a system written (or edited) as TOML

--set NAME=VALUE sets a topology parameter (listed by --list); --set
BLOCK.PARAM=VALUE sets a block parameter directly.  The run folder gets
system.toml (what ran, re-runnable with --system), results.csv (with units),
metrics.json, PNG plots, and on failure error.txt beside the results
recorded up to the failure.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import sys
from pathlib import Path

from . import topologies
from .analysis.provenance import provenance
from .analysis.resolution import resolution
from .engines.cosim import RunFailed, run_cosim
from .model import System, SystemError_
from .topologies import steady

REPO = Path(__file__).resolve().parents[1]


def _value(text):
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def ensure_fmus(fmu_dir: Path, system: System):
    missing = sorted({b.type for b in system.blocks.values() if b.fmu is None
                      and not (fmu_dir / f"{b.type}.fmu").exists()})
    if missing:
        from components.fmi.build import build

        print(f"building FMUs {', '.join(missing)} into {fmu_dir}", file=sys.stderr)
        build(missing, fmu_dir, quiet=True)


def make_system(name, sets, stop=None):
    top_over, block_over = {}, {}
    for item in sets:
        if "=" not in item:
            raise SystemExit(f"--set {item!r}: expected NAME=VALUE")
        key, val = item.split("=", 1)
        (block_over if "." in key else top_over)[key.strip()] = _value(val.strip())
    mod = topologies.get(name)
    try:
        system = mod.build(**top_over)
    except KeyError as e:
        raise SystemExit(str(e.args[0]))
    for key, val in block_over.items():
        block, param = key.split(".", 1)
        if block not in system.blocks:
            raise SystemExit(f"--set {key}: no block {block!r}; blocks: {', '.join(system.blocks)}")
        system.blocks[block].params[param] = val
    if stop is not None:
        system.stop = stop
    return system


def backlash(system, names) -> list:
    """The distinct total backlashes b of the GearMesh blocks among the plotted outputs."""
    blocks = {n.split(".", 1)[0] for n in names}
    return sorted({system.param(b, "b") for b in blocks if system.blocks[b].type == "GearMesh"})


def write_outputs(results, system, out: Path, plots=True):
    out.mkdir(parents=True, exist_ok=True)
    summary = {"system": system.name, "stop_s": float(results.time[-1]) if len(results.time) else 0.0}
    if system.kind:
        mod = topologies.get(system.kind)
        summary["metrics"] = mod.metrics(results, system)
        if plots and len(results.time) > 8:
            from .analysis import plots as pl

            spec = getattr(mod, "PLOTS", {})
            # a topology's file edited to hold other blocks (docs/open_systems.md) may not record them all
            shown = [n for n in spec.get("time", results.names[:6]) if n in results.names]
            pl.time_histories(results, shown, out / "time_histories.png", system.name)
            if spec.get("dte"):
                pl.dte(results, spec["dte"], out / "dte.png", backlash=backlash(system, spec["dte"]))
            if spec.get("phase"):
                pl.phase(results, *spec["phase"], out / "phase.png", backlash=backlash(system, spec["phase"][:1]))
            if spec.get("spectrum"):
                pl.spectra(results, spec["spectrum"], out / "spectrum.png", fmax=spec.get("fmax"))
    summary["engine"] = results.meta.get("engine")
    summary["energy_residuals"] = results.meta.get("bonds", [])
    if results.meta.get("unknown_bonds"):  # torque through another tool's FMU that declares no bond
        summary["unknown_bonds"] = results.meta["unknown_bonds"]
    window = steady(results, system) if system.kind else results
    summary["resolution"] = resolution(window, system, summary["energy_residuals"])
    summary["provenance"] = provenance(results, system, (window.time[0], window.time[-1], len(window.time))
                                       if len(window.time) else (0.0, 0.0, 0))
    (out / "metrics.json").write_text(json.dumps(summary, indent=2))
    return summary


def print_summary(summary, out):
    print(f"\n{summary['system']}: simulated {summary['stop_s']:.4g} s ({summary.get('engine')} engine) -> {out}")
    for k, v in summary.get("metrics", {}).items():
        if isinstance(v, float):
            print(f"  {k:32s} {v:.6g}")
        else:
            print(f"  {k:32s} {v}")
    worst = max(summary.get("energy_residuals", []), key=lambda b: b["relative"], default=None)
    if worst:
        print(f"  {'largest bond energy residual':32s} {worst['relative']:.3g} ({worst['bond']})")
    for name, m in summary.get("resolution", {}).get("meshes", {}).items():
        print(f"  {'contacts ' + name + ' (short)':32s} {m['contacts']:.0f} ({m['short_contacts']:.0f})")
    for w in summary.get("resolution", {}).get("warnings", []):
        print(f"warning: {w}")


def main(argv=None):
    ap = argparse.ArgumentParser(prog="run", description=__doc__.split("\n\n")[0])
    ap.add_argument("topology", nargs="?", default="driveline", choices=topologies.NAMES)
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--system", type=Path, help="run a system TOML file instead of a topology")
    ap.add_argument("--stop", type=float, help="simulated time [s]")
    ap.add_argument("--out", type=Path, help="run folder (default runs/<topology>-<time>)")
    ap.add_argument("--fmus", type=Path, default=REPO / "fmus", help="folder of the built FMUs")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--list", action="store_true", help="list the topology's parameters and exit")
    ap.add_argument("--export-ssp", type=Path, metavar="FILE.ssp", help="also write the system as an SSP 1.0 archive")
    ap.add_argument("--export-fmu", type=Path, metavar="FILE.fmu",
                    help="also write the system as one FMU (fmpy Container FMU holding the block FMUs)")
    ap.add_argument("--engine", choices=("auto", "compiled", "fmu", "fmpy", "libcosim"), default="auto",
                    help="compiled: the system's kernels in one numba loop (bit for bit the FMU co-simulation, "
                         "~1000x faster); fmu: the FMUs stepped by our master's loop in C; fmpy: the same master "
                         "in Python (the readable reference); libcosim: the FMUs in libcosim; auto (default): "
                         "compiled when every block is ours, else fmu")
    args = ap.parse_args(argv)

    if args.list:
        mod = topologies.get(args.topology)
        for k, (v, unit, src) in mod.DEFAULTS.items():
            print(f"{k:18s} {v!r:>14} {unit:10s} {src}")
        return 0
    try:
        if args.system:
            system = System.from_toml(args.system)
            if args.stop:
                system.stop = args.stop
        else:
            system = make_system(args.topology, args.set, args.stop)
        system.validate(args.fmus)  # before a run folder is made or an FMU built or started
    except SystemError_ as e:
        for line in e.lines():
            print(f"error: {line}", file=sys.stderr)
        return 2
    engine = args.engine
    if engine in ("auto", "compiled"):
        from .engines.compiled import compilable

        why = compilable(system)
        if why:
            print(f"engine: fmu (the FMUs in the compiled FMU master), because {why}", file=sys.stderr)
            engine = "fmu"
        else:
            engine = "compiled"
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = args.out or (REPO / "runs" / f"{system.name}-{stamp}")
    out.mkdir(parents=True, exist_ok=True)
    if engine != "compiled" or args.export_ssp or args.export_fmu:
        ensure_fmus(args.fmus, system)
    system.to_toml(out / "system.toml")
    if args.export_ssp:
        from .exchange.ssp import export_ssp

        print(f"wrote {export_ssp(system, args.fmus, args.export_ssp)}")
    if args.export_fmu:
        from .exchange.container import export_container

        print(f"wrote {export_container(system, args.fmus, args.export_fmu)}")
    try:
        if engine == "libcosim":
            from .engines.libcosim import run_libcosim

            results = run_libcosim(system, args.fmus)
            results.write(out / "results.csv")
        elif engine == "compiled":
            from .engines.compiled import run_compiled

            results = run_compiled(system, csv_path=out / "results.csv", progress=not args.no_progress)
        elif engine == "fmu":
            from .engines.fmu_master import run_fmu_compiled

            results = run_fmu_compiled(system, args.fmus, csv_path=out / "results.csv", progress=not args.no_progress)
        else:
            results = run_cosim(system, args.fmus, csv_path=out / "results.csv", progress=not args.no_progress)
    except RunFailed as e:
        (out / "error.txt").write_text(str(e) + "\n")
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as e:
        kept = getattr(e, "results", None)
        (out / "error.txt").write_text("interrupted\n")
        if kept is not None and len(kept.time):
            write_outputs(kept, system, out, plots=False)
        print(f"interrupted; the results up to the interruption are in {out}", file=sys.stderr)
        return 130
    summary = write_outputs(results, system, out, plots=not args.no_plots)
    print_summary(summary, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
