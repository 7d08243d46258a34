"""The package's layers: no import cycle between s2g_bench's packages, and a bottom layer.

Shared parts sit below their users (docs: STYLE, "Shared parts sit below their users"): the
grasp geometry, metric and map decoding (``grasp``), the exceptions (``errors``), the paths
(``paths``), the derived seeds (``seeding``) and the atomic writers (``io``) are imported by the
simulation, the data, the models, the trainers and the benchmark, and import none of them. A
cycle between two packages (``bench`` importing ``viz`` while ``viz`` imports ``bench``) means
neither can be read, tested or changed alone, and a deferred import inside a function only
hides it from the interpreter. So this test reads every module of ``s2g_bench`` with
:mod:`ast`, without importing it, and collects every import statement, at module level and
inside functions alike (``import x``, ``from x import y``, relative imports resolved, and
``importlib.import_module`` of a constant name), into a graph between the top-level parts of
the package: its subpackages (``sim``, ``speech``, ``grasp``, ``data``, ``models``, ``train``,
``student``, ``policies``, ``bench``, ``viz``, ``envs``) and its root modules (``errors``,
``paths``, ``seeding``, ``io``, ``cli``..., and ``__init__`` for the package itself). Imports
within one part are not edges. Names built at run time (the policy cards' ``loader``,
Gymnasium's entry points) are not imports and are not seen.
"""

from __future__ import annotations

import ast
import importlib.util
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

PACKAGE = "s2g_bench"
BOTTOM = ("grasp", "errors", "seeding", "io", "paths")  # import only one another


@dataclass(frozen=True)
class Edge:
    """One import statement between two parts: where it is and what it names."""

    source: str  # the importing part, e.g. "viz"
    target: str  # the imported part, e.g. "bench"
    where: str  # "s2g_bench/viz/record.py:9"
    name: str  # the imported module, e.g. "s2g_bench.bench.oracle"


def _package_dir() -> Path:
    spec = importlib.util.find_spec(PACKAGE)  # finds the package without importing it
    assert spec is not None and spec.submodule_search_locations
    return Path(next(iter(spec.submodule_search_locations)))


def _modules(root: Path) -> dict[str, Path]:
    """Dotted module name -> file, for every ``.py`` of the package (packages by their
    ``__init__``)."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = [PACKAGE, *path.relative_to(root).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _part(module: str) -> str:
    """The top-level part of a dotted ``s2g_bench`` name: ``s2g_bench.sim.world`` -> ``sim``,
    ``s2g_bench`` -> ``__init__``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imported(tree: ast.AST, module: str, is_package: bool, known: set[str]) -> list:
    """(line, dotted name) of every import anywhere in ``tree`` (a module's syntax)."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: from the module's package, ``level - 1`` up
                base = module.split(".") if is_package else module.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                stem = ".".join([*base, *([node.module] if node.module else [])])
            else:
                stem = node.module or ""
            for alias in node.names:  # ``from pkg import submodule`` imports the submodule
                full = f"{stem}.{alias.name}"
                out.append((node.lineno, full if full in known else stem))
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "import_module"
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            out.append((node.lineno, node.args[0].value))
    return out


def import_edges(root: Path | None = None) -> list[Edge]:
    """Every import between two different parts of the package."""
    root = root or _package_dir()
    modules = _modules(root)
    known = set(modules)
    edges = []
    for module, path in modules.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        source = _part(module)
        for line, name in _imported(tree, module, path.name == "__init__.py", known):
            if name != PACKAGE and not name.startswith(PACKAGE + "."):
                continue
            target = _part(name)
            if target != source:
                where = f"{path.relative_to(root.parent)}:{line}"
                edges.append(Edge(source, target, where, name))
    return edges


def graph(edges: list[Edge]) -> dict[str, set[str]]:
    out: dict[str, set[str]] = defaultdict(set)
    for e in edges:
        out[e.source].add(e.target)
    return out


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Cycles ``[a, b, ..., a]`` (starting at their least node): in each strongly connected
    component of more than one node (Tarjan's algorithm), the shortest through each member."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(g.get(v, ())):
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
                components.append(sorted(component))

    nodes = sorted(set(g) | {w for ws in g.values() for w in ws})
    for v in nodes:
        if v not in index:
            visit(v)
    found = set()
    for component in components:
        for v in component:  # the shortest cycle through each member, each cycle once
            way = _way_back(g, v, set(component))[:-1]
            first = way.index(min(way))
            found.add(tuple(way[first:] + way[:first] + [way[first]]))
    return sorted(list(c) for c in found)


def _way_back(g: dict[str, set[str]], start: str, inside: set[str]) -> list[str]:
    """The shortest path from ``start`` back to itself through ``inside`` (breadth-first)."""
    paths = {start: [start]}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(g.get(v, ())):
                if w == start:
                    return paths[v] + [start]
                if w in inside and w not in paths:
                    paths[w] = paths[v] + [w]
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"{start} is on no cycle")  # a component of two or more always is


def _explain(cycle: list[str], edges: list[Edge]) -> str:
    lines = [" -> ".join(cycle)]
    for a, b in zip(cycle, cycle[1:], strict=False):
        found = {(e.where, e.name) for e in edges if (e.source, e.target) == (a, b)}
        for where, name in sorted(
            found, key=lambda f: (f[0].split(":")[0], int(f[0].split(":")[1]))
        ):
            lines.append(f"    {a} -> {b}: {where} imports {name}")
    return "\n".join(lines)


def test_the_cycle_finder_names_a_cycle_and_only_a_cycle():
    g = {"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": {"e"}, "e": set()}
    assert cycles(g) == [["a", "b", "c", "a"]]
    g = {"a": {"b", "c"}, "b": {"a"}, "c": {"a"}}
    assert cycles(g) == [["a", "b", "a"], ["a", "c", "a"]]
    assert cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []
    two = cycles({"a": {"b"}, "b": {"a"}, "x": {"y"}, "y": {"x"}})
    assert two == [["a", "b", "a"], ["x", "y", "x"]]


def test_the_walker_sees_function_level_and_relative_imports(tmp_path):
    pkg = tmp_path / PACKAGE
    (pkg / "viz").mkdir(parents=True)
    (pkg / "bench").mkdir()
    for init in (pkg, pkg / "viz", pkg / "bench"):
        (init / "__init__.py").write_text("")
    (pkg / "errors.py").write_text("")
    (pkg / "bench" / "run.py").write_text("from ..viz import rec\n")
    (pkg / "viz" / "rec.py").write_text(
        "def f():\n    from s2g_bench.bench import run\n    import s2g_bench.errors\n"
    )
    edges = import_edges(pkg)
    assert {(e.source, e.target, e.name) for e in edges} == {
        ("bench", "viz", "s2g_bench.viz.rec"),
        ("viz", "bench", "s2g_bench.bench.run"),
        ("viz", "errors", "s2g_bench.errors"),
    }
    assert cycles(graph(edges)) == [["bench", "viz", "bench"]]


def test_no_import_cycle_between_packages():
    edges = import_edges()
    g = graph(edges)
    assert {"grasp", "sim", "bench", "viz"} <= set(g)  # the walk found the package
    assert "grasp" in g["bench"] and "grasp" in g["sim"]
    found = cycles(g)
    assert not found, "import cycles between packages:\n" + "\n".join(
        _explain(c, edges) for c in found
    )


def test_the_bottom_layer_imports_nothing_above_it():
    edges = import_edges()
    upward = [e for e in edges if e.source in BOTTOM and e.target not in BOTTOM]
    assert not upward, "the bottom layer imports upward:\n" + "\n".join(
        f"    {e.source} -> {e.target}: {e.where} imports {e.name}" for e in upward
    )
