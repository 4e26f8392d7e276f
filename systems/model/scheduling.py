"""Calling order at a communication point, derived from the connections and each block's
feedthrough dependencies.  Shared by the co-simulation master and the monolithic solver,
so both evaluate a system in the same order."""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass


@dataclass(frozen=True)
class Connection:
    src: str
    output: str
    dst: str
    input: str

    @classmethod
    def parse(cls, item):
        """'mesh.tau_a -> pinion.tau_b' or a (src, output, dst, input) tuple."""
        if isinstance(item, Connection):
            return item
        if isinstance(item, str):
            if "->" not in item:
                raise ValueError(f"connection {item!r}: expected 'block.output -> block.input'")
            left, right = (s.strip() for s in item.split("->", 1))
            if "." not in left or "." not in right:
                raise ValueError(f"connection {item!r}: expected 'block.output -> block.input'")
            (src, out), (dst, inp) = left.split(".", 1), right.split(".", 1)
            return cls(src.strip(), out.strip(), dst.strip(), inp.strip())
        return cls(*item)

    def __str__(self):
        return f"{self.src}.{self.output} -> {self.dst}.{self.input}"


def order(connections, deps):
    """Group connections into stages: a connection is ready once every connected input its
    source output depends on (deps[block][output], a set) has been set.  Returns a list of
    lists of connections; raises ValueError naming the variables of an algebraic loop."""
    pending = list(connections)
    connected = defaultdict(set)
    for c in connections:
        connected[c.dst].add(c.input)
    fed = defaultdict(set)
    stages = []
    while pending:
        ready = [c for c in pending if (deps[c.src].get(c.output, set()) & connected[c.src]) <= fed[c.src]]
        if not ready:
            raise ValueError("algebraic loop (a cycle of direct feedthrough) among: "
                             + ", ".join(str(c) for c in pending))
        stages.append(ready)
        for c in ready:
            fed[c.dst].add(c.input)
            pending.remove(c)
    return stages
