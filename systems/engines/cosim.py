"""Run a System as a co-simulation of FMUs with our fmpy master.

    results = run_cosim(system, fmu_dir, csv_path=None, progress=False)
    results = run_cosim(system, fmu_dir, order="jacobi", initial_transfer=False)   # as fmpy.ssp

At every communication point t_n the algorithm (systems.engines.algorithms: Gauss-Seidel by
default, or Jacobi) sets the inputs, then the observers (systems.engines.observers) read: the
bond energies, the finite-value check of the recorded variables, the recorded arrays and the
CSV file; then every FMU steps.  Results.meta holds the bonds' energy residuals and the step.
"""
from __future__ import annotations

from .algorithms import algorithm
from .compiled import RunInterrupted, _deferred_interrupts
from .bonds import BondEnergies
from .fmu import Fmu
from .master import Master, StepFailed
from .observers import CsvFile, FiniteCheck, Progress, Samples, Series


class RunFailed(RuntimeError):
    def __init__(self, message, results, csv_path=None, cause=None):
        super().__init__(message)
        self.results, self.csv_path, self.cause = results, csv_path, cause


def _instantiate(system, fmu_dir) -> dict:
    """An Fmu per block, or none (the ones made are freed) if one fails."""
    fmus = {}
    try:
        for name in system.blocks:
            fmus[name] = Fmu(system.fmu_path(name, fmu_dir), name)
    except Exception:
        for f in fmus.values():
            f.free()
        raise
    return fmus


def run_cosim(system, fmu_dir, csv_path=None, progress=False, stop=None, order="gauss-seidel",
              initial_transfer=True):
    # SIGINT/SIGTERM wait for the next point, and a second one cannot cut the FMUs' cleanup short
    with _deferred_interrupts() as interrupted:
        return _run(system, fmu_dir, csv_path, progress, stop, order, initial_transfer, interrupted)


def _run(system, fmu_dir, csv_path, progress, stop, order, initial_transfer, interrupted):
    stop = system.stop if stop is None else stop
    h = system.step
    every = max(1, int(round((system.output_interval or h) / h)))
    n_steps = int(round(stop / h))
    algo = algorithm(order, initial_transfer)
    system.validate(fmu_dir)
    units = [system.ports(r.split(".", 1)[0], fmu_dir)[r.split(".", 1)[1]].unit for r in system.record]
    fmus = _instantiate(system, fmu_dir)
    try:
        master = Master(fmus, system.fmu_connections())
        master.initialize(0.0, stop, {name: b.fmu_parameters()
                                      for name, b in system.blocks.items()})
        samples = Samples(system, master.fmus, every, units)
        bonds, series = BondEnergies(system, master, h), Series(samples)
        observers = [bonds, FiniteCheck(samples), series]
        if csv_path:
            observers.append(CsvFile(csv_path, samples))
        if progress:
            observers.append(Progress(n_steps, system.name))
        try:
            for n in range(n_steps + 1):
                if interrupted["signal"] is not None:  # between two points: every row kept is whole
                    raise KeyboardInterrupt
                t = n * h
                algo.before(master, n, t)
                for o in observers:
                    o.observe(n, t)
                if n == n_steps:
                    break
                algo.after(master, t, h)
        except KeyboardInterrupt:
            for o in observers:
                o.close()
            raise RunInterrupted(series.results(meta={"bonds": bonds.as_dicts(), "step": h,
                                                      "engine": f"fmpy-{algo.name}"}), csv_path) from None
        except StepFailed as e:
            where = (f"; results up to t = {series.times[-1]:.6g} s are in {csv_path}"
                     if csv_path and series.times else "")
            raise RunFailed(f"run of {system.name!r} stopped: {e}{where}", series.results(), csv_path, e) from None
        finally:
            for o in observers:
                o.close()
    finally:
        for f in fmus.values():
            f.free()
    return series.results(meta=_with_unknown({"bonds": bonds.as_dicts(), "step": h, "engine": f"fmpy-{algo.name}"},
                                             system))


def _with_unknown(meta, system):
    """The torque connections through another tool's FMU whose bond nobody declared (bonds.py)."""
    from .bonds import unknown_bonds

    unknown = unknown_bonds(system)
    if unknown:
        meta["unknown_bonds"] = unknown
    return meta
