"""Write docs/parameters.md, every node's ROS parameters.

Run `python -m walkman_locomotion.tools.parameters_doc`.

One table per registered node (`registry.NODE_MODULES`), from its config dataclasses: the dotted
parameter name, type, default and the comment beside the field in the source (units in [..]).
`tests/contract/test_parameters_doc.py` keeps the page equal to what this renders.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import io
import pathlib
import re
import sys
import textwrap
import tokenize
import typing
from typing import Any

from walkman_locomotion.orchestrator.registry import NODE_MODULES

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "parameters.md"

HEADER = """# Node parameters

Every ROS parameter of every node, generated from the nodes' config dataclasses (the single
source; `python -m walkman_locomotion.tools.parameters_doc` rewrites this page and
`tests/contract/test_parameters_doc.py` keeps them equal). Set them per node in a scenario file
(`nodes: {wbc: {qp: {w_com: 2.0}}}`: nested names are the dotted ones below) or, for a node run
by hand, with `--ros-args -p qp.w_com:=2.0`. Unknown names and wrong types are rejected before
any process starts. Every node also takes `use_sim_time` (bool) and `startup_readers` (int);
the orchestrator's own nodes `journal` and `journal_topics` (str: a file and the topics appended to
it as they are published, merged by the recorder; `walkman_locomotion/recording/journal.py`).
"""


def _attribute_docs(doc: str) -> dict[str, str]:
    """Name -> text of a Google-style docstring's `Attributes:` section ("a, b: text" too)."""
    out: dict[str, str] = {}
    lines = doc.splitlines()
    stripped = [line.strip() for line in lines]
    if "Attributes:" not in stripped:
        return out
    start = stripped.index("Attributes:") + 1
    entries: list[list[str]] = []
    indent = None
    for line in lines[start:]:
        if not line.strip():
            break
        depth = len(line) - len(line.lstrip())
        indent = depth if indent is None else indent
        if depth > indent and entries:  # a continuation line
            entries[-1][1] += " " + line.strip()
            continue
        for chunk in re.split(r"\s{2,}(?=[\w, ]+: )", line.strip()):
            names, _, text = chunk.partition(": ")
            entries.append([names, text.strip()])
    for names, text in entries:
        for name in names.split(","):
            out[name.strip()] = text
    return out


def _comments(cls: type) -> dict[str, str]:
    """Field name -> its meaning ('' if none).

    The class docstring's Attributes entry, else the comment lines just above the field, then the
    comment on its line (units).
    """
    documented = _attribute_docs(inspect.getdoc(cls) or "")
    try:
        source = textwrap.dedent(inspect.getsource(cls))
    except (OSError, TypeError):  # made by make_dataclass: its docstring only
        return documented
    line_comments: dict[int, str] = {}
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            line_comments[tok.start[0]] = tok.string.lstrip("#").strip()
    lines = source.splitlines()
    out: dict[str, str] = {}
    (node,) = ast.parse(source).body
    for item in node.body:  # type: ignore[attr-defined]
        if not (isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name)):
            continue
        above: list[str] = []
        k = item.lineno - 1
        while k >= 1 and lines[k - 1].strip().startswith("#"):
            above.insert(0, line_comments.get(k, ""))
            k -= 1
        inline = " ".join(
            line_comments[k]
            for k in range(item.lineno, (item.end_lineno or 0) + 1)
            if k in line_comments
        )
        meaning = documented.get(item.target.id) or " ".join(above)
        extra = inline if inline and inline not in meaning else ""
        out[item.target.id] = f"{meaning} {extra}".strip()
    return out


def _type_name(hint: Any) -> str:
    if typing.get_origin(hint) is tuple:
        elem = next((a for a in typing.get_args(hint) if a is not Ellipsis), float)
        return f"{elem.__name__}[]"
    return getattr(hint, "__name__", str(hint))


def _default(f: dataclasses.Field[Any]) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    return f.default_factory()  # type: ignore[operator]  # not MISSING: config fields have defaults


def _rows(cls: type, prefix: str = "", defaults: Any = None) -> list[tuple[str, str, str, str]]:
    hints, comments, rows = typing.get_type_hints(cls), _comments(cls), []
    for f in dataclasses.fields(cls):
        value = getattr(defaults, f.name) if defaults is not None else _default(f)
        if dataclasses.is_dataclass(hints[f.name]):
            rows += _rows(hints[f.name], f"{prefix}{f.name}.", value)
            continue
        if isinstance(value, tuple):
            value = list(value)
        text = comments.get(f.name, "").replace("|", "\\|")
        rows.append((prefix + f.name, _type_name(hints[f.name]), repr(value), text))
    return rows


def render() -> str:
    """The page."""
    parts = [HEADER]
    for key, entry in NODE_MODULES.items():
        specs = [p for p in entry.config.split(",") if p]
        if not specs:
            continue
        parts.append(f"\n## `{key}` (`{entry.module}`)\n")
        parts.append("| parameter | type | default | meaning |\n|---|---|---|---|")
        for spec in specs:
            module, _, name = spec.partition(":")
            cls = getattr(importlib.import_module(module), name)
            for row in _rows(cls):
                parts.append("| `{}` | {} | `{}` | {} |".format(*row))
    return "\n".join(parts) + "\n"


def main() -> int:
    """Rewrite docs/parameters.md."""
    PAGE.write_text(render())
    print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
