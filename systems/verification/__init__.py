"""What holds the library to its numbers: the regression cases and their references (regression),
the solver-tolerance bounds of the monolithic cases (solver_tolerance), comparing two runs
(compare), and step-convergence of the co-simulation (convergence).  Above the engines and the
topologies, below the commands."""
