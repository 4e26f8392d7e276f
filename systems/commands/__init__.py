"""The commands, the top layer: `run` (run.py), `study` (study.py), `modes` (modes.py), their shared
--set parsing (sets.py), how a command ends (guard.py: exit codes, signals, temporary folders)
and the run folders (runfolder.py).  Nothing below imports from here."""
