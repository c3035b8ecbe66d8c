"""No import circle anywhere in the project, and collision/ never imports the model of the bodies.

Every .py file under reference/, validation/ and derivations/ is parsed (``ast``, nothing is imported) and
every import statement in it is read, at any depth: module level, inside functions, methods and ``if``
blocks alike, because an import inside a function is an arrow all the same, only one that is followed
later (the circle friction ↔ response hid its return arrow that way). Each statement gives edges of the
module graph:

    import a.b.c [as x]               → a.b.c
    from a.b import c                 → a.b.c if that is a module of the project, else a.b (c is a name in it)
    from . import x, from ..m import y  the same, after resolving the dots against the importing module's
                                        package (a package's own ``__init__`` is in that package)

What counts as a circle. A node is a module; an edge to a package is an edge to its ``__init__``. Only the
imports written in a file are edges: the initialisation of parent packages that Python does before any
submodule is not (every module would otherwise point at its package). So a package ``__init__`` that imports
its submodules, whose submodules import each other with ``from . import x`` (an edge to the sibling x),
makes no circle; a submodule that imports a name from its package (``from . import CollisionError``, an
edge to ``__init__``) makes one only if that ``__init__`` imports it back, which is a real circle: one of
the two then runs half initialised. Imports of modules outside the project are not nodes. Dynamic imports
(``importlib.import_module(name)``) are not read.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("reference", "validation", "derivations")


def module_names(root, packages=PACKAGES):
    """{dotted module name: path} of every .py file under the packages (``pkg/__init__.py`` → ``pkg``)."""
    out = {}
    for package in packages:
        for path in sorted((Path(root) / package).rglob("*.py")):
            parts = path.relative_to(root).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def _resolve(module, is_package, level, name):
    """The absolute name of ``from <level dots><name> import …`` written in ``module``."""
    if level == 0:
        return name
    base = module.split(".") if is_package else module.split(".")[:-1]  # the package the dots start from
    base = base[:len(base) - (level - 1)] if level > 1 else base
    return ".".join(base + ([name] if name else []))


def imports_of(module, path, known):
    """The modules of ``known`` that the file ``path`` of ``module`` imports, at any depth: a set of names."""
    tree = ast.parse(Path(path).read_text(encoding="utf-8"), filename=str(path))
    is_package = Path(path).name == "__init__.py"
    edges = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, is_package, node.level, node.module)
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base for alias in node.names]
        else:
            continue
        edges.update(t for t in targets if t in known)  # a module importing itself stays: a circle of one
    return edges


def import_graph(root=ROOT, packages=PACKAGES):
    """{module: set of modules it imports} over the project's modules."""
    known = module_names(root, packages)
    return {module: imports_of(module, path, known) for module, path in known.items()}


def find_cycles(graph):
    """The circles of a directed graph {node: successors}: one list of nodes per strongly connected component
    with more than one node (or a node with an edge to itself), the circle closed by repeating its first node.

    Tarjan's algorithm gives the components; a circle through each is found by a search that stays in it.
    """
    index, low, on_stack, stack, components = {}, {}, set(), [], []
    counter = [0]

    def connect(v):  # recursion depth ≤ number of modules (~100)
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                connect(w)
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
            components.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    cycles = []
    for component in components:
        inside = set(component)
        start = component[0]
        if len(component) == 1 and start not in graph.get(start, ()):
            continue
        cycles.append(_circle_through(graph, start, inside))
    return cycles


def _circle_through(graph, start, inside):
    """A path start → … → start with every node in ``inside`` (breadth first: a shortest one)."""
    parent = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph.get(v, ())):
                if w not in inside:
                    continue
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(parent[path[-1]])
                    return [start] + path[::-1][1:] + [start]  # start → … → v → start
                if w not in parent:
                    parent[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"no circle through {start}")  # a component of more than one node always has one


def _show(cycles):
    return "\n".join("  " + " → ".join(c) for c in cycles)


# --------------------------------------------------------------------------------------------------
# The project
# --------------------------------------------------------------------------------------------------


def test_no_import_circle_anywhere():
    graph = import_graph()
    assert len(graph) > 50  # the project was found
    cycles = find_cycles(graph)
    assert not cycles, "import circles (an edge to a package is its __init__):\n" + _show(cycles)


def test_the_graph_sees_imports_inside_functions():
    # bodies.polyhedron_mass_properties imports collision.shapes inside the function: an edge all the same
    graph = import_graph()
    assert "reference.collision.shapes" in graph["reference.bodies"]
    assert "reference.collision.contact_space" in graph["reference.collision.response"]


def test_no_module_of_collision_imports_bodies():
    # bodies builds on collision (the polyhedron's mass properties need its hull): an arrow back up from
    # collision/ to bodies would be a circle through the model; collision works with the model it is given
    graph = import_graph()
    importers = sorted(m for m, edges in graph.items()
                       if m.startswith("reference.collision") and "reference.bodies" in edges)
    assert not importers, f"collision modules importing reference.bodies: {importers}"


# --------------------------------------------------------------------------------------------------
# The finder itself: it can fail
# --------------------------------------------------------------------------------------------------


def test_cycle_finder_finds_circles_of_a_synthetic_graph():
    # a → b → c → a (a circle of three), d → d (of one), e → a (leads into a circle, is on none), f alone
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"d"}, "e": {"a"}, "f": set()}
    cycles = find_cycles(graph)
    assert sorted(cycles) == [["a", "b", "c", "a"], ["d", "d"]]
    assert find_cycles({"a": {"b", "c"}, "b": {"c"}, "c": set()}) == []  # a diamond is no circle
    with pytest.raises(AssertionError, match="import circles"):
        assert not find_cycles(graph), "import circles:\n" + _show(find_cycles(graph))


def test_parser_reads_every_form_of_import_at_any_depth(tmp_path):
    # a synthetic project: relative imports of one and two dots, a package importing its submodules,
    # ``from package import submodule``, ``import a.b``, and an import inside a function and a method
    files = {
        "pkg/__init__.py": "from .core import thing\nfrom . import util\n",
        "pkg/core.py": "import numpy as np\nthing = 1\ndef f():\n    from .sub import leaf\n",
        "pkg/util.py": "import os\n",
        "pkg/sub/__init__.py": "from .. import util\n",
        "pkg/sub/leaf.py": "class A:\n    def m(self):\n        import pkg.util\n        from ..util import x\n",
        "pkg/sub/back.py": "from . import leaf\nfrom .. import thing\nif True:\n    from pkg import core\n",
    }
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    graph = import_graph(tmp_path, ("pkg",))
    assert graph == {
        "pkg": {"pkg.core", "pkg.util"},
        "pkg.core": {"pkg.sub.leaf"},  # numpy is not a node
        "pkg.util": set(),
        "pkg.sub": {"pkg.util"},
        "pkg.sub.leaf": {"pkg.util"},
        "pkg.sub.back": {"pkg.sub.leaf", "pkg", "pkg.core"},  # `thing`, a name from a package: its __init__
    }
    assert find_cycles(graph) == []  # a package importing its submodules, they each other: no circle
    (tmp_path / "pkg/core.py").write_text("from . import thing\n")  # the package's name, from its own submodule
    assert find_cycles(import_graph(tmp_path, ("pkg",))) == [["pkg", "pkg.core", "pkg"]]
