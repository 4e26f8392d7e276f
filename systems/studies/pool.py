"""Where the points run: worker processes (systems.studies.worker) on this machine, or on a
Dask cluster, each with a wall-clock limit per point that kills the worker past it.

Both executors take tasks (one point, or a continuation line's points in order) and yield
events, one per finished point:

    ("point", task, i, outcome, end_state)     point i of the task finished (ok or failed)
    ("lost", task, i, status, message)         point i did not finish: "timeout" (killed past the
                                               limit) or "failed" (its worker died); the task's
                                               later points did not run
    ("done", task)                             the task is over

A worker is a separate process in its own session: a Ctrl-C in the terminal reaches only the
study, which decides what to stop; a point that hangs or crashes takes only its worker along,
and a new one takes its place.
"""
from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  # the checkout whose systems/ the workers must import


class Worker:
    """One worker process and the task it is running."""

    def __init__(self):
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
        self.proc = subprocess.Popen([sys.executable, "-m", "systems.studies.worker"], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, env=env, start_new_session=True)
        os.set_blocking(self.proc.stdout.fileno(), False)
        self.buf = b""
        self.timeout = None
        self.task = None
        self.next_i = 0
        self.deadline = None
        self.ready = False  # imports done: a point's time limit counts from then

    def _arm(self):
        self.deadline = time.monotonic() + self.timeout if (self.timeout and self.ready) else None

    def send(self, task, timeout):
        self.task, self.next_i, self.timeout = task, 0, timeout
        self._arm()
        self.proc.stdin.write((json.dumps(task) + "\n").encode())
        self.proc.stdin.flush()

    def messages(self):
        """The complete lines available now; None once the process has gone."""
        try:
            chunk = os.read(self.proc.stdout.fileno(), 1 << 20)
        except BlockingIOError:
            return []
        if not chunk:
            return None
        self.buf += chunk
        *lines, self.buf = self.buf.split(b"\n")
        return [json.loads(line) for line in lines if line.strip()]

    def events(self, msgs):
        out = []
        for m in msgs:
            if m.get("ready"):
                self.ready = True
                if self.task is not None:
                    self._arm()
            elif m.get("done"):
                out.append(("done", self.task))
                self.task, self.deadline = None, None
            else:
                out.append(("point", self.task, m["i"], m["outcome"], m.get("end_state")))
                self.next_i = m["i"] + 1
                self._arm()
        return out

    def kill(self):
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        self.proc.wait()

    def stop(self):
        try:
            self.proc.stdin.write(b'{"stop": true}\n')
            self.proc.stdin.flush()
        except OSError:
            pass

    def close(self):
        try:
            self.proc.stdin.close()
        except OSError:
            pass


class LocalPool:
    """n worker processes on this machine."""

    def __init__(self, n, timeout=None):
        self.n, self.timeout = max(1, int(n)), timeout
        self.workers = [Worker() for _ in range(self.n)]
        self.sel = selectors.DefaultSelector()
        for w in self.workers:
            self.sel.register(w.proc.stdout, selectors.EVENT_READ, w)

    @property
    def capacity(self):
        return self.n

    def idle(self):
        return [w for w in self.workers if w.task is None]

    def busy(self):
        return any(w.task is not None for w in self.workers)

    def submit(self, task):
        self.idle()[0].send(task, self.timeout)

    def stop(self):
        for w in self.workers:
            if w.task is not None:
                w.stop()

    def _replace(self, w):
        self.sel.unregister(w.proc.stdout)
        w.kill()
        new = Worker()
        self.workers[self.workers.index(w)] = new
        self.sel.register(new.proc.stdout, selectors.EVENT_READ, new)

    def poll(self, wait=0.2):
        events = []
        for key, _ in self.sel.select(timeout=wait):
            w = key.data
            msgs = w.messages()
            if msgs is None:  # the worker died (a crash in an FMU, killed from outside)
                task, i = w.task, w.next_i
                code = w.proc.poll()
                self._replace(w)
                if task is not None:
                    events += [("lost", task, i, "failed", f"worker process exited with code {code}"), ("done", task)]
                continue
            events += w.events(msgs)
        now = time.monotonic()
        for w in list(self.workers):
            if w.task is not None and w.deadline is not None and now > w.deadline:
                task, i = w.task, w.next_i
                self._replace(w)
                events += [("lost", task, i, "timeout", f"timeout: still running after {self.timeout:g} s; "
                                                       "the worker was killed"), ("done", task)]
        return events

    def close(self, kill=False):
        for w in self.workers:
            w.kill() if kill else w.close()
        deadline = time.monotonic() + 5.0
        for w in self.workers:
            try:
                w.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                w.kill()
        self.sel.close()


# -- Dask --------------------------------------------------------------------------------------
_local = None


def run_on_dask_worker(task, timeout):
    """Runs in a Dask worker: the task through a worker process of its own, kept between tasks
    (one per Dask worker thread), so a timeout or a crash kills that process, not the Dask worker.
    Returns the task's events."""
    import threading

    global _local
    if _local is None:
        _local = threading.local()
    w = getattr(_local, "worker", None)
    if w is None or w.proc.poll() is not None:
        w = _local.worker = Worker()
    w.send(task, timeout)
    events = []
    sel = selectors.DefaultSelector()
    sel.register(w.proc.stdout, selectors.EVENT_READ)
    try:
        while True:
            sel.select(timeout=0.2)
            msgs = w.messages()
            if msgs is None:
                code = w.proc.poll()
                _local.worker = None
                return events + [("lost", task, w.next_i, "failed", f"worker process exited with code {code}"),
                                 ("done", task)]
            events += w.events(msgs)
            if events and events[-1][0] == "done":
                return events
            if w.deadline is not None and time.monotonic() > w.deadline:
                w.kill()
                _local.worker = None
                return events + [("lost", task, w.next_i, "timeout", f"timeout: still running after {timeout:g} s; "
                                                                    "the worker was killed"), ("done", task)]
    finally:
        sel.close()


class DaskPool:
    """Tasks on a dask.distributed cluster (a scheduler address, or a Client's cluster).  A
    task's events come back when the task ends: on a continuation line, its points are stored
    together when the line is done."""

    def __init__(self, scheduler, timeout=None):
        from distributed import Client

        if hasattr(scheduler, "submit"):
            self.client = scheduler
        else:
            try:
                self.client = Client(scheduler, timeout="20s")
            except (OSError, TimeoutError) as e:
                raise ConnectionError(f"cannot reach the Dask scheduler {scheduler!r}: {e}") from None
        self.own = not hasattr(scheduler, "submit")
        self.timeout = timeout
        self.futures = set()
        workers = self.client.scheduler_info().get("workers", {})
        self.n = max(1, sum(w.get("nthreads", 1) for w in workers.values()))

    @property
    def capacity(self):
        return 2 * self.n  # one queued behind each running task keeps the workers fed

    def idle(self):
        return [None] * max(0, self.capacity - len(self.futures))

    def busy(self):
        return bool(self.futures)

    def stop(self):
        """Dask cannot stop a running task between two points: the study's points in flight
        are abandoned (they run again when the study is resumed)."""
        for f in self.futures:
            f.cancel()
        self.futures.clear()

    def submit(self, task):
        self.futures.add(self.client.submit(run_on_dask_worker, task, self.timeout, pure=False))

    def poll(self, wait=0.2):
        from distributed import wait as dwait

        if not self.futures:
            time.sleep(wait)
            return []
        try:
            done, _ = dwait(list(self.futures), timeout=wait, return_when="FIRST_COMPLETED")
        except TimeoutError:
            done = set()
        events = []
        for f in done:
            self.futures.discard(f)
            try:
                events += [tuple(e) for e in f.result()]
            except Exception as e:  # noqa: BLE001 - the task itself failed on the cluster
                raise RuntimeError(f"a study task failed on the Dask cluster: {e}") from e
        return events

    def close(self, kill=False):
        if kill:
            for f in self.futures:
                f.cancel()
        if self.own:
            self.client.close()
