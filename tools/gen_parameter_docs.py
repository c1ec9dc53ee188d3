"""Generate ``docs/parameters.md`` from the parameter table (``rapidmove.model.parameters``).

Run from the repository root: ``python tools/gen_parameter_docs.py``. A test checks that the
file is up to date.
"""

import sys
from pathlib import Path

OUT = Path("docs/parameters.md")


def _cell(text) -> str:
    return str(text).replace("|", "\\|")  # a bar inside a cell would end it


def render() -> str:
    from rapidmove.laws import LAWS
    from rapidmove.model.commands import SHAPES
    from rapidmove.model.parameters import PARAMETERS

    lines = [
        "# Parameters",
        "",
        "Generated from `rapidmove.model.parameters` by `tools/gen_parameter_docs.py`; do not edit.",
        "",
        "Every parameter has one name: the Python argument, the table column and, with dashes, "
        "the CLI flag. Units are SI.",
        "",
        "| name | CLI flag | unit | default | valid | used by | meaning |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, spec in PARAMETERS.items():
        laws = [law for law, law_spec in LAWS.items() if name in law_spec.parameters]
        shapes = [s for s, cls in SHAPES.items() if name in cls.PARAMETERS]
        if name in ("mass", "stiffness", "threshold"):
            used = "every model"
        elif laws:
            used = "laws " + ", ".join(laws)
        else:
            used = "commands " + ", ".join(shapes)
        default = "-" if spec.default is None else f"{spec.default:g}"
        lines.append(f"| `{name}` | `{spec.flag}` | {spec.unit} | {default} | {spec.limits} | "
                     f"{used} | {_cell(spec.help)} |")
    lines += ["", "## Damping laws", "", "| law | F_d(v) | parameters | what it is |",
              "|---|---|---|---|"]
    for law, spec in LAWS.items():
        lines.append(f"| `{law}` | {_cell(spec.formula)} | {', '.join(f'`{p}`' for p in spec.parameters)}"
                     f" | {spec.summary} |")
    lines += ["", "## Command shapes", "", "| shape | parameters | typical values |", "|---|---|---|"]
    for shape, cls in SHAPES.items():
        params = ", ".join(f"`{p}`" for p in cls.PARAMETERS) or "breakpoints `t:x,t:x,...` (s:m)"
        typical = ", ".join(f"{k} = {v:g}" for k, v in cls.TYPICAL.items()) or "-"
        lines.append(f"| `{shape}` | {params} | {typical} |")
    return "\n".join(lines) + "\n"


def main() -> int:
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(render())
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
