"""The run protocol every engine follows, written once: the clock, the interruptions, where the
recorded rows go, and how a run that stops says so.

    clock = Clock.of(system, stop)           # h, the output interval as a whole number of steps, n_steps
    with deferred_interrupts() as flag:      # SIGINT/SIGTERM/SIGHUP set flag["signal"]; the loop looks
        sink = Sink(system.record, units, clock, csv_path, progress, system.name)
        ... sink.add(rows, n0) ... sink.advanced(n_from, n_to) ...
        raise sink.failed(system, error, meta)        # RunFailed: "... results up to t = ... are in ..."
        raise sink.interrupted(meta)                  # RunInterrupted, the rows so far
        return sink.results(meta)

An engine is a loop that moves the clock and hands its rows to the sink; the sink writes them as
they come (systems.engines.rows: the CSV and a .npy beside it, or memory) and moves the progress
bar.  No engine imports another: what two of them share is here, in the FMU host (fmu.py), the
master (master.py) or the bonds (bonds.py).  Which engine runs a system is decided in
systems.engines.run.
"""
from __future__ import annotations

import contextlib
import signal
import threading
from dataclasses import dataclass

from components.errors import RunError

from systems.engines.rows import Rows

# the signals that interrupt a run cleanly: every engine's deferred handler, and the commands' guard
INTERRUPTS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class RunFailed(RunError):
    """A run that stopped (a refused FMU call, a non-finite value, a kernel that raised): `results`
    holds every row recorded before it, `cause` the engine's own error (a StepFailed)."""

    def __init__(self, message, results, csv_path=None, cause=None):
        super().__init__(message)
        self.results, self.csv_path, self.cause = results, csv_path, cause


class RunInterrupted(KeyboardInterrupt):
    """SIGINT, SIGTERM or SIGHUP during a run, taken at a clean point: `results` holds the rows so far."""

    def __init__(self, results, csv_path=None):
        super().__init__("interrupted")
        self.results, self.csv_path = results, csv_path


def stopped(system, error, results, csv_path=None, cause=None) -> RunFailed:
    """The one way a run says it stopped: what stopped it, and where the rows before it are."""
    where = (f"; results up to t = {results.time[-1]:.6g} s are in {csv_path}"
             if (csv_path and len(results.time)) else "")
    return RunFailed(f"run of {system.name!r} stopped: {error}{where}", results, csv_path,
                     error if cause is None and isinstance(error, BaseException) else cause)


@dataclass(frozen=True)
class Clock:
    """A fixed-step run: t_n = n h for n = 0 .. n_steps, a row recorded every `every` points."""

    h: float
    stop: float
    every: int
    n_steps: int

    @classmethod
    def of(cls, system, stop=None) -> "Clock":
        stop = system.stop if stop is None else stop
        h = system.step
        return cls(h, stop, max(1, int(round((system.output_interval or h) / h))), int(round(stop / h)))

    def chunk(self, steps: int) -> int:
        """A chunk length near `steps` that is a whole number of output intervals, so that every
        chunk starts on an output time."""
        return max(self.every, steps - steps % self.every)


@contextlib.contextmanager
def on_interrupts(handler):
    """handler(signum, frame) for every one of the INTERRUPTS inside the block, the previous
    handlers back after it.  Outside the main thread signals cannot be handled: nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.signal(s, handler) for s in INTERRUPTS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextlib.contextmanager
def deferred_interrupts():
    """The INTERRUPTS set a flag that the run checks at its clean points (between two points or two
    chunks), so the rows kept are whole, in memory and in the files alike (outside the main
    thread the flag stays clear)."""
    flag = {"signal": None}

    def handler(signum, frame):
        flag["signal"] = signum

    with on_interrupts(handler):
        yield flag


class Progress:
    """A tqdm bar over the steps of a run (tqdm is imported only when a bar is asked for)."""

    def __init__(self, n_steps, desc):
        from tqdm import tqdm

        self.bar = tqdm(total=n_steps, unit="step", desc=desc, mininterval=0.5)

    def update(self, steps):
        self.bar.update(steps)

    def close(self):
        self.bar.close()


class Sink:
    """Where every engine's recorded rows go, with the progress bar and the words of a run that
    stops.  rows are recorded from point n0 on, one every clock.every points."""

    def __init__(self, names, units, clock: Clock, csv_path=None, progress=False, desc="", every_step=()):
        self.clock, self.csv_path = clock, csv_path
        self.rows = Rows(names, units, csv_path, every_step)
        self.bar = Progress(clock.n_steps, desc) if progress else None

    def add(self, rows, n0, every_step=None):
        self.rows.add(rows, n0, self.clock.every, self.clock.h, every_step)

    def advanced(self, n_from, n_to):
        """The loop went from point n_from to n_to (both at most n_steps count)."""
        if self.bar is not None:
            n = self.clock.n_steps
            self.bar.update(min(n_to, n) - min(n_from, n))

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None
        self.rows.close()

    def results(self, meta=None):
        self.close()
        return self.rows.results(meta or {})

    def _results_of_a_stop(self, meta):
        """(the rows of a run that stopped, the writer's error or None): when writing the rows failed
        too (a full disk), the run's own stop stays the news and the writer's error is said beside
        it, instead of raised in its place from close()."""
        try:
            return self.results(meta), None
        except Exception as e:  # noqa: BLE001 - the files are closed (Rows.close); the table is read back
            try:
                return self.rows.results(meta or {}), e
            except Exception:  # noqa: BLE001 - not even the table: no rows to give
                return None, e

    def failed(self, system, error, meta=None) -> RunFailed:
        """The RunFailed of a run that stopped on `error`, with the rows recorded before it."""
        results, writing = self._results_of_a_stop(meta)
        if writing is None:
            return stopped(system, error, results, self.csv_path)
        cause = error if isinstance(error, BaseException) else None
        return RunFailed(f"run of {system.name!r} stopped: {error}; writing its rows ({self.csv_path} and the files "
                         f"beside it) failed too: {writing}", results, None, cause)

    def interrupted(self, meta=None) -> RunInterrupted:
        results, writing = self._results_of_a_stop(meta)
        out = RunInterrupted(results, self.csv_path if writing is None else None)
        out.writing_error = writing  # a full disk under the interruption: said by whoever reports it
        return out
