"""Standing on the thesis' narrow feet (0.32 x 0.02 m, §3.3.2), WBC + MuJoCo in-process.

A 2 cm wide sole gives the ankle roll almost no moment to work with: with the default (tiny,
uniform) joint-torque weight the QP uses ankle-roll torque anyway, each foot's lateral CoP
chatters between the sole's edges and the robot falls within 5 s (within 3 s with the QP in its
full form, before it was solved over the null space of its equalities). With the thesis' high
weight on zero ankle-roll torque (`qp.torque_weight_joints`) it stands still, its CoP inside the
soles.
"""

from __future__ import annotations

import numpy as np
import pytest

from walkman_locomotion.control.wbc.config import WbcConfig, WbcQpConfig
from walkman_locomotion.control.wbc.controller import WholeBodyController
from walkman_msgs_py.records import QP_FAILED
from walkman_sim_bridge.config import SimConfig
from walkman_sim_bridge.simulator import MujocoSimulator

pytestmark = pytest.mark.slow
NARROW = (0.32, 0.02)  # [m] foot length, width
ANKLE_ROLL = ("LAnkLat", "RAnkLat")


def stand(qp: WbcQpConfig, seconds: float = 3.5) -> tuple[float, int, float]:
    """(pelvis height change [m], QP-failed ticks, worst lateral CoP excursion [m]) of a stand."""
    sim = MujocoSimulator(SimConfig(foot_size=NARROW))
    wbc = WholeBodyController(WbcConfig(foot_size=NARROW, qp=qp))
    readings = sim.reset()
    z0, failed, lateral = float(sim.data.qpos[2]), 0, []
    for _ in range(int(seconds * 1000)):
        command, diagnostics, _ = wbc.step(readings, None)
        failed += diagnostics.status == QP_FAILED
        if diagnostics.t > 0.5:  # the measured CoPs, relative to their soles' origins
            lateral.append(abs(diagnostics.cop_left[1] - diagnostics.cop_left_desired[1]))
        readings = sim.step(command)
    return abs(float(sim.data.qpos[2]) - z0), failed, float(np.max(lateral))


def test_high_ankle_roll_torque_weight_stands_on_narrow_feet() -> None:
    tuned = WbcQpConfig(
        cop_margin=0.002, torque_weight_joints=ANKLE_ROLL, torque_weights=(1.0, 1.0)
    )
    drop, failed, lateral = stand(tuned)
    assert drop < 0.01 and failed == 0
    assert lateral < 0.01  # measured and desired CoP agree across the 2 cm sole
    drop, failed, _ = stand(WbcQpConfig(cop_margin=0.002), seconds=5.0)
    assert drop > 0.1 or failed > 0  # the default weights do not stand on these feet
