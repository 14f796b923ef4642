"""Low-level control (thesis ch. 5).

- `wbc/`: the whole-body torque QP (§5.3, eq. 5.5-5.19) and App. A's joint command; its public
  API is re-exported here.
- `position/`: position-controlled joints: CoM stabilizer (5.1), Cartesian impedance (5.2).
- `standing_controller`: joint PD around the initial posture plus gravity (the simplest loop).
"""

from walkman_locomotion.control import wbc
from walkman_locomotion.control.wbc import *  # noqa: F403 - the whole-body controller's API

__all__ = list(wbc.__all__)
