"""Run a System as a co-simulation of FMUs with our fmpy master.

    results = run_cosim(system, fmu_dir, csv_path=None, progress=False)
    results = run_cosim(system, fmu_dir, order="jacobi", initial_transfer=False)   # as fmpy.ssp

At every communication point t_n the algorithm (systems.engines.algorithms: Gauss-Seidel by
default, or Jacobi) sets the inputs, then the observers (systems.engines.observers) read: the
bond energies, the finite-value check of the recorded variables, the recorded arrays and the
CSV file; then every FMU steps.  Results.meta holds the bonds' energy residuals and the step.
"""
from __future__ import annotations

from systems.engines.algorithms import algorithm
from systems.engines.bonds import BondEnergies, with_unknown
from systems.engines.fmu import instantiate
from systems.engines.master import Master, StepFailed
from systems.engines.observers import FiniteCheck, Recording, Samples, Ticks
from systems.engines.observation import Observation
from systems.engines.protocol import Clock, Sink, deferred_interrupts


def run_cosim(system, fmu_dir, csv_path=None, progress=False, stop=None, order="gauss-seidel",
              initial_transfer=True):
    return run_with(system, fmu_dir, csv_path, progress, stop, algorithm(order, initial_transfer))


def run_with(system, fmu_dir, csv_path, progress, stop, algo, make_fmus=instantiate, variable_steps=False):
    """The run over the FMUs make_fmus(system, fmu_dir) gives, stepped by algo (before/after, as
    systems.engines.algorithms; with variable_steps it also has bind(master, system, bonds),
    sums the bond energies itself and adds meta()): systems.engines.early's too."""
    # SIGINT/SIGTERM wait for the next point, and a second one cannot cut the FMUs' cleanup short
    with deferred_interrupts() as interrupted:
        return _run(system, fmu_dir, csv_path, progress, stop, algo, make_fmus, variable_steps, interrupted)


def _run(system, fmu_dir, csv_path, progress, stop, algo, make_fmus, variable_steps, interrupted):
    clock = Clock.of(system, stop)
    h, n_steps = clock.h, clock.n_steps
    system.validate(fmu_dir)
    units = [system.ports(r.split(".", 1)[0], fmu_dir)[r.split(".", 1)[1]].unit for r in system.record]
    fmus = make_fmus(system, fmu_dir)
    try:
        master = Master(fmus, system.fmu_connections())
        master.initialize(0.0, clock.stop, {name: b.fmu_parameters()
                                            for name, b in system.blocks.items()})
        obs = Observation.of(system, clock, units)
        samples = Samples(obs, system, master.fmus)
        bonds = BondEnergies(obs.bonds, system, master, h, driven=variable_steps)
        if variable_steps:
            algo.bind(master, system, bonds)
        sink = Sink(obs.record, obs.units, clock, csv_path, progress, system.name)  # last: it starts the writer
        observers = [bonds, FiniteCheck(samples), Recording(samples, sink), Ticks(sink)]

        def meta():
            out = {"bonds": bonds.as_dicts(), "step": h, "engine": f"fmpy-{algo.name}"}
            return out | algo.meta() if variable_steps else out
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
            raise sink.interrupted(meta()) from None
        except StepFailed as e:
            for o in observers:
                o.close()
            raise sink.failed(system, e, meta()) from None
        finally:
            for o in observers:
                o.close()
            sink.close()
    finally:
        for f in fmus.values():
            f.free()
    return sink.results(with_unknown(meta(), system))
