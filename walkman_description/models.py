"""Model text and loaders: URDF / MJCF strings, Pinocchio and MuJoCo models of a variant."""

from functools import lru_cache

import mujoco
import numpy as np
import pinocchio as pin

from walkman_description._spatial import rpy_to_matrix
from walkman_description.build_mjcf import build_mjcf
from walkman_description.build_urdf import build_urdf
from walkman_description.feet import check_foot_size
from walkman_description.params import DEFAULT_FOOT_SIZE
from walkman_description.tree import RobotTree, build_tree, check_variant

FLOOR = "floor"  # name of the ground plane geom added by mujoco_spec(..., floor=True)


@lru_cache(maxsize=16)
def _tree(variant: str, foot_size: tuple[float, float]) -> RobotTree:
    return build_tree(variant, foot_size)


def model_tree(
    variant: str = "lower_body", foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE
) -> RobotTree:
    """The (cached) intermediate model both files are written from.

    Raises:
        DescriptionError: unknown variant or bad foot size.
    """
    return _tree(check_variant(variant), check_foot_size(foot_size))


def joint_names(variant: str = "lower_body") -> tuple[str, ...]:
    """Actuated joint names in Pinocchio order (``model.names[2:]`` of the free-flyer model).

    The MuJoCo model has the same order (joints 1.., actuators 0..).
    """
    return model_tree(variant).joint_names


def straight_leg_height(variant: str = "lower_body") -> float:
    """Height of ``base_link`` above the soles with every joint at zero [m]."""
    tree = model_tree(variant)
    bodies = {b.name: b for b in tree.bodies}
    body = next(b for b in tree.bodies if any(f.name == "l_sole" for f in b.frames))
    frame = next(f for f in body.frames if f.name == "l_sole")
    p = np.asarray(frame.pos, dtype=float)
    while body.joint is not None:  # compose the joint origins up to the base
        p = np.asarray(body.joint.xyz) + rpy_to_matrix(body.joint.rpy) @ p
        assert body.parent is not None
        body = bodies[body.parent]
    return float(-p[2])


@lru_cache(maxsize=16)
def _urdf(variant: str, foot_size: tuple[float, float]) -> str:
    return build_urdf(_tree(variant, foot_size))


@lru_cache(maxsize=16)
def _mjcf(variant: str, foot_size: tuple[float, float]) -> str:
    return build_mjcf(_tree(variant, foot_size), base_height=straight_leg_height(variant))


def urdf_string(
    variant: str = "lower_body", foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE
) -> str:
    """The URDF of a variant.

    Args:
        variant: ``"lower_body"`` or ``"full_body"``.
        foot_size: (length, width) of the foot boxes [m].

    Returns:
        URDF XML text (root link ``base_link``; add the floating base when loading).
    """
    return _urdf(check_variant(variant), check_foot_size(foot_size))


def mjcf_string(
    variant: str = "lower_body", foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE
) -> str:
    """The MJCF of a variant, without ground.

    ``qpos0`` stands on z = 0 with straight legs (``base_link`` at :func:`straight_leg_height`).

    Args:
        variant: ``"lower_body"`` or ``"full_body"``.
        foot_size: (length, width) of the foot boxes [m].

    Returns:
        MJCF XML text.
    """
    return _mjcf(check_variant(variant), check_foot_size(foot_size))


def load_pinocchio(
    variant: str = "lower_body", foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE
) -> pin.Model:
    """The Pinocchio model of a variant with a ``JointModelFreeFlyer`` root named ``root_joint``.

    ``q = [p_world_base (3), quat_world_base xyzw (4), joints]``, ``v`` all in the base frame.
    Frames: every body, plus ``l_sole``, ``r_sole``, ``l_foot_ft``, ``r_foot_ft``, ``imu_link``.
    """
    return pin.buildModelFromXML(urdf_string(variant, foot_size), pin.JointModelFreeFlyer())


def mujoco_spec(
    variant: str = "lower_body",
    foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE,
    floor: bool = False,
) -> mujoco.MjSpec:
    """An editable MuJoCo spec of a variant.

    Args:
        variant: ``"lower_body"`` or ``"full_body"``.
        foot_size: (length, width) of the foot boxes [m].
        floor: add a flat ground plane ``floor`` at z = 0 (for tests; the simulator adds its
            own terrain) and a light.

    Returns:
        The spec; ``spec.compile()`` gives the model.
    """
    spec = mujoco.MjSpec.from_string(mjcf_string(variant, foot_size))
    if floor:
        spec.worldbody.add_geom(
            name=FLOOR,
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[0.0, 0.0, 0.05],
            contype=1,
            conaffinity=1,
            condim=3,
        )
        spec.worldbody.add_light(pos=[0.0, 0.0, 3.0], dir=[0.0, 0.0, -1.0])
    return spec


def load_mujoco(
    variant: str = "lower_body",
    foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE,
    floor: bool = False,
) -> mujoco.MjModel:
    """The compiled MuJoCo model of a variant (see :func:`mujoco_spec`).

    ``qpos = [p_world_base (3), quat_world_base wxyz (4), joints]``; ``qvel`` base linear velocity
    in the world frame, angular velocity in the base frame.
    """
    return mujoco_spec(variant, foot_size, floor).compile()
