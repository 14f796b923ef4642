"""The standing posture and configuration (soles flat on z = 0)."""

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from walkman_description.models import joint_names, load_pinocchio
from walkman_description.params import DEFAULT_FOOT_SIZE

# Bent-knee stance: hip pitch + knee + ankle pitch = 0 keeps the soles parallel to the pelvis.
_LEGS = {
    f"{side}{joint}": angle
    for side in "LR"
    for joint, angle in (("HipSag", -0.3), ("KneeSag", 0.6), ("AnkSag", -0.3))
}  # [rad]
# Full body, arms hanging: the shoulder roll must leave 0 (RShLat <= -0.122, LShLat >= 0.087
# rad) and is opened a bit more to keep the hands clear of the thighs; elbows bent a little.
_ARMS = {"LShLat": 0.15, "RShLat": -0.15, "LElbj": -0.3, "RElbj": -0.3}  # [rad]


def standing_posture(variant: str = "lower_body") -> dict[str, float]:
    """Joint angles of the standing posture.

    Legs: hip pitch -0.3, knee 0.6, ankle pitch -0.3 rad; full body: arms hanging with the
    elbows bent by 0.3 rad; every other joint 0.

    Args:
        variant: ``"lower_body"`` or ``"full_body"``.

    Returns:
        Joint name -> angle [rad], for every joint of :func:`joint_names` (same order).
    """
    return {name: _LEGS.get(name, _ARMS.get(name, 0.0)) for name in joint_names(variant)}


def standing_configuration(
    variant: str = "lower_body", foot_size: tuple[float, float] = DEFAULT_FOOT_SIZE
) -> tuple[NDArray[np.float64], float]:
    """Pinocchio configuration of the standing posture with both soles flat on z = 0.

    The base is upright at x = y = 0; only its height is solved for.

    Args:
        variant: ``"lower_body"`` or ``"full_body"``.
        foot_size: (length, width) of the foot boxes [m] (the sole frames do not depend on it;
            accepted so that every model call takes the same arguments).

    Returns:
        (q (nq,) = [p_world_base, quat_world_base xyzw, joints], base height above the soles [m]).
    """
    model = load_pinocchio(variant, foot_size)
    data = model.createData()
    q = pin.neutral(model)
    q[7:] = list(standing_posture(variant).values())
    pin.framesForwardKinematics(model, data, q)
    sole_z = [data.oMf[model.getFrameId(f)].translation[2] for f in ("l_sole", "r_sole")]
    height = -float(np.mean(sole_z))
    q[2] = height
    return q, height
