"""Low-level control (thesis ch. 5): whole-body torque QP (§5.3) and App. A joint command."""

from walkman_locomotion.control.joint_command import JointCommandIntegrator
from walkman_locomotion.control.tasks import WbcTargets
from walkman_locomotion.control.wbc_config import JointCommandConfig, WbcConfig, WbcQpConfig
from walkman_locomotion.control.wbc_qp import WbcQP, WbcSolution
from walkman_locomotion.control.whole_body_controller import WholeBodyController

__all__ = [
    "JointCommandConfig",
    "JointCommandIntegrator",
    "WbcConfig",
    "WbcQP",
    "WbcQpConfig",
    "WbcSolution",
    "WbcTargets",
    "WholeBodyController",
]
