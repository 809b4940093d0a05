"""Import arrows point one way: no cycles among lighteditor's modules (counting imports inside functions too), and
the data layers (scene, presets, falloff, reference, ...) and the converters (interop) reach nothing of the GL, the
editor, the bench or the command line.

Read from the source with ast, so it needs no GL, no display and imports nothing. Imports under
`if TYPE_CHECKING:` are left out: they serve annotations and never run.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).parent.parent / "lighteditor"
DATA_LAYERS = ("scene", "presets", "falloff", "reference", "camera", "light_table", "culling", "textures",
               "images", "errors", "atomic", "accuracy", "generate")
ABOVE_DATA = ("lighteditor.gpu", "lighteditor.editor", "lighteditor.cli", "lighteditor.bench")


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def resolve(name: str, modules: set[str]) -> str | None:
    """The module a dotted name refers to: itself, or the module that defines it (from a.b import c)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def import_graph() -> dict[str, set[str]]:
    files = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    modules = set(files)
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for module, path in files.items():
        tree = ast.parse(path.read_text(), str(path))
        type_only = {id(n) for block in ast.walk(tree) if _is_type_checking_block(block) for n in ast.walk(block)}
        for node in ast.walk(tree):
            targets: list[str] = []
            if id(node) in type_only:
                continue  # `if TYPE_CHECKING:` imports are for annotations and never run
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                assert not node.level, f"{module}: use absolute imports"
                targets = [f"{node.module}.{alias.name}" for alias in node.names]
            for target in targets:
                found = resolve(target, modules) if target.startswith("lighteditor") else None
                if found and found != module and found != "lighteditor":
                    graph[module].add(found)
    return graph


def _is_type_checking_block(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING"


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for nxt in graph[node]:
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def reachable(graph: dict[str, set[str]], start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for nxt in graph[todo.pop()] - seen:
            seen.add(nxt)
            todo.append(nxt)
    return seen


def test_the_graph_sees_lazy_imports():
    graph = import_graph()
    assert "lighteditor.textures" in graph["lighteditor.presets"]  # imported inside a function
    assert "lighteditor.gpu.renderer" in graph["lighteditor.gpu.headless"]


def test_no_import_cycles():
    assert cycles(import_graph()) == []


def test_the_data_layers_reach_nothing_of_gl_editor_or_command_line():
    graph = import_graph()
    converters = [m for m in graph if m.startswith("lighteditor.interop.")]  # beside presets: no GL, no UI
    assert converters
    for layer in [f"lighteditor.{name}" for name in DATA_LAYERS] + converters:
        above = {m for m in reachable(graph, layer) if m.startswith(ABOVE_DATA)}
        assert not above, (layer, sorted(above))


def test_the_editor_never_imports_the_command_line():
    graph = import_graph()
    for module in graph:
        if module.startswith("lighteditor.editor"):
            assert not {m for m in graph[module] if m.startswith("lighteditor.cli")}, module


def test_the_cycle_finder_finds_cycles():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []
