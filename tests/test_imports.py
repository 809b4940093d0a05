"""Import arrows point one way, as a rule per folder that covers every module (a new one is checked without
editing a list): no cycles among lighteditor's modules (counting imports inside functions too); the top-level
modules (scene data, presets, the CPU maths, utilities) reach nothing of the GL, the editor, the output, the bench
or the command line, and each subpackage reaches only the layers below it. Also: GLFW is imported in one module
(after imgui_bundle), and no module imports another module's private names.

Read from the source with ast, so it needs no GL, no display and imports nothing. Imports under
`if TYPE_CHECKING:` are left out of the layering: they serve annotations and never run.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).parent.parent / "lighteditor"
# The command line: the only top-level modules above the others. Every other top-level module, whatever its name,
# is held to the data layers' rule.
COMMAND_LINE = ("cli", "cli_interop", "entry", "__main__")
# What each folder may not reach, from the bottom up ("" is the top-level modules but the command line). A
# subpackage without a rule here fails test_every_folder_has_a_rule.
FORBIDDEN = {
    "": ("gpu", "editor", "output", "bench", "interop", *COMMAND_LINE),
    "interop": ("gpu", "editor", "output", "bench", *COMMAND_LINE),  # converters: a scene in, a document out
    "gpu": ("editor", "output", "bench", "interop", *COMMAND_LINE),
    "output": ("editor", "bench", "interop", *COMMAND_LINE),
    "editor": ("output", "bench", *COMMAND_LINE),
    "bench": COMMAND_LINE,  # it measures the editor's frames too
}
GLFW_MODULE = "lighteditor.editor.glfw_library"


def folder(module: str) -> str | None:
    """The folder a module's rule belongs to: a subpackage's name, "" for the top-level modules, None for the
    command line and the package itself."""
    parts = module.split(".")
    if len(parts) == 1 or (len(parts) == 2 and parts[1] in COMMAND_LINE):
        return None
    if len(parts) == 2 and not (PACKAGE / parts[1]).is_dir():
        return ""
    return parts[1]


def layer_of(module: str) -> str:
    """The name FORBIDDEN uses for a module's layer: its subpackage, or the command-line module itself."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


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


def test_every_folder_has_a_rule():
    subpackages = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert subpackages | {""} == set(FORBIDDEN), "give the new folder its place in FORBIDDEN"


def layer_violations(graph: dict[str, set[str]]) -> list[str]:
    """Each module that reaches a layer its folder's rule forbids, with what it reaches."""
    found = []
    for module in sorted(graph):
        rule = folder(module)
        if rule is None:
            continue
        above = sorted(m for m in reachable(graph, module) if layer_of(m) in FORBIDDEN[rule])
        if above:
            found.append(f"{module} ({rule or 'top level'}) reaches {above}")
    return found


def test_each_folder_reaches_only_the_layers_below_it():
    assert layer_violations(import_graph()) == []
    # every top-level module but the command line is held to the data rule, named in a list or not
    for name in ("budget", "budget_kernel", "adaptive_mesh", "inspection", "colour", "config", "scene"):
        assert folder(f"lighteditor.{name}") == ""
    assert folder("lighteditor.cli") is None and folder("lighteditor.editor.app") == "editor"


def test_the_rule_sees_a_data_module_that_reaches_the_gpu_through_another():
    graph = {"lighteditor.colour": {"lighteditor.light_table"}, "lighteditor.light_table": {"lighteditor.gpu.auto"},
             "lighteditor.gpu.auto": set(), "lighteditor.editor.app": {"lighteditor.gpu.auto"}}
    assert layer_violations(graph) == ["lighteditor.colour (top level) reaches ['lighteditor.gpu.auto']",
                                       "lighteditor.light_table (top level) reaches ['lighteditor.gpu.auto']"]


def test_the_cycle_finder_finds_cycles():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def _imports(path: Path) -> list[ast.Import | ast.ImportFrom]:
    return [n for n in ast.walk(ast.parse(path.read_text(), str(path))) if isinstance(n, ast.Import | ast.ImportFrom)]


def test_glfw_is_imported_in_one_module_after_imgui_bundle():
    """imgui_bundle points the glfw package at its own GLFW library; glfw imported first loads a second one."""
    direct = []
    for path in PACKAGE.rglob("*.py"):
        for node in _imports(path):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            if any(name.split(".")[0] == "glfw" for name in names):
                direct.append(module_name(path))
    assert direct == [GLFW_MODULE]
    order = [a.name for node in _imports(PACKAGE.parent / (GLFW_MODULE.replace(".", "/") + ".py"))
             if isinstance(node, ast.Import) for a in node.names]
    assert order.index("imgui_bundle") < order.index("glfw")


def test_no_module_imports_another_modules_private_names():
    found = []
    for path in PACKAGE.rglob("*.py"):
        module = module_name(path)
        for node in _imports(path):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("lighteditor"):
                private = [a.name for a in node.names if a.name.startswith("_") and not a.name.startswith("__")]
                if private and node.module != module:
                    found.append(f"{module}: from {node.module} import {', '.join(private)}")
    assert not found, found
