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
            raise ValueError("algebraic loop (a cycle of direct feedthrough): "
                             + ", ".join(str(c) for c in _cycle(pending, deps, connected)))
        stages.append(ready)
        for c in ready:
            fed[c.dst].add(c.input)
            pending.remove(c)
    return stages


def _cycle(pending, deps, connected):
    """One cycle among the connections left: c -> c' when c feeds an input that the output of
    c' depends on.  Every connection left waits on another one left, so following them loops."""
    waits = {}
    for c in pending:
        needs = deps[c.src].get(c.output, set()) & connected[c.src]
        waits[c] = [p for p in pending if p.dst == c.src and p.input in needs]
    path, seen, c = [], {}, pending[0]
    while c not in seen:
        seen[c] = len(path)
        path.append(c)
        c = waits[c][0]
    return list(reversed(path[seen[c]:]))
