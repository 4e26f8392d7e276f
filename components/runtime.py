"""A block's kernel bound to its parameters and memory: what the FMU wrapper and the monolithic
reference drive, with the call pattern of a co-simulation slave.

    block = SPEC.build(**params)
    y = block.outputs(t, u)      # evaluated once per (t, u): doStep commits at what was just read
    block.step(t, h, u)          # commit the memory at the end of the step
    g = block.switches(t, u)     # the switching functions (event-located reference), () if smooth

No physics here: components.kernel says what each function does.
"""
from __future__ import annotations


class BoundBlock:
    __slots__ = ("kernel", "P", "S", "has_memory", "_started", "_key", "_y", "_z", "_evaluate", "_update",
                 "switch_names", "switch_directions", "_switches")

    def __init__(self, kernel, params: dict):
        self.kernel = kernel
        self.P = kernel.prepare(params)
        self.S = kernel.initial(self.P)
        self.has_memory = bool(kernel.has_memory(self.P))
        self._started = False
        self._key = None
        self._y = self._z = None
        self._evaluate, self._update = kernel.evaluate, kernel.update
        table = kernel.SWITCHES
        self.switch_names = tuple(name for name, _ in table)
        self.switch_directions = tuple(direction for _, direction in table)
        self._switches = kernel.switches

    def outputs(self, t, u):
        key = (t, u)
        if key == self._key:
            return self._y
        if not self._started:
            self.S = self.kernel.start(self.P, self.S, t, u)
            self._started = True
        self._y, self._z = self._evaluate(self.P, self.S, t, u)
        self._key = key
        return self._y

    def step(self, t, h, u):
        y = self.outputs(t, u)
        self.S = self._update(self.P, self.S, t, h, u, y, self._z)
        self._key = None  # the memory moved: earlier evaluations are stale

    def switches(self, t, u):
        """The switching functions at (t, u) with the committed memory (components.kernel)."""
        if self._switches is None:
            return ()
        if not self._started:
            self.outputs(t, u)
        return self._switches(self.P, self.S, t, u)

    def explain(self, t, u):
        """Why the outputs at (t, u) are not finite, if the block can tell."""
        f = self.kernel.explain
        return f(self.P, self.S, t, u) if f else None
