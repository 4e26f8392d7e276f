"""What runs a system: systems.engines.run.run(system, engine="auto", ...) -> Results.

The run protocol every engine follows is in protocol.py (the clock, deferred interrupts, the
sink of recorded rows, RunFailed and RunInterrupted); run.py chooses and calls the engine.
The engines, side by side (none imports another):

    compiled.run_compiled(system)                       # the kernels in one numba loop
    fmu_master.run_fmu_compiled(system, fmu_dir)        # our Gauss-Seidel master in C over the FMUs
    cosim.run_cosim(system, fmu_dir, order=...)         # the same master in Python over fmpy
    libcosim.run_libcosim(system, fmu_dir, ssp=None)    # the Open Simulation Platform
    monolithic.run_monolithic(system)                   # one scipy ODE, the yardstick

What the FMU engines share: fmu (the FMU host), master (transfers and steps), algorithms (their
order), observers and bonds (what is read at every communication point).  docs/architecture.md.
"""
