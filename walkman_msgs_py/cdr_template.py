"""Serialized messages refilled in place: the 1 kHz messages without rclpy's Python message objects.

The one mechanism every in-place writer uses (the bridge's sensor messages, the controller's
commands, the wires of `walkman_msgs_py.wire`). Building a message through `conversions.*_to_ros`
makes dozens of Python messages (points, vectors, quaternions, poses) that rclpy then serializes.
A `CdrTemplate` serializes one example message once, lays out where each number lies by the plain
CDR rules (each primitive aligned to its size from byte 4; strings and sequences prefixed by a
uint32 length), checks that layout once through rclpy's deserialization, and then writes or reads
all numbers of a message of the same shape (same strings, same sequence lengths) in place. The
layout is computed, not found by serializing twice and diffing: the padding bytes of a
serialization are uninitialised memory.
`tests/contract/test_cdr_template.py` checks the messages against rclpy's serialization of the
conversions, and the records read back against `conversions.*_from_ros`.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from walkman_msgs_py import cdr
from walkman_msgs_py.errors import ContractError

# rosidl primitive type -> struct format (little endian); CDR aligns each to its size
_PRIMITIVES = {
    "double": "<d",
    "float": "<f",
    "boolean": "<?",
    "uint8": "<B",
    "int8": "<b",
    "uint16": "<H",
    "int16": "<h",
    "uint32": "<I",
    "int32": "<i",
    "uint64": "<Q",
    "int64": "<q",
}
_TEMPLATED = ("double", "boolean", "uint8", "int32")  # the numbers a template writes and reads


def _align(offset: int, size: int) -> int:
    """`offset` rounded up to a multiple of `size` counted from the 4-byte encapsulation header."""
    return offset + (-(offset - 4) % size)


def _layout(msg: Any, offset: int = 4, prefix: str = "") -> tuple[list[tuple[str, str, int]], int]:
    """([(path, type, offset)] of every number of `msg`, the offset after it) by plain-CDR rules.

    Strings and sequences take their lengths from `msg`; header stamps are left out (the
    stamp is `cdr.set_stamp`'s). Raises ContractError for a type it does not lay out.
    """
    leaves: list[tuple[str, str, int]] = []
    for name, kind in msg.get_fields_and_field_types().items():
        path, value = f"{prefix}{name}", getattr(msg, name)
        if kind in _PRIMITIVES:
            size = struct.calcsize(_PRIMITIVES[kind])
            offset = _align(offset, size)
            leaves.append((path, kind, offset))
            offset += size
        elif kind == "string":
            offset = _align(offset, 4) + 4 + len(value.encode()) + 1
        elif kind.startswith("sequence<") or (kind.endswith("]") and "[" in kind):
            element = kind[9:-1] if kind.startswith("sequence<") else kind[: kind.index("[")]
            if kind.startswith("sequence<"):
                offset = _align(offset, 4) + 4
            if element == "string":
                for item in value:
                    offset = _align(offset, 4) + 4 + len(item.encode()) + 1
            elif element in _PRIMITIVES:
                size = struct.calcsize(_PRIMITIVES[element])
                for i in range(len(value)):
                    offset = _align(offset, size)
                    leaves.append((f"{path}[{i}]", element, offset))
                    offset += size
            else:
                raise ContractError(f"{path}: sequences of {element} are not laid out")
        elif kind == "builtin_interfaces/Time":
            offset = _align(offset, 4) + 8
        elif hasattr(value, "get_fields_and_field_types"):
            inner, offset = _layout(value, offset, f"{path}.")
            leaves += inner
        else:
            raise ContractError(f"{path}: type {kind} is not laid out")
    return leaves, offset


def _get(msg: Any, path: str) -> Any:
    for part in path.split("."):
        if part.endswith("]"):
            name, index = part[:-1].split("[")
            msg = getattr(msg, name)[int(index)]
        else:
            msg = getattr(msg, part)
    return msg


class CdrTemplate:
    """The serialized form of one message shape, with the offset of each of its numbers.

    Attributes:
        paths: the numbers' field paths ("com_position.x", "task_errors[2]", ...), in
            definition order: the order of `write`'s and `read`'s values.
        size: the serialized size [bytes].
        buffer: the serialized message, rewritten in place by `write` and through `view`s
            (publish it as is, or the bytes `write` returns).
    """

    def __init__(self, example: Any, serialize: Callable[[Any], bytes] | None = None) -> None:
        """Lay out `example`'s serialization (it is not modified) and check the layout.

        Args:
            example: the rclpy message whose shape (strings, sequence lengths) the template has.
            serialize: the serializer (rclpy's `serialize_message` if None).

        Raises:
            ContractError: a type the layout does not handle, or offsets that do not read back
                what they should (checked once through rclpy's deserialization).
        """
        from rclpy.serialization import deserialize_message

        if serialize is None:
            from rclpy.serialization import serialize_message

            serialize = serialize_message
        all_leaves, size = _layout(example)
        leaves = [leaf for leaf in all_leaves if leaf[1] in _TEMPLATED]
        buffer = bytearray(serialize(example))
        if size != len(buffer):
            raise ContractError(
                f"{type(example).__name__}: laid out {size} bytes, serialized {len(buffer)}"
            )
        # check: distinct values written at the offsets come back at their paths
        probes = [
            {"double": k + 0.5, "boolean": k % 2 == 1, "uint8": k % 256}.get(kind, k)
            for k, (_, kind, _) in enumerate(leaves)
        ]
        probe = bytearray(buffer)
        for (_, kind, offset), value in zip(leaves, probes, strict=True):
            struct.pack_into(_PRIMITIVES[kind], probe, offset, value)
        back = deserialize_message(bytes(probe), type(example))
        for (path, _, _), value in zip(leaves, probes, strict=True):
            if _get(back, path) != value:
                raise ContractError(f"{type(example).__name__}.{path}: not at its laid-out offset")
        # what a message read with this template shares with it: encapsulation and the header's
        # frame_id (its uint32 length after the 8-byte stamp at 4, then its characters)
        frame_end = 12
        if "header" in example.get_fields_and_field_types():
            frame_end = 16 + struct.unpack_from("<I", buffer, 12)[0]
        doubles = [k for k, (_, kind, _) in enumerate(leaves) if kind == "double"]
        self.paths = tuple(path for path, _, _ in leaves)
        self.size = len(buffer)
        self.buffer = buffer
        self._leaves = leaves
        self._f8 = np.frombuffer(buffer, "<f8", (len(buffer) - 4) // 8, 4)  # the 8-byte grid
        self._double_index = np.array([(leaves[k][2] - 4) // 8 for k in doubles], dtype=np.intp)
        self._doubles = np.array(doubles, dtype=np.intp)
        self._others = [
            (k, struct.Struct(_PRIMITIVES[kind]), offset, bool if kind == "boolean" else int)
            for k, (_, kind, offset) in enumerate(leaves)
            if kind != "double"
        ]
        self._frame_end = frame_end
        self._invariant = bytes(buffer[:4]) + bytes(buffer[12:frame_end])

    def write(self, values: Sequence[float] | np.ndarray, stamp_ns: int | None = None) -> bytes:
        """The serialized message with `values` (in `paths` order) and the header stamp [ns]."""
        values = np.asarray(values, dtype=float)
        if values.shape != (len(self.paths),):
            raise ContractError(f"{len(self.paths)} values expected, got shape {values.shape}")
        if stamp_ns is not None:
            cdr.set_stamp(self.buffer, stamp_ns)
        self._f8[self._double_index] = values[self._doubles]
        for k, fmt, offset, cast in self._others:
            fmt.pack_into(self.buffer, offset, cast(values[k]))
        return bytes(self.buffer)

    def view(self, path: str, count: int) -> np.ndarray:
        """A writable float64 view (count,) of `buffer` from the double at `path` on.

        For a float64 sequence or array ("position[0]") or consecutive float64 fields
        ("orientation.x" and what follows). Empty for `count` 0.

        Raises:
            ContractError: `path` is not a double of this template, or the `count` doubles from
                it are not consecutive in the serialization.
        """
        if count == 0:
            return np.zeros(0)
        if path not in self.paths:
            raise ContractError(f"{path}: not a number of this template ({self.paths[:4]}...)")
        k = self.paths.index(path)
        run = self._leaves[k : k + count]
        start = run[0][2]
        if len(run) != count or any(
            kind != "double" or offset != start + 8 * i for i, (_, kind, offset) in enumerate(run)
        ):
            raise ContractError(f"{path}: {count} consecutive doubles expected from it")
        return np.frombuffer(self.buffer, "<f8", count, start)

    def read(self, data: bytes) -> np.ndarray | None:
        """The values (in `paths` order, as floats) of a message of this shape, else None.

        None when the size, the encapsulation or the header's frame_id differ from the
        example's: the caller falls back to rclpy's deserialization. Up to 3 trailing bytes are
        the transport's padding to a multiple of 4 (a 294-byte EstimatedState arrives as 296
        bytes, and a message the template refused would take rclpy's slow deserialization).
        """
        if (
            not 0 <= len(data) - self.size <= 3
            or data[:4] + data[12 : self._frame_end] != self._invariant
        ):
            return None
        out = np.empty(len(self.paths))
        grid = np.frombuffer(data, "<f8", (len(data) - 4) // 8, 4)
        out[self._doubles] = grid[self._double_index]
        for k, fmt, offset, _ in self._others:
            out[k] = fmt.unpack_from(data, offset)[0]
        return out


__all__ = ["CdrTemplate"]
