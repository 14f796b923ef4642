"""Config dataclasses <-> ROS parameters: every field declared with its type, empty arrays too."""

from __future__ import annotations

from dataclasses import dataclass

import pytest
import rclpy
from rclpy.node import Node

from walkman_locomotion.control.wbc.config import WbcConfig
from walkman_locomotion.control.wbc.controller import WholeBodyController
from walkman_locomotion.exceptions import ConfigError
from walkman_msgs_py.params import declare_config


@dataclass(frozen=True)
class _Config:
    names: tuple[str, ...] = ()
    angles: tuple[float, ...] = ()
    gains: tuple[float, ...] = (1.0, 2.0)


@pytest.fixture()
def context():
    ctx = rclpy.Context()
    rclpy.init(
        context=ctx,
        args=["--ros-args", "-p", "names:=[LKneeSag, RKneeSag]", "-p", "angles:=[0.05, 0.05]"],
    )
    yield ctx
    ctx.try_shutdown()


def test_empty_array_defaults_take_typed_overrides(context: rclpy.Context) -> None:
    # rclpy types a [] default a byte array and then refused a string-array override
    node = Node("params_test", context=context, start_parameter_services=False)
    try:
        assert declare_config(node, _Config) == _Config(("LKneeSag", "RKneeSag"), (0.05, 0.05))
    finally:
        node.destroy_node()


def test_empty_array_defaults_stay_empty() -> None:
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    node = Node("params_default", context=ctx, start_parameter_services=False)
    try:
        assert declare_config(node, _Config) == _Config()
    finally:
        node.destroy_node()
        ctx.try_shutdown()


def test_posture_reference_overrides_are_applied_and_checked() -> None:
    wbc = WholeBodyController(WbcConfig(posture_joints=("LKneeSag",), posture_angles=(0.1,)))
    assert wbc._q_posture[wbc.robot.joint_names.index("LKneeSag")] == 0.1
    assert wbc._q_posture[wbc.robot.joint_names.index("RKneeSag")] == pytest.approx(0.6)
    with pytest.raises(ConfigError, match="not joints"):
        WholeBodyController(WbcConfig(posture_joints=("Elbow",), posture_angles=(0.1,)))
    with pytest.raises(ConfigError, match="as many"):
        WbcConfig(posture_joints=("LKneeSag",), posture_angles=())
