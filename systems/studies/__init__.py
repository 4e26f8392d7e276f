"""Parameter studies: a study file -> points -> worker processes or a Dask cluster -> one table.

    study studies/example.toml [--workers 2 | --scheduler tcp://host:8786] [--out DIR]

    from systems.studies import load, run_study
    result = run_study(load("studies/example.toml"), workers=2)

Modules, one job each: spec (the study file), points (each point's System and key), runner
(one point in-process), carry (what a continuation hands on), worker (the worker process),
pool (local workers or Dask, with the per-point time limit), store (point files and the
table), study (the loop that ties them); the `study` command is systems.commands.study.  docs/studies.md.
"""
from systems.studies.spec import Study, StudyError, load, parse
from systems.studies.study import StudyResult, run_study

__all__ = ["Study", "StudyError", "StudyResult", "load", "parse", "run_study"]
