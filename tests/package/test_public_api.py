"""The public API is annotated and documented: a new public function without both fails here.

The public API is what the API reference documents (``docs/conf.py``): the names of
``rapidmove.__all__``, of each documented subpackage's ``__all__`` and of the modules documented
with their subpackage, and the public methods and properties of those classes. Every function
and method there has complete type hints (each parameter and the return) and a numpydoc
docstring: a one-line summary, a ``Parameters`` section naming exactly the parameters of the
signature, and a ``Returns`` (or ``Yields``) section unless it returns None. Classes document
their constructor's parameters (``Parameters``, or ``Attributes`` for a result record); the main
names, those of ``rapidmove.__all__``, have an ``Examples`` section, which the doctests run.

The docstrings are parsed here with :mod:`inspect` and a few lines of text handling, so that the
check runs with the ``test`` extra alone (numpydoc is in the ``docs`` extra); numpydoc renders
the same sections in the API reference, whose build treats every warning as an error.
"""

import ast
import dataclasses
import enum
import fnmatch
import functools
import importlib
import inspect
import re
import tomllib
from pathlib import Path

import pytest
from conftest import REPO

import rapidmove

ROOT = REPO

#: The numpydoc sections, in their canonical order.
SECTIONS = ["Parameters", "Attributes", "Returns", "Yields", "Receives", "Other Parameters", "Raises",
            "Warns", "Warnings", "See Also", "Notes", "References", "Examples", "Methods"]

#: Public callables of modules being rewritten as this test was added, exempt until they are
#: finished: what each lacks ("hints": parameter type hints; "Parameters", "Returns": those
#: docstring sections). An entry fixed (or renamed) fails ``test_pending_entries_still_fail``
#: until it is deleted here, so the list only shrinks; a new public function is never exempt.
PENDING = {
}


# -- the public API -------------------------------------------------------------------------------


def _conf_lists():
    """SUBPACKAGES and SUBMODULES of docs/conf.py, read without running it (it writes pages)."""
    tree = ast.parse((ROOT / "docs" / "conf.py").read_text())
    found = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            name = getattr(node.targets[0], "id", None)
            if name in ("SUBPACKAGES", "SUBMODULES"):
                found[name] = ast.literal_eval(node.value)
    return found["SUBPACKAGES"], found["SUBMODULES"]


def _public_names(module):
    """The names the API reference documents for ``module`` (as ``docs/conf.py`` lists them)."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n, obj in vars(module).items()
                 if not n.startswith("_") and (inspect.isfunction(obj) or inspect.isclass(obj))
                 and getattr(obj, "__module__", "") == module.__name__]
    return [n for n in names if not n.startswith("_")]


def _documented_modules():
    subpackages, submodules = _conf_lists()
    modules = [rapidmove]
    for sub in subpackages:
        package = importlib.import_module(f"rapidmove.{sub}")
        modules.append(package)
        if sub in submodules:
            names = submodules[sub]
            if names is None:
                folder = Path(package.__file__).parent
                names = [f.stem for f in sorted(folder.glob("*.py")) if not f.stem.startswith("_")]
            modules += [importlib.import_module(f"{package.__name__}.{n}") for n in names]
    return modules


def _public_objects():
    """``{qualified name: object}`` of every public class and function, each once."""
    seen = {}
    for module in _documented_modules():
        for name in _public_names(module):
            obj = getattr(module, name)
            if (inspect.isclass(obj) or inspect.isroutine(obj)) and id(obj) not in seen:
                seen[id(obj)] = (f"{obj.__module__}.{obj.__qualname__}", obj)
    return dict(seen.values())


def _members(cls):
    """``(name, kind, function)`` of the public methods and properties ``cls`` itself defines."""
    if issubclass(cls, BaseException | enum.Enum) and not issubclass(cls, enum.Enum):
        return []
    out = []
    for name, attr in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(attr, property):
            out.append((name, "property", attr.fget))
        elif isinstance(attr, functools.cached_property):
            out.append((name, "property", attr.func))
        elif isinstance(attr, classmethod | staticmethod):
            out.append((name, type(attr).__name__, attr.__func__))
        elif inspect.isfunction(attr):
            out.append((name, "method", attr))
    return out


def _callables():
    """``{qualified name: (kind, function)}`` of every public function, method and property."""
    out = {}
    for name, obj in _public_objects().items():
        if inspect.isclass(obj):
            init = vars(obj).get("__init__")
            if inspect.isfunction(init) and init.__code__.co_filename != "<string>":  # hand-written
                out[f"{name}.__init__"] = ("method", init)
            for member, kind, function in _members(obj):
                out[f"{name}.{member}"] = (kind, function)
        else:
            out[name] = ("function", obj)
    return out


PUBLIC = _public_objects()
CALLABLES = _callables()
#: The main names: what ``import rapidmove`` offers.
MAIN = sorted({f"{o.__module__}.{o.__qualname__}" for n in rapidmove.__all__ if n != "__version__"
               for o in [getattr(rapidmove, n)] if not issubclass(type(o), type) or
               not issubclass(o, BaseException)})


# -- docstring parsing ----------------------------------------------------------------------------


def _sections(doc):
    """``{section title: its lines}`` of a numpydoc docstring; the summary is under ''."""
    lines = inspect.cleandoc(doc).splitlines()
    sections = {"": []}
    current = ""
    i = 0
    while i < len(lines):
        line = lines[i]
        below = lines[i + 1].strip() if i + 1 < len(lines) else ""
        if line.strip() and below and set(below) == {"-"} and not line.startswith(" "):
            current = line.strip()
            sections[current] = []
            i += 2
            continue
        sections[current].append(line)
        i += 1
    return sections


def _documented_names(lines):
    """The names a Parameters-like section documents (``a, b : float`` documents a and b)."""
    names = []
    for line in lines:
        if line.strip() and not line.startswith((" ", "\t")):
            head = line.split(" : ")[0].strip()
            names += [n.strip().lstrip("*") for n in head.split(",") if n.strip()]
    return names


def _parameters(function, kind):
    params = list(inspect.signature(function).parameters.values())
    if kind in ("method", "classmethod", "property") and params:
        params = params[1:]  # self or cls
    return params


def _doc_problems(name, kind, function):
    doc = inspect.getdoc(function) if kind != "property" else function.__doc__
    if not doc or not doc.strip():
        return ["no docstring"]
    sections = _sections(doc)
    problems = []
    summary = [line for line in sections[""] if line.strip()]
    if not summary:
        problems.append("no summary line")
    unknown = [s for s in sections if s and s not in SECTIONS]
    if unknown:
        problems.append(f"unknown sections {unknown} (numpydoc's: {SECTIONS})")
    order = [s for s in sections if s in SECTIONS]
    if order != sorted(order, key=SECTIONS.index):
        problems.append(f"sections out of numpydoc's order: {order}")
    if kind == "property" or name.endswith(".__init__"):
        return problems  # a property has a summary only; __init__ is its class's Parameters
    wanted = [p.name for p in _parameters(function, kind)]
    documented = _documented_names(sections.get("Parameters", []))
    if wanted and "Parameters" not in sections:
        problems.append(f"no Parameters section (parameters {wanted})")
    elif sorted(documented) != sorted(wanted):
        problems.append(f"Parameters documents {documented}; the signature has {wanted}")
    returns = inspect.signature(function).return_annotation
    if returns not in (None, "None") and not ({"Returns", "Yields"} & set(sections)):
        problems.append("no Returns section")
    return problems


def _class_doc_problems(name, cls):
    doc = cls.__doc__
    if not doc or not doc.strip():
        return ["no docstring"]
    sections = _sections(doc)
    problems = []
    if not [line for line in sections[""] if line.strip()]:
        problems.append("no summary line")
    unknown = [s for s in sections if s and s not in SECTIONS]
    if unknown:
        problems.append(f"unknown sections {unknown}")
    if issubclass(cls, BaseException | enum.Enum):
        return problems  # constructed by the package, never by the caller
    wanted = [p for p in inspect.signature(cls).parameters.values()
              if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    documented = (_documented_names(sections.get("Parameters", []))
                  + _documented_names(sections.get("Attributes", [])))
    missing = [p.name for p in wanted if p.name not in documented]
    if missing:
        problems.append(f"constructor parameters not in Parameters or Attributes: {missing}")
    return problems


def _annotation_problems(name, kind, function):
    problems = []
    missing = [p.name for p in _parameters(function, kind) if p.annotation is inspect.Parameter.empty]
    if missing:
        problems.append(f"parameters without type hints: {missing}")
    if not name.endswith(".__init__") and inspect.signature(function).return_annotation is \
            inspect.Signature.empty:
        problems.append("no return type hint")
    return problems


def _all_problems():
    problems = {}
    for name, (kind, function) in CALLABLES.items():
        found = _annotation_problems(name, kind, function) + _doc_problems(name, kind, function)
        if found:
            problems[name] = found
    for name, obj in PUBLIC.items():
        if inspect.isclass(obj):
            found = _class_doc_problems(name, obj)
            if name in MAIN and "Examples" not in _sections(obj.__doc__ or ""):
                found.append("no Examples section (a main name)")
            if found:
                problems[name] = found
        elif name in MAIN and "Examples" not in _sections(obj.__doc__ or ""):
            problems.setdefault(name, []).append("no Examples section (a main name)")
    return problems


PROBLEMS = _all_problems()


# -- the tests ------------------------------------------------------------------------------------


def test_the_public_api_is_found():
    # the enumeration itself must see the API: the top-level names, methods and properties
    assert "rapidmove.solver.simulate.simulate" in CALLABLES
    assert "rapidmove.model.plant.Plant.damping_force" in CALLABLES
    assert CALLABLES["rapidmove.model.plant.Plant.natural_frequency"][0] == "property"
    assert "rapidmove.inference.plant_fit.fit_plant" in CALLABLES  # loaded lazily at the top
    assert "rapidmove.plots.style.range_text" in CALLABLES  # a module documented on its own
    assert len(CALLABLES) > 120 and len(PUBLIC) > 90
    assert "rapidmove.solver.result.Movement" in MAIN
    assert "rapidmove.errors.ParameterError" not in MAIN


@pytest.mark.parametrize("name", sorted(set(CALLABLES) | set(PUBLIC)))
def test_public_callable_is_annotated_and_documented(name):
    if name in PENDING:
        pytest.skip(f"pending: {PENDING[name]}")
    assert not PROBLEMS.get(name), f"{name}: " + "; ".join(PROBLEMS[name])


def test_pending_entries_still_fail():
    # an entry fixed (or removed from the API) must leave the list, so that it only shrinks
    fixed = sorted(name for name in PENDING if not PROBLEMS.get(name))
    assert not fixed, f"delete from PENDING, they pass now: {fixed}"


#: Modules holding public API that mypy does not yet check strictly (being rewritten as the
#: strict list was written; pyproject.toml says so too). Shrinks as they are finished.
NOT_YET_STRICT = {
    "rapidmove.batch.inputs",
    "rapidmove.io.tables",
    "rapidmove.workflows.mapping",
    "rapidmove.workflows.sweep",
}


def _strict_modules():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["mypy"]
    patterns = []
    for override in config.get("overrides", []):
        if override.get("disallow_untyped_defs"):
            module = override["module"]
            patterns += [module] if isinstance(module, str) else module
    return patterns


def test_modules_of_the_public_api_are_checked_strictly_by_mypy():
    # a new public module, or one moved out of the strict list, must be added (or listed above)
    patterns = _strict_modules()
    modules = {obj.__module__ for obj in PUBLIC.values()} | {"rapidmove"}
    loose = sorted(m for m in modules - NOT_YET_STRICT
                   if not any(fnmatch.fnmatchcase(m, p) for p in patterns))
    assert not loose, f"add to the strict [[tool.mypy.overrides]] of pyproject.toml: {loose}"
    ci = (ROOT / ".ci" / "run").read_text()
    assert re.search(r"^python -m mypy$", ci, re.MULTILINE), ".ci/run must run mypy"


# -- the checker itself ---------------------------------------------------------------------------


def _undocumented(x, y=1):
    return x


def _documented(x: float, *, y: int = 1) -> float:
    """Twice ``x``.

    Parameters
    ----------
    x : float
        A length, m.
    y : int, optional
        Ignored.

    Returns
    -------
    float
        2 x, m.
    """
    return 2 * x


def test_the_checker_catches_what_it_should():
    assert _annotation_problems("f", "function", _undocumented) == [
        "parameters without type hints: ['x', 'y']", "no return type hint"]
    assert _doc_problems("f", "function", _undocumented) == ["no docstring"]
    assert _annotation_problems("f", "function", _documented) == []
    assert _doc_problems("f", "function", _documented) == []

    def wrong(x: float, z: float) -> float:
        """Summary.

        Parameters
        ----------
        x : float
            A length.

        Notes
        -----
        Returns nothing documented, z undocumented, and a made-up section follows.

        Bogus
        -----
        """
        return x

    problems = _doc_problems("f", "function", wrong)
    assert any("the signature has ['x', 'z']" in p for p in problems)
    assert "no Returns section" in problems
    assert any("unknown sections ['Bogus']" in p for p in problems)

    @dataclasses.dataclass(frozen=True)
    class Record:
        """A record.

        Attributes
        ----------
        a : float
            One.
        """

        a: float
        b: float = 0.0

    assert _class_doc_problems("Record", Record) == [
        "constructor parameters not in Parameters or Attributes: ['b']"]


def test_conf_py_lists_are_read():
    subpackages, submodules = _conf_lists()
    assert "model" in subpackages and "workflows" in submodules
    assert re.fullmatch(r"[a-z_]+", "".join(subpackages))
