"""The import graph of ``src/telecam`` (every import, also those inside functions and for types):
no cycles, the station knows nothing of the studies, and nothing imports the CLI."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "telecam"


def _module_name(path: Path) -> str:
    parts = path.relative_to(SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in SRC.rglob("*.py")}


def _imports(name: str, path: Path) -> set[str]:
    """The telecam modules ``name`` imports (``from package import submodule`` names the submodule)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:
                out.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base)
    return {m for m in out if m in MODULES and m != name}


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _cycles() -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    return found


def test_the_graph_sees_the_known_imports() -> None:
    assert "telecam.station.service" in GRAPH["telecam.station.app"]
    assert "telecam.station.app" in GRAPH["telecam.lab.web.routes"]


def test_no_import_cycles() -> None:
    assert _cycles() == []


@pytest.mark.parametrize("below", ["telecam.study", "telecam.lab", "telecam.cli"])
def test_the_station_imports_nothing_of_the_studies_nor_the_cli(below: str) -> None:
    bad = {(m, i) for m, deps in GRAPH.items() if m.startswith("telecam.station") for i in deps
           if i == below or i.startswith(below + ".")}  # fmt: skip
    assert bad == set()


def test_nothing_imports_the_cli_but_the_entry_point() -> None:
    users = {m for m, deps in GRAPH.items() if any(d.startswith("telecam.cli") for d in deps)}
    assert {m for m in users if not m.startswith("telecam.cli")} <= {"telecam.__main__"}


def test_the_shared_study_parts_and_the_lab_import_nothing_simulated() -> None:
    shared = [m for m in GRAPH if m.startswith(("telecam.study.", "telecam.lab")) and ".simulated" not in m]
    bad = {(m, d) for m in shared for d in GRAPH[m] if d.startswith("telecam.study.simulated")}
    assert bad == set()


@pytest.mark.parametrize(("part", "above"), [
    ("telecam.robots", ("telecam.camera", "telecam.station", "telecam.study", "telecam.lab", "telecam.cli")),
    ("telecam.sim", ("telecam.robots",)),
])  # fmt: skip
def test_the_robots_sit_between_the_simulation_and_the_camera(part: str, above: tuple[str, ...]) -> None:
    """The hardware bridge (robots) may use the simulation; the camera and the station may use it."""
    bad = {(m, d) for m, deps in GRAPH.items() if m == part or m.startswith(part + ".") for d in deps
           if any(d == a or d.startswith(a + ".") for a in above)}  # fmt: skip
    assert bad == set()
    assert any(m.startswith(part + ".") for m in GRAPH)
