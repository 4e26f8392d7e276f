"""Command line: run a topology, write results, plots and metrics into a run folder.

    run driveline [--set gear=4 --set H1=0.2 --set clutch.k_h=5e3] [--stop 1.0] [--out runs/x]
    run antibacklash | powersplit ...
    run --system my_system.toml          a system written (or edited) as TOML

--set NAME=VALUE sets a topology parameter (listed by --list, in SI and in the paper's units);
--set BLOCK.PARAM=VALUE sets a block parameter directly.  A value may carry a unit, converted to the
parameter's SI unit (pint): --set k1="0.1 N*m/deg", --set speed_rpm="50 rps", --set backlash="80 um";
a unit of the wrong dimension is an error that names the parameter.  The run folder gets
system.toml (what ran, re-runnable with --system), results.csv (with units),
metrics.json, PNG plots, and on failure error.txt beside the results
recorded up to the failure.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from pathlib import Path

from systems import topologies
from systems.commands import guard, runfolder
from systems.analysis.provenance import provenance
from systems.analysis.meshes import impact_summary
from systems.analysis.metrics import unsettled
from systems.analysis.resolution import resolution
from systems.engines import run as engines
from systems.engines.protocol import RunFailed
from systems.commands.guard import BadInput
from systems.model import System
from systems.commands.sets import apply_sets, make_system
from systems.results import steady

REPO = Path(__file__).resolve().parents[2]


def list_parameters(mod):
    """run --list: each topology parameter in SI, in the paper's unit beside it, and its source."""
    from systems.units import display

    paper = getattr(mod, "PAPER_UNITS", {})
    print(f"{'name':18s} {'value (SI)':>14} {'unit':10s} {'in the paper':>18}  source")
    for k, (v, unit, src) in mod.DEFAULTS.items():
        print(f"{k:18s} {v!r:>14} {unit:10s} {display(v, unit, paper.get(k)):>18}  {src}")


def _recorded_only(spec: dict, names: set) -> dict:
    """A topology's plot list without the signals this run did not record."""
    out = {}
    for key, value in spec.items():
        if key in ("time", "dte", "spectrum"):
            value = [n for n in value if n in names]
        elif key == "phase" and not set(value) <= names:
            continue
        out[key] = value
    return out


def write_outputs(results, system, out: Path, plots=True, plot_window="steady"):
    out.mkdir(parents=True, exist_ok=True)
    summary = {"system": system.name, "stop_s": float(results.time[-1]) if len(results.time) else 0.0}
    results.write_parquet(out / "results.parquet")  # beside the CSV: the same columns, read back fast
    if system.kind:
        mod = topologies.get(system.kind)
        summary["metrics"] = mod.metrics(results, system)
        if plots and len(results.time) > 8:
            from systems.analysis.plots import make_plots

            # a topology's file edited to hold other blocks (docs/open_systems.md) may not record them all
            spec = _recorded_only(getattr(mod, "PLOTS", {}), set(results.names))
            make_plots(results, system, out, plot_window, spec, getattr(mod, "derived", None))
    summary["engine"] = results.meta.get("engine")
    # where the run started (topologies.with_start): from rest, or at the quasi-static operating point
    summary["start"] = {"state": system.info.get("start", "rest"), "notes": system.info.get("start_notes", [])}
    # where the run's time went (the compiled engine): compile or cache load, the loop's own CPU, and
    # with the rows written as they came
    summary["timing"] = {k: results.meta[k] for k in ("compile_s", "loop_cpu_s", "run_cpu_s", "run_s")
                         if k in results.meta}
    summary["energy_residuals"] = results.meta.get("bonds", [])
    if "early_returns" in results.meta:  # the early engine (systems.engines.early): its steps and where they landed
        m = results.meta
        summary["early_return"] = {"base_step_s": m["step"], "contact_step_s": m["contact_step"],
                                   "steps": m["steps"], "early_returns": m["early_returns"],
                                   "onsets_s": m["onsets"]}
    if results.meta.get("unknown_bonds"):  # torque through another tool's FMU that declares no bond
        summary["unknown_bonds"] = results.meta["unknown_bonds"]
    window = steady(results, system) if system.kind else results
    summary["resolution"] = resolution(window, system, summary["energy_residuals"])
    summary["resolution"]["warnings"] += unsettled(summary.get("metrics") or {})
    summary["impacts"] = impact_summary(window, system)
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
    for name, m in summary.get("impacts", {}).items():
        print(f"  {'impacts/s ' + name + ' drive, back':32s} {m['drive_impacts_per_s']:.3g}, {m['back_impacts_per_s']:.3g}"
              f"  (max {1e3 * max(m['drive_v_impact_max_m_s'], m['back_v_impact_max_m_s']):.3g} mm/s)")
    for w in summary.get("resolution", {}).get("warnings", []):
        print(f"warning: {w}")


def main(argv=None):
    ap = argparse.ArgumentParser(prog="run", description=__doc__.split("\n\n")[0])
    ap.add_argument("topology", nargs="?", default="driveline", choices=topologies.NAMES)
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--system", type=Path, help="run a system TOML file instead of a topology")
    ap.add_argument("--stop", type=float, help="simulated time [s]")
    ap.add_argument("--out", type=Path, help="run folder (default runs/<system>-<time>, or under $BACKLASH_RUNS)")
    ap.add_argument("--fmus", type=Path, default=REPO / "fmus", help="folder of the built FMUs")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--plot-window", choices=("steady", "all"), default="steady",
                    help="plot the metrics' window (default) or the whole run with the window shaded")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--list", action="store_true", help="list the topology's parameters and exit")
    ap.add_argument("--export-ssp", type=Path, metavar="FILE.ssp", help="also write the system as an SSP 1.0 archive")
    ap.add_argument("--export-fmu", type=Path, metavar="FILE.fmu",
                    help="also write the system as one FMU (fmpy Container FMU holding the block FMUs; with "
                         "--native: the compiled engine's loop in C, no Python on the target, docs/native.md)")
    ap.add_argument("--native", action="store_true",
                    help="with --export-fmu: one native FMU of the whole system (linux64, win64, sources)")
    ap.add_argument("--engine", choices=engines.NAMES, default="auto",
                    help="compiled: the system's kernels in one numba loop (bit for bit the FMU co-simulation, "
                         "~1000x faster); fmu: the FMUs stepped by our master's loop in C; fmpy: the same master "
                         "in Python (the readable reference); libcosim: the FMUs in libcosim; monolithic: one "
                         "scipy ODE (DOP853, the yardstick); early: the fmpy master over the FMI 3.0 FMUs with "
                         "its steps landed on the contact onsets (early return); auto (default): compiled when "
                         "every block is ours, else fmu")
    ap.add_argument("--contact-step", type=float, metavar="S",
                    help="with --engine early: the step while a gear mesh is in contact (default: the step / 20; "
                         "docs/convergence.md, 'Contact onsets')")
    ap.add_argument("--force", action="store_true", help="write into an --out folder that holds results")
    ap.add_argument("--debug", action="store_true", help="show the traceback of an error")
    args = ap.parse_args(argv)
    return guard.run(lambda: _main(args), debug=args.debug)


def _load(args) -> System:
    """The system to run, checked: any problem is bad input (exit 2) before a folder is made."""
    if args.system:
        system = apply_sets(System.from_toml(args.system), args.set)
        if args.stop is not None:  # --stop 0 is refused by validation, not ignored
            system.stop = args.stop
    else:
        system = make_system(args.topology, args.set, args.stop)
    system.validate(args.fmus)  # before a run folder is made or an FMU built or started
    return system


def _check_target(what, path):
    """An export target that cannot be written is bad input, found before the run folder is made."""
    path = Path(path)
    if path.is_dir():
        raise BadInput(f"--export-{what} {str(path)!r} is a folder; give a file name")
    existed = path.exists()
    try:  # a real probe: permissions alone do not tell (root, read-only mounts, /proc)
        with open(path, "ab"):
            pass
    except OSError as e:
        raise BadInput(f"--export-{what} {str(path)!r}: cannot write it: {e.strerror or e}") from None
    if not existed:
        path.unlink()


def _export(what, path, write):
    try:
        print(f"wrote {write()}")
    except OSError as e:
        raise BadInput(f"--export-{what} {str(path)!r}: cannot write it: {e.strerror or e}") from None


def _run_engine(engine, system, args, out):
    options = {}
    if engine == "early":
        options["contact_step"] = args.contact_step if args.contact_step is not None else system.step / CONTACT_STEPS
    return engines.run(system, engine, fmu_dir=args.fmus, csv_path=out / "results.csv",
                       progress=not args.no_progress and engine not in ("libcosim", "monolithic"), **options)


# --engine early's default contact step, the step / 20: at the driveline's 5e-6 s, 2.5e-7 s, which puts
# its first two contact onsets within 1e-7 s of the event-located reference (docs/convergence.md)
CONTACT_STEPS = 20


def _keep(kept, system, out, why):
    """error.txt and the metrics of the rows that ran (a failure in the metrics of a short run
    must not hide the run's own error)."""
    (out / "error.txt").write_text(why + "\n")
    if kept is not None and len(kept.time):
        import warnings

        import numpy as np

        try:
            # rows up to a divergence overflow in the metrics' squares: expected, and not the news
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                write_outputs(kept, system, out, plots=False)
        except Exception as e:  # noqa: BLE001
            print(f"warning: no metrics for the rows kept: {guard.first_line(e)}", file=sys.stderr)


def _main(args):
    if args.list:
        list_parameters(topologies.get(args.topology))
        return 0
    system = _load(args)
    engine, why = engines.choose(system, args.engine)
    if why:
        print(f"engine: {engine} (the FMUs in the compiled FMU master), because {why}", file=sys.stderr)
    if args.contact_step is not None and engine != "early":
        raise BadInput(f"--contact-step is the early engine's (--engine early), not the {engine} engine's")
    if args.contact_step is not None and not args.contact_step > 0.0:
        raise BadInput(f"--contact-step {args.contact_step!r}: allowed > 0 s")
    try:
        out = (runfolder.given_folder(args.out, args.force) if args.out
               else runfolder.new_folder(os.environ.get("BACKLASH_RUNS") or REPO / "runs", system.name))
    except runfolder.FolderError as e:
        raise BadInput(str(e)) from None
    if args.native and not args.export_fmu:
        with contextlib.suppress(OSError):
            out.rmdir()
        raise BadInput("--native writes the system as one native FMU: give --export-fmu FILE.fmu too (the native "
                       "block FMUs: python -m components.fmi.build --native)")
    try:
        for what, path in (("ssp", args.export_ssp), ("fmu", args.export_fmu)):
            if path:
                _check_target(what, path)
    except BadInput:
        with contextlib.suppress(OSError):
            out.rmdir()  # the folder just made for a run that will not happen (only if empty)
        raise
    if (engines.NEEDS_FMUS[engine] and engine != "early") or args.export_ssp or (args.export_fmu and not args.native):
        engines.ensure_fmus(args.fmus, system)
    if engine == "early":
        engines.ensure_fmi3(args.fmus, system)
    system.to_toml(out / "system.toml")
    if args.export_ssp:
        from systems.exchange.ssp import export_ssp

        _export("ssp", args.export_ssp, lambda: export_ssp(system, args.fmus, args.export_ssp))
    if args.export_fmu and args.native:
        from systems.exchange.native_fmu import export_native_fmu

        _export("fmu", args.export_fmu, lambda: export_native_fmu(system, args.export_fmu))
    elif args.export_fmu:
        from systems.exchange.container import export_container

        _export("fmu", args.export_fmu, lambda: export_container(system, args.fmus, args.export_fmu))
    try:
        results = _run_engine(engine, system, args, out)
    except RunFailed as e:
        _keep(e.results, system, out, str(e))
        print(f"error: {e}", file=sys.stderr)
        return guard.EXIT_FAILED
    except KeyboardInterrupt as e:
        guard.shield()
        kept = getattr(e, "results", None)
        n = len(kept.time) if kept is not None else 0
        _keep(kept, system, out, f"interrupted at t = {kept.time[-1]:.6g} s" if n else "interrupted before the first step")
        print(f"interrupted; the results up to the interruption ({n} rows) are in {out}", file=sys.stderr)
        if getattr(e, "writing_error", None) is not None:  # a full disk under the interruption
            print(f"error: writing the rows failed too: {e.writing_error}", file=sys.stderr)
        return guard.EXIT_INTERRUPTED
    except Exception as e:  # noqa: BLE001 - e.g. an initialization failure: named, error.txt in the run folder
        if args.debug:
            raise
        why = f"run of {system.name!r} failed: {guard.first_line(e)}"
        _keep(None, system, out, why)
        print(f"error: {why}; see {out / 'error.txt'}", file=sys.stderr)
        return guard.EXIT_FAILED
    summary = write_outputs(results, system, out, plots=not args.no_plots, plot_window=args.plot_window)
    print_summary(summary, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
