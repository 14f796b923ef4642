"""CdrTemplate and the wires: the same messages as rclpy's serialization of the conversions (same
size, same fields: padding bytes are uninitialised memory in either, so not compared), the same
records as the conversions read back, and other shapes falling back to them."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from test_conversions import _equal, _foot, _pose, _quat, rng  # the round-trip tests' records

from walkman_msgs_py import conversions as cv
from walkman_msgs_py import records as r
from walkman_msgs_py.cdr_template import CdrTemplate
from walkman_msgs_py.wire import DiagnosticsWriter, EstimatedStateWire, ReferenceWire

pytest.importorskip("walkman_msgs.msg")


def same_message(data: bytes, msg: object) -> bool:
    """`data` is `msg` serialized: same size, and the same message deserialized."""
    expected = serialize_message(msg)
    return len(data) == len(expected) and deserialize_message(data, type(msg)) == msg


def references() -> list[r.LocomotionReferenceRecord]:
    return [
        r.LocomotionReferenceRecord(
            12.345,
            *[rng.normal(size=3) for _ in range(4)],
            _quat(),
            (_foot(), _foot()),
            (True, False),
            0.25,
            (True, True),
        ),
        r.LocomotionReferenceRecord(
            0.001,
            *[rng.normal(size=3) for _ in range(4)],
            _quat(),
            (_foot(), _foot()),
            (True, True),
        ),  # no change planned
    ]


@pytest.mark.parametrize("index", [0, 1])
def test_reference_bytes_and_record_match_the_conversions(index: int) -> None:
    wire, ref = ReferenceWire(), references()[index]
    data = wire.to_cdr(ref)
    assert same_message(data, cv.reference_to_ros(ref))
    assert _equal(wire.from_cdr(data), ref)


def test_estimated_state_bytes_and_record_match_the_conversions() -> None:
    wire = EstimatedStateWire()
    for _ in range(3):
        est = r.EstimatedStateRecord(
            rng.uniform(0, 100),
            _pose(),
            *[rng.normal(size=3) for _ in range(4)],
            (_pose(), _pose()),
            (bool(rng.integers(2)), bool(rng.integers(2))),
        )
        data = wire.to_cdr(est)
        assert same_message(data, cv.estimated_state_to_ros(est))
        assert _equal(
            wire.from_cdr(data), cv.estimated_state_from_ros(cv.estimated_state_to_ros(est))
        )


def test_diagnostics_bytes_match_the_conversions_for_every_shape() -> None:
    write = DiagnosticsWriter(max_shapes=2)
    for k, message in enumerate(
        ["", "holding the initial stance", "QP failed after 12 iterations"]
    ):
        d = r.WbcDiagnosticsRecord(
            7.0 + k,
            k,
            message,
            1e-5,
            2e-5,
            3e-5,
            12 + k,
            ("com", "posture"),
            rng.normal(size=2),
            *[rng.normal(size=3) for _ in range(8)],
            rng.normal(size=6),
            rng.normal(size=6),
            (True, k == 1),
        )
        assert same_message(write(d), cv.diagnostics_to_ros(d)), message  # 3rd: rclpy's
    assert len(write._templates) == 2


def test_another_frame_or_size_falls_back_to_the_conversions() -> None:
    wire, ref = ReferenceWire(), references()[0]
    msg = cv.reference_to_ros(ref)
    msg.header.frame_id = "world"  # another frame: read by rclpy, still the same numbers
    back = wire.from_cdr(serialize_message(msg))
    assert _equal(back.p_com, ref.p_com) and back.contact == ref.contact
    template = CdrTemplate(msg)
    assert template.read(serialize_message(cv.reference_to_ros(ref))) is None  # odom != world


def test_the_layout_is_the_serialization_s_for_sensor_messages_too() -> None:
    """Fixed arrays (Imu's covariances) and a header with another frame: every number at its
    laid-out offset (the constructor checks it through rclpy's deserialization)."""
    from sensor_msgs.msg import Imu

    msg = Imu()
    msg.header.frame_id = "imu_link"
    template = CdrTemplate(msg)
    assert len(template.paths) == 4 + 9 + 3 + 9 + 3 + 9
    values = rng.normal(size=len(template.paths))
    back = deserialize_message(template.write(values, 1_500_000_000), Imu)
    assert back.orientation_covariance[4] == values[4 + 4]
    assert back.linear_acceleration.z == values[4 + 9 + 3 + 9 + 2]
    assert (back.header.stamp.sec, back.header.stamp.nanosec) == (1, 500_000_000)
    np.testing.assert_array_equal(template.read(template.write(values)), values)


def test_write_rejects_a_wrong_number_of_values() -> None:
    from walkman_msgs_py.errors import ContractError

    template = CdrTemplate(cv.reference_to_ros(references()[0]))
    with pytest.raises(ContractError, match="values expected"):
        template.write(np.zeros(3))


def test_transport_padding_is_read_by_the_template_not_by_rclpy() -> None:
    """Fast DDS delivers a 294-byte EstimatedState as 296 (padded to 4): the template reads it.

    A template that required the exact size would send every estimate to rclpy's slow decoder.
    """
    wire = EstimatedStateWire()
    est = r.EstimatedStateRecord(
        3.25, _pose(), *[rng.normal(size=3) for _ in range(4)], (_pose(), _pose()), (True, False)
    )
    data = wire.to_cdr(est)
    assert len(data) % 4 != 0  # the case the transport pads
    padded = data + bytes(-len(data) % 4)
    template = wire._template
    np.testing.assert_array_equal(template.read(padded), template.read(data))
    assert _equal(wire.from_cdr(padded), wire.from_cdr(data))
    assert template.read(data + bytes(4)) is None  # not padding: another shape
