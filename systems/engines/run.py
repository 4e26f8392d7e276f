"""Which engine runs a system, and the one call that runs it: what `run`, `study` and the regression
cases call.

    results = run(system, engine="auto", fmu_dir="fmus", csv_path=None, progress=False, stop=None)
    name, why = choose(system, "auto")      # ("compiled", None) or ("fmu", "<why not compiled>")

    engine      what runs                                                    needs built FMUs
    compiled    the system's kernels in one numba loop (bit for bit the       no
                FMU co-simulation in Gauss-Seidel order)
    fmu         the FMUs stepped by our Gauss-Seidel master's loop in C       yes
    fmpy        the same master in Python over fmpy (the readable reference)  yes
    libcosim    the FMUs in libcosim (a Jacobi master), in a child process    yes
    monolithic  the equations as one ODE integrated by scipy's DOP853         no
    early       the fmpy master over FMI 3.0 FMUs, its steps landed on the    yes (FMI 3.0:
                meshes' contact onsets and the clutches' stage changes        fmu_dir/native-fmi3)
                (early return), contact_step while in contact
    auto        compiled when every block is the library's own, else fmu

Every engine follows systems.engines.protocol (the clock, the interruptions, the sink, RunFailed
and RunInterrupted).  This module is the only one that imports the engines themselves.
"""
from __future__ import annotations

import sys
from pathlib import Path

from components.errors import BadInput

NAMES = ("auto", "compiled", "fmu", "fmpy", "libcosim", "monolithic", "early")
NEEDS_FMUS = {"compiled": False, "fmu": True, "fmpy": True, "libcosim": True, "monolithic": False, "early": True}
FMI3_FOLDER = "native-fmi3"  # where the early engine finds the FMI 3.0 FMUs under the FMUs' folder


def choose(system, engine="auto"):
    """(the engine that runs the system, why it is not the one asked for or None).  `auto` and
    `compiled` take the compiled engine when every block is the library's own, else `fmu`."""
    if engine not in NAMES:
        raise BadInput(f"engine {engine!r}: expected one of {', '.join(NAMES)}")
    if engine in ("auto", "compiled"):
        from systems.engines.compiled import compilable

        why = compilable(system)
        return ("fmu", why) if why else ("compiled", None)
    return engine, None


def _holds_native(fmu_dir: Path) -> bool:
    """Does the folder hold native FMUs (their sources carry the FMI layer bk_fmi2.c)?  Python FMUs
    are not built into it then: one folder, one build."""
    import zipfile

    for fmu in sorted(fmu_dir.glob("*.fmu"))[:1]:
        try:
            with zipfile.ZipFile(fmu) as z:
                return "sources/bk_fmi2.c" in z.namelist()
        except zipfile.BadZipFile:
            return False
    return False


def ensure_fmus(fmu_dir, system, quiet=False):
    """Build the library's FMUs the system's blocks need that fmu_dir does not hold yet."""
    fmu_dir = Path(fmu_dir)
    missing = sorted({b.type for b in system.blocks.values() if b.fmu is None
                      and not (fmu_dir / f"{b.type}.fmu").exists()})
    if missing and _holds_native(fmu_dir):
        from components.fmi.c.export import native_names

        why = native_names()
        raise BadInput(f"{fmu_dir} holds native FMUs (docs/native.md) and no {', '.join(missing)}: "
                       + "; ".join(why.get(m) or f"{m}: build it with python -m components.fmi.build --native"
                                   for m in missing)
                       + ". Run the system on the Python FMUs (--fmus fmus), or on the compiled engine")
    if missing:
        from components.fmi.build import build

        if not quiet:
            print(f"building FMUs {', '.join(missing)} into {fmu_dir}", file=sys.stderr)
        build(missing, fmu_dir, quiet=True)


def fmi3_dir(fmu_dir) -> Path:
    """The FMI 3.0 FMUs the early engine steps: fmu_dir itself if it holds FMI 3.0 FMUs, else its
    native-fmi3 folder (python -m components.fmi.build --native --fmi3 --dest <it>)."""
    import zipfile

    fmu_dir = Path(fmu_dir)
    for fmu in sorted(fmu_dir.glob("*.fmu"))[:1]:
        try:
            with zipfile.ZipFile(fmu) as z:
                if b'fmiVersion="3.0"' in z.read("modelDescription.xml"):
                    return fmu_dir
        except (zipfile.BadZipFile, KeyError):
            pass
    return fmu_dir / FMI3_FOLDER


def ensure_fmi3(fmu_dir, system, quiet=False) -> Path:
    """Build the native FMI 3.0 FMUs of the system's blocks that fmi3_dir(fmu_dir) lacks; the folder."""
    folder = fmi3_dir(fmu_dir)
    missing = sorted({b.type for b in system.blocks.values() if b.fmu is None
                      and not (folder / f"{b.type}.fmu").exists()})
    if missing:
        from components.fmi.c.export import build, native_names

        why = native_names()
        cannot = [why[m] for m in missing if why.get(m)]
        if cannot:
            raise BadInput("engine early runs native FMI 3.0 FMUs: " + "; ".join(cannot))
        if not quiet:
            print(f"building native FMI 3.0 FMUs {', '.join(missing)} into {folder}", file=sys.stderr)
        build(missing, folder, quiet=True, win64=False, fmi=3)
    return folder


def run(system, engine="auto", fmu_dir=None, csv_path=None, progress=False, stop=None, **options):
    """Run the system on an engine (choose() resolves `auto`); options go to the engine itself
    (monolithic: rtol, atol, max_step, events; fmpy: order, initial_transfer; early: contact_step,
    early, trace).  Results, or
    RunFailed / RunInterrupted with the rows recorded so far."""
    engine, _ = choose(system, engine)
    if NEEDS_FMUS[engine] and fmu_dir is None:
        raise BadInput(f"engine {engine!r} runs the built FMUs: give fmu_dir")
    if engine == "compiled":
        from systems.engines.compiled import run_compiled

        return run_compiled(system, csv_path=csv_path, progress=progress, stop=stop, **options)
    if engine == "fmu":
        from systems.engines.fmu_master import run_fmu_compiled

        return run_fmu_compiled(system, fmu_dir, csv_path=csv_path, progress=progress, stop=stop, **options)
    if engine == "fmpy":
        from systems.engines.cosim import run_cosim

        return run_cosim(system, fmu_dir, csv_path=csv_path, progress=progress, stop=stop, **options)
    if engine == "early":
        from systems.engines.early import run_early

        return run_early(system, fmi3_dir(fmu_dir), csv_path=csv_path, progress=progress, stop=stop, **options)
    if engine == "libcosim":
        from systems.engines.libcosim import run_libcosim

        return run_libcosim(system, fmu_dir, stop=stop, csv_path=csv_path, **options)
    from systems.engines.monolithic import run_monolithic

    results = run_monolithic(system, stop=stop, **options)
    if csv_path is not None:  # an adaptive run is not a row stream: its output times are written at the end
        results.write(csv_path)
    return results
