"""The simulated WALK-MAN: a pure MuJoCo simulator and the bridge node that puts it on the graph.

`MujocoSimulator(SimConfig)` (`reset` / `step(cmd) -> SensorReadings` / `close`) is all a test or
a benchmark needs; `walkman_sim_bridge.node` is the rclpy adapter (import it on its own: no rclpy
here).
"""

from walkman_sim_bridge.config import BridgeConfig, SensorNoise, SimConfig
from walkman_sim_bridge.perturbations import Disturbance
from walkman_sim_bridge.simulator import MujocoSimulator
from walkman_sim_bridge.terrain import Box, Flat, Slope

__all__ = [
    "BridgeConfig",
    "Box",
    "Disturbance",
    "Flat",
    "MujocoSimulator",
    "SensorNoise",
    "SimConfig",
    "Slope",
]
