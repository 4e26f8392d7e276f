"""The worker process: runs tasks it reads as JSON lines on stdin, one JSON line per point out.

    python -m systems.studies.worker

A task is {"id", "points": [point, ...], "state": carried state or null, "carry": bool,
"fmu_dir"}; for each point, in order, it answers {"id", "i", "outcome", "end_state"}, then
{"id", "done": true}.  On a continuation line (carry) a failed point ends the task: the next
point would have no state to start from; so does {"stop": true} (the study is stopping): the
line ends after its running point.  The process keeps what it compiled between tasks,
so the points of one system structure share one compiled loop (systems.engines.compiled keys
it by the generated source, which holds no parameter values).

It says {"ready": true} once its imports are done (the per-point time limit counts from then).
It stops when stdin closes (its parent is gone, even if killed with SIGKILL): a reader thread
sees the end of the file and exits the process, at the latest when the running point's
current chunk of steps returns.  Anything else the engines print goes to stderr; stdout is
the protocol's alone.
"""
from __future__ import annotations

import json
import os
import queue
import signal
import sys
import threading


def _reader(tasks: queue.Queue, stop: threading.Event):
    for line in sys.stdin:
        line = line.strip()
        if line:
            msg = json.loads(line)
            if msg.get("stop"):
                stop.set()
            else:
                tasks.put(msg)
    os._exit(0)  # the parent closed the pipe or died: nothing to report to any more


def serve(out):
    from systems.engines import compiled  # noqa: F401 - numba and the engines imported before the first point's clock
    from systems.studies.runner import run_point, software

    tasks: queue.Queue = queue.Queue()
    stop = threading.Event()
    threading.Thread(target=_reader, args=(tasks, stop), daemon=True).start()

    def send(msg):
        out.write(json.dumps(msg) + "\n")
        out.flush()

    software()
    send({"ready": True})

    while True:
        task = tasks.get()
        state = task.get("state")
        for i, point in enumerate(task["points"]):
            outcome, end = run_point(point, state, task.get("fmu_dir"), want_state=task.get("carry", False))
            send({"id": task["id"], "i": i, "outcome": outcome, "end_state": end})
            if task.get("carry"):
                if outcome["status"] != "ok" or stop.is_set():
                    break
                state = end
        send({"id": task["id"], "done": True})


def main():
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when a study stops
    out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)  # stray prints of the engines go to stderr, not into the protocol
    serve(out)


if __name__ == "__main__":
    main()
