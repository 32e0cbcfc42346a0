"""The package's import graph: no cycles, and every import points down the layer order.

The graph is read from the source with :mod:`ast` — module-level imports, imports inside
functions, ``if TYPE_CHECKING:`` imports, relative imports resolved — so an import that only runs
late (or only for the type checker) counts like any other. ``from pkg import name`` is an edge to
``pkg.name`` when that is a module, else to ``pkg`` (its ``__init__``); the parent packages Python
imports on the way are not edges (every module would otherwise depend on ``supportfem/__init__``).

:data:`LAYERS` is the architecture of ``docs/architecture.md``: each layer is a set of
*components* (a package or a top-level module; ``"motion|_motion_io"`` is one component of several
top-level modules); a module may import its own component and any component of a lower layer,
never one of its own layer or above. A new module that belongs to no
component fails the test until it is placed.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path

import supportfem

PACKAGE_DIR = Path(supportfem.__file__).parent

#: Lowest layer first. Components of one layer are independent of each other.
LAYERS: list[tuple[str, tuple[str, ...]]] = [
    ("foundation", ("errors", "_version", "_typing")),
    ("smooth step", ("_smoothstep",)),  # the one clamped smooth step (value, S', S'') of laws, bodies, patterns
    ("validation", ("_validation",)),
    ("journal", ("journal",)),  # JSON-lines journals and atomic files: results, studies, motion
    ("materials and queries", ("materials", "query")),  # fabric laws, contact laws; closest points
    ("bodies and designs", ("bodies", "design")),  # what the belt is worn on; the belt as designed
    ("solver", ("solver",)),
    ("post-processing", ("metrics", "trajectories")),
    ("files", ("io",)),
    ("studies", ("study",)),
    ("motion", ("motion|_motion_result|_motion_checks|_motion_io",)),
    ("display", ("plot",)),
    ("applications", ("optimize", "report")),
    ("command line", ("cli",)),
    ("facade", ("__init__", "geometry")),  # the top-level names; the deprecated 0.1 package
]

#: Known back-imports inside one layer, with the reason they stay; each must still exist.
ALLOWED: dict[tuple[str, str], str] = {}


def module_name(path: Path, root: Path, package: str) -> tuple[str, bool]:
    """(dotted name, is a package ``__init__``) of the module file ``path`` under ``root``."""
    parts = [package, *path.relative_to(root).with_suffix("").parts]
    if parts[-1] == "__init__":
        return ".".join(parts[:-1]), True
    return ".".join(parts), False


def import_graph(root: Path, package: str = "supportfem") -> dict[str, set[str]]:
    """``{module: modules it imports}`` within ``package`` (every ``.py`` under ``root``, read with ast)."""
    files = {module_name(p, root, package): p for p in sorted(root.rglob("*.py"))}
    modules = {name for name, _ in files}
    graph: dict[str, set[str]] = {}
    for (name, is_pkg), path in files.items():
        here = name if is_pkg else name.rpartition(".")[0]
        out: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = here.split(".")[: len(here.split(".")) - (node.level - 1)]
                    base = ".".join([*up, base] if base else up)
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
            else:
                continue
            for target in targets:
                while target and target not in modules:  # "import a.b.c" of a name: its module
                    target = target.rpartition(".")[0]
                if target and target != name:
                    out.add(target)
        graph[name] = out
    return graph


def component(module: str, layers: list[tuple[str, tuple[str, ...]]], package: str = "supportfem") -> str | None:
    """The component of ``module`` (the entry of ``layers`` naming its first dotted part below the package)."""
    rest = module[len(package) + 1:] if module != package else "__init__"
    head = rest.split(".")[0]
    for _, comps in layers:
        for comp in comps:
            if head in comp.split("|"):
                return comp
    return None


def cycles(graph: Mapping[str, Iterable[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module, each as a closed path ``a → b → … → a``."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            scc = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                scc.append(w)
                if w == v:
                    break
            if len(scc) > 1:
                found.append(_closed_path(graph, set(scc)))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _closed_path(graph: Mapping[str, Iterable[str]], scc: set[str]) -> list[str]:
    """One cycle through the first module of ``scc`` (breadth-first, inside the component)."""
    start = min(scc)
    parent: dict[str, str] = {}
    queue = [start]
    while queue:
        v = queue.pop(0)
        for w in sorted(graph.get(v, ())):
            if w == start:
                path = [v]
                while path[-1] != start:
                    path.append(parent[path[-1]])
                return [*reversed(path), start]
            if w in scc and w not in parent:
                parent[w] = v
                queue.append(w)
    raise AssertionError("not a cycle")  # pragma: no cover


def layer_violations(
    graph: Mapping[str, Iterable[str]],
    layers: list[tuple[str, tuple[str, ...]]],
    *,
    allowed: Iterable[tuple[str, str]] = (),
    package: str = "supportfem",
) -> list[str]:
    """Every import cycle and every import that does not point down ``layers``, as readable lines.

    Empty when the graph respects the layers. ``allowed`` edges are left out of both checks.
    """
    skip = set(allowed)
    g = {m: {t for t in ts if (m, t) not in skip} for m, ts in graph.items()}
    level = {c: i for i, (_, comps) in enumerate(layers) for c in comps}
    names = {c: name for name, comps in layers for c in comps}
    problems = [f"import cycle: {' -> '.join(c)}" for c in cycles(g)]
    for mod in sorted(g):
        src = component(mod, layers, package)
        if src is None:
            problems.append(f"{mod}: in no layer (add its component to LAYERS)")
            continue
        for tgt in sorted(g[mod]):
            dst = component(tgt, layers, package)
            if dst is None or dst == src:
                continue
            if level[dst] > level[src]:
                problems.append(f"{mod} imports {tgt}: layer '{names[src]}' must not import the higher layer "
                                f"'{names[dst]}'")
            elif level[dst] == level[src]:
                problems.append(f"{mod} imports {tgt}: '{src}' and '{dst}' are independent parts of the layer "
                                f"'{names[src]}'")
    return problems


# ---------------------------------------------------------------------- the package
def test_the_package_has_no_import_cycle_and_follows_the_layers() -> None:
    graph = import_graph(PACKAGE_DIR)
    assert len(graph) > 90  # every module was read
    problems = layer_violations(graph, LAYERS, allowed=ALLOWED)
    assert problems == [], "\n".join(problems)


def test_allowed_exceptions_still_exist() -> None:
    graph = import_graph(PACKAGE_DIR)
    for (src, dst), why in ALLOWED.items():
        assert dst in graph[src], f"{src} -> {dst} is gone: remove it from ALLOWED ({why})"


def test_the_graph_sees_local_type_checking_and_relative_imports() -> None:
    graph = import_graph(PACKAGE_DIR)
    # function-local (solver.result.save writes atomically)
    assert "supportfem.journal" in graph["supportfem.solver.result"]
    # TYPE_CHECKING only (the skeleton annotates TriangulatedBody)
    assert "supportfem.bodies.triangulated" in graph["supportfem.bodies.skeleton"]
    # "from . import growth" is the module, not the package
    assert "supportfem.bodies.growth" in graph["supportfem.bodies"]


# ---------------------------------------------------------------------- the checker itself
_TOY_LAYERS = [("base", ("base",)), ("low", ("low_a", "low_b")), ("high", ("high",)), ("facade", ("__init__",))]


def _toy(tmp_path: Path, files: dict[str, str]) -> dict[str, set[str]]:
    root = tmp_path / "toy"
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return import_graph(root, "toy")


_CLEAN = {
    "__init__.py": "",
    "base.py": "",
    "low_a/__init__.py": "from .core import thing\n",
    "low_a/core.py": "from ..base import x\n",
    "low_b.py": "from toy import base\n",
    "high.py": "from .low_a import thing\nfrom . import low_b\n",
}


def test_checker_passes_a_clean_toy_package(tmp_path: Path) -> None:
    graph = _toy(tmp_path, _CLEAN)
    assert graph["toy.high"] == {"toy.low_a", "toy.low_b"}
    assert graph["toy.low_a.core"] == {"toy.base"}
    assert layer_violations(graph, _TOY_LAYERS, package="toy") == []


def test_checker_fails_on_an_injected_back_import(tmp_path: Path) -> None:
    files = dict(_CLEAN)
    # a function-local back-import from the bottom layer to the top one: a layer break and a cycle
    files["base.py"] = "def f():\n    from .high import g\n"
    files["high.py"] += "from .base import f\n"
    problems = layer_violations(_toy(tmp_path, files), _TOY_LAYERS, package="toy")
    assert problems == [
        "import cycle: toy.base -> toy.high -> toy.base",
        "toy.base imports toy.high: layer 'base' must not import the higher layer 'high'",
    ]


def test_checker_fails_on_a_type_checking_import_between_independent_parts(tmp_path: Path) -> None:
    files = dict(_CLEAN)
    files["low_b.py"] = "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .low_a.core import thing\n"
    problems = layer_violations(_toy(tmp_path, files), _TOY_LAYERS, package="toy")
    assert problems == [
        "toy.low_b imports toy.low_a.core: 'low_b' and 'low_a' are independent parts of the layer 'low'"
    ]


def test_checker_fails_on_an_unplaced_module(tmp_path: Path) -> None:
    files = dict(_CLEAN, **{"extra.py": "from . import base\n"})
    problems = layer_violations(_toy(tmp_path, files), _TOY_LAYERS, package="toy")
    assert problems == ["toy.extra: in no layer (add its component to LAYERS)"]
