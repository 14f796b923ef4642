"""Foot placement by nonlinear forward models (thesis ch. 4), in casadi.

- `base`: the planar conventions, eq. (4.6) hip-to-model, eq. (4.7) touch-down rate, RK4 rollouts.
- `sagittal`: four links on a prismatic support leg (eq. 4.1-4.2).
- `lateral`: support leg + lumped body (eq. 4.3-4.5).
- `search`: Algorithm 1 (secant search) and its multiple-shooting NLP; the replan trigger.
- `touchdown_correction`: both planes on the robot: the next touch-down from the measured state.
"""

from walkman_locomotion.planning.forward_model.lateral import LateralModel, LateralModelConfig
from walkman_locomotion.planning.forward_model.sagittal import SagittalModel, SagittalModelConfig
from walkman_locomotion.planning.forward_model.search import (
    ForwardModelPlanner,
    MultipleShooting,
    ReplanTrigger,
    SearchConfig,
)
from walkman_locomotion.planning.forward_model.touchdown_correction import (
    ForwardModelConfig,
    ForwardModelReplanner,
)

__all__ = [
    "ForwardModelConfig",
    "ForwardModelPlanner",
    "ForwardModelReplanner",
    "LateralModel",
    "LateralModelConfig",
    "MultipleShooting",
    "ReplanTrigger",
    "SagittalModel",
    "SagittalModelConfig",
    "SearchConfig",
]
