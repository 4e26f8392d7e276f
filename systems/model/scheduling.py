"""Calling order at a communication point, derived from the connections and each block's
feedthrough dependencies (an FMU's ModelStructure, or a block spec's `depends`).  Shared by
the co-simulation master, the Container FMU export and the monolithic solver, so all of them
evaluate a system in the same order."""
from __future__ import annotations

from collections import defaultdict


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
