"""Boundary validation rejects malformed input with a message naming what was wrong."""

from __future__ import annotations

import numpy as np
import pytest

from walkman_msgs_py.errors import ContractError
from walkman_msgs_py.records import (
    RIGHT,
    FootstepCorrectionRecord,
    JointCommandRecord,
    Pose,
    VelocityCommandRecord,
)
from walkman_msgs_py.validation import (
    validate_footstep_correction,
    validate_joint_command,
    validate_velocity_command,
)

NAMES = ("a", "b", "c")


def _cmd(**over: np.ndarray) -> JointCommandRecord:
    fields = dict(
        q_ref=np.zeros(3), v_ref=np.zeros(3), tau_ref=np.ones(3), kp=np.ones(3), kd=np.ones(3)
    )
    fields.update(over)
    return JointCommandRecord(0.0, ("c", "a", "b"), **fields)


def test_valid_command_is_reordered() -> None:
    out = validate_joint_command(_cmd(tau_ref=np.array([3.0, 1.0, 2.0])), NAMES)
    assert out.names == NAMES
    assert out.tau_ref.tolist() == [1.0, 2.0, 3.0]


@pytest.mark.parametrize(
    ("over", "words"),
    [
        ({"tau_ref": np.array([np.nan, 0, 0])}, "non-finite"),
        ({"kp": np.array([np.inf, 0, 0])}, "non-finite"),
        ({"kd": np.array([-1.0, 0, 0])}, "gains"),
        ({"q_ref": np.zeros(2)}, "shape"),
        ({"tau_ref": np.array([1e6, 0, 0])}, "torque limits"),
    ],
)
def test_bad_command_rejected(over: dict, words: str) -> None:
    with pytest.raises(ContractError, match=words):
        validate_joint_command(_cmd(**over), NAMES, effort_limit=np.full(3, 100.0))


def test_missing_joint_named() -> None:
    bad = JointCommandRecord(0.0, ("a", "b", "x"), *[np.zeros(3)] * 5)
    with pytest.raises(ContractError, match=r"\['c'\]"):
        validate_joint_command(bad, NAMES)


def test_velocity_command_nan_rejected() -> None:
    validate_velocity_command(VelocityCommandRecord(0.3, 0.0, 0.1))
    with pytest.raises(ContractError, match="cmd_vel.vy"):
        validate_velocity_command(VelocityCommandRecord(0.3, float("nan"), 0.1))


def _correction(**over: object) -> FootstepCorrectionRecord:
    fields: dict = dict(
        t=1.0, plan_t=0.5, step_index=1, side=RIGHT, pose=Pose(np.array([0.3, -0.18, 0.0]))
    )
    fields.update(over)
    return FootstepCorrectionRecord(**fields)


@pytest.mark.parametrize(
    ("over", "words"),
    [
        ({"side": 2}, "side = 2"),
        ({"duration_change": float("inf")}, "duration_change"),
        ({"plan_t": float("nan")}, "plan_t"),
        ({"pose": Pose(np.array([np.nan, 0.0, 0.0]))}, "position: non-finite"),
        ({"pose": Pose(np.zeros(3), np.array([0.0, 0.0, np.inf, 1.0]))}, "quat: non-finite"),
        ({"pose": Pose(np.zeros(3), np.zeros(4))}, "non-zero quaternion"),
        ({"pose": Pose(np.zeros(2))}, "shape"),
    ],
)
def test_bad_footstep_correction_rejected(over: dict, words: str) -> None:
    validate_footstep_correction(_correction())
    with pytest.raises(ContractError, match=words):
        validate_footstep_correction(_correction(**over))


def test_fast_validator_agrees_with_the_function() -> None:
    from walkman_msgs_py.validation import JointCommandValidator

    check = JointCommandValidator(NAMES, effort_limit=np.full(3, 100.0))
    good = _cmd(tau_ref=np.array([3.0, 1.0, 2.0]))
    fast, slow = check(good), validate_joint_command(good, NAMES, effort_limit=np.full(3, 100.0))
    for field in ("q_ref", "v_ref", "tau_ref", "kp", "kd"):
        assert np.array_equal(getattr(fast, field), getattr(slow, field))
    for over in (
        {"tau_ref": np.array([np.nan, 0, 0])},
        {"kd": np.array([-1.0, 0, 0])},
        {"q_ref": np.zeros(2)},
        {"tau_ref": np.array([1e6, 0, 0])},
    ):
        with pytest.raises(ContractError):
            check(_cmd(**over))


def test_fast_validator_in_the_model_order_and_at_overflow_agrees_with_the_function() -> None:
    """Received in the model's order (no reindexing), also with huge finite values: as
    `validate_joint_command`."""
    from walkman_msgs_py.validation import JointCommandValidator

    limit = np.full(3, 100.0)
    check = JointCommandValidator(("c", "a", "b"), effort_limit=limit)
    for cmd in (_cmd(tau_ref=np.array([3.0, 1.0, 2.0])), _cmd(q_ref=np.array([1e308, 1e308, 0.0]))):
        fast, slow = check(cmd), validate_joint_command(cmd, ("c", "a", "b"), effort_limit=limit)
        for field in ("q_ref", "v_ref", "tau_ref", "kp", "kd"):
            assert np.array_equal(getattr(fast, field), getattr(slow, field))
    with pytest.raises(ContractError):
        check(_cmd(kp=np.array([1.0, 2e5, 0.0])))
