"""Runs many short `run`, `modes` and `study` commands, each in its own process, for the price of
one import: this process imports the CLIs once, then forks a child per case that calls the
command's main(argv) with its own working folder, stdout and stderr, and exits with main's code
(or dies by its signal).

    python -m tests.robustness.forkrun CASES.json  ->  one JSON line: [{rc, out, err}, ...]

CASES.json: [{"argv": [...], "cwd": "...", "env": {...}, "command": "run" | "modes" | "study"}, ...]
"""
from __future__ import annotations

import json
import os
import sys


def _child(case, out_path, err_path):
    os.chdir(case["cwd"])
    os.environ.update(case.get("env", {}))
    for fd, path in ((1, out_path), (2, err_path)):
        f = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        os.dup2(f, fd)
        os.close(f)
    import importlib

    main = importlib.import_module(f"systems.commands.{case.get('command', 'run')}").main
    try:
        code = main(case["argv"])
    except SystemExit as e:  # argparse
        code = e.code if isinstance(e.code, int) else 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code or 0)


def main(path):
    import systems.commands.modes  # noqa: F401 - imported once, before the forks
    import systems.commands.run  # noqa: F401
    import systems.commands.study  # noqa: F401

    cases = json.loads(open(path).read())
    results = []
    for i, case in enumerate(cases):
        out_path, err_path = f"{path}.{i}.out", f"{path}.{i}.err"
        pid = os.fork()
        if pid == 0:
            try:
                _child(case, out_path, err_path)
            finally:
                os._exit(99)
        _, status = os.waitpid(pid, 0)
        rc = os.waitstatus_to_exitcode(status)
        results.append({"rc": rc, "out": open(out_path).read(), "err": open(err_path).read()})
    print(json.dumps(results))


if __name__ == "__main__":
    main(sys.argv[1])
