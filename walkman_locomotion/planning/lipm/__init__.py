"""LIPM planning (thesis §3.1-3.2): the jerk-driven pendulum, its MPCs and online re-planning.

- `model`: the LIPM with piecewise-constant CoM jerk (eq. 3.3, 3.9) and its prediction matrices.
- `mpc`: MPC over CoM jerk with predefined footsteps (eq. 3.4-3.5) and height change (3.9).
- `footstep_mpc`: the MPC that optimises the next footholds too (eq. 3.7-3.8).
- `qp`: the QP pieces both share (plan record, knot data, ZMP rows, proxsuite dense).
- `height_profile`: a predefined CoM height from the footstep heights (eq. 3.9).
- `replanning`: fixed-rate re-planning with tanh reshaping, event-triggered (eq. 3.10-3.11).
"""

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

__all__ = [
    "CoMReference",
    "FootstepMpc",
    "FootstepMpcConfig",
    "HeightProfile",
    "LipmMpc",
    "LipmMpcConfig",
    "MpcPlan",
    "Replanner",
    "ReplanningConfig",
    "StepHeightProfile",
    "Strategy",
]
