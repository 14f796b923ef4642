"""ROS 2 message definitions ("ros2msg" schema text) for MCAP, from the installed .msg files.

The format is rosbag2's: the type's own .msg text, then for each dependency (recursively, once
each, in order of first use) a line of 80 '=', a line `MSG: pkg/Name` and that type's .msg text.
Files are found under `<prefix>/share/<pkg>/msg/<Name>.msg` for the prefixes of
`AMENT_PREFIX_PATH` and the running Python environment (where the PyPI ROS wheels put them).
A few standard types that have no PyPI wheel (`tf2_msgs/msg/TFMessage`, which the recorder writes
for Foxglove) are bundled below, verbatim from their ROS 2 Jazzy package; an installed file wins.
"""

from __future__ import annotations

import os
import re
import sys
from functools import cache
from pathlib import Path

from walkman_msgs_py.errors import ContractError

SEPARATOR = "=" * 80
PRIMITIVES = frozenset(
    {
        "bool",
        "byte",
        "char",
        "float32",
        "float64",
        "int8",
        "uint8",
        "int16",
        "uint16",
        "int32",
        "uint32",
        "int64",
        "uint64",
        "string",
        "wstring",
    }
)
_STAMP_TYPES = ("std_msgs/Header", "builtin_interfaces/Time")
BUNDLED: dict[str, str] = {
    # ros2/geometry2 jazzy, tf2_msgs/msg/TFMessage.msg (its dependencies are common_interfaces)
    "tf2_msgs/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
}


def _prefixes() -> list[Path]:
    env = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return env + [Path(sys.prefix)]


def _normalize(type_name: str) -> tuple[str, str]:
    """'pkg/msg/Name' or 'pkg/Name' -> ('pkg', 'Name')."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise ContractError(f"message type {type_name!r}: expected 'pkg/msg/Name' or 'pkg/Name'")


@cache
def msg_path(type_name: str) -> Path:
    """Path of the installed .msg file of `type_name`.

    Raises:
        ContractError: no such file under any prefix (lists where it looked).
    """
    pkg, name = _normalize(type_name)
    candidates = [p / "share" / pkg / "msg" / f"{name}.msg" for p in _prefixes()]
    for c in candidates:
        if c.is_file():
            return c
    raise ContractError(f"no .msg file for {type_name}; looked in {[str(c) for c in candidates]}")


def msg_text(type_name: str) -> str:
    """The .msg text of `type_name`, as installed (else bundled, see `BUNDLED`).

    Raises:
        ContractError: neither installed nor bundled (lists where it looked).
    """
    try:
        return msg_path(type_name).read_text()
    except ContractError:
        bundled = BUNDLED.get("/".join(_normalize(type_name)))
        if bundled is None:
            raise
        return bundled


def _field_types(text: str) -> list[str]:
    """Base types of the fields (not constants) of a .msg text, in order."""
    out = []
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        type_token, _, rest = line.partition(" ")
        if "=" in rest.split(" ", 1)[0] or re.match(r"^\s*[A-Z][A-Z0-9_]*\s*=", rest):
            continue  # a constant
        out.append(re.sub(r"\[.*\]$", "", type_token).split("<=")[0])
    return out


def dependencies(type_name: str) -> list[str]:
    """Every non-primitive type `type_name` uses, recursively, once each, as 'pkg/Name'."""
    pkg, _ = _normalize(type_name)
    seen: list[str] = []

    def visit(pkg_of_parent: str, text: str) -> None:
        for t in _field_types(text):
            if t in PRIMITIVES:
                continue
            full = "std_msgs/Header" if t == "Header" else t if "/" in t else f"{pkg_of_parent}/{t}"
            full = "/".join(_normalize(full))
            if full not in seen:
                seen.append(full)
                visit(full.split("/")[0], msg_text(full))

    visit(pkg, msg_text(type_name))
    return seen


@cache
def schema_text(type_name: str) -> str:
    """The full ros2msg schema of `type_name` (own text + every dependency), rosbag2 format."""
    parts = [msg_text(type_name).rstrip("\n")]
    for dep in dependencies(type_name):
        parts.append(f"{SEPARATOR}\nMSG: {dep}\n{msg_text(dep).rstrip(chr(10))}")
    return "\n".join(parts) + "\n"


@cache
def has_leading_stamp(type_name: str) -> bool:
    """True if the first field is a std_msgs/Header or builtin_interfaces/Time (CDR offset 4)."""
    types = _field_types(msg_text(type_name))
    if not types:
        return False
    pkg, _ = _normalize(type_name)
    first = (
        "std_msgs/Header"
        if types[0] == "Header"
        else types[0]
        if "/" in types[0]
        else f"{pkg}/{types[0]}"
    )
    return first in _STAMP_TYPES
