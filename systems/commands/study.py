"""The `study` command: run a study file, or resume it (the same command again).

    study studies/example.toml                   local worker processes, one per core
    study studies/example.toml --workers 2
    study studies/example.toml --scheduler tcp://host:8786    a dask.distributed cluster
    study studies/example.toml --out runs/mine   the study folder (default runs/studies/<name>)
    study studies/example.toml --retry-failed    run the failed and timed-out points again
    study studies/example.toml --list            the points and their keys, nothing run
    study plot runs/studies/example metric --x k1 --y RI --group gear     plots of the table
                                                 (systems.studies.plots: metric, speed, spectra, states)
    study fit studies/fit.toml [--workers 2]     the study's [fit]: its free parameters fitted to its
                                                 targets (systems.studies.fit; resumable)

Exit status: 0 when every point has a result (failed points are results: see the status
column), 2 for a study file that cannot run (or a scheduler that cannot be reached), 130 when stopped by SIGINT/SIGTERM.
"""
from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from systems.commands import guard
from systems.commands.guard import BadInput
from systems.commands.runfolder import writable
from systems.studies.points import iter_points
from systems.studies.spec import load
from systems.studies.study import default_out, run_study


def main(argv=None):
    argv = list(argv if argv is not None else sys.argv[1:])
    if argv[:1] == ["plot"]:
        from systems.studies.plots import main as plot_main

        return plot_main(argv[1:])
    if argv[:1] == ["fit"]:
        return fit_main(argv[1:])
    ap = _parser("study", __doc__.split("\n\n")[0], "the study file (TOML; docs/studies.md)",
                 "study folder (default runs/studies/<study name>)")
    ap.add_argument("--scheduler", metavar="ADDRESS", help="run on this dask.distributed scheduler instead")
    ap.add_argument("--retry-failed", action="store_true", help="run failed and timed-out points again")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--list", action="store_true", help="list the points and their keys and exit")
    args = ap.parse_args(argv)
    return guard.run(lambda: _main(args), debug=args.debug)


def _parser(prog, description, file_help, out_help):
    """The options `study` and `study fit` share: the file, --workers, --out, --fmus, --debug."""
    ap = argparse.ArgumentParser(prog=prog, description=description)
    ap.add_argument("file", type=Path, help=file_help)
    ap.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    ap.add_argument("--out", type=Path, help=out_help)
    ap.add_argument("--fmus", type=Path, help="folder of the built FMUs (engines fmu, fmpy, libcosim)")
    ap.add_argument("--debug", action="store_true", help="show the traceback of an error")
    return ap


def _loaded(args):
    """The study file, once --workers is known to be usable."""
    if args.workers is not None and args.workers < 1:
        raise BadInput(f"--workers {args.workers}: at least 1 (the default is one per core)")
    return load(args.file)


def _main(args):
    study = _loaded(args)
    if args.list:
        for p in iter_points(study):  # made as printed: a 10^6-point grid starts listing at once
            where = f" line {p.line} {p.branch}" if p.line is not None else ""
            print(f"{p.index:5d} {p.key}{where} {p.engine} {p.values}", flush=p.index < 100)
        return 0
    out = writable(args.out or default_out(study), "--out", "the study folder")
    try:
        result = run_study(study, out=out, workers=args.workers, scheduler=args.scheduler, fmu_dir=args.fmus,
                           retry_failed=args.retry_failed, progress=not args.no_progress)
    except ConnectionError as e:
        raise BadInput(str(e)) from None
    counts = ", ".join(f"{n} {s}" for s, n in result.counts.items() if n)
    print(f"study {study.name}: {counts or 'no points finished'} ({result.ran} run now, {result.reused} kept) "
          f"-> {result.table}")
    if result.interrupted:
        again = ["study", str(args.file)] + (["--out", str(args.out)] if args.out else []) \
            + (["--scheduler", args.scheduler] if args.scheduler else [])
        print(f"interrupted; the finished points are kept in {result.out / 'points'}; resume with: "
              f"{' '.join(shlex.quote(a) for a in again)}", file=sys.stderr)
        return guard.EXIT_INTERRUPTED
    return 0


def fit_main(argv):
    ap = _parser("study fit", "fit a study's [fit] free parameters to its targets",
                 "the study file with a [fit] table (docs/studies.md, 'Calibration')",
                 "fit folder (default runs/fits/<study name>)")
    args = ap.parse_args(argv)
    return guard.run(lambda: _fit(args), debug=args.debug)


def _fit(args):
    from systems.studies.fit import run_fit

    study = _loaded(args)
    if study.fit is None:
        raise BadInput(f"{args.file}: no [fit] table (docs/studies.md, 'Calibration')")
    out = writable(args.out or default_out(study).parent.parent / "fits" / study.name, "--out", "the fit folder")
    s = run_fit(study, out, workers=args.workers, fmu_dir=args.fmus)
    best = ", ".join(f"{k} = {v:.6g}" for k, v in s["best"].items())
    per = f", {s['chi2_per_dof']:.3g} per degree of freedom" if s["chi2_per_dof"] is not None else ""
    print(f"fit {study.name}: {best}; chi2 {s['chi2']:.4g}{per} ({s['search']['evaluations']} evaluations, "
          f"{s['search']['reused']} kept) -> {out / 'fit.json'}")
    for f in s["free"]:
        lo, hi = f["slice_ci95"]
        print(f"  {f['name']}: 95 % slice [{'its lower bound' if lo is None else format(lo, '.4g')}, "
              f"{'its upper bound' if hi is None else format(hi, '.4g')}] of range {f['range']} ({f['source']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
