"""The rigid-body model the algorithms share: `RobotModel` wraps Pinocchio's model and data.

`robot_model`: the free-flyer model from walkman_description, its update at a state (q, v) and
the queries the controllers and estimators read (M, h, A_G, CoM, frame placements, Jacobians).
"""

from walkman_locomotion.model.robot_model import (
    LOCAL,
    WORLD_ALIGNED,
    RobotModel,
    configuration,
    velocity,
)

__all__ = ["LOCAL", "WORLD_ALIGNED", "RobotModel", "configuration", "velocity"]
