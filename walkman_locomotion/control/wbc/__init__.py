"""The whole-body torque controller (thesis §5.3, eq. 5.5-5.19, App. A).

- `controller`: estimator -> targets -> QP -> joint command, one `step` a control tick.
- `qp`: the QP (5.5-5.19) on proxsuite, solved over its equalities' null space
  (`equality_elimination`); `tasks/`: its weighted tasks (5.12-5.19).
- `config`: its frozen configurations; `joint_command`: App. A's command (A.1).
- `contact_geometry`: the contact-wrench rows (5.10-5.11), CoP and ZMP.
- `stance`, `early_touchdown`, `reference_extrapolation`, `actuation_delay`: what it tracks
  without a reference, contacts found early, a reference carried to the tick, the state carried
  over the actuation delay.
- `native/`: the same tick compiled (C++ over Pinocchio and proxsuite), tested equal to the Python.
"""

from walkman_locomotion.control.wbc.config import JointCommandConfig, WbcConfig, WbcQpConfig
from walkman_locomotion.control.wbc.controller import WholeBodyController
from walkman_locomotion.control.wbc.joint_command import JointCommandIntegrator
from walkman_locomotion.control.wbc.qp import WbcQP, WbcSolution
from walkman_locomotion.control.wbc.tasks import WbcTargets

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
