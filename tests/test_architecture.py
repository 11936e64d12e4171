"""The house (docs/architecture.md): data flows one way between the packages, no import circles.

Read from the source with :mod:`ast` (nothing is imported), lazy imports inside functions
included, so a circle hidden behind a function-level import fails here too.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import flagflutter

SRC = Path(flagflutter.__file__).resolve().parent

# Each package may import only from packages of a lower layer (or its own). The order is the
# data flow of docs/architecture.md: case -> structure and aerodynamics -> the linear coupled
# system -> the nonlinear models' analyses -> studies, benchmarks -> report -> command line.
LAYERS: dict[str, int] = {
    "errors": 0, "version": 0, "jsonable": 0, "atomic": 0, "paths": 0,
    "case": 1,
    "structure": 2, "aero": 2, "post": 2,
    "linear": 3,
    "cubic": 4, "large_amplitude": 4,
    "study": 5, "bench": 5, "viz": 5,
    "report": 6,
    "cli": 7, "api": 7, "__init__": 7, "__main__": 7,
}


def _modules() -> dict[str, Path]:
    out = {}
    for path in SRC.rglob("*.py"):
        parts = path.relative_to(SRC.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def _edges(mods: dict[str, Path]) -> dict[str, set[str]]:
    """Module -> flagflutter modules it imports (at any depth of the file)."""
    edges: dict[str, set[str]] = defaultdict(set)
    for name, path in mods.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                # `from pkg import mod` imports mod; `from mod import name` imports mod
                subs = [f"{node.module}.{a.name}" for a in node.names]
                targets = [s for s in subs if s in mods] or [node.module]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            edges[name].update(t for t in targets if t in mods and t != name)
    return edges


def _package(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_every_package_has_a_layer() -> None:
    # A new top-level module or package must be placed in the data flow (and the docs' map).
    packages = {_package(m) for m in _modules()}
    assert packages <= set(LAYERS), sorted(packages - set(LAYERS))


def test_imports_run_down_the_layers_only() -> None:
    # Exact rule, no tolerance: an import from a higher layer is a loop in the data flow.
    mods = _modules()
    upward = sorted(
        f"{a} -> {b}"
        for a, targets in _edges(mods).items()
        for b in targets
        if LAYERS[_package(b)] > LAYERS[_package(a)]
    )
    assert not upward, upward


def test_no_import_circles_between_modules() -> None:
    # Tarjan's strongly connected components of the module graph: every one a single module.
    mods, edges = _modules(), _edges(_modules())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    circles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in sorted(mods):
        if v not in index:
            visit(v)
    assert not circles, circles


def test_packages_of_one_layer_do_not_import_each_other_both_ways() -> None:
    # Siblings (cubic and large_amplitude, structure and aero, ...) may share code one way at
    # most; both ways would be a circle at the package level.
    pe: dict[str, set[str]] = defaultdict(set)
    for a, targets in _edges(_modules()).items():
        for b in targets:
            if _package(a) != _package(b):
                pe[_package(a)].add(_package(b))
    both = sorted(f"{a} <-> {b}" for a in pe for b in pe[a] if a < b and a in pe.get(b, set()))
    assert not both, both
