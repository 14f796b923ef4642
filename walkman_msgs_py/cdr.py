"""Records straight from serialized (CDR) messages: 1 kHz inputs without rclpy's Python messages.

Deserializing a sensor_msgs/Imu builds about a dozen Python objects (header, stamp, quaternion,
vectors, covariance arrays) that `conversions.*_from_ros` then reads once; these readers parse the
CDR bytes of a raw subscription into the same record instead (`tests/contract/test_cdr.py` checks
each against its `conversions` twin on serialized messages). Only little-endian plain CDR (what
every DDS on x86/ARM sends) is read into records; anything else raises `ContractError`, never
returns a wrong record. The leading stamp (`stamp_ns`, `stamp_seconds`) is read in either byte
order. Writers refill serialized messages through `walkman_msgs_py.cdr_template.CdrTemplate`.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy as np

from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import ImuRecord, JointCommandRecord, JointStateRecord, WrenchRecord
from walkman_msgs_py.time import NS_PER_S, nanoseconds_to_sec_nanosec

_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_STAMP_BE = struct.Struct(">iI")
_CDR_LE = (b"\x00\x01", b"\x00\x03")  # CDR_LE, PL_CDR_LE encapsulation ids
_ORIGIN = 4  # CDR alignment counts from the end of the 4-byte encapsulation header


def _check(data: bytes) -> None:
    if data[:2] not in _CDR_LE:
        raise ContractError(f"CDR encapsulation {data[:2].hex()}: expected little-endian plain CDR")


def _string_end(data: bytes, o: int) -> int:
    """Offset after the CDR string at `o` (4-aligned length incl. NUL, then the bytes)."""
    o += -(o - _ORIGIN) % 4
    (n,) = _U32.unpack_from(data, o)
    end: int = o + 4 + n
    return end


def _doubles(data: bytes, o: int) -> tuple[np.ndarray, int]:
    """The float64[] sequence at `o` (a copy) and the offset after it."""
    o += -(o - _ORIGIN) % 4
    (n,) = _U32.unpack_from(data, o)
    o += 4
    if n == 0:  # no padding before an empty sequence's (absent) first element
        return np.zeros(0), o
    o += -(o - _ORIGIN) % 8
    return np.frombuffer(data, "<f8", n, o).copy(), o + 8 * n


Payload = bytes | bytearray | memoryview
"""A serialized message as a raw subscription, a journal or an MCAP reader hands it over."""


def _stamp(data: Payload) -> tuple[int, int]:
    """(sec, nanosec) of the builtin_interfaces/Time that starts a payload.

    The Time follows the 4-byte encapsulation header; odd encapsulation ids are little endian.
    """
    sec, nanosec = (_STAMP if data[1] & 1 else _STAMP_BE).unpack_from(data, _ORIGIN)
    return sec, nanosec


def stamp_ns(data: Payload) -> int:
    """Nanoseconds of the builtin_interfaces/Time that starts a payload (a header's, a Clock's)."""
    sec, nanosec = _stamp(data)
    return sec * NS_PER_S + nanosec


def stamp_seconds(data: Payload) -> float:
    """Seconds of the builtin_interfaces/Time that starts a payload (= time.stamp_to_seconds)."""
    sec, nanosec = _stamp(data)
    return sec + nanosec / NS_PER_S


def set_stamp(buffer: bytearray, ns: int) -> None:
    """Overwrite the leading builtin_interfaces/Time of a little-endian serialized message."""
    _STAMP.pack_into(buffer, _ORIGIN, *nanoseconds_to_sec_nanosec(ns))


def _frame_id(data: bytes) -> tuple[str, int]:
    """The header's frame_id and the offset after the header."""
    (n,) = _U32.unpack_from(data, _ORIGIN + 8)
    start = _ORIGIN + 12
    return data[start : start + n - 1].decode(), start + n


def _double_block(data: bytes, strings: int = 0) -> int:
    """Offset of the first float64 after the header and `strings` more strings (8-aligned).

    sensor_msgs/Imu, geometry_msgs/WrenchStamped (strings=0) and nav_msgs/Odometry (strings=1,
    its child_frame_id) are a header followed by fixed-size float64 fields only.
    """
    _, o = _frame_id(data)
    for _ in range(strings):
        o = _string_end(data, o)
    return o + -(o - _ORIGIN) % 8


class NamedArraysReader:
    """A header, a string[] of names, then float64[] sequences: JointState, JointCommand.

    The name block is decoded once and reused while its bytes stay the same.
    """

    def __init__(self, arrays: int) -> None:
        """Read `arrays` float64[] sequences after the names."""
        self._arrays = arrays
        self._names_bytes = b""
        self._names: tuple[str, ...] = ()

    def names_end(self, data: bytes) -> int:
        """Check the encoding, decode the names if new; the offset after the name block."""
        _check(data)
        _, o = _frame_id(data)
        o += -(o - _ORIGIN) % 4
        end = o + len(self._names_bytes)
        if not self._names_bytes or data[o:end] != self._names_bytes:
            (count,) = _U32.unpack_from(data, o)
            names, end = [], o + 4
            for _ in range(count):
                end += -(end - _ORIGIN) % 4
                (n,) = _U32.unpack_from(data, end)
                names.append(data[end + 4 : end + 3 + n].decode())
                end += 4 + n
            self._names_bytes, self._names = data[o:end], tuple(names)
        return end

    def read(self, data: bytes) -> tuple[float, tuple[str, ...], list[np.ndarray]]:
        """(stamp [s], names, the arrays (copies)); raises ContractError on a foreign encoding."""
        o = self.names_end(data)
        arrays = []
        for _ in range(self._arrays):
            a, o = _doubles(data, o)
            arrays.append(a)
        return stamp_seconds(data), self._names, arrays


class JointStateReader(NamedArraysReader):
    """sensor_msgs/JointState CDR -> JointStateRecord (as `conversions.joint_state_from_ros`)."""

    def __init__(self) -> None:
        """Position, velocity, effort."""
        super().__init__(3)

    def __call__(self, data: bytes) -> JointStateRecord:
        """Read one message (raises ContractError on a foreign encoding)."""
        t, names, (q, v, tau) = self.read(data)
        v = v if len(v) else np.zeros_like(q)
        tau = tau if len(tau) else np.zeros_like(q)
        return JointStateRecord(t, names, q, v, tau)


class JointCommandReader(NamedArraysReader):
    """walkman_msgs/JointCommand CDR -> JointCommandRecord (as `joint_command_from_ros`)."""

    def __init__(self) -> None:
        """Position, velocity, effort, kp, kd."""
        super().__init__(5)

    def __call__(self, data: bytes) -> JointCommandRecord:
        """Read one message (raises ContractError on a foreign encoding; no validation)."""
        t, names, arrays = self.read(data)
        return JointCommandRecord(t, names, *arrays)


_TRANSFORM = struct.Struct("<7d")


def tf_message_to_cdr(transforms: list[dict[str, Any]]) -> bytes:
    """tf2_msgs/TFMessage CDR of geometry_msgs/TransformStamped dicts (as mcap_ros2 encodes them).

    No tf2_msgs Python package exists for these wheels, and mcap_ros2's generic encoder is several
    times slower on this one fixed layout (the same bytes: tests/contract/test_cdr.py).

    Args:
        transforms: {"header": {"stamp": {"sec", "nanosec"}, "frame_id"}, "child_frame_id",
            "transform": {"translation": {"x", "y", "z"}, "rotation": {"x", "y", "z", "w"}}}.
    """
    out = bytearray(b"\x00\x01\x00\x00")  # CDR_LE

    def align(size: int) -> None:
        out.extend(bytes(-(len(out) - _ORIGIN) % size))

    out += _U32.pack(len(transforms))
    for t in transforms:
        header, transform = t["header"], t["transform"]
        align(4)
        out += _STAMP.pack(header["stamp"]["sec"], header["stamp"]["nanosec"])
        for name in (header["frame_id"], t["child_frame_id"]):
            text = name.encode()
            align(4)
            out += _U32.pack(len(text) + 1) + text + b"\x00"
        align(8)
        p, q = transform["translation"], transform["rotation"]
        out += _TRANSFORM.pack(p["x"], p["y"], p["z"], q["x"], q["y"], q["z"], q["w"])
    return bytes(out)


def imu_from_cdr(data: bytes) -> ImuRecord:
    """sensor_msgs/Imu CDR -> ImuRecord (as `conversions.imu_from_ros`)."""
    _check(data)
    # orientation (4), covariance (9), angular velocity (3), covariance (9), acceleration (3)
    values = np.frombuffer(data, "<f8", 28, _double_block(data))
    return ImuRecord(
        stamp_seconds(data), values[0:4].copy(), values[13:16].copy(), values[25:28].copy()
    )


def wrench_from_cdr(data: bytes) -> WrenchRecord:
    """geometry_msgs/WrenchStamped CDR -> WrenchRecord (as `conversions.wrench_from_ros`)."""
    _check(data)
    frame_id, _ = _frame_id(data)
    values = np.frombuffer(data, "<f8", 6, _double_block(data))
    return WrenchRecord(stamp_seconds(data), frame_id, values[0:3].copy(), values[3:6].copy())
