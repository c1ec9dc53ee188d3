"""The package's layers: no module imports a module of a higher layer, and no import cycle.

The import graph is read from the sources with :mod:`ast`: every ``import`` and ``from ...
import`` of a rapidmove module, at a module's top and inside its functions, relative or
absolute; imports under ``if TYPE_CHECKING:`` are left out (they never run). The layers are
:data:`LAYERS`, mirrored by ``docs/layers.md``.
"""

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SOURCE = ROOT / "src"
PACKAGE = SOURCE / "rapidmove"
LAYERS_PAGE = ROOT / "docs" / "layers.md"

#: The layers, lowest first: each is (name, the top-level modules and subpackages in it). A
#: module may import modules of its own layer and of lower ones, never of a higher one.
#: ``rapidmove`` is the package's ``__init__`` and ``__main__``.
LAYERS = (
    ("base", ("errors", "_checks", "_text", "_version", "_jit", "_spec")),
    ("laws", ("laws",)),
    ("model", ("model",)),
    ("solver", ("solver",)),
    ("batch", ("batch",)),
    ("io", ("io",)),
    ("distributed", ("distributed",)),
    ("analysis", ("analysis",)),
    ("recordings", ("recordings",)),
    ("inference", ("inference",)),
    ("plots", ("plots",)),
    ("workflows", ("workflows",)),
    ("explore", ("explore",)),
    ("cli", ("cli",)),
    ("rapidmove", ("__init__", "__main__")),
)

#: Imports that break the rules, each (importer, imported) with the reason: none. One added
#: here needs its reason, and a test below fails once it is gone.
KNOWN_EXCEPTIONS: dict[tuple[str, str], str] = {}

#: Third-party packages that cost real import time: never imported at the top of a module that
#: ``import rapidmove`` loads (inside the function that needs them instead).
HEAVY = ("scipy", "pandas", "pyarrow", "matplotlib", "numba", "bokeh", "dask",
         "distributed", "statsmodels", "ezc3d", "selenium", "tornado")


def _module_name(path, source=SOURCE):
    parts = path.relative_to(source).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules_of(package, source=SOURCE):
    """Dotted module name -> source file, for every module of ``package`` (a folder)."""
    return {_module_name(p, source): p for p in sorted(package.rglob("*.py"))}


MODULES = modules_of(PACKAGE)


def _is_type_checking(test):
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(tree, *, top_only=False):
    """The import statements of ``tree`` that run: not under ``if TYPE_CHECKING:``, and with
    ``top_only`` not inside a function either."""
    found = []

    def visit(node):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child.test):
                for other in child.orelse:
                    visit_one(other)
            else:
                visit_one(child)

    def visit_one(node):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found.append(node)
        elif not (top_only and isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))):
            visit(node)

    visit(tree)
    return found


def _resolve(name, modules):
    """The longest prefix of the dotted ``name`` that is a module of ``modules``, or None."""
    parts = name.split(".")
    while parts and ".".join(parts) not in modules:
        parts.pop()
    return ".".join(parts) or None


def _targets(module, node, modules):
    """The modules of ``modules`` that an import statement of ``module`` imports."""
    if isinstance(node, ast.Import):
        return {_resolve(alias.name, modules) for alias in node.names} - {None}
    if node.level:
        package = module if modules[module].name == "__init__.py" else module.rpartition(".")[0]
        base = package.split(".")[: package.count(".") + 2 - node.level]
        source = ".".join(base + ([node.module] if node.module else []))
    else:
        source = node.module or ""
    # ``from package import name``: the submodule ``name`` if it is one, else the package
    return {f"{source}.{alias.name}" if f"{source}.{alias.name}" in modules
            else _resolve(source, modules) for alias in node.names} - {None}


def _graph(modules, *, top_only=False):
    graph = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        nodes = _imports(tree, top_only=top_only)
        graph[name] = set().union(*(_targets(name, n, modules) for n in nodes)) - {name}
    return graph


def import_graph(modules=MODULES):
    """Module -> the set of rapidmove modules it imports, at its top or in its functions."""
    return _graph(modules)


def unit(module):
    """The top-level module or subpackage ``module`` belongs to (``__init__`` for the package)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


LAYER_OF = {name: i for i, (_layer, units) in enumerate(LAYERS) for name in units}


def upward_imports(graph):
    """Every (importer, imported) where the imported module's layer is above the importer's."""
    return sorted((a, b) for a, targets in graph.items() for b in targets
                  if (a, b) not in KNOWN_EXCEPTIONS and LAYER_OF[unit(b)] > LAYER_OF[unit(a)])


def find_cycle(graph):
    """One import cycle as a path ``[a, b, ..., a]``, or None (depth-first search)."""
    edges = {a: sorted(b for b in targets if (a, b) not in KNOWN_EXCEPTIONS)
             for a, targets in graph.items()}
    state = {}  # module -> 1 on the current path, 2 done
    path = []

    def visit(a):
        state[a] = 1
        path.append(a)
        for b in edges.get(a, ()):
            if state.get(b) == 1:
                return path[path.index(b):] + [b]
            if b not in state:
                cycle = visit(b)
                if cycle:
                    return cycle
        state[a] = 2
        path.pop()
        return None

    for a in sorted(edges):
        if a not in state:
            cycle = visit(a)
            if cycle:
                return cycle
    return None


GRAPH = import_graph()


def test_every_subpackage_and_top_level_module_has_a_layer():
    units = {unit(m) for m in MODULES} | {"__init__"}
    missing = sorted(units - set(LAYER_OF))
    assert not missing, (f"{', '.join(missing)}: not in any layer; place each in LAYERS "
                         "(tests/package/test_layers.py) and in docs/layers.md")


def test_no_module_imports_a_higher_layer():
    bad = [f"{a} ({LAYERS[LAYER_OF[unit(a)]][0]}) imports {b} ({LAYERS[LAYER_OF[unit(b)]][0]})"
           for a, b in upward_imports(GRAPH)]
    assert not bad, "upward imports:\n" + "\n".join(bad)


def test_no_import_cycle():
    cycle = find_cycle(GRAPH)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_known_exceptions_still_exist():
    # an exception that was fixed must leave the list, so that it cannot come back unseen
    gone = [f"{a} -> {b}" for a, b in KNOWN_EXCEPTIONS if b not in GRAPH.get(a, ())]
    assert not gone, "no longer imported; remove from KNOWN_EXCEPTIONS: " + ", ".join(gone)


def test_the_checks_see_a_cycle_and_an_upward_import():
    graph = {a: set(b) for a, b in GRAPH.items()}
    graph["rapidmove.model.columns"].add("rapidmove.plots.movement")  # upward, and a cycle
    assert ("rapidmove.model.columns", "rapidmove.plots.movement") in upward_imports(graph)
    cycle = find_cycle(graph)
    assert cycle is not None and cycle[0] == cycle[-1]
    assert "rapidmove.model.columns" in cycle and "rapidmove.plots.movement" in cycle


def test_the_graph_reads_every_kind_of_import(tmp_path):
    pkg = tmp_path / "rapidmove"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("import numpy\n")
    (pkg / "errors.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from .a import x\n")
    (pkg / "sub" / "a.py").write_text(
        "from typing import TYPE_CHECKING\nimport rapidmove.errors\n"
        "if TYPE_CHECKING:\n    from rapidmove import sub\n"
        "def f():\n    from .. import errors\n    from . import b\n")
    (pkg / "sub" / "b.py").write_text("def g():\n    from rapidmove.sub import a, x\n")
    graph = import_graph(modules_of(pkg, tmp_path))
    assert graph == {"rapidmove": set(), "rapidmove.errors": set(),
                     "rapidmove.sub": {"rapidmove.sub.a"},
                     "rapidmove.sub.a": {"rapidmove.errors", "rapidmove.sub.b"},
                     "rapidmove.sub.b": {"rapidmove.sub.a", "rapidmove.sub"}}


def _eager(graph_top):
    """The modules ``import rapidmove`` loads: what it imports at the top, transitively, with
    the package ``__init__`` of each."""
    seen, todo = set(), ["rapidmove"]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        parents = [".".join(m.split(".")[:i]) for i in range(1, m.count(".") + 1)]
        todo += [p for p in parents if p in MODULES] + sorted(graph_top[m])
    return seen


def test_import_rapidmove_loads_no_heavy_package_at_a_module_top():
    heavy = []
    for name, path in MODULES.items():
        for n in _imports(ast.parse(path.read_text(encoding="utf-8")), top_only=True):
            names = [a.name for a in n.names] if isinstance(n, ast.Import) else [n.module or ""]
            heavy += [(name, x) for x in names if not getattr(n, "level", 0)
                      and x.split(".")[0] in HEAVY]
    eager = _eager(_graph(MODULES, top_only=True))
    bad = [f"{m} imports {x} at its top" for m, x in heavy if m in eager]
    assert not bad, ("loaded by import rapidmove, so import these inside the functions that "
                     "need them:\n" + "\n".join(bad))


def test_layers_page_lists_the_same_layers():
    text = LAYERS_PAGE.read_text(encoding="utf-8")
    headings = re.findall(r"^## (\S+) \((`[^`]+`(?:, `[^`]+`)*)\)$", text, flags=re.MULTILINE)
    page = [(name, tuple(re.findall(r"`([^`]+)`", units))) for name, units in headings]
    assert page == [(name, tuple(units)) for name, units in LAYERS], (
        "docs/layers.md's '## layer (`unit`, ...)' headings differ from LAYERS")
    toctree = re.search(r"```\{toctree\}(.*?)```", (ROOT / "docs" / "maths.md").read_text(encoding="utf-8"),
                        flags=re.DOTALL)
    assert toctree and "layers" in toctree.group(1).split(), "docs/maths.md's toctree lacks layers"


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_every_module_imports_first():
    # A cycle through module-level imports shows only when one of its modules is imported
    # before the others: import each module alone, each in a child forked from an interpreter
    # that has run ``import rapidmove`` (what any ``import rapidmove.X`` runs first), so that a
    # module costs tens of milliseconds rather than an interpreter's start. The modules that
    # ``import rapidmove`` loads itself cannot come before it: the child's own import of
    # rapidmove, in the parent, is their test.
    code = (
        "import os, sys, traceback\n"
        "import rapidmove\n"
        "failed = []\n"
        "for name in sys.argv[1:]:\n"
        "    pid = os.fork()\n"
        "    if pid == 0:\n"
        "        try:\n"
        "            __import__(name)\n"
        "        except BaseException:\n"
        "            print(name + ': ' + traceback.format_exc().strip().splitlines()[-1])\n"
        "            sys.stdout.flush()\n"
        "            os._exit(1)\n"
        "        os._exit(0)\n"
        "    if os.waitpid(pid, 0)[1] != 0:\n"
        "        failed.append(name)\n"
        "sys.exit(1 if failed else 0)\n"
    )
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(SOURCE), *filter(None, [os.environ.get("PYTHONPATH")])]))
    out = subprocess.run([sys.executable, "-c", code, *sorted(MODULES)], capture_output=True,
                         text=True, env=env, timeout=600)
    assert out.returncode == 0, "modules that fail when imported first:\n" + out.stdout + out.stderr
