"""Systems layer: FMUs wired into drivelines and run.

model/ what a system is, engines/ what runs it, exchange/ what other tools read (SSP,
Container FMU, modelDescription), analysis/ what is made of a run, topologies/ the papers'
systems, cli.py the `run` command.
"""
