"""A second simulated robot, without MuJoCo: Pinocchio rigid-body dynamics on penalty contacts.

It proves the driver contract (`docs/driver.md`) is not MuJoCo-shaped: `RigidBodySimulator` has
the `reset` / `step(cmd) -> SensorReadings` / `close` interface of `simulator.MujocoSimulator`.

- `simulator`: `RigidBodySimulator` (the model, the linearly implicit integration, the readings).
- `contact`: `ContactConfig`, the contact point sets and the penalty force law.
- `ground`: the floor and the tops of terrain boxes.  `pushes`: the disturbances.
"""

from walkman_sim_bridge.rigid_body_driver.contact import ContactConfig
from walkman_sim_bridge.rigid_body_driver.simulator import RigidBodySimulator

__all__ = ["ContactConfig", "RigidBodySimulator"]
