"""Import arrows point one way, as a rule per folder that covers every module (a new one is checked without
editing a list): each folder of lighteditor is one layer and reaches only the layers below it, no module sits at
the top level beside the folders (but the package's own `__init__` and `__main__`), and there are no import cycles,
counting imports inside functions and under `if TYPE_CHECKING:` too. Also: GLFW is imported in one module (after
imgui_bundle), and no module imports another module's private names.

Read from the source with ast, so it needs no GL, no display and imports nothing. Imports under
`if TYPE_CHECKING:` are left out of the layering (they serve annotations and never run), not out of the cycles.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).parent.parent / "lighteditor"
TOP_LEVEL = ("lighteditor", "lighteditor.__main__")  # the package's face: lazy public names and `python -m`
# What each folder may not reach, from the bottom up. A folder without a rule here fails
# test_every_folder_has_a_rule.
FORBIDDEN = {
    "util": ("scene", "maths", "gpu", "interop", "output", "editor", "bench", "cli"),  # files, errors, workers
    "scene": ("maths", "gpu", "interop", "output", "editor", "bench", "cli"),  # the data and its file format
    "maths": ("gpu", "interop", "output", "editor", "bench", "cli"),  # the CPU maths, no GL
    "gpu": ("interop", "output", "editor", "bench", "cli"),
    "interop": ("gpu", "output", "editor", "bench", "cli"),  # converters: a scene in, a document out
    "output": ("interop", "editor", "bench", "cli"),
    "editor": ("output", "bench", "cli"),
    "bench": ("cli",),  # it measures the editor's frames too
    "cli": (),
}
GLFW_MODULE = "lighteditor.editor.glfw_library"
# The layers below the GPU import no GL and no UI library either (their own rule above keeps them off the
# lighteditor modules that do): the float64 reference and the file format run where no GL loads
NO_GL_FOLDERS = ("util", "scene", "maths")
GL_AND_UI = ("moderngl", "glcontext", "imgui_bundle", "glfw")


def folder(module: str) -> str | None:
    """The folder (layer) a module belongs to; None for the package's own modules, "" for a module at the top
    level, which test_no_module_sits_at_the_top_level refuses."""
    if module in TOP_LEVEL:
        return None
    parts = module.split(".")
    return parts[1] if (PACKAGE / parts[1]).is_dir() else ""


def layer_of(module: str) -> str:
    return folder(module) or ""


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def resolve(name: str, modules: set[str]) -> str | None:
    """The module a dotted name refers to: itself, or the module that defines it (from a.b import c)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def import_graph(type_checking: bool = False) -> dict[str, set[str]]:
    """lighteditor's modules and the modules each imports; with type_checking, the annotation-only imports too."""
    files = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    modules = set(files)
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for module, path in files.items():
        tree = ast.parse(path.read_text(), str(path))
        type_only = {id(n) for block in ast.walk(tree) if _is_type_checking_block(block) for n in ast.walk(block)}
        for node in ast.walk(tree):
            targets: list[str] = []
            if id(node) in type_only and not type_checking:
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


def outside_imports(source: str) -> set[str]:
    """The top-level names of the packages outside lighteditor that `source` imports where it runs (anywhere but
    under `if TYPE_CHECKING:`)."""
    tree = ast.parse(source)
    type_only = {id(n) for block in ast.walk(tree) if _is_type_checking_block(block) for n in ast.walk(block)}
    names = set()
    for node in ast.walk(tree):
        if id(node) in type_only:
            continue
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module.split(".")[0])
    return names - {"lighteditor"}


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
    assert "lighteditor.scene.textures" in graph["lighteditor.scene.presets"]  # imported inside a function
    assert "lighteditor.gpu.renderer" in graph["lighteditor.gpu.headless"]


def test_no_import_cycles_also_under_type_checking():
    assert cycles(import_graph(type_checking=True)) == []


def test_every_folder_has_a_rule():
    subpackages = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert subpackages == set(FORBIDDEN), "give the new folder its place in FORBIDDEN"


def test_no_module_sits_at_the_top_level():
    assert [m for m in import_graph() if folder(m) == ""] == [], "put the module in its layer's folder"


def layer_violations(graph: dict[str, set[str]]) -> list[str]:
    """Each module that reaches a layer its folder's rule forbids, with what it reaches."""
    found = []
    for module in sorted(graph):
        rule = folder(module)
        if not rule:
            continue
        above = sorted(m for m in reachable(graph, module) if layer_of(m) in FORBIDDEN[rule])
        if above:
            found.append(f"{module} ({rule}) reaches {above}")
    return found


def test_each_folder_reaches_only_the_layers_below_it():
    assert layer_violations(import_graph()) == []
    # a module is held to its folder's rule, named in a list or not
    assert folder("lighteditor.maths.budget_kernel") == "maths" and folder("lighteditor.editor.app") == "editor"
    assert folder("lighteditor.cli.commands") == "cli" and folder("lighteditor.__main__") is None


def test_the_rule_sees_a_data_module_that_reaches_the_gpu_through_another():
    graph = {"lighteditor.scene.colour": {"lighteditor.scene.light_table"},
             "lighteditor.scene.light_table": {"lighteditor.gpu.auto"},
             "lighteditor.gpu.auto": set(), "lighteditor.editor.app": {"lighteditor.gpu.auto"}}
    assert layer_violations(graph) == ["lighteditor.scene.colour (scene) reaches ['lighteditor.gpu.auto']",
                                       "lighteditor.scene.light_table (scene) reaches ['lighteditor.gpu.auto']"]


def test_the_layers_below_the_gpu_import_no_gl_and_no_ui():
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        if folder(module_name(path)) in NO_GL_FOLDERS:
            heavy = outside_imports(path.read_text()) & set(GL_AND_UI)
            if heavy:
                found[module_name(path)] = sorted(heavy)
    assert found == {}
    # the reader sees imports inside functions and leaves out the annotation-only ones
    assert outside_imports("def f():\n    import moderngl.context\nif TYPE_CHECKING:\n    import glfw\n"
                           "from imgui_bundle import imgui\nfrom lighteditor.gpu import auto\n") == {
        "moderngl", "imgui_bundle"}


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
