"""Sphinx configuration of the rapidmove documentation.

Build (from the repository root, after ``pip install -e ".[docs]"``)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

The API pages (``docs/api/``) are generated here at every build from the package's
``__all__`` lists, so they follow the code; the gallery (``docs/auto_examples/``) is generated
by sphinx-gallery from ``docs/examples/*.py``, which it runs. Both are ignored by git.
"""

import importlib
import inspect
import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # the examples draw figures; never open a window

import rapidmove  # noqa: E402

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_ext"))  # rapidmove_gallery: the gallery's figure scraper

project = "rapidmove"
author = "rapidmove developers"
copyright = "rapidmove developers"
release = rapidmove.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
templates_path = ["_templates"]
exclude_patterns = [
    "_build",
    "README.md",
    "examples/*",  # the gallery's sources: sphinx-gallery turns them into auto_examples/
    "auto_examples/*.ipynb",
    "auto_examples/*.py",
    "auto_examples/*.zip",
    "auto_examples/*.codeobj.json",
]

# -- API reference ------------------------------------------------------------------------------

autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": False}
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types
autoclass_content = "class"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

#: The subpackages documented, each with its public names (its ``__all__``).
SUBPACKAGES = ["laws", "model", "solver", "batch", "analysis", "recordings", "inference",
               "workflows", "plots", "distributed", "explore"]
#: Modules documented on their subpackage's page as well, with their own ``__all__``: every
#: module of workflows and plots (their subpackages export little themselves), and the reader
#: and writer of movement tables with their units (``table.attrs["units"]``), the scorer and
#: the synthetic recordings of known truth.
SUBMODULES = {"workflows": None, "plots": None, "model": ["measures"],
              "analysis": ["families", "landing", "detectability", "sensitivity", "shapley"],
              "recordings": ["tables", "scoring", "synthetic_eye", "synthetic_reach"]}


def _public_names(module):
    names = getattr(module, "__all__", None)
    if names is None:
        names = [
            n
            for n, obj in vars(module).items()
            if not n.startswith("_")
            and (inspect.isfunction(obj) or inspect.isclass(obj))
            and getattr(obj, "__module__", "") == module.__name__
        ]
    return [n for n in names if not n.startswith("_")]


def _submodules(package, names=None):
    """The modules of ``package`` named (all its public modules when ``names`` is None)."""
    if names is None:
        path = Path(package.__file__).parent
        names = [file.stem for file in sorted(path.glob("*.py")) if not file.stem.startswith("_")]
    return [importlib.import_module(f"{package.__name__}.{name}") for name in names]


def _is_routine_or_class(obj):
    return inspect.isclass(obj) or inspect.isroutine(obj)


def _autosummary(names, *, toctree):
    lines = [".. autosummary::"]
    if toctree:
        lines.append("   :toctree: generated")
    lines.append("")
    lines += [f"   {n}" for n in names]
    return "\n".join(lines) + "\n"


def _write_api_pages(app=None):
    out = DOCS / "api"
    out.mkdir(exist_ok=True)
    documented = {}  # id of a class or function -> the name its stub page has

    def section(module, names):
        """Stubs for the names not documented yet; links to those that are."""
        entries = []
        for name in names:
            obj = getattr(module, name)
            full = f"{module.__name__}.{name}"
            if _is_routine_or_class(obj):
                if id(obj) in documented:
                    target = documented[id(obj)]
                    if target.startswith(module.__name__ + "."):  # autosummary wants it relative
                        target = target[len(module.__name__) + 1 :]
                    entries.append((f"~{target}", False))
                    continue
                documented[id(obj)] = full
            entries.append((name, True))
        text = ""
        new = [e for e, stub in entries if stub]
        old = [e for e, stub in entries if not stub]
        if new:
            text += _autosummary(new, toctree=True) + "\n"
        if old:
            text += "Also here, documented with their own modules:\n\n" + _autosummary(old, toctree=False)
        return text

    pages = {}
    for sub in SUBPACKAGES:
        package = importlib.import_module(f"rapidmove.{sub}")
        title = f"``rapidmove.{sub}``"
        body = [title, "=" * len(title), "", f".. automodule:: rapidmove.{sub}", ""]
        names = _public_names(package) if hasattr(package, "__all__") else []
        if names:
            body += [section(package, names)]
        if sub in SUBMODULES:
            for module in _submodules(package, SUBMODULES[sub]):
                sub_names = _public_names(module)
                if not sub_names:
                    continue
                heading = f"``{module.__name__}``"
                body += [heading, "-" * len(heading), "", f".. automodule:: {module.__name__}", ""]
                body += [section(module, sub_names)]
        pages[sub] = "\n".join(body)

    # the top-level API, what `import rapidmove as rm` offers: written after the subpackage
    # pages, so that it links to their stubs and has stubs only for the names no subpackage has
    top = ["``rapidmove``", "=" * 13, "", ".. automodule:: rapidmove", ""]
    names = [n for n in rapidmove.__all__ if n != "__version__"]
    stubs = section(rapidmove, names)  # registers the names no subpackage documents
    links = []
    for name in names:
        target = documented.get(id(getattr(rapidmove, name)), f"rapidmove.{name}")
        links.append("~" + target.removeprefix("rapidmove."))
    top += ["Everything ``import rapidmove`` offers, in the order of ``rapidmove.__all__``:", ""]
    top += [_autosummary(links, toctree=False), "Documented here", "-" * 15, ""]
    top += [stubs.split("Also here")[0]]
    pages = {"rapidmove": "\n".join(top), **pages}
    index = [
        "API reference",
        "=============",
        "",
        "Generated from the docstrings (numpydoc format). Start with the top-level package: "
        "what ``import rapidmove as rm`` offers.",
        "",
        ".. toctree::",
        "   :maxdepth: 1",
        "",
        "   rapidmove",
    ] + [f"   {sub}" for sub in SUBPACKAGES]
    files = {"index": "\n".join(index) + "\n", **pages}
    for name, text in files.items():
        path = out / f"{name}.rst"
        if not path.exists() or path.read_text() != text:  # unchanged pages keep their mtime
            path.write_text(text)


_write_api_pages()

# -- Gallery ------------------------------------------------------------------------------------

sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r".*\.py$",  # run every example, not only plot_*.py
    "ignore_pattern": r"__init__\.py",
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    # the unmanaged Figures that rapidmove.plots returns, then pyplot's figures
    "image_scrapers": ("rapidmove_gallery.unmanaged_figures", "matplotlib"),
    "reset_modules": ("matplotlib",),
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "min_reported_time": 0,
}

# -- HTML ---------------------------------------------------------------------------------------

html_theme = "pydata_sphinx_theme"
html_title = f"rapidmove {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_show_sourcelink = False
html_last_updated_fmt = None

# myst: heading anchors so that the Markdown pages' sections can be linked
myst_heading_anchors = 3

os.environ.setdefault("MPLBACKEND", "Agg")
