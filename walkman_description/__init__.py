"""WALK-MAN description: one parameter source -> URDF + MJCF, and their loaders.

Variants: ``lower_body`` (pelvis + two 6-DoF legs + the 20 kg load on the pelvis, the thesis'
default) and ``full_body`` (31 DoF). Both float (Pinocchio ``root_joint`` free-flyer, MuJoCo free
joint ``root_joint``). Frame / site names: ``base_link`` (pelvis, WALK-MAN ``Waist``), ``l_sole``,
``r_sole``, ``l_foot_ft``, ``r_foot_ft``, ``imu_link``; joints keep WALK-MAN's names, in the order
of :func:`joint_names` in both models.
"""

from walkman_description.build_mjcf import ARMATURE, FT_SITES, IMU_SENSORS, IMU_SITE
from walkman_description.errors import DescriptionError
from walkman_description.export import export
from walkman_description.feet import SOLE_FRAMES, foot_box, sole_rectangle
from walkman_description.limits import JointLimits, joint_limits
from walkman_description.models import (
    FLOOR,
    joint_names,
    load_mujoco,
    load_pinocchio,
    mjcf_string,
    model_tree,
    mujoco_spec,
    straight_leg_height,
    urdf_string,
)
from walkman_description.params import DEFAULT_FOOT_SIZE, NARROW_FOOT_SIZE
from walkman_description.posture import standing_configuration, standing_posture
from walkman_description.tree import BASE_LINK, ROOT_JOINT, VARIANTS

__all__ = [
    "ARMATURE",
    "BASE_LINK",
    "DEFAULT_FOOT_SIZE",
    "FLOOR",
    "FT_SITES",
    "IMU_SENSORS",
    "IMU_SITE",
    "NARROW_FOOT_SIZE",
    "ROOT_JOINT",
    "SOLE_FRAMES",
    "VARIANTS",
    "DescriptionError",
    "JointLimits",
    "export",
    "foot_box",
    "joint_limits",
    "joint_names",
    "load_mujoco",
    "load_pinocchio",
    "mjcf_string",
    "model_tree",
    "mujoco_spec",
    "sole_rectangle",
    "standing_configuration",
    "standing_posture",
    "straight_leg_height",
    "urdf_string",
]
