"""Every msg <-> record conversion round-trips exactly, through CDR serialization too."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from walkman_msgs_py import conversions as cv
from walkman_msgs_py import frames
from walkman_msgs_py import records as r

rng = np.random.default_rng(7)


def _quat() -> np.ndarray:
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def _pose() -> r.Pose:
    return r.Pose(rng.normal(size=3), _quat())


def _equal(a: object, b: object) -> bool:
    if dataclasses.is_dataclass(a):
        return type(a) is type(b) and all(
            _equal(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a)
        )
    if isinstance(a, np.ndarray):
        return np.array_equal(a, np.asarray(b))
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def _foot() -> r.FootTarget:
    return r.FootTarget(_pose(), rng.normal(size=6), rng.normal(size=6))


CASES = [
    (
        "joint_state",
        r.JointStateRecord(
            1.25, ("a", "b", "c"), rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
        ),
    ),
    ("imu", r.ImuRecord(2.001, _quat(), rng.normal(size=3), rng.normal(size=3))),
    ("wrench", r.WrenchRecord(3.5, frames.LEFT_FT, rng.normal(size=3), rng.normal(size=3))),
    (
        "ground_truth",
        r.GroundTruthRecord(
            4.0, rng.normal(size=3), _quat(), rng.normal(size=3), rng.normal(size=3)
        ),
    ),
    (
        "joint_command",
        r.JointCommandRecord(0.003, ("a", "b"), *[rng.normal(size=2) for _ in range(5)]),
    ),
    ("velocity_command", r.VelocityCommandRecord(0.3, -0.1, 0.2)),
    (
        "reference",
        r.LocomotionReferenceRecord(
            5.0,
            *[rng.normal(size=3) for _ in range(4)],
            _quat(),
            (_foot(), _foot()),
            (True, False),
            0.25,
            (True, True),
        ),
    ),
    (
        "reference:no_change",
        r.LocomotionReferenceRecord(
            5.0, *[rng.normal(size=3) for _ in range(4)], _quat(), (_foot(), _foot()), (True, True)
        ),
    ),
    (
        "estimated_state",
        r.EstimatedStateRecord(
            6.0,
            _pose(),
            rng.normal(size=3),
            rng.normal(size=3),
            rng.normal(size=3),
            rng.normal(size=3),
            (_pose(), _pose()),
            (False, True),
        ),
    ),
    (
        "diagnostics",
        r.WbcDiagnosticsRecord(
            7.0,
            r.QP_FAILED,
            "why",
            1e-5,
            2e-5,
            3e-5,
            12,
            ("com", "posture"),
            rng.normal(size=2),
            *[rng.normal(size=3) for _ in range(8)],
            rng.normal(size=6),
            rng.normal(size=6),
            (True, True),
        ),
    ),
    (
        "footstep_plan",
        r.FootstepPlanRecord(
            0.0,
            frames.ODOM,
            (r.FootstepRecord(r.LEFT, _pose(), 0.05, 0.8, 0.2), r.FootstepRecord(r.RIGHT, _pose())),
        ),
    ),
    ("footstep_status", r.FootstepStatusRecord(8.0, r.COMPLETED, 3, r.RIGHT, _pose(), _pose(), "")),
    (
        "footstep_status:adjusted",
        r.FootstepStatusRecord(8.5, r.ADJUSTED, 1, r.LEFT, _pose(), r.Pose(), "moved 0.031 m"),
    ),
    (
        "footstep_correction",
        r.FootstepCorrectionRecord(8.25, 7.5, 2, r.RIGHT, _pose(), -0.05, "forward_model: rate"),
    ),
]


@pytest.mark.parametrize(("kind", "record"), CASES, ids=[c[0] for c in CASES])
def test_round_trip(kind: str, record: object) -> None:
    kind = kind.split(":")[0]  # "kind:variant"
    to_ros = getattr(cv, f"{kind}_to_ros")
    from_ros = getattr(cv, f"{kind}_from_ros")
    msg = to_ros(record)
    assert _equal(from_ros(msg), record)
    wire = deserialize_message(serialize_message(msg), type(msg))
    assert _equal(from_ros(wire), record)


def test_clock_round_trip() -> None:
    for t in (0.0, 0.001, 12.345678901, 3600.5):
        assert cv.clock_from_ros(cv.clock_to_ros(t)) == pytest.approx(t, abs=1e-9)


def test_quaternion_order_conversion() -> None:
    q_xyzw = np.array([0.1, 0.2, 0.3, 0.9])
    assert np.array_equal(frames.quat_xyzw_to_wxyz(q_xyzw), [0.9, 0.1, 0.2, 0.3])
    assert np.array_equal(frames.quat_wxyz_to_xyzw(frames.quat_xyzw_to_wxyz(q_xyzw)), q_xyzw)
