"""Joint limits and damping of a variant, as arrays in joint order."""

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from walkman_description.models import model_tree

Array = NDArray[np.float64]


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits in :func:`~walkman_description.joint_names` order (read-only arrays).

    The original's notes say its velocity and effort limits are not the real robot's.

    Attributes:
        names: joint names, (n,).
        lower: position lower bounds (n,) [rad].
        upper: position upper bounds (n,) [rad].
        velocity: velocity bounds, symmetric (n,) [rad/s].
        effort: torque bounds, symmetric (n,) [N m] (= MuJoCo motor ctrlrange).
        damping: viscous joint damping (n,) [N m s/rad] (in both models).
    """

    names: tuple[str, ...]
    lower: Array
    upper: Array
    velocity: Array
    effort: Array
    damping: Array


def joint_limits(variant: str = "lower_body") -> JointLimits:
    """The joint limits and damping of a variant.

    Args:
        variant: ``"lower_body"`` or ``"full_body"``.

    Returns:
        The limits, arrays in joint order.
    """
    joints = model_tree(variant).joints
    table = np.array([(*j.limits, j.damping) for j in joints if j.limits is not None], dtype=float)
    columns = [np.ascontiguousarray(table[:, k]) for k in range(5)]
    for column in columns:
        column.setflags(write=False)
    lower, upper, velocity, effort, damping = columns
    return JointLimits(tuple(j.name for j in joints), lower, upper, velocity, effort, damping)
