"""Motion planning (thesis ch. 3): footsteps, LIPM MPC, re-planning, swing feet, walking pattern.

Pure algorithms (numpy, proxsuite), no rclpy. Chapter 2 and 4 planners live in their own modules
(`foot_placement_regression`, `forward_model*`) and are imported from there.
"""

from walkman_locomotion.planning.footsteps.contact_schedule import (
    ContactPhase,
    ContactSchedule,
    FootPose,
    Support,
)
from walkman_locomotion.planning.footsteps.swing import FootTrajectoryPoint, SwingTrajectory
from walkman_locomotion.planning.footsteps.velocity import (
    Footstep,
    FootstepConfig,
    FootstepGenerator,
    validate_footsteps,
)
from walkman_locomotion.planning.lipm.footstep_mpc import FootstepMpc, FootstepMpcConfig
from walkman_locomotion.planning.lipm.height_profile import StepHeightProfile
from walkman_locomotion.planning.lipm.mpc import LipmMpc, LipmMpcConfig
from walkman_locomotion.planning.lipm.qp import HeightProfile, MpcPlan
from walkman_locomotion.planning.lipm.replanning import (
    CoMReference,
    Replanner,
    ReplanningConfig,
    Strategy,
)
from walkman_locomotion.planning.locomotion_target import FootstepEvent, LocomotionTarget
from walkman_locomotion.planning.walking_pattern import (
    WalkingPatternConfig,
    WalkingPatternGenerator,
)

__all__ = [
    "CoMReference",
    "ContactPhase",
    "ContactSchedule",
    "FootPose",
    "FootTrajectoryPoint",
    "Footstep",
    "FootstepConfig",
    "FootstepEvent",
    "FootstepGenerator",
    "FootstepMpc",
    "FootstepMpcConfig",
    "HeightProfile",
    "LipmMpc",
    "LipmMpcConfig",
    "LocomotionTarget",
    "MpcPlan",
    "Replanner",
    "ReplanningConfig",
    "StepHeightProfile",
    "Strategy",
    "Support",
    "SwingTrajectory",
    "WalkingPatternConfig",
    "WalkingPatternGenerator",
    "validate_footsteps",
]
