"""The import graph under systems/ runs downwards only, in the layer order of docs/architecture.md,
and has no circle; components/ imports nothing of systems/.  Every import is counted, also the
ones inside functions: a lazy import upwards is still an upward dependency."""
from __future__ import annotations

import ast
from functools import lru_cache
from pathlib import Path
from tests.support.paths import REPO

ROOT = REPO

# bottom first; a module may import its own layer's modules and any layer below
LAYERS = [
    ("base", ["systems.units", "systems.tables", "systems.results", "systems.memory"]),
    ("model", ["systems.model"]),
    ("engines", ["systems.engines"]),
    ("analysis", ["systems.analysis"]),
    ("topologies", ["systems.topologies"]),
    ("exchange", ["systems.exchange"]),
    ("studies", ["systems.studies"]),
    ("verification", ["systems.verification"]),
    ("commands", ["systems.commands", "systems.__main__"]),
]


def layer_of(module: str):
    for i, (_, prefixes) in enumerate(LAYERS):
        if any(module == p or module.startswith(p + ".") for p in prefixes):
            return i
    return None


def _name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path):
    """(line, imported module) for every import in the file, relative ones resolved; `from P import
    m` counts as P.m when P/m is a module."""
    name = _name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            for a in node.names:
                sub = ROOT / Path(*target.split("."), a.name)
                yield node.lineno, (f"{target}.{a.name}" if sub.with_suffix(".py").exists() or sub.is_dir()
                                    else target)


@lru_cache(maxsize=1)
def _graph():
    graph = {}
    for path in sorted((ROOT / "systems").rglob("*.py")):
        graph[_name(path)] = [(ln, m) for ln, m in imports(path) if m.startswith("systems")]
    return graph


def test_every_module_has_a_layer():
    assert not [m for m in _graph() if layer_of(m) is None and m != "systems"]


def upward(graph) -> list:
    out = []
    for module, deps in graph.items():
        here = layer_of(module)
        for line, dep in deps:
            there = layer_of(dep)
            if here is not None and there is not None and there > here:
                out.append(f"{module}:{line} ({LAYERS[here][0]}) imports {dep} ({LAYERS[there][0]})")
    return out


def circles(graph) -> list:
    """The import circles between modules (a module importing its own package's __init__ is none)."""
    edges = {m: sorted({d for _, d in deps if d in graph and d != m and not m.startswith(d + ".")})
             for m, deps in graph.items()}
    seen, stack, found = set(), [], []

    def visit(m):
        if m in stack:
            found.append(stack[stack.index(m):] + [m])
            return
        if m in seen:
            return
        seen.add(m)
        stack.append(m)
        for d in edges.get(m, ()):
            visit(d)
        stack.pop()
    for m in sorted(edges):
        visit(m)
    return found


def test_no_module_imports_upward():
    found = upward(_graph())
    assert not found, "\n".join(found)


def test_no_circle_between_modules():
    found = circles(_graph())
    assert not found, found


def test_the_checks_see_what_they_look_for():
    # the two checks above would pass on a graph they cannot read: on a made-up one, they must say so
    graph = {"systems.engines.compiled": [(3, "systems.commands.run")], "systems.commands.run": [],
             "systems.model.a": [(1, "systems.model.b")], "systems.model.b": [(1, "systems.model.a")]}
    assert upward(graph) == ["systems.engines.compiled:3 (engines) imports systems.commands.run (commands)"]
    assert circles(graph) == [["systems.model.a", "systems.model.b", "systems.model.a"]]
    assert len(_graph()) >= 60 and sum(len(d) for d in _graph().values()) >= 150  # the tree was read


def test_components_know_nothing_of_systems():
    found = [f"{p.relative_to(ROOT)}:{ln} imports {m}" for p in sorted((ROOT / "components").rglob("*.py"))
             for ln, m in imports(p) if m.startswith("systems")]
    assert not found, found
