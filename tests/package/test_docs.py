"""Cheap checks of the README and the documentation sources, without building the site.

The site itself is built, warnings as errors and every gallery example run, by ``.ci/run``;
these checks catch in a second what would otherwise surface there or nowhere: a dead link, a
page left out of every toctree, a command that no longer parses, a Python example whose output
has changed, a file named in an example that does not exist.
"""

import ast
import doctest
import re
import shlex
import tomllib

import pytest
from conftest import REPO, SHARED_DATA

from rapidmove.cli import UsageError, build_parser

ROOT = REPO
DOCS = ROOT / "docs"
EXAMPLES = sorted((DOCS / "examples").glob("*.py"))
GENERATED = ("_build", "api", "auto_examples", "_templates")
PAGES = sorted(
    p for p in DOCS.rglob("*.md") if p.relative_to(DOCS).parts[0] not in GENERATED and p.name != "README.md"
)
TUTORIALS = sorted(p for p in (DOCS / "tutorials").glob("*.md") if p.name != "index.md")
README = ROOT / "README.md"
# Input files named by commands: these suffixes are read, never written, unless an earlier
# command of the same page wrote them (--out).
DATA_SUFFIXES = (".asc", ".csv", ".tsv", ".parquet", ".c3d")


def _rel(path):
    return str(path.relative_to(ROOT))


# -- the gallery ------------------------------------------------------------------------------


def test_gallery_has_examples():
    assert 4 <= len(EXAMPLES) <= 8, [p.name for p in EXAMPLES]
    assert (DOCS / "examples" / "GALLERY_HEADER.rst").is_file()


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_gallery_example_compiles_and_has_a_title(path):
    source = path.read_text()
    tree = ast.parse(source, filename=str(path))  # a syntax error fails here, not in the build
    doc = ast.get_docstring(tree)
    assert doc, f"{path.name}: sphinx-gallery needs a docstring with a title"
    title, underline = doc.splitlines()[:2]
    assert title and set(underline) == {"="} and len(underline) >= len(title), path.name
    assert ".show(" not in source, f"{path.name}: never call show()"
    # the checkout's own folder (wherever it is) must not leak into an example
    assert str(ROOT.parent) not in source, f"{path.name}: no machine paths"


def test_docs_extra_has_the_build_tools():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    names = {re.split(r"[<>=!~ \[]", req, maxsplit=1)[0].lower() for req in extras["docs"]}
    assert {"sphinx", "pydata-sphinx-theme", "numpydoc", "myst-parser", "sphinx-gallery"} <= names


def test_ci_builds_the_site_with_warnings_as_errors():
    ci = (ROOT / ".ci" / "run").read_text()
    assert '".[docs]"' in ci
    assert re.search(r"python -m sphinx .*-W .*--keep-going .*docs docs/_build/html", ci)


# -- pages, toctrees and links ----------------------------------------------------------------


def _toctree_entries(page):
    """The pages a page's toctree directives list, as paths relative to docs/ without suffix."""
    entries = []
    for block in re.findall(r"```\{toctree\}\n(.*?)```", page.read_text(), re.DOTALL):
        for line in block.splitlines():
            line = line.strip()
            if line and not line.startswith(":"):
                entries.append((page.parent / line).relative_to(DOCS).as_posix())
    return entries


def test_every_page_is_in_a_toctree_and_every_entry_exists():
    listed = {entry for page in PAGES for entry in _toctree_entries(page)}
    generated = {"api/index", "auto_examples/index"}
    for entry in listed - generated:
        assert (DOCS / f"{entry}.md").is_file(), f"toctree entry {entry} has no page"
    pages = {p.relative_to(DOCS).with_suffix("").as_posix() for p in PAGES}
    orphans = pages - listed - {"index"}
    assert not orphans, f"pages in no toctree (the build would warn): {sorted(orphans)}"


def _markdown_links(text):
    """Targets of [text](target) and ![alt](target), without #anchors; URLs left out."""
    for target in re.findall(r"!?\[[^\]]*\]\(([^)\s]+)\)", text):
        if not re.match(r"[a-z]+:", target) and not target.startswith("#"):
            yield target.split("#")[0]


@pytest.mark.parametrize("path", [README, *PAGES], ids=lambda p: _rel(p))
def test_every_relative_link_has_a_target(path):
    missing = [t for t in _markdown_links(path.read_text()) if not (path.parent / t).exists()]
    assert not missing, f"{_rel(path)}: links to files that do not exist: {missing}"


def test_readme_links_every_tutorial_and_guide_page():
    targets = {(ROOT / t).resolve() for t in _markdown_links(README.read_text())}
    for page in [*TUTORIALS, *sorted((DOCS / "guide").glob("*.md"))]:
        assert page.resolve() in targets, f"the README does not link {_rel(page)}"


@pytest.mark.parametrize("path", PAGES, ids=lambda p: _rel(p))
def test_every_doc_role_names_a_page(path):
    for target in re.findall(r"\{doc\}`(?:[^`<]*<)?([^`>]+)>?`", path.read_text()):
        page = (path.parent / target).resolve() if not target.startswith("/") else DOCS / target[1:]
        generated = page.relative_to(DOCS.resolve()).parts[0] in GENERATED
        assert generated or page.with_suffix(".md").is_file(), f"{_rel(path)}: {{doc}}`{target}`"


@pytest.mark.parametrize("path", [README, *PAGES], ids=lambda p: _rel(p))
def test_no_placeholder_is_left(path):
    left = re.findall(r"^[A-Z][A-Z_]{5,}$", path.read_text(), re.MULTILINE)
    assert not left, f"{_rel(path)}: placeholders {left}"


# -- commands ---------------------------------------------------------------------------------


def _commands(path):
    """(line number, argv, whether its output is shown) of every rapidmove command of a page.

    A command is an indented line (a code block) starting with ``rapidmove`` or ``$ rapidmove``;
    a ``$`` command is followed by what it printed, up to the next ``$`` or the block's end.
    """
    lines = path.read_text().splitlines()
    found = []
    for number, line in enumerate(lines, 1):
        match = re.match(r"^ {4,}(\$ )?(rapidmove .*)$", line)
        if not match:
            continue
        text = re.sub(r"\s+#\s.*$", "", match[2])  # a trailing comment
        text = re.sub(r"\[[^\]]*\]", "", text)  # [optional flags]
        argv = shlex.split(text)[1:]
        following = lines[number] if number < len(lines) else ""
        shows_output = bool(match[1]) and bool(following.strip()) and not following.lstrip().startswith("$")
        found.append((number, argv, match[1] is not None, shows_output))
    return found


COMMAND_PAGES = [README, *PAGES]
COMMAND_CASES = [
    pytest.param(argv, id=f"{_rel(path)}:{number}")
    for path in COMMAND_PAGES
    for number, argv, _, _ in _commands(path)
]


def test_the_pages_have_commands():
    assert len(COMMAND_CASES) >= 40
    assert all(_commands(t) for t in TUTORIALS), "every tutorial runs rapidmove"


@pytest.mark.parametrize("argv", COMMAND_CASES)
def test_every_documented_command_parses(argv):
    try:
        args = build_parser().parse_args(argv)
    except UsageError as exc:
        pytest.fail(f"rapidmove {shlex.join(argv)}: {exc}")
    assert args.subcommand == argv[0]


def test_a_bad_command_fails_the_check():
    """The check above can fail: a flag that does not exist is refused."""
    with pytest.raises(UsageError, match="--no-such-flag"):
        build_parser().parse_args(["simulate", "--no-such-flag", "1"])


@pytest.mark.parametrize("path", [README, *TUTORIALS], ids=lambda p: _rel(p))
def test_every_prompted_command_shows_its_output(path):
    silent = [number for number, _, prompted, shown in _commands(path) if prompted and not shown]
    assert not silent, f"{_rel(path)}: commands at lines {silent} show no output"


def _named_inputs(argv):
    """The files a command reads: data-like positional arguments and --movements/--model."""
    names = []
    for i, word in enumerate(argv[1:], 1):
        previous = argv[i - 1]
        if word.startswith("-") or not word.endswith(DATA_SUFFIXES):
            continue
        if not previous.startswith("-") or previous in ("--movements", "--model"):
            names.append(word)
    return names


def _written(argv):
    return {argv[i + 1] for i, word in enumerate(argv[:-1]) if word in ("--out", "--trajectory")}


@pytest.mark.parametrize("path", [README, *PAGES], ids=lambda p: _rel(p))
def test_no_example_names_a_file_that_does_not_exist(path):
    written, missing = set(), []
    for number, argv, _, _ in _commands(path):
        for name in _named_inputs(argv):
            if name in written:
                continue
            if name.startswith("../shared/data/") and not SHARED_DATA.is_dir():
                continue  # the recordings live beside the repository, where it has them
            if not (ROOT / name).is_file():
                missing.append(f"line {number}: {name}")
        written |= _written(argv)
    assert not missing, f"{_rel(path)}: reads files that neither exist nor were written before: {missing}"


# -- Python examples --------------------------------------------------------------------------

DOCTEST_PAGES = [p for p in [README, *PAGES] if ">>> " in p.read_text()]


@pytest.mark.parametrize("path", DOCTEST_PAGES, ids=lambda p: _rel(p))
def test_python_examples_print_what_the_page_says(path):
    # a code fence right after an expected output would be read as part of it
    text = re.sub(r"(?m)^\s*```.*$", "", path.read_text())
    test = doctest.DocTestParser().get_doctest(text, {}, _rel(path), str(path), 0)
    assert test.examples, _rel(path)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    runner.run(test, out=lambda s: print(s, end=""))
    assert runner.failures == 0, f"{_rel(path)}: {runner.failures} Python example(s) print something else"


def test_the_readme_has_python_examples():
    assert README in DOCTEST_PAGES
