"""Weighted tasks of the whole-body QP (thesis Eq. 5.12-5.19)."""

from walkman_locomotion.control.wbc.tasks.cartesian import FootTask, OrientationTask
from walkman_locomotion.control.wbc.tasks.centroidal import CentroidalMomentumTask
from walkman_locomotion.control.wbc.tasks.force import ForceDistributionTask, distribute_by_distance
from walkman_locomotion.control.wbc.tasks.posture import PostureTask, per_joint, with_joints
from walkman_locomotion.control.wbc.tasks.task import Task, TaskContext, WbcTargets
from walkman_locomotion.control.wbc.tasks.torque import JointTorqueTask

__all__ = [
    "CentroidalMomentumTask",
    "FootTask",
    "ForceDistributionTask",
    "JointTorqueTask",
    "OrientationTask",
    "PostureTask",
    "Task",
    "TaskContext",
    "WbcTargets",
    "distribute_by_distance",
    "per_joint",
    "with_joints",
]
