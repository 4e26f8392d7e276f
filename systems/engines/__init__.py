"""What runs a system.  Each engine is one function run_<engine>(system, ...) -> Results:

    cosim.run_cosim(system, fmu_dir, order="gauss-seidel" | "jacobi")   # our master over fmpy
    monolithic.run_monolithic(system)                                   # one scipy ODE, the yardstick
    libcosim.run_libcosim(system, fmu_dir, ssp=None)                    # the Open Simulation Platform

Under cosim: fmu (the FMU host), master (transfers and steps), algorithms (their order),
observers and bonds (what is read at every communication point).
"""
