"""The shape of the house: the package's modules import one way (no cycles, analysis
never reaches into workflows, no import inside a function to dodge a cycle) and
none is longer than about 700 lines."""

from __future__ import annotations

import ast
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = ("analysis", "workflows")
MAX_LINES = 720


def _modules():
    mods = {}
    for pkg in PACKAGES:
        for p in (ROOT / pkg).rglob("*.py"):
            name = ".".join(p.relative_to(ROOT).with_suffix("").parts)
            mods[name.removesuffix(".__init__")] = p
    return mods


def _target(name, mods):
    parts = name.split(".")
    if parts[0] == "viscocrack":
        parts = parts[1:]
    while parts:
        if ".".join(parts) in mods:
            return ".".join(parts)
        parts = parts[:-1]
    return None


def _imports(mods):
    """module -> {(imported module, inside a function)}"""
    out = {}
    for m, p in mods.items():
        tree = ast.parse(p.read_text(), str(p))
        pkg = m if p.name == "__init__.py" else m.rpartition(".")[0]
        deps = set()

        def visit(node, nested):
            for child in ast.iter_child_nodes(node):
                inner = nested or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
                names = []
                if isinstance(child, ast.Import):
                    names = [a.name for a in child.names]
                elif isinstance(child, ast.ImportFrom):
                    base = child.module or ""
                    if child.level:
                        up = pkg.split(".")[: len(pkg.split(".")) - (child.level - 1)]
                        base = ".".join(up + ([base] if base else []))
                    names = [f"{base}.{a.name}" for a in child.names] + [base]
                for n in names:
                    t = _target(n, mods)
                    if t and t != m and not (p.name == "__init__.py" and t.startswith(m + ".")):
                        deps.add((t, inner))
                visit(child, inner)

        visit(tree, False)
        out[m] = deps
    return out


def test_no_import_cycles():
    mods = _modules()
    graph = {m: {t for t, _ in deps} for m, deps in _imports(mods).items()}
    # a package's __init__ re-exports its modules: an edge into the package is an edge
    # into the module that defines the name, so ignore members importing their own face
    for m in graph:
        graph[m] = {t for t in graph[m] if not m.startswith(t + ".")}
    seen, stack, cycles = set(), [], []

    def dfs(m):
        if m in stack:
            cycles.append(stack[stack.index(m):] + [m])
            return
        if m in seen:
            return
        seen.add(m)
        stack.append(m)
        for t in sorted(graph[m]):
            dfs(t)
        stack.pop()

    for m in sorted(graph):
        dfs(m)
    assert not cycles, cycles


def test_analysis_never_imports_workflows():
    bad = [(m, t) for m, deps in _imports(_modules()).items() if m.startswith("analysis")
           for t, _ in deps if t.startswith("workflows")]
    assert not bad, bad


def test_no_imports_inside_functions_between_modules():
    bad = [(m, t) for m, deps in _imports(_modules()).items() for t, nested in deps if nested]
    assert not bad, bad


def test_modules_are_short():
    long = {m: n for m, p in _modules().items() if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, long
