"""Field-path validation helpers of the scenario loader: every error names file, field, expectation.

`FieldReader(source)` checks one value at a time (`mapping`, `number`, `vector`, `string`, `seq`)
and raises `ScenarioError("<file>: <path>: expected <what>, got <value>")`; `node_parameters`
checks the `nodes` section (ROS parameter names and values).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable
from typing import Any

import yaml

from walkman_locomotion.exceptions import ScenarioError

_PARAM = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


class UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that rejects duplicate mapping keys (PyYAML silently keeps the last)."""


def _construct_mapping(
    loader: UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False
) -> dict[Any, Any]:
    keys = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in keys:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        keys.add(key)
    return loader.construct_mapping(node, deep=deep)


UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


class FieldReader:
    """The file being loaded, for error messages."""

    def __init__(self, source: str) -> None:
        """Read values of the file `source` (named in every error)."""
        self.source = source

    def error(self, path: str, expected: str, got: Any = ...) -> ScenarioError:
        """The ScenarioError "<file>: <path>: expected <expected>[, got <got>]"."""
        tail = "" if got is ... else f", got {got!r}"
        return ScenarioError(f"{self.source}: {path or '<top level>'}: expected {expected}{tail}")

    def mapping(
        self, v: Any, path: str, required: Iterable[str] = (), optional: Iterable[str] = ()
    ) -> dict[str, Any]:
        """A mapping with all `required` keys and no key outside required + optional."""
        req, opt = list(required), list(optional)
        if not isinstance(v, dict):
            raise self.error(path, f"a mapping with keys {req + opt}", v)
        for k in v:
            if k not in req and k not in opt:
                raise self.error(join(path, str(k)), f"no such key; allowed keys: {req + opt}")
        for k in req:
            if k not in v:
                raise self.error(join(path, k), "a value (required field missing)")
        return v

    def number(
        self,
        v: Any,
        path: str,
        lo: float | None = None,
        hi: float | None = None,
        strict_lo: bool = False,
    ) -> float:
        """A finite number (not a bool) within the bounds, as float."""
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.error(path, "a finite number", v)
        if lo is not None and (v < lo or (strict_lo and v == lo)):
            raise self.error(path, f"a number {'>' if strict_lo else '>='} {lo}", v)
        if hi is not None and v > hi:
            raise self.error(path, f"a number <= {hi}", v)
        return float(v)

    def vector(
        self, v: Any, path: str, n: int, unit: str, lo: float | None = None, strict_lo: bool = False
    ) -> tuple[float, ...]:
        """A list of `n` finite numbers (each >= lo if given), as a tuple."""
        if not isinstance(v, (list, tuple)) or len(v) != n:
            raise self.error(path, f"a list of {n} numbers {unit}", v)
        return tuple(
            self.number(x, f"{path}[{i}]", lo, strict_lo=strict_lo) for i, x in enumerate(v)
        )

    def string(self, v: Any, path: str, choices: Iterable[str] | None = None) -> str:
        """A string, one of `choices` if given."""
        opts = list(choices) if choices is not None else None
        if not isinstance(v, str) or (opts is not None and v not in opts):
            raise self.error(path, f"one of {opts}" if opts else "a string", v)
        return v

    def seq(self, v: Any, path: str) -> list[Any]:
        """A list (None -> [])."""
        if v is None:
            return []
        if not isinstance(v, list):
            raise self.error(path, "a list", v)
        return v


def join(path: str, key: str) -> str:
    """The path of `key` under `path` (a.b)."""
    return f"{path}.{key}" if path else key


def opt(
    ctx: FieldReader,
    d: dict[str, Any],
    key: str,
    path: str,
    default: Any,
    parse: Callable[[Any, str], Any],
) -> Any:
    """`parse(d[key])` if the key is present and not null, else `default`."""
    return parse(d[key], join(path, key)) if key in d and d[key] is not None else default


def param_value(ctx: FieldReader, v: Any, path: str) -> Any:
    """A ROS parameter value: scalar, homogeneous list, or nested mapping (dotted names)."""
    if isinstance(v, dict):
        if not v:
            raise ctx.error(path, "a parameter value or a non-empty mapping of sub-parameters", v)
        for k in v:
            if not isinstance(k, str) or not _PARAM.match(k):
                raise ctx.error(join(path, str(k)), "a parameter name [A-Za-z][A-Za-z0-9_]*")
        return {k: param_value(ctx, x, join(path, k)) for k, x in v.items()}
    if isinstance(v, list):
        kinds = {
            bool if isinstance(x, bool) else float if isinstance(x, (int, float)) else type(x)
            for x in v
        }
        if not v or len(kinds) != 1 or not kinds <= {bool, float, str}:
            raise ctx.error(path, "a non-empty list of numbers, of booleans or of strings", v)
        return (
            [float(x) for x in v]
            if kinds == {float} and any(isinstance(x, float) for x in v)
            else list(v)
        )
    if isinstance(v, (bool, int, float, str)):
        return v
    raise ctx.error(path, "a number, boolean, string, list or mapping", v)


def node_parameters(
    ctx: FieldReader, v: Any, path: str, known: Iterable[str]
) -> dict[str, dict[str, Any]]:
    """The `nodes` section: node key (one of `known`) -> its ROS parameters (checked values)."""
    keys = sorted(known)
    d = ctx.mapping(v, path, optional=keys)
    out: dict[str, dict[str, Any]] = {}
    for k, p in d.items():
        if p is not None and not isinstance(p, dict):
            raise ctx.error(join(path, k), "a mapping of ROS parameter names to values", p)
        out[k] = {
            name: param_value(ctx, x, join(join(path, k), str(name)))
            for name, x in (p or {}).items()
        }
        for name in out[k]:
            if not isinstance(name, str) or not _PARAM.match(name):
                raise ctx.error(
                    join(join(path, k), str(name)), "a parameter name [A-Za-z][A-Za-z0-9_]*"
                )
    return out
